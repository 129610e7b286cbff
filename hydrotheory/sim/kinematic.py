r"""Games of the full-information pursuers of Appendix C against a policy evader.

The pursuer's heading is imposed at every RK4 stage by a heading law of
:mod:`hydrotheory.agents.controllers` (``LAW_CONSTRAINT``: Eq. C4, Gamma = pi mirroring,
Gamma = 0 tailgating; ``LAW_PURSUIT``: ideal pure pursuit of the evader or of its image),
with unbounded turning rate.  Everything else is the paper's game, played by the one step
kernel (:mod:`hydrotheory.sim.step`): the pursuer is advected by the evader's flow and the
evader advected and rotated by the pursuer's; the vorticity acting on the pursuer is
overridden by the constraint; substeps are ``REFINE`` times the simulator's; capture is checked
at every substep; rotational noise (``game.D_r``) kicks the evader's heading only.

``Gammas`` is an array of Gamma per decision, the last one repeated, so a controller can switch
strategy at a chosen decision (Fig. 3).  Trajectories use
:data:`hydrotheory.sim.game.TRAJECTORY_COLUMNS` with ``action_p = -1`` (no discrete action).
"""
from __future__ import annotations

import numpy as np

from hydrotheory.agents.controllers import LAW_CONSTRAINT, LAW_PURSUIT, strategy_gamma
from hydrotheory.agents.policies import Policy, controller_policy
from hydrotheory.core.batch import run_batch
from hydrotheory.sim.game import EpisodeResult, episode_rng, game_of, play_game, random_start
from hydrotheory.sim.step import REFINE

__all__ = ["LAW_CONSTRAINT", "LAW_PURSUIT", "REFINE", "controller", "play_kinematic", "kinematic_episodes"]


def controller(strategy, law: int = LAW_CONSTRAINT) -> Policy:
    """The controller policy of ``strategy``: 'mirroring', 'tailgating' or an array of Gamma per decision."""
    if isinstance(strategy, str):
        return controller_policy(law, [strategy_gamma(strategy)], name=strategy)
    arr = np.asarray(strategy, dtype=np.float64).reshape(-1)
    if arr.size == 0 or not np.all(np.isfinite(arr)):
        raise ValueError("Gammas must be a non-empty array of finite angles")
    return controller_policy(law, arr, name="controller")


def play_kinematic(params, strategy, evader: Policy, *, seed: int = 0, episode: int = 0, init=None,
                   trajectory: bool = False, law: int = LAW_CONSTRAINT, labels: bool = False) -> EpisodeResult:
    """One game of the kinematic pursuer against ``evader``.

    ``strategy``: 'mirroring', 'tailgating' or an array of Gamma per decision.
    The random start (and the evader's stream) is that of
    :func:`hydrotheory.sim.game.play_episode`; the pursuer's initial heading is
    replaced by the constrained one.
    """
    rng = episode_rng(seed, episode)
    start = random_start(params, rng)
    s = start if init is None else np.array(init, dtype=np.float64).reshape(6)
    return play_game(game_of(params, [controller(strategy, law), evader]), s, rng, trajectory=trajectory,
                     labels=labels)


def _play_one(spec, seed, k):
    params, strategy, evader, law = spec
    res = play_kinematic(params, strategy, evader, seed=seed, episode=k, law=law)
    return res.T, res.captured


def kinematic_episodes(params, strategy, evader: Policy, n: int, *, seed: int = 0, workers: int = 1,
                       progress: bool = False, law: int = LAW_CONSTRAINT):
    """(T, captured) of ``n`` games from random starts; independent of ``workers``."""
    return run_batch(_play_one, (params, strategy, evader, law), n, seed=seed, workers=workers,
                     progress=progress, desc=f"{strategy} vs {evader.name}")
