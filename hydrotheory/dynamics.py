r"""Equations of motion (1)-(2) for both swimmers and their integrator.

Each agent alpha swims with speed v_alpha along n_alpha = (cos theta_alpha,
sin theta_alpha), is advected by the opponent's dipole flow and rotated by half
its vorticity:

.. math::

    \dot{\mathbf x}_\alpha = v_\alpha \mathbf n_\alpha + \mathbf u^{(\beta)}(\mathbf x_\alpha)  \qquad (1)

    \dot\theta_\alpha = \Omega_\alpha + \omega^{(\beta)}(\mathbf x_\alpha)/2          \qquad (2)

The state is ``s = (x_p, y_p, theta_p, x_e, y_e, theta_e)``.  During a
decision time tau the controls Omega are constant; the interval is split into
substeps of classical fourth-order Runge-Kutta (global error O(h^4)),
with the headings' cosines and sines carried through the stages by exact
angle addition (``_rotate``) so that substeps need no library trigonometry.  With
``adaptive`` on, the number of substeps grows near contact so that each
substep resolves the dipole time scale R^2/|D| and the crossing time
R/|dR/dt| (``substeps_for``); far from contact it is the configured minimum.
Rotational noise, if D_r > 0, enters as an Euler-Maruyama kick
``sqrt(2 D_r h) N(0, 1)`` on each heading after every substep.  Capture
(R <= Rc) is checked after every substep.

Physical parameters travel into compiled code as one float array ``phys``
built by :func:`phys_array` (indices ``V_P`` ... ``ADAPTIVE`` below).
"""
import math

import numpy as np

from hydrotheory._jit import jit
from hydrotheory.fields import dipole_flow_n

__all__ = ["phys_array", "rhs", "advance", "substeps_for", "turn_rate"]

V_P, W_P, D_P, V_E, W_E, D_E, RC, TAU, D_R, SUBSTEPS, ADAPTIVE = range(11)
#: Fraction of the local time scale covered by one adaptive substep.
COURANT = 0.04


def phys_array(params):
    """Pack :class:`hydrotheory.params.Params` into the compiled layout."""
    p, e, g = params.pursuer, params.evader, params.game
    return np.array([p.v, p.varpi, p.D, e.v, e.varpi, e.D, params.Rc, params.tau, g.D_r,
                     float(g.substeps), 1.0 if g.adaptive else 0.0])


@jit
def turn_rate(action, varpi):
    """Angular velocity of action 0 (straight), 1 (+, counterclockwise), 2 (-)."""
    if action == 1:
        return varpi
    if action == 2:
        return -varpi
    return 0.0


@jit
def rhs(xp, yp, tp, xe, ye, te, Om_p, Om_e, phys):
    """Right-hand side of Eqs. (1)-(2) for both agents."""
    cp, sp = math.cos(tp), math.sin(tp)
    ce, se = math.cos(te), math.sin(te)
    dx, dy = xp - xe, yp - ye          # pursuer relative to evader
    up_x, up_y, w_at_p = dipole_flow_n(dx, dy, ce, se, phys[D_E])     # evader's flow at the pursuer
    ue_x, ue_y, w_at_e = dipole_flow_n(-dx, -dy, cp, sp, phys[D_P])   # pursuer's flow at the evader
    return (phys[V_P] * cp + up_x, phys[V_P] * sp + up_y, Om_p + 0.5 * w_at_p,
            phys[V_E] * ce + ue_x, phys[V_E] * se + ue_y, Om_e + 0.5 * w_at_e)


# Taylor coefficients (-1)^k / (2k)! and (-1)^k / (2k+1)! for _rotate.
_C1, _C2, _C3, _C4, _C5, _C6 = (-1 / 2, 1 / 24, -1 / 720, 1 / 40320, -1 / 3628800, 1 / 479001600)
_S1, _S2, _S3, _S4, _S5, _S6 = (-1 / 6, 1 / 120, -1 / 5040, 1 / 362880, -1 / 39916800, 1 / 6227020800)


@jit
def _rotate(c, s, d):
    """(cos, sin) of theta + d from c = cos(theta), s = sin(theta).

    For |d| <= 0.5 the Taylor series to order 13 (truncation < 3e-17) replaces
    the library calls: substeps then need no trigonometry at all.
    """
    if abs(d) > 0.5:
        cd, sd = math.cos(d), math.sin(d)
    else:
        q = d * d
        cd = 1.0 + q * (_C1 + q * (_C2 + q * (_C3 + q * (_C4 + q * (_C5 + q * _C6)))))
        sd = d * (1.0 + q * (_S1 + q * (_S2 + q * (_S3 + q * (_S4 + q * (_S5 + q * _S6))))))
    return c * cd - s * sd, s * cd + c * sd


@jit
def _rhs_cs(xp, yp, cp, sp, xe, ye, ce, se, Om_p, Om_e, phys):
    """Eqs. (1)-(2) given the headings' cosines and sines."""
    dx, dy = xp - xe, yp - ye
    up_x, up_y, w_at_p = dipole_flow_n(dx, dy, ce, se, phys[D_E])
    ue_x, ue_y, w_at_e = dipole_flow_n(-dx, -dy, cp, sp, phys[D_P])
    return (phys[V_P] * cp + up_x, phys[V_P] * sp + up_y, Om_p + 0.5 * w_at_p,
            phys[V_E] * ce + ue_x, phys[V_E] * se + ue_y, Om_e + 0.5 * w_at_e)


