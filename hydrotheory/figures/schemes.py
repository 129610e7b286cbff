r"""The equal-budget comparison of the training schemes: duality gap against training games, and
the final cross-play.

The left panel shows G = max_e V(P, e) - min_p V(p, E) (Johanson et al. 2011; Lanctot et al.
2017) of each scheme's pair after each checkpoint, against the training games spent: the mean over training
seeds as a line, the 95% bootstrap band over the seeds (:mod:`hydrotheory.figures.bands`); the best-response budget of the
gap is in the title (G is a lower bound that grows with it).  The dashed line is the goal
G = 0.2 Tmax.

The right panel shows <T>/Tmax of every scheme's final pursuer (rows) against every scheme's
final evader (columns), each side the uniform mixture of its seeds' final policies, as a heat map.

Drawing only: :func:`schemes_figure` takes the tables of
:func:`hydrotheory.learning.comparison.run_comparison` and its goal; the command that runs the
comparison and draws it is ``python -m hydrotheory.reproduce.schemes --out DIR --size large``.
"""
from __future__ import annotations

import numpy as np

from hydrotheory.figures import style
from hydrotheory.figures.bands import CONFIDENCE, bootstrap_band

__all__ = ["schemes_figure"]

_NEED_GAPS = {"scheme", "seed", "checkpoint", "training_episodes", "G", "br_episodes", "eval_episodes"}
_NEED_CROSS = {"pursuer_scheme", "evader_scheme", "mean_T_over_Tmax"}


def _check(frame, need: set, what: str) -> None:
    missing = need - set(getattr(frame, "columns", ()))
    if missing or len(frame) == 0:
        raise ValueError(f"{what} needs rows with columns {sorted(need)}; missing {sorted(missing)}")


def _gap_panel(ax, table, goal) -> None:
    for scheme, g in table.groupby("scheme", sort=False):
        seeds = g.pivot_table(index="seed", columns="checkpoint", values="G").dropna(axis=1)
        x = g.groupby("checkpoint")["training_episodes"].mean().loc[seeds.columns]
        mean, lo, hi = bootstrap_band(seeds.to_numpy())
        line, = ax.plot(x, mean, marker="o", ms=3, label=f"{scheme} ({len(seeds)} seeds)")
        ax.fill_between(x, lo, hi, color=line.get_color(), alpha=0.2, lw=0)
    ax.axhline(goal, color="0.4", ls="--", lw=0.8, label=f"goal G = {goal}")
    b, last = table.iloc[0], int(table[table.checkpoint == table.checkpoint.max()].br_episodes.iloc[0])
    br = f"{int(b.br_episodes)}" + ("" if last == int(b.br_episodes) else f" ({last} last)")
    ax.set_xlabel("training games per run")
    ax.set_ylabel("duality gap G (units of Tmax)")
    ax.set_title(f"(a) G, {CONFIDENCE:.0%} bootstrap band over seeds; best responses of {br} games, "
                 f"{int(b.eval_episodes)} eval games", wrap=True)
    ax.set_ylim(bottom=min(0.0, float(table.G.min())))
    ax.legend(frameon=False)


def _crossplay_panel(fig, ax, crossplay) -> None:
    order = list(dict.fromkeys(crossplay.pursuer_scheme))
    cols = list(dict.fromkeys(crossplay.evader_scheme))
    A = crossplay.pivot(index="pursuer_scheme", columns="evader_scheme", values="mean_T_over_Tmax").loc[order, cols]
    A = np.asarray(A, dtype=float)
    im = ax.imshow(A, cmap="viridis", vmin=0.0, vmax=1.0)
    for (i, j), a in np.ndenumerate(A):
        ax.text(j, i, f"{a:.2f}", ha="center", va="center", color="w" if a < 0.6 else "k")
    ax.set_xticks(range(len(cols)), cols, rotation=30, ha="right")
    ax.set_yticks(range(len(order)), order)
    ax.set_xlabel("final evader of")
    ax.set_ylabel("final pursuer of")
    ax.set_title("(b) final cross-play <T>/Tmax")
    fig.colorbar(im, ax=ax, label="<T>/Tmax", shrink=0.8)


def schemes_figure(table, crossplay, goal):
    """Both panels of the module docstring; ``goal``: the dashed line, in units of Tmax
    (:data:`hydrotheory.learning.comparison.GOAL`).

    ``table``: ``schemes.csv`` (at least scheme, seed, checkpoint, training_episodes, G,
    br_episodes, eval_episodes); ``crossplay``: ``crossplay.csv`` (pursuer_scheme, evader_scheme,
    mean_T_over_Tmax).
    """
    _check(table, _NEED_GAPS, "the gap table")
    _check(crossplay, _NEED_CROSS, "the cross-play table")
    fig = style.figure("two", aspect=0.42)
    with style.apply_style():
        left, right = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.5, 1.0]})
        _gap_panel(left, table, goal)
        _crossplay_panel(fig, right, crossplay)
        fig.tight_layout()
    return fig
