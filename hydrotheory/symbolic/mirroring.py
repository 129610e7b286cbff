r"""Mirroring and tailgating without hydrodynamics (Appendix C, Eqs. C1-C10 and 6-7).

Angles (Figs. 1 and 5): :math:`\phi_e` is the direction of :math:`\bm x_e - \bm x_p`,
:math:`\phi_p = \phi_e + \pi`, bearings :math:`\Phi_e = \phi_e - \theta_p`,
:math:`\Phi_p = \phi_p - \theta_e`, relative heading :math:`\Theta_e = \theta_e - \theta_p`.

* **C1 from geometry.** Mirroring puts the pursuer at the mirror image of the evader
  across a line perpendicular to the line of sight; tailgating across the line of
  sight itself.  :func:`bearing_sum` computes :math:`\Phi_p + \Phi_e`: ``0`` and
  ``pi`` (mod :math:`2\pi`), i.e. :math:`\Phi_p = -\Phi_e` and :math:`\Phi_p = -\Phi_e+\pi`.
* **C2-C4.** :math:`2\Phi_e - \Theta_e = \Phi_p + \Phi_e - \pi`, hence
  :math:`2\Phi_e - \Theta_e = \Gamma_\pm` and
  :math:`\theta_p + \theta_e = 2\phi_e - \Gamma_\pm`, :math:`\Gamma_+ = \pi`, :math:`\Gamma_- = 0`.
* **Kinematics** (C5-C6): :math:`\dot{\bm x}_\alpha = v_\alpha\bm n(\theta_\alpha)`;
  differentiating :math:`\bm x_e - \bm x_p = R\,\bm n(\phi_e)` gives

  .. math::

      \dot R = v_e\cos(\theta_e - \phi_e) - v_p\cos(\theta_p - \phi_e), \qquad
      \dot\phi_e = \frac{1}{R}\big[v_e\sin(\theta_e - \phi_e) - v_p\sin(\theta_p - \phi_e)\big].

  (Eq. C8 as printed has :math:`\sin(\theta_p - \phi_p)`, the opposite sign.)
* **Constraint** differentiated: :math:`\dot\theta_p = 2\dot\phi_e - \Omega_e`, so
  :math:`\dot\Phi_e = \Omega_e - \dot\phi_e` (C7), and with
  :math:`\theta_e - \phi_e = \Phi_e - \Gamma`:

  .. math::

      \dot R = v_e\cos(\Phi_e - \Gamma) - v_p\cos\Phi_e = -(v_p \pm v_e)\cos\Phi_e, \\
      \dot\Phi_e = \Omega_e - \frac{1}{R}\big[v_e\sin(\Phi_e - \Gamma) + v_p\sin\Phi_e\big]
                 = \Omega_e - \frac{1}{R}(v_p \mp v_e)\sin\Phi_e .
"""
from functools import lru_cache

import sympy as sp

__all__ = ["t", "R", "PHI_E", "THETA_P", "THETA_E", "PHI_E_BEARING", "V_P", "V_E", "OMEGA_E",
           "GAMMA", "GAMMA_OF", "SIGN_OF", "lab_angles", "mirror_configuration", "bearing_sum", "identity_sides",
           "constraint_theta_e", "relative_kinematics", "pursuer_turn_rate", "bearing_rate",
           "reduced_dynamics", "signed_dynamics"]

t = sp.Symbol("t", real=True)
R = sp.Symbol("R", positive=True)
PHI_E, THETA_P, THETA_E, PHI_E_BEARING = sp.symbols("phi_e theta_p theta_e Phi_e", real=True)
V_P, V_E = sp.symbols("v_p v_e", positive=True)
OMEGA_E, GAMMA = sp.symbols("Omega_e Gamma", real=True)

#: Gamma of Eq. (C3) and the sign of Eqs. (6)-(7): upper (+) mirroring, lower (-) tailgating.
GAMMA_OF = {"mirroring": sp.pi, "tailgating": sp.Integer(0)}
SIGN_OF = {"mirroring": 1, "tailgating": -1}


def lab_angles(phi_e=PHI_E, theta_p=THETA_P, theta_e=THETA_E):
    """Bearings and relative heading from the lab angles: ``(Phi_e, Phi_p, Theta_e)``."""
    phi_p = phi_e + sp.pi
    return phi_e - theta_p, phi_p - theta_e, theta_e - theta_p


