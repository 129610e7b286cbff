"""Angles of the game (Figs. 1c-d and 5 of the paper).

``phi_alpha`` is the direction of ``x_alpha - x_beta`` in the fixed frame, so
``phi_e = phi_p + pi``.  The bearing of the opponent beta seen by alpha is
``Phi_beta = phi_beta - theta_alpha`` and its relative heading is
``Theta_beta = theta_beta - theta_alpha`` (Sec. II.C).  All angles returned
here are wrapped to (-pi, pi].
"""
import math

import numpy as np

from hydrotheory.core.jit import jit, leaf_jit

__all__ = ["wrap_angle", "wrap_angles", "bearing_angle", "relative_heading", "separation"]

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
