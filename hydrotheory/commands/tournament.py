"""``hydrotheory tournament``: every pursuer against every evader of a population, and its meta-game."""
from __future__ import annotations

import argparse
import os
from pathlib import Path

import pandas as pd

from hydrotheory.analysis.census import census_text
from hydrotheory.analysis.tournament import (BASELINES, ROLES, Population, baseline_members, metagame_of,
                                             metagame_table, phase_member, run_tournament, targeted_best_responses)
from hydrotheory.commands._common import add_param_options, default_workers, params_from_args
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.params import Params
from hydrotheory.learning.exploit import best_response
from hydrotheory.learning.runs import load_run, role_of_phase

__all__ = ["register", "run", "run_directories", "run_population", "train_response"]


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


def run_directories(paths) -> list[Path]:
    """Each path as a run directory, or the run*/ directories it holds."""
    dirs = []
    for raw in paths:
        d = Path(raw)
        found = [d] if (d / "manifest.json").exists() else sorted(
            p for p in d.glob("run*") if (p / "manifest.json").exists())
        if not found:
            raise HydrotheoryError(f"{d}: not a training run directory (no manifest.json) and no run*/ inside")
        dirs += found
    return dirs


def _names(dirs: list[Path]) -> list[str]:
    """Directory names, with the parent folder prepended where two runs share a name."""
    base = [d.name for d in dirs]
    return [f"{d.parent.name}/{d.name}" if base.count(d.name) > 1 else d.name for d in dirs]


def run_population(dirs, params: Params | None) -> tuple[list, Params]:
    """The phase learners of every run and the parameters they were trained with.

    ``params`` given: every run must have been trained with them; else all runs must agree.
    """
    members, found = [], None
    for d, name in zip(dirs, _names(dirs)):
        data = load_run(d)
        run_params = Params.from_dict(data.manifest["params"])
        want = params or found or run_params
        if run_params.digest() != want.digest():
            raise HydrotheoryError(f"{d}: trained with other parameters than "
                                   f"{'--config/--set' if params else dirs[0]} (digest {run_params.digest()} "
                                   f"!= {want.digest()})")
        found = want
        phases = sorted({ph for ph, _ in data.policies})
        if not phases:
            raise HydrotheoryError(f"{d}: no policies (policies/phaseNN_ROLE.npz); has the run finished a phase?")
        members += [phase_member(name, ph, role_of_phase(ph), data.policies[(ph, role_of_phase(ph))])
                    for ph in phases if (ph, role_of_phase(ph)) in data.policies]
    return members, found


def train_response(params, policy, role, episodes, seed):
    """A best response to ``policy`` (of ``role``) by the learner of the training phases."""
    return best_response(params, policy, role, episodes, seed=seed).policy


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
    members, params = run_population(run_directories(args.runs), custom)
    population = Population().add(*members, *baseline_members(params, args.baselines))
    for role, name in targets:
        population.member(role, name)                 # refuse an unknown target before any training
    if targets:
        population = targeted_best_responses(params, population, targets, args.br_episodes, args.seed,
                                             train_response, progress=True)
    frame = run_tournament(population, params, args.episodes, args.seed, args.out,
                           workers=args.workers or default_workers(), progress=True)
    solution, matrix = metagame_of(frame)
    print(metagame_table(solution, matrix))
    census = pd.read_csv(Path(args.out) / "census.csv")
    if len(census):
        print(census_text(census))
    print(f"wrote {args.out}/crossplay.csv ({len(frame)} pairs), metagame.json and census.csv")
    return 0
