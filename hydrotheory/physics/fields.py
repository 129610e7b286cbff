r"""One swimmer's flow evaluated on a grid, and the strain axes an observer senses in it.

The figures and movies draw stream lines over the vorticity of a dipole (Fig. 1a, the arena
figure's panel b, the movies' background) and the strain axes of the cue (Eqs. 4-5).  They take
these arrays as data: the grids are evaluated here, point by point through the flow registry the
simulator integrates (:mod:`hydrotheory.physics.flows`: a swimmer's flow model and its
boundary's images), so a drawn flow is the simulated flow, whichever the model.  A point where the
far field diverges, or outside an arena, is NaN.

The extensional axis is the eigenvector of the largest eigenvalue of the strain rate
:math:`E = (\nabla u + \nabla u^T)/2`, the direction along which the observer is stretched.
"""
from __future__ import annotations

import math

import numpy as np

from hydrotheory.physics.flows import ARENA, DIPOLE, boundary_of, flow, flow_gradient, flow_gradient_n, image_flow, \
    image_gradient

__all__ = ["dipole_flow_grid", "arena_flow_grid", "extensional_axis", "dipole_extensional_axis"]


def dipole_flow_grid(D, theta=0.0, half_width=1.0, n=61, r_min=0.12, kind=DIPOLE):
    """Velocity and vorticity of a swimmer's flow (model ``kind`` of :mod:`hydrotheory.physics.flows`;
    the force dipole, Eqs. A5 and A7, by default) at the origin on an n x n grid.

    Returns ``(X, Y, U, V, W)``; points closer than ``r_min`` (where the far field diverges) are NaN.
    """
    xs = np.linspace(-half_width, half_width, n)
    X, Y = np.meshgrid(xs, xs)
    U, V, W = (np.full_like(X, np.nan) for _ in range(3))
    nx, ny = math.cos(theta), math.sin(theta)
    for idx in np.ndindex(X.shape):
        dx, dy = X[idx], Y[idx]
        if math.hypot(dx, dy) >= r_min:
            U[idx], V[idx], W[idx] = flow(kind, dx, dy, nx, ny, D)
    return X, Y, U, V, W


def arena_flow_grid(D, x0, y0, theta, radius, n=121, kind=DIPOLE):
    """Velocity, vorticity and gradient of a swimmer at (x0, y0) with heading theta in the arena.

    Free-space field (model ``kind``; the force dipole, Eqs. A5 and A7, by default) plus its images
    (:func:`hydrotheory.physics.flows.image_flow`, the arena's of
    :mod:`hydrotheory.physics.arena_images`) on an n x n grid over the disc; outside the arena and
    within 0.06 radius of the swimmer, NaN.  Returns ``(X, Y, U, V, W, G)`` with
    ``G[..., :]`` = (g_xx, g_xy, g_yx, g_yy).
    """
    arena = boundary_of(ARENA, radius)
    xs = np.linspace(-radius, radius, n)
    X, Y = np.meshgrid(xs, xs)
    U, V, W = (np.full_like(X, np.nan) for _ in range(3))
    G = np.full(X.shape + (4,), np.nan)
    nx, ny = math.cos(theta), math.sin(theta)
    for idx in np.ndindex(X.shape):
        x, y = X[idx], Y[idx]
        if math.hypot(x, y) >= radius or math.hypot(x - x0, y - y0) < 0.06 * radius:
            continue
        ux, uy, w = flow(kind, x - x0, y - y0, nx, ny, D)
        g = np.array(flow_gradient_n(kind, x - x0, y - y0, nx, ny, D))
        iu, iv, _ = image_flow(arena, x, y, x0, y0, nx, ny, kind, D)
        gxx, gxy, gyx, gyy = image_gradient(arena, x, y, x0, y0, nx, ny, kind, D)
        U[idx], V[idx], W[idx] = ux + iu, uy + iv, w + gyx - gxy
        G[idx] = g + np.array([gxx, gxy, gyx, gyy])
    return X, Y, U, V, W, G


def extensional_axis(gradient) -> float:
    """Angle of the extensional axis of the strain rate for ``gradient`` = (g_xx, g_xy, g_yx, g_yy)."""
    gxx, gxy, gyx, gyy = gradient
    e = np.array([[gxx, 0.5 * (gxy + gyx)], [0.5 * (gxy + gyx), gyy]])
    _, v = np.linalg.eigh(e)
    return math.atan2(v[1, 1], v[0, 1])


def dipole_extensional_axis(dx, dy, theta, D, kind=DIPOLE) -> float:
    """:func:`extensional_axis` of a free swimmer's gradient at displacement (dx, dy) (the cue of Eqs. 4-5)."""
    return extensional_axis(flow_gradient(kind, dx, dy, theta, D))
