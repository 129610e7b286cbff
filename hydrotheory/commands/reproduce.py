"""``hydrotheory reproduce``: every paper figure and table into one folder (what ``make figures`` runs).

Its options, and the checks of their values that ``run`` relies on:
:mod:`hydrotheory.commands.parsers.reproduce` (the command line runs them before importing this
module).
"""
from __future__ import annotations

import argparse
import shlex
import sys

from hydrotheory.commands._common import MAX_EPISODES, check_int, default_workers, params_from_args
from hydrotheory.reproduce.pipeline import PAPER, QUICK, plan_with, reproduce


def _plan(args):
    check_int("--episodes-per-phase", args.episodes_per_phase, 1, MAX_EPISODES // PAPER.phases)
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
    ctx = reproduce(args.out, params, plan, data_dir=args.data, force=args.force, replace_finished=args.force,
                    workers=args.workers or default_workers(), progress=not args.no_progress, command=command)
    return 0 if ctx.files else 1
