"""Strategy census and cross-play meta-game, beyond the paper's single examples of Fig. 2(b)-(m).

:func:`census_bars`: for every learner (each phase of each run, each targeted best response)
the share of its games by strategy category (:mod:`hydrotheory.analysis.census`), stacked;
the part of each category that the learner won is solid, the part it lost light.

:func:`training_census_bars`: the same from every game of the training runs (their episode logs carry
each game's labels), per run against the phase, the learner's role alternating with the phase.

:func:`crossplay_heatmap`: <T>/Tmax of every pursuer (rows) against every evader (columns), with
the meta-game's Nash mixtures (:mod:`hydrotheory.analysis.metagame`) as bars beside the rows and
under the columns.  Drawing only: both take the tables the tournament writes.
"""
from __future__ import annotations

import numpy as np

from hydrotheory.figures import style

__all__ = ["CATEGORY_COLOURS", "census_bars", "training_census_bars", "crossplay_heatmap"]

CATEGORY_COLOURS = {
    "pursuer": {"mirroring": style.PURSUER, "tailgating": "tab:orange", "switch": "tab:purple", "other": "0.8"},
    "evader": {"defense": style.EVADER, "linear escape": "tab:cyan", "twirling": "tab:green", "other": "0.8"},
}
_LOST_ALPHA = 0.35


def _check_census(census) -> None:
    need = {"member", "role", "category", "share", "won_share"}
    missing = need - set(getattr(census, "columns", ()))
    if missing or len(census) == 0:
        raise ValueError(f"census needs rows with columns {sorted(need)}; missing {sorted(missing)}")


