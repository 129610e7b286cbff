"""Parameters: the paper's defaults, TOML round trip, and refusal of every bad value."""
import math

import pytest

from hydrotheory.core.params import ParameterError, Params


def test_defaults_are_the_papers():
    p = Params()
    assert (p.evader.v, p.evader.varpi, p.pursuer.v, p.pursuer.varpi) == (0.1, 3.0, 0.15, 4.5)
    assert p.pursuer.D == p.evader.D == 0.03
    assert p.game.R0 == 1.0 and math.isclose(p.Rc, 0.05)
    assert math.isclose(p.T0, 10.0) and math.isclose(p.Tmax, 500.0) and math.isclose(p.tau, 0.1)
    assert p.max_decisions == 5000 and p.features.mu == 0.3 and p.game.D_r == 0.0
    # same curvature radius v / varpi for both agents (Sec. III.B)
    assert math.isclose(p.pursuer.v / p.pursuer.varpi, p.evader.v / p.evader.varpi)


def test_toml_round_trip(tmp_path):
    p = Params().with_overrides(["pursuer.D=-0.02", "game.D_r=0.1", "game.substeps=6", "game.adaptive=false"])
    path = tmp_path / "p.toml"
    path.write_text(p.to_toml())
    q = Params.from_toml(path)
    assert q == p and q.digest() == p.digest() != Params().digest()


def test_pullers_and_no_hydrodynamics_allowed():
    assert Params().with_overrides(["pursuer.D=-0.03", "evader.D=0"]).pursuer.D == -0.03


@pytest.mark.parametrize("assignment,field", [
    ("pursuer.v=-0.1", "pursuer.v"),
    ("evader.varpi=-1", "evader.varpi"),
    ("game.Rc_over_R0=1.0", "game.Rc_over_R0"),
    ("game.Rc_over_R0=0", "game.Rc_over_R0"),
    ("game.tau_over_T0=50", "game.tau_over_T0"),
    ("game.substeps=0", "game.substeps"),
    ("game.substeps=2.5", "game.substeps"),
    ("pursuer.D=nan", "pursuer.D"),
    ("evader.v=inf", "evader.v"),
    ("features.mu=1.5", "features.mu"),
    ("game.D_r=-1", "game.D_r"),
    ("game.R0=0", "game.R0"),
    ("pursuer.speed=1", "pursuer.speed"),
    ("fluid.nu=1", "fluid"),
    ("game.adaptive=3", "game.adaptive"),
    ("pursuer.v=abc", "pursuer.v"),
    ("pursuerv=1", "section.field"),
])
def test_bad_values_name_the_field(assignment, field):
    with pytest.raises(ParameterError) as err:
        Params().with_overrides([assignment])
    assert field in str(err.value)


def test_bad_toml_files(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[pursuer]\nv = = 1\n")
    with pytest.raises(ParameterError, match="not valid TOML"):
        Params.from_toml(bad)
    unknown = tmp_path / "unknown.toml"
    unknown.write_text("[swimmer]\nv = 1\n")
    with pytest.raises(ParameterError, match="unknown section 'swimmer'"):
        Params.from_toml(unknown)
    with pytest.raises(ParameterError, match="does not exist"):
        Params.from_toml(tmp_path / "missing.toml")


def test_integer_for_a_float_field_gives_the_same_parameters(tmp_path):
    from hydrotheory.core.params import Params
    default = Params()
    by_set = default.with_overrides(["learner.xi_bound=4", "pursuer.varpi=4.5"])
    assert by_set == default.with_overrides(["learner.xi_bound=4.0"])
    assert by_set.digest() == default.with_overrides(["learner.xi_bound=4.0"]).digest()
    assert isinstance(by_set.game.R0, float)
    path = tmp_path / "p.toml"
    path.write_text("[game]\nR0 = 1\n")
    assert Params.from_toml(path).digest() == default.digest()
