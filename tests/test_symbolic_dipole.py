"""Appendix A, Eqs. (A4)-(A7): force-dipole limit, stream function, vorticity, pushers/pullers."""
import sympy as sp

from hydrotheory.symbolic import dipole as dp, stokeslet as st
from hydrotheory.symbolic.flow import (X, Y, divergence, laplacian, velocity_from_stream,
                                       vorticity)
from hydrotheory.symbolic.identities import check_equal


def test_leading_order_is_directional_derivative():
    assert check_equal(dp.pair_leading_order(), dp.directional_derivative_form())


def test_pair_vanishes_without_separation_and_remainder_is_third_order():
    assert sp.simplify(dp.pair_velocity().subs(dp.EPS, 0)) == sp.zeros(2, 1)
    point = {X: 3, Y: 2, dp.THETA: sp.Rational(1, 3), st.F: 1, st.NU: 1, st.L_REF: 1}

    def remainder(eps):
        exact = dp.pair_velocity(eps).subs(point)
        first = dp.pair_leading_order(eps).subs(point)
        return max(abs(sp.N(a - b, 40)) for a, b in zip(exact, first))

    ratio = remainder(sp.Rational(2, 1000)) / remainder(sp.Rational(1, 1000))
    assert 7.9 < ratio < 8.1  # the pair is odd in eps: next term is O(eps^3)


def test_dipole_strength():
    assert sp.simplify(dp.dipole_strength() - st.F * dp.EPS / (2 * sp.pi * st.NU)) == 0


def test_a5_both_forms():
    u = dp.pair_leading_order().subs(st.F, 2 * sp.pi * st.NU * dp.D / dp.EPS)
    assert check_equal(u, dp.dipole_velocity())
    assert check_equal(dp.to_polar(dp.dipole_velocity()), dp.dipole_velocity_polar())


def test_stream_function_reproduces_velocity():
    assert check_equal(velocity_from_stream(dp.stream_function()), dp.dipole_velocity())
    assert check_equal(dp.to_polar(dp.stream_function()), dp.stream_function_polar())


def test_vorticity_a7_and_minus_laplacian_of_psi():
    w = dp.dipole_vorticity()
    assert check_equal(dp.to_polar(w), dp.vorticity_polar())
    assert check_equal(w, -laplacian(dp.stream_function()))


def test_dipole_is_a_stokes_flow():
    u = dp.dipole_velocity()
    assert sp.simplify(divergence(u)) == 0
    # Lap u is a gradient: its curl vanishes (pressure exists).
    lap = laplacian(u)
    assert sp.simplify(sp.diff(lap[1], X) - sp.diff(lap[0], Y)) == 0


def test_pusher_expels_along_axis_and_draws_from_sides():
    assert dp.axial_radial_velocity() == dp.D / dp.R
    side = dp.dipole_velocity_polar().subs(dp.PHI, dp.THETA + sp.pi / 2)
    radial = sp.simplify(side[0] * sp.cos(dp.THETA + sp.pi / 2) + side[1] * sp.sin(dp.THETA + sp.pi / 2))
    assert radial == -dp.D / dp.R


def test_puller_reverses_the_flow():
    puller = sp.Symbol("D", negative=True)
    assert dp.axial_radial_velocity(puller).is_negative
    assert check_equal(dp.dipole_velocity(puller), -dp.dipole_velocity(-puller))


def test_vorticity_from_velocity_matches():
    assert check_equal(vorticity(dp.dipole_velocity()), dp.dipole_vorticity())
