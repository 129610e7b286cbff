"""``hydrotheory reproduce``: every paper figure and table into one folder (what ``make figures`` runs)."""
from __future__ import annotations

import argparse

import shlex
import sys

from hydrotheory.commands._common import (MAX_EPISODES, add_param_options, check_int, check_seed, check_workers,
                                          default_workers, params_from_args)
from hydrotheory.reproduce.pipeline import PAPER, QUICK, plan_with, reproduce


def register(sub) -> None:
    p = sub.add_parser(
        "reproduce", help="regenerate every paper figure and table",
        description="Run whatever is missing (equation audit, pure-pursuit scan, training runs, "
                    "supplementary studies at small size) with the paper's parameters, caching data under --data keyed by a parameter hash, then render "
                    "Figs. 1-5, Table I, the equation audit and the extra figures into --out with a MANIFEST.json "
                    "and a README.md comparing with the paper's numbers.")
    p.add_argument("--out", default="paper_figures", metavar="DIR", help="output folder (default: paper_figures)")
    p.add_argument("--data", default="data", metavar="DIR", help="cache of computed data (default: data)")
    p.add_argument("--quick", action="store_true", help="smaller scan and training (minutes, not the paper's sizes)")
    p.add_argument("--force", action="store_true", help="recompute all data even if a matching cache exists")
    p.add_argument("--seed", type=int, default=0, help="root seed of every step (default 0)")
    p.add_argument("--episodes-per-phase", type=int, metavar="M", help="override the training phase length")
    p.add_argument("--scan-episodes", type=int, metavar="N", help="override the games per scan point")
    p.add_argument("--no-studies", action="store_true", help="skip the supplementary sweep studies")
    p.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    add_param_options(p)
    p.set_defaults(func=run)


def _plan(args):
    check_seed(args.seed)
    check_int("--episodes-per-phase", args.episodes_per_phase, 1, MAX_EPISODES // PAPER.phases)
    check_int("--scan-episodes", args.scan_episodes, 1, MAX_EPISODES)
    check_workers(args.workers)
    changes = {"seed": args.seed}
    if args.episodes_per_phase is not None:
        changes["episodes_per_phase"] = args.episodes_per_phase
    if args.scan_episodes is not None:
        changes["scan_episodes"] = args.scan_episodes
    if args.no_studies:
        changes["studies"] = ()
    return plan_with(QUICK if args.quick else PAPER, **changes)


def run(args: argparse.Namespace) -> int:
    params = params_from_args(args)
    plan = _plan(args)
    command = "hydrotheory " + " ".join(shlex.quote(a) for a in sys.argv[1:]) if sys.argv[1:2] == ["reproduce"] \
        else "hydrotheory reproduce"
    ctx = reproduce(args.out, params, plan, data_dir=args.data, force=args.force,
                    workers=args.workers or default_workers(), progress=not args.no_progress, command=command)
    return 0 if ctx.files else 1
