"""Several swimmers on the one step kernel: against solve_ivp, label permutations, straight lines
without flows, and the removal of a captured evader's flow."""
import math

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

from hydrotheory.agents.policies import random_policy, sequence_policy, straight_policy
from hydrotheory.core.params import Params
from hydrotheory.sim.game import episode_rng, game_of, play_game, team_start
from hydrotheory.symbolic import motion

UNEQUAL = Params().with_overrides(["pursuer.D=0.05", "evader.D=0.02", "pursuer.varpi=2.5",
                                   "game.Tmax_over_T0=2"])


def _actions(seed, n):
    return np.repeat(np.random.default_rng(seed).integers(0, 3, n // 10 + 1), 10)[:n]


def test_three_swimmers_match_solve_ivp():
    """Two pursuers and an evader with fixed actions: DOP853 at rtol 1e-11 on the sympy rates."""
    p = UNEQUAL
    n_dec = 150
    acts = [_actions(s, n_dec) for s in (1, 2, 3)]
    game = game_of(p, [sequence_policy(a) for a in acts], n_pursuers=2)
    start = np.array([[0.0, 0.0, 0.3], [1.2, -0.4, 2.0], [0.5, 0.6, -1.0]])
    r = play_game(game, start, np.random.default_rng(0), trajectory=True)
    T, cap, traj = r.T, r.captured, r.trajectory
    assert not cap
    syms = motion.swimmer_symbols(3)
    f = sp.lambdify([s for row in syms for s in row], [e for r in motion.swimmer_rates(3, syms) for e in r], "math")
    table = game.table
    y = start.reshape(-1).copy()
    worst = 0.0
    for k in range(min(T, n_dec)):
        om = [table[i, 1] * (0, 1, -1)[acts[i][k]] for i in range(3)]

        def rhs(t, z):
            return f(*[v for i in range(3) for v in (z[3 * i], z[3 * i + 1], z[3 * i + 2], table[i, 0],
                                                      table[i, 2], om[i], table[i, 5])])
        y = solve_ivp(rhs, (0, p.tau), y, method="DOP853", rtol=1e-11, atol=1e-12).y[:, -1]
        worst = max(worst, np.abs(y - traj[k + 1, 1:10]).max())
    assert worst <= 1e-6, worst


def test_exchanging_two_identical_pursuers_permutes_the_trajectory():
    p = UNEQUAL
    a, b, e = _actions(4, 200), _actions(5, 200), _actions(6, 200)
    start = team_start(p, 2, 1, episode_rng(3, 0))
    g1 = game_of(p, [sequence_policy(a), sequence_policy(b), sequence_policy(e)], n_pursuers=2)
    g2 = game_of(p, [sequence_policy(b), sequence_policy(a), sequence_policy(e)], n_pursuers=2)
    r1 = play_game(g1, start, np.random.default_rng(0), trajectory=True)
    r2 = play_game(g2, start[[1, 0, 2]], np.random.default_rng(0), trajectory=True)
    assert r1.T == r2.T
    t1, t2 = r1.trajectory, r2.trajectory
    assert np.array_equal(t1[:, 1:4], t2[:, 4:7]) and np.array_equal(t1[:, 4:7], t2[:, 1:4])
    assert np.array_equal(t1[:, 7:10], t2[:, 7:10])


def test_without_flows_straight_swimmers_go_straight():
    p = UNEQUAL.with_overrides(["pursuer.D=0", "evader.D=0"])
    start = team_start(p, 2, 3, episode_rng(1, 0))
    game = game_of(p, [straight_policy()] * 5, n_pursuers=2)
    r = play_game(game, start, np.random.default_rng(0), trajectory=True)
    T, traj = r.T, r.trajectory
    t = traj[:, 0]
    for i in range(5):
        v = game.table[i, 0]
        th = start[i, 2]
        assert np.allclose(traj[:, 1 + 3 * i], start[i, 0] + v * t * math.cos(th), atol=1e-12)
        assert np.allclose(traj[:, 2 + 3 * i], start[i, 1] + v * t * math.sin(th), atol=1e-12)
        assert np.allclose(traj[:, 3 + 3 * i], th, atol=0)


def test_a_captured_evader_stops_and_its_flow_is_gone():
    """After evader 1 is caught, the pursuer and evader 2 move exactly as in a two-swimmer game
    started from that moment; the caught evader stays where it was caught."""
    p = UNEQUAL
    acts = [_actions(7, 200), _actions(8, 200)]
    start3 = np.array([[0.0, 0.0, 0.0], [0.0, 0.1, 0.0], [0.9, 0.5, 2.0]])   # side by side: flows attract
    g3 = game_of(p, [sequence_policy(acts[0]), straight_policy(), sequence_policy(acts[1])], n_pursuers=1)
    r3 = play_game(g3, start3, np.random.default_rng(0), trajectory=True)
    T3, cap3, t3 = r3.T, r3.capture_k, r3.trajectory
    c = int(cap3[1])
    assert 0 < c < T3 and cap3[2] in (-1, T3)
    assert np.all(t3[c:, 4:7] == t3[c, 4:7])
    g2 = game_of(p.with_overrides([f"game.Tmax_over_T0={(T3 - c) * p.game.tau_over_T0}"]),
                 [sequence_policy(acts[0][c:]), sequence_policy(acts[1][c:])], n_pursuers=1)
    r2 = play_game(g2, t3[c, [1, 2, 3, 7, 8, 9]], np.random.default_rng(0), trajectory=True)
    T2, t2 = r2.T, r2.trajectory
    assert T2 == T3 - c
    assert np.array_equal(t3[c:, [1, 2, 3, 7, 8, 9]], t2[:, 1:7])


def test_teammates_heading_into_each_other_stay_a_body_length_apart():
    """Two puller pursuers swimming head-on (pullers draw each other in; pushers would swerve): the
    hard core keeps their centres at least Rc apart at every decision, so they meet and the game
    stays finite (the point dipole would diverge at contact)."""
    p = UNEQUAL.with_overrides(["game.Tmax_over_T0=3", "pursuer.D=-0.05"])
    game = game_of(p, [straight_policy(), straight_policy(), straight_policy()], n_pursuers=2)
    start = np.array([[-0.3, 0.0, 0.0], [0.3, 0.0, math.pi], [0.0, 2.0, 0.5]])
    r = play_game(game, start, np.random.default_rng(0), trajectory=True)
    T, cap, traj = r.T, r.captured, r.trajectory
    gap = np.hypot(traj[:, 4] - traj[:, 1], traj[:, 5] - traj[:, 2])
    assert gap.min() >= p.Rc * (1 - 1e-9)
    assert gap.min() <= 1.01 * p.Rc                 # they did meet: the rule was exercised
    assert np.all(np.isfinite(traj))


def test_free_swimmers_of_one_team_never_overlap_in_random_games():
    """Four random pursuers and one evader: no two pursuers closer than Rc at any decision."""
    p = UNEQUAL.with_overrides(["game.Tmax_over_T0=10", "game.n_pursuers=4"])
    rng = episode_rng(5, 0)
    game = game_of(p, [random_policy()] * 5, n_pursuers=4)
    r = play_game(game, team_start(p, 4, 1, rng), rng, trajectory=True)
    T, cap, traj = r.T, r.captured, r.trajectory
    xy = traj[:, 1:13].reshape(len(traj), 4, 3)[:, :, :2]
    gaps = [np.hypot(*(xy[:, i] - xy[:, j]).T).min() for i in range(4) for j in range(i + 1, 4)]
    assert min(gaps) >= p.Rc * (1 - 1e-9)


def _reference_error(p, start, acts, n_pursuers, n_dec):
    """Largest difference to DOP853 (rtol 1e-11) on the sympy rates over n_dec decisions, and the
    smallest separation of any two swimmers met in the reference."""
    n = start.shape[0]
    game = game_of(p, [sequence_policy(a) for a in acts], n_pursuers=n_pursuers)
    r = play_game(game, start, np.random.default_rng(0), trajectory=True)
    assert r.T >= n_dec and not r.captured
    syms = motion.swimmer_symbols(n)
    f = sp.lambdify([s for row in syms for s in row], [e for q in motion.swimmer_rates(n, syms) for e in q], "math")
    table = game.table
    y = start.reshape(-1).copy()
    worst, closest = 0.0, math.inf
    for k in range(n_dec):
        om = [table[i, 1] * (0, 1, -1)[acts[i][k]] for i in range(n)]

        def rhs(t, z):
            return f(*[v for i in range(n) for v in (z[3 * i], z[3 * i + 1], z[3 * i + 2], table[i, 0],
                                                      table[i, 2], om[i], table[i, 5])])
        y = solve_ivp(rhs, (0, p.tau), y, method="DOP853", rtol=1e-11, atol=1e-12).y[:, -1]
        worst = max(worst, np.abs(y - r.trajectory[k + 1, 1:1 + 3 * n]).max())
        xy = y.reshape(n, 3)[:, :2]
        closest = min(closest, min(math.dist(xy[i], xy[j]) for i in range(n) for j in range(i + 1, n)))
    return worst, closest


def test_teammates_four_radii_apart_match_solve_ivp():
    """Two pursuers and two evaders, each team side by side 4 Rc apart (their mutual flows turn
    them at ~D/r^2, the fastest time scale of the game), opponents 0.6 R0 away: the per-pair
    substeps keep the 1e-6 of the three-swimmer test, and the fixed minimum does not."""
    p = UNEQUAL
    gap = 4.0 * p.Rc
    start = np.array([[0.0, 0.0, 0.0], [0.0, gap, 0.3], [0.6, 0.02, 2.0], [0.6, 0.02 + gap, 2.3]])
    n_dec = 15
    acts = [_actions(s, n_dec) for s in (7, 8, 9, 10)]
    worst, closest = _reference_error(p, start, acts, 2, n_dec)
    assert closest > 1.2 * p.Rc                # no contact: the hard core never acts
    assert worst <= 1e-6, worst
    coarse, _ = _reference_error(p.with_overrides(["game.adaptive=false"]), start, acts, 2, n_dec)
    assert coarse > 1e-5, coarse               # the test tells refined from unrefined substeps


@pytest.mark.parametrize("sets", [["game.n_pursuers=2", "game.n_evaders=4", "game.Rc_over_R0=0.2"],
                                  ["game.n_pursuers=3", "game.n_evaders=3", "game.Rc_over_R0=0.2"]])
def test_every_random_team_start_keeps_every_two_swimmers_rc_apart(sets):
    """The games' own starts (not only the redraw rule): many first draws of these teams put two
    swimmers within Rc, yet no start the game plays does."""
    p = Params().with_overrides(sets)
    n_p, n_e = p.game.n_pursuers, p.game.n_evaders
    for k in range(150):
        st = team_start(p, n_p, n_e, episode_rng(11, k))
        gaps = [np.hypot(*(st[i, :2] - st[j, :2])) for i in range(n_p + n_e) for j in range(i)]
        assert min(gaps) >= p.Rc, (k, min(gaps))