def mirror_configuration(strategy):
    """Lab angles ``(axis, phi_e, theta_p)`` of a pursuer mirroring the evader.

    The pursuer is the mirror image of the evader across a line of direction
    ``axis``: perpendicular to the line of sight for mirroring, along it for
    tailgating.  A reflection maps a heading ``theta`` to ``2 axis - theta``.
    """
    axis = sp.Symbol("alpha", real=True)
    phi_e = axis + sp.pi / 2 if strategy == "mirroring" else axis
    return axis, phi_e, 2 * axis - THETA_E


def bearing_sum(strategy):
    """``Phi_p + Phi_e`` in the mirror-image configuration of ``strategy`` (C1)."""
    _, phi_e, theta_p = mirror_configuration(strategy)
    big_phi_e, big_phi_p, _ = lab_angles(phi_e, theta_p, THETA_E)
    return sp.simplify(big_phi_e + big_phi_p)


def identity_sides():
    """Both sides of Eq. (C2) in lab angles: ``(2 Phi_e - Theta_e, Phi_p + Phi_e - pi)``."""
    big_phi_e, big_phi_p, big_theta_e = lab_angles()
    return 2 * big_phi_e - big_theta_e, big_phi_p + big_phi_e - sp.pi


def constraint_theta_e(gamma=GAMMA):
    """``theta_e`` solved from ``2 Phi_e - Theta_e = Gamma`` (Eq. C3), i.e. Eq. (C4)."""
    lhs, _ = identity_sides()
    (theta_e,) = sp.solve(sp.Eq(lhs, gamma), THETA_E)
    return theta_e


@lru_cache(maxsize=None)
def relative_kinematics():
    """``(Rdot, phidot_e)`` from ``d/dt [R n(phi_e)] = v_e n(theta_e) - v_p n(theta_p)``."""
    rf, pf = sp.Function("R")(t), sp.Function("phi_e")(t)
    rel = rf * sp.Matrix([sp.cos(pf), sp.sin(pf)])
    n = lambda a: sp.Matrix([sp.cos(a), sp.sin(a)])  # noqa: E731
    rdot, pdot = sp.symbols("Rdot phidot")
    eqs = sp.diff(rel, t) - (V_E * n(THETA_E) - V_P * n(THETA_P))
    eqs = eqs.subs({sp.Derivative(rf, t): rdot, sp.Derivative(pf, t): pdot}).subs(
        {rf: R, pf: PHI_E})
    sol = sp.solve(list(eqs), [rdot, pdot], dict=True)[0]
    return tuple(sp.simplify(sp.expand_trig(sol[v])) for v in (rdot, pdot))


def pursuer_turn_rate():
    """``thetadot_p`` that keeps the constraint (C4): ``2 phidot_e - Omega_e``."""
    tp, te, pe = (sp.Function(n)(t) for n in ("theta_p", "theta_e", "phi_e"))
    c = tp + te - 2 * pe + GAMMA
    tpdot = sp.solve(sp.diff(c, t), sp.Derivative(tp, t))[0]
    return tpdot.subs({sp.Derivative(te, t): OMEGA_E, sp.Derivative(pe, t): sp.Symbol("phidot_e")})


def bearing_rate():
    """``Phidot_e = phidot_e - thetadot_p`` under the constraint (C7): ``Omega_e - phidot_e``."""
    return sp.Symbol("phidot_e") - pursuer_turn_rate()


def _in_reduced_variables(expr, gamma):
    expr = expr.subs(THETA_E, constraint_theta_e(gamma))
    return sp.simplify(expr.subs(THETA_P, PHI_E - PHI_E_BEARING))


def reduced_dynamics(gamma=GAMMA):
    """``(Rdot, Phidot_e)`` in ``R, Phi_e`` for the constraint with angle ``gamma``."""
    rdot, phidot = relative_kinematics()
    big_phidot = bearing_rate().subs(sp.Symbol("phidot_e"), phidot)
    return _in_reduced_variables(rdot, gamma), _in_reduced_variables(big_phidot, gamma)


def signed_dynamics(sign, v_p=V_P, v_e=V_E):
    """Eqs. (6)-(7): ``(-(v_p +- v_e) cos Phi_e, Omega_e - (v_p -+ v_e) sin Phi_e / R)``."""
    return (-(v_p + sign * v_e) * sp.cos(PHI_E_BEARING),
            OMEGA_E - (v_p - sign * v_e) * sp.sin(PHI_E_BEARING) / R)
