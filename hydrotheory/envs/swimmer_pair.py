"""The two swimmers stepped one decision at a time, for the environment wrappers.

This is :func:`hydrotheory.game.run_episode` opened up: the same compiled
kernels (:func:`hydrotheory.dynamics.advance`, :func:`hydrotheory.game.sense_into`,
:func:`hydrotheory.sensing.frame_cues`, :func:`hydrotheory.policies.choose_action`)
called once per decision from Python, with the random stream consumed in the
same order (pursuer's action, evader's action, substep noise) and the episode
stream :func:`hydrotheory.game.episode_rng`.  An agent whose actions come from
outside draws nothing, so with deterministic external actions an environment
episode reproduces ``play_episode`` with a ``sequence_policy`` exactly.

Observation of one agent, 16 float64 values (``OBSERVATION_NAMES``): the raw
cues (omega, L, S) of Eqs. (3)-(5) in its own frame, then the 13 features of
Table I (with memory mu).
"""
from __future__ import annotations

import math

import numpy as np

from hydrotheory.dynamics import TAU, W_E, W_P, advance, phys_array
from hydrotheory.game import random_start, sense_into
from hydrotheory.geometry import bearing_angle
from hydrotheory.params import Params
from hydrotheory.policies import Policy, choose_action
from hydrotheory.sensing import N_FEATURES, frame_cues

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
        self.phys = phys_array(self.params)
        self.mu = self.params.features.mu
        self.max_decisions = self.params.max_decisions
        self.half_step = {"pursuer": 0.5 * self.phys[W_P] * self.phys[TAU],
                          "evader": 0.5 * self.phys[W_E] * self.phys[TAU]}
        self.s = np.zeros(6)
        self.k = 0
        self.captured = False
        self.features = {a: np.zeros(N_FEATURES) for a in AGENTS}
        self._probs = np.zeros(3)
        self._pstate = {a: np.zeros(1) for a in AGENTS}
        self.rng = None

    def reset(self, rng: np.random.Generator, init=None) -> None:
        """Random start (Sec. III.B) drawn from ``rng``, or the explicit state ``init``."""
        self.rng = rng
        start = random_start(self.params, rng)
        self.s = start if init is None else np.array(init, dtype=np.float64).reshape(6)
        self.k = 0
        self.captured = False
        for a in AGENTS:
            self._pstate[a][:] = 0.0
        self._sense(first=True)

    def _sense(self, first: bool) -> None:
        for a in AGENTS:
            sense_into(self.features[a], self.s, a == "pursuer", self.phys, self.mu, first)

    def bearing(self, agent: str) -> float:
        """Bearing of the opponent seen by ``agent`` (Phi_e for the pursuer, Phi_p for the evader)."""
        s = self.s
        if agent == "pursuer":
            return bearing_angle(s[0], s[1], s[2], s[3], s[4])
        return bearing_angle(s[3], s[4], s[5], s[0], s[1])

    def observation(self, agent: str) -> np.ndarray:
        s = self.s
        if agent == "pursuer":
            cues = frame_cues(s[0], s[1], s[2], s[3], s[4], s[5], self.params.evader.D)
        else:
            cues = frame_cues(s[3], s[4], s[5], s[0], s[1], s[2], self.params.pursuer.D)
        return np.concatenate([np.asarray(cues, dtype=np.float64), self.features[agent]])

    def policy_action(self, agent: str, policy: Policy) -> int:
        """Action of a frozen policy for ``agent`` at the current decision (draws from the stream)."""
        return int(choose_action(policy.kind, policy.ints, policy.weights, self.k, self.features[agent],
                                 self.bearing(agent), self.half_step[agent], self._pstate[agent],
                                 self._probs, self.rng))

    def step(self, a_p: int, a_e: int) -> tuple[bool, bool]:
        """Integrate one decision time; returns (captured, truncated at Tmax)."""
        self.captured = bool(advance(self.s, int(a_p), int(a_e), self.phys, self.rng))
        self.k += 1
        self._sense(first=False)
        return self.captured, (not self.captured) and self.k >= self.max_decisions

    def info(self) -> dict:
        s = self.s
        return {"decisions": self.k, "R": math.hypot(s[3] - s[0], s[4] - s[1]), "captured": self.captured,
                "T_over_Tmax": self.k / self.max_decisions}
