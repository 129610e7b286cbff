"""Appendix A, Eqs. (A1)-(A3): the 2D Stokeslet, its pressure and the sign of the force."""
import sympy as sp

from hydrotheory.symbolic import stokeslet as st
from hydrotheory.symbolic.flow import X, Y, divergence


def test_incompressible():
    assert st.is_incompressible()


def test_stokes_equation_away_from_origin():
    u, p = st.stokeslet_velocity(), st.stokeslet_pressure()
    assert sp.simplify(st.stokes_residual(u, p)) == sp.zeros(2, 1)


def test_pressure_is_2d_form():
    expected = st.F * (sp.cos(st.THETA_F) * X + sp.sin(st.THETA_F) * Y) / (2 * sp.pi * (X**2 + Y**2))
    assert sp.simplify(st.stokeslet_pressure() - expected) == 0


def test_printed_3d_pressure_violates_stokes():
    f = st.force_vector()
    p3d = (f[0] * X + f[1] * Y) / (4 * sp.pi * (X**2 + Y**2) ** sp.Rational(3, 2))
    res = st.stokes_residual(st.stokeslet_velocity(f), p3d).subs({X: 1, Y: 2, st.THETA_F: 0})
    assert sp.simplify(res) != sp.zeros(2, 1)


def test_traction_balances_force_on_any_circle():
    a = sp.Symbol("a", positive=True)
    t = st.traction_on_circle(st.stokeslet_velocity(), st.stokeslet_pressure(), radius=a)
    assert sp.simplify(t + st.force_vector()) == sp.zeros(2, 1)  # independent of a


def test_forcing_sign_is_minus_F():
    # nu Lap u - grad p = -F delta(x): u = G F is the flow of a force F *on* the fluid.
    assert st.forcing_coefficient() == -1


def test_green_tensor_symmetric_and_length_only_adds_constant():
    g = st.greens_tensor()
    assert g == g.T
    dg = sp.diff(g, st.L_REF)
    assert sp.simplify(divergence(dg * st.force_vector())) == 0
    assert sp.simplify(dg - dg.subs({X: 2, Y: 3})) == sp.zeros(2, 2)
