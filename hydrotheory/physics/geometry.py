"""Angles of the game (Figs. 1c-d and 5 of the paper).

``phi_alpha`` is the direction of ``x_alpha - x_beta`` in the fixed frame, so
``phi_e = phi_p + pi``.  The bearing of the opponent beta seen by alpha is
``Phi_beta = phi_beta - theta_alpha`` and its relative heading is
``Theta_beta = theta_beta - theta_alpha`` (Sec. II.C).  All angles returned
here are wrapped to (-pi, pi].
"""
import math

from hydrotheory.core.jit import leaf_jit

__all__ = ["wrap_angle", "bearing_angle", "relative_heading", "separation"]


@leaf_jit
def wrap_angle(a):
    """Map an angle to (-pi, pi]."""
    return math.pi - (math.pi - a) % (2.0 * math.pi)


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
