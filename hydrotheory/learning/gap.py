r"""The duality gap of a pursuer-evader pair: how far it is from an equilibrium of the game.

With :math:`V(P, E) = \langle T\rangle / T_{max}` (the pursuer minimises, the evader maximises),

.. math::

    G(P, E) = \max_e V(P, e) - \min_p V(p, E) \;\ge\; 0,

zero exactly at a Nash equilibrium (NashConv in the game-theory literature; Johanson et al. 2011,
Lanctot et al. 2017).  Each best response is approximated by a fresh learner of the same class
(the natural actor-critic of :mod:`hydrotheory.learning.training`, from xi = 0) trained against
the frozen side for ``episodes`` games, then frozen and evaluated on ``eval_episodes`` fresh games:
a finite budget gives a lower bound on each max / min, so G is a **lower bound** that grows with
the budget, which is reported with every number.  Either side may be a
:class:`hydrotheory.agents.mixtures.Mixture` (a population with weights): the best response is
trained against the mixture (one member drawn per game) and V against a mixture is the average
over its member draws.  The bracket ``[min_p V(p, E), max_e V(P, e)]`` contains the value of the
game as far as the best responses found it.

Seeds: the evader's best response trains with ``child_seed(seed, 0)``, the pursuer's with
``child_seed(seed, 1)``; their evaluations use ``child_seed(seed, 2)`` and ``child_seed(seed, 3)``;
V(P, E) itself ``child_seed(seed, 4)``.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from hydrotheory.agents.mixtures import as_mixture
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.params import Params
from hydrotheory.core.seeding import child_seed
from hydrotheory.core.stats import mean_sem
from hydrotheory.learning.training import train_learner
from hydrotheory.sim.game import play_episode

__all__ = ["GapResult", "mixed_value", "duality_gap", "gap_responses"]


@dataclass(frozen=True)
class GapResult:
    """G = upper - lower with both best responses' budgets (all values in units of Tmax)."""

    value: float               # V(P, E)
    value_sem: float
    upper: float               # max_e V(P, e): P against the evader's best response
    upper_sem: float
    lower: float               # min_p V(p, E): the pursuer's best response against E
    lower_sem: float
    gap: float
    gap_sem: float
    episodes: int              # best-response training games, each side
    eval_episodes: int
    seed: int

    def as_dict(self) -> dict:
        return asdict(self)


def mixed_value(params: Params, pursuer, evader, n: int, seed: int) -> tuple[float, float, np.ndarray]:
    """(mean T/Tmax, sem, T) of n games; a mixture side plays the member drawn for each game."""
    P, E = as_mixture(pursuer), as_mixture(evader)
    T = np.empty(n, dtype=np.int64)
    for k in range(n):
        p, e = P.policies[P.member(seed, (k, 0))], E.policies[E.member(seed, (k, 1))]
        T[k] = play_episode(params, p, e, seed=seed, episode=k).T
    mean, sem = mean_sem(T / params.max_decisions)
    return mean, sem, T


def _check(episodes, eval_episodes, seed):
    for name, v, lo in (("episodes", episodes, 1), ("eval_episodes", eval_episodes, 2), ("seed", seed, 0)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < lo:
            raise HydrotheoryError(f"{name} must be an integer >= {lo}, got {v!r}")


def duality_gap(params: Params, pursuer, evader, **options) -> GapResult:
    """G(P, E) with best responses of ``episodes`` training games each (module docstring)."""
    return gap_responses(params, pursuer, evader, **options)[0]


def gap_responses(params: Params, pursuer, evader, *, episodes: int = 3000, eval_episodes: int = 500,
                  seed: int = 0, progress: bool = False) -> tuple[GapResult, dict]:
    """(G(P, E), the best responses): ``{role: (LearnerResult, T of its evaluation games)}``, where the
    evader answers ``pursuer`` and the pursuer answers ``evader``."""
    _check(episodes, eval_episodes, seed)
    v, v_sem, _ = mixed_value(params, pursuer, evader, eval_episodes, child_seed(seed, 4))
    br_e = train_learner(params, "evader", as_mixture(pursuer), episodes, seed=child_seed(seed, 0),
                         progress=progress)
    up, up_sem, T_up = mixed_value(params, pursuer, br_e.policy, eval_episodes, child_seed(seed, 2))
    br_p = train_learner(params, "pursuer", as_mixture(evader), episodes, seed=child_seed(seed, 1),
                         progress=progress)
    lo, lo_sem, T_lo = mixed_value(params, br_p.policy, evader, eval_episodes, child_seed(seed, 3))
    g = GapResult(v, v_sem, up, up_sem, lo, lo_sem, up - lo, math.hypot(up_sem, lo_sem), int(episodes),
                  int(eval_episodes), int(seed))
    return g, {"evader": (br_e, T_up), "pursuer": (br_p, T_lo)}
