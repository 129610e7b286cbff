"""The extended feature set of Appendix B (``features.set = "extended"``): Table I's 13 features
plus the 18 the paper lists after Table I, checked against the paper's text and an independent
numpy computation, through training, policy files and the environments' bounds."""
import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hydrotheory.analysis.tables import REFERENCE_OBSERVATIONS, feature_rows, table1_markdown
from hydrotheory.agents.policies import load_policy, random_policy, save_policy, softmax_policy
from hydrotheory.cli import main
from hydrotheory.core.errors import HydrotheoryError, PolicyFileError
from hydrotheory.core.params import Params
from hydrotheory.learning.training import train_learner
from hydrotheory.physics.sensing import EXTENDED_FEATURES, feature_mask, new_features, update_features
from hydrotheory.sim.envs.swimmers import SwimmerPair, observation_names
from hydrotheory.sim.game import game_of, play_episode

SHORT = ["game.Tmax_over_T0=2"]
EXTENDED = ["features.set=extended"]

# Appendix B, after Table I, in the paper's order, written out here from the LaTeX (not taken from
# the code): "cos(3 gamma), sin(4 gamma), cos(3 gamma), cos(4 gamma), omega cos(gamma)/Rhat,
# omega sin(gamma)/Rhat, omega sin(2 gamma)/Rhat, omega cos(2 gamma)/Rhat, Rhat cos(gamma),
# Rhat sin(gamma), Rhat sin(2 gamma), Rhat cos(2 gamma), Rhat sin(3 gamma), Rhat cos(3 gamma),
# |omega| and omega/Rhat"; "in a separate batch ... Rhat^2 and log Rhat".  The first cos(3 gamma)
# is printed twice in the paper; it is read as sin(3 gamma).
PAPER = (
    lambda w, R, g: np.sin(3 * g),          # F14 (printed "cos(3 gamma)")
    lambda w, R, g: np.sin(4 * g),          # F15
    lambda w, R, g: np.cos(3 * g),          # F16
    lambda w, R, g: np.cos(4 * g),          # F17
    lambda w, R, g: w * np.cos(g) / R,      # F18
    lambda w, R, g: w * np.sin(g) / R,      # F19
    lambda w, R, g: w * np.sin(2 * g) / R,  # F20
    lambda w, R, g: w * np.cos(2 * g) / R,  # F21
    lambda w, R, g: R * np.cos(g),          # F22
    lambda w, R, g: R * np.sin(g),          # F23
    lambda w, R, g: R * np.sin(2 * g),      # F24
    lambda w, R, g: R * np.cos(2 * g),      # F25
    lambda w, R, g: R * np.sin(3 * g),      # F26
    lambda w, R, g: R * np.cos(3 * g),      # F27
    lambda w, R, g: np.abs(w),              # F28
    lambda w, R, g: w / R,                  # F29
    lambda w, R, g: R ** 2,                 # F30
    lambda w, R, g: np.log(R),              # F31
)
DIVIDE_BY_RHAT = [18, 19, 20, 21, 29, 31]   # F numbers undefined at Rhat = 0 (log included)


def _table1(w, R, g):
    return [R, np.sin(g), np.cos(g), np.sin(2 * g), np.cos(2 * g), w]


def test_the_extended_set_is_table1_then_the_papers_eighteen_in_order():
    mask = feature_mask("extended")
    assert mask.shape == (13 + len(PAPER),) and np.all(mask == 1.0)
    assert [f.number for f in EXTENDED_FEATURES] == list(range(14, 14 + len(PAPER)))
    names = observation_names("extended")
    assert len(names) == 3 + 31 and names[3 + 13] == "F14_sin_3gamma" and names[-1] == "F31_log_Rhat"
    assert observation_names("table1") == names[:16]


@settings(max_examples=200, deadline=None)
@given(st.floats(-30, 30), st.floats(1e-4, 20), st.floats(-math.pi, math.pi),
       st.floats(-30, 30), st.floats(1e-4, 20), st.floats(-math.pi, math.pi))
