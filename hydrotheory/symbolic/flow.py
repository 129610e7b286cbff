r"""Two-dimensional flow kinematics shared by every derivation.

Cartesian coordinates ``x, y`` (:data:`X`, :data:`Y`); a velocity field is a
2-vector :class:`sympy.Matrix` of expressions in them.

.. math::

    \bm u = (\partial_y \Psi, -\partial_x \Psi), \qquad
    \omega = \partial_x u_y - \partial_y u_x = -\Delta\Psi, \qquad
    g_{ij} = \partial_j u_i .

In the frame of an observer with heading :math:`\theta_\alpha` (columns of
:math:`Q = [\bm n_\alpha, \bm n_\alpha^\perp]`) the gradient reads
:math:`g' = Q^T g Q`, and the three independent components of Sec. II.C are

.. math::

    \omega = g'_{yx} - g'_{xy}, \qquad \mathcal L = g'_{xx}, \qquad
    \mathcal S = \tfrac12 (g'_{xy} + g'_{yx}).
"""
import sympy as sp

__all__ = ["X", "Y", "velocity_from_stream", "vorticity", "divergence", "laplacian",
           "gradient_tensor", "rotation", "to_frame", "frame_components", "at_point"]

X, Y = sp.symbols("x y", real=True)


def velocity_from_stream(psi, x=X, y=Y):
    """Velocity ``(d_y psi, -d_x psi)`` of a stream function (Eq. A5 from A6)."""
    return sp.Matrix([sp.diff(psi, y), -sp.diff(psi, x)])


def vorticity(u, x=X, y=Y):
    """Scalar vorticity ``d_x u_y - d_y u_x`` (Eqs. 3 and A7)."""
    return sp.diff(u[1], x) - sp.diff(u[0], y)


def divergence(u, x=X, y=Y):
    return sp.diff(u[0], x) + sp.diff(u[1], y)


def laplacian(f, x=X, y=Y):
    """Laplacian of a scalar, or componentwise of a vector field."""
    if isinstance(f, sp.MatrixBase):
        return f.applyfunc(lambda c: laplacian(c, x, y))
    return sp.diff(f, x, 2) + sp.diff(f, y, 2)


def gradient_tensor(u, x=X, y=Y):
    """``g[i, j] = d u_i / d x_j``."""
    return sp.Matrix(2, 2, lambda i, j: sp.diff(u[i], (x, y)[j]))


def rotation(angle):
    """Rotation matrix by ``angle``; its columns are ``n(angle)`` and ``n_perp``."""
    c, s = sp.cos(angle), sp.sin(angle)
    return sp.Matrix([[c, -s], [s, c]])


def to_frame(g, heading):
    """Components ``Q^T g Q`` of a tensor in the frame whose x axis is ``n(heading)``."""
    q = rotation(heading)
    return q.T * g * q


def frame_components(g, heading=0):
    """``(omega, L, S)`` of the gradient ``g`` seen in the frame of ``heading`` (Eqs. 3-5)."""
    gp = to_frame(g, heading)
    return gp[1, 0] - gp[0, 1], gp[0, 0], (gp[0, 1] + gp[1, 0]) / 2


def at_point(expr, px, py, x=X, y=Y):
    """Evaluate an expression (or matrix) at ``(x, y) = (px, py)``."""
    return expr.subs({x: px, y: py}, simultaneous=True)
