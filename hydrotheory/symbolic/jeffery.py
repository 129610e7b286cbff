r"""Jeffery's rotation of an elongated swimmer by the strain rate, in two dimensions.

An axisymmetric body of aspect ratio :math:`\lambda` in a linear flow turns at (Jeffery 1922)

.. math::

    \dot{\mathbf n} = \boldsymbol\Omega \mathbf n + B\,(\mathsf E\mathbf n
                       - (\mathbf n\cdot\mathsf E\mathbf n)\,\mathbf n),
    \qquad B = \frac{\lambda^2 - 1}{\lambda^2 + 1} \in [-1, 1],

with :math:`\mathsf E` and :math:`\boldsymbol\Omega` the symmetric and antisymmetric parts of
:math:`\nabla\mathbf u`.  In the plane, :math:`\mathbf n = (\cos\theta, \sin\theta)` and
:math:`\dot{\mathbf n} = \dot\theta\,\mathbf n_\perp`, so projecting on
:math:`\mathbf n_\perp = (-\sin\theta, \cos\theta)`:

.. math::

    \dot\theta = \tfrac12\omega + B\,\mathbf n_\perp\cdot\mathsf E\,\mathbf n ,

the paper's Eq. (2) (:math:`B = 0`, a disc or a sphere) plus the strain term its conclusions
propose.  :func:`jeffery_rate` is the strain term; :func:`heading_rate_from_director` derives the
whole rate from the director equation, and the tests check that for :math:`B = 1` the swimmer
turns toward the extensional axis of a pure strain.

>>> import sympy as sp
>>> th, e = sp.symbols("theta e", real=True)
>>> sp.simplify(jeffery_rate(sp.Matrix([e * X, -e * Y]), th))
-e*sin(2*theta)
"""
import sympy as sp

from hydrotheory.symbolic.dipole import heading
from hydrotheory.symbolic.flow import X, Y, gradient_tensor

__all__ = ["X", "Y", "strain_rate", "jeffery_rate", "heading_rate_from_director"]


def strain_rate(u):
    """E = (grad u + grad u^T)/2 of a planar field u(x, y)."""
    g = gradient_tensor(u)
    return (g + g.T) / 2


def jeffery_rate(u, theta):
    """n_perp . E n: the strain-rate part of dtheta/dt per unit B."""
    n = heading(theta)
    n_perp = sp.Matrix([-n[1], n[0]])
    return (n_perp.T * strain_rate(u) * n)[0, 0]


def heading_rate_from_director(u, theta, B):
    """dtheta/dt = n_perp . dn/dt from Jeffery's director equation."""
    n = heading(theta)
    g = gradient_tensor(u)
    E, W = (g + g.T) / 2, (g - g.T) / 2
    ndot = W * n + B * (E * n - (n.T * E * n)[0, 0] * n)
    n_perp = sp.Matrix([-n[1], n[0]])
    return (n_perp.T * ndot)[0, 0]
