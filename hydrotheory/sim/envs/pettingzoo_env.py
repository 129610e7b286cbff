"""PettingZoo ``ParallelEnv``: every swimmer acts at every decision time (Sec. III).

Agents ``pursuer`` and ``evader`` for the paper's game, ``pursuer_0, ..., evader_0, ...`` for teams
(``n_pursuers``, ``n_evaders``); each observes the raw cues (omega, L, S) of Eqs. (3)-(5) of the
total flow gradient and the 13 features of Table I (``Box(16,)`` float64, ``Box(34,)`` with the 18
extended features of Appendix B for ``features.set = "extended"``, with the finite bounds
of :meth:`hydrotheory.sim.envs.swimmers.Swimmers.observation_bounds`,
:data:`hydrotheory.sim.envs.swimmers.OBSERVATION_NAMES`) and chooses one of ``Discrete(3)``:
0 straight, 1 '+', 2 '-'.  Rewards per decision: -1 to each pursuer, +1 to each live evader
(for the pair the zero-sum game; returns -T / +T).  A caught evader terminates; the capture of
the last evader terminates every agent; reaching Tmax truncates every live agent.

Seeding as in :class:`hydrotheory.sim.envs.gymnasium_env.MicroswimmerEnv`:
``reset(seed=s)`` is episode 0 of root ``s``, each later ``reset()`` the next
episode (``hydrotheory.sim.game.episode_rng(s, k)``).  With both agents' actions
given from outside the stream is used only by rotational noise.
``options={"init": [...]}`` sets the start state; other keys are ignored.
``render_mode="rgb_array"``: ``render()`` returns the frame of every swimmer over the speed of the
superposed flow (:mod:`hydrotheory.sim.envs.render`).
"""
from __future__ import annotations

import functools

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from hydrotheory.sim.envs.gymnasium_env import EpisodeStreams
from hydrotheory.sim.envs.render import RENDER_FPS, RENDER_MODES, SwimmerRenderer, check_render_mode, env_frame
from hydrotheory.sim.envs.swimmers import REWARD, Swimmers
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.params import Params

__all__ = ["PursuitEvasionEnv", "parallel_env"]


class PursuitEvasionEnv(ParallelEnv):
    metadata = {"name": "hydrotheory_pursuit_evasion_v0", "render_modes": list(RENDER_MODES), "render_fps": RENDER_FPS,
                "is_parallelizable": True}

    def __init__(self, params: Params | None = None, render_mode=None, n_pursuers: int = 1, n_evaders: int = 1):
        self.render_mode = check_render_mode(render_mode)
        for name, n in (("n_pursuers", n_pursuers), ("n_evaders", n_evaders)):
            if isinstance(n, bool) or int(n) != n or not 1 <= n <= 64:
                raise HydrotheoryError(f"{name} must be an integer in [1, 64], got {n!r}")
        self.pair = Swimmers(params, int(n_pursuers), int(n_evaders))
        self._renderer = SwimmerRenderer.of(self.pair, render_mode)
        self.possible_agents = list(self.pair.agents)
        self.agents: list[str] = []
        self._streams = EpisodeStreams()

    @functools.lru_cache(maxsize=None)
    def observation_space(self, agent):
        low, high = self.pair.observation_bounds(agent)
        return spaces.Box(low, high, dtype=np.float64)

    @functools.lru_cache(maxsize=None)
    def action_space(self, agent):
        return spaces.Discrete(3)

    def reset(self, seed: int | None = None, options: dict | None = None):
        self.pair.reset(self._streams.next(seed), init=(options or {}).get("init"))
        self.agents = list(self.possible_agents)
        if self._renderer is not None:
            self._renderer.reset(self.pair.st)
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
        live = list(self.agents)
        captured, truncated = self.pair.step_all([actions.get(a, -1) if a in live else -1
                                                  for a in self.possible_agents])
        if self._renderer is not None:
            self._renderer.record(self.pair.st)
        obs, infos = self._observations(), self._infos()
        rewards = {a: REWARD[self.pair.role(a)] for a in live}
        caught = {a: self.pair.alive[self.pair.index[a]] == 0 for a in live}
        terms = {a: bool(captured or caught[a]) for a in live}
        truncs = {a: bool(truncated and not terms[a]) for a in live}
        self.agents = [a for a in live if not (terms[a] or truncs[a])]
        return obs, rewards, terms, truncs, infos

    def render(self):
        """With ``render_mode="rgb_array"``: the (H, W, 3) uint8 frame of the swimmers over their flow
        (:mod:`hydrotheory.sim.envs.render`); None without a render mode."""
        return env_frame(self._renderer, self.pair)

    def close(self):
        pass


def parallel_env(params: Params | None = None, render_mode=None, n_pursuers: int = 1,
                 n_evaders: int = 1) -> PursuitEvasionEnv:
    """The PettingZoo parallel environment (PettingZoo's conventional constructor name)."""
    return PursuitEvasionEnv(params=params, render_mode=render_mode, n_pursuers=n_pursuers, n_evaders=n_evaders)
