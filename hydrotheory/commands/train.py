"""``hydrotheory train``: independent runs of alternating pursuer / evader phases (Sec. III.B)."""
from __future__ import annotations

import argparse

from hydrotheory.commands._common import add_param_options, params_from_args
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.learning import runs
from hydrotheory.core.params import Params
from pathlib import Path
from hydrotheory.learning.phases import train_runs
import pandas as pd

#: The paper's plan (Sec. III.B, Fig. 2a): 3 runs x 6 phases x M = 5000 episodes.
PAPER_PLAN = {"runs": 3, "phases": 6, "episodes_per_phase": 5000, "seed": 0,
              "trajectory_every": 250, "trajectory_last": 10}


def register(sub) -> None:
    p = sub.add_parser(
        "train", help="train pursuer and evader in alternating phases",
        description="Train independent runs (run0, run1, ... under --out) of alternating phases: phase 1 the "
                    "pursuer against the frozen uniform evader, phase 2 the evader against the frozen phase-1 "
                    "pursuer, and so on. Runs go in parallel, one progress bar each; a per-phase summary is "
                    "printed at the end. With --resume, a killed run continues from its last checkpoint and "
                    "ends identical to an uninterrupted one; the plan and parameters default to the stored ones.")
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


def _stored(out):
    """Plan and parameters of an existing run0 (for --resume without explicit values)."""

    manifest = runs.read_manifest(runs.run_dir(out, 0))
    n = len([d for d in out.glob("run*") if runs.manifest_path(d).exists()])
    plan = manifest["plan"]
    return ({"runs": n, "phases": plan["phases"], "episodes_per_phase": plan["episodes_per_phase"],
             "seed": plan["seed"], "trajectory_every": plan["trajectory_every"],
             "trajectory_last": plan["trajectory_last"]}, Params.from_dict(manifest["params"]))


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
    for key, lo in (("runs", 1), ("phases", 1), ("episodes_per_phase", 1), ("seed", 0),
                    ("trajectory_every", 1), ("trajectory_last", 0)):
        if plan[key] < lo:
            raise HydrotheoryError(f"--{key.replace('_', '-')} must be an integer >= {lo}, got {plan[key]}")
    if args.checkpoint_every < 1:
        raise HydrotheoryError(f"--checkpoint-every must be an integer >= 1, got {args.checkpoint_every}")
    if args.workers is not None and args.workers < 1:
        raise HydrotheoryError(f"--workers must be an integer >= 1, got {args.workers}")


def run(args: argparse.Namespace) -> int:

    out = Path(args.out)
    plan, params = _plan(args, out)
    _check(plan, args)
    if not out.parent.is_dir():
        raise HydrotheoryError(f"output folder {str(out.parent)!r} does not exist")
    if not args.resume and out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise HydrotheoryError(f"--out {str(out)!r} exists and is not empty; pass --resume to continue "
                               "the runs in it, or choose a new folder")

    train_runs(params, out, runs_=plan["runs"], seed=plan["seed"], phases=plan["phases"],
               episodes_per_phase=plan["episodes_per_phase"], resume=args.resume,
               workers=args.workers, progress=True,
               checkpoint_every=args.checkpoint_every, trajectory_every=plan["trajectory_every"],
               trajectory_last=plan["trajectory_last"])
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
