"""Equal-budget comparison of the training schemes by the duality gap G (alternating, PSRO, MMD).

A thin wrapper: the comparison lives in :mod:`hydrotheory.learning.comparison` (resumable units,
named sizes, the final cross-play and census), runs through :mod:`hydrotheory.reproduce.schemes`
and is drawn by :mod:`hydrotheory.figures.schemes`; this script passes its arguments on, e.g. a
smoke run::

    .venv/bin/python benchmarks/schemes.py --size smoke --set game.Tmax_over_T0=2 --out /tmp/schemes_tiny

The committed larger size is ``python -m hydrotheory.reproduce.schemes --out
paper_figures/studies/schemes --size large`` (its README states the sizes); ``--size paper`` is the
paper's budget of 30000 training games per run.
"""
from __future__ import annotations

import sys

from hydrotheory.reproduce.schemes import main

if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
