"""The two swimmers stepped one decision at a time, for the environment wrappers.

This is :func:`hydrotheory.sim.game.run_episode` opened up: the same compiled kernels of the
one step kernel (:func:`hydrotheory.sim.step.advance`, :func:`hydrotheory.sim.step.sense_all`,
:func:`hydrotheory.sim.step.choose_all`) called once per decision from Python, with the random
stream consumed in the same order (pursuer's action, evader's action, substep noise) and the
episode stream :func:`hydrotheory.sim.game.episode_rng`.  An agent whose actions come from
outside draws nothing, so with deterministic external actions an environment episode
reproduces ``play_episode`` with a ``sequence_policy`` exactly.

Observation of one agent, 16 float64 values (``OBSERVATION_NAMES``): the raw cues (omega, L, S)
of Eqs. (3)-(5) in its own frame, then the 13 features of Table I (with memory mu).
"""
from __future__ import annotations

import math

import numpy as np

from hydrotheory.agents.policies import N_ACTIONS, Policy, choose_action, random_policy
from hydrotheory.core.params import Params
from hydrotheory.physics.dynamics import WORK_COLUMNS
from hydrotheory.physics.geometry import bearing_angle
from hydrotheory.physics.sensing import N_FEATURES, total_cues
from hydrotheory.sim.game import game_of, random_start
from hydrotheory.sim.step import advance, nearest_opponents, sense_all

__all__ = ["SwimmerPair", "OBSERVATION_NAMES", "AGENTS", "observation_bounds"]

AGENTS = ("pursuer", "evader")
_F = ("Rhat", "sin_gamma", "cos_gamma", "sin_2gamma", "cos_2gamma", "omega")
OBSERVATION_NAMES = (("omega", "L", "S") + tuple(f"F{i + 1}_{n}" for i, n in enumerate(_F))
                     + tuple(f"F{i + 7}_memory_{n}" for i, n in enumerate(_F)) + ("F13_bias",))
REWARD = {"pursuer": -1.0, "evader": 1.0}   # per decision (Sec. III): returns -T and +T


def observation_bounds() -> tuple[np.ndarray, np.ndarray]:
    """Box bounds: harmonics in [-1, 1], Rhat >= 0, cues and vorticity unbounded.

    The bias feature is always 1; its bound is [0, 1] so that wrappers that
    normalise by the bounds do not divide by zero.
    """
    inf, one = np.inf, [-1.0, 1.0]
    feats = [[0.0, inf]] + [one] * 4 + [[-inf, inf]]          # F1..F6; memories F7..F12 alike
    rows = [[-inf, inf]] * 3 + feats + feats + [[0.0, 1.0]]
    arr = np.array(rows)
    return arr[:, 0].copy(), arr[:, 1].copy()


class SwimmerPair:
    """State, features and random stream of one game; ``step`` advances one decision tau."""

    def __init__(self, params: Params | None = None):
        self.params = params or Params()
        self.game = game_of(self.params, [random_policy(), random_policy()])
        self.needs = np.ones(2, dtype=np.bool_)
        self.mu = self.params.features.mu
        self.max_decisions = self.params.max_decisions
        self.half_step = {a: 0.5 * self.game.table[i, 1] * self.params.tau for i, a in enumerate(AGENTS)}
        self.st = np.zeros((2, 3))
        self.alive = np.ones(2, dtype=np.int64)
        self.target = np.array([1, 0], dtype=np.int64)
        self.work = np.zeros((2, WORK_COLUMNS))
        self.k = 0
        self.captured = False
        self.F = np.zeros((2, N_FEATURES))
        self._probs = np.zeros(N_ACTIONS)
        self._pstate = {a: np.zeros(1) for a in AGENTS}
        self.rng = None

    @property
    def s(self) -> np.ndarray:
        """The paper's state (x_p, y_p, theta_p, x_e, y_e, theta_e), a view."""
        return self.st.reshape(6)

    @property
    def features(self) -> dict:
        return {a: self.F[i] for i, a in enumerate(AGENTS)}

    def reset(self, rng: np.random.Generator, init=None) -> None:
        """Random start (Sec. III.B) drawn from ``rng``, or the explicit state ``init``."""
        self.rng = rng
        start = random_start(self.params, rng)
        self.st = (start if init is None else np.array(init, dtype=np.float64)).reshape(2, 3).copy()
        self.alive[:] = 1
        self.k = 0
        self.captured = False
        for a in AGENTS:
            self._pstate[a][:] = 0.0
        nearest_opponents(self.st, self.alive, self.game.table, self.target)
        self._sense(first=True)

    def _sense(self, first: bool) -> None:
        sense_all(self.F, self.st, np.ones(2, dtype=np.int64), self.game.table, self.needs, self.mu, first)

    def bearing(self, agent: str) -> float:
        """Bearing of the opponent seen by ``agent`` (Phi_e for the pursuer, Phi_p for the evader)."""
        i = AGENTS.index(agent)
        j = 1 - i
        st = self.st
        return bearing_angle(st[i, 0], st[i, 1], st[i, 2], st[j, 0], st[j, 1])

    def observation(self, agent: str) -> np.ndarray:
        cues = total_cues(self.st, np.ones(2, dtype=np.int64), self.game.table, AGENTS.index(agent))
        return np.concatenate([np.asarray(cues, dtype=np.float64), self.F[AGENTS.index(agent)]])

    def policy_action(self, agent: str, policy: Policy) -> int:
        """Action of a frozen policy for ``agent`` at the current decision (draws from the stream)."""
        return int(choose_action(policy.kind, policy.ints, policy.weights, self.k, self.F[AGENTS.index(agent)],
                                 self.bearing(agent), self.half_step[agent], self._pstate[agent],
                                 self._probs, self.rng))

    def step(self, a_p: int, a_e: int) -> tuple[bool, bool]:
        """Integrate one decision time; returns (captured, truncated at Tmax)."""
        actions = np.array([int(a_p), int(a_e)], dtype=np.int64)
        self.captured = advance(self.st, self.alive, actions, self.game.table, self.game.consts, self.game.seats,
                                self.k, self.target, self.work, self.rng) > 0
        self.k += 1
        self._sense(first=False)
        return self.captured, (not self.captured) and self.k >= self.max_decisions

    def info(self) -> dict:
        s = self.s
        return {"decisions": self.k, "R": math.hypot(s[3] - s[0], s[4] - s[1]), "captured": self.captured,
                "T_over_Tmax": self.k / self.max_decisions}
