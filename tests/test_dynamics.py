"""The integrator against scipy's DOP853 and its measured convergence order."""
import math

import numpy as np
import pytest

from conftest import pair_rates, pair_stepper, reference_trajectory
from hydrotheory.core.params import Params


def _blocky_actions(rng, n, block):
    return np.repeat(rng.integers(0, 3, n // block + 1), block)[:n]


def _simulate(s0, acts_p, acts_e, params):
    s = np.array(s0, dtype=float)
    advance = pair_stepper(params)
    rng = np.random.default_rng(0)
    out = [s.copy()]
    for a_p, a_e in zip(acts_p, acts_e):
        captured = advance(s, int(a_p), int(a_e), rng)
        out.append(s.copy())
        if captured:
            return np.array(out), True
    return np.array(out), False


CASES = [(1.0, 11), (0.5, 12), (0.3, 13), (0.15, 14), (0.3, 15), (0.15, 16)]


@pytest.mark.parametrize("R0,seed", CASES)
def test_matches_solve_ivp(R0, seed):
    """State error <= 1e-6 at every decision and the same capture decision, default substeps."""
    params = Params()
    rng = np.random.default_rng(seed)
    n = 400
    acts_p, acts_e = _blocky_actions(rng, n, 20), _blocky_actions(rng, n, 15)
    a = rng.uniform(0, 2 * np.pi)
    s0 = [0.0, 0.0, rng.uniform(0, 2 * np.pi), R0 * math.cos(a), R0 * math.sin(a), rng.uniform(0, 2 * np.pi)]
    ref, ref_cap = reference_trajectory(s0, acts_p, acts_e, params)
    got, got_cap = _simulate(s0, acts_p, acts_e, params)
    assert got_cap == ref_cap
    assert len(got) == len(ref)
    # at capture the reference stops at the exact contact, ours at the substep end: compare before it
    upto = len(ref) - 1 if ref_cap else len(ref)
    err = np.abs(got[:upto] - ref[:upto]).max()
    assert err <= 1e-6, err


def test_contact_encounter_is_resolved():
    """A head-on approach that is captured: same decision as the reference."""
    params = Params()
    s0 = [0.0, 0.0, 0.0, 0.4, 0.02, math.pi]
    acts = np.zeros(200, dtype=int)
    ref, ref_cap = reference_trajectory(s0, acts, acts, params)
    got, got_cap = _simulate(s0, acts, acts, params)
    assert got_cap == ref_cap
    assert len(got) == len(ref)


def test_convergence_order_is_four():
    """Error vs substep size on a fixed-action run, adaptive refinement off: slope ~ 4."""
    base = Params().with_overrides(["game.adaptive=false"])
    rng = np.random.default_rng(3)
    n = 60
    acts_p, acts_e = _blocky_actions(rng, n, 7), _blocky_actions(rng, n, 5)
    s0 = [0.0, 0.0, 0.3, 0.35, 0.1, 2.0]
    ref, _ = reference_trajectory(s0, acts_p, acts_e, base, rtol=1e-13, atol=1e-14)
    subs = [1, 2, 4, 8]
    errs = []
    for m in subs:
        got, cap = _simulate(s0, acts_p, acts_e, base.with_overrides([f"game.substeps={m}"]))
        assert not cap
        errs.append(np.abs(got[-1] - ref[-1]).max())
    slope = -np.polyfit(np.log(subs), np.log(errs), 1)[0]
    print("errors", errs, "order", slope)
    assert abs(slope - 4.0) <= 0.3, (errs, slope)


def test_no_hydrodynamics_is_exact_circle_kinematics():
    """With D = 0 the motion is free swimming: closed-form circular arcs."""
    params = Params().with_overrides(["pursuer.D=0", "evader.D=0", "game.adaptive=false"])
    s0 = np.array([0.0, 0.0, 0.4, 1.0, 0.0, -1.0])
    got, _ = _simulate(s0, [1] * 30, [2] * 30, params)
    t = 30 * params.tau
    w, v = params.pursuer.varpi, params.pursuer.v
    xp = v / w * (math.sin(0.4 + w * t) - math.sin(0.4))
    yp = -v / w * (math.cos(0.4 + w * t) - math.cos(0.4))
    assert abs(got[-1, 0] - xp) < 1e-8 and abs(got[-1, 1] - yp) < 1e-8  # RK4 truncation
    assert abs(got[-1, 2] - (0.4 + w * t)) < 1e-12
    assert abs(got[-1, 5] - (-1.0 - params.evader.varpi * t)) < 1e-12


def test_rotational_noise_has_the_right_variance():
    """Euler-Maruyama on the headings: Var[theta(t)] = 2 D_r t for straight swimmers far apart."""
    params = Params().with_overrides(["game.D_r=0.05", "pursuer.D=0", "evader.D=0"])
    advance = pair_stepper(params)
    rng = np.random.default_rng(7)
    ends = []
    for _ in range(400):
        s = np.array([0.0, 0.0, 0.0, 50.0, 0.0, 0.0])
        for _ in range(20):
            advance(s, 0, 0, rng)
        ends.append(s[2])
    t = 20 * params.tau
    var = np.var(ends)
    assert abs(var - 2 * 0.05 * t) < 0.25 * 2 * 0.05 * t


def test_rates_match_the_trigonometric_form():
    """The compiled rates (algebraic kernels, unequal swimmers) equal Eqs. (1)-(2) written with Eqs. (A5), (A7)."""
    from conftest import reference_rhs

    params = Params().with_overrides(["pursuer.D=0.05", "evader.D=-0.02", "evader.v=0.07"])
    rng = np.random.default_rng(5)
    for _ in range(300):
        y = rng.uniform(-1, 1, 6) * [1, 1, np.pi, 1, 1, np.pi]
        if np.hypot(y[3] - y[0], y[4] - y[1]) < 0.05:
            continue
        om = rng.uniform(-5, 5, 2)
        a = pair_rates(y, *om, params)
        b = np.array(reference_rhs(y, *om, params))
        assert np.allclose(a, b, rtol=1e-10, atol=1e-12)


# -- the pair's register path is the general substep, bit for bit -------------------------------
from hypothesis import given, settings, strategies as hs  # noqa: E402

from hydrotheory.physics.dynamics import (FLOW, D as D_COL, V as V_COL, new_work, rk4_pair_substep,  # noqa: E402
                                          rk4_substep, swimmer_table, C0, S0)
from hydrotheory.physics.flows import FREE  # noqa: E402
from hydrotheory.physics.constraints import NO_LAW  # noqa: E402

_finite = dict(allow_nan=False, allow_infinity=False)


@settings(max_examples=200, deadline=None)
@given(x=hs.lists(hs.floats(-3, 3, **_finite), min_size=2, max_size=2),
       y=hs.lists(hs.floats(-3, 3, **_finite), min_size=2, max_size=2),
       theta=hs.lists(hs.floats(-7, 7, **_finite), min_size=2, max_size=2),
       om=hs.lists(hs.sampled_from([0.0, 2.5, -2.5, 3.0, -3.0]), min_size=2, max_size=2),
       h=hs.floats(1e-4, 0.05, **_finite), substeps=hs.integers(1, 5))
def test_pair_substep_equals_the_general_substep_bit_for_bit(x, y, theta, om, h, substeps):
    """Unequal speeds and dipoles (an exchange of the two swimmers would show) and several
    substeps in a row: the register path returns the very bits of the N-swimmer substep."""
    p = Params().with_overrides(["pursuer.D=0.05", "evader.D=-0.02", "pursuer.varpi=2.5"])
    table = swimmer_table(p)
    if math.hypot(x[1] - x[0], y[1] - y[0]) < 0.05:
        x = [x[0], x[0] + 0.5]
    st = np.array([[x[0], y[0], theta[0]], [x[1], y[1], theta[1]]])
    work = new_work(2)
    work[C0], work[S0] = np.cos(st[:, 2]), np.sin(st[:, 2])
    alive, laws = np.ones(2, dtype=np.int64), np.full(2, NO_LAW, dtype=np.int64)
    Om, zeros = np.array(om), np.zeros(2)
    q = (st[0, 0], st[0, 1], st[0, 2], work[C0, 0], work[S0, 0], st[1, 0], st[1, 1], st[1, 2], work[C0, 1], work[S0, 1])
    sw = (table[0, V_COL], table[0, D_COL], int(table[0, FLOW]), table[1, V_COL], table[1, D_COL], int(table[1, FLOW]))
    for _ in range(substeps):
        rk4_substep(st, alive, table, Om, laws, zeros, np.zeros(2, dtype=np.int64), (float(FREE), 0.0), h, work, False)
        q = rk4_pair_substep(q, sw, Om[0], Om[1], h)
    general = np.array([st[0, 0], st[0, 1], st[0, 2], work[C0, 0], work[S0, 0],
                        st[1, 0], st[1, 1], st[1, 2], work[C0, 1], work[S0, 1]])
    assert np.array_equal(np.array(q).view(np.int64), general.view(np.int64))
