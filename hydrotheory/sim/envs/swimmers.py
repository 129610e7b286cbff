"""Swimmers stepped one decision at a time, for the environment wrappers.

This is :func:`hydrotheory.sim.game.run_episode` opened up: the same compiled kernels of the one
step kernel (:func:`hydrotheory.sim.step.advance`, :func:`hydrotheory.sim.step.sense_all`) called
once per decision from Python, with the random stream consumed in the same order (actions in
swimmer order, then substep noise) and the episode stream :func:`hydrotheory.sim.game.episode_rng`.
An agent whose actions come from outside draws nothing, so with deterministic external actions an
environment episode reproduces ``play_episode`` with a ``sequence_policy`` exactly.

Agents: ``pursuer`` and ``evader`` for the paper's pair; ``pursuer_0 ...`` and ``evader_0 ...`` for
teams (start: :func:`hydrotheory.sim.game.team_start`).  Observation of one agent, 16 float64
values (``OBSERVATION_NAMES``): the raw cues (omega, L, S) of Eqs. (3)-(5) of the total flow
gradient in its own frame, then the 13 features of Table I (with memory mu); with
``features.set = "extended"`` 34 values, the 18 features F14..F31 of Appendix B following
(:func:`observation_names`, :data:`hydrotheory.physics.sensing.EXTENDED_FEATURES`).

Bounds (:meth:`Swimmers.observation_bounds`): a source j at distance R >= Rc contributes at most
|D_j|/Rc^2 to |L| and |S| and 2|D_j|/Rc^2 to |omega| (Eqs. 3-5), so the cues of agent i are
bounded by the sums over the others; the harmonics lie in [-1, 1], the memories (convex
combinations) within the same bounds, the bias is 1.  Teammates are not captured and may come
closer than Rc: their cues, and those of the capture substep itself, are clipped to the bounds.

The extended features need two more bounds (:func:`hydrotheory.physics.sensing.extended_bounds`).
One source in the unbounded plane gives Rhat = |D_j|/R^2 and |omega| = 2 Rhat |sin(2 phi - 2 theta)|
(Eq. A7), so |omega|/Rhat <= 2; and R grows at most at v_i + v_j + (|D_i| + |D_j|)/Rc (the dipole
velocity |D|/R of Eq. A5 is at most |D|/Rc), so from the start at R0 R <= R_max = R0 + Tmax
(v_i + v_j + (|D_i| + |D_j|)/Rc) and Rhat >= |D_j|/R_max^2 bounds log Rhat.  These hold exactly
for the paper's pair (an ``init`` farther apart than R0 is clipped); with teams, a wall or the
arena the strains of several sources (images included) can cancel while their
vorticities do not, so nothing bounds omega/Rhat or log Rhat there, and those features are
clipped to the same bounds (with the sums over all swimmers in R_max).
"""
from __future__ import annotations

import math

import numpy as np

from hydrotheory.agents.policies import N_ACTIONS, Policy, choose_action, random_policy
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.params import Params
from hydrotheory.physics.dynamics import D, EVADER, TEAM, V, VARPI, WORK_COLUMNS
from hydrotheory.physics.geometry import bearing_angle
from hydrotheory.physics.sensing import EXTENDED_FEATURES, N_FEATURES, extended_bounds, feature_width, total_cues
from hydrotheory.sim.game import game_of, team_start
from hydrotheory.sim.starts import check_start
from hydrotheory.sim.step import advance, count_captures, min_distance, nearest_opponents, row_width, sense_all

__all__ = ["Swimmers", "SwimmerPair", "OBSERVATION_NAMES", "AGENTS", "REWARD", "agent_names", "observation_names"]

AGENTS = ("pursuer", "evader")
_F = ("Rhat", "sin_gamma", "cos_gamma", "sin_2gamma", "cos_2gamma", "omega")
OBSERVATION_NAMES = (("omega", "L", "S") + tuple(f"F{i + 1}_{n}" for i, n in enumerate(_F))
                     + tuple(f"F{i + 7}_memory_{n}" for i, n in enumerate(_F)) + ("F13_bias",))
