r"""Games of designed controllers for the panels of Fig. 2 that no learned game here shows.

The gallery (:mod:`hydrotheory.analysis.gallery_picker`) is filled from learned games first;
a panel left empty is filled from one of these pairs, and the panel says so (its caption
starts with ``designed:``).  Each pair is a full-information controller of Appendix C
(:mod:`hydrotheory.agents.controllers`: heading law ``LAW_CONSTRAINT`` with a Gamma per
decision, Gamma = 0 tailgating and pi mirroring, Eq. C3) or a blind evader, built to show the
strategy the paper describes; its games are labelled by the same recognisers as learned ones,
so a designed game enters a panel only if the recognisers see the panel's strategy in it.

==================================  =====================================  ================
pair                                shows (Sec. IV.B-C)                    panels it fits
==================================  =====================================  ================
tailgating vs straight              hydrodynamic defense: the tailgater    (h)
                                    stalls at R = (D_p + D_e)/(v_p - v_e)
tailgate 4 T0, then Gamma = 2 rad   a countermove to the defense: leaving  (e), (f)
vs straight                         the swimming axis, where the pusher's
                                    flow pushes back, and closing in
mirroring vs straight               rendezvous with a linear escape        (d), (j)
mirroring vs always turning         the twirling trap                      (l), (m)
mirroring vs turning when close     linear escape with a turn at the       (i), (j)
                                    close encounter: straight while far,
                                    turning once R < R_turn (softmax-
                                    linear on Rhat, Table I)
==================================  =====================================  ================

The countermove's Gamma = 2 rad was found by a scan of Gamma over -1.5, -0.6, 0.3, 0.6, 1.0, 1.5,
2.0 and 2.5 rad after a 4 T0 stall (12 games each: only 2.0 and 2.5 captured)
(``tests/test_designed_games.py`` checks that it captures and that staying at Gamma = 0 never
does).  Panel (i), a linear escape with turns at close encounters, needs an evader that reacts to
the distance, which no blind evader (straight, zig-zag, bursts) does: :func:`turn_when_close` is
a softmax-linear policy (Sec. III.A, Eq. 8) on the features of Table I with hand-set weights, a
bias for swimming straight and a weight on F1 = ``Rhat = |D_p|/R^2`` for turning counterclockwise
that outweighs the bias once the pursuer is nearer than ``TURN_RADIUS`` R0 (five capture radii at the
paper's Rc = 0.05 R0; nearer, mirroring captures before the turn, farther, the evader turns before
any close encounter).  A pursuer whose dipole vanishes gives no cue, and the evader then only
swims straight.
"""
from __future__ import annotations

from dataclasses import replace
from typing import Callable, NamedTuple

import numpy as np

from hydrotheory.agents.controllers import strategy_gamma
from hydrotheory.agents.policies import Policy, parse_policy, softmax_policy, straight_policy
from hydrotheory.analysis.gallery_picker import PANELS, TWIRL, EpisodeSummary, describe_episode
from hydrotheory.sim.game import play_episode
from hydrotheory.physics.sensing import feature_width
from hydrotheory.sim.kinematic import controller

__all__ = ["DESIGNED", "GALLERY_LAYOUT", "DesignedPair", "DESIGNED_PAIRS", "designed_games", "COUNTER_GAMMA", "COUNTER_STALL_T0",
           "TURN_RADIUS", "TURN_LOGIT", "turn_when_close"]

#: How the caption of a designed game begins.
DESIGNED = "designed:"
#: What the drawing of Fig. 2(b)-(m) knows of the picks (:func:`hydrotheory.figures.fig2_gallery.fig2_gallery`):
#: the panel rules, the trap a panel zooms on, and how a designed game's caption begins.
GALLERY_LAYOUT = {"panels": PANELS, "zoom_label": TWIRL, "designed_prefix": DESIGNED}
#: The countermove to the defense: tailgate for COUNTER_STALL_T0, then hold Sigma at COUNTER_GAMMA.
COUNTER_GAMMA = 2.0
COUNTER_STALL_T0 = 4.0
#: The distance-reacting evader turns once R < TURN_RADIUS * R0 ...
TURN_RADIUS = 0.25
#: ... with this logit of swimming straight (a gap of 30 is a certainty either side of R_turn).
TURN_LOGIT = 30.0
# Table I features, 0-based: F1 = Rhat, F13 = 1 (the bias)
_RHAT, _BIAS = 0, 12


class DesignedPair(NamedTuple):
    name: str                                        # written on the panel after "designed:"
    pursuer: Callable[[object], Policy]              # params -> policy
    evader: Callable[[object], Policy]


def _countermove(params) -> Policy:
    stall = round(COUNTER_STALL_T0 * params.T0 / params.tau)
    return controller(np.r_[np.full(stall, strategy_gamma("tailgating")), np.full(params.max_decisions, COUNTER_GAMMA)])


def turn_when_close(params) -> Policy:
    """An evader that swims straight while the pursuer is far and turns (``+``) once it is close.

    Softmax-linear on Table I (Sec. III.A): logit TURN_LOGIT for action 0, TURN_LOGIT * Rhat /
    Rhat_turn for action ``+``, with ``Rhat = |D_p|/R^2`` (Appendix B) and Rhat_turn its value at
    R = TURN_RADIUS R0, so the two cross at R_turn.
    """
    xi = np.zeros((3, feature_width(params.features.set)))
    xi[0, _BIAS] = TURN_LOGIT
    rhat_turn = abs(params.pursuer.D) / (TURN_RADIUS * params.game.R0) ** 2
    if rhat_turn > 0:
        xi[1, _RHAT] = TURN_LOGIT / rhat_turn
    return replace(softmax_policy(xi), name="turn when close")


DESIGNED_PAIRS = (
    DesignedPair("tailgating vs straight", lambda p: controller("tailgating"), lambda p: straight_policy()),
    DesignedPair(f"tailgate {COUNTER_STALL_T0:g} T0, then Gamma = {COUNTER_GAMMA:g} vs straight", _countermove,
                 lambda p: straight_policy()),
    DesignedPair("mirroring vs straight", lambda p: controller("mirroring"), lambda p: straight_policy()),
    DesignedPair("mirroring vs always turning", lambda p: controller("mirroring"), lambda p: parse_policy("actions:+")),
    DesignedPair("mirroring vs turning when close", lambda p: controller("mirroring"), turn_when_close),
)


def designed_games(params, games: int, seed: int) -> list[tuple[EpisodeSummary, np.ndarray]]:
    """``games`` labelled games of every designed pair: ``(summary, trajectory)``.

    A summary's key is ``(-1 - pair index, 0, game)``, apart from every learned game's, and its
    caption names the pair and the game (``designed: <pair>, game k``).
    """
    if isinstance(games, bool) or not isinstance(games, int) or games < 1:
        raise ValueError(f"designed games must be an integer >= 1, got {games!r}")
    out = []
    for i, pair in enumerate(DESIGNED_PAIRS):
        pursuer, evader = pair.pursuer(params), pair.evader(params)
        for k in range(games):
            res = play_episode(params, pursuer, evader, seed=seed, episode=k, trajectory=True)
            s = describe_episode(res.trajectory, params, -1 - i, 0, k, res.captured)
            out.append((replace(s, source=f"{DESIGNED} {pair.name}, game {k}"), res.trajectory))
    return out
