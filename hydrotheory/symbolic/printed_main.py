r"""Main-text equations (1)-(7) and in-text formulas, encoded as printed.

Each :class:`~hydrotheory.symbolic.claims.Claim` pairs the paper's formula with the
derivation it should match; :mod:`~hydrotheory.symbolic.audit` judges them.
"""
from functools import lru_cache

import sympy as sp

from hydrotheory.symbolic import cues, mirroring as mr
from hydrotheory.symbolic.claims import Claim
from hydrotheory.symbolic.dipole import D, dipole_velocity, heading
from hydrotheory.symbolic.flow import X, Y, at_point, gradient_tensor, to_frame, vorticity
from hydrotheory.symbolic.swimmers import force_dipole, source_dipole, superpose

__all__ = ["CLAIMS", "advection_velocity", "heading_rate"]

R, PHI, THETA = cues.R, cues.PHI, cues.THETA
# Lab-frame configuration of observer alpha and source beta (for Eqs. 1-2).
XA, YA, XB, YB = sp.symbols("x_alpha y_alpha x_beta y_beta", real=True)
TH_A, TH_B, V, OMEGA = sp.symbols("theta_alpha theta_beta v Omega", real=True)
PHI_A = sp.Symbol("phi_alpha", real=True)
D_PUSHER = sp.Symbol("D", positive=True)


def _field_at_observer(strength=D):
    """Velocity and gradient of beta's dipole at x_alpha, in lab coordinates."""
    u = dipole_velocity(strength, TH_B)
    g = gradient_tensor(u)
    return at_point(u, XA - XB, YA - YB), at_point(g, XA - XB, YA - YB)


def advection_velocity(strength=D):
    """Derived right-hand side of Eq. (1): swimming plus the flow at the centre of a point disk."""
    u, _ = _field_at_observer(strength)
    return V * heading(TH_A) + u


def heading_rate(strength=D, shape_factor=0):
    r"""Derived right-hand side of Eq. (2): Jeffery's rate for a body of shape factor ``B``.

    :math:`\dot{\bm n} = W\bm n + B(E\bm n - (\bm n\cdot E\bm n)\bm n)`, projected on
    :math:`\bm n^\perp`; a disk has ``B = 0``.
    """
    _, g = _field_at_observer(strength)
    w, e = (g - g.T) / 2, (g + g.T) / 2
    n, n_perp = heading(TH_A), sp.Matrix([-sp.sin(TH_A), sp.cos(TH_A)])
    ndot = w * n + shape_factor * (e * n - (n.T * e * n)[0] * n)
    return OMEGA + (n_perp.T * ndot)[0]


def _printed_eq1():
    phi_alpha = sp.atan2(YA - YB, XA - XB)  # angle of x_alpha - x_beta (Sec. II.B)
    r = sp.sqrt((XA - XB) ** 2 + (YA - YB) ** 2)
    u = D / r * sp.cos(2 * phi_alpha - 2 * TH_B) * heading(phi_alpha)  # Eq. (A5) at phi_alpha
    return V * heading(TH_A) + u


def _printed_eq2():
    _, g = _field_at_observer()
    return OMEGA + (g[1, 0] - g[0, 1]) / 2  # omega = d_x u_y - d_y u_x


@lru_cache(maxsize=None)
def _frame_gradient():
    return to_frame(cues.observer_gradient(), 0)


def _pusher(theta):
    return dipole_velocity(D_PUSHER, theta)


def _derived_gamma(flip=1):
    _, L, S = cues.frame_cues(_pusher)
    return sp.atan2(flip * S, flip * L)


def _rhat():
    _, L, S = cues.frame_cues()
    return sp.sqrt(L**2 + S**2)


def _invariance(name, field=None):
    cues_ = cues.frame_cues() if field is None else cues.frame_cues(field)
    return (lambda: cues.transform(cues_, name)), (lambda: list(cues_))


_SQUIRMER = superpose(force_dipole(), source_dipole())

