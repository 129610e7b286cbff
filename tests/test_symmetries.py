"""Invariances of the sensed gradients and of the whole game."""
import math

import numpy as np
from hypothesis import given, settings, strategies as st

from conftest import pair_stepper
from hydrotheory.physics.dipole import dipole_gradient, dipole_velocity, dipole_vorticity
from hydrotheory.sim.game import play_episode
from hydrotheory.physics.geometry import bearing_angle, relative_heading
from hydrotheory.core.params import Params
from hydrotheory.agents.policies import sequence_policy, softmax_policy
from hydrotheory.physics.sensing import frame_cues, observables

angle = st.floats(-math.pi, math.pi)
coord = st.floats(-3, 3)
dist = st.floats(0.05, 3.0)
strength = st.floats(-0.3, 0.3)


def _rotate(x, y, a):
    return math.cos(a) * x - math.sin(a) * y, math.sin(a) * x + math.cos(a) * y


def _sensed(xo, yo, to, xs, ys, ts, D):
    return np.array(frame_cues(xo, yo, to, xs, ys, ts, D))


def _same(a, b):
    """Equal up to rounding relative to the size of the gradient."""
    scale = max(np.abs(a).max(), 1e-300)
    return np.allclose(a, b, rtol=0, atol=1e-10 * scale)


@given(coord, coord, angle, dist, angle, angle, strength, angle, coord, coord)
@settings(max_examples=200, deadline=None)
def test_cues_invariant_under_rigid_motion(xo, yo, to, R, phi, ts, D, a, bx, by):
    """Rotating and translating observer and source leaves (omega, L, S) unchanged."""
    xs, ys = xo + R * math.cos(phi), yo + R * math.sin(phi)
    base = _sensed(xo, yo, to, xs, ys, ts, D)
    xo2, yo2 = _rotate(xo, yo, a)
    xs2, ys2 = _rotate(xs, ys, a)
    moved = _sensed(xo2 + bx, yo2 + by, to + a, xs2 + bx, ys2 + by, ts + a, D)
    assert _same(base, moved)


@given(coord, coord, angle, dist, angle, angle, strength)
@settings(max_examples=200, deadline=None)
def test_fore_aft_and_bearing_flips_leave_gradients_unchanged(xo, yo, to, R, phi, ts, D):
    """Nematic dipole: theta_src -> theta_src + pi, or the source moved to Phi + pi (Sec. II.C)."""
    xs, ys = xo + R * math.cos(phi), yo + R * math.sin(phi)
    base = _sensed(xo, yo, to, xs, ys, ts, D)
    fore_aft = _sensed(xo, yo, to, xs, ys, ts + math.pi, D)
    xs_img, ys_img = xo - R * math.cos(phi), yo - R * math.sin(phi)   # bearing flip
    flipped = _sensed(xo, yo, to, xs_img, ys_img, ts, D)
    assert _same(base, fore_aft)
    assert _same(base, flipped)


@given(coord, coord, angle, dist, angle, angle, st.floats(0.001, 0.3))
@settings(max_examples=200, deadline=None)
def test_cues_follow_eqs_3_to_5(xo, yo, to, R, phi, ts, D):
    """The kernel's (omega, L, S) equal Eqs. (3)-(5) written with the bearing and relative heading."""
    xs, ys = xo + R * math.cos(phi), yo + R * math.sin(phi)
    w, L, S = frame_cues(xo, yo, to, xs, ys, ts, D)
    Phi = bearing_angle(xo, yo, to, xs, ys)
    Theta = relative_heading(to, ts)
    tol = 1e-10 * D / R**2
    assert math.isclose(w, 2 * D / R**2 * math.sin(2 * Phi - 2 * Theta), rel_tol=0, abs_tol=2 * tol)
    assert math.isclose(L, -D / R**2 * math.cos(4 * Phi - 2 * Theta), rel_tol=0, abs_tol=tol)
    assert math.isclose(S, -D / R**2 * math.sin(4 * Phi - 2 * Theta), rel_tol=0, abs_tol=tol)
    _, Rhat, gamma = observables(w, L, S)
    assert math.isclose(Rhat, D / R**2, rel_tol=1e-9)
    # convention: gamma = 4 Phi - 2 Theta + pi (mod 2 pi) for a pusher
    d = (gamma - (4 * Phi - 2 * Theta + math.pi)) % (2 * math.pi)
    assert min(d, 2 * math.pi - d) < 1e-6


