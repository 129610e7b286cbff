"""PettingZoo and Gymnasium environments: the official checkers, and the same physics as the game loop."""
import math
import subprocess
import sys
import warnings

import numpy as np
import pytest

pytest.importorskip("pettingzoo")
gym = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402
from pettingzoo.test import parallel_api_test, parallel_seed_test  # noqa: E402

from hydrotheory.sim.envs import MicroswimmerEnv, parallel_env  # noqa: E402
from hydrotheory.sim.game import play_episode  # noqa: E402
from hydrotheory.core.params import Params  # noqa: E402
from hydrotheory.agents.policies import pure_pursuit_policy, random_policy, sequence_policy  # noqa: E402

NOISY = Params().with_overrides(["game.D_r=0.05", "game.Tmax_over_T0=10"])
EXPECTED_GYM_WARNINGS = ("not having a spec",)   # the Box bounds are finite: no infinity warning


def test_pettingzoo_checkers_pass():
    parallel_api_test(parallel_env(), num_cycles=1000)
    parallel_seed_test(lambda: parallel_env(NOISY))


@pytest.mark.parametrize("role, opponent", [("pursuer", "random"), ("evader", "pure-pursuit:400"),
                                            ("evader", None)])
def test_gymnasium_checker_passes(role, opponent):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        if opponent is None:
            env = gym.make("hydrotheory/Evasion-v0")
            check_env(env.unwrapped)
        else:
            check_env(MicroswimmerEnv(role=role, opponent=opponent, params=NOISY))
    unexpected = [str(w.message) for w in caught if not any(e in str(w.message) for e in EXPECTED_GYM_WARNINGS)]
    assert unexpected == []


def _actions(seed, n):
    return np.random.default_rng(seed).integers(0, 3, size=n)


@pytest.mark.parametrize("role", ["pursuer", "evader"])
def test_gymnasium_episode_is_the_game_loop(role):
    """Fixed actions for the learner, a random opponent: same T and final state as play_episode."""
    env = MicroswimmerEnv(role=role, opponent=random_policy(), params=NOISY)
    for episode in range(3):
        acts = _actions(episode, NOISY.max_decisions)
        env.reset(seed=5) if episode == 0 else env.reset()
        for k, a in enumerate(acts):
            _, reward, term, trunc, info = env.step(int(a))
            assert reward == (-1.0 if role == "pursuer" else 1.0)
            if term or trunc:
                break
        seq = sequence_policy(acts)
        pol = (seq, random_policy()) if role == "pursuer" else (random_policy(), seq)
        ref = play_episode(NOISY, *pol, seed=5, episode=episode)
        assert (info["decisions"], info["captured"]) == (ref.T, ref.captured)
        assert np.array_equal(env.pair.s, ref.final_state)


@pytest.mark.parametrize("kind", ["mirroring", "tailgating", "pure-pursuit:20", "actions:0,+,-"])
def test_gymnasium_evader_plays_any_policy_kind_as_the_game_loop(kind):
    """An opponent given by its command-line KIND (the controllers included) plays the game of
    play_episode with the same policy."""
    from hydrotheory.agents.policies import parse_policy

    env = MicroswimmerEnv(role="evader", opponent=kind, params=NOISY)
    acts = _actions(3, NOISY.max_decisions)
    env.reset(seed=2)
    for a in acts:
        *_, term, trunc, info = env.step(int(a))
        if term or trunc:
            break
    ref = play_episode(NOISY, parse_policy(kind), sequence_policy(acts), seed=2, episode=0)
    assert (info["decisions"], info["captured"]) == (ref.T, ref.captured)
    assert np.array_equal(env.pair.s, ref.final_state)


def test_pettingzoo_episode_is_the_game_loop():
    env = parallel_env(NOISY)
    acts = {"pursuer": _actions(1, NOISY.max_decisions), "evader": _actions(2, NOISY.max_decisions)}
    env.reset(seed=9)
    returns = {"pursuer": 0.0, "evader": 0.0}
    k = 0
    while env.agents:
        _, rew, term, trunc, info = env.step({a: int(acts[a][k]) for a in env.agents})
        for a in rew:
            returns[a] += rew[a]
        k += 1
    ref = play_episode(NOISY, sequence_policy(acts["pursuer"]), sequence_policy(acts["evader"]), seed=9)
    assert k == ref.T and term["pursuer"] == ref.captured and trunc["evader"] == (not ref.captured)
    assert returns == {"pursuer": -ref.T, "evader": float(ref.T)}   # zero-sum, -T / +T
    assert np.array_equal(env.pair.s, ref.final_state)


