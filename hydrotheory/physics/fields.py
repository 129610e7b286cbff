r"""One swimmer's flow evaluated on a grid, and the strain axes an observer senses in it.

The figures and movies draw stream lines over the vorticity of a dipole (Fig. 1a, the arena
figure's panel b, the movies' background) and the strain axes of the cue (Eqs. 4-5).  They take
these arrays as data: the grids are evaluated here, point by point with the same kernels the
simulator integrates (:mod:`hydrotheory.physics.dipole`, :mod:`hydrotheory.physics.arena_images`),
so a drawn flow is the simulated flow.  A point where the far-field dipole diverges, or outside an
arena, is NaN.

The extensional axis is the eigenvector of the largest eigenvalue of the strain rate
:math:`E = (\nabla u + \nabla u^T)/2`, the direction along which the observer is stretched.
"""
from __future__ import annotations

import math

import numpy as np

from hydrotheory.physics.arena_images import arena_image_flow
from hydrotheory.physics.dipole import dipole_flow_n, dipole_gradient, dipole_gradient_n, dipole_velocity, \
    dipole_vorticity

__all__ = ["dipole_flow_grid", "arena_flow_grid", "extensional_axis", "dipole_extensional_axis"]


def dipole_flow_grid(D, theta=0.0, half_width=1.0, n=61, r_min=0.12):
    """Velocity (Eq. A5) and vorticity (Eq. A7) of a dipole at the origin on an n x n grid.

    Returns ``(X, Y, U, V, W)``; points closer than ``r_min`` (where the far-field
    dipole diverges) are NaN.
    """
    xs = np.linspace(-half_width, half_width, n)
    X, Y = np.meshgrid(xs, xs)
    U, V, W = (np.full_like(X, np.nan) for _ in range(3))
    for idx in np.ndindex(X.shape):
        dx, dy = X[idx], Y[idx]
        if math.hypot(dx, dy) >= r_min:
            U[idx], V[idx] = dipole_velocity(dx, dy, theta, D)
            W[idx] = dipole_vorticity(dx, dy, theta, D)
    return X, Y, U, V, W


def arena_flow_grid(D, x0, y0, theta, radius, n=121):
    """Velocity, vorticity and gradient of a dipole at (x0, y0) with heading theta in the arena.

    Free-space field (Eqs. A5, A7) plus its images (:func:`hydrotheory.physics.arena_images.arena_image_flow`)
    on an n x n grid over the disc; outside the arena and within 0.06 radius of the dipole, NaN.
    Returns ``(X, Y, U, V, W, G)`` with ``G[..., :]`` = (g_xx, g_xy, g_yx, g_yy).
    """
    xs = np.linspace(-radius, radius, n)
    X, Y = np.meshgrid(xs, xs)
    U, V, W = (np.full_like(X, np.nan) for _ in range(3))
    G = np.full(X.shape + (4,), np.nan)
    nx, ny = math.cos(theta), math.sin(theta)
    for idx in np.ndindex(X.shape):
        x, y = X[idx], Y[idx]
        if math.hypot(x, y) >= radius or math.hypot(x - x0, y - y0) < 0.06 * radius:
            continue
        ux, uy, w = dipole_flow_n(x - x0, y - y0, nx, ny, D)
        g = np.array(dipole_gradient_n(x - x0, y - y0, nx, ny, D))
        iu, iv, gxx, gxy, gyx, gyy = arena_image_flow(x, y, x0, y0, nx, ny, D, radius)
        U[idx], V[idx], W[idx] = ux + iu, uy + iv, w + gyx - gxy
        G[idx] = g + np.array([gxx, gxy, gyx, gyy])
    return X, Y, U, V, W, G


def extensional_axis(gradient) -> float:
    """Angle of the extensional axis of the strain rate for ``gradient`` = (g_xx, g_xy, g_yx, g_yy)."""
    gxx, gxy, gyx, gyy = gradient
    e = np.array([[gxx, 0.5 * (gxy + gyx)], [0.5 * (gxy + gyx), gyy]])
    _, v = np.linalg.eigh(e)
    return math.atan2(v[1, 1], v[0, 1])


def dipole_extensional_axis(dx, dy, theta, D) -> float:
    """:func:`extensional_axis` of a free dipole's gradient at displacement (dx, dy) (the cue of Eqs. 4-5)."""
    return extensional_axis(dipole_gradient(dx, dy, theta, D))
