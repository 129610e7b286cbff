r"""The force dipole: two opposite Stokeslets in the limit of small separation (Eqs. A4-A7).

Forces :math:`\bm F^\pm = \pm F\bm n` at :math:`\bm x^\pm = \pm\epsilon\bm n` give

.. math::

    u_i = G_{ij}(\bm x - \bm x^+)F^+_j + G_{ij}(\bm x - \bm x^-)F^-_j
        \simeq -2\epsilon F\, n_k\partial_k G_{ij}(\bm x)\, n_j     \qquad (A4)

to first order in :math:`\epsilon`, and working out the derivative,

.. math::

    \bm u = \frac{D}{|\bm x|}\Big[2\Big(\frac{\bm n\cdot\bm x}{|\bm x|}\Big)^2 - 1\Big]
            \frac{\bm x}{|\bm x|}
          = \frac{D}{r}\cos(2\phi - 2\theta)(\cos\phi, \sin\phi),
    \qquad D = \frac{F\epsilon}{2\pi\nu}                              \qquad (A5)

with stream function and vorticity

.. math::

    \Psi = \frac{D}{2}\sin(2\phi - 2\theta) = D\,\frac{(\bm n\cdot\bm x)(\bm n\times\bm x)}{r^2},
    \qquad \omega = -\Delta\Psi = \frac{2D}{r^2}\sin(2\phi - 2\theta).  \qquad (A6, A7)

Since ``u = G F`` is the response to a force *on* the fluid (see
:mod:`~hydrotheory.symbolic.stokeslet`), ``F > 0`` pushes fluid outwards at both
ends: a pusher, ``D > 0``, whose flow leaves along the axis (``u_r = D/r`` at
``phi = theta``) and enters from the sides; ``D < 0`` is a puller.
"""
import sympy as sp

from hydrotheory.symbolic.flow import X, Y, velocity_from_stream, vorticity
from hydrotheory.symbolic.stokeslet import F, NU, greens_tensor

__all__ = ["D", "THETA", "EPS", "R", "PHI", "heading", "pair_velocity",
           "pair_leading_order", "directional_derivative_form", "dipole_strength",
           "dipole_velocity", "dipole_velocity_polar", "stream_function",
           "stream_function_polar", "dipole_vorticity", "vorticity_polar", "to_polar",
           "axial_radial_velocity"]

D = sp.Symbol("D", real=True, nonzero=True)
THETA = sp.Symbol("theta", real=True)
EPS = sp.Symbol("epsilon", positive=True)
R = sp.Symbol("r", positive=True)
PHI = sp.Symbol("phi", real=True)


def heading(theta=THETA):
    """Unit vector ``n(theta) = (cos theta, sin theta)``."""
    return sp.Matrix([sp.cos(theta), sp.sin(theta)])


def to_polar(expr, r=R, phi=PHI):
    """Substitute ``x = r cos phi, y = r sin phi``."""
    return expr.subs({X: r * sp.cos(phi), Y: r * sp.sin(phi)}, simultaneous=True)


def pair_velocity(eps=EPS, theta=THETA):
    """Exact velocity of the two Stokeslets, left-hand side of Eq. (A4) (corrected)."""
    n = heading(theta)
    force = F * n
    shifted = lambda s: greens_tensor(X - s * n[0], Y - s * n[1])  # noqa: E731
    return shifted(eps) * force + shifted(-eps) * (-force)


def pair_leading_order(eps=EPS, theta=THETA):
    """First-order term of :func:`pair_velocity` in ``eps`` (it vanishes at ``eps = 0``)."""
    u = pair_velocity(EPS, theta)
    return (eps * sp.diff(u, EPS).subs(EPS, 0)).applyfunc(sp.simplify)


def directional_derivative_form(eps=EPS, theta=THETA):
    """Right-hand side of Eq. (A4), ``-2 eps F n_k d_k G_ij n_j``."""
    n = heading(theta)
    g = greens_tensor() * n
    return (-2 * eps * F * (sp.diff(g, X) * n[0] + sp.diff(g, Y) * n[1])).applyfunc(sp.simplify)


def dipole_velocity(strength=D, theta=THETA, x=X, y=Y):
    """First form of Eq. (A5), in Cartesian components."""
    n = heading(theta)
    r = sp.sqrt(x**2 + y**2)
    return strength / r * (2 * ((n[0] * x + n[1] * y) / r) ** 2 - 1) * sp.Matrix([x, y]) / r


def dipole_velocity_polar(strength=D, theta=THETA, r=R, phi=PHI):
    """Second form of Eq. (A5)."""
    return strength / r * sp.cos(2 * phi - 2 * theta) * sp.Matrix([sp.cos(phi), sp.sin(phi)])


def dipole_strength():
    """Dipole intensity ``D`` matching Eq. (A4) to Eq. (A5): ``F eps / (2 pi nu)``."""
    d = sp.Symbol("d")
    residual = pair_leading_order() - dipole_velocity(d)
    point = {X: sp.Rational(3, 2), Y: sp.Rational(1, 3), THETA: sp.Rational(1, 5)}
    (value,) = sp.solve(residual[0].subs(point), d)
    return sp.simplify(value)


def stream_function(strength=D, theta=THETA, x=X, y=Y):
    """Eq. (A6) written algebraically, ``D (n.x)(n x x)/r^2``."""
    n = heading(theta)
    return strength * (n[0] * x + n[1] * y) * (n[0] * y - n[1] * x) / (x**2 + y**2)


def stream_function_polar(strength=D, theta=THETA, phi=PHI):
    """Eq. (A6) as printed, ``D/2 sin(2 phi - 2 theta)``."""
    return strength / 2 * sp.sin(2 * phi - 2 * theta)


def dipole_vorticity(strength=D, theta=THETA):
    """Vorticity of the field derived from the stream function (Eq. A7)."""
    return sp.simplify(vorticity(velocity_from_stream(stream_function(strength, theta))))


def vorticity_polar(strength=D, theta=THETA, r=R, phi=PHI):
    """Eq. (A7), ``2 D / r^2 sin(2 phi - 2 theta)``."""
    return 2 * strength / r**2 * sp.sin(2 * phi - 2 * theta)


def axial_radial_velocity(strength=D, theta=THETA):
    """Radial velocity ``u . x_hat`` on the swimming axis: ``D/r`` (outflow for pushers)."""
    u = to_polar(dipole_velocity(strength, theta)).subs(PHI, theta)
    return sp.simplify(u[0] * sp.cos(theta) + u[1] * sp.sin(theta))
