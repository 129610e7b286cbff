"""The learner in the game: same game loop as the foundation, learning beyond noise, determinism, phases."""
import dataclasses

import numpy as np
import pytest

from hydrotheory.learning import runs
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.agents.policies import SOFTMAX, Policy
from hydrotheory.sim.game import TRAJECTORY_COLUMNS, game_of, play_episodes, random_start, run_episode
from hydrotheory.learning.nac import hyper_array
from hydrotheory.core.params import LearnerParams, Params
from hydrotheory.agents.policies import random_policy, softmax_policy
from hydrotheory.learning.phases import train_run
from hydrotheory.learning.training import (LearnerState, episode_stream, feature_scale, learn_episode, learners_of,
                                          one_side, train_learner)

SHORT = Params().with_overrides(["game.Tmax_over_T0=4"])          # 400 decisions per game


@pytest.mark.parametrize("learner_is_pursuer", [True, False])
@pytest.mark.parametrize("opponent", ["random", "softmax"])
def test_frozen_learner_plays_the_foundation_game(learner_is_pursuer, opponent):
    """With every step size 0 the learning loop is run_episode: same stream use, same trajectory, same T."""
    p = dataclasses.replace(SHORT, learner=LearnerParams(alpha_critic=0, alpha_advantage=0, alpha_actor=0))
    rng0 = np.random.default_rng(4)
    c = feature_scale(p)
    xi_scaled = rng0.normal(size=(3, 13)) * 0.5
    learner = softmax_policy(xi_scaled * c)                     # the same policy on the raw features
    opp = random_policy() if opponent == "random" else softmax_policy(rng0.normal(size=(3, 13)) * 0.3)
    n = p.max_decisions
    seat = Policy(SOFTMAX)
    learn_game = game_of(p, [seat, opp] if learner_is_pursuer else [opp, seat])
    needs = learn_game.needs.copy()
    me = 0 if learner_is_pursuer else 1
    needs[me] = False
    for k in range(4):
        trajs = []
        for loop in ("learn", "game"):
            rng = episode_stream(9, (0, 1, k))
            st = random_start(p, rng).reshape(2, 3)
            traj = np.zeros((n + 1, len(TRAJECTORY_COLUMNS)))
            if loop == "learn":
                xi, v, w = xi_scaled.copy(), np.zeros(13), np.zeros((3, 13))
                g = learn_game
                lr = learners_of([me], [me], c, hyper_array(p.learner))
                sides = one_side(me, xi, v, w)
                T, cap = learn_episode(st, g.table, g.consts, g.seats, needs, g.mu, n, lr, sides, rng, traj)
                assert np.array_equal(sides.xi[me], xi_scaled)
            else:
                g = game_of(p, [learner, opp] if learner_is_pursuer else [opp, learner])
                T, cap = run_episode(st, g.table, g.consts, g.seats, g.needs, g.mu, n, rng, traj,
                                     np.full(2, -1))
            trajs.append((T, cap, traj[:T + 1]))
        assert trajs[0][:2] == trajs[1][:2]
        np.testing.assert_array_equal(trajs[0][2], trajs[1][2])


@pytest.mark.slow
def test_short_training_beats_the_uniform_pursuer_beyond_noise():
    p = Params()
    res = train_learner(p, "pursuer", random_policy(), 200, seed=5)
    n = 200
    T_l, _ = play_episodes(p, res.policy, random_policy(), n, seed=77)
    T_u, _ = play_episodes(p, random_policy(), random_policy(), n, seed=77)
    x_l, x_u = T_l / p.max_decisions, T_u / p.max_decisions
    margin = 4.0 * np.sqrt(x_l.var(ddof=1) / n + x_u.var(ddof=1) / n)
    assert x_l.mean() + margin < x_u.mean(), (x_l.mean(), x_u.mean(), margin)
    # the saved raw-feature weights are the policy that was played on scaled features
    np.testing.assert_array_equal(res.xi, res.state.xi * feature_scale(p))


def test_train_learner_is_deterministic_and_seed_dependent():
    a = train_learner(SHORT, "evader", random_policy(), 30, seed=2)
    b = train_learner(SHORT, "evader", random_policy(), 30, seed=2)
    c = train_learner(SHORT, "evader", random_policy(), 30, seed=3)
    assert a.xi.tobytes() == b.xi.tobytes() and a.critic.tobytes() == b.critic.tobytes()
    assert np.array_equal(a.T, b.T) and not np.array_equal(a.T, c.T)


def test_state_round_trips_through_raw_weights():
    p = Params()
    c = feature_scale(p)
    st = LearnerState(np.random.default_rng(0).normal(size=(3, 13)), np.ones(13), np.zeros((3, 13)))
    back = LearnerState.from_raw(st.xi * c, st.v * c, st.w * c, scale=c)
    assert back.xi.tobytes() == st.xi.tobytes() and back.v.tobytes() == st.v.tobytes()


