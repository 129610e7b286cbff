r"""Flow models as plug-ins: what one swimmer stirs, and the boundary that reflects it.

Stokes flow is linear, so the flow felt by a swimmer is the sum of every other swimmer's
field (Eqs. 1-2 of the paper with the opponent's field replaced by that sum).  A *flow model*
is a small set of compiled kernels, selected per swimmer by an integer kind:

* ``flow(kind, dx, dy, nx, ny, strength) -> (u_x, u_y, omega)``: velocity and vorticity at
  displacement ``(dx, dy) = x - x_source`` from a source heading ``(nx, ny)``;
* ``flow_gradient(kind, dx, dy, theta, strength) -> (g_xx, g_xy, g_yx, g_yy)``, with
  ``g_ij = d u_i / d x_j``, which the agents sense (Eqs. 3-5).

Models today (the names of :data:`hydrotheory.core.params.FLOW_MODEL_NAMES`, in kind order):

``DIPOLE`` (0)
    the two-dimensional point force dipole of Appendix A, Eqs. (A5) and (A7): ``strength``
    is ``D`` (> 0 pusher, < 0 puller); kernels in :mod:`hydrotheory.physics.dipole`; images for
    the plane wall and the arena.
``SOURCE_DIPOLE`` (1)
    the source dipole of a squirmer's far field, irrotational, decaying as 1/r^2; kernels in
    :mod:`hydrotheory.physics.source_dipole`; images for the plane wall
    (:mod:`hydrotheory.physics.wall_source_images`, generated from
    :func:`hydrotheory.symbolic.wall.source_dipole_with_images`), none yet for the arena (refused
    there by :class:`~hydrotheory.core.params.Params`).

Each model also gives :func:`flow_scale`: the strength of a force dipole whose speed bound
|D|/r is at least the model's own at every r >= Rc/2, which the adaptive substeps
(:func:`hydrotheory.physics.dynamics.substeps_for`) read from the swimmer table.

Adding a model: a kernel module, its name in ``FLOW_MODEL_NAMES``, a branch in :func:`flow`,
:func:`flow_gradient`, :func:`flow_gradient_n` and :func:`flow_scale`, its images or their
refusal (``FLOWS_WITH_IMAGES`` of :mod:`hydrotheory.core.params`), and an entry in ``tests/test_flow_models.py``, which holds every
registered model to its sympy field; the game loop never changes.  The *boundary hooks* :func:`image_flow` and :func:`image_gradient` add the
field of the images that a wall makes of a source -- including a swimmer's own images, which
move and turn it; ``FREE`` (the paper's unbounded plane) has none, and the step kernel does
not call the hooks for it.

The boundary reaches the compiled code as one pair of floats, its kind and its size
(:func:`boundary_of`): ``(FREE, 0)``, ``(PLANE, 0)`` for the no-slip wall y = 0, or
``(ARENA, R_a)`` for the no-slip circular arena of radius R_a centred at the origin
(:mod:`hydrotheory.physics.arena_images`), so that the arena's radius travels with its kind
through every kernel that takes a boundary (dynamics, sensing, the learner) as one argument.
"""
from hydrotheory.core.jit import leaf_jit
from hydrotheory.core.params import FLOW_MODEL_NAMES
from hydrotheory.physics.dipole import dipole_flow_n, dipole_gradient, dipole_gradient_n
from hydrotheory.physics.arena_images import arena_image_flow
from hydrotheory.physics.source_dipole import source_dipole_flow_n, source_dipole_gradient, source_dipole_gradient_n
from hydrotheory.physics.wall_images import wall_image_flow
from hydrotheory.physics.wall_source_images import wall_source_image_flow

__all__ = ["DIPOLE", "SOURCE_DIPOLE", "FLOW_MODELS", "FREE", "BOUNDARIES", "flow", "flow_gradient", "flow_gradient_n",
           "flow_scale", "image_flow", "image_gradient", "PLANE", "ARENA", "boundary_of"]

