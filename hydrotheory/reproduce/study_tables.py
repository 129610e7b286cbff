"""Markdown tables of the sweep studies: mean +- standard error of every cell.

:func:`study_tables` ``(kind, table) -> list of lines`` turns the results table of a sweep
(:func:`hydrotheory.sweep.dask_sweep.run_sweep`) into the tables of the README, from the same
summaries the figures draw (:func:`hydrotheory.figures.collective.cell_summary`): rows are the
pursuer kinds (and flows on/off for the team studies), columns the study's axis.  Each table
says whether its errors are over seeds or, with one seed, over that seed's games.
:func:`spec_size` states a spec's size in words.
"""
from __future__ import annotations

import pandas as pd

from hydrotheory.core.params import Params
from hydrotheory.figures.arena import arena_summary
from hydrotheory.figures.collective import SERIES, collective_summary
from hydrotheory.figures.supplementary import study_summary

__all__ = ["study_tables", "spec_size", "TEAM_AXES"]

#: Team study kind -> the team size it varies.
TEAM_AXES = {"collective": "game.n_pursuers", "group_escape": "game.n_evaders"}
_NAMES = {task: legend.replace("$N_p=400$", "N_p = 400") for task, legend, _, _ in SERIES}
_QUANTITIES = {
    "T_over_Tmax": "<T>/Tmax, T the last capture (Tmax if an evader survives)",
    "capture_fraction": "share of games in which every evader was caught",
    "first_capture_over_Tmax": "first capture / Tmax",
    "first_caught_ahead": "share of the first captures that took the evader most nearly ahead of the pursuer "
                          "at the start (chance 1/n)",
    "first_caught_isolated": "share of the first captures that took the evader farthest from its nearest "
                             "fellow at the start (chance 1/n)",
}
#: Supplementary study kind -> the name of its x axis (:data:`hydrotheory.figures.supplementary.STUDIES`).
_X_LABELS = {"noise": "D_r", "speed_ratio": "v_p/v_e", "dipole": "D"}
_TEAM_COLUMNS = {"collective": ("T_over_Tmax", "capture_fraction"),
                 "group_escape": ("T_over_Tmax", "first_capture_over_Tmax", "capture_fraction",
                                  "first_caught_ahead", "first_caught_isolated")}


def _cell(mean, sem) -> str:
    if mean != mean:
        return "-"
    return f"{mean:.3f} +- {sem:.3f}" if sem == sem else f"{mean:.3f}"


def _errors_note(summary: pd.DataFrame) -> str:
    filled = summary[summary["seeds"] > 0]          # cells where the column is defined
    over = set(filled["sem_over"])
    seeds = int(filled["seeds"].max()) if len(filled) else 0
    if over == {"seeds"}:
        return f"mean +- standard error over {seeds} seeds"
    if over == {"games"}:
        return "mean +- standard error over the games of one seed"
    return "mean +- standard error over the seeds (over the games where a cell has one seed)"


def _grid(summary, rows, col, col_label) -> list[str]:
    """A markdown table: one row per ``rows`` key (label, selector), one column per value of ``col``."""
    values = sorted(summary[col].dropna().unique(), key=_order)
    lines = ["| pursuer | " + " | ".join(col_label(v) for v in values) + " |", "|---|" + "---|" * len(values)]
    for label, sel in rows:
        s = summary[sel(summary)]
        if len(s) == 0:
            continue
        by = {v: r for v, r in zip(s[col], s.itertuples())}
        lines.append(f"| {label} | " + " | ".join(_cell(by[v].mean, by[v].sem) if v in by else "-"
                                                   for v in values) + " |")
    return lines


#: Where the geometries without an arena go among the columns: after the radii, in this order.
_TEXT_ORDER = ("unbounded", "plane wall")


def _order(value):
    """Numbers first in order, then the geometries without an arena."""
    try:
        return (0, float(value))
    except (TypeError, ValueError):
        return (1, _TEXT_ORDER.index(value) if value in _TEXT_ORDER else len(_TEXT_ORDER))


def _block(title, summary, rows, col, col_label) -> list[str]:
    return [f"**{title}**; {_errors_note(summary)}:", "", *_grid(summary, rows, col, col_label), ""]


def _task_rows(tasks):
    return [(_NAMES.get(t, t), lambda s, t=t: s["task"] == t) for t in tasks]


def _team_rows(tasks):
    return [(f"{_NAMES.get(t, t)}, {'flows' if flows else 'D = 0'}",
             lambda s, t=t, f=flows: (s["task"] == t) & (s["flows"] == f)) for t in tasks for flows in (True, False)]


def _tasks(table):
    known = [t for t, *_ in SERIES if t in set(table["task"])]
    return known + sorted(set(table["task"]) - set(known))


def study_tables(kind: str, table: pd.DataFrame) -> list[str]:
    """README lines of the tables of one study (kind: the spec name less ``_small``)."""
    tasks = _tasks(table)
    if kind in TEAM_AXES:
        axis, lines = TEAM_AXES[kind], []
        who = "pursuers" if kind == "collective" else "evaders"
        for column in _TEAM_COLUMNS[kind]:
            if column not in table or table[column].isna().all():
                continue
            s = collective_summary(table, axis, column)
            lines += _block(_QUANTITIES[column], s, _team_rows(tasks), "n", lambda v: f"{int(v)} {who if v != 1 else who[:-1]}")
        return lines
    if kind == "arena":
        return [line for column, title in (("T_over_Tmax", "<T>/Tmax"), ("capture_fraction", "capture fraction"))
                for line in _block(title, arena_summary(table, column), _task_rows(tasks), "geometry",
                                   _geometry_label)]
    if kind in _X_LABELS:
        s = study_summary(kind, table).rename(columns={"n": "seeds"}).assign(sem_over="seeds")
        return _block("<T>/Tmax", s, _task_rows(tasks), "x", lambda v: f"{_X_LABELS[kind]} = {v:g}")
    raise ValueError(f"no tables for study kind {kind!r}")


def _geometry_label(value) -> str:
    try:
        return f"R_a = {float(value):g} R0"
    except ValueError:
        return str(value)


def spec_size(spec) -> str:
    """The size of a sweep spec in words: seeds, games per task, what its [base] changes."""
    parts = [f"{spec.replicates} seed{'s' if spec.replicates != 1 else ''} per cell"]
    for task in spec.tasks:
        a = spec.args[task]
        games = (f"{a['episodes']} training + {a['eval_episodes']} evaluation games" if "eval_episodes" in a
                 else f"{a['episodes']} games")
        parts.append(f"{_NAMES.get(task, task)}: {games}")
    changed = _changed(spec.base)
    return "; ".join(parts) + (f"; {', '.join(changed)}" if changed else "")


def _changed(params) -> list[str]:
    paper = Params().to_full_dict()
    return [f"{sec}.{k} = {v}" for sec, fields in params.to_full_dict().items() for k, v in fields.items()
            if paper[sec][k] != v]
