"""Markdown tables of the sweep studies: mean +- standard error of every cell.

:func:`study_tables` ``(kind, table) -> list of lines`` turns the results table of a sweep
(:func:`hydrotheory.sweep.dask_sweep.run_sweep`) into the tables of the README, from the same
summaries the figures draw (:func:`hydrotheory.figures.collective.cell_summary`): rows are the
pursuer kinds (and flows on/off for the team studies), columns the study's axis.  Each table
says whether its errors are over seeds or, with one seed, over that seed's games.
:func:`spec_size` states a spec's size in words.

The feature ablation (Appendix B, :mod:`hydrotheory.figures.ablation`) has one table, rows the
quantities, columns the feature sets and the random pursuer, then :func:`ablation_verdicts`:
for each of the paper's three claims a verdict computed from the table.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import pandas as pd

from hydrotheory.core.markdown import markdown_escape
from hydrotheory.core.params import FEATURE_SETS, Params
from hydrotheory.figures.ablation import LEARNED, RANDOM, SET_COLUMN, ablation_summary, set_order
from hydrotheory.figures.arena import arena_summary
from hydrotheory.figures.collective import SERIES, collective_summary
from hydrotheory.figures.supplementary import study_summary

__all__ = ["study_tables", "spec_size", "TEAM_AXES", "Verdict", "ablation_verdicts", "larger_sets", "ABLATION_SETS",
           "SIGNIFICANCE", "flow_verdicts"]

#: Team study kind -> the team size it varies.
TEAM_AXES = {"collective": "game.n_pursuers", "group_escape": "game.n_evaders"}
_NAMES = {task: legend.replace("$N_p=400$", "N_p = 400") for task, legend, _, _ in SERIES} | {
    LEARNED: "learned (phase 1), labelled", RANDOM: "random, labelled"}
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
    """README lines of the tables of one study (kind: the spec name less ``_small``), Markdown-escaped."""
    return [markdown_escape(line) for line in _study_lines(kind, table)]


def _study_lines(kind: str, table: pd.DataFrame) -> list[str]:
    tasks = _tasks(table)
    if kind in TEAM_AXES:
        axis, lines = TEAM_AXES[kind], []
        who = "pursuers" if kind == "collective" else "evaders"
        for column in _TEAM_COLUMNS[kind]:
            if column not in table or table[column].isna().all():
                continue
            s = collective_summary(table, axis, column)
            lines += _block(_QUANTITIES[column], s, _team_rows(tasks), "n", lambda v: f"{int(v)} {who if v != 1 else who[:-1]}")
        return lines + flow_verdicts(kind, table, tasks)
    if kind == "arena":
        return [line for column, title in (("T_over_Tmax", "<T>/Tmax"), ("capture_fraction", "capture fraction"))
                for line in _block(title, arena_summary(table, column), _task_rows(tasks), "geometry",
                                   _geometry_label)]
    if kind in _X_LABELS:
        s = study_summary(kind, table).rename(columns={"n": "seeds"}).assign(sem_over="seeds")
        return _block("<T>/Tmax", s, _task_rows(tasks), "x", lambda v: f"{_X_LABELS[kind]} = {v:g}")
    if kind == "ablation":
        return ablation_tables(table)
    raise ValueError(f"no tables for study kind {kind!r}")


#: Team study kind -> (quantity compared, question the flows verdict answers).
_FLOW_QUESTIONS = {
    "collective": ("T_over_Tmax", "Do the pursuers' flows help or hinder a pack? <T>/Tmax with n pursuers over "
                                  "that with one, with flows against D = 0"),
    "group_escape": ("first_capture_over_Tmax", "Does the group's flow shield it? The first capture with n "
                                                "evaders over that of one evader, with flows against D = 0"),
}


def _ratio(num, den):
    """num / den with the standard error propagated (independent cells)."""
    r = num.mean / den.mean
    return r, abs(r) * math.hypot(num.sem / num.mean, den.sem / den.mean)


def flow_verdicts(kind: str, table: pd.DataFrame, tasks) -> list[str]:
    """For each pursuer kind and team size n > 1: the ratio of the team's result to the one-on-one
    result with flows and with D = 0, and a verdict from their difference (beyond
    :data:`SIGNIFICANCE` combined standard errors: the flows help or hinder; else no measurable
    effect).  Empty where the study lacks D = 0 or one-on-one cells."""
    column, question = _FLOW_QUESTIONS[kind]
    if column not in table or table[column].isna().all():
        return []
    s = collective_summary(table, TEAM_AXES[kind], column)
    cell = {(r.task, int(r.n), bool(r.flows)): r for r in s.itertuples()}
    lines = []
    for task in tasks:
        for n in sorted({k[1] for k in cell if k[0] == task and k[1] > 1}):
            keys = [(task, n, True), (task, 1, True), (task, n, False), (task, 1, False)]
            if not all(k in cell for k in keys) or any(cell[k].mean <= 0 for k in keys[1::2]):
                continue
            (rf, ef), (r0, e0) = _ratio(cell[keys[0]], cell[keys[1]]), _ratio(cell[keys[2]], cell[keys[3]])
            err = math.hypot(ef, e0)
            who = "pursuers" if kind == "collective" else "evaders"
            if err == err and abs(rf - r0) > SIGNIFICANCE * err:
                helps = (rf < r0) == (kind == "collective")
                effect = (f"the flows help the {'pack' if kind == 'collective' else 'group'}" if helps else
                          f"the flows hinder the {'pack' if kind == 'collective' else 'group'}")
            else:
                effect = "no measurable effect of the flows"
            lines.append(f"- {_NAMES.get(task, task)}, {n} {who}: {rf:.2f} +- {ef:.2f} with flows, "
                         f"{r0:.2f} +- {e0:.2f} at D = 0: {effect}")
    return [f"**{question}** (ratios; a verdict needs a difference beyond {SIGNIFICANCE:g} standard errors):",
            ""] + lines + [""] if lines else []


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


# -- the feature ablation (Appendix B) ---------------------------------------------------------
#: The three sets of the paper's ablation: Table I, without memory, without the strain harmonics.
ABLATION_SETS = ("table1", "no_memory", "no_strain_harmonics")
#: A share is above another where the difference exceeds this many combined standard errors.
SIGNIFICANCE = 2.0
_ABLATION_ROWS = (("T_over_Tmax", "<T>/Tmax"), ("capture_fraction", "capture fraction"),
                  ("mirroring_of_captures", "captures by mirroring (only)"),
                  ("tailgating_of_captures", "captures by tailgating (only)"),
                  ("switch_of_captures", "captures by a switch (or both)"),
                  ("pursuit_of_captures", "captures by mirroring or tailgating"),
                  ("pursuit_of_games", "games with mirroring or tailgating"))


class Verdict(NamedTuple):
    claim: int        # 1, 2, 3 in the order of Appendix B
    status: str       # "holds", "does not hold", "not tested"
    text: str         # the README line


def larger_sets(sets) -> list:
    """The sets among ``sets`` that keep every feature of Table I and add more (claim 3)."""
    full = set(FEATURE_SETS["table1"])
    return [s for s in set_order(sets) if s in FEATURE_SETS and set(FEATURE_SETS[s]) > full]


def _summary_cell(summary: pd.DataFrame, task: str, quantity: str, set_name: str | None = None):
    """(mean, sem) of one cell, or None where it has no value."""
    s = summary[(summary["task"] == task) & (summary["quantity"] == quantity)]
    if set_name is not None:
        s = s[s["set"] == set_name]
    if s.empty or not s["mean"].iloc[0] == s["mean"].iloc[0]:
        return None
    sem = float(s["sem"].iloc[0])
    return float(s["mean"].iloc[0]), sem if sem == sem else 0.0


def _above(cell, ref) -> bool:
    return cell is not None and ref is not None and \
        cell[0] - ref[0] > SIGNIFICANCE * math.hypot(cell[1], ref[1])


def _text(cell) -> str:
    return "-" if cell is None else f"{cell[0]:.3f} +- {cell[1]:.3f}"


class _Data:
    """The learned cells by set and the random pursuer's pooled reference, per quantity."""

    def __init__(self, table: pd.DataFrame):
        self.by_set = ablation_summary(table)
        random_rows = table[table["task"] == RANDOM]
        self.pooled = ablation_summary(random_rows, pooled=True) if len(random_rows) else None
        self.sets = set_order(table.loc[table["task"] == LEARNED, SET_COLUMN])

    def learned(self, quantity: str, set_name: str):
        return _summary_cell(self.by_set, LEARNED, quantity, set_name) if set_name in self.sets else None

    def random(self, quantity: str):
        return None if self.pooled is None else _summary_cell(self.pooled, RANDOM, quantity)

    def false_positive(self, label: str):
        """The random pursuer's share of games carrying ``label`` (``pursuit``, ``with_mirroring``,
        ``with_tailgating``): the level a pursuer without strategy reaches by chance.  Of all its
        games, not of its captures: those are mostly short lucky games, too short to hold a
        relation, while its long games bound the chance level from above."""
        return self.random(f"{label}_of_games")


