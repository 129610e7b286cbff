"""Feature sets of Appendix B (``features.set``): which Table I features a learner reads, recorded in
its policy files, and a policy refused in a game of another set."""
import numpy as np
import pytest

from hydrotheory.agents.policies import load_policy, random_policy, save_policy
from hydrotheory.cli import main
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.params import ParameterError, Params
from hydrotheory.learning.training import train_learner
from hydrotheory.physics.sensing import feature_mask
from hydrotheory.sim.game import game_of

SHORT = ["game.Tmax_over_T0=2"]

# The Table I numbers (1-based), written out here rather than taken from the code.
DROPPED = {"table1": [], "no_memory": [7, 8, 9, 10, 11, 12], "no_strain_harmonics": [4, 5, 10, 11]}


@pytest.mark.parametrize("name", sorted(DROPPED))
def test_each_set_drops_the_table1_features_appendix_b_names(name):
    mask = feature_mask(name)
    assert [i + 1 for i in np.flatnonzero(mask == 0)] == DROPPED[name]
    assert mask[12] == 1.0                               # F13 = 1, the bias, is always read


@pytest.mark.parametrize("name", ["no_memory", "no_strain_harmonics"])
def test_a_learner_never_weights_the_dropped_features(name):
    full = train_learner(Params().with_overrides(SHORT), "pursuer", random_policy(), 12, seed=3)
    part = train_learner(Params().with_overrides(SHORT + [f"features.set={name}"]), "pursuer", random_policy(), 12,
                         seed=3)
    gone = [i - 1 for i in DROPPED[name]]
    kept = [j for j in range(13) if j not in gone]
    assert np.all(part.xi[:, gone] == 0) and np.all(part.critic[gone] == 0)
    assert np.abs(full.xi[:, gone]).max() > 0          # the full set does learn them
    assert np.abs(part.xi[:, kept]).max() > 0 and not np.array_equal(part.xi, full.xi)


def test_unknown_set_is_refused_naming_the_field():
    with pytest.raises(ParameterError, match="features.set"):
        Params().with_overrides(["features.set=table2"])


def test_policy_files_record_their_set_and_are_refused_in_a_game_of_another(tmp_path, capsys):
    out = tmp_path / "runs"
    assert main(["train", "--out", str(out), "--runs", "1", "--phases", "1", "--episodes-per-phase", "2",
                 "--set", SHORT[0], "--set", "features.set=no_memory"]) == 0
    path = out / "run0" / "policies" / "phase01_pursuer.npz"
    pol = load_policy(path)
    assert pol.features == "no_memory" and np.all(pol.xi[:, 6:12] == 0)
    with pytest.raises(HydrotheoryError, match="features.set = 'no_memory'"):
        game_of(Params(), [pol, random_policy()])
    capsys.readouterr()
    table = tmp_path / "games.csv"
    assert main(["simulate", "--pursuer", str(path), "--evader", "random", "--episodes", "2", "--out", str(table),
                 "--set", SHORT[0]]) != 0
    assert "features.set" in capsys.readouterr().err and not table.exists()
    assert main(["simulate", "--pursuer", str(path), "--evader", "random", "--episodes", "2", "--out", str(table),
                 "--set", SHORT[0], "--set", "features.set=no_memory"]) == 0


def test_a_policy_file_without_a_recorded_set_is_table1(tmp_path):
    save_policy(tmp_path / "old.npz", np.ones((3, 13)))
    assert load_policy(tmp_path / "old.npz").features == "table1"
    game_of(Params(), [load_policy(tmp_path / "old.npz"), random_policy()])          # accepted
