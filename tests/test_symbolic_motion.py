"""The compiled equations of motion and the reduced ODE against their sympy derivations
(:mod:`hydrotheory.symbolic.motion`), with unequal swimmers so that exchanging roles fails."""
import numpy as np
import pytest
import sympy as sp

from hydrotheory.physics.dynamics import rates
from hydrotheory.physics.flows import FREE
from hydrotheory.symbolic import motion
from hydrotheory.theory.reduced import reduced_rhs

# speed, varpi (unused here), dipole strength per swimmer: all different
# columns of physics.dynamics: V, VARPI, D, TEAM, FLOW, SHAPE (Jeffery's B)
SWIMMERS = np.array([[0.15, 0.0, 0.05, 0.0, 0.0, 0.7], [0.1, 0.0, 0.01, 1.0, 0.0, -0.4], [0.07, 0.0, -0.02, 1.0, 0.0, 0.0]])


def _lambdified_rates(n):
    syms = motion.swimmer_symbols(n)
    flat = [s for row in syms for s in row]
    exprs = [e for row in motion.swimmer_rates(n, syms) for e in row]
    return sp.lambdify(flat, exprs, "math")


@pytest.mark.parametrize("n", [2, 3])
def test_compiled_rates_match_the_derivation(n):
    f = _lambdified_rates(n)
    table = SWIMMERS[:n].copy()
    rng = np.random.default_rng(n)
    worst = 0.0
    for _ in range(1000 if n == 2 else 300):
        st = rng.uniform(-1, 1, (n, 3)) * [1, 1, np.pi]
        d = np.hypot(*(st[:, None, :2] - st[None, :, :2]).transpose(2, 0, 1))
        if (d + np.eye(n)).min() < 0.1:
            continue
        Om = rng.uniform(-5, 5, n)
        out = np.zeros((3, n))
        rates(st[:, 0].copy(), st[:, 1].copy(), np.cos(st[:, 2]), np.sin(st[:, 2]), np.ones(n, dtype=np.int64),
              table, Om, (float(FREE), 0.0), out, 0)
        out = out.T
        args = [a for i in range(n) for a in (st[i, 0], st[i, 1], st[i, 2], table[i, 0], table[i, 2], Om[i],
                                              table[i, 5])]
        ref = np.array(f(*args), dtype=float).reshape(n, 3)
        worst = max(worst, np.abs(out - ref).max() / max(1.0, np.abs(ref).max()))
    assert worst < 1e-12, worst


@pytest.mark.parametrize("strategy,gamma,sign", [("mirroring", sp.pi, 1.0), ("tailgating", sp.Integer(0), -1.0)])
def test_reduced_kernel_matches_the_derivation_from_eqs_1_2(strategy, gamma, sign):
    """Eqs. (6)-(7) with the exact dipole terms, derived from Eqs. (1)-(2) under the constraint (C4)."""
    (dR, dPhi), syms = motion.reduced_rates_with_dipoles(gamma)
    f = sp.lambdify(syms, [dR, dPhi], "math")
    rng = np.random.default_rng(1)
    v_p, v_e, D_p, D_e = 0.15, 0.1, 0.05, 0.01
    for _ in range(1000):
        R, Phi, phi, Om = rng.uniform(0.1, 3), rng.uniform(-np.pi, np.pi), rng.uniform(-np.pi, np.pi), rng.uniform(-3, 3)
        ref = np.array(f(R, Phi, phi, v_p, v_e, D_p, D_e, Om))
        turned = np.array(f(R, Phi, phi + 1.3, v_p, v_e, D_p, D_e, Om))
        got = np.array(reduced_rhs(R, Phi, Om, v_p, v_e, sign, D_p, D_e))
        assert np.allclose(got, ref, rtol=1e-12, atol=1e-13)
        assert np.allclose(turned, ref, rtol=1e-12, atol=1e-13)       # no dependence on the frame


def test_the_reduced_dipole_terms_are_not_symmetric_in_the_two_swimmers():
    """The bearing rate feels D_p (the pursuer turns the evader) but not D_e: a swap changes it."""
    (_, dPhi), syms = motion.reduced_rates_with_dipoles(sp.pi)
    R, Phi, phi, v_p, v_e, D_p, D_e, Om = syms
    assert sp.simplify(sp.diff(dPhi, D_e)) == 0
    assert sp.simplify(sp.diff(dPhi, D_p) - sp.sin(2 * Phi) / R**2) == 0
