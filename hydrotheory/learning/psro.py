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

A run directory of ``train --scheme psro`` (:func:`write_psro_run`; every file written atomically;
a run killed at any moment, even by ``kill -9``, continues with ``--resume`` from its last
checkpoint and ends with the same files)::

    manifest.json                 scheme "psro", its plan, parameters, versions, git, times,
                                  size and SHA-256 of every other file
    pursuers.json, evaders.json   the meta-Nash mixtures (hydrotheory.agents.mixtures format,
                                  members by path relative to the run directory)
    policies/pursuer_NN.npz       member NN of each population (NN = 0: the uniform policy),
    policies/evader_NN.npz        in the policy file format of save_policy
    metagame.json                 the cross-play matrix and the per-iteration history
    checkpoint.npz                both populations' weights, the matrix and the history after the
                                  last meta-solve (written after every iteration: the commit point)
"""
from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from hydrotheory.agents.mixtures import Mixture, save_mixture
from hydrotheory.agents.policies import SOFTMAX, Policy, save_policy, softmax_policy
from hydrotheory.analysis.metagame import solve_zero_sum
from hydrotheory.core.errors import ForeignWorkError, HydrotheoryError, ParameterError
from hydrotheory.core.io import atomic_savez, atomic_write_text, file_record
from hydrotheory.core.params import Params
from hydrotheory.core.seeding import child_seed
from hydrotheory.learning.gap import mixed_value
from hydrotheory.learning import runs
from hydrotheory.learning.defaults import PSRO_EPISODES, PSRO_EVAL_EPISODES, PSRO_ITERATIONS
from hydrotheory.learning.training import train_learner
from hydrotheory.physics.sensing import feature_width

__all__ = ["PsroPlan", "PsroState", "psro_iterations", "write_psro_run", "read_checkpoint", "read_psro_manifest",
           "checkpoint_path", "PSRO_FORMAT", "PSRO_CHECKPOINT_FORMAT"]

PSRO_FORMAT = "hydrotheory-psro-run-v1"
PSRO_CHECKPOINT_FORMAT = "hydrotheory-psro-checkpoint-v1"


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


def _uniform(params: Params) -> Policy:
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
        state = PsroState([_uniform(params)], [_uniform(params)])
        _extend(params, state, plan)
        _meta_solve(state, 0, plan)
        if on_iteration is not None:
            on_iteration(0, state)
    for i in range(len(state.history) - 1, plan.iterations):
        sigma_p, sigma_e = state.mixtures()
        br_p = train_learner(params, "pursuer", sigma_e, plan.episodes, seed=child_seed(plan.seed, 2 * i))
        br_e = train_learner(params, "evader", sigma_p, plan.episodes, seed=child_seed(plan.seed, 2 * i + 1))
        state.pursuers.append(_member("p", i + 1, br_p.policy.xi))
        state.evaders.append(_member("e", i + 1, br_e.policy.xi))
        _extend(params, state, plan)
        _meta_solve(state, i + 1, plan)
        if on_iteration is not None:
            on_iteration(i + 1, state)
    return state


def _member(side: str, i: int, xi) -> Policy:
    return Policy(SOFTMAX, xi=np.ascontiguousarray(xi, dtype=np.float64), name=f"psro-{side}{i}")


# -- checkpoints: every array the next iteration reads, sealed by a checksum --------------------
def checkpoint_path(d) -> Path:
    return Path(d) / "checkpoint.npz"


def _write_checkpoint(d: Path, state: PsroState, params: Params, plan: PsroPlan) -> dict:
    arrays = {"params_digest": np.array(params.digest()), "psro": np.array(json.dumps(_plan_record(plan))),
              "pursuers": np.stack([p.xi for p in state.pursuers]), "evaders": np.stack([e.xi for e in state.evaders]),
              "matrix": state.matrix, "history": np.array(json.dumps(state.history))}
    return atomic_savez(checkpoint_path(d), format=np.array(PSRO_CHECKPOINT_FORMAT),
                        checksum=np.array(runs.array_checksum(arrays)), **arrays)


_CHECKPOINT_KEYS = {"params_digest", "psro", "pursuers", "evaders", "matrix", "history"}


def read_checkpoint(d, params: Params, plan: PsroPlan) -> PsroState:
    """The state of a killed run; :class:`runs.CheckpointDamaged` if it is unreadable or fails its
    checksum (the run can be rebuilt), a one-line refusal if it is of another run.

    The plan may have grown in ``iterations`` only; every other field must match, and so must the
    parameters."""
    path = checkpoint_path(d)
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except FileNotFoundError:
        raise HydrotheoryError(f"{path}: no checkpoint; the run stopped before its first meta-game") from None
    except (ValueError, OSError, EOFError, KeyError, AttributeError, zipfile.BadZipFile) as exc:
        raise runs.CheckpointDamaged(path, f"unreadable: {exc}") from None
    if str(arrays.pop("format", "")) != PSRO_CHECKPOINT_FORMAT:
        raise runs.CheckpointDamaged(path, "not a PSRO checkpoint")
    if str(arrays.pop("checksum", "")) != runs.array_checksum(arrays) or not _CHECKPOINT_KEYS <= set(arrays):
        raise runs.CheckpointDamaged(path, "checksum differs")
    if str(arrays["params_digest"]) != params.digest():
        raise ForeignWorkError(f"{path}: checkpoint was trained with other parameters")
    stored = json.loads(str(arrays["psro"]))
    for name, value in _plan_record(plan).items():
        if name != "iterations" and stored[name] != value:
            raise ForeignWorkError(f"{path}: checkpoint belongs to another plan (psro.{name} = {stored[name]}, "
                                   f"expected {value})")
    history = json.loads(str(arrays["history"]))
    if len(history) - 1 > plan.iterations:
        raise ForeignWorkError(f"{path}: the run has done {len(history) - 1} iterations, more than the "
                               f"{plan.iterations} asked (iterations can only grow)")
    pursuers = [_uniform(params)] + [_member("p", i, x) for i, x in enumerate(arrays["pursuers"][1:], 1)]
    evaders = [_uniform(params)] + [_member("e", i, x) for i, x in enumerate(arrays["evaders"][1:], 1)]
    return PsroState(pursuers, evaders, np.array(arrays["matrix"], dtype=np.float64), history)


def _readable_checkpoint(d: Path, params: Params, plan: PsroPlan, on_note) -> PsroState | None:
    """The checkpoint to resume from, or None (none yet, or damaged: the run starts again)."""
    if not checkpoint_path(d).exists():
        return None
    try:
        return read_checkpoint(d, params, plan)
    except runs.CheckpointDamaged as exc:
        if on_note is not None:
            on_note(f"{exc}; rebuilding it from the first iteration")
        return None


def _plan_record(plan: PsroPlan) -> dict:
    return {k: int(v) for k, v in plan.__dict__.items()}


def write_psro_run(params: Params, out_dir, plan: PsroPlan, *, run: int = 0, root_seed: int | None = None,
                   on_iteration=None, resume: bool = False, on_note=None) -> Path:
    """Run :func:`psro_iterations` and write its run directory (module docstring) into ``out_dir``.

    A checkpoint follows every meta-solve; with ``resume`` a killed run continues from it and ends
    with the same files as an uninterrupted one (the manifest excepted: it records the times), and
    a finished run rewrites its outputs from the checkpoint (a damaged file is rebuilt).  A damaged
    checkpoint is rebuilt by running again from the first iteration (the iterations are
    deterministic: the same files), told in one line to ``on_note``."""
    d = Path(out_dir)
    if not d.parent.is_dir():
        raise HydrotheoryError(f"output folder {str(d.parent)!r} does not exist")
    started = d.exists() and any(p.name != "run.lock" for p in d.iterdir())
    if started and not resume:
        raise HydrotheoryError(f"{d}: folder exists and is not empty; refusing to write into it")
    resume = resume and started                  # a run killed before its manifest starts afresh
    d.mkdir(exist_ok=True)
    with runs.RunLock(d):
        if resume:
            manifest = read_psro_manifest(d)
            state = _readable_checkpoint(d, params, plan, on_note)
            manifest["resumed"].append({"time": runs._now(), "git": runs._git_state()})
            manifest["psro"], manifest["finished"] = _plan_record(plan), None
            manifest["plan"]["training_episodes"] = 2 * plan.iterations * plan.episodes
        else:
            manifest = runs.new_manifest(params, runs.RunPlan())
            manifest.update({"format": PSRO_FORMAT, "scheme": "psro", "psro": _plan_record(plan),
                             "plan": {"run": int(run), "root_seed": root_seed, "seed": int(plan.seed),
                                      "training_episodes": 2 * plan.iterations * plan.episodes}, "files": {}})
            state = None
        runs.write_manifest(d, manifest)

        def checkpoint(i, st):
            _write_checkpoint(d, st, params, plan)
            if on_iteration is not None:
                on_iteration(i, st)

        state = psro_iterations(params, plan, checkpoint, state)
        _write_outputs(d, state, plan, run, manifest["files"], params.features.set)
        manifest["files"]["checkpoint.npz"] = file_record(checkpoint_path(d))
        manifest["finished"] = runs._now()
        runs.write_manifest(d, manifest)
    return d


def _write_outputs(d: Path, state: PsroState, plan: PsroPlan, run: int, files: dict, feature_set: str) -> None:
    sol = solve_zero_sum(state.matrix)
    for role, members, weights in (("pursuer", state.pursuers, sol.row_mixture),
                                   ("evader", state.evaders, sol.col_mixture)):
        specs = []
        for i, pol in enumerate(members):
            rel = f"policies/{role}_{i:02d}.npz"
            files[rel] = save_policy(d / rel, pol.xi, role=np.array(role), scheme=np.array("psro"),
                                     member=np.array(i), run=np.array(run), seed=np.array(plan.seed, dtype=np.uint64),
                                     feature_set=np.array(feature_set))
            specs.append(rel)
        save_mixture(d / f"{role}s.json", specs, weights)
        files[f"{role}s.json"] = file_record(d / f"{role}s.json")
    files["metagame.json"] = atomic_write_text(d / "metagame.json", json.dumps(
        {"matrix": state.matrix.tolist(), "value": float(sol.value), "history": state.history}, indent=1) + "\n")


def read_psro_manifest(d) -> dict:
    """The manifest of a PSRO run directory, refused in one line if it is not one."""
    return runs.read_scheme_manifest(d, PSRO_FORMAT, "psro", "a PSRO")
