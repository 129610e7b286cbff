"""Invariances of the sensed gradients and of the whole game (issue 2, item 8)."""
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


def test_game_moves_rigidly_with_the_configuration():
    """A rotated + translated start gives the rotated + translated trajectory (same actions)."""
    params = Params()
    acts_p = sequence_policy([0, 1, 1, 2, 0, 2, 1] * 30)
    acts_e = sequence_policy([2, 2, 0, 1, 0] * 40)
    s0 = np.array([0.1, -0.2, 0.5, 0.45, 0.1, 2.5])
    a, bx, by = 1.1, 3.0, -2.0
    x1, y1 = _rotate(s0[0], s0[1], a)
    x2, y2 = _rotate(s0[3], s0[4], a)
    s1 = np.array([x1 + bx, y1 + by, s0[2] + a, x2 + bx, y2 + by, s0[5] + a])
    r0 = play_episode(params, acts_p, acts_e, init=s0, trajectory=True)
    r1 = play_episode(params, acts_p, acts_e, init=s1, trajectory=True)
    assert r0.T == r1.T and r0.captured == r1.captured
    t0, t1 = r0.trajectory, r1.trajectory
    xr, yr = np.cos(a) * t0[:, 1] - np.sin(a) * t0[:, 2] + bx, np.sin(a) * t0[:, 1] + np.cos(a) * t0[:, 2] + by
    assert np.allclose(t1[:, 1], xr, atol=1e-9) and np.allclose(t1[:, 2], yr, atol=1e-9)
    assert np.allclose(t1[:, 3], t0[:, 3] + a, atol=1e-9)
    assert np.allclose(t1[:, 7:10], t0[:, 7:10], atol=1e-9)   # R, Phi_e, Phi_p invariant


def test_features_invariant_under_rigid_motion():
    """A softmax policy sees the same features after a rigid motion, so it acts identically."""
    params = Params()
    xi = np.random.default_rng(2).normal(size=(3, 13))
    pol = softmax_policy(xi)
    s0 = np.array([0.0, 0.0, 0.2, 0.3, 0.4, -1.0])
    a = -2.0
    x2, y2 = _rotate(s0[3], s0[4], a)
    s1 = np.array([5.0, 5.0, s0[2] + a, x2 + 5.0, y2 + 5.0, s0[5] + a])
    r0 = play_episode(params, pol, pol, init=s0, trajectory=True, seed=4)
    r1 = play_episode(params, pol, pol, init=s1, trajectory=True, seed=4)
    assert np.array_equal(r0.trajectory[:, 10:], r1.trajectory[:, 10:])


def test_exchanging_labels_swaps_the_dynamics():
    """With equal swimmers, swapping pursuer and evader states swaps their evolution."""
    params = Params().with_overrides(["pursuer.v=0.1", "pursuer.varpi=3.0", "pursuer.D=0.03"])
    advance = pair_stepper(params)
    rng = np.random.default_rng(0)
    s = np.array([0.0, 0.0, 0.3, 0.3, 0.2, -2.0])
    t = np.array([s[3], s[4], s[5], s[0], s[1], s[2]])
    for a_p, a_e in [(1, 2), (0, 1), (2, 2), (1, 0)] * 10:
        advance(s, a_p, a_e, rng)
        advance(t, a_e, a_p, rng)
    assert np.allclose(s, [t[3], t[4], t[5], t[0], t[1], t[2]], atol=1e-12)
