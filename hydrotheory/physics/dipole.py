r"""Flow of a two-dimensional force dipole (Appendix A), as compiled kernels.

All kernels take the displacement ``(dx, dy) = x - x_source`` of the point
from the dipole, the dipole's heading ``theta`` and its strength ``D``
(``D > 0`` pusher, ``D < 0`` puller).  With ``c = n . x`` and ``r = |x|``:

.. math::

    u_i = D\,x_i\,\frac{2c^2 - r^2}{r^4}
        = \frac{D}{r}\cos(2\phi - 2\theta)\,(\cos\phi, \sin\phi)      \qquad (A5)

    \omega = \partial_x u_y - \partial_y u_x
           = \frac{4 D c\,(n \times x)}{r^4}
           = \frac{2D}{r^2}\sin(2\phi - 2\theta)                      \qquad (A7)

The algebraic forms avoid trigonometry in the hot loop; the symbolic module
(:mod:`hydrotheory.symbolic`) derives the same expressions from the Stokeslet
and a test compares them on random configurations.
"""
import math

from hydrotheory.core.jit import jit, leaf_jit

__all__ = ["dipole_velocity", "dipole_vorticity", "dipole_gradient", "dipole_gradient_n", "dipole_flow_n"]


@leaf_jit
def dipole_flow_n(dx, dy, nx, ny, D):
    """Velocity and vorticity (ux, uy, omega), Eqs. (A5) and (A7), for heading vector (nx, ny).

    The integrator's kernel: the heading's cosine and sine come precomputed.
    """
    r2 = dx * dx + dy * dy
    inv_r4 = 1.0 / (r2 * r2)
    c = nx * dx + ny * dy
    f = D * (2.0 * c * c - r2) * inv_r4
    cross = nx * dy - ny * dx  # r sin(phi - theta)
    return dx * f, dy * f, 4.0 * D * c * cross * inv_r4


@jit
def dipole_velocity(dx, dy, theta, D):
    """Velocity (ux, uy) of the dipole at displacement (dx, dy), Eq. (A5)."""
    ux, uy, _ = dipole_flow_n(dx, dy, math.cos(theta), math.sin(theta), D)
    return ux, uy


@jit
def dipole_vorticity(dx, dy, theta, D):
    """Vorticity d_x u_y - d_y u_x of the dipole at (dx, dy), Eq. (A7)."""
    return dipole_flow_n(dx, dy, math.cos(theta), math.sin(theta), D)[2]


@leaf_jit
def dipole_gradient(dx, dy, theta, D):
    """Velocity-gradient tensor g_ij = d u_i / d x_j, returned as (g_xx, g_xy, g_yx, g_yy).

    Differentiating u_i = D x_i f with f = (2c^2 - r^2)/r^4 gives
    g_ij = D [delta_ij f + x_i ((4 c n_j - 2 x_j)/r^4 - 4 (2c^2 - r^2) x_j / r^6)].
    """
    return dipole_gradient_n(dx, dy, math.cos(theta), math.sin(theta), D)


@leaf_jit
def dipole_gradient_n(dx, dy, nx, ny, D):
    """:func:`dipole_gradient` for the heading vector (nx, ny)."""
    r2 = dx * dx + dy * dy
    r4 = r2 * r2
    c = nx * dx + ny * dy
    q = 2.0 * c * c - r2
    f = q / r4
    hx = (4.0 * c * nx - 2.0 * dx) / r4 - 4.0 * q * dx / (r4 * r2)
    hy = (4.0 * c * ny - 2.0 * dy) / r4 - 4.0 * q * dy / (r4 * r2)
    return D * (f + dx * hx), D * dx * hy, D * dy * hx, D * (f + dy * hy)