_CLAIMS = {1: "Mirroring and tailgating survive without the memory features F7-F12 (set `no_memory`)",
           2: "They are lost without F4-F5, sin 2 gamma and cos 2 gamma (set `no_strain_harmonics`)",
           3: "Larger feature sets give qualitatively the same strategies"}


def _verdict(claim: int, status: str, why: str) -> Verdict:
    return Verdict(claim, status, f"- ({claim}) {_CLAIMS[claim]}: **{status} here**; {why}")


def _pursuit(d: _Data, set_name: str) -> str:
    return f"`{set_name}` {_text(d.learned('pursuit_of_captures', set_name))}"


def _claim_survives(d: _Data) -> Verdict:
    ref, cell = d.false_positive("pursuit"), d.learned("pursuit_of_captures", "no_memory")
    if ref is None or cell is None:
        return _verdict(1, "not tested", "the table lacks the `no_memory` learner or the random pursuer.")
    why = (f"captures by mirroring or tailgating: {_pursuit(d, 'no_memory')} (`table1` "
           f"{_text(d.learned('pursuit_of_captures', 'table1'))}) against the random pursuer's false-positive "
           f"level {_text(ref)}")
    above = _above(cell, ref)
    return _verdict(1, "holds" if above else "does not hold",
                    f"{why}: {'more' if above else 'not more'} than {SIGNIFICANCE:g} s.e. above it.")