def test_observations_are_the_papers_cues_and_features():
    """Raw cues against Eqs. (3)-(5) written from the paper; features against Table I's recursion."""
    p = Params()
    env = parallel_env(p)
    obs, _ = env.reset(seed=3, options={"init": [0.0, 0.0, 0.3, 0.4, -0.2, 2.0]})
    mu = p.features.mu
    for step in range(3):
        s = env.pair.s
        for agent, (io, isrc), D in (("pursuer", (0, 3), p.evader.D), ("evader", (3, 0), p.pursuer.D)):
            x_o, y_o, th_o = s[io:io + 3]
            x_s, y_s, th_s = s[isrc:isrc + 3]
            R = math.hypot(x_s - x_o, y_s - y_o)
            Phi = math.atan2(y_s - y_o, x_s - x_o) - th_o       # bearing of the source
            Theta = th_s - th_o                                  # relative heading
            omega, L, S = obs[agent][:3]
            assert omega == pytest.approx(2 * D / R**2 * math.sin(2 * Phi - 2 * Theta), rel=1e-9, abs=1e-12)
            assert L == pytest.approx(-D / R**2 * math.cos(4 * Phi - 2 * Theta), rel=1e-9, abs=1e-12)
            assert S == pytest.approx(-D / R**2 * math.sin(4 * Phi - 2 * Theta), rel=1e-9, abs=1e-12)
            g = math.atan2(S, L)
            F = obs[agent][3:]
            inst = [math.hypot(L, S), math.sin(g), math.cos(g), math.sin(2 * g), math.cos(2 * g), omega]
            assert F[:6] == pytest.approx(inst, rel=1e-12, abs=1e-14) and F[12] == 1.0
            expected_memory = inst if step == 0 else (1 - mu) * prev[agent][6:12] + mu * prev[agent][:6]
            assert F[6:12] == pytest.approx(expected_memory, rel=1e-12, abs=1e-14)
        prev = {a: obs[a][3:].copy() for a in obs}
        obs, *_ = env.step({"pursuer": 1, "evader": 2})


def test_reset_streams_follow_episode_index():
    env = MicroswimmerEnv(opponent=pure_pursuit_policy(10))
    first = [env.reset(seed=4)[0]] + [env.reset()[0] for _ in range(2)]
    again = env.reset(seed=4)[0]
    assert np.array_equal(first[0], again) and not np.array_equal(first[0], first[1])


def test_core_does_not_import_the_extras():
    code = ("import sys, hydrotheory.sim.game, hydrotheory.sweep.dask_sweep, hydrotheory.cli; "
            "bad = [m for m in ('pettingzoo', 'gymnasium', 'distributed') if m in sys.modules]; "
            "assert not bad, bad")
    subprocess.run([sys.executable, "-c", code], check=True)


@pytest.mark.parametrize("teams", [(2, 1), (1, 3), (3, 2)])
def test_team_environment_passes_the_checkers(teams):
    n_p, n_e = teams
    parallel_api_test(parallel_env(NOISY, n_pursuers=n_p, n_evaders=n_e), num_cycles=300)
    parallel_seed_test(lambda: parallel_env(NOISY, n_pursuers=n_p, n_evaders=n_e))


def test_team_environment_is_the_game_loop():
    """Fixed actions for 2 pursuers and 2 evaders: same capture times and states as play_game."""
    from hydrotheory.sim.game import episode_rng, game_of, play_game, team_start

    env = parallel_env(NOISY, n_pursuers=2, n_evaders=2)
    acts = {a: _actions(i, NOISY.max_decisions) for i, a in enumerate(env.possible_agents)}
    env.reset(seed=9)
    k, returns = 0, dict.fromkeys(env.possible_agents, 0.0)
    while env.agents:
        _, rew, term, trunc, _ = env.step({a: int(acts[a][k]) for a in env.agents})
        for a in rew:
            returns[a] += rew[a]
        k += 1
    rng = episode_rng(9, 0)
    game = game_of(NOISY, [sequence_policy(acts[a]) for a in env.possible_agents], n_pursuers=2)
    r = play_game(game, team_start(NOISY, 2, 2, rng), rng)
    T, capture_k = r.T, r.capture_k
    assert k == T and np.array_equal(env.pair.st.reshape(-1), r.final_state)
    assert returns["pursuer_0"] == returns["pursuer_1"] == -T
    for j, a in enumerate(("evader_0", "evader_1")):
        assert returns[a] == (capture_k[2 + j] if capture_k[2 + j] > 0 else T)


