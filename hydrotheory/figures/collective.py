"""Collective pursuit and escape: <T>/Tmax against the team sizes, with and without flows.

Entry point: :func:`collective_figure` ``(pack, escape) -> Figure`` with the results tables of the
``collective`` and ``group_escape`` sweeps (``hydrotheory/studies/``; ``_small`` variants for
``make figures``); either may be None, and its panel is left out.  Pack panel: 1-4 pursuers
against one random evader; escape panel: one pursuer against 1-3 evaders (T is the capture of the
last one; open symbols: the first capture).  Solid lines: every swimmer a pusher with the paper's
D (each carried by and sensing the others' summed flows); dashed: D = 0 for all, no hydrodynamic
interaction and no cue (a learned pursuer is then blind).  Points: mean over seeds; bars: the
standard error of :func:`cell_summary`.  Lower is a better pack.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from hydrotheory.figures import style

__all__ = ["collective_figure", "collective_summary", "cell_summary", "SERIES"]

#: (task, legend, colour, marker) of each pursuer kind, in the order drawn and tabulated.
SERIES = (("random_pursuer_phase", "random", "0.55", "^"),
          ("pure_pursuit_phase", "pure pursuit $N_p=400$", "k", "s"),
          ("learned_pursuer_phase1", "learned (phase 1)", style.PURSUER, "o"))
#: Column -> (column of its per-seed standard error, or of the games behind a share).
_GAMES_SEM = {"T_over_Tmax": ("sem", "T_over_Tmax_sem"),
              "first_capture_over_Tmax": ("sem", "first_capture_over_Tmax_sem"),
              "capture_fraction": ("share", "episodes"),
              "first_caught_ahead": ("share", "games_with_capture"),
              "first_caught_isolated": ("share", "games_with_capture")}


def _one_seed_sem(table: pd.DataFrame, column: str) -> pd.Series:
    """Each row's standard error over its own games (NaN where the table does not say)."""
    kind, source = _GAMES_SEM.get(column, (None, None))
    if source not in table:
        return pd.Series(np.nan, index=table.index)
    if kind == "sem":
        return table[source].astype(float)
    p, n = table[column].astype(float), table[source].astype(float)
    return np.sqrt(p * (1.0 - p) / n.where(n > 0))


def cell_summary(frame: pd.DataFrame, keys: list, table: pd.DataFrame, column: str) -> pd.DataFrame:
    """Per cell of ``keys`` (columns of ``frame``, one row per task of ``table``): the mean of
    ``column`` over seeds, ``seeds``, and ``sem``: the standard error over the seeds with two or
    more, else the one seed's over its games (``sem_over`` says which)."""
    needed = {"task", "replicate", column}
    missing = sorted(needed - set(table.columns))
    if missing or len(table) == 0:
        raise ValueError(f"table needs rows with columns {sorted(needed)}; missing {missing}")
    frame = frame.assign(y=table[column].astype(float), one=_one_seed_sem(table, column))
    g = frame.groupby(keys, sort=True)
    out = g["y"].agg(mean="mean", std=lambda s: s.std(ddof=1), seeds="count").reset_index()
    out["sem"] = np.where(out["seeds"] > 1, out["std"] / np.sqrt(out["seeds"]), g["one"].first().to_numpy())
    out["sem_over"] = np.where(out["seeds"] > 1, "seeds", "games")
    return out.drop(columns="std")


def collective_summary(table: pd.DataFrame, axis: str, column: str = "T_over_Tmax") -> pd.DataFrame:
    """Per task, team size (``axis``) and flows on/off: :func:`cell_summary` of ``column``."""
    missing = sorted({axis, "pursuer.D"} - set(table.columns))
    if missing:
        raise ValueError(f"table needs the columns {axis!r} and 'pursuer.D'; missing {missing}")
    frame = pd.DataFrame({"task": table["task"], "n": table[axis].astype(int), "flows": table["pursuer.D"] != 0.0})
    return cell_summary(frame, ["task", "n", "flows"], table, column)


def _panel(ax, summary, xlabel, first=None):
    for task, legend, color, marker in SERIES:
        for flows, ls in ((True, "-"), (False, "--")):
            s = summary[(summary["task"] == task) & (summary["flows"] == flows)]
            if len(s) == 0:
                continue
            ax.errorbar(s["n"], s["mean"], yerr=s["sem"].fillna(0.0), fmt=f"{ls}{marker}", ms=3.5,
                        mfc=color if flows else "white", color=color, capsize=2,
                        label=f"{legend}{'' if flows else ', D = 0'}")
            f = None if first is None else first[(first["task"] == task) & (first["flows"] == flows)]
            if f is not None and len(f):
                ax.plot(f["n"], f["mean"], ls=":", marker=marker, ms=2.5, mfc="none", color=color, lw=0.6)
    ax.set_xlabel(xlabel)
    ax.set_xticks(sorted(summary["n"].unique()))
    ax.set_ylim(0.0, 1.05)


def collective_figure(pack: pd.DataFrame | None, escape: pd.DataFrame | None = None):
    """Pack hunting (against n_pursuers) and group escape (against n_evaders); None leaves one out."""
    panels = [t for t in (pack, escape) if t is not None]
    if not panels:
        raise ValueError("collective_figure needs a pack table, an escape table or both")
    fig = style.figure("two" if len(panels) == 2 else "one", aspect=0.36 if len(panels) == 2 else 0.72)
    with style.apply_style():
        axes = fig.subplots(1, len(panels), sharey=True, squeeze=False)[0]
        ax = iter(axes)
        if pack is not None:
            a = next(ax)
            _panel(a, collective_summary(pack, "game.n_pursuers"), "pursuers (one evader)")
            a.set_title("pack hunting")
            a.set_gid("panel:pack")
        if escape is not None:
            a = next(ax)
            first = collective_summary(escape, "game.n_evaders", "first_capture_over_Tmax") \
                if "first_capture_over_Tmax" in escape else None
            _panel(a, collective_summary(escape, "game.n_evaders"), "evaders (one pursuer)", first)
            a.set_title("group escape: last capture (dotted: first)")
            a.set_gid("panel:escape")
        axes[0].set_ylabel(r"$\langle T\rangle / T_{max}$ vs random evaders")
        axes[-1].legend(frameon=False, fontsize=6, loc="center left", bbox_to_anchor=(1.0, 0.5))
        fig.tight_layout()
    return fig
