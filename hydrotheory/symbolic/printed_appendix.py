r"""Appendix A (A1-A7) and Appendix C (C1-C10) equations, encoded as printed.

Numbering follows revtex: every ``equation`` and every ``eqnarray`` line gets a
number, so (C5)-(C6) are the two lines of the kinematic equations and (C9) is the
unlabelled :math:`\dot\Phi_e` equation.
"""
from functools import lru_cache

import sympy as sp

from hydrotheory.symbolic import dipole as dp, mirroring as mr, stokeslet as st
from hydrotheory.symbolic.claims import Claim
from hydrotheory.symbolic.dipole import heading
from hydrotheory.symbolic.flow import X, Y, divergence, velocity_from_stream, vorticity
from hydrotheory.symbolic.printed_main import OMEGA, TH_A, V, advection_velocity, heading_rate

__all__ = ["CLAIMS"]

DELTA = sp.Symbol("delta")  # stands for delta(x)
R_, PHI_A, TH_B = sp.Symbol("R", positive=True), sp.Symbol("phi_alpha", real=True), dp.THETA
N_HAT = heading(st.THETA_F)
POS = sp.Matrix([X, Y])
RR = sp.sqrt(X**2 + Y**2)


def _stokes_check(green):
    """``[div u, nu Lap u - grad p]`` for ``u = green F`` and its derived pressure."""
    u = green * st.force_vector()
    return [divergence(u), *st.stokes_residual(u, st.pressure_for(u))]


def _traction(green):
    u = green * st.force_vector()
    return list(st.traction_on_circle(u, st.pressure_for(u)))


@lru_cache(maxsize=None)
def _leading_field():
    """Derived dipole field: first order of the Stokeslet pair (A4)."""
    return dp.pair_leading_order()


def _with_strength(expr):
    """Substitute the derived ``D = F eps / (2 pi nu)``."""
    return expr.subs(dp.D, dp.dipole_strength())


def _polar(vec):
    return [sp.simplify(c) for c in dp.to_polar(sp.Matrix(vec))]


def _printed_pair(minus_at):
    n, f = dp.heading(), st.F * dp.heading()
    g = lambda s: st.greens_tensor(X - s * n[0], Y - s * n[1])  # noqa: E731
    return g(dp.EPS) * f + g(minus_at) * (-f)


def _dn_green(eps_factor):
    n = dp.heading()
    gn = st.greens_tensor() * n
    return -2 * eps_factor * st.F * (sp.diff(gn, X) * n[0] + sp.diff(gn, Y) * n[1])


def _vorticity_at(phi):
    w = vorticity(_leading_field())
    return w.subs({X: R_ * sp.cos(phi), Y: R_ * sp.sin(phi)}, simultaneous=True)


def _a6_velocity():
    psi = _with_strength(dp.stream_function_polar()).subs(dp.PHI, sp.atan2(Y, X))
    return velocity_from_stream(psi)