CLAIMS = [
    Claim("(1)", "x_alpha' = v_alpha n_alpha + u^(beta)(x_alpha), u from Eq. (A5) at phi = phi_alpha",
          _printed_eq1, advection_velocity,
          note="Point-disk advection; checks that phi_alpha is the angle of x_alpha - x_beta."),
    Claim("(2)", "theta_alpha' = Omega_alpha + omega^(beta)/2",
          _printed_eq2, heading_rate,
          note="Jeffery rotation rate of a disk (shape factor 0) in the local linear flow."),
    Claim("Sec. II.B text", "omega^(beta) = 2 D/R^2 sin(2 phi_alpha - 2 theta_beta) "
          "= 2 D/R^2 sin(2 phi_beta - 2 theta_beta)",
          lambda: [2 * D / R**2 * sp.sin(2 * a - 2 * TH_B) for a in (PHI_A, PHI_A + sp.pi)],
          lambda: [vorticity(dipole_velocity(D, TH_B)).subs(
              {X: R * sp.cos(PHI_A), Y: R * sp.sin(PHI_A)}, simultaneous=True)] * 2,
          note="phi = phi_alpha is the angle of x_alpha - x_beta; phi_beta = phi_alpha + pi."),
    Claim("(3)", "omega = d_x u_y - d_y u_x = 2 D/R^2 sin(2 Phi - 2 Theta) (observer frame)",
          lambda: 2 * D / R**2 * sp.sin(2 * PHI - 2 * THETA),
          lambda: cues.frame_cues()[0],
          note="Gradient of Eq. (A5) at the observer, rotated into its frame."),
    Claim("(4)", "L = d_x u_x = -d_y u_y = -D/R^2 cos(4 Phi - 2 Theta)",
          lambda: [-D / R**2 * sp.cos(4 * PHI - 2 * THETA)] * 2,
          lambda: [_frame_gradient()[0, 0], -_frame_gradient()[1, 1]]),
    Claim("(5)", "S = (d_x u_y + d_y u_x)/2 = -D/R^2 sin(4 Phi - 2 Theta)",
          lambda: -D / R**2 * sp.sin(4 * PHI - 2 * THETA),
          lambda: cues.frame_cues()[2]),
    Claim("Sec. II.C text (frame)", "the cues depend only on R, Phi_beta, Theta_beta",
          lambda: list(cues.frame_cues(theta_obs=cues.THETA_OBS)),
          lambda: list(cues.frame_cues()),
          note="Cues at any observer heading equal those at heading 0."),
    Claim("Sec. II.C text (parity)", "any swimmer: gradients invariant under Theta -> Theta + pi "
          "and Phi -> Phi + pi together", *_invariance("parity", _SQUIRMER),
          note="Checked on a force + source dipole, which has no fore-aft symmetry."),
    Claim("Sec. II.C text (fore-aft)", "force dipole: Theta -> Theta + pi alone leaves the "
          "gradients unchanged", *_invariance("fore-aft flip")),
    Claim("Sec. II.C text (bearing)", "force dipole: Phi -> Phi + pi alone leaves the "
          "gradients unchanged", *_invariance("bearing flip")),
    Claim("Sec. III.A text (gamma)", "gamma = 4 Phi - 2 Theta, with gamma = arctan2(S, L) (App. B)",
          lambda: 4 * PHI - 2 * THETA, _derived_gamma,
          corrected="gamma = atan2(S, L) = 4 Phi - 2 Theta + pi (mod 2 pi) for pushers (D > 0); "
                    "4 Phi - 2 Theta for pullers (D < 0)",
          alternatives=(("gamma is measured from -(L, S), i.e. gamma = atan2(-S, -L)",
                         lambda: _derived_gamma(-1)),),
          period=2 * sp.pi, note="Pusher D > 0 as in the paper."),
    Claim("(6)", "R' = -(v_p +- v_e) cos Phi_e  (+ mirroring, - tailgating)",
          lambda: [-(mr.V_P + s * mr.V_E) * sp.cos(mr.PHI_E_BEARING) for s in (1, -1)],
          lambda: [mr.reduced_dynamics(mr.GAMMA_OF[k])[0] for k in ("mirroring", "tailgating")],
          note="Kinematics without hydrodynamics under the constraint (C4)."),
    Claim("(7)", "Phi_e' = Omega_e - R^-1 (v_p -+ v_e) sin Phi_e  (- mirroring, + tailgating)",
          lambda: [mr.OMEGA_E - (mr.V_P - s * mr.V_E) * sp.sin(mr.PHI_E_BEARING) / mr.R
                   for s in (1, -1)],
          lambda: [mr.reduced_dynamics(mr.GAMMA_OF[k])[1] for k in ("mirroring", "tailgating")]),
    Claim("Sec. IV.A text (tailgating)", "tailgating: R' = 0 when v_p = v_e",
          lambda: sp.Integer(0),
          lambda: mr.reduced_dynamics(mr.GAMMA_OF["tailgating"])[0].subs(mr.V_P, mr.V_E)),
    Claim("App. B text (Rhat)", "Rhat = (L^2 + S^2)^(1/2) proportional to 1/R^2",
          lambda: _rhat().subs({R: 1, PHI: 0, THETA: 0}) / R**2, _rhat,
          note="Constant fixed at one configuration, compared everywhere; Rhat = |D|/R^2."),
]
