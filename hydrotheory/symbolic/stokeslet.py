r"""The two-dimensional Stokeslet (Appendix A, Eqs. A1-A3).

Green's function, Eq. (A3), and velocity :math:`u_i = G_{ij} F_j`, Eq. (A2):

.. math::

    G_{ij}(\bm x) = \frac{1}{4\pi\nu}\Big[-\delta_{ij}\ln\frac{|\bm x|}{L}
                    + \frac{x_i x_j}{|\bm x|^2}\Big].

The pressure is *derived* from the Stokes equation away from the origin,
:math:`\nu\Delta\bm u = \nabla p`, with the harmonic ansatz
:math:`p = c\,\bm F\cdot\bm x/|\bm x|^2`; this gives :math:`c = 1/(2\pi)`,

.. math::

    p(\bm x) = \frac{\bm F\cdot\bm x}{2\pi|\bm x|^2} + p_\infty ,

not the three-dimensional :math:`\bm F\cdot\bm x/(4\pi|\bm x|^3)` printed after (A3).

**Sign of the point force.** With :math:`\sigma_{ij} = -p\delta_{ij} + \nu(\partial_i u_j
+ \partial_j u_i)` (here :math:`\nu` plays the dynamic viscosity) and
:math:`\nabla\cdot\bm u = 0`, :math:`\partial_j\sigma_{ij} = \nu\Delta u_i - \partial_i p`.
By the divergence theorem the strength of the delta function is the traction
integrated over any circle around the origin,

.. math::

    \oint \sigma\cdot\hat{\bm x}\, ds = -\bm F \quad\Longrightarrow\quad
    \nu\Delta\bm u - \nabla p = -\bm F\,\delta(\bm x),

independent of the radius: the outer fluid pulls on the disc with :math:`-\bm F`,
balancing a force :math:`+\bm F` applied *to* the fluid.  So ``u = G F`` is the
flow of a force ``F`` exerted on the fluid, and Eq. (A1) as printed has the
opposite sign of the forcing (see :mod:`hydrotheory.symbolic.audit`).
"""
from functools import lru_cache

import sympy as sp

from hydrotheory.symbolic.flow import X, Y, divergence, gradient_tensor, laplacian

__all__ = ["NU", "F", "L_REF", "greens_tensor", "force_vector", "stokeslet_velocity",
           "pressure_for", "stokeslet_pressure", "stokes_residual",
           "traction_on_circle", "forcing_coefficient", "is_incompressible"]

NU, F, L_REF = sp.symbols("nu F L", positive=True)
#: Direction of the point force.
THETA_F = sp.Symbol("theta", real=True)


def greens_tensor(x=X, y=Y, nu=NU, length=L_REF):
    """Matrix ``G_ij`` of Eq. (A3)."""
    r2 = x**2 + y**2
    xs = (x, y)
    return sp.Matrix(2, 2, lambda i, j: (-sp.KroneckerDelta(i, j) * sp.log(sp.sqrt(r2) / length)
                                         + xs[i] * xs[j] / r2) / (4 * sp.pi * nu))


def force_vector(strength=F, heading=THETA_F):
    """Point force ``F n(heading)``."""
    return strength * sp.Matrix([sp.cos(heading), sp.sin(heading)])


def stokeslet_velocity(force=None, x=X, y=Y):
    """Velocity ``u_i = G_ij F_j`` of Eq. (A2)."""
    force = force_vector() if force is None else force
    return greens_tensor(x, y) * force


def _harmonic_dipole(force, x=X, y=Y):
    return (force[0] * x + force[1] * y) / (x**2 + y**2)


def stokes_residual(u, p, x=X, y=Y, nu=NU):
    r"""``nu Lap u - grad p``; zero away from the origin for a Stokes flow."""
    return nu * laplacian(u, x, y) - sp.Matrix([sp.diff(p, x), sp.diff(p, y)])


def pressure_for(u, force=None):
    """Pressure ``c F.x/|x|^2`` with ``c`` solved from ``nu Lap u = grad p`` at a point."""
    force = force_vector() if force is None else force
    c = sp.Symbol("c")
    res = stokes_residual(u, c * _harmonic_dipole(force))[0]
    point = {X: 1, Y: sp.Rational(1, 3), THETA_F: sp.Rational(1, 5)}
    (value,) = sp.solve(res.subs(point), c)
    return sp.simplify(value) * _harmonic_dipole(force)


@lru_cache(maxsize=None)
def stokeslet_pressure():
    """Pressure of the 2D Stokeslet, derived (``p_inf = 0``): ``F.x / (2 pi |x|^2)``."""
    force = force_vector()
    return pressure_for(stokeslet_velocity(force), force)


def traction_on_circle(u, p, radius=None, nu=NU):
    r"""``oint sigma . x_hat ds`` over the circle ``|x| = radius`` (a 2-vector)."""
    a = sp.Symbol("a", positive=True) if radius is None else radius
    ph = sp.Symbol("varphi", real=True)
    g = gradient_tensor(u)
    sigma = -p * sp.eye(2) + nu * (g + g.T)
    normal = sp.Matrix([X, Y]) / sp.sqrt(X**2 + Y**2)
    on_circle = (sigma * normal).subs({X: a * sp.cos(ph), Y: a * sp.sin(ph)}, simultaneous=True)
    integrand = on_circle.applyfunc(lambda e: sp.expand(sp.expand_trig(sp.simplify(e * a))))
    return integrand.applyfunc(lambda e: sp.simplify(sp.integrate(e, (ph, 0, 2 * sp.pi))))


@lru_cache(maxsize=None)
def forcing_coefficient():
    """``k`` in ``nu Lap u - grad p = k F delta(x)`` for ``u = G F``, from the traction.

    Returns ``-1``: the printed ``+1`` of Eq. (A1) is the opposite convention.
    """
    force = force_vector()
    traction = traction_on_circle(stokeslet_velocity(force), stokeslet_pressure())
    k = sp.simplify((traction.T * force)[0] / (force.T * force)[0])
    assert sp.simplify(traction - k * force) == sp.zeros(2, 1), "traction not parallel to F"
    return k


def is_incompressible(u=None):
    """``div u == 0`` (exact)."""
    u = stokeslet_velocity() if u is None else u
    return sp.simplify(divergence(u)) == 0
