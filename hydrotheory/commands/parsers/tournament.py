"""``hydrotheory tournament``: its options, and the checks that need no run or policy."""
from __future__ import annotations

import argparse
import os

from hydrotheory.analysis.defaults import BASELINES, ROLES
from hydrotheory.commands.parsers.common import MAX_EPISODES, add_param_options, check_int, check_seed, check_workers
from hydrotheory.core.errors import HydrotheoryError


class RenamedOption(argparse.Action):
    """The tournament's run folders were ``--runs``, which is a count elsewhere: refused with the new name."""

    def __call__(self, parser, namespace, values, option_string=None):
        parser.error("--runs is a count of runs (train); give the run folders with --run-dirs DIR [DIR ...]")


def register(sub):
    p = sub.add_parser(
        "tournament", help="cross-play tournament of a population and its zero-sum meta-game",
        description="Play every pursuer against every evader of a population: the learner of every phase of "
                    "every run given, plus baselines (and optional best responses trained here). Writes "
                    "OUT/crossplay.csv (one row per pair: <T>/Tmax, sem, capture fraction, share of games per "
                    "strategy label), OUT/metagame.json (value, Nash mixtures, regrets), OUT/census.csv (each "
                    "learner's games against its training opponent by strategy) and OUT/pairs/ (reused by a "
                    "rerun), and prints the meta-game and the census.")
    p.add_argument("--run-dirs", dest="runs", nargs="+", required=True, metavar="DIR",
                   help="training run directories (runK/ with a manifest) or folders holding run*/")
    p.add_argument("--runs", nargs="+", action=RenamedOption, help=argparse.SUPPRESS)
    p.add_argument("--episodes", type=int, required=True, metavar="N", help="games per pair")
    p.add_argument("--seed", type=int, default=0, help="root seed of the games and best responses")
    p.add_argument("--out", required=True, metavar="OUT", help="output folder (created, with its missing parents)")
    p.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    p.add_argument("--baselines", nargs="*", default=list(BASELINES), metavar="NAME",
                   help=f"baselines to add (default: {' '.join(BASELINES)}); none with an empty list")
    p.add_argument("--best-response", dest="targets", action="append", default=[], metavar="ROLE:NAME",
                   help="train a fresh learner against this member, e.g. pursuer:mirroring (repeatable)")
    p.add_argument("--br-episodes", type=int, default=3000, metavar="M",
                   help="training games of each best response (default 3000)")
    p.add_argument("--force", action="store_true",
                   help="replace a finished tournament of another plan in OUT, once the new one is complete")
    add_param_options(p)
    return p


def best_response_targets(items) -> list[tuple[str, str]]:
    """The (role, member name) pairs of --best-response."""
    out = []
    for item in items:
        role, sep, name = item.partition(":")
        if not sep or role not in ROLES or not name:
            raise HydrotheoryError(f"--best-response expects ROLE:NAME with ROLE pursuer or evader, got {item!r}")
        out.append((role, name))
    return out


def check(args) -> None:
    """Counts, seed, workers, the output folder's place and --best-response; the runs are checked by
    the command."""
    check_int("--episodes", args.episodes, 1, MAX_EPISODES)        # a huge count: one line, not an allocation error
    check_seed(args.seed)
    check_workers(args.workers)
    check_int("--br-episodes", args.br_episodes, 1, MAX_EPISODES)
    if os.path.exists(args.out) and not os.path.isdir(args.out):
        raise HydrotheoryError(f"--out {args.out!r} exists and is not a folder")
    where = os.path.abspath(args.out)          # the folder, or the nearest ancestor that exists
    while not os.path.exists(where):
        where = os.path.dirname(where)
    if not os.path.isdir(where) or not os.access(where, os.W_OK | os.X_OK):   # before any game
        raise HydrotheoryError(f"--out {args.out!r} cannot be created: {where!r} is not a writable folder")
    best_response_targets(args.targets)
