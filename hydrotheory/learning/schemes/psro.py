"""Policy-space response oracles as a scheme: its run folder, checkpoints and resume.

The iterations themselves (populations, meta-Nash mixtures, responses) are
:mod:`hydrotheory.learning.psro`; this module is what ``train --scheme psro`` and the comparison
see of them through the interface of :mod:`hydrotheory.learning.schemes.protocol` (:data:`SCHEME`).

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
from pathlib import Path

import numpy as np

from hydrotheory.agents.mixtures import save_mixture
from hydrotheory.agents.policies import save_policy
from hydrotheory.analysis.metagame import solve_zero_sum
from hydrotheory.core.errors import ForeignWorkError, HydrotheoryError
from hydrotheory.core.io import atomic_write_text, file_record
from hydrotheory.core.params import Params
from hydrotheory.core.seeding import child_seed
from hydrotheory.learning import runs
from hydrotheory.learning.psro import PsroPlan, PsroState, new_member, psro_iterations, uniform_member
from hydrotheory.learning.schemes.protocol import Job, Scheme, Stored

__all__ = ["SCHEME", "write_psro_run", "read_checkpoint", "read_psro_manifest", "checkpoint_path", "PSRO_FORMAT",
           "PSRO_CHECKPOINT_FORMAT"]

PSRO_FORMAT = "hydrotheory-psro-run-v1"
PSRO_CHECKPOINT_FORMAT = "hydrotheory-psro-checkpoint-v1"


def checkpoint_path(d) -> Path:
    return Path(d) / "checkpoint.npz"


def _write_checkpoint(d: Path, state: PsroState, params: Params, plan: PsroPlan) -> dict:
    arrays = {"params_digest": np.array(params.digest()), "psro": np.array(json.dumps(_plan_record(plan))),
              "pursuers": np.stack([p.xi for p in state.pursuers]), "evaders": np.stack([e.xi for e in state.evaders]),
              "matrix": state.matrix, "history": np.array(json.dumps(state.history))}
    return runs.seal_checkpoint(checkpoint_path(d), PSRO_CHECKPOINT_FORMAT, arrays)


_CHECKPOINT_KEYS = ("params_digest", "psro", "pursuers", "evaders", "matrix", "history")


def read_checkpoint(d, params: Params, plan: PsroPlan) -> PsroState:
    """The state of a killed run; :class:`runs.CheckpointDamaged` if it is unreadable or fails its
    checksum (the run can be rebuilt), a one-line refusal if it is of another run or scheme.

    The plan may have grown in ``iterations`` only; every other field must match, and so must the
    parameters."""
    path = checkpoint_path(d)
    if not path.exists():
        raise HydrotheoryError(f"{path}: no checkpoint; the run stopped before its first meta-game")
    arrays = runs.open_checkpoint(path, PSRO_CHECKPOINT_FORMAT, "psro", _CHECKPOINT_KEYS)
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
    pursuers = [uniform_member(params)] + [new_member("p", i, x) for i, x in enumerate(arrays["pursuers"][1:], 1)]
    evaders = [uniform_member(params)] + [new_member("e", i, x) for i, x in enumerate(arrays["evaders"][1:], 1)]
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


# -- behind the interface -------------------------------------------------------------------------
_FLAGS = (("psro_iterations", "iterations"), ("psro_episodes", "episodes"), ("psro_eval_episodes", "eval_episodes"))


def _options(values: dict, params: Params) -> dict:
    """The option values, checked as a plan of seed 0 (the seed of each run is the job's)."""
    PsroPlan(**values)
    return dict(values)


def _identity(values: dict) -> dict:
    return {"psro": {k: int(v) for k, v in PsroPlan(**values).__dict__.items() if k != "seed"}}


def _train(job: Job) -> list[Path]:
    """The runs one after another, a line after every meta-solve and after every run."""
    plans = [PsroPlan(**job.options, seed=child_seed(job.plan["seed"], r)) for r in range(job.plan["runs"])]
    dirs = []
    for r, plan in enumerate(plans):
        d = runs.run_dir(job.out, r)
        write_psro_run(job.params, d, plan, run=r, root_seed=job.plan["seed"], resume=job.resume, on_note=job.note,
                       on_iteration=lambda i, st: job.say(f"psro run {r}: iteration {i}/{plan.iterations}, "
                                                          f"meta-game value {st.history[-1]['value']:.3f}"))
        job.say(f"psro run {r}: {d}; mixtures {d}/pursuers.json, evaders.json")
        dirs.append(d)
    return dirs


def _stored(d) -> Stored:
    manifest = read_psro_manifest(d)
    values = {k: v for k, v in manifest["psro"].items() if k != "seed"}
    return Stored({"seed": manifest["plan"]["root_seed"]}, Params.from_dict(manifest["params"]), values,
                  _identity(values))


def _snapshots(params: Params, seed: int, budget, work: Path) -> list:
    I, e = budget.iterations, budget.response_games
    plan = PsroPlan(iterations=I, episodes=e, eval_episodes=budget.eval_episodes, seed=child_seed(seed, 0))
    d = write_psro_run(params, work / "run", plan, resume=True)
    state = read_checkpoint(d, params, plan)
    return [(2 * i * e, *state.mixtures(i)) for i in (round(I * k / budget.checkpoints)
                                                      for k in range(1, budget.checkpoints + 1))]


SCHEME = Scheme(name="psro", summary="policy-space response oracles (meta-Nash mixtures)", flags=_FLAGS,
                options=_options, identity=_identity, train=_train, stored=_stored, snapshots=_snapshots)
