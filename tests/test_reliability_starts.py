"""Every start is checked, every end is finite, every policy weight is a real number.

A start with two swimmers closer than Rc (teammates too: two at one point are 0/0 in the hard
core and every flow, and the game was NaN from its first step, reported as "not captured"), or a
swimmer outside the fluid, is refused before any game, in one line naming the swimmers, their
distance and the allowed minimum.  The swimmers differ in speed and dipole here, so that no check
can lean on the symmetry of identical swimmers.
"""
from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import run_cli
from hydrotheory.agents.mixtures import MIXTURE_FORMAT, load_mixture
from hydrotheory.agents.policies import POLICY_FORMAT, load_policy, softmax_policy
from hydrotheory.core.errors import HydrotheoryError, ParameterError, PolicyFileError
from hydrotheory.core.params import Params
from hydrotheory.sim.starts import check_finite_end, start_problem

UNEQUAL = ("--set", "pursuer.v=0.2", "--set", "pursuer.D=0.05", "--set", "evader.v=0.1", "--set", "evader.D=-0.02",
           "--set", "game.Tmax_over_T0=0.5")



@pytest.mark.parametrize("sets, init, words", [
    (["game.n_pursuers=2"], "0,0,0,0,0,0,1,0,0", ["p0 and p1", "0 apart", "Rc = 0.05"]),
    (["game.n_pursuers=2"], "0,0,0,0.03,0,1,1,0,0", ["p0 and p1", "0.03 apart", "Rc = 0.05"]),
    (["game.n_evaders=2"], "0,0,0,1,0,0,1,0,2", ["e0 and e1", "0 apart"]),
    (["game.n_evaders=2"], "0,0,0,1,0,0,1,0.04,2", ["e0 and e1", "0.04 apart"]),
    (["game.n_pursuers=2", "game.n_evaders=2"], "0,0,0,0.5,0,0,1,1,0,0.5,0.05,0", ["p1 and e1", "0.05 apart"]),
    ([], "0,0,0,0.04,0,0", ["pursuer and evader", "capture radius"]),
    (["game.wall=plane"], "0,1,0,1,0.01,0", ["evader", "y = 0.01", "above the wall"]),
    (["game.wall=plane", "game.n_evaders=2"], "0,1,0,1,1,0,2,-1,0", ["e1", "above the wall"]),
    (["arena.radius=2", "game.n_pursuers=2"], "0,0,0,0.5,0,0,1.99,0,0", ["e0", "1.99", "arena.radius"]),
])
def test_a_bad_start_is_refused_in_one_line_naming_the_swimmers(tmp_path, sets, init, words):
    out = tmp_path / "t.csv"
    rc, err = run_cli("simulate", "--pursuer", "random", "--evader", "straight", *UNEQUAL,
                   *[a for s in sets for a in ("--set", s)], "--init", init, "--trajectory", str(out))
    assert rc == 2 and len(err.strip().splitlines()) == 1 and err.startswith("hydrotheory simulate: error: --init")
    assert all(w in err for w in words), err
    assert not out.exists()


def test_a_good_team_start_plays():
    """Teammates exactly Rc apart (the hard core's contact) and swimmers Rc/2 above the wall start."""
    rc, err = run_cli("simulate", "--pursuer", "random", "--evader", "random", *UNEQUAL, "--set", "game.n_pursuers=2",
                   "--set", "game.wall=plane", "--init", "0,0.025,0,0.05,0.025,1,1,1,0")
    assert rc == 0, err


def test_start_problem_covers_every_pair_not_only_the_first():
    p = Params().with_overrides(["game.n_pursuers=3", "game.n_evaders=3"])
    st = np.array([[0, 0, 0], [0.5, 0, 0], [0, 0.5, 0], [1, 1, 0], [2, 2, 0], [2.01, 2, 0]], float)
    assert "e1 and e2" in start_problem(p, st)
    st[5, 0] = 3.0
    assert start_problem(p, st) is None


def test_random_team_starts_keep_the_hard_core():
    with pytest.raises(ParameterError, match="game.n_pursuers = 16"):
        Params().with_overrides(["game.n_pursuers=16", "game.Rc_over_R0=0.3"])
    Params().with_overrides(["game.n_pursuers=16", "game.Rc_over_R0=0.19"])


def test_a_non_finite_end_is_not_reported(tmp_path, monkeypatch):
    """A game whose state became NaN (whatever the cause) fails in one line, writing nothing."""
    import hydrotheory.commands.simulate as sim

    real = sim.play_episode

    def nan_game(*a, **k):
        res = real(*a, **k)
        res.final_state[3] = np.nan
        res.trajectory[7:, 4] = np.nan        # x of the evader from decision 7 on
        return res

    monkeypatch.setattr(sim, "play_episode", nan_game)
    out = tmp_path / "t.csv"
    rc, err = run_cli("simulate", "--pursuer", "random", "--evader", "random", *UNEQUAL, "--init", "0,0,0,1,0,0",
                   "--trajectory", str(out))
    assert rc == 2 and len(err.strip().splitlines()) == 1
    assert "non-finite state of evader at decision 7" in err
    assert not out.exists()


def test_check_finite_end_names_the_swimmer():
    check_finite_end(np.zeros(9), 2, 1, 5)
    with pytest.raises(HydrotheoryError, match="p1 by decision 5"):
        check_finite_end([0, 0, 0, 0, np.inf, 0, 0, 0, 0], 2, 1, 5)


def _policy_file(path, xi):
    np.savez(path, format=np.array(POLICY_FORMAT), kind=np.array("softmax-linear"), xi=xi)
    return path


@pytest.mark.parametrize("xi, word", [
    (np.full((3, 13), 0.5 + 1e-3j), "real numbers"),
    (np.full((3, 13), np.nan), "finite"),
    (np.full((3, 13), -np.inf), "finite"),
    (np.full((3, 13), "1"), "real numbers"),
])
def test_a_policy_file_with_a_non_real_or_non_finite_weight_is_refused(tmp_path, xi, word):
    path = _policy_file(tmp_path / "p.npz", xi)
    with pytest.raises(PolicyFileError, match=word) as exc:
        load_policy(path)
    assert str(path) in str(exc.value)
    with pytest.raises(PolicyFileError, match=word):
        softmax_policy(xi)
    rc, err = run_cli("simulate", "--pursuer", str(path), "--evader", "random", "--episodes", "1", *UNEQUAL)
    assert rc == 2 and len(err.strip().splitlines()) == 1 and word in err


@pytest.mark.parametrize("weights", [[0.5, float("nan")], [True, False], [1.0, float("inf")]])
def test_a_mixture_with_a_non_real_or_non_finite_weight_is_refused(tmp_path, weights):
    path = tmp_path / "m.json"
    path.write_text(json.dumps({"format": MIXTURE_FORMAT, "policies": ["random", "straight"], "weights": weights}))
    with pytest.raises(PolicyFileError, match="weights") as exc:
        load_mixture(path)
    assert str(path) in str(exc.value)
