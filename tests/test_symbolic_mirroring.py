"""Appendix C: mirroring/tailgating constraint and the reduced dynamics, Eqs. (6)-(7), (C10)."""
import numpy as np
import pytest
import sympy as sp

from hydrotheory.symbolic import mirroring as mr
from hydrotheory.symbolic.identities import check_equal, is_equal

STRATS = ("mirroring", "tailgating")


def test_c1_from_mirror_geometry():
    assert is_equal(mr.bearing_sum("mirroring"), 0, period=2 * sp.pi)
    assert is_equal(mr.bearing_sum("tailgating"), sp.pi, period=2 * sp.pi)


def test_c2_identity():
    assert check_equal(*mr.identity_sides())


def test_c4_constraint():
    assert sp.simplify(mr.THETA_P + mr.constraint_theta_e() - (2 * mr.PHI_E - mr.GAMMA)) == 0


def test_kinematics_c8_corrected_sign():
    rdot, phidot = mr.relative_kinematics()
    assert check_equal(rdot, mr.V_E * sp.cos(mr.THETA_E - mr.PHI_E) - mr.V_P * sp.cos(mr.THETA_P - mr.PHI_E))
    good = (mr.V_E * sp.sin(mr.THETA_E - mr.PHI_E) - mr.V_P * sp.sin(mr.THETA_P - mr.PHI_E)) / mr.R
    printed = (mr.V_E * sp.sin(mr.THETA_E - mr.PHI_E)
               - mr.V_P * sp.sin(mr.THETA_P - mr.PHI_E - sp.pi)) / mr.R
    assert check_equal(phidot, good)
    assert not check_equal(phidot, printed)


def test_c7():
    assert sp.simplify(mr.bearing_rate() - (mr.OMEGA_E - sp.Symbol("phidot_e"))) == 0


@pytest.mark.parametrize("strategy", STRATS)
def test_eqs_6_7_both_signs(strategy):
    derived = mr.reduced_dynamics(mr.GAMMA_OF[strategy])
    assert check_equal(derived, mr.signed_dynamics(mr.SIGN_OF[strategy]))


def test_reduced_dynamics_matches_full_kinematics_numerically():
    """Integrate both agents (pursuer obeying C4 exactly) and the reduced ODEs; compare."""
    vp, ve, gam = 0.15, 0.1, np.pi
    omega_e = lambda t: 3.0 * np.sin(2.0 * t)  # noqa: E731
    rdot_f = sp.lambdify((mr.R, mr.PHI_E_BEARING, mr.OMEGA_E),
                         mr.reduced_dynamics(gam)[0].subs({mr.V_P: vp, mr.V_E: ve}))
    pdot_f = sp.lambdify((mr.R, mr.PHI_E_BEARING, mr.OMEGA_E),
                         mr.reduced_dynamics(gam)[1].subs({mr.V_P: vp, mr.V_E: ve}))

    def full(t, s):  # s = (xp, yp, xe, ye, theta_e); theta_p from the constraint
        xp, yp, xe, ye, te = s
        phi_e = np.arctan2(ye - yp, xe - xp)
        tp = 2 * phi_e - gam - te
        return np.array([vp * np.cos(tp), vp * np.sin(tp), ve * np.cos(te), ve * np.sin(te), omega_e(t)])

    def reduced(t, s):
        r, big_phi = s
        return np.array([rdot_f(r, big_phi, omega_e(t)), pdot_f(r, big_phi, omega_e(t))])

    def rk4(f, s, h, n):
        t = 0.0
        for _ in range(n):
            k1 = f(t, s); k2 = f(t + h / 2, s + h / 2 * k1)
            k3 = f(t + h / 2, s + h / 2 * k2); k4 = f(t + h, s + h * k3)
            s, t = s + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4), t + h
        return s

    te0, phi0 = 0.4, 1.1
    s0 = np.array([0.0, 0.0, np.cos(phi0), np.sin(phi0), te0])
    tp0 = 2 * phi0 - gam - te0
    end = rk4(full, s0, 1e-3, 2000)
    r_end = np.hypot(end[2] - end[0], end[3] - end[1])
    phi_end = np.arctan2(end[3] - end[1], end[2] - end[0])
    tp_end = 2 * phi_end - gam - end[4]
    red = rk4(reduced, np.array([1.0, phi0 - tp0]), 1e-3, 2000)
    assert abs(r_end - red[0]) < 1e-9
    assert abs(np.angle(np.exp(1j * (phi_end - tp_end - red[1])))) < 1e-9
