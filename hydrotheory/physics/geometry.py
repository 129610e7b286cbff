"""Angles of the game (Figs. 1c-d and 5 of the paper).

``phi_alpha`` is the direction of ``x_alpha - x_beta`` in the fixed frame, so
``phi_e = phi_p + pi``.  The bearing of the opponent beta seen by alpha is
``Phi_beta = phi_beta - theta_alpha`` and its relative heading is
``Theta_beta = theta_beta - theta_alpha`` (Sec. II.C).  All angles returned
here are wrapped to (-pi, pi].

:func:`configuration_angles` gathers every angle of one state, and :func:`angle_sketch` picks and
normalises the state that Figs. 1(c)-(d) and 5 draw: the figures take these as data, so a sketch
cannot drift from the conventions the simulator uses.
"""
import math

import numpy as np

from hydrotheory.core.jit import jit, leaf_jit

__all__ = ["wrap_angle", "wrap_angles", "bearing_angle", "relative_heading", "separation", "configuration_angles",
           "normalized_state", "legible_state", "angle_sketch", "trajectory_sketch", "body_frame"]

_TWO_PI = 2.0 * math.pi


@leaf_jit
def wrap_angle(a):
    """Map an angle to (-pi, pi]: pi - (pi - a) mod 2 pi (Python's mod, sign of the divisor).

    The mod is exact and returns y itself for 0 <= y < 2 pi, so the branch that skips its library
    call in that (the usual) case gives the same bits."""
    y = math.pi - a
    if not (0.0 <= y < _TWO_PI):
        y = y % _TWO_PI
    return math.pi - y


@jit
def wrap_angles(a):
    """:func:`wrap_angle` of every element of the 1-d array ``a`` (a new array)."""
    out = np.empty(a.shape[0])
    for i in range(a.shape[0]):
        out[i] = wrap_angle(a[i])
    return out


@leaf_jit
def bearing_angle(x_obs, y_obs, theta_obs, x_tgt, y_tgt):
    """Bearing Phi of the target from the observer's heading (Fig. 1d)."""
    return wrap_angle(math.atan2(y_tgt - y_obs, x_tgt - x_obs) - theta_obs)


@leaf_jit
def relative_heading(theta_obs, theta_tgt):
    """Relative heading Theta = theta_tgt - theta_obs (Fig. 5b)."""
    return wrap_angle(theta_tgt - theta_obs)


@leaf_jit
def separation(x1, y1, x2, y2):
    return math.hypot(x2 - x1, y2 - y1)


# -- the angles of one state, as Figs. 1(c)-(d) and 5 draw them (plain Python) --------------------
def configuration_angles(state) -> dict:
    """All angles of Figs. 1(c)-(d) and 5 for one state ``(x_p, y_p, theta_p, x_e, y_e, theta_e)``,
    wrapped to (-pi, pi].

    phi_e: direction of x_e - x_p; phi_p = phi_e + pi (Fig. 5a);
    Phi_e = phi_e - theta_p, Phi_p = phi_p - theta_e (bearings, Fig. 1d);
    Theta_e = theta_e - theta_p, Theta_p = theta_p - theta_e (Fig. 5b).
    """
    xp, yp, tp, xe, ye, te = (float(v) for v in state)
    phi_e = math.atan2(ye - yp, xe - xp)
    return {
        "theta_p": wrap_angle(tp), "theta_e": wrap_angle(te),
        "phi_e": wrap_angle(phi_e), "phi_p": wrap_angle(phi_e + math.pi),
        "Phi_e": bearing_angle(xp, yp, tp, xe, ye), "Phi_p": bearing_angle(xe, ye, te, xp, yp),
        "Theta_e": relative_heading(tp, te), "Theta_p": relative_heading(te, tp),
        "R": math.hypot(xe - xp, ye - yp),
    }


def normalized_state(state) -> np.ndarray:
    """The state translated to put the pursuer at the origin and scaled to R = 1.

    Every angle of :func:`configuration_angles` is invariant under both, so a
    sketch shows the true angles at a legible size.
    """
    s = np.array(state, dtype=float)
    R = math.hypot(s[3] - s[0], s[4] - s[1])
    return np.array([0.0, 0.0, s[2], (s[3] - s[0]) / R, (s[4] - s[1]) / R, s[5]])


def legible_state(trajectory, lo_deg: float = 25.0, hi_deg: float = 150.0) -> np.ndarray:
    """First recorded state whose angles are all large enough to draw clearly.

    ``trajectory`` rows follow :data:`hydrotheory.sim.game.TRAJECTORY_COLUMNS`; the
    state is columns 1-6.  Falls back to the first row when none qualifies.
    The state is returned as :func:`normalized_state`.
    """
    names = ("theta_p", "theta_e", "phi_e", "Phi_e", "Phi_p", "Theta_e")
    rows = np.asarray(trajectory)
    for row in rows:
        ang = configuration_angles(row[1:7])
        if all(lo_deg <= abs(math.degrees(ang[n])) <= hi_deg for n in names):
            return normalized_state(row[1:7])
    return normalized_state(rows[0, 1:7])


def angle_sketch(state) -> dict:
    """What an angle sketch draws: ``{"state": normalized state, "angles": its configuration_angles}``."""
    s = normalized_state(np.asarray(state, dtype=float))
    return {"state": s, "angles": configuration_angles(s)}


def trajectory_sketch(trajectory) -> dict:
    """:func:`angle_sketch` of the trajectory's :func:`legible_state` (already normalised, so not again)."""
    s = legible_state(trajectory)
    return {"state": s, "angles": configuration_angles(s)}


# -- a swimmer's body frame (the movies' frames of reference) -----------------------------------
def body_frame(x, y, theta, x0, y0, theta0):
    r"""Point(s) ``(x, y)`` and heading(s) ``theta`` in the frame of a swimmer at ``(x0, y0)`` heading
    ``theta0``, turned so that its heading points up; arrays broadcast.  Returns ``(x', y', theta')``
    with ``theta'`` wrapped to [-pi, pi).

    .. math::

        (x', y') = \mathrm{Rot}(\pi/2 - \theta_0)\,(x - x_0, y - y_0), \qquad
        \theta' = \theta - \theta_0 + \pi/2,

    a rigid motion: distances and the bearings of Fig. 1(d) are the same in every frame.
    """
    a = 0.5 * np.pi - np.asarray(theta0, dtype=float)
    c, s = np.cos(a), np.sin(a)
    dx, dy = np.asarray(x, dtype=float) - x0, np.asarray(y, dtype=float) - y0
    th = np.asarray(theta, dtype=float) + a
    return c * dx - s * dy, s * dx + c * dy, (th + np.pi) % (2.0 * np.pi) - np.pi
