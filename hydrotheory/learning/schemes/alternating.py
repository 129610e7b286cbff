"""The paper's alternating phases (Sec. III.B) as a scheme.

Phase 1 trains the pursuer against the frozen uniform evader, phase 2 the evader against the frozen
phase-1 pursuer, and so on.  The runs, their folders, checkpoints, repairs and parallel processes are
:mod:`hydrotheory.learning.phases` and :mod:`hydrotheory.learning.runs`; this module is what
``train``, the comparison and the pipeline see of them through the interface of
:mod:`hydrotheory.learning.schemes.protocol` (:data:`SCHEME`).  Its one option: the policy file one
learner starts from (``--init-policy``, with ``--learner`` for its role), kept in the manifest.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from hydrotheory.agents.policies import load_policy
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.params import Params
from hydrotheory.learning import runs
from hydrotheory.learning.exploitability import init_state, target_record
from hydrotheory.learning.phases import train_run, train_runs
from hydrotheory.learning.schemes.protocol import Job, Scheme, Stored

__all__ = ["SCHEME", "AlternatingOptions", "summary_text"]

#: The plan a run folder keeps and a ``--resume`` reads back.
_PLAN_KEYS = ("seed", "phases", "episodes_per_phase", "trajectory_every", "trajectory_last")


@dataclass(frozen=True)
class AlternatingOptions:
    """start: the :func:`hydrotheory.learning.runs.start_record` of the learner that starts from a
    saved policy (None: both uniform, or on resume as the runs were started)."""

    start: dict | None = None


def _options(values: dict, params: Params) -> AlternatingOptions:
    """The start record of ``init_policy`` (its role: ``learner``, else the one the file records)."""
    path = values.get("init_policy")
    if path is None:
        return AlternatingOptions()
    role = values.get("learner") or load_policy(path).role
    if not role:
        raise HydrotheoryError(f"--init-policy {path!r} records no role; name the role it starts with "
                               "--learner pursuer or --learner evader")
    state = init_state(path, role, params)
    return AlternatingOptions(runs.start_record(role, {"xi": state.xi, "v": state.v, "w": state.w},
                                                target_record(path)))


def _start_name(start) -> str:
    if not isinstance(start, dict):
        return "uniform"
    source = start.get("source")
    return source.get("target", "?") if isinstance(source, dict) else "?"


def _identity(options: AlternatingOptions) -> dict:
    return {"start policy": _start_name(options.start)}


def _train(job: Job) -> list[Path]:
    plan = job.plan
    dirs = train_runs(job.params, job.out, runs_=plan["runs"], seed=plan["seed"], phases=plan["phases"],
                      episodes_per_phase=plan["episodes_per_phase"], resume=job.resume, workers=job.workers,
                      progress=job.progress, stop=job.stop, checkpoint_every=plan["checkpoint_every"],
                      trajectory_every=plan["trajectory_every"], trajectory_last=plan["trajectory_last"],
                      start=job.options.start if job.options is not None else None)
    job.say(summary_text(job.out, last=min(500, plan["episodes_per_phase"])))
    return dirs


def _stored(d) -> Stored:
    manifest = runs.read_manifest(d)
    plan = {key: manifest["plan"][key] for key in _PLAN_KEYS}
    try:
        params = Params.from_dict(manifest["params"])
    except HydrotheoryError as exc:
        raise HydrotheoryError(f"{runs.manifest_path(d)}: stored parameters refused ({exc})") from None
    return Stored(plan, params, {}, {"start policy": _start_name(manifest.get("start"))})


def _snapshots(params: Params, seed: int, budget, work: Path) -> list:
    M = budget.chunk_games
    d = train_run(params, work / "run", run=0, seed=seed, phases=budget.chunks, episodes_per_phase=M, progress=False,
                  checkpoint_every=min(M, budget.resume_every), trajectory_every=M, trajectory_last=0, resume=True)
    return [(j * M, load_policy(runs.policy_path(d, j, "pursuer")), load_policy(runs.policy_path(d, j, "evader")))
            for j in (round(budget.chunks * k / budget.checkpoints) for k in range(1, budget.checkpoints + 1))]


def summary_text(out, last: int = 500) -> str:
    """The per-phase table: mean T/Tmax of the last ``last`` episodes, one column per run."""
    data = runs.load_runs(out)
    table = runs.phase_summary(pd.concat([r.episodes for r in data], ignore_index=True), last=last)
    lines = [f"mean T/Tmax over the last {last} episodes of each phase (+- sem)",
             "phase  learner  " + "  ".join(f"{'run ' + str(r.run):>15s}" for r in data)]
    for phase, g in table.groupby("phase"):
        cells = {int(row.run): f"{row.mean_T_over_Tmax:.3f} +- {row.sem:.3f}" for row in g.itertuples()}
        lines.append(f"{phase:5d}  {runs.role_of_phase(int(phase)):7s}  "
                     + "  ".join(f"{cells.get(r.run, '-'):>15s}" for r in data))
    lines.append(f"policies: {out}/run<r>/policies/phaseNN_<pursuer|evader>.npz")
    return "\n".join(lines)


SCHEME = Scheme(name="alternating", summary="alternating phases (Sec. III.B): each learner in turn against the "
                "other frozen", flags=(("init_policy", "init_policy"), ("learner", "learner")), options=_options,
                identity=_identity, train=_train, stored=_stored, snapshots=_snapshots)