def test_observations_stay_within_the_box():
    env = parallel_env(NOISY, n_pursuers=2, n_evaders=2)
    env.reset(seed=1)
    while env.agents:
        obs, *_ = env.step({a: 1 for a in env.agents})
        for a, o in obs.items():
            assert env.observation_space(a).contains(o)


# --- render_mode="rgb_array": the swimmers over their flow -------------------------------------

#: Pursuer and evader of different speeds and dipoles (the evader a puller), so the frame is not symmetric.
UNEQUAL = Params().with_overrides(["pursuer.v=0.2", "pursuer.D=0.05", "evader.v=0.08", "evader.D=-0.02"])
START = [0.1, -0.2, 0.3, 0.7, 0.25, 2.0]


def _colour_at(frame, window, x, y):
    from hydrotheory.sim.envs.render import to_pixel

    r, c = to_pixel(window, x, y, frame.shape[1], frame.shape[0])
    return frame[r, c].astype(int)


def _is_red(rgb):
    return rgb[0] > 150 and rgb[0] > rgb[1] + 80 and rgb[0] > rgb[2] + 80


def _is_blue(rgb):
    return rgb[2] > 150 and rgb[2] > rgb[0] + 80 and rgb[2] > rgb[1] + 40


def _frame_of(start, params=UNEQUAL):
    env = MicroswimmerEnv(params=params, render_mode="rgb_array")
    env.reset(seed=0, options={"init": start})
    return env.render(), env._renderer.window


@pytest.mark.parametrize("overrides", [[], ["game.wall=plane"], ["arena.radius=1.6"]])
def test_rgb_array_frame_is_an_image_and_passes_the_checker(overrides):
    params = UNEQUAL.with_overrides(overrides)
    env = MicroswimmerEnv(params=params, render_mode="rgb_array")
    assert env.metadata["render_modes"] == ["rgb_array"] and env.metadata["render_fps"] > 0
    start = [0.1, 0.3, 0.3, 0.7, 0.55, 2.0]
    env.reset(seed=1, options={"init": start})
    for _ in range(3):
        env.step(1)
    frame = env.render()
    assert frame.shape == (480, 480, 3) and frame.dtype == np.uint8
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 50     # the flow shows, not a blank canvas
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        check_env(MicroswimmerEnv(params=params, render_mode="rgb_array"))


def test_swimmers_are_drawn_where_their_positions_map_and_swap_with_them():
    frame, window = _frame_of(START)
    (xp, yp), (xe, ye) = (START[0], START[1]), (START[3], START[4])
    assert window[0] < min(xp, xe) and max(xp, xe) < window[1] and window[2] < min(yp, ye) and max(yp, ye) < window[3]
    assert _is_red(_colour_at(frame, window, xp, yp)) and _is_blue(_colour_at(frame, window, xe, ye))
    swapped = START[3:] + START[:3]
    frame2, window2 = _frame_of(swapped)
    assert window2 == pytest.approx(window)     # the frame is centred on the pair, sized to its separation
    assert _is_blue(_colour_at(frame2, window, xp, yp)) and _is_red(_colour_at(frame2, window, xe, ye))


def test_the_frame_follows_the_pair():
    """Translating the pair translates the frame with it: the image (flow included) barely changes;
    a pair twice as far apart gets a frame twice as wide, the swimmers at the same pixels."""
    frame, window = _frame_of(START)
    shifted = [START[0] + 3.0, START[1] - 2.0, START[2], START[3] + 3.0, START[4] - 2.0, START[5]]
    frame2, window2 = _frame_of(shifted)
    assert window2 == pytest.approx((window[0] + 3.0, window[1] + 3.0, window[2] - 2.0, window[3] - 2.0))
    assert np.mean(np.abs(frame.astype(int) - frame2.astype(int))) < 1.0
    far = [START[0], START[1], START[2], 2 * START[3] - START[0], 2 * START[4] - START[1], START[5]]
    frame3, window3 = _frame_of(far)
    assert window3[1] - window3[0] == pytest.approx(2 * (window[1] - window[0]))
    assert _is_red(_colour_at(frame3, window3, far[0], far[1])) and _is_blue(_colour_at(frame3, window3, far[3], far[4]))


def test_frames_are_the_same_bytes_for_the_same_seed():
    def frames(seed):
        env = MicroswimmerEnv(opponent="pure-pursuit:20", role="evader", params=UNEQUAL, render_mode="rgb_array")
        env.reset(seed=seed)
        out = [env.render().tobytes()]
        for a in _actions(seed, 6):
            env.step(int(a))
        return out + [env.render().tobytes()]

    first = frames(3)
    assert first == frames(3) and first[0] != first[1] and first != frames(4)


