"""``hydrotheory train``: independent runs of alternating pursuer / evader phases (Sec. III.B)."""
from __future__ import annotations

import argparse
import errno
import re
from pathlib import Path

import pandas as pd

from hydrotheory.commands._common import (MAX_EPISODES, add_param_options, check_int, check_output_dir,
                                          check_seed, check_workers, params_from_args)
from hydrotheory.core.errors import HydrotheoryError, StorageError
from hydrotheory.core.params import Params
from hydrotheory.learning import runs
from hydrotheory.learning.phases import train_runs

#: The paper's plan (Sec. III.B, Fig. 2a): 3 runs x 6 phases x M = 5000 episodes.
PAPER_PLAN = {"runs": 3, "phases": 6, "episodes_per_phase": 5000, "seed": 0,
              "trajectory_every": 250, "trajectory_last": 10}
MAX_RUNS = 1000
_RUN_DIR = re.compile(r"^run\d+$")


def register(sub) -> None:
    p = sub.add_parser(
        "train", help="train pursuer and evader in alternating phases",
        description="Train independent runs (run0, run1, ... under --out) of alternating phases: phase 1 the "
                    "pursuer against the frozen uniform evader, phase 2 the evader against the frozen phase-1 "
                    "pursuer, and so on. Runs go in parallel, one progress bar each; a per-phase summary is "
                    "printed at the end. With --resume, a killed run continues from its last checkpoint and "
                    "ends identical to an uninterrupted one, and damaged or missing files of a run are "
                    "rebuilt; the plan and parameters default to the stored ones.")
    p.add_argument("--runs", type=int, default=None, help="independent runs (default 3)")
    p.add_argument("--phases", type=int, default=None, help="phases per run (default 6; may grow on --resume)")
    p.add_argument("--episodes-per-phase", type=int, default=None, metavar="M", help="episodes per phase "
                   "(default 5000)")
    p.add_argument("--seed", type=int, default=None, help="root seed (default 0)")
    p.add_argument("--out", required=True, metavar="DIR", help="folder of the run directories")
    p.add_argument("--resume", action="store_true", help="continue the runs in DIR")
    p.add_argument("--workers", type=int, default=None,
                   help="processes (default: one per run, at most 4 per core)")
    p.add_argument("--checkpoint-every", type=int, default=250, metavar="K",
                   help="episodes between checkpoints (default 250; phase ends always)")
    p.add_argument("--trajectory-every", type=int, default=None, metavar="K",
                   help="keep the trajectory of every K-th episode of a phase (default 250)")
    p.add_argument("--trajectory-last", type=int, default=None, metavar="N",
                   help="and of the last N episodes of each phase (default 10)")
    add_param_options(p)
    p.set_defaults(func=run)


def _run_dirs(out: Path) -> list[Path]:
    return sorted((p for p in out.iterdir() if p.is_dir() and _RUN_DIR.match(p.name)), key=lambda p: int(p.name[3:]))


def _started(d: Path) -> bool:
    """Whether a run folder holds more than a run killed before its manifest leaves (lock, temporaries)."""
    return any(p.name != "run.lock" and not p.name.endswith(".tmp") for p in d.iterdir())


def _stored(out: Path):
    """Plan and parameters of the existing runs (for --resume without explicit values); ({}, None) if
    no run got as far as its manifest."""
    dirs = _run_dirs(out)
    with_manifest = [d for d in dirs if runs.manifest_path(d).exists()]
    if not with_manifest:
        return {"runs": len(dirs)} if dirs else {}, None
    manifest = runs.read_manifest(with_manifest[0])
    plan = manifest["plan"]
    stored = {key: plan[key] for key in PAPER_PLAN if key != "runs"}
    stored["runs"] = len(dirs)
    try:
        return stored, Params.from_dict(manifest["params"])
    except HydrotheoryError as exc:
        raise HydrotheoryError(f"{runs.manifest_path(with_manifest[0])}: stored parameters refused ({exc})") from None


def _plan(args, out):
    """(plan dict, params): explicit options first, then the stored run (--resume), then the paper's."""
    explicit_params = bool(args.config or args.overrides)
    stored, stored_params = ({}, None)
    if args.resume:
        if not out.is_dir():
            raise HydrotheoryError(f"--resume: {str(out)!r} does not exist; nothing to resume")
        stored, stored_params = _stored(out)
    plan = {}
    for key in PAPER_PLAN:
        value = getattr(args, key)
        plan[key] = value if value is not None else stored.get(key, PAPER_PLAN[key])
    params = params_from_args(args) if explicit_params or stored_params is None else stored_params
    return plan, params


def _check(plan, args) -> None:
    """Every number in its range (the message names the option and the range)."""
    check_int("--runs", plan["runs"], 1, MAX_RUNS)
    check_int("--phases", plan["phases"], 1, MAX_EPISODES)
    check_int("--episodes-per-phase", plan["episodes_per_phase"], 1, MAX_EPISODES)
    if plan["phases"] * plan["episodes_per_phase"] > MAX_EPISODES:
        raise HydrotheoryError(f"--phases x --episodes-per-phase = {plan['phases'] * plan['episodes_per_phase']} "
                               f"episodes per run; allowed at most {MAX_EPISODES}")
    check_seed(plan["seed"])
    check_int("--trajectory-every", plan["trajectory_every"], 1, MAX_EPISODES)
    check_int("--trajectory-last", plan["trajectory_last"], 0, MAX_EPISODES)
    check_int("--checkpoint-every", args.checkpoint_every, 1, MAX_EPISODES)
    check_workers(args.workers)


def _check_out(out: Path, resume: bool) -> None:
    check_output_dir(out, "--out")
    if resume or not out.exists():
        return
    leftovers = all(p.is_dir() and _RUN_DIR.match(p.name) and not _started(p) for p in out.iterdir())
    if not leftovers:
        raise HydrotheoryError(f"--out {str(out)!r} exists and is not empty; pass --resume to continue "
                               "the runs in it, or choose a new folder")


def run(args: argparse.Namespace) -> int:
    out = Path(args.out)
    plan, params = _plan(args, out)
    _check(plan, args)
    _check_out(out, args.resume)
    try:
        train_runs(params, out, runs_=plan["runs"], seed=plan["seed"], phases=plan["phases"],
                   episodes_per_phase=plan["episodes_per_phase"], resume=args.resume,
                   workers=args.workers, progress=True,
                   checkpoint_every=args.checkpoint_every, trajectory_every=plan["trajectory_every"],
                   trajectory_last=plan["trajectory_last"])
    except StorageError as exc:
        if exc.errno in (errno.ENOSPC, errno.EDQUOT, errno.EFBIG):
            raise StorageError(f"{exc}; the runs keep their last checkpoint: free space, then rerun with "
                               f"--resume", exc.errno) from None
        raise
    print(summary_text(out, last=min(500, plan["episodes_per_phase"])))
    return 0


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
