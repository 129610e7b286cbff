r"""The cue law: a pursuer that holds mirroring/tailgating from the strain cue alone (Appendix C).

The pursuer reads only the strain angle gamma = atan2(S, L) of the evader's
flow (Appendix B; :mod:`hydrotheory.physics.sensing`).  With the code's (the paper's)
definition, gamma = 4 Phi_e - 2 Theta_e + pi for a pusher evader and
4 Phi_e - 2 Theta_e for a puller.  Appendix C: 2 Phi_e - Theta_e =
Phi_p + Phi_e - pi, so with Sigma = Phi_e + Phi_p,

.. math::

    \gamma = 2\Sigma - \pi \ (\text{pusher}), \qquad \gamma = 2\Sigma - 2\pi \ (\text{puller}),

and both mirroring (Sigma = 0) and tailgating (Sigma = pi) mean the *same*
cue, gamma* = pi for a pusher and 0 for a puller (mod 2 pi): the cue cannot
tell the two apart (the 180-degree ambiguity), and holding gamma at gamma*
enforces one or the other, whichever is nearer.

Control: the pursuer's own turn changes gamma by d gamma / d theta_p = -4 + 2
= -2 (Phi_e and Theta_e both drop by d theta_p), so turning '+' lowers gamma.
With the error e = gamma - gamma*, the law is

    '+' if sin e > b,   '-' if sin e < -b,   straight otherwise,

a bang-bang law with a dead band b on sin e.  It is a softmax-linear
policy of the existing kind (:func:`hydrotheory.agents.policies.softmax_policy`) on
features F2 = sin gamma, F3 = cos gamma and F13 = 1 with logits
beta (s, -s, b) for actions ('+', '-', straight) where
s = sin(gamma - gamma*) = F2 cos gamma* - F3 sin gamma*; the inverse
temperature beta sets how sharp the law is (beta -> infinity:
deterministic).  So it runs through :func:`hydrotheory.sim.game.play_episodes`
unchanged, with all the seeding guarantees.
"""
from __future__ import annotations

import math

import numpy as np

from hydrotheory.core.errors import HydrotheoryError

__all__ = ["F_SIN", "F_COS", "F_ONE", "target_gamma", "cue_weights"]

#: Index of sin gamma, cos gamma and the constant in the features of Table I (0-based).
F_SIN, F_COS, F_ONE = 1, 2, 12


def target_gamma(params) -> float:
    """gamma* held by mirroring and tailgating: pi for a pusher evader, 0 for a puller."""
    D = params.evader.D
    if D == 0:
        raise HydrotheoryError("evader.D = 0: the evader makes no flow, so the cue gamma is undefined; "
                               "the cue controller needs evader.D != 0")
    return math.pi if D > 0 else 0.0


def cue_weights(params, band: float = 0.43, beta: float = 50.0, offset: float = 0.0) -> np.ndarray:
    """xi (3 x 13) of the softmax-linear form of the law; rows: straight, '+', '-'.

    ``offset`` holds gamma at gamma* + offset instead, i.e. Sigma at
    offset/2 or offset/2 + pi (a control experiment: offset = 0 is the
    mirroring/tailgating law).
    """
    if not (math.isfinite(band) and 0.0 <= band <= 1.0):
        raise HydrotheoryError(f"band must be in [0, 1] (a threshold on sin(gamma - gamma*)), got {band!r}")
    if not (math.isfinite(beta) and 0.0 < beta <= 1e4):
        raise HydrotheoryError(f"beta must be in (0, 1e4], got {beta!r}")
    if not math.isfinite(offset):
        raise HydrotheoryError(f"offset must be a finite angle, got {offset!r}")
    g = target_gamma(params) + offset
    xi = np.zeros((3, 13))
    s = np.zeros(13)
    s[F_SIN], s[F_COS] = math.cos(g), -math.sin(g)    # s . F = sin(gamma - gamma*)
    xi[1] = beta * s
    xi[2] = -beta * s
    xi[0, F_ONE] = beta * band
    return xi
