"""Gymnasium single-agent view of the game: one learner, the opponent a frozen policy.

``MicroswimmerEnv(role="pursuer", opponent="random")`` is the setting of one
training phase of Sec. III.B: the learner controls ``role``, the opponent
plays a frozen :class:`hydrotheory.agents.policies.Policy` (or a command-line KIND:
``random``, ``straight``, ``pure-pursuit:N_P``, ``FILE.npz``).

* Observation: ``Box(16,)`` float64, the raw cues (omega, L, S) and the 13
  features of Table I (:data:`hydrotheory.sim.envs.swimmers.OBSERVATION_NAMES`); ``Box(34,)``
  with ``features.set = "extended"``, F14..F31 of Appendix B following
  (:func:`hydrotheory.sim.envs.swimmers.observation_names`).
* Action: ``Discrete(3)``: 0 straight, 1 '+' (counterclockwise), 2 '-'.
* Reward per decision: -1 for the pursuer, +1 for the evader (return -T / +T).
* ``terminated`` at capture (R <= Rc); ``truncated`` at Tmax: the cap is a
  time limit, the observation carries no clock.

Seeding: ``reset(seed=s)`` starts episode 0 of root seed ``s``; each later
``reset()`` moves to the next episode, whose stream is
``hydrotheory.sim.game.episode_rng(s, k)`` as in ``play_episodes``.
``options={"init": [x_p, y_p, theta_p, x_e, y_e, theta_e]}`` replaces the
random start; other option keys are ignored.

``render_mode="rgb_array"``: ``render()`` returns the (H, W, 3) uint8 frame of the swimmers over
the speed of their flow (:mod:`hydrotheory.sim.envs.render`).

Registered as ``hydrotheory/Pursuit-v0`` and ``hydrotheory/Evasion-v0``.
"""
from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from hydrotheory.sim.envs.render import RENDER_FPS, RENDER_MODES, SwimmerRenderer, check_render_mode, env_frame
from hydrotheory.sim.envs.swimmers import REWARD, SwimmerPair
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.sim.game import episode_rng
from hydrotheory.core.params import Params
from hydrotheory.agents.policies import Policy, parse_policy, random_policy

__all__ = ["MicroswimmerEnv"]


class EpisodeStreams:
    """Root seed and episode counter: the stream of episode k is ``episode_rng(root, k)``."""

    def __init__(self):
        self.root: int | None = None
        self.episode = -1

    def next(self, seed: int | None) -> np.random.Generator:
        if seed is not None:
            self.root, self.episode = int(seed), 0
        else:
            if self.root is None:
                self.root = int(np.random.SeedSequence().entropy)
            self.episode += 1
        return episode_rng(self.root, self.episode)


def as_policy(opponent) -> Policy:
    if opponent is None:
        return random_policy()
    if isinstance(opponent, Policy):
        return opponent
    return parse_policy(str(opponent))


class MicroswimmerEnv(gym.Env):
    metadata = {"render_modes": list(RENDER_MODES), "render_fps": RENDER_FPS}

    def __init__(self, role: str = "pursuer", opponent=None, params: Params | None = None, render_mode=None):
        if role not in REWARD:
            raise HydrotheoryError(f"role must be 'pursuer' or 'evader', got {role!r}")
        self.render_mode = check_render_mode(render_mode)
        self.role = role
        self.other = "evader" if role == "pursuer" else "pursuer"
        self.opponent = as_policy(opponent)
        seats = [random_policy(), self.opponent] if role == "pursuer" else [self.opponent, random_policy()]
        self.pair = SwimmerPair(params, policies=seats)       # a controller opponent keeps its heading law
        self._renderer = SwimmerRenderer.of(self.pair, render_mode)
        low, high = self.pair.observation_bounds(role)
        self.observation_space = spaces.Box(low, high, dtype=np.float64)
        self.action_space = spaces.Discrete(3)
        self._streams = EpisodeStreams()

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self._np_random = self._streams.next(seed)
        self.pair.reset(self._np_random, init=(options or {}).get("init"))
        if self._renderer is not None:
            self._renderer.reset(self.pair.st)
        return self.pair.observation(self.role), self.pair.info()

    def step(self, action):
        if not self.action_space.contains(action):
            raise HydrotheoryError(f"action must be 0, 1 or 2, got {action!r}")
        # The stream is consumed in the game's order: pursuer's action, then evader's.
        if self.role == "pursuer":
            a_p = int(action)
            a_e = self.pair.policy_action("evader", self.opponent)
        else:
            a_p = self.pair.policy_action("pursuer", self.opponent)
            a_e = int(action)
        captured, truncated = self.pair.step(a_p, a_e)
        if self._renderer is not None:
            self._renderer.record(self.pair.st)
        return self.pair.observation(self.role), REWARD[self.role], captured, truncated, self.pair.info()

    def render(self):
        """With ``render_mode="rgb_array"``: the (H, W, 3) uint8 frame of the swimmers over their flow
        (:mod:`hydrotheory.sim.envs.render`); None without a render mode."""
        return env_frame(self._renderer, self.pair)
