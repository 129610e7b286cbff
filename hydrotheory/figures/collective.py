"""Collective pursuit and escape: <T>/Tmax against the team sizes, with and without flows.

Entry point: :func:`collective_figure` ``(pack, escape) -> Figure`` with the results tables of the
``collective`` and ``group_escape`` sweeps (``hydrotheory/studies/``; ``_small`` variants for
``make figures``).  Left: 1-4 pursuers against one random evader; right: one pursuer against
1-3 evaders (T is the capture of the last one).  Solid lines: every swimmer a pusher with the
paper's D (each carried by and sensing the others' summed flows); dashed: D = 0 for all, no
hydrodynamic interaction.  Points: mean over seeds, bars: standard error over seeds.  Lower is a
better pack.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from hydrotheory.figures import style

__all__ = ["collective_figure", "collective_summary"]

_SERIES = (("random_pursuer_phase", "random", "0.55", "^"),
           ("pure_pursuit_phase", "pure pursuit $N_p=400$", "k", "s"),
           ("learned_pursuer_phase1", "learned (phase 1)", style.PURSUER, "o"))


def collective_summary(table: pd.DataFrame, axis: str, column: str = "T_over_Tmax") -> pd.DataFrame:
    """Per task, team size (``axis``) and flows on/off: mean of ``column`` over seeds, its s.e. and n."""
    needed = {"task", "replicate", axis, "pursuer.D", column}
    missing = sorted(needed - set(table.columns))
    if missing or len(table) == 0:
        raise ValueError(f"table needs rows with columns {sorted(needed)}; missing {missing}")
    frame = pd.DataFrame({"task": table["task"], "n": table[axis].astype(int),
                          "flows": table["pursuer.D"] != 0.0, "y": table[column]})
    g = frame.groupby(["task", "n", "flows"], sort=True)["y"]
    out = g.agg(mean="mean", std=lambda s: s.std(ddof=1), seeds="count").reset_index()
    out["sem"] = out["std"] / np.sqrt(out["seeds"])
    return out.drop(columns="std")


def _panel(ax, summary, xlabel):
    for task, legend, color, marker in _SERIES:
        for flows, ls in ((True, "-"), (False, "--")):
            s = summary[(summary["task"] == task) & (summary["flows"] == flows)]
            if len(s) == 0:
                continue
            ax.errorbar(s["n"], s["mean"], yerr=s["sem"].fillna(0.0), fmt=f"{ls}{marker}", ms=3.5, mfc="white",
                        color=color, capsize=2, label=f"{legend}{'' if flows else ', D = 0'}")
    ax.set_xlabel(xlabel)
    ax.set_xticks(sorted(summary["n"].unique()))
    ax.set_ylim(0.0, 1.05)


def collective_figure(pack: pd.DataFrame, escape: pd.DataFrame):
    """Two panels: pack hunting (against n_pursuers) and group escape (against n_evaders)."""
    fig = style.figure("two", aspect=0.36)
    with style.apply_style():
        ax1 = fig.add_subplot(1, 2, 1)
        _panel(ax1, collective_summary(pack, "game.n_pursuers"), "pursuers (one evader)")
        ax1.set_ylabel(r"$\langle T\rangle / T_{max}$ vs random evaders")
        ax1.set_title("pack hunting")
        ax2 = fig.add_subplot(1, 2, 2, sharey=ax1)
        _panel(ax2, collective_summary(escape, "game.n_evaders"), "evaders (one pursuer)")
        ax2.set_title("group escape: time to catch the last evader")
        ax2.legend(frameon=False, loc="center left", bbox_to_anchor=(1.0, 0.5))
        fig.tight_layout()
    return fig
