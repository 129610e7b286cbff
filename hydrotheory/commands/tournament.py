"""``hydrotheory tournament``: every pursuer against every evader of a population, and its meta-game.

Its options, and the checks of their values that ``run`` relies on:
:mod:`hydrotheory.commands.parsers.tournament` (the command line runs them before importing this
module).

No finished tournament is replaced unasked: an ``--out`` holding the finished tournament of
another plan (games per pair, seed, parameters, learners, baselines, best responses;
:func:`hydrotheory.analysis.tournament.plan_difference`) is refused in one line naming what
differs.  ``--force`` plays the new one in a staging folder beside it, seeded with the old pairs
(reused where their identity matches), and swaps it in only when complete.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import pandas as pd

from hydrotheory.analysis.census import census_text
from hydrotheory.analysis.tournament import metagame_of, metagame_table, plan_difference, run_tournament, tournament_plan
from hydrotheory.commands._common import default_workers, params_from_args
from hydrotheory.commands.parsers.tournament import best_response_targets
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.io import check_output_dir, link_tree, staging_dir, swap_dirs
from hydrotheory.learning.population import population_of_runs, run_directories, run_population

__all__ = ["run"]


def _where(args, plan: dict) -> Path:
    """The folder to play into: ``--out``, or with ``--force`` over a finished tournament of another
    plan, its staging folder (holding the old pairs); refused without ``--force``."""
    out = Path(args.out)
    differ = plan_difference(out, plan)
    if differ is None:
        return out
    if not getattr(args, "force", False):
        raise HydrotheoryError(f"--out {str(out)!r} holds a finished tournament of another plan ({differ}); choose "
                               "another --out, or replace it with --force (the old results stay until the new ones "
                               "are complete)")
    stage = staging_dir(out)
    check_output_dir(stage, "the staging folder of --force")
    link_tree(out / "pairs", stage / "pairs")
    return stage


def run(args: argparse.Namespace) -> int:
    targets = best_response_targets(args.targets)
    custom = params_from_args(args) if (args.config or args.overrides) else None
    dirs = run_directories(args.runs)
    learners, run_params = run_population(dirs, custom)
    plan = tournament_plan(learners, run_params, args.baselines, targets, args.br_episodes, args.episodes, args.seed)
    where = _where(args, plan)
    population, params = population_of_runs(dirs, custom, args.baselines, targets,
                                            args.br_episodes, args.seed, progress=True)
    frame = run_tournament(population, params, args.episodes, args.seed, where,
                           workers=args.workers or default_workers(), progress=True, plan=plan)
    if where != Path(args.out):
        swap_dirs(where, args.out)
    solution, matrix = metagame_of(frame)
    print(metagame_table(solution, matrix))
    census = pd.read_csv(Path(args.out) / "census.csv")
    if len(census):
        print(census_text(census))
    print(f"wrote {args.out}/crossplay.csv ({len(frame)} pairs), metagame.json and census.csv")
    return 0
