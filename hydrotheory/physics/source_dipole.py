r"""Flow of a two-dimensional source (potential) dipole, as compiled kernels: the far field of a
squirmer-like body whose surface slip, not a force pair, stirs the fluid
(:func:`hydrotheory.symbolic.swimmers.source_dipole` derives it from its stream function).

With the displacement ``x = (dx, dy)`` from the source, its heading ``n``, ``c = n . x`` and
``r = |x|``:

.. math::

    u_i = \frac{B}{r^2}\Big(\frac{2 c\,x_i}{r^2} - n_i\Big), \qquad \omega = 0,

    g_{ij} = \partial_j u_i = \frac{2B}{r^4}\big(n_j x_i + n_i x_j + c\,\delta_{ij}\big)
             - \frac{8 B c\,x_i x_j}{r^6}.

``B > 0`` pushes the fluid ahead of the swimmer forward.  Irrotational, so it turns no swimmer;
it decays as 1/r^2 (the force dipole as 1/r) and is polar: it changes sign under
theta -> theta + pi.  ``tests/test_flow_models.py`` holds these kernels to the sympy field.
"""
import math

from hydrotheory.core.jit import leaf_jit

__all__ = ["source_dipole_flow_n", "source_dipole_gradient_n", "source_dipole_gradient"]


@leaf_jit
def source_dipole_flow_n(dx, dy, nx, ny, B):
    """Velocity and vorticity (ux, uy, 0) for the heading vector (nx, ny)."""
    r2 = dx * dx + dy * dy
    c = nx * dx + ny * dy
    a = B / r2
    f = 2.0 * c / r2
    return a * (f * dx - nx), a * (f * dy - ny), 0.0


@leaf_jit
def source_dipole_gradient_n(dx, dy, nx, ny, B):
    """Velocity-gradient tensor (g_xx, g_xy, g_yx, g_yy), g_ij = d u_i / d x_j."""
    r2 = dx * dx + dy * dy
    r4 = r2 * r2
    c = nx * dx + ny * dy
    a = 2.0 * B / r4
    b = 8.0 * B * c / (r4 * r2)
    cross = a * (nx * dy + ny * dx)
    return a * (2.0 * nx * dx + c) - b * dx * dx, cross - b * dx * dy, cross - b * dx * dy, \
        a * (2.0 * ny * dy + c) - b * dy * dy


@leaf_jit
def source_dipole_gradient(dx, dy, theta, B):
    """:func:`source_dipole_gradient_n` for the heading angle theta."""
    return source_dipole_gradient_n(dx, dy, math.cos(theta), math.sin(theta), B)
