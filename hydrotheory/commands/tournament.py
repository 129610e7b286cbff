"""``hydrotheory tournament``: every pursuer against every evader of a population, and its meta-game."""
from __future__ import annotations

import argparse
import os
from pathlib import Path

import pandas as pd

from hydrotheory.analysis.census import census_text
from hydrotheory.analysis.tournament import BASELINES, ROLES, metagame_of, metagame_table, run_tournament
from hydrotheory.commands._common import add_param_options, default_workers, params_from_args
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.learning.population import population_of_runs, run_directories

__all__ = ["register", "run"]


def register(sub) -> None:
    p = sub.add_parser(
        "tournament", help="cross-play tournament of a population and its zero-sum meta-game",
        description="Play every pursuer against every evader of a population: the learner of every phase of "
                    "every run given, plus baselines (and optional best responses trained here). Writes "
                    "OUT/crossplay.csv (one row per pair: <T>/Tmax, sem, capture fraction, share of games per "
                    "strategy label), OUT/metagame.json (value, Nash mixtures, regrets), OUT/census.csv (each "
                    "learner's games against its training opponent by strategy) and OUT/pairs/ (reused by a "
                    "rerun), and prints the meta-game and the census.")
    p.add_argument("--runs", nargs="+", required=True, metavar="DIR",
                   help="training run directories (runK/ with a manifest) or folders holding run*/")
    p.add_argument("--episodes", type=int, required=True, metavar="N", help="games per pair")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", required=True, metavar="OUT", help="output folder (created; its parent must exist)")
    p.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    p.add_argument("--baselines", nargs="*", default=list(BASELINES), metavar="NAME",
                   help=f"baselines to add (default: {' '.join(BASELINES)}); none with an empty list")
    p.add_argument("--best-response", dest="targets", action="append", default=[], metavar="ROLE:NAME",
                   help="train a fresh learner against this member, e.g. pursuer:mirroring (repeatable)")
    p.add_argument("--br-episodes", type=int, default=3000, metavar="M",
                   help="training games of each best response (default 3000)")
    add_param_options(p)
    p.set_defaults(func=run)


def _targets(items) -> list[tuple[str, str]]:
    out = []
    for item in items:
        role, sep, name = item.partition(":")
        if not sep or role not in ROLES or not name:
            raise HydrotheoryError(f"--best-response expects ROLE:NAME with ROLE pursuer or evader, got {item!r}")
        out.append((role, name))
    return out


def _check(args) -> None:
    if args.episodes < 1:
        raise HydrotheoryError(f"--episodes must be >= 1, got {args.episodes}")
    if not 0 <= args.seed < 2**63:
        raise HydrotheoryError(f"--seed must be in [0, 2^63), got {args.seed}")
    if args.workers is not None and args.workers < 1:
        raise HydrotheoryError(f"--workers must be >= 1, got {args.workers}")
    if args.br_episodes < 1:
        raise HydrotheoryError(f"--br-episodes must be >= 1, got {args.br_episodes}")
    parent = os.path.dirname(os.path.abspath(args.out))
    if not os.path.isdir(parent):
        raise HydrotheoryError(f"output folder's parent {parent!r} does not exist")
    if os.path.exists(args.out) and not os.path.isdir(args.out):
        raise HydrotheoryError(f"--out {args.out!r} exists and is not a folder")


def run(args: argparse.Namespace) -> int:
    _check(args)
    targets = _targets(args.targets)
    custom = params_from_args(args) if (args.config or args.overrides) else None
    population, params = population_of_runs(run_directories(args.runs), custom, args.baselines, targets,
                                            args.br_episodes, args.seed, progress=True)
    frame = run_tournament(population, params, args.episodes, args.seed, args.out,
                           workers=args.workers or default_workers(), progress=True)
    solution, matrix = metagame_of(frame)
    print(metagame_table(solution, matrix))
    census = pd.read_csv(Path(args.out) / "census.csv")
    if len(census):
        print(census_text(census))
    print(f"wrote {args.out}/crossplay.csv ({len(frame)} pairs), metagame.json and census.csv")
    return 0