def test_bad_role_and_episode_count_are_refused():
    with pytest.raises(HydrotheoryError, match="pursuer' or 'evader"):
        train_learner(SHORT, "referee", random_policy(), 1)
    with pytest.raises(HydrotheoryError, match="episodes"):
        train_learner(SHORT, "pursuer", random_policy(), -1)


def _files(d):
    return {str(p.relative_to(d)): p.read_bytes() for p in sorted(d.rglob("*"))
            if p.is_file() and p.name not in ("manifest.json", "run.lock")}


PLAN = dict(episodes_per_phase=24, checkpoint_every=10, trajectory_every=10, trajectory_last=2, progress=False)


def test_run_is_byte_identical_under_a_seed_and_differs_across_seeds(tmp_path):
    a = train_run(SHORT, tmp_path / "a", seed=3, phases=2, **PLAN)
    b = train_run(SHORT, tmp_path / "b", seed=3, phases=2, **PLAN)
    c = train_run(SHORT, tmp_path / "c", seed=4, phases=2, **PLAN)
    fa, fb, fc = _files(a), _files(b), _files(c)
    assert fa == fb
    assert fa["episodes.parquet"] != fc["episodes.parquet"]
    assert {"policies/phase01_pursuer.npz", "policies/phase02_evader.npz", "checkpoint.npz",
            "trajectories/phase01_00000.npz", "trajectories/phase02_00020.npz"} <= set(fa)


def test_phases_alternate_and_freeze_the_opponent(tmp_path):
    d = train_run(SHORT, tmp_path / "r", seed=1, phases=3, **PLAN)
    data = runs.load_run(d)
    pol = {k: v.xi for k, v in data.policies.items()}
    assert np.all(pol[(1, "evader")] == 0)                       # the evader is still uniform after phase 1
    assert np.any(pol[(1, "pursuer")] != 0)
    assert np.array_equal(pol[(2, "pursuer")], pol[(1, "pursuer")])   # frozen while the evader learns
    assert np.any(pol[(2, "evader")] != 0)
    assert np.array_equal(pol[(3, "evader")], pol[(2, "evader")])
    ep = data.episodes
    assert list(ep.groupby("phase")["learner"].first()) == ["pursuer", "evader", "pursuer"]
    assert list(ep.columns) == list(runs.EPISODE_COLUMNS)
    assert len(ep) == 3 * 24 and set(ep.episode) == set(range(24))
    np.testing.assert_allclose(ep.T_over_Tmax, ep["T"] / SHORT.max_decisions)


def test_growing_phases_on_resume_equals_a_longer_run(tmp_path):
    full = train_run(SHORT, tmp_path / "full", seed=6, phases=2, **PLAN)
    part = train_run(SHORT, tmp_path / "part", seed=6, phases=1, **PLAN)
    train_run(SHORT, part, seed=6, phases=2, resume=True, **PLAN)
    assert _files(full) == _files(part)
    assert len(runs.read_manifest(part)["resumed"]) == 1


def test_compiled_and_interpreted_learning_give_the_same_numbers():
    """DESIGN: the compiled path also runs with NUMBA_DISABLE_JIT=1 and gives the same numbers."""
    import os
    import subprocess
    import sys

    code = ("import numpy as np; from hydrotheory.core.params import Params; "
            "from hydrotheory.agents.policies import softmax_policy; from hydrotheory.learning.training import train_learner; "
            "p = Params().with_overrides(['game.Tmax_over_T0=1']); "
            "opp = softmax_policy(np.random.default_rng(1).normal(size=(3, 13)) * 0.3); "
            "r = train_learner(p, 'evader', opp, 4, seed=3); "
            "print(r.xi.tobytes().hex(), r.critic.tobytes().hex(), list(r.T))")
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    plain = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300)
    assert plain.returncode == 0, plain.stderr
    p = Params().with_overrides(["game.Tmax_over_T0=1"])
    opp = softmax_policy(np.random.default_rng(1).normal(size=(3, 13)) * 0.3)
    r = train_learner(p, "evader", opp, 4, seed=3)
    assert plain.stdout.split()[0] == r.xi.tobytes().hex()
    assert plain.stdout.split()[1] == r.critic.tobytes().hex()


def test_actor_stays_in_the_projection_box():
    """learner.xi_bound is Bhatnagar's projection Gamma: the played weights never leave the box."""
    p = Params()
    boxed = train_learner(dataclasses.replace(p, learner=dataclasses.replace(p.learner, xi_bound=0.5)),
                          "pursuer", random_policy(), 60, seed=1)
    free = train_learner(dataclasses.replace(p, learner=dataclasses.replace(p.learner, xi_bound=0.0)),
                         "pursuer", random_policy(), 60, seed=1)
    assert np.abs(boxed.state.xi).max() == 0.5
    assert np.abs(free.state.xi).max() > 0.5