A_CLAIMS = [
    Claim("(A1)", "nu Lap u - grad p = F delta(x)",
          lambda: [st.F * DELTA], lambda: [st.forcing_coefficient() * st.F * DELTA],
          fixed=lambda: [-st.F * DELTA],
          corrected="nu Lap u - grad p = -F delta(x)  (F = force on the fluid, as (A2)-(A5) require)",
          note="Forcing strength = traction integrated over a circle around the origin."),
    Claim("(A2)", "u_i = G_ij F_j solves the Stokes equations (A1) away from the origin",
          lambda: _stokes_check(st.greens_tensor()), lambda: [0, 0, 0],
          note="Incompressibility and nu Lap u = grad p, pressure derived."),
    Claim("(A3)", "G_ij = [-delta_ij ln(|x|/L) + x_i x_j/|x|^2]/(4 pi nu)",
          lambda: _traction(st.greens_tensor()), lambda: list(-st.force_vector()),
          note="Unit strength: the fluid inside a circle balances the point force F applied to it."),
    Claim("(A3) pressure", "p = F.x/(4 pi |x|^3) + p_inf",
          lambda: st.F * N_HAT.dot(POS) / (4 * sp.pi * RR**3), st.stokeslet_pressure,
          fixed=lambda: st.F * N_HAT.dot(POS) / (2 * sp.pi * RR**2),
          corrected="p = F.x/(2 pi |x|^2) + p_inf  (the printed form is the 3D Stokeslet's)",
          note="Derived from nu Lap u = grad p; unique up to p_inf."),
    Claim("(A4)", "u = G(x - x+) F+ + G(x - x+) F- ~ -2 F n_k d_k G_ij n_j",
          lambda: [*_printed_pair(dp.EPS), *_dn_green(1)],
          lambda: [*dp.pair_velocity(), *_leading_field()],
          fixed=lambda: [*_printed_pair(-dp.EPS), *_dn_green(dp.EPS)],
          corrected="u = G(x - x+) F+ + G(x - x-) F- ~ -2 eps F n_k d_k G_ij n_j",
          note="Exact pair of Stokeslets and its first order in eps."),
    Claim("(A5)", "u = D/|x| [2 (n.x/|x|)^2 - 1] x/|x| = D/|x| cos(2 phi - 2 theta) (cos phi, sin phi),"
          " D = F eps/(2 pi nu)",
          lambda: _polar(_with_strength(dp.dipole_velocity())) + list(
              _with_strength(dp.dipole_velocity_polar())),
          lambda: _polar(_leading_field()) * 2,
          note="Compared with the first order of the Stokeslet pair."),
    Claim("(A6)", "Psi = D/2 sin(2 phi - 2 theta), u = (d_y Psi, -d_x Psi)",
          lambda: list(_a6_velocity()), lambda: list(_leading_field())),
    Claim("(A7)", "omega = 2 D/R^2 sin(2 phi_alpha - 2 theta_beta) = 2 D/R^2 sin(2 phi_beta - 2 theta_beta)",
          lambda: [_with_strength(2 * dp.D / R_**2 * sp.sin(2 * a - 2 * TH_B))
                   for a in (PHI_A, PHI_A + sp.pi)],
          lambda: [_vorticity_at(PHI_A)] * 2),
]

_PE, _PP, _TE = mr.lab_angles()
_PDOT = sp.Symbol("phidot_e")
_STRATS = ("mirroring", "tailgating")