def test_pettingzoo_renders_every_swimmer():
    params = UNEQUAL.with_overrides(["game.n_pursuers=2"])
    env = parallel_env(params, render_mode="rgb_array", n_pursuers=2, n_evaders=1)
    assert env.metadata["render_modes"] == ["rgb_array"] and env.metadata["render_fps"] > 0
    env.reset(seed=2)
    for _ in range(4):
        env.step({a: 2 for a in env.agents})
    frame, window = env.render(), env._renderer.window
    assert frame.shape == (480, 480, 3) and frame.dtype == np.uint8
    st = env.pair.st
    assert _is_red(_colour_at(frame, window, *st[0, :2])) and _is_red(_colour_at(frame, window, *st[1, :2]))
    assert _is_blue(_colour_at(frame, window, *st[2, :2]))
    again = parallel_env(params, render_mode="rgb_array", n_pursuers=2, n_evaders=1)
    again.reset(seed=2)
    for _ in range(4):
        again.step({a: 2 for a in again.agents})
    assert again.render().tobytes() == frame.tobytes()


def test_pettingzoo_pair_frame_matches_the_gymnasium_frame():
    env = parallel_env(UNEQUAL, render_mode="rgb_array")
    env.reset(seed=0, options={"init": START})
    frame, window = _frame_of(START)
    assert env.render().tobytes() == frame.tobytes()


def test_unknown_render_modes_are_refused_and_none_renders_nothing():
    from hydrotheory.core.errors import HydrotheoryError

    for make in (lambda m: MicroswimmerEnv(render_mode=m), lambda m: parallel_env(render_mode=m)):
        with pytest.raises(HydrotheoryError, match=r"render_mode must be None or one of \['rgb_array'\], got 'human'") as e:
            make("human")
        assert "\n" not in str(e.value)
        env = make(None)
        env.reset(seed=0)
        assert env.render() is None
    with pytest.raises(HydrotheoryError, match="before reset"):
        MicroswimmerEnv(render_mode="rgb_array").render()
    frame = gym.make("hydrotheory/Pursuit-v0", render_mode="rgb_array")
    frame.reset(seed=0)
    assert frame.render().shape == (480, 480, 3)


def test_environments_import_and_construct_without_matplotlib():
    code = ("import sys; from hydrotheory.sim.envs import MicroswimmerEnv, parallel_env; "
            "MicroswimmerEnv(render_mode='rgb_array').reset(seed=0); parallel_env(render_mode='rgb_array'); "
            "assert 'matplotlib' not in sys.modules")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_the_background_is_the_speed_of_the_superposed_dipole_flow():
    """One live source: |u| = |D| |cos(2 phi - 2 theta)| / r (Eq. A5); two: the vector sum (Stokes
    linearity), the second source's field written from the same formula."""
    from hydrotheory.sim.envs.render import flow_speed
    from hydrotheory.sim.envs.swimmers import Swimmers

    sw = Swimmers(UNEQUAL)
    st = np.array(START, dtype=float).reshape(2, 3)
    window = (-1.0, 1.5, -1.2, 1.3)
    xs, ys = np.linspace(window[0], window[1], 16), np.linspace(window[3], window[2], 16)
    X, Y = np.meshgrid(xs, ys)

    def dipole_u(i, Dk):
        dx, dy = X - st[i, 0], Y - st[i, 1]
        r, phi = np.hypot(dx, dy), np.arctan2(dy, dx)
        amp = Dk / r * np.cos(2 * phi - 2 * st[i, 2])
        return amp * np.cos(phi), amp * np.sin(phi)

    one = flow_speed(st, np.array([1, 0]), sw.game.table, (0.0, 0.0), window, n=16)
    assert np.allclose(one, np.hypot(*dipole_u(0, UNEQUAL.pursuer.D)), rtol=1e-12, atol=0)
    both = flow_speed(st, np.array([1, 1]), sw.game.table, (0.0, 0.0), window, n=16)
    (u0, v0), (u1, v1) = dipole_u(0, UNEQUAL.pursuer.D), dipole_u(1, UNEQUAL.evader.D)
    assert np.allclose(both, np.hypot(u0 + u1, v0 + v1), rtol=1e-12, atol=0)


def test_the_frame_ignores_the_callers_matplotlib_style():
    import matplotlib

    frame, _ = _frame_of(START)
    with matplotlib.rc_context({"figure.facecolor": "black", "font.family": "serif", "lines.antialiased": False}):
        again, _ = _frame_of(START)
    assert again.tobytes() == frame.tobytes()