REWARD = {"pursuer": -1.0, "evader": 1.0}   # per decision (Sec. III): returns -T and +T
#: |omega| / Rhat <= 2 for one dipole (Eq. A7 over Rhat = |D|/R^2; module docstring).
RATIO_BOUND = 2.0


def observation_names(feature_set: str = "table1") -> tuple:
    """Names of the observation's values: :data:`OBSERVATION_NAMES`, then ``F14_sin_3gamma ...`` for
    the extended set."""
    extra = tuple(f"F{f.number}_{f.name}" for f in EXTENDED_FEATURES) if feature_width(feature_set) > N_FEATURES else ()
    return OBSERVATION_NAMES + extra


def agent_names(n_pursuers: int, n_evaders: int) -> tuple:
    """``("pursuer", "evader")`` for the pair, else ``pursuer_0, ..., evader_0, ...``."""
    if n_pursuers == 1 and n_evaders == 1:
        return AGENTS
    return tuple(f"pursuer_{i}" for i in range(n_pursuers)) + tuple(f"evader_{j}" for j in range(n_evaders))


class Swimmers:
    """State, features and random stream of one game; ``step`` advances one decision tau."""

    def __init__(self, params: Params | None = None, n_pursuers: int = 1, n_evaders: int = 1, policies=None):
        """``policies``: one per swimmer, pursuers first, for what the step kernel takes from a seat
        (a controller's heading law); a learner's seat is any policy that sets none (the default:
        uniform random for every swimmer)."""
        self.params = params or Params()
        for side in ("pursuer", "evader"):     # observation_bounds are the force dipole's
            if getattr(self.params, side).flow != "dipole":
                raise HydrotheoryError(f"{side}.flow = {getattr(self.params, side).flow}: the environments' "
                                       "observation bounds are derived for the force dipole; allowed: dipole")
        self.n_pursuers, self.n_evaders = n_pursuers, n_evaders
        n = n_pursuers + n_evaders
        self.agents = agent_names(n_pursuers, n_evaders)
        self.index = {a: i for i, a in enumerate(self.agents)}
        policies = list(policies) if policies is not None else [random_policy()] * n
        if len(policies) != n:
            raise HydrotheoryError(f"policies must give one policy per swimmer ({n}), got {len(policies)}")
        self.game = game_of(self.params, policies, n_pursuers)
        self.needs = np.ones(n, dtype=np.bool_)
        self.mu = self.params.features.mu
        self.max_decisions = self.params.max_decisions
        self.st = np.zeros((n, 3))
        self.alive = np.ones(n, dtype=np.int64)
        self.target = np.zeros(n, dtype=np.int64)
        self.capture_k = np.full(n, -1, dtype=np.int64)
        self.work = np.zeros((WORK_COLUMNS, n))
        self._no_rows = np.zeros((0, row_width(n)))      # the environment records no rows
        self.k = 0
        self.F = np.zeros((n, feature_width(self.params.features.set)))
        self._probs = np.zeros(N_ACTIONS)
        self._pstate = np.zeros((n, 1))
        self.rng = None

    def role(self, agent: str) -> str:
        return "evader" if self.game.table[self.index[agent], TEAM] == EVADER else "pursuer"

    @property
    def s(self) -> np.ndarray:
        """The flat state (x, y, theta) per swimmer, a view: the paper's 6-vector for the pair."""
        return self.st.reshape(-1)

    @property
    def captured(self) -> bool:
        """Every evader captured."""
        return not any(self.alive[self.n_pursuers:])

    def reset(self, rng: np.random.Generator, init=None) -> None:
        """Random start drawn from ``rng``, or the explicit flat state ``init`` (in the fluid, every two
        swimmers Rc apart: :func:`hydrotheory.sim.starts.check_start`)."""
        if init is not None:
            check_start(self.params, init, "options['init']")
        self.rng = rng
        start = team_start(self.params, self.n_pursuers, self.n_evaders, rng)
        self.st = (start if init is None else np.array(init, dtype=np.float64)).reshape(-1, 3).copy()
        self.alive[:] = 1
        self.capture_k[:] = -1
        self.k = 0
        self._pstate[:] = 0.0
        nearest_opponents(self.st, self.alive, self.game.table, self.target)
        self._sense(first=True)

    def _sense(self, first: bool, sources=None) -> None:
        """Features as the game loop senses them: the live swimmers sense the live ones' flows.

        ``sources`` overrides whose flows count and who senses: the observation that ends the
        game still shows the evaders caught during its last decision."""
        self._sources = self.alive.copy() if sources is None else sources
        sense_all(self.F, self.st, self._sources, self.game.table, self.needs, self.mu, first,
                  self.game.consts.boundary)

    def bearing(self, agent: str) -> float:
        """Bearing of the nearest live opponent (Phi_e for the pursuer, Phi_p for the evader)."""
        i = self.index[agent]
        j = self.target[i]
        return bearing_angle(self.st[i, 0], self.st[i, 1], self.st[i, 2], self.st[j, 0], self.st[j, 1])

    def observation_bounds(self, agent: str) -> tuple[np.ndarray, np.ndarray]:
        """Finite Box bounds of the observation (module docstring)."""
        i = self.index[agent]
        dsum = sum(abs(self.game.table[j, D]) for j in range(len(self.agents)) if j != i)
        c = dsum / self.params.Rc ** 2
        feats_hi = [c, 1, 1, 1, 1, 2 * c]
        feats_lo = [0.0, -1, -1, -1, -1, -2 * c]
        hi = np.array([2 * c, c, c] + feats_hi + feats_hi + [1.0])
        lo = np.array([-2 * c, -c, -c] + feats_lo + feats_lo + [0.0])
        if self.F.shape[1] == N_FEATURES:
            return lo, hi
        x_lo, x_hi = extended_bounds(dsum / self._max_separation() ** 2, c, 2 * c, RATIO_BOUND)
        return np.concatenate([lo, x_lo]), np.concatenate([hi, x_hi])

    def _max_separation(self) -> float:
        """R_max = R0 + Tmax (sum of speeds + sum of |D| / Rc) (module docstring)."""
        t, p = self.game.table, self.params
        return p.game.R0 + p.Tmax * (float(np.sum(t[:, V])) + float(np.sum(np.abs(t[:, D]))) / p.Rc)

    def observation(self, agent: str) -> np.ndarray:
        i = self.index[agent]
        cues = total_cues(self.st, self._sources, self.game.table, i, self.game.consts.boundary)
        obs = np.concatenate([np.asarray(cues, dtype=np.float64), self.F[i]])
        lo, hi = self.observation_bounds(agent)
        return np.clip(obs, lo, hi)

    def policy_action(self, agent: str, policy: Policy) -> int:
        """Action of a frozen policy for ``agent`` at the current decision (draws from the stream)."""
        i = self.index[agent]
        return int(choose_action(policy.kind, policy.schedule(), policy.xi, self.k, self.F[i], self.bearing(agent),
                                 0.5 * self.game.table[i, VARPI] * self.params.tau, self._pstate[i],
                                 self._probs, self.rng))

    def step_all(self, actions) -> tuple[bool, bool]:
        """Integrate one decision time with one action per swimmer (-1 for a caught evader);
        returns (every evader captured, truncated at Tmax)."""
        acts = np.array([int(a) for a in actions], dtype=np.int64)
        before = self.alive.copy()
        advance(self.st, self.alive, acts, self.game.table, self.game.consts, self.game.seats, self.k, self.target,
                self.work, self.rng, self._no_rows)
        count_captures(self.game.table, self.alive, self.capture_k, self.k)
        self.k += 1
        done = self.captured
        # the observation that ends the game still shows the evaders caught in its last decision
        self._sense(first=False, sources=before if done else None)
        if len(self.agents) > 2:
            nearest_opponents(self.st, self.alive, self.game.table, self.target)
        return done, (not done) and self.k >= self.max_decisions

    def step(self, a_p: int, a_e: int) -> tuple[bool, bool]:
        """The pair's step: pursuer's and evader's actions."""
        return self.step_all((a_p, a_e))

    def info(self) -> dict:
        R = min_distance(self.st, self.alive, self.game.table, True, False)
        return {"decisions": self.k, "R": float(R), "captured": self.captured, "T_over_Tmax": self.k / self.max_decisions}


#: The paper's pair (one pursuer, one evader).
SwimmerPair = Swimmers