C_CLAIMS = [
    Claim("(C1)", "Phi_p = -Phi_e (mirroring), Phi_p = -Phi_e + pi (tailgating)",
          lambda: [sp.Integer(0), sp.pi], lambda: [mr.bearing_sum(k) for k in _STRATS],
          period=2 * sp.pi, note="Phi_p + Phi_e of the mirror-image configurations."),
    Claim("(C2)", "2 Phi_e - Theta_e = Phi_p + Phi_e - pi",
          lambda: _PP + _PE - sp.pi, lambda: 2 * _PE - _TE),
    Claim("(C3)", "2 Phi_e - Theta_e = Gamma_+- mod 2 pi, Gamma_+ = pi, Gamma_- = 0",
          lambda: [mr.GAMMA_OF[k] for k in _STRATS],
          lambda: [mr.bearing_sum(k) - sp.pi for k in _STRATS], period=2 * sp.pi,
          note="(C1) inserted in the identity (C2)."),
    Claim("(C4)", "theta_p + theta_e = 2 phi_e - Gamma_+-",
          lambda: 2 * mr.PHI_E - mr.GAMMA, lambda: mr.THETA_P + mr.constraint_theta_e()),
    Claim("(C5)", "x_alpha' = v_alpha n(theta_alpha)",
          lambda: list(V * heading(TH_A)), lambda: list(advection_velocity(0)),
          note="Eq. (1) with the hydrodynamic field switched off (D = 0)."),
    Claim("(C6)", "theta_alpha' = Omega_alpha", lambda: OMEGA, lambda: heading_rate(0)),
    Claim("(C7)", "Phi_e' = -phi_e' + Omega_e", lambda: -_PDOT + mr.OMEGA_E, mr.bearing_rate),
    Claim("(C8)", "phi_e' = [v_e sin(theta_e - phi_e) - v_p sin(theta_p - phi_p)]/R",
          lambda: (mr.V_E * sp.sin(mr.THETA_E - mr.PHI_E)
                   - mr.V_P * sp.sin(mr.THETA_P - (mr.PHI_E + sp.pi))) / mr.R,
          lambda: mr.relative_kinematics()[1],
          fixed=lambda: (mr.V_E * sp.sin(mr.THETA_E - mr.PHI_E)
                         - mr.V_P * sp.sin(mr.THETA_P - mr.PHI_E)) / mr.R,
          corrected="phi_e' = [v_e sin(theta_e - phi_e) - v_p sin(theta_p - phi_e)]/R",
          note="Angular velocity of x_e - x_p = R n(phi_e), with phi_p = phi_e + pi."),
    Claim("(C9)", "Phi_e' = Omega_e - [v_e sin(Phi_e - Gamma) + v_p sin Phi_e]/R "
          "= Omega_e - (v_p -+ v_e) sin(Phi_e)/R",
          lambda: [mr.OMEGA_E - (mr.V_E * sp.sin(mr.PHI_E_BEARING - mr.GAMMA)
                                 + mr.V_P * sp.sin(mr.PHI_E_BEARING)) / mr.R]
          + [mr.OMEGA_E - (mr.V_P - s * mr.V_E) * sp.sin(mr.PHI_E_BEARING) / mr.R for s in (1, -1)],
          lambda: [mr.reduced_dynamics()[1]]
          + [mr.reduced_dynamics(mr.GAMMA_OF[k])[1] for k in _STRATS]),
    Claim("(C10)", "R' = -(v_p +- v_e) cos Phi_e, Phi_e' = Omega_e - (v_p -+ v_e) sin(Phi_e)/R",
          lambda: [e for s in (1, -1) for e in (
              -(mr.V_P + s * mr.V_E) * sp.cos(mr.PHI_E_BEARING),
              mr.OMEGA_E - (mr.V_P - s * mr.V_E) * sp.sin(mr.PHI_E_BEARING) / mr.R)],
          lambda: [e for k in _STRATS for e in mr.reduced_dynamics(mr.GAMMA_OF[k])]),
    Claim("App. C text (R')", "R' = v_e cos(theta_e - phi_e) - v_p cos(theta_p - phi_e) "
          "= v_e cos(Phi_e - Gamma) - v_p cos(Phi_e)",
          lambda: [mr.V_E * sp.cos(mr.THETA_E - mr.PHI_E) - mr.V_P * sp.cos(mr.THETA_P - mr.PHI_E),
                   mr.V_E * sp.cos(mr.PHI_E_BEARING - mr.GAMMA) - mr.V_P * sp.cos(mr.PHI_E_BEARING)],
          lambda: [mr.relative_kinematics()[0], mr.reduced_dynamics()[0]]),
    Claim("App. C text (theta_p')", "theta_p' = 2 phi_e' - Omega_e",
          lambda: 2 * _PDOT - mr.OMEGA_E, mr.pursuer_turn_rate),
    Claim("App. C text (theta_e - phi_e)", "theta_e - phi_e = phi_e - theta_p - Gamma",
          lambda: mr.PHI_E - mr.THETA_P - mr.GAMMA, lambda: mr.constraint_theta_e() - mr.PHI_E),
    Claim("App. C text (axis)", "(theta_p + theta_e)/2 is the mirror axis",
          lambda: [(mr.mirror_configuration(k)[2] + mr.THETA_E) / 2 for k in _STRATS],
          lambda: [mr.mirror_configuration(k)[0] for k in _STRATS], period=sp.pi),
]

CLAIMS = A_CLAIMS + C_CLAIMS
