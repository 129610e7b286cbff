"""The equal-budget comparison of the training schemes, run and drawn: ``python -m hydrotheory.reproduce.schemes``.

The comparison itself is :mod:`hydrotheory.learning.comparison` (its command line, sizes, resumable
units); this entry point passes it the drawing, :func:`hydrotheory.figures.schemes.schemes_figure`,
with the comparison's goal.  It sits in ``reproduce`` because it joins the two: the learner
imports no figure, and a figure imports no learner::

    python -m hydrotheory.reproduce.schemes --out paper_figures/studies/schemes --size large
"""
from __future__ import annotations

import sys

from hydrotheory.core.entry import quiet_interrupts_while_importing

PROG = "python -m hydrotheory.reproduce.schemes"

if __name__ == "__main__":       # Ctrl-C during the imports below: one line, exit 130
    quiet_interrupts_while_importing(PROG)

import matplotlib.pyplot as plt  # noqa: E402

from hydrotheory.figures import style  # noqa: E402
from hydrotheory.figures.schemes import schemes_figure  # noqa: E402
from hydrotheory.learning.comparison import GOAL, main as comparison_main  # noqa: E402

__all__ = ["PROG", "save_schemes_figure", "main"]


def save_schemes_figure(out, table, crossplay) -> list[str]:
    """Draw :func:`~hydrotheory.figures.schemes.schemes_figure` as ``out/schemes.png`` and ``.pdf``;
    returns the file names."""
    fig = schemes_figure(table, crossplay, GOAL)
    style.save(fig, f"{out}/schemes")
    plt.close(fig)
    return ["schemes.png", "schemes.pdf"]


def main(argv=None) -> int:
    """The comparison's command line (:func:`hydrotheory.learning.comparison.main`), drawing the figure."""
    return comparison_main(argv, figure=save_schemes_figure, prog=PROG)


if __name__ == "__main__":
    sys.exit(main())
