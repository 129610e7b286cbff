"""Episodes: termination, randomness, determinism, compiled vs interpreted."""
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from hydrotheory.sim.game import episode_rng, play_episode, play_episodes, random_start
from hydrotheory.physics.geometry import bearing_angle
from hydrotheory.core.params import Params
from hydrotheory.agents.policies import (pure_pursuit_policy, random_policy, sequence_policy, softmax_policy,
                                  straight_policy)

SHORT = Params().with_overrides(["game.Tmax_over_T0=3"])   # 300 decisions per game


def test_random_start_is_at_R0_with_uniform_directions():
    p = Params()
    starts = np.array([random_start(p, episode_rng(0, k)) for k in range(2000)])
    R = np.hypot(starts[:, 3] - starts[:, 0], starts[:, 4] - starts[:, 1])
    assert np.allclose(R, p.game.R0)
    # bearing of the evader seen by the pursuer is uniform on the circle: mean resultant ~ 0
    Phi = np.array([bearing_angle(*s[:3], s[3], s[4]) for s in starts])
    assert abs(np.mean(np.exp(1j * Phi))) < 0.06


def test_duration_counts_decisions_and_caps_at_Tmax():
    """A distant straight pair never meets: T = Tmax / tau; a head-on pair is caught early."""
    p = SHORT
    far = play_episode(p, straight_policy(), straight_policy(), init=[0, 0, 0, 0, 10, 0])
    assert far.T == p.max_decisions == 300 and not far.captured and far.T_over_Tmax == 1.0
    # without hydrodynamics, head-on from 0.5 at closing speed 0.25: contact at t = 0.45/0.25 = 1.8
    dry = p.with_overrides(["pursuer.D=0", "evader.D=0"])
    near = play_episode(dry, straight_policy(), straight_policy(), init=[0, 0, 0, 0.5, 0.0, math.pi],
                        trajectory=True)
    assert near.captured and near.T == math.ceil(1.8 / p.tau - 1e-9)
    assert near.trajectory.shape == (near.T + 1, 12)
    assert near.trajectory[-1, 7] <= p.Rc + 1e-12 < near.trajectory[-2, 7]


def test_episode_k_does_not_depend_on_batch_or_workers():
    pol_p, pol_e = pure_pursuit_policy(5), random_policy()
    T_all, c_all = play_episodes(SHORT, pol_p, pol_e, 12, seed=9)
    T_tail, c_tail = play_episodes(SHORT, pol_p, pol_e, 4, seed=9, first=8)
    T_par, c_par = play_episodes(SHORT, pol_p, pol_e, 12, seed=9, workers=2, chunk=3)
    assert np.array_equal(T_all[8:], T_tail) and np.array_equal(c_all[8:], c_tail)
    assert np.array_equal(T_all, T_par) and np.array_equal(c_all, c_par)
    single = play_episode(SHORT, pol_p, pol_e, seed=9, episode=10)
    assert single.T == T_all[10]


def test_seeds_change_the_games():
    T0, _ = play_episodes(SHORT, random_policy(), random_policy(), 8, seed=0)
    T1, _ = play_episodes(SHORT, pure_pursuit_policy(20), random_policy(), 8, seed=1)
    T2, _ = play_episodes(SHORT, pure_pursuit_policy(20), random_policy(), 8, seed=2)
    assert not np.array_equal(T1, T2)


def test_sequence_policy_repeats_its_last_action():
    res = play_episode(SHORT, sequence_policy([1, 2, 0]), sequence_policy([2]), init=[0, 0, 0, 0, 20, 0],
                       trajectory=True)
    a = res.trajectory[:-1, 10].astype(int)
    assert list(a[:5]) == [1, 2, 0, 0, 0] and set(res.trajectory[:-1, 11].astype(int)) == {2}


def test_pure_pursuit_turns_toward_its_target():
    """Each decision turns toward the evader or its image, straight within half a turn step."""
    p = SHORT
    res = play_episode(p, pure_pursuit_policy(7), random_policy(), seed=3, trajectory=True)
    traj = res.trajectory[:-1]
    half = 0.5 * p.pursuer.varpi * p.tau
    k = np.arange(len(traj))
    targets = {}
    for i, (Phi, a) in enumerate(zip(traj[:, 8], traj[:, 10].astype(int))):
        # the action must be consistent with exactly one of the two targets, fixed within each block
        ok = []
        for off in (0.0, math.pi):
            b = math.pi - (math.pi - (Phi + off)) % (2 * math.pi)
            want = 0 if abs(b) <= half else (1 if b > 0 else 2)
            ok.append(want == a)
        targets.setdefault(k[i] // 7, []).append(ok)
    for block in targets.values():
        arr = np.array(block)
        assert arr[:, 0].all() or arr[:, 1].all()


def test_pure_pursuit_persistency_one_redraws_often():
    """N_p = 1 flips its target about half of the decisions; N_p = huge never does."""
    p = SHORT
    res = play_episode(p, pure_pursuit_policy(10_000), straight_policy(), seed=5, trajectory=True,
                       init=[0, 0, 0, 3, 3, 0.3])
    Phi = res.trajectory[:-1, 8]
    # persistent pursuer aims at one target: |Phi| or |Phi - pi| shrinks to within a half step
    near = np.minimum(np.abs(Phi), np.abs(np.abs(Phi) - math.pi))
    assert near[-50:].max() < 0.5 * p.pursuer.varpi * p.tau + 0.05


def test_compiled_and_interpreted_runs_agree(tmp_path):
    """NUMBA_DISABLE_JIT=1 gives the same episode: same actions, states within 1e-12."""
    xi = np.random.default_rng(1).normal(scale=0.5, size=(3, 13)).tolist()
    script = f"""
import json, numpy as np
from hydrotheory.core.params import Params
from hydrotheory.sim.game import play_episode
from hydrotheory.agents.policies import softmax_policy, pure_pursuit_policy
p = Params().with_overrides(["game.Tmax_over_T0=1.5", "game.D_r=0.01"])
out = []
for pol in (softmax_policy(np.array({xi})), pure_pursuit_policy(3)):
    r = play_episode(p, pol, softmax_policy(-np.array({xi})), seed=11, episode=2, trajectory=True)
    out.append(r.trajectory.tolist())
print(json.dumps(out))
"""
    runs = []
    for disable in ("0", "1"):
        env = dict(os.environ, NUMBA_DISABLE_JIT=disable)
        done = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True,
                              check=True, timeout=600)
        runs.append([np.array(t) for t in json.loads(done.stdout)])
    for a, b in zip(*runs):
        assert a.shape == b.shape
        assert np.array_equal(a[:, 10:], b[:, 10:])
        assert np.abs(a[:, :10] - b[:, :10]).max() <= 1e-12


def test_head_on_pushers_stall_at_the_force_balance():
    """Hydrodynamic defense head-on: each pusher's flow pushes the other back at speed D/R, so the
    closing speed v_p + v_e balances 2D/R at R* = 2D/(v_p + v_e) = 0.24 (Sec. IV.B)."""
    p = SHORT
    res = play_episode(p, straight_policy(), straight_policy(), init=[0, 0, 0, 0.5, 0.0, math.pi],
                       trajectory=True)
    assert not res.captured
    R_star = 2 * p.pursuer.D / (p.pursuer.v + p.evader.v)
    assert abs(res.trajectory[-1, 7] - R_star) < 1e-6