#: Kind of each flow model by name (the ``flow`` of a swimmer's parameters).
FLOW_MODELS = {name: kind for kind, name in enumerate(FLOW_MODEL_NAMES)}
DIPOLE, SOURCE_DIPOLE = FLOW_MODELS["dipole"], FLOW_MODELS["source_dipole"]
FREE, PLANE, ARENA = 0, 1, 2
#: Kind of each boundary by name (``game.wall``): the paper's unbounded plane, or a no-slip wall
#: y = 0 with the fluid above it (images of :mod:`hydrotheory.physics.wall_images`).
BOUNDARIES = {"none": FREE, "plane": PLANE}


def boundary_of(kind: int, arena_radius: float = 0.0) -> tuple:
    """The (kind, size) pair the kernels receive: the arena's radius for the ``ARENA``, else 0."""
    if kind == ARENA:
        if not arena_radius > 0.0:
            raise ValueError(f"an arena needs a positive radius, got {arena_radius!r}")
        return float(ARENA), float(arena_radius)
    return float(kind), 0.0


def flow_scale(kind: int, strength: float, Rc: float) -> float:
    """The strength of a force dipole whose speed bound |D|/r bounds the flow of model ``kind`` at
    every r >= Rc/2 (the closest two swimmers come): |D| for the dipole, whose speed is
    |D cos 2(phi - theta)|/r; 2|D|/Rc for the source dipole, whose speed is |D|/r^2."""
    if kind == SOURCE_DIPOLE:
        return 2.0 * abs(strength) / Rc
    return abs(strength)


@leaf_jit
def flow(kind, dx, dy, nx, ny, strength):
    """(u_x, u_y, omega) of the source's flow at displacement (dx, dy)."""
    if kind == SOURCE_DIPOLE:
        return source_dipole_flow_n(dx, dy, nx, ny, strength)
    return dipole_flow_n(dx, dy, nx, ny, strength)


@leaf_jit
def flow_gradient(kind, dx, dy, theta, strength):
    """Velocity gradient (g_xx, g_xy, g_yx, g_yy) of the source's flow at displacement (dx, dy)."""
    if kind == SOURCE_DIPOLE:
        return source_dipole_gradient(dx, dy, theta, strength)
    return dipole_gradient(dx, dy, theta, strength)


@leaf_jit
def flow_gradient_n(kind, dx, dy, nx, ny, strength):
    """:func:`flow_gradient` for a source heading vector (nx, ny) (the integrator's form)."""
    if kind == SOURCE_DIPOLE:
        return source_dipole_gradient_n(dx, dy, nx, ny, strength)
    return dipole_gradient_n(dx, dy, nx, ny, strength)


@leaf_jit
def _wall_images(x, y, xs, ys, nx, ny, kind, strength):
    """(u, g) of the plane wall's images of a source of model ``kind``."""
    if kind == SOURCE_DIPOLE:
        return wall_source_image_flow(x, y, xs, ys, nx, ny, strength)
    return wall_image_flow(x, y, xs, ys, nx, ny, strength)


@leaf_jit
def image_flow(boundary, x, y, xs, ys, nx, ny, kind, strength):
    """Flow (u_x, u_y, omega) at (x, y) of the images of a source at (xs, ys); none in free space."""
    if boundary[0] == PLANE:
        ux, uy, gxx, gxy, gyx, gyy = _wall_images(x, y, xs, ys, nx, ny, kind, strength)
        return ux, uy, gyx - gxy
    if boundary[0] == ARENA:
        ux, uy, gxx, gxy, gyx, gyy = arena_image_flow(x, y, xs, ys, nx, ny, strength, boundary[1])
        return ux, uy, gyx - gxy
    return 0.0, 0.0, 0.0


@leaf_jit
def image_gradient(boundary, x, y, xs, ys, nx, ny, kind, strength):
    """Velocity gradient (g_xx, g_xy, g_yx, g_yy) at (x, y) of the images of a source at (xs, ys)."""
    if boundary[0] == PLANE:
        _, _, gxx, gxy, gyx, gyy = _wall_images(x, y, xs, ys, nx, ny, kind, strength)
        return gxx, gxy, gyx, gyy
    if boundary[0] == ARENA:
        _, _, gxx, gxy, gyx, gyy = arena_image_flow(x, y, xs, ys, nx, ny, strength, boundary[1])
        return gxx, gxy, gyx, gyy
    return 0.0, 0.0, 0.0, 0.0
