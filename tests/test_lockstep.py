"""The lockstep kernel (sim/lockstep.py) against the per-game step kernel: the same bits, game by game."""
import os
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as hs

from hydrotheory.agents.policies import (controller_policy, pure_pursuit_policy, random_policy, sequence_policy,
                                         softmax_policy, straight_policy)
from hydrotheory.core.params import Params
from hydrotheory.physics.dynamics import rk4_pair_series, rk4_pair_substep
from hydrotheory.sim.game import play_episode, play_episodes, play_lockstep
from hydrotheory.sim.lockstep import LANES, lanes_for, lockstep_enabled, lockstep_supported

#: 300 decisions per game; unequal speeds and dipoles (a pusher chasing a puller).
SHORT = Params().with_overrides(["game.Tmax_over_T0=3", "pursuer.v=0.5", "evader.v=0.1", "pursuer.D=0.05",
                                 "evader.D=-0.02", "pursuer.varpi=3.5"])
NOISY = SHORT.with_overrides(["game.D_r=0.05"])


def _softmax(seed, scale=0.3):
    return softmax_policy(scale * np.random.default_rng(seed).standard_normal((3, 13)))


POLICIES = {
    "random": (random_policy(), random_policy()),
    "softmax": (_softmax(1), _softmax(2)),
    "pursuit-persistency": (pure_pursuit_policy(7), random_policy()),
    "mixed": (pure_pursuit_policy(3), _softmax(4)),
    "sequence-straight": (sequence_policy([1, 2, 0, 0]), straight_policy()),
}


def _assert_same(params, pursuer, evader, episodes, seed, lanes, labels=True):
    got = play_lockstep(params, pursuer, evader, episodes, seed=seed, labels=labels, lanes=lanes)
    for j, k in enumerate(episodes):
        ref = play_episode(params, pursuer, evader, seed=seed, episode=int(k), labels=labels)
        assert (got.T[j], bool(got.captured[j])) == (ref.T, ref.captured), k
        assert got.final[j].tobytes() == ref.final_state.tobytes(), k
        if labels:
            assert got.labels[j] == ref.labels, k
    return got


def test_series_substep_is_rk4_pair_substep_where_it_says_so():
    """rk4_pair_series reports ok exactly when every turn stays in the series' range, and is then
    the same bits as rk4_pair_substep."""
    rng = np.random.default_rng(0)
    seen = {True: 0, False: 0}
    for _ in range(400):
        x = rng.uniform(-1, 1, 4) * rng.choice([0.05, 1.0])
        t0, t1 = rng.uniform(-7, 7, 2)
        q = (x[0], x[1], t0, np.cos(t0), np.sin(t0), x[2], x[3], t1, np.cos(t1), np.sin(t1))
        sw = (rng.uniform(0, 1), rng.uniform(-1, 1), 0, rng.uniform(0, 1), rng.uniform(-1, 1), 0)
        Om0, Om1, h = rng.choice([-3.0, 0.0, 3.0]), rng.choice([-300.0, 0.0, 3.0]), rng.choice([0.0025, 0.01])
        got, ok = rk4_pair_series(q, sw, Om0, Om1, h)
        seen[bool(ok)] += 1
        if ok:
            assert np.array(got).tobytes() == np.array(rk4_pair_substep(q, sw, Om0, Om1, h)).tobytes()
    assert seen[True] > 50 and seen[False] > 10


@pytest.mark.parametrize("name", sorted(POLICIES))
@pytest.mark.parametrize("params", [SHORT, NOISY], ids=["D_r=0", "D_r>0"])
def test_lockstep_is_the_per_game_path(name, params):
    """T, capture, final state and labels of every game; 5 lanes for 23 games, so that lanes are
    refilled and, at the end, compacted."""
    pursuer, evader = POLICIES[name]
    got = _assert_same(params, pursuer, evader, np.arange(23), seed=11, lanes=5)
    assert got.captured.any() or name == "sequence-straight"   # captures end games mid-decision


