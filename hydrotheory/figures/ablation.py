"""The feature ablation of Appendix B: which strategies a phase-1 pursuer learns with which features.

Entry point: :func:`ablation_figure` ``(table) -> Figure`` with the results table of the
``ablation`` sweep (``hydrotheory/studies/ablation.toml``; ``ablation_small`` for ``make figures``):
tasks ``learned_pursuer_labels`` (a phase-1 pursuer, Sec. III.B, trained and evaluated with the
feature set ``features.set`` of :data:`hydrotheory.core.params.FEATURE_SETS`) and
``random_pursuer_labels`` (the uniform-random pursuer, the labels' false-positive level), both
against the random evader, with the census columns of :mod:`hydrotheory.sweep.tasks`.

Panel (a): <T>/Tmax of the learned pursuer per feature set; the dashed line is the random
pursuer's.  Panel (b): the share of the learned pursuer's captures won by mirroring, tailgating
or a switch between them (Sec. IV.A, Fig. 3; stacked, each game counted once), per feature set; the dashed line and
its band are the labels' false-positive level: the random pursuer's share of games carrying
either label (mean +- s.e., pooled over every row of the random task: it senses nothing, so the
feature set does not change it).  Of its games, not of its captures, which are mostly short lucky
games, too short to hold a relation.

Points and bars: mean over seeds; error bars: standard error over the seeds, or over the games of
the one seed where a cell has one (:func:`ablation_summary`).
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from hydrotheory.core.params import FEATURE_SETS
from hydrotheory.figures import style

__all__ = ["ablation_figure", "ablation_summary", "ablation_quantities", "set_order", "LEARNED", "RANDOM",
           "CATEGORIES", "SET_COLUMN"]

LEARNED, RANDOM = "learned_pursuer_labels", "random_pursuer_labels"
#: The pursuer census categories of the tasks (each game in at most one of them).
CATEGORIES = ("mirroring", "tailgating", "switch")
SET_COLUMN = "features.set"
_COLOURS = {"mirroring": "tab:green", "tailgating": "tab:orange", "switch": "tab:purple"}


def set_order(sets) -> list:
    """The feature sets in the order of ``FEATURE_SETS``, unknown names after them, sorted."""
    sets = set(sets)
    known = [s for s in FEATURE_SETS if s in sets]
    return known + sorted(sets - set(known))


def _binomial_sem(p: pd.Series, n: pd.Series) -> pd.Series:
    n = n.astype(float)
    return np.sqrt(p * (1.0 - p) / n.where(n > 0))


def ablation_quantities(table: pd.DataFrame) -> dict:
    """Per row of ``table``: ``{quantity: (value, its standard error over the row's own games)}``.

    Besides the task's columns: ``pursuit`` (mirroring + tailgating + switch: a game carrying
    either relation), ``with_mirroring`` (mirroring + switch) and ``with_tailgating`` (tailgating
    + switch), each ``_of_captures`` and ``_of_games``."""
    missing = sorted({"task", "replicate", SET_COLUMN, "T_over_Tmax", "T_over_Tmax_sem", "capture_fraction",
                      "episodes", "games_with_capture"} - set(table.columns))
    if missing or len(table) == 0:
        raise ValueError(f"an ablation table needs rows and the census columns of the *_labels tasks; "
                         f"missing {missing}")
    captured = table["capture_fraction"].astype(float)
    out = {"T_over_Tmax": (table["T_over_Tmax"].astype(float), table["T_over_Tmax_sem"].astype(float)),
           "capture_fraction": (captured, _binomial_sem(captured, table["episodes"]))}
    for of, n in (("captures", table["games_with_capture"]), ("games", table["episodes"])):
        c = {k: table[f"{k}_of_{of}"].astype(float) for k in CATEGORIES}
        derived = {**c, "pursuit": c["mirroring"] + c["tailgating"] + c["switch"],
                   "with_mirroring": c["mirroring"] + c["switch"], "with_tailgating": c["tailgating"] + c["switch"]}
        out |= {f"{k}_of_{of}": (v, _binomial_sem(v, n)) for k, v in derived.items()}
    return out


def ablation_summary(table: pd.DataFrame, pooled: bool = False) -> pd.DataFrame:
    """Per task and feature set (per task alone with ``pooled``) and quantity of
    :func:`ablation_quantities`: ``mean`` over the seeds with a value (a share of captures has
    none where no game was captured), ``seeds``, ``sem`` (over those seeds where two or more, else
    over the one seed's games) and ``sem_over``."""
    keys = ["task"] if pooled else ["task", "set"]
    frames = []
    for name, (value, one) in ablation_quantities(table).items():
        f = pd.DataFrame({"task": table["task"], "set": table[SET_COLUMN], "y": value, "one": one})
        g = f.dropna(subset=["y"]).groupby(keys, sort=True)
        s = g["y"].agg(mean="mean", std=lambda v: v.std(ddof=1), seeds="count").reset_index()
        s["sem"] = np.where(s["seeds"] > 1, s["std"] / np.sqrt(s["seeds"]), g["one"].first().to_numpy())
        frames.append(s.drop(columns="std").assign(quantity=name,
                                                   sem_over=np.where(s["seeds"] > 1, "seeds", "games")))
    return pd.concat(frames, ignore_index=True)


def _cells(summary: pd.DataFrame, task: str, quantity: str, sets: list) -> pd.DataFrame:
    s = summary[(summary["task"] == task) & (summary["quantity"] == quantity)].set_index("set")
    return s.reindex(sets)


def _reference(table: pd.DataFrame, quantity: str):
    """(mean, sem) of the random pursuer pooled over its rows, or None without such rows."""
    if not (table["task"] == RANDOM).any():
        return None
    s = ablation_summary(table[table["task"] == RANDOM], pooled=True)
    row = s[s["quantity"] == quantity]
    return None if row.empty else (float(row["mean"].iloc[0]), float(np.nan_to_num(row["sem"].iloc[0])))


def _reference_line(ax, ref, label: str) -> None:
    if ref is None:
        return
    mean, sem = ref
    ax.axhline(mean, color="0.4", ls="--", lw=0.8, label=label)
    if sem > 0:
        ax.axhspan(mean - sem, mean + sem, color="0.85", lw=0, zorder=0)


def _set_label(name: str) -> str:
    return name.replace("no_", "no ").replace("_", "\n")


def _time_panel(ax, table, summary, sets) -> None:
    x = np.arange(len(sets))
    c = _cells(summary, LEARNED, "T_over_Tmax", sets)
    ax.errorbar(x, c["mean"], yerr=c["sem"].fillna(0.0), fmt="o", color=style.PURSUER, ms=4, capsize=2,
                label="learned (phase 1)")
    _reference_line(ax, _reference(table, "T_over_Tmax"), "random pursuer")
    ax.set_ylabel(r"$\langle T\rangle / T_{max}$ vs random evader")
    ax.set_ylim(0.0, 1.05)
    ax.set_title("(a) pursuit time")


def _strategy_panel(ax, table, summary, sets) -> None:
    x, bottom = np.arange(len(sets)), np.zeros(len(sets))
    for k in CATEGORIES:
        h = _cells(summary, LEARNED, f"{k}_of_captures", sets)["mean"].fillna(0.0).to_numpy()
        ax.bar(x, h, 0.6, bottom=bottom, color=_COLOURS[k], label="switch (or both)" if k == "switch" else k)
        bottom += h
    total = _cells(summary, LEARNED, "pursuit_of_captures", sets)
    ax.errorbar(x, total["mean"].fillna(0.0), yerr=total["sem"].fillna(0.0), fmt="none", color="k", capsize=2)
    _reference_line(ax, _reference(table, "pursuit_of_games"), "random pursuer\n(false positives)")
    ax.set_ylabel("share of captures")
    ax.set_ylim(0.0, 1.0)
    ax.set_title("(b) captures by mirroring / tailgating")


def ablation_figure(table: pd.DataFrame):
    """Panels (a) and (b) of the module docstring, one column of each per feature set."""
    summary = ablation_summary(table)
    sets = set_order(table.loc[table["task"] == LEARNED, SET_COLUMN])
    if not sets:
        raise ValueError(f"ablation_figure needs rows of the task {LEARNED!r}")
    fig = style.figure("two", aspect=0.36)
    with style.apply_style():
        axes = fig.subplots(1, 2)
        for ax, draw, gid in zip(axes, (_time_panel, _strategy_panel), ("panel:time", "panel:strategies")):
            draw(ax, table, summary, sets)
            ax.set_xticks(np.arange(len(sets)), [_set_label(s) for s in sets])
            ax.set_xlim(-0.6, len(sets) - 0.4)
            ax.set_xlabel("feature set")
            ax.set_gid(gid)
        axes[0].legend(frameon=False, fontsize=6, loc="upper left")
        axes[1].legend(frameon=False, fontsize=6, loc="center left", bbox_to_anchor=(1.0, 0.5))
        fig.tight_layout()
    return fig