def _stack(ax, rows, role: str) -> None:
    """Stacked bars, one per member of ``rows`` (census rows of one role, in order)."""
    members = list(dict.fromkeys(rows["member"]))
    x = np.arange(len(members))
    bottom = np.zeros(len(members))
    for cat, colour in CATEGORY_COLOURS[role].items():
        sel = rows[rows["category"] == cat].set_index("member").reindex(members).fillna(0.0)
        won, share = sel["won_share"].to_numpy(), sel["share"].to_numpy()
        ax.bar(x, won, bottom=bottom, color=colour, width=0.8, label=cat)
        ax.bar(x, share - won, bottom=bottom + won, color=colour, alpha=_LOST_ALPHA, width=0.8)
        bottom += share
    ax.set_xticks(x, members, rotation=60, ha="right")
    ax.set_ylim(0, 1)
    ax.set_title(f"{role}s: share of games (solid: won)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), frameon=False)


def census_bars(census):
    """Stacked census bars, pursuers left and evaders right.

    ``census``: a DataFrame with the columns of :data:`hydrotheory.analysis.census.CENSUS_COLUMNS`
    (at least member, role, category, share, won_share), members in the order to draw.
    """
    _check_census(census)
    roles = [r for r in ("pursuer", "evader") if (census["role"] == r).any()]
    fig = style.figure("two", aspect=0.42)
    with style.apply_style():
        widths = [max(1, census[census["role"] == r]["member"].nunique()) for r in roles]
        axes = fig.subplots(1, len(roles), squeeze=False, gridspec_kw={"width_ratios": widths})[0]
        for ax, role in zip(axes, roles):
            _stack(ax, census[census["role"] == role], role)
        axes[0].set_ylabel("share of games")
        fig.tight_layout()
    return fig


def training_census_bars(table):
    """Stacked bars per phase, one panel per run: the share of the phase learner's games in each
    category of its role (solid: won).  ``table``: rows of
    :data:`hydrotheory.analysis.census.TRAINING_CENSUS_COLUMNS`."""
    need = {"run", "phase", "role", "category", "share", "won_share"}
    if need - set(getattr(table, "columns", ())) or len(table) == 0:
        raise ValueError(f"the training census needs rows with columns {sorted(need)}")
    run_ids = sorted(table["run"].unique())
    fig = style.figure("two", aspect=0.25 * len(run_ids) + 0.1)
    with style.apply_style():
        axes = fig.subplots(len(run_ids), 1, squeeze=False, sharex=True)[:, 0]
        for ax, run in zip(axes, run_ids):
            rows = table[table["run"] == run]
            for phase, g in rows.groupby("phase", sort=True):
                role, bottom = str(g["role"].iloc[0]), 0.0
                for cat, colour in CATEGORY_COLOURS[role].items():
                    sel = g[g["category"] == cat]
                    share = float(sel["share"].sum()) if len(sel) else 0.0
                    won = float(sel["won_share"].sum()) if len(sel) else 0.0
                    ax.bar(phase, won, bottom=bottom, color=colour, width=0.8, label=f"{role}: {cat}")
                    ax.bar(phase, share - won, bottom=bottom + won, color=colour, alpha=_LOST_ALPHA, width=0.8)
                    bottom += share
            ax.set_ylim(0, 1)
            ax.set_ylabel(f"run{run}\nshare")
        handles, labels = axes[0].get_legend_handles_labels()
        for ax in axes[1:]:
            h, lab = ax.get_legend_handles_labels()
            handles, labels = handles + h, labels + lab
        unique = dict(zip(labels, handles))
        fig.legend(unique.values(), unique.keys(), loc="center left", bbox_to_anchor=(0.8, 0.5), frameon=False,
                   fontsize=6)
        axes[-1].set_xlabel("phase (odd: pursuer learns, even: evader learns)")
        axes[-1].set_xticks(sorted(table["phase"].unique()))
        axes[0].set_title("training games by strategy of the learner (solid: won)")
        fig.tight_layout(rect=(0, 0, 0.8, 1))
    return fig


def _weights(mixture, names) -> np.ndarray:
    return np.array([float(mixture.get(n, 0.0)) for n in names]) if hasattr(mixture, "get") else \
        np.asarray(mixture, dtype=float)


def crossplay_heatmap(matrix, pursuer_mixture, evader_mixture, value: float | None = None):
    """Heat map of ``matrix`` (pursuers x evaders DataFrame of <T>/Tmax) with both Nash mixtures.

    Mixtures: mappings name -> weight (as in ``metagame.json``) or arrays in the matrix's order.
    """
    A = np.asarray(matrix, dtype=float)
    pursuers, evaders = list(matrix.index), list(matrix.columns)
    p, q = _weights(pursuer_mixture, pursuers), _weights(evader_mixture, evaders)
    if A.ndim != 2 or A.size == 0 or p.shape != (A.shape[0],) or q.shape != (A.shape[1],):
        raise ValueError(f"mixtures of shapes {p.shape}, {q.shape} do not fit a {A.shape} matrix")
    fig = style.figure("two", aspect=0.62)
    with style.apply_style():
        grid = fig.add_gridspec(2, 3, width_ratios=[A.shape[1], 2.2, 0.35], height_ratios=[A.shape[0], 2.2],
                                wspace=0.05, hspace=0.05)
        ax = fig.add_subplot(grid[0, 0])
        im = ax.imshow(A, cmap="viridis", vmin=0.0, vmax=1.0, aspect="auto")
        for (i, j), a in np.ndenumerate(A):
            ax.text(j, i, f"{a:.2f}", ha="center", va="center", fontsize=5, color="w" if a < 0.6 else "k")
        ax.set_yticks(range(len(pursuers)), pursuers)
        ax.tick_params(labelbottom=False)          # the evaders are named under the mixture bars
        ax.set_ylabel("pursuer")
        ax.set_title("<T>/Tmax" + ("" if value is None else f"; meta-game value {value:.3f}"))
        side = fig.add_subplot(grid[0, 1], sharey=ax)
        side.barh(range(len(pursuers)), p, color=style.PURSUER)
        side.set_xlim(0, 1)
        side.set_xlabel("Nash weight")
        side.tick_params(labelleft=False)
        below = fig.add_subplot(grid[1, 0], sharex=ax)
        below.bar(range(len(evaders)), q, color=style.EVADER)
        below.set_ylim(0, 1)
        below.set_xticks(range(len(evaders)), evaders, rotation=60, ha="right")
        below.set_ylabel("Nash\nweight")
        below.set_xlabel("evader")
        fig.colorbar(im, cax=fig.add_subplot(grid[0, 2]), label="<T>/Tmax")
    return fig
