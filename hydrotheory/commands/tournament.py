"""``hydrotheory tournament``: every pursuer against every evader of a population, and its meta-game.

Its options, and the checks of their values that ``run`` relies on:
:mod:`hydrotheory.commands.parsers.tournament` (the command line runs them before importing this
module).
"""
from __future__ import annotations

import argparse
from pathlib import Path

import pandas as pd

from hydrotheory.analysis.census import census_text
from hydrotheory.analysis.tournament import metagame_of, metagame_table, run_tournament
from hydrotheory.commands._common import default_workers, params_from_args
from hydrotheory.commands.parsers.tournament import best_response_targets
from hydrotheory.learning.population import population_of_runs, run_directories

__all__ = ["run"]


def run(args: argparse.Namespace) -> int:
    targets = best_response_targets(args.targets)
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
