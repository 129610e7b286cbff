r"""Policy-space response oracles (PSRO; Lanctot et al., NeurIPS 2017): learning toward the
equilibrium of the game instead of iterated best response.

The paper's alternating phases train each learner against the opponent's *last* policy only, so
strategies are "acquired and lost".  PSRO keeps both populations and trains each new learner
against the opponent's **meta-Nash mixture** -- the Nash equilibrium of the zero-sum matrix game
of cross-play means among the populations so far (:func:`hydrotheory.analysis.metagame.solve_zero_sum`,
pursuers minimise <T>/Tmax) -- which is fictitious play over policies when the meta-solver is
uniform and double oracle (McMahan et al., ICML 2003) when it is Nash, as here.

Iteration i (from populations P_0..P_i, E_0..E_i, both starting from the uniform policy xi = 0):

1. cross-play matrix A[a, b] = V(P_a, E_b) on ``eval_episodes`` games per entry;
2. meta-Nash mixtures (sigma_P, sigma_E) of A;
3. P_{i+1}: a fresh natural actor-critic learner (from xi = 0) trained for ``episodes`` games against
   sigma_E (a member drawn per game); E_{i+1} likewise against sigma_P.

The output is the pair of mixtures.  Training budget per iteration: 2 x ``episodes`` games, so
``iterations`` = 15 with 1000 games matches the paper's 6 phases of 5000 (30000 games).
Seeds: the responses of iteration i train with ``child_seed(seed, 2 i)`` and ``child_seed(seed, 2 i + 1)``;
matrix entry (a, b) is evaluated with ``child_seed(seed, 10**6 + 1000 a + b)``.

Its run folder, checkpoints and resume: :mod:`hydrotheory.learning.schemes.psro`.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hydrotheory.agents.mixtures import Mixture
from hydrotheory.agents.policies import SOFTMAX, Policy, softmax_policy
from hydrotheory.analysis.metagame import solve_zero_sum
from hydrotheory.core.errors import HydrotheoryError, ParameterError
from hydrotheory.core.params import Params
from hydrotheory.core.seeding import child_seed
from hydrotheory.learning.defaults import PSRO_EPISODES, PSRO_EVAL_EPISODES, PSRO_ITERATIONS
from hydrotheory.learning.exploitability import mixed_value
from hydrotheory.learning.training import train_learner
from hydrotheory.physics.sensing import feature_width

__all__ = ["PsroPlan", "PsroState", "psro_iterations", "uniform_member", "new_member"]


@dataclass(frozen=True)
class PsroPlan:
    """iterations: response rounds; episodes: training games of each response; eval_episodes: games
    per cross-play entry; seed: root seed."""

    iterations: int = PSRO_ITERATIONS
    episodes: int = PSRO_EPISODES
    eval_episodes: int = PSRO_EVAL_EPISODES
    seed: int = 0

    def __post_init__(self):
        for name, lo, hi in (("iterations", 1, 1000), ("episodes", 1, 10**7), ("eval_episodes", 2, 10**7),
                             ("seed", 0, 2**63 - 1)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not lo <= v <= hi:
                raise ParameterError(f"psro.{name} must be an integer in [{lo}, {hi}], got {v!r}")


@dataclass
class PsroState:
    """Both populations, their cross-play matrix and the meta-Nash mixtures after each iteration."""

    pursuers: list = field(default_factory=list)
    evaders: list = field(default_factory=list)
    matrix: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    history: list = field(default_factory=list)     # per iteration: value, mixtures, training games so far

    def mixtures(self, iteration: int | None = None) -> tuple[Mixture, Mixture]:
        """The meta-Nash mixtures now, or those solved after ``iteration`` (read from the history:
        the populations then were the first iteration + 1 members)."""
        if iteration is None:
            sol = solve_zero_sum(self.matrix)
            rows, cols, n = sol.row_mixture, sol.col_mixture, len(self.pursuers)
        else:
            if not 0 <= iteration < len(self.history):
                raise HydrotheoryError(f"iteration must lie in [0, {len(self.history) - 1}], got {iteration}")
            h, n = self.history[iteration], iteration + 1
            rows, cols = np.array(h["pursuer_mixture"]), np.array(h["evader_mixture"])
        return (Mixture(tuple(self.pursuers[:n]), rows, name="psro-pursuers"),
                Mixture(tuple(self.evaders[:n]), cols, name="psro-evaders"))


def uniform_member(params: Params) -> Policy:
    """The uniform policy xi = 0 on the features of ``features.set`` (13 wide, or 31 for ``extended``)."""
    return softmax_policy(np.zeros((3, feature_width(params.features.set))))


def _extend(params: Params, state: PsroState, plan: PsroPlan) -> None:
    """Fill the cross-play entries of the newest row and column."""
    n_p, n_e = len(state.pursuers), len(state.evaders)
    A = np.full((n_p, n_e), np.nan)
    old = state.matrix
    A[: old.shape[0], : old.shape[1]] = old
    for a in range(n_p):
        for b in range(n_e):
            if np.isnan(A[a, b]):
                A[a, b] = mixed_value(params, state.pursuers[a], state.evaders[b], plan.eval_episodes,
                                      child_seed(plan.seed, 10**6 + 1000 * a + b))[0]
    state.matrix = A


def _meta_solve(state: PsroState, i: int, plan: PsroPlan) -> None:
    sol = solve_zero_sum(state.matrix)
    state.history.append({"iteration": i, "training_episodes": 2 * i * plan.episodes, "value": sol.value,
                          "pursuer_mixture": sol.row_mixture.tolist(), "evader_mixture": sol.col_mixture.tolist()})


def psro_iterations(params: Params, plan: PsroPlan, on_iteration=None, state: PsroState | None = None) -> PsroState:
    """Run PSRO (module docstring); ``on_iteration(i, state)`` after each meta-solve (i = 0 .. iterations).

    ``state``: a checkpointed state after iteration ``len(state.history) - 1``, continued exactly.
    """
    if state is None:
        state = PsroState([uniform_member(params)], [uniform_member(params)])
        _extend(params, state, plan)
        _meta_solve(state, 0, plan)
        if on_iteration is not None:
            on_iteration(0, state)
    for i in range(len(state.history) - 1, plan.iterations):
        sigma_p, sigma_e = state.mixtures()
        br_p = train_learner(params, "pursuer", sigma_e, plan.episodes, seed=child_seed(plan.seed, 2 * i))
        br_e = train_learner(params, "evader", sigma_p, plan.episodes, seed=child_seed(plan.seed, 2 * i + 1))
        state.pursuers.append(new_member("p", i + 1, br_p.policy.xi))
        state.evaders.append(new_member("e", i + 1, br_e.policy.xi))
        _extend(params, state, plan)
        _meta_solve(state, i + 1, plan)
        if on_iteration is not None:
            on_iteration(i + 1, state)
    return state


def new_member(side: str, i: int, xi) -> Policy:
    return Policy(SOFTMAX, xi=np.ascontiguousarray(xi, dtype=np.float64), name=f"psro-{side}{i}")