@given(dist, angle, angle, st.floats(-3, 3))
@settings(max_examples=200, deadline=None)
def test_no_nan_down_to_contact(R, phi, theta, scale):
    """Fields finite for separations down to Rc and |D| up to ten times the paper's."""
    Rc = Params().Rc
    r = max(R, Rc)
    D = 0.3 * scale / 3
    dx, dy = r * math.cos(phi), r * math.sin(phi)
    vals = dipole_velocity(dx, dy, theta, D) + (dipole_vorticity(dx, dy, theta, D),) + \
        dipole_gradient(dx, dy, theta, D) + frame_cues(0.0, 0.0, theta, dx, dy, theta + 1.0, D)
    assert all(math.isfinite(v) for v in vals)


SHORT_UNEQUAL = Params().with_overrides(["game.Tmax_over_T0=3", "pursuer.D=0.05", "evader.D=0.02",
                                          "pursuer.varpi=2.5"])
# starts away from contact: closer in, the near-contact dynamics amplify rounding (a rigid motion
# changes the last bits) faster than any fixed tolerance allows
start = st.tuples(coord, coord, angle, st.floats(0.5, 3.0), angle, angle)
COMPARED = 60   # decisions compared


def _state(x, y, th_p, R, phi, th_e):
    return np.array([x, y, th_p, x + R * math.cos(phi), y + R * math.sin(phi), th_e])


def _moved(s0, a, bx, by):
    x1, y1 = _rotate(s0[0], s0[1], a)
    x2, y2 = _rotate(s0[3], s0[4], a)
    return np.array([x1 + bx, y1 + by, s0[2] + a, x2 + bx, y2 + by, s0[5] + a])


@given(start, angle, coord, coord)
@settings(max_examples=15, deadline=None, derandomize=True)
def test_game_moves_rigidly_with_the_configuration(s, a, bx, by):
    """A rotated + translated start gives the rotated + translated trajectory (same actions)."""
    acts_p = sequence_policy([0, 1, 1, 2, 0, 2, 1] * 30)
    acts_e = sequence_policy([2, 2, 0, 1, 0] * 40)
    s0 = _state(*s)
    r0 = play_episode(SHORT_UNEQUAL, acts_p, acts_e, init=s0, trajectory=True)
    r1 = play_episode(SHORT_UNEQUAL, acts_p, acts_e, init=_moved(s0, a, bx, by), trajectory=True)
    t0, t1 = r0.trajectory, r1.trajectory
    n = min(len(t0), len(t1), COMPARED) - 1   # a capture substep may fall either side of Rc by rounding
    xr, yr = np.cos(a) * t0[:n, 1] - np.sin(a) * t0[:n, 2] + bx, np.sin(a) * t0[:n, 1] + np.cos(a) * t0[:n, 2] + by
    assert np.allclose(t1[:n, 1], xr, atol=1e-8) and np.allclose(t1[:n, 2], yr, atol=1e-8)
    assert np.allclose(t1[:n, 3], t0[:n, 3] + a, atol=1e-8)
    assert np.allclose(t1[:n, 7:10], t0[:n, 7:10], atol=1e-8)   # R, Phi_e, Phi_p invariant


@given(start, angle, coord, coord, st.integers(0, 2**31))
@settings(max_examples=15, deadline=None, derandomize=True)
def test_features_invariant_under_rigid_motion(s, a, bx, by, w_seed):
    """A softmax policy sees the same features after a rigid motion, so it acts identically."""
    rng = np.random.default_rng(w_seed)
    pol_p, pol_e = softmax_policy(rng.normal(size=(3, 13))), softmax_policy(rng.normal(size=(3, 13)))
    s0 = _state(*s)
    r0 = play_episode(SHORT_UNEQUAL, pol_p, pol_e, init=s0, trajectory=True, seed=4)
    r1 = play_episode(SHORT_UNEQUAL, pol_p, pol_e, init=_moved(s0, a, bx, by), trajectory=True, seed=4)
    n = min(len(r0.trajectory), len(r1.trajectory), COMPARED) - 1
    assert np.array_equal(r0.trajectory[:n, 10:], r1.trajectory[:n, 10:])


@given(start, st.lists(st.tuples(st.integers(0, 2), st.integers(0, 2)), min_size=5, max_size=40))
@settings(max_examples=25, deadline=None, derandomize=True)
def test_exchanging_labels_swaps_the_dynamics(s, actions):
    """With equal swimmers, swapping pursuer and evader states swaps their evolution."""
    params = Params().with_overrides(["pursuer.v=0.1", "pursuer.varpi=3.0", "pursuer.D=0.03"])
    advance = pair_stepper(params)
    rng = np.random.default_rng(0)
    x = _state(*s)
    y = np.array([x[3], x[4], x[5], x[0], x[1], x[2]])
    for a_p, a_e in actions:
        if advance(x, a_p, a_e, rng) | advance(y, a_e, a_p, rng):
            break
    assert np.allclose(x, [y[3], y[4], y[5], y[0], y[1], y[2]], atol=1e-10)