@jit
def rk4_step(s, cp, sp, ce, se, Om_p, Om_e, h, phys):
    """One classical RK4 step of size h, in place on s.

    (cp, sp, ce, se) are the cosines and sines of both headings at the start;
    returns them at the end of the step.
    """
    a0, a1, a2, a3, a4, a5 = s[0], s[1], s[2], s[3], s[4], s[5]
    hh = 0.5 * h
    k1 = _rhs_cs(a0, a1, cp, sp, a3, a4, ce, se, Om_p, Om_e, phys)
    cp2, sp2 = _rotate(cp, sp, hh * k1[2])
    ce2, se2 = _rotate(ce, se, hh * k1[5])
    k2 = _rhs_cs(a0 + hh * k1[0], a1 + hh * k1[1], cp2, sp2, a3 + hh * k1[3], a4 + hh * k1[4], ce2, se2,
                 Om_p, Om_e, phys)
    cp3, sp3 = _rotate(cp, sp, hh * k2[2])
    ce3, se3 = _rotate(ce, se, hh * k2[5])
    k3 = _rhs_cs(a0 + hh * k2[0], a1 + hh * k2[1], cp3, sp3, a3 + hh * k2[3], a4 + hh * k2[4], ce3, se3,
                 Om_p, Om_e, phys)
    cp4, sp4 = _rotate(cp, sp, h * k3[2])
    ce4, se4 = _rotate(ce, se, h * k3[5])
    k4 = _rhs_cs(a0 + h * k3[0], a1 + h * k3[1], cp4, sp4, a3 + h * k3[3], a4 + h * k3[4], ce4, se4,
                 Om_p, Om_e, phys)
    h6 = h / 6.0
    dtp = h6 * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2])
    dte = h6 * (k1[5] + 2.0 * k2[5] + 2.0 * k3[5] + k4[5])
    s[0] = a0 + h6 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0])
    s[1] = a1 + h6 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])
    s[2] = a2 + dtp
    s[3] = a3 + h6 * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3])
    s[4] = a4 + h6 * (k1[4] + 2.0 * k2[4] + 2.0 * k3[4] + k4[4])
    s[5] = a5 + dte
    cp, sp = _rotate(cp, sp, dtp)
    ce, se = _rotate(ce, se, dte)
    return cp, sp, ce, se


@jit
def substeps_for(R, phys):
    """Substeps for the next decision: the minimum, refined near contact if adaptive.

    The separation the pair may reach within tau is bounded below by
    R - tau (v_p + v_e + (|D_p| + |D_e|)/R); at that distance a substep must
    not exceed COURANT times the dipole time scale R^2/(|D_p| + |D_e|) nor
    COURANT times the crossing time R / (v_p + v_e + (|D_p| + |D_e|)/R).
    """
    n = int(phys[SUBSTEPS])
    if phys[ADAPTIVE] == 0.0:
        return n
    dsum = abs(phys[D_P]) + abs(phys[D_E])
    vsum = phys[V_P] + phys[V_E]
    tau = phys[TAU]
    r = max(R - tau * (vsum + dsum / R), 0.5 * phys[RC])
    h = COURANT * r / (vsum + dsum / r + 1e-300)
    if dsum > 0.0:
        h = min(h, COURANT * r * r / dsum)
    need = int(math.ceil(tau / h))
    return max(n, min(need, 100_000))


@jit
def advance(s, a_p, a_e, phys, rng):
    """Evolve the state over one decision time with actions (a_p, a_e).

    Returns True as soon as R <= Rc after a substep (the state is then the
    one at that substep).  ``rng`` (a numpy Generator) is used only if D_r > 0.
    """
    Om_p = turn_rate(a_p, phys[W_P])
    Om_e = turn_rate(a_e, phys[W_E])
    R = math.hypot(s[3] - s[0], s[4] - s[1])
    n = substeps_for(R, phys)
    h = phys[TAU] / n
    noise = math.sqrt(2.0 * phys[D_R] * h) if phys[D_R] > 0.0 else 0.0
    rc2 = phys[RC] * phys[RC]
    cp, sp, ce, se = math.cos(s[2]), math.sin(s[2]), math.cos(s[5]), math.sin(s[5])
    captured = False
    for _ in range(n):
        cp, sp, ce, se = rk4_step(s, cp, sp, ce, se, Om_p, Om_e, h, phys)
        if noise > 0.0:
            kp, ke = noise * rng.standard_normal(), noise * rng.standard_normal()
            s[2] += kp
            s[5] += ke
            cp, sp = _rotate(cp, sp, kp)
            ce, se = _rotate(ce, se, ke)
        dx, dy = s[3] - s[0], s[4] - s[1]
        if dx * dx + dy * dy <= rc2:
            captured = True
            break
    return captured