def _claim_lost(d: _Data) -> Verdict:
    ref = d.false_positive("pursuit")
    full, cell = d.learned("pursuit_of_captures", "table1"), d.learned("pursuit_of_captures", "no_strain_harmonics")
    if ref is None or cell is None or full is None:
        return _verdict(2, "not tested", "the table lacks the `table1` or `no_strain_harmonics` learner or the "
                                         "random pursuer.")
    why = (f"captures by mirroring or tailgating: {_pursuit(d, 'no_strain_harmonics')}, `table1` {_text(full)}, "
           f"the random pursuer's false-positive level {_text(ref)}")
    if not _above(full, ref):
        return _verdict(2, "not tested", f"{why}: the full Table I set itself is not {SIGNIFICANCE:g} s.e. above the "
                                         "random pursuer, so there is nothing to lose.")
    above = _above(cell, ref)
    return _verdict(2, "does not hold" if above else "holds",
                    f"{why}: without F4-F5 {'still more' if above else 'not more'} than {SIGNIFICANCE:g} s.e. "
                    "above the random pursuer.")


def _pattern(d: _Data, set_name: str) -> tuple:
    """Which of mirroring, tailgating the set's captures carry above the random pursuer's level."""
    return tuple(_above(d.learned(f"with_{k}_of_captures", set_name), d.false_positive(f"with_{k}"))
                 for k in ("mirroring", "tailgating"))


def _pattern_text(pattern: tuple) -> str:
    names = [k for k, on in zip(("mirroring", "tailgating"), pattern) if on]
    return " and ".join(names) if names else "neither"


def _claim_larger(d: _Data, larger) -> Verdict:
    larger = [s for s in (larger_sets(d.sets) if larger is None else larger) if s in d.sets]
    if not larger:
        return _verdict(3, "not tested", "no feature set larger than Table I in the grid (add one, e.g. "
                                         "`extended`, to the spec's [grid]).")
    if d.learned("pursuit_of_captures", "table1") is None or d.false_positive("pursuit") is None:
        return _verdict(3, "not tested", "the table lacks the `table1` learner or the random pursuer.")
    full = _pattern(d, "table1")
    if not any(full):
        return _verdict(3, "not tested", f"`table1` carries neither strategy {SIGNIFICANCE:g} s.e. above the "
                                         "random pursuer, so there is nothing to compare.")
    parts = [f"`{s}` {_pattern_text(_pattern(d, s))} ({_text(d.learned('pursuit_of_captures', s))})"
             for s in larger]
    same = all(_pattern(d, s) == full for s in larger)
    return _verdict(3, "holds" if same else "does not hold",
                    f"strategies above the random pursuer's level ({SIGNIFICANCE:g} s.e.) in the captures: "
                    f"`table1` {_pattern_text(full)} ({_text(d.learned('pursuit_of_captures', 'table1'))}); "
                    + "; ".join(parts) + ".")


def ablation_verdicts(table: pd.DataFrame, larger=None) -> list[Verdict]:
    """The paper's three claims of Appendix B tested on a results table of the ablation study.

    A learner's share of captures counts as above the random pursuer's false-positive level (its
    share of games carrying the label, pooled over its rows) where the difference exceeds
    :data:`SIGNIFICANCE` combined standard errors.  (1) holds where the ``no_memory``
    learner's captures by mirroring or tailgating are above; (2) where those of
    ``no_strain_harmonics`` are not, while those of ``table1`` are (else it is not tested);
    (3) where every ``larger`` set (default :func:`larger_sets`) carries the same of mirroring,
    tailgating above the random level as ``table1``.
    """
    d = _Data(table)
    return [_claim_survives(d), _claim_lost(d), _claim_larger(d, larger)]


def ablation_tables(table: pd.DataFrame) -> list[str]:
    """README lines: the table of every quantity per feature set, then the three verdicts."""
    d = _Data(table)
    learned = d.by_set[d.by_set["task"] == LEARNED]
    lines = [f"**Learned phase-1 pursuer per feature set, and the random pursuer (pooled over its rows)**; "
             f"{_errors_note(learned)}:", "",
             "| quantity | " + " | ".join(f"`{s}`" for s in d.sets) + " | random pursuer |",
             "|---|" + "---|" * (len(d.sets) + 1)]
    for quantity, label in _ABLATION_ROWS:
        cells = [_text(d.learned(quantity, s)) for s in d.sets] + [_text(d.random(quantity))]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    lines += ["", "The labels test the geometric relation of Eq. (C1) only (`hydrotheory.analysis.strategies`), so "
              "a share is read against the random pursuer's false-positive level: its share of games that carry "
              "a label (its captures are mostly short lucky games, too short to hold one). The paper's claims "
              "(Appendix B), tested on this table:", ""]
    return lines + [v.text for v in ablation_verdicts(table)] + [""]