def test_lockstep_redoes_large_turns_and_refined_lanes():
    """Without adaptive substeps a near-contact lane turns by more than the series covers (redone
    by rk4_pair_substep); with them, refined lanes take the step kernel's own path."""
    fixed = SHORT.with_overrides(["game.adaptive=false", "pursuer.D=1.5", "evader.D=-1.0", "game.D_r=0.02"])
    _assert_same(fixed, pure_pursuit_policy(2), random_policy(), np.arange(12), seed=5, lanes=4)
    _assert_same(SHORT.with_overrides(["game.substeps=1"]), pure_pursuit_policy(1), random_policy(), np.arange(12),
                 seed=6, lanes=3)


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(v_p=hs.floats(0.05, 0.3), v_e=hs.floats(0.05, 0.2), D_p=hs.floats(-0.1, 0.1), D_e=hs.floats(-0.1, 0.1),
       D_r=hs.sampled_from([0.0, 0.01, 0.3]), substeps=hs.integers(1, 6), seed=hs.integers(0, 2**31),
       lanes=hs.integers(1, 9))
def test_lockstep_is_the_per_game_path_for_drawn_swimmers(v_p, v_e, D_p, D_e, D_r, substeps, seed, lanes):
    params = Params().with_overrides([
        "game.Tmax_over_T0=2", f"pursuer.v={v_p!r}", f"evader.v={v_e!r}", f"pursuer.D={D_p!r}",
        f"evader.D={D_e!r}", f"game.D_r={D_r!r}", f"game.substeps={substeps}"])
    _assert_same(params, pure_pursuit_policy(4), _softmax(seed % 7), np.arange(6) + seed % 1000, seed, lanes)


def test_play_episodes_takes_lockstep_for_the_pair_and_falls_back_otherwise():
    pair = [random_policy(), random_policy()]
    assert lockstep_supported(SHORT, pair)
    assert not lockstep_supported(SHORT.with_overrides(["game.n_evaders=2"]), pair)
    assert not lockstep_supported(SHORT.with_overrides(["game.wall=plane"]), pair)
    assert not lockstep_supported(SHORT.with_overrides(["pursuer.B=0.5"]), pair)
    assert not lockstep_supported(SHORT, [controller_policy(0, [0.3]), random_policy()])
    for params in (SHORT, SHORT.with_overrides(["game.n_evaders=2"])):
        on = play_episodes(params, *pair, 9, seed=2, first=3, labels=True, lockstep=True, chunk=4)
        off = play_episodes(params, *pair, 9, seed=2, first=3, labels=True, lockstep=False)
        assert all(np.array_equal(a, b) for a, b in zip(on, off))
    on = play_episodes(NOISY, *POLICIES["mixed"], 7, seed=4, workers=2, chunk=2)
    off = play_episodes(NOISY, *POLICIES["mixed"], 7, seed=4, lockstep=False)
    assert all(np.array_equal(a, b) for a, b in zip(on, off))


def test_the_switch_is_the_environment(monkeypatch):
    monkeypatch.setenv("HYDROTHEORY_LOCKSTEP", "0")
    assert not lockstep_enabled()
    monkeypatch.setenv("HYDROTHEORY_LOCKSTEP", "1")
    assert lockstep_enabled()


def test_simulate_writes_the_same_csv_with_lockstep_on_and_off(tmp_path):
    out = {}
    for flag in ("1", "0"):
        path = tmp_path / f"games-{flag}.csv"
        env = dict(os.environ, HYDROTHEORY_LOCKSTEP=flag)
        subprocess.run([sys.executable, "-m", "hydrotheory.cli", "simulate", "--pursuer", "pure-pursuit:5",
                        "--evader", "random", "--episodes", "40", "--seed", "3", "--workers", "1", "--out",
                        str(path), "--set", "game.Tmax_over_T0=4", "--set", "game.D_r=0.01"],
                       check=True, env=env, capture_output=True)
        out[flag] = path.read_bytes()
    assert out["1"] == out["0"] and out["1"].count(b"\n") == 41


def test_long_games_take_fewer_lanes():
    """The lanes' row buffers stay within the budget: long games fall back towards one lane."""
    assert lanes_for(0) == lanes_for(5001) == LANES
    assert lanes_for(10**6) == 1 and 1 < lanes_for(10**5) < LANES
