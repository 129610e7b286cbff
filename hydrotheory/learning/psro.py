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

A run directory of ``train --scheme psro`` (:func:`write_psro_run`; every file written atomically,
after the last iteration: PSRO has no checkpoints)::

    manifest.json                 scheme "psro", its plan, parameters, versions, git, times,
                                  size and SHA-256 of every other file
    pursuers.json, evaders.json   the meta-Nash mixtures (hydrotheory.agents.mixtures format,
                                  members by path relative to the run directory)
    policies/pursuer_NN.npz       member NN of each population (NN = 0: the uniform policy),
    policies/evader_NN.npz        in the policy file format of save_policy
    metagame.json                 the cross-play matrix and the per-iteration history
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

import json
from pathlib import Path

from hydrotheory.agents.mixtures import Mixture, save_mixture
from hydrotheory.agents.policies import Policy, save_policy, softmax_policy
from hydrotheory.analysis.metagame import solve_zero_sum
from hydrotheory.core.errors import HydrotheoryError, ParameterError
from hydrotheory.core.io import atomic_write_text, file_record
from hydrotheory.core.params import Params
from hydrotheory.core.seeding import child_seed
from hydrotheory.learning.gap import mixed_value
from hydrotheory.learning import runs
from hydrotheory.learning.training import train_learner

__all__ = ["PsroPlan", "PsroState", "psro_iterations", "write_psro_run", "PSRO_FORMAT"]

PSRO_FORMAT = "hydrotheory-psro-run-v1"


@dataclass(frozen=True)
class PsroPlan:
    """iterations: response rounds; episodes: training games of each response; eval_episodes: games
    per cross-play entry; seed: root seed."""

    iterations: int = 15
    episodes: int = 1000
    eval_episodes: int = 200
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

    def mixtures(self) -> tuple[Mixture, Mixture]:
        sol = solve_zero_sum(self.matrix)
        return (Mixture(tuple(self.pursuers), sol.row_mixture, name="psro-pursuers"),
                Mixture(tuple(self.evaders), sol.col_mixture, name="psro-evaders"))


def _uniform() -> Policy:
    return softmax_policy(np.zeros((3, 13)))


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


def psro_iterations(params: Params, plan: PsroPlan, on_iteration=None) -> PsroState:
    """Run PSRO (module docstring); ``on_iteration(i, state)`` after each meta-solve (i = 0 .. iterations)."""
    state = PsroState([_uniform()], [_uniform()])
    _extend(params, state, plan)
    for i in range(plan.iterations + 1):
        sol = solve_zero_sum(state.matrix)
        state.history.append({"iteration": i, "training_episodes": 2 * i * plan.episodes, "value": sol.value,
                              "pursuer_mixture": sol.row_mixture.tolist(), "evader_mixture": sol.col_mixture.tolist()})
        if on_iteration is not None:
            on_iteration(i, state)
        if i == plan.iterations:
            break
        sigma_p, sigma_e = state.mixtures()
        br_p = train_learner(params, "pursuer", sigma_e, plan.episodes, seed=child_seed(plan.seed, 2 * i))
        br_e = train_learner(params, "evader", sigma_p, plan.episodes, seed=child_seed(plan.seed, 2 * i + 1))
        state.pursuers.append(Policy(br_p.policy.kind, xi=br_p.policy.xi, name=f"psro-p{i + 1}"))
        state.evaders.append(Policy(br_e.policy.kind, xi=br_e.policy.xi, name=f"psro-e{i + 1}"))
        _extend(params, state, plan)
    return state


def write_psro_run(params: Params, out_dir, plan: PsroPlan, *, run: int = 0, root_seed: int | None = None,
                   on_iteration=None) -> Path:
    """Run :func:`psro_iterations` and write its run directory (module docstring) into ``out_dir``."""
    d = Path(out_dir)
    if not d.parent.is_dir():
        raise HydrotheoryError(f"output folder {str(d.parent)!r} does not exist")
    if d.exists() and any(d.iterdir()):
        raise HydrotheoryError(f"{d}: folder exists and is not empty; refusing to write into it")
    manifest = runs.new_manifest(params, runs.RunPlan())
    manifest.update({"format": PSRO_FORMAT, "scheme": "psro", "psro": {k: int(v) for k, v in plan.__dict__.items()},
                     "plan": {"run": int(run), "root_seed": root_seed, "seed": int(plan.seed),
                              "training_episodes": 2 * plan.iterations * plan.episodes}, "files": {}})
    state = psro_iterations(params, plan, on_iteration)
    d.mkdir(exist_ok=True)
    files = manifest["files"]
    sol = solve_zero_sum(state.matrix)
    for role, members, weights in (("pursuer", state.pursuers, sol.row_mixture),
                                   ("evader", state.evaders, sol.col_mixture)):
        specs = []
        for i, pol in enumerate(members):
            rel = f"policies/{role}_{i:02d}.npz"
            files[rel] = save_policy(d / rel, pol.xi, role=np.array(role), scheme=np.array("psro"),
                                     member=np.array(i), run=np.array(run), seed=np.array(plan.seed, dtype=np.uint64))
            specs.append(rel)
        save_mixture(d / f"{role}s.json", specs, weights)
        files[f"{role}s.json"] = file_record(d / f"{role}s.json")
    files["metagame.json"] = atomic_write_text(d / "metagame.json", json.dumps(
        {"matrix": state.matrix.tolist(), "value": float(sol.value), "history": state.history}, indent=1) + "\n")
    manifest["finished"] = runs._now()
    runs.write_manifest(d, manifest)
    return d
