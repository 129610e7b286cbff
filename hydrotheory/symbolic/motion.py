r"""Equations of motion (1)-(2) of N swimmers and their reduction to Eqs. (6)-(7), in sympy.

Swimmer i at :math:`(x_i, y_i)` with heading :math:`\theta_i`, speed :math:`v_i`, dipole
strength :math:`D_i`, control :math:`\Omega_i` and Jeffery shape factor :math:`B_i` moves with

.. math::

    \dot{\mathbf x}_i = v_i \mathbf n_i + \sum_{j \ne i} \mathbf u_{D_j, \theta_j}(\mathbf x_i - \mathbf x_j),
    \qquad
    \dot\theta_i = \Omega_i + \tfrac12 \sum_{j \ne i} \omega_{D_j, \theta_j}(\mathbf x_i - \mathbf x_j)
                   + B_i\, \mathbf n_i^\perp\cdot\mathsf E\,\mathbf n_i,

with the dipole field of Eq. (A5) and its vorticity (A7) from :mod:`hydrotheory.symbolic.dipole` (Stokes flow is
linear, so the fields add).  For the pair under the constraint
:math:`\theta_p = 2\phi_e - \Gamma - \theta_e` (Eq. C4) the relative motion closes on
:math:`(R, \Phi_e)` -- the paper's Eqs. (6)-(7) plus the exact dipole terms -- with
:math:`\dot R = (\dot{\mathbf x}_e - \dot{\mathbf x}_p)\cdot\hat{\mathbf r}`,
:math:`\dot\phi_e = (\dot{\mathbf x}_e - \dot{\mathbf x}_p)\cdot\hat{\mathbf r}_\perp / R` and,
since :math:`\dot\theta_p = 2\dot\phi_e - \dot\theta_e` under the constraint,
:math:`\dot\Phi_e = \dot\phi_e - \dot\theta_p = \dot\theta_e - \dot\phi_e`.

>>> rates = swimmer_rates(2)
>>> len(rates), len(rates[0])
(2, 3)
"""
import sympy as sp

from hydrotheory.symbolic.dipole import THETA, dipole_velocity, dipole_vorticity, heading
from hydrotheory.symbolic.flow import X, Y, gradient_tensor
from hydrotheory.symbolic.jeffery import jeffery_rate

__all__ = ["swimmer_symbols", "swimmer_rates", "reduced_rates_with_dipoles"]


def swimmer_symbols(n: int):
    """Symbols (x_i, y_i, theta_i, v_i, D_i, Omega_i, B_i) for i = 0 .. n-1."""
    return [sp.symbols(f"x_{i} y_{i} theta_{i} v_{i} D_{i} Omega_{i} B_{i}", real=True) for i in range(n)]


def _field_at(source, x, y):
    """Velocity and vorticity at (x, y) of the dipole ``source`` = (x_j, y_j, theta_j, v_j, D_j, .)."""
    xj, yj, tj, _, Dj = source[:5]
    dx, dy = x - xj, y - yj
    u = dipole_velocity(Dj, tj, dx, dy)
    w = dipole_vorticity(Dj, THETA).subs({THETA: tj}).subs({X: dx, Y: dy}, simultaneous=True)
    return u, w


def swimmer_rates(n: int, symbols=None):
    """[(dx_i/dt, dy_i/dt, dtheta_i/dt)] of Eqs. (1)-(2) for n swimmers."""
    sw = swimmer_symbols(n) if symbols is None else symbols
    out = []
    for i, row in enumerate(sw):
        x, y, th, v, _, Om = row[:6]
        shape = row[6] if len(row) > 6 else sp.Integer(0)
        n_i = heading(th)
        ux, uy, w = sp.Integer(0), sp.Integer(0), sp.Integer(0)
        for j, src in enumerate(sw):
            if j != i:
                u, wj = _field_at(src, X, Y)
                ux, uy, w = ux + u[0], uy + u[1], w + wj
        at = {X: x, Y: y}
        strain = jeffery_rate(sp.Matrix([ux, uy]), th).subs(at, simultaneous=True)
        out.append((v * n_i[0] + ux.subs(at, simultaneous=True), v * n_i[1] + uy.subs(at, simultaneous=True),
                    Om + w.subs(at, simultaneous=True) / 2 + shape * strain))
    return out


def reduced_rates_with_dipoles(gamma):
    """(dR/dt, dPhi_e/dt) of the constrained pair from Eqs. (1)-(2), as functions of
    (R, Phi_e, phi_e, v_p, v_e, D_p, D_e, Omega_e); independent of phi_e (rotation invariance).

    Returns the expressions and the symbols ``(R, Phi_e, phi_e, v_p, v_e, D_p, D_e, Omega_e)``.
    """
    R, Phi, phi = sp.Symbol("R", positive=True), sp.Symbol("Phi_e", real=True), sp.Symbol("phi_e", real=True)
    v_p, v_e, D_p, D_e, Om_e = sp.symbols("v_p v_e D_p D_e Omega_e", real=True)
    theta_e = Phi + phi - gamma              # Phi_e = theta_e - phi_e + Gamma under the constraint
    theta_p = 2 * phi - gamma - theta_e      # Eq. (C4)
    pursuer = (sp.Integer(0), sp.Integer(0), theta_p, v_p, D_p, sp.Integer(0))
    evader = (R * sp.cos(phi), R * sp.sin(phi), theta_e, v_e, D_e, Om_e)
    (xp, yp, _), (xe, ye, te) = swimmer_rates(2, [pursuer, evader])
    rel = (xe - xp, ye - yp)
    dR = rel[0] * sp.cos(phi) + rel[1] * sp.sin(phi)
    dphi = (-rel[0] * sp.sin(phi) + rel[1] * sp.cos(phi)) / R
    return (dR, te - dphi), (R, Phi, phi, v_p, v_e, D_p, D_e, Om_e)
