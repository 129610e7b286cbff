"""PettingZoo ``ParallelEnv``: both swimmers act at every decision time (Sec. III).

Agents ``pursuer`` and ``evader``; each observes the raw cues (omega, L, S)
of Eqs. (3)-(5) and the 13 features of Table I (``Box(16,)`` float64,
:data:`hydrotheory.sim.envs.swimmer_pair.OBSERVATION_NAMES`) and chooses one of
``Discrete(3)``: 0 straight, 1 '+', 2 '-'.  Rewards per decision: -1 to the
pursuer, +1 to the evader (the zero-sum game; returns -T / +T).  Capture
(R <= Rc) terminates both agents; reaching Tmax truncates both.

Seeding as in :class:`hydrotheory.sim.envs.gymnasium_env.MicroswimmerEnv`:
``reset(seed=s)`` is episode 0 of root ``s``, each later ``reset()`` the next
episode (``hydrotheory.sim.game.episode_rng(s, k)``).  With both agents' actions
given from outside the stream is used only by rotational noise.
``options={"init": [...]}`` sets the start state; other keys are ignored.
"""
from __future__ import annotations

import functools

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from hydrotheory.sim.envs.gymnasium_env import EpisodeStreams
from hydrotheory.sim.envs.swimmer_pair import AGENTS, REWARD, SwimmerPair, observation_bounds
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.params import Params

__all__ = ["PursuitEvasionEnv", "parallel_env"]


class PursuitEvasionEnv(ParallelEnv):
    metadata = {"name": "hydrotheory_pursuit_evasion_v0", "render_modes": [], "is_parallelizable": True}

    def __init__(self, params: Params | None = None, render_mode=None):
        if render_mode is not None:
            raise HydrotheoryError("PursuitEvasionEnv has no render modes")
        self.render_mode = None
        self.possible_agents = list(AGENTS)
        self.agents: list[str] = []
        self.pair = SwimmerPair(params)
        self._streams = EpisodeStreams()
        self._low, self._high = observation_bounds()

    @functools.lru_cache(maxsize=None)
    def observation_space(self, agent):
        return spaces.Box(self._low, self._high, dtype=np.float64)

    @functools.lru_cache(maxsize=None)
    def action_space(self, agent):
        return spaces.Discrete(3)

    def reset(self, seed: int | None = None, options: dict | None = None):
        self.pair.reset(self._streams.next(seed), init=(options or {}).get("init"))
        self.agents = list(AGENTS)
        return self._observations(), self._infos()

    def _observations(self):
        return {a: self.pair.observation(a) for a in self.agents}

    def _infos(self):
        return {a: self.pair.info() for a in self.agents}

    def step(self, actions: dict):
        if not self.agents:
            raise HydrotheoryError("step() after the game ended; call reset()")
        missing = [a for a in self.agents if a not in actions]
        if missing:
            raise HydrotheoryError(f"step() needs an action for every live agent; missing {missing[0]!r}")
        for a in self.agents:
            if not self.action_space(a).contains(actions[a]):
                raise HydrotheoryError(f"action of {a} must be 0, 1 or 2, got {actions[a]!r}")
        captured, truncated = self.pair.step(actions["pursuer"], actions["evader"])
        obs, infos = self._observations(), self._infos()
        rewards = {a: REWARD[a] for a in self.agents}
        terms = {a: captured for a in self.agents}
        truncs = {a: truncated for a in self.agents}
        if captured or truncated:
            self.agents = []
        return obs, rewards, terms, truncs, infos

    def close(self):
        pass


def parallel_env(params: Params | None = None, render_mode=None) -> PursuitEvasionEnv:
    """The PettingZoo parallel environment (PettingZoo's conventional constructor name)."""
    return PursuitEvasionEnv(params=params, render_mode=render_mode)