def test_every_extra_feature_is_the_papers_formula_without_memory(w0, R0, g0, w, R, g):
    F, T = new_features("extended"), new_features("table1")
    for k, obs in enumerate(((w0, R0, g0), (w, R, g))):
        update_features(F, *obs, 0.3, k == 0)
        update_features(T, *obs, 0.3, k == 0)
    assert F[:13].tobytes() == T.tobytes()                         # Table I's part unchanged
    expected = [f(w, R, g) for f in PAPER]                         # the latest observation only
    np.testing.assert_allclose(F[13:], expected, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(F[:6], _table1(w, R, g), rtol=1e-12, atol=1e-15)


def test_the_table_generator_lists_the_extended_rows():
    rows = feature_rows(0.3, "extended")
    assert [r["i"] for r in rows] == list(range(1, 32)) and rows[:13] == feature_rows(0.3)
    w, R, g = REFERENCE_OBSERVATIONS[-1]
    np.testing.assert_allclose([r["value"] for r in rows[13:]], [f(w, R, g) for f in PAPER], rtol=1e-12)
    md = table1_markdown(0.3, "extended")
    assert md.count("\n| ") == 32 and r"\mathcal{F}_{31}(o_t) = \log\hat{R}(t)" in md
    assert table1_markdown(0.3) == table1_markdown(0.3, "table1")


def test_no_signal_gives_zero_for_the_features_that_divide_by_rhat():
    F = new_features("extended")
    update_features(F, 0.0, 0.0, 0.0, 0.3, True)
    assert np.all(np.isfinite(F))
    assert all(F[i - 1] == 0.0 for i in DIVIDE_BY_RHAT)
    assert F[13 + 2] == 1.0 and F[13 + 3] == 1.0                    # cos 3 gamma, cos 4 gamma at gamma = 0


def test_an_extended_learner_trains_and_its_policy_file_round_trips_and_is_refused_elsewhere(tmp_path, capsys):
    params = Params().with_overrides(SHORT + EXTENDED)
    res = train_learner(params, "pursuer", random_policy(), 4, seed=5)
    assert res.xi.shape == (3, 31) and np.abs(res.xi[:, 13:]).max() > 0    # it weighs the extra features
    out = tmp_path / "runs"
    assert main(["train", "--out", str(out), "--runs", "1", "--phases", "1", "--episodes-per-phase", "2",
                 "--set", SHORT[0], "--set", EXTENDED[0]]) == 0
    path = out / "run0" / "policies" / "phase01_pursuer.npz"
    pol = load_policy(path)
    assert pol.features == "extended" and pol.xi.shape == (3, 31) and np.abs(pol.xi[:, 13:]).max() > 0
    save_policy(tmp_path / "again.npz", pol.xi, feature_set=np.array("extended"))
    assert load_policy(tmp_path / "again.npz").xi.tobytes() == pol.xi.tobytes()
    with pytest.raises(HydrotheoryError, match="features.set = 'extended'"):
        game_of(Params(), [pol, random_policy()])
    assert play_episode(params, pol, random_policy(), seed=2).T > 0                # accepted in its own game
    capsys.readouterr()
    assert main(["simulate", "--pursuer", str(path), "--evader", "random", "--episodes", "1",
                 "--out", str(tmp_path / "g.csv"), "--set", SHORT[0]]) != 0
    assert "features.set" in capsys.readouterr().err


@pytest.mark.parametrize("scheme, args, file", [
    ("mmd", ["--phases", "1", "--episodes-per-phase", "2"], "policies/pursuer.npz"),
    ("psro", ["--psro-iterations", "1", "--psro-episodes", "1", "--psro-eval-episodes", "2"], "policies/pursuer_01.npz"),
])
def test_the_other_schemes_learn_on_the_extended_set(tmp_path, scheme, args, file):
    out = tmp_path / scheme
    assert main(["train", "--scheme", scheme, "--out", str(out), "--runs", "1", *args,
                 "--set", SHORT[0], "--set", EXTENDED[0]]) == 0
    pol = load_policy(out / "run0" / file)
    assert pol.features == "extended" and pol.xi.shape == (3, 31) and np.abs(pol.xi[:, 13:]).max() > 0


def test_weights_of_the_wrong_width_are_refused():
    with pytest.raises(HydrotheoryError, match="features.set = 'extended' has 31"):
        game_of(Params().with_overrides(EXTENDED), [softmax_policy(np.zeros((3, 13))), random_policy()])
    with pytest.raises(HydrotheoryError, match="features.set = 'table1' has 13"):
        game_of(Params(), [softmax_policy(np.zeros((3, 31))), random_policy()])
    with pytest.raises(PolicyFileError, match=r"shape \(3, 13\) or \(3, 31\)"):
        softmax_policy(np.zeros((3, 20)))


def test_a_file_whose_width_is_not_its_sets_is_refused(tmp_path):
    save_policy(tmp_path / "bad.npz", np.zeros((3, 13)), feature_set=np.array("extended"))
    with pytest.raises(PolicyFileError, match="13 feature columns"):
        load_policy(tmp_path / "bad.npz")
    save_policy(tmp_path / "old.npz", np.zeros((3, 31)))                  # no set recorded: Table I
    with pytest.raises(PolicyFileError, match="'table1' has 13"):
        load_policy(tmp_path / "old.npz")


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_bounds_hold_on_played_games_of_the_pair(seed):
    """Unclipped features of both agents inside the Box bounds at every decision (module docstring
    of hydrotheory.sim.envs.swimmers), in games long enough to approach and to drift apart."""
    params = Params().with_overrides(["game.Tmax_over_T0=5"] + EXTENDED)
    pair = SwimmerPair(params)
    rng = np.random.default_rng(seed)
    pair.reset(rng)
    bounds = {a: pair.observation_bounds(a) for a in ("pursuer", "evader")}
    assert all(lo.shape == (34,) and np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))
               for lo, hi in bounds.values())
    seen = []
    done = truncated = False
    while not (done or truncated):
        for a, i in (("pursuer", 0), ("evader", 1)):
            lo, hi = bounds[a]
            assert np.all(lo[3:] <= pair.F[i]) and np.all(pair.F[i] <= hi[3:]), (a, pair.k)
            seen.append(pair.F[i].copy())
        done, truncated = pair.step(*rng.integers(0, 3, size=2))
    seen = np.array(seen)
    assert np.ptp(seen[:, 13 + 15]) > 0.5            # omega / Rhat does move within [-2, 2]


def test_the_gymnasium_checker_passes_with_the_extended_set():
    pytest.importorskip("gymnasium")
    from gymnasium.utils.env_checker import check_env
    from hydrotheory.sim.envs import MicroswimmerEnv

    params = Params().with_overrides(["game.Tmax_over_T0=10", "game.D_r=0.05"] + EXTENDED)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env = MicroswimmerEnv(role="evader", opponent="random", params=params)
        check_env(env)
    assert env.observation_space.shape == (34,)
    assert [str(w.message) for w in caught if "not having a spec" not in str(w.message)] == []
