"""Rendering step of :func:`hydrotheory.reproduce.pipeline.reproduce`: every figure and table.

Each renderer reads finished work from the context (never computes long work
itself), draws with a figure function of :mod:`hydrotheory.figures`, saves
``<stem>.pdf`` and ``<stem>.png`` with :func:`hydrotheory.figures.style.save`
and records the files in the manifest.  A renderer whose data or figure
function is missing is skipped with a message.
"""
from __future__ import annotations

import time
from pathlib import Path

from hydrotheory.core.io import atomic_write_text
from hydrotheory.reproduce.steps import available
import matplotlib.pyplot as plt
from hydrotheory.figures import style
from hydrotheory.analysis.model_games import model_flow, sketch_game
from hydrotheory.physics.geometry import angle_sketch, trajectory_sketch
from hydrotheory.figures.fig1_model import fig1_model
from hydrotheory.figures.fig5_angles import fig5_angles
from hydrotheory.analysis.tables import table1_latex, table1_markdown
from hydrotheory.reproduce import runs as reproduce_runs
from hydrotheory.figures.fig2_gallery import fig2_gallery
import json
import numpy as np
from hydrotheory.figures.fig3_switching import fig3_switching
from hydrotheory.analysis.switching import tail_to_mirror_switch
from hydrotheory.analysis.designed_games import GALLERY_LAYOUT
from hydrotheory.figures.reduced_model import fig_first_passage, fig_reduced_model
from hydrotheory.reproduce.steps import unflatten
import pandas as pd
from hydrotheory.sweep.spec import load_spec
from hydrotheory.figures.exploitability import exploitability_figure
from hydrotheory.learning.runs import phase_summary
from hydrotheory.analysis.baseline import best_persistency
from hydrotheory.analysis.census import census_text, training_census, training_census_text
from hydrotheory.analysis.tournament import crossplay_matrix
from hydrotheory.figures.census import census_bars, crossplay_heatmap, training_census_bars
from hydrotheory.reproduce.movies import paper_movies
from hydrotheory.reproduce.studies import (arena_game_label, figure_groups, full_size_command, load_arena_game,
                                           spec_title, study_figure, study_kind, task_seconds)
from hydrotheory.core.markdown import markdown_escape
from hydrotheory.reproduce.study_tables import spec_size, study_tables
from hydrotheory.figures.schemes import schemes_figure
from hydrotheory.figures.bands import CONFIDENCE, RESAMPLES
from hydrotheory.figures.fig2_coevolution import fig2a_bands
from hydrotheory.learning.comparison import GOAL, summary_lines
from hydrotheory.reproduce.schemes import PROG as SCHEMES_PROG

__all__ = ["RENDERERS"]


def _save(ctx, fig, stem, sources, seeds, t0, note="", size=""):
    """Save and record ``fig``; ``size``: the size it was computed at, written on the figure."""
    if size:
        style.state_size(fig, size)
    paths = style.save(fig, ctx.out_dir / stem)
    plt.close(fig)
    ctx.record(paths, sources, seeds, time.perf_counter() - t0, note)


def render_model(ctx):
    """Fig. 1 and Fig. 5 from a real game (pure pursuit N_p = 400 against a random evader)."""

    t0 = time.perf_counter()
    k, res = sketch_game(ctx.params, seed=ctx.plan.seed)
    note = f"game: pure-pursuit:400 vs random, seed {ctx.plan.seed}, episode {k}, T = {res.T} decisions"
    seeds = {"game_seed": ctx.plan.seed, "episode": k}
    sketch = trajectory_sketch(res.trajectory)
    _save(ctx, fig1_model(ctx.params, res.trajectory, model_flow(ctx.params), sketch,
                          label=f"seed {ctx.plan.seed}, episode {k}"), "fig1_model", [], seeds, t0, note)
    t0 = time.perf_counter()
    _save(ctx, fig5_angles(angle_sketch(sketch["state"])), "fig5_angles", [], seeds, t0, note)


def render_table1(ctx):

    t0 = time.perf_counter()
    mu = ctx.params.features.mu
    atomic_write_text(ctx.out_dir / "table1.md", table1_markdown(mu))
    atomic_write_text(ctx.out_dir / "table1.tex", table1_latex(mu))
    ctx.record([ctx.out_dir / "table1.md", ctx.out_dir / "table1.tex"], [], {}, time.perf_counter() - t0,
               "generated from hydrotheory.physics.sensing.FEATURE_NAMES and update_features")


def render_audit(ctx):
    if "audit" not in ctx.work:
        return ctx.skip("equation_audit.md", "no audit")
    t0 = time.perf_counter()
    text = (ctx.work["audit"].path / "equation_audit.md").read_text()
    atomic_write_text(ctx.out_dir / "equation_audit.md", text)
    ctx.record([ctx.out_dir / "equation_audit.md"], ["audit"], {}, time.perf_counter() - t0)


def render_fig4(ctx):

    if "scan" not in ctx.work:
        return ctx.skip("fig4_pure_pursuit", "no pure-pursuit scan")
    if not available("hydrotheory.figures.fig4_pure_pursuit"):
        return ctx.skip("fig4_pure_pursuit", "hydrotheory.figures.fig4_pure_pursuit not installed")
    t0 = time.perf_counter()
    fig = reproduce_runs.fig4(ctx)
    p = ctx.plan
    small = len(p.scan_np) < 10 or p.scan_episodes < 2000
    _save(ctx, fig, "fig4_pure_pursuit", ["scan", "training"], {"seed": p.seed}, t0,
          size=f"size: {len(p.scan_np)} N_p x {p.scan_episodes} games (paper: 10 x 2000)" if small else "")


def render_fig2a(ctx):

    if "training" not in ctx.work:
        return ctx.skip("fig2a_coevolution", "no training runs")
    if not available("hydrotheory.figures.fig2_coevolution"):
        return ctx.skip("fig2a_coevolution", "hydrotheory.figures.fig2_coevolution not installed")
    t0 = time.perf_counter()
    _save(ctx, reproduce_runs.fig2a(ctx), "fig2a_coevolution", ["training", "scan"], {"seed": ctx.plan.seed}, t0,
          size=_training_size(ctx))
    t0 = time.perf_counter()
    p = ctx.plan
    baseline = float(best_persistency(reproduce_runs.scan_table(ctx))["mean_T_over_Tmax"]) if "scan" in ctx.work \
        else None
    fig = fig2a_bands(reproduce_runs.episodes_table(ctx), episodes_per_phase=p.episodes_per_phase,
                      baseline=baseline, window=_fig2a_window(p))
    _save(ctx, fig, "fig2a_bands", ["training", "scan"], {"seed": p.seed, "bootstrap_seed": 0}, t0,
          f"mean of {p.runs} runs with the {CONFIDENCE:.0%} percentile-bootstrap band across runs "
          f"({RESAMPLES} resamples)", size=_training_size(ctx))


def _fig2a_window(plan) -> int:
    """The running-mean window of Fig. 2a (that of :func:`hydrotheory.reproduce.runs.fig2a`)."""
    return max(1, min(100, plan.episodes_per_phase // 5))


def _training_size(ctx) -> str:
    """The training's size on its figures where it is smaller than the paper's (3 x 6 x 5000)."""
    p = ctx.plan
    small = (p.runs, p.phases, p.episodes_per_phase) < (3, 6, 5000) or p.episodes_per_phase < 5000
    return f"size: {p.runs} runs x {p.phases} phases x {p.episodes_per_phase} episodes (paper: 3 x 6 x 5000)" \
        if small else ""


def render_gallery(ctx):

    if "training" not in ctx.work:
        return ctx.skip("fig2_strategies", "no training runs")
    t0 = time.perf_counter()
    picks, n = reproduce_runs.gallery_picks(ctx)
    empty = sorted(k for k, v in picks.items() if v is None)
    sources = "; ".join(f"({k}) {v[0].caption()}" for k, v in sorted(picks.items()) if v is not None)
    note = (f"{n} stored trajectories labelled" + (f"; no episode recognised for panels {','.join(empty)}"
                                                   if empty else "") + f". Panel sources: {sources}")
    if empty:
        ctx.log(f"[fig2_strategies] {note}")
    sources_used = ["training"] + (["tournament"] if "tournament" in ctx.work else [])
    _save(ctx, fig2_gallery(picks, GALLERY_LAYOUT), "fig2_strategies", sources_used,
          {"seed": ctx.plan.seed}, t0, note, size=_training_size(ctx))


def render_fig3(ctx):



    if "switching" not in ctx.work:
        return ctx.skip("fig3_switching", "no switching episode")
    t0 = time.perf_counter()
    path = ctx.work["switching"].path
    info = json.loads((path / "episode.json").read_text())
    if not info.get("found"):
        return ctx.skip("fig3_switching", info.get("reason", "no tailgating -> mirroring switch found"))
    with np.load(path / "trajectory.npz", allow_pickle=False) as data:
        traj = data["trajectory"]
    fig = fig3_switching(traj, ctx.params, tail_to_mirror_switch(traj, ctx.params), label=info["label"])
    _save(ctx, fig, "fig3_switching", ["switching", "training"], {"seed": ctx.plan.seed}, t0, info["label"],
          size=_training_size(ctx))


def render_reduced(ctx):
    """Reduced model vs full simulator, and first-passage survival (Eqs. 6-7, App. C)."""


    if "reduced" not in ctx.work:
        return ctx.skip("reduced_model", "no reduced-model data")
    path = ctx.work["reduced"].path
    for stem, fname, draw in (("reduced_model", "reduced.npz", fig_reduced_model),
                              ("first_passage", "first_passage.npz", fig_first_passage)):
        t0 = time.perf_counter()
        with np.load(path / fname, allow_pickle=False) as z:
            data = unflatten(z)
        _save(ctx, draw(data), stem, ["reduced"], {"seed": ctx.plan.seed}, t0,
              f"{ctx.plan.first_passage} games per survival curve" if stem == "first_passage" else "")


def render_supplementary(ctx):
    """One figure per supplementary study, from the sweep's results table (a collective and a
    group-escape study share one; the arena's panel (c) is the cached learned game)."""
    if "supplementary" not in ctx.work:
        return ctx.skip("supplementary", "no supplementary studies")
    specs = [load_spec(s) for s in ctx.plan.studies]
    for stem, names in figure_groups([s.name for s in specs]):
        t0 = time.perf_counter()
        tables = {name: _study_table(ctx, name) for name in names}
        arena = names[0].removesuffix("_small") == "arena"
        if arena and "arena_game" not in ctx.work:
            ctx.skip(stem, "no learned arena game")
            continue
        game = load_arena_game(ctx.work["arena_game"].path) if arena else None
        try:
            fig = study_figure(tables, game)
        except ValueError as exc:  # a study the figure modules do not know how to draw
            ctx.skip(stem, str(exc))
            continue
        seeds = {s.name: {"root_seed": s.root_seed, "replicates": s.replicates} for s in specs if s.name in names}
        note = (f"{' and '.join(f'study {n} ({len(t)} tasks)' for n, t in tables.items())}, parameters from "
                "the spec's [base], not --set" + (f"; panel (c): {arena_game_label(game['info'])}" if game else ""))
        size = "size: " + "; ".join(f"{s.name}: {spec_size(s)}" for s in specs if s.name in names)
        _save(ctx, fig, stem, ["supplementary"] + (["arena_game"] if game else []), seeds, t0, note, size=size)


def _study_table(ctx, name):
    return pd.read_parquet(ctx.work["supplementary"].path / name / "results.parquet")


def render_exploit(ctx):

    if "exploit" not in ctx.work:
        return ctx.skip("exploitability", "no exploitability table")
    if not available("hydrotheory.figures.exploitability"):
        return ctx.skip("exploitability", "hydrotheory.figures.exploitability not installed")

    t0 = time.perf_counter()
    table = pd.read_csv(ctx.work["exploit"].path / "exploitability.csv")
    note = (f"run0; best responses trained {ctx.plan.exploit_episodes} games, "
            f"evaluated on {ctx.plan.exploit_eval}")
    _save(ctx, exploitability_figure(table, title="run0"), "exploitability", ["exploit", "training"],
          {"seed": ctx.plan.seed}, t0, note, size=f"size: {note}")


def _tournament_tables(ctx):
    """(crossplay frame, metagame dict, census frame) of the cached tournament."""
    path = ctx.work["tournament"].path
    return (pd.read_csv(path / "crossplay.csv"), json.loads((path / "metagame.json").read_text()),
            pd.read_csv(path / "census.csv"))


def render_tournament(ctx):
    """The census bars and the cross-play heat map with the meta-Nash mixtures (beyond the paper)."""
    if "tournament" not in ctx.work:
        return ctx.skip("census", "no tournament")
    t0 = time.perf_counter()
    frame, meta, census = _tournament_tables(ctx)
    p = ctx.plan
    note = (f"{p.tournament_episodes} games per pair; best responses of {p.tournament_br_episodes} games to "
            + ", ".join(f"{name} ({role})" for role, name in p.tournament_targets))
    seeds = {"seed": p.seed}
    size = f"size: {p.tournament_episodes} games per pair, best responses of {p.tournament_br_episodes} games"
    if len(census):
        _save(ctx, census_bars(census), "census", ["tournament", "training"], seeds, t0,
              note + "; each learner's games against its training opponent", size=size)
    t0 = time.perf_counter()
    _save(ctx, crossplay_heatmap(crossplay_matrix(frame), meta["pursuer_mixture"], meta["evader_mixture"],
                                 meta["value"]), "crossplay", ["tournament", "training"], seeds, t0, note, size=size)


def _training_census(ctx):
    """Census of every labelled training game, per run and phase (empty without labels)."""
    return training_census(reproduce_runs.episodes_table(ctx))


def render_training_census(ctx):
    """Census bars of every training game, per run and phase (beyond the paper's single examples)."""
    if "training" not in ctx.work:
        return ctx.skip("census_training", "no training runs")
    t0 = time.perf_counter()
    table = _training_census(ctx)
    if not len(table):
        return ctx.skip("census_training", "the training logs carry no labels")
    _save(ctx, training_census_bars(table), "census_training", ["training"], {"seed": ctx.plan.seed}, t0,
          f"all {ctx.plan.episodes_per_phase} games of each phase, labelled as they were played",
          size=_training_size(ctx))


def _training_census_section(ctx) -> list[str]:
    """The census of every training game as a table: per run and phase, the learner's categories."""
    if "training" not in ctx.work:
        return []
    table = _training_census(ctx)
    if not len(table):
        return []
    lines = ["", "## Census of every training game", "",
             "Every game of the training runs is labelled as it is played (`episodes.parquet`); per run and "
             "phase, the share of the phase learner's games in each category of its role, the share it won in "
             "brackets (pursuer phases: mirroring, tailgating, switch, other; evader phases: defense, linear "
             "escape, twirling, other).", "",
             "| run | phase | learner | games | categories |", "|---|---|---|---|---|"]
    for (run, phase), rows in table.groupby(["run", "phase"], sort=True):
        cells = ", ".join(f"{r.category} {r.share:.3f} ({r.won_share:.3f})" for r in rows.itertuples())
        lines.append(f"| run{run} | {phase} | {rows['role'].iloc[0]} | {rows['episodes'].iloc[0]} | {cells} |")
    ctx.log(training_census_text(table))
    return lines


def _schemes_tables(ctx):
    """(gap table, cross-play, census) of the cached comparison of the training schemes."""
    path = ctx.work["schemes"].path
    return tuple(pd.read_csv(path / f) for f in ("schemes.csv", "crossplay.csv", "census.csv"))


def render_schemes(ctx):
    """Duality gap of each training scheme against training games, and the final cross-play."""
    if "schemes" not in ctx.work:
        return ctx.skip("schemes", "no comparison of the training schemes")
    t0 = time.perf_counter()
    table, crossplay, _ = _schemes_tables(ctx)
    _save(ctx, schemes_figure(table, crossplay, GOAL), "schemes", ["schemes"], {"gap_seed": ctx.plan.schemes.gap_seed},
          t0, f"sizes: {ctx.plan.schemes.text()}", size=f"size: {ctx.plan.schemes.text()}")


#: The committed larger comparisons (each README states its command and sizes).
SCHEMES_STUDIES = {size: (f"studies/{folder}", f"{SCHEMES_PROG} --out paper_figures/studies/"
                          f"{folder} --size {size}" + (" --workers 2" if size == "paper" else ""))
                   for size, folder in (("large", "schemes"), ("paper", "schemes-paper"))}


def _study_line(ctx, size: str) -> str:
    folder, command = SCHEMES_STUDIES[size]
    kept = ctx.final_dir is not None and (ctx.final_dir / folder / "README.md").is_file()
    return (f"The {size} size is one command, `{command}`" + (f"; its committed results: `{folder}/README.md`."
                                                             if kept else f" (no outputs of it in `{folder}/`)."))


def _schemes_section(ctx) -> list[str]:
    """The comparison at the plan's size, with the commands of the larger ones."""
    if "schemes" not in ctx.work:
        return []
    return ["", "## Learning toward the equilibrium: alternating, PSRO and MMD by their duality gap", "",
            f"Equal training budgets, at a stated small size ({ctx.plan.schemes.text()}); figure "
            "[schemes.png](schemes.png).  " + "  ".join(_study_line(ctx, size) for size in SCHEMES_STUDIES), "",
            *overruled_goals(summary_lines(*_schemes_tables(ctx)), _committed_goals(ctx))]


def _committed_goals(ctx) -> list[tuple[str, int, dict]]:
    """``(folder, training games per run, goal_reached)`` of each committed comparison larger than the plan's."""
    found = []
    for folder, _ in SCHEMES_STUDIES.values():
        path = None if ctx.final_dir is None else ctx.final_dir / folder / "summary.json"
        if path is not None and path.is_file():
            summary = json.loads(path.read_text())
            if summary["sizes"]["budget"] > ctx.plan.schemes.budget:
                found.append((folder, summary["sizes"]["budget"], summary["goal_reached"]))
    return found


def overruled_goals(lines: list[str], committed) -> list[str]:
    """``lines`` of the comparison's summary, where a scheme's goal reads **reached** but a larger committed
    study (``(folder, budget, goal_reached)``) finds it not reached, marked as reached at this size only
    and naming that study: a smaller run never reports a goal that the larger one denies."""
    out = []
    for line in lines:
        scheme = line[2:].split(":", 1)[0] if line.startswith("- ") else None
        denied = [(folder, budget) for folder, budget, reached in committed if reached.get(scheme) is False]
        if "**reached**" in line and denied:
            line = line.replace("**reached**", "**reached at this small size only**") + "".join(
                f"; the committed study `{folder}/README.md` ({budget} training games per run): **not reached**"
                for folder, budget in denied)
        out.append(line)
    return out


def render_movies(ctx):
    """Supplementary movies 1-3 from the gallery's episodes (GIF where ffmpeg is missing)."""
    if "training" not in ctx.work:
        return ctx.skip("movies", "no training runs")
    t0 = time.perf_counter()
    picks, _ = reproduce_runs.gallery_picks(ctx)
    movies_dir = ctx.out_dir / "movies"
    movies_dir.mkdir(exist_ok=True)
    done = paper_movies(movies_dir, picks, ctx.params)
    if not any(done.values()):
        movies_dir.rmdir()                     # no gallery episode for any movie: no empty folder
    for stem, info in done.items():
        if info is None:
            ctx.skip(stem, "no gallery episode shows its strategy")
            continue
        ctx.record([info["path"], info["still"]], ["training"], {"seed": ctx.plan.seed},
                   time.perf_counter() - t0, f"{info['shows']}: {info['episode']}, {info['frames']} frames, "
                                             f"{info['bytes'] / 1e6:.2f} MB {info['format']}")
        ctx.__dict__.setdefault("_movies", {})[stem] = info


# -- paper_figures/README.md: results next to the paper's numbers ----------------------------
#: (stem, title, what the paper shows) in the order of the paper.
GALLERY = (
    ("fig1_model", "Fig. 1 - the model", "dipole flow with the strain cue, a real game with R0 and Rc, angles"),
    ("fig2a_coevolution", "Fig. 2(a) - co-evolution", "<T>/Tmax over alternating phases, 3 runs; "
                                                       "phase 1 reaches ~0.19, below pure pursuit's ~0.4"),
    ("fig2a_bands", "Fig. 2(a) with confidence bands (beyond the paper)",
     f"the mean over the runs of Fig. 2(a)'s running average, with its {CONFIDENCE:.0%} bootstrap confidence band "
     "across runs"),
    ("fig2_strategies", "Fig. 2(b)-(m) - strategy gallery", "mirroring, tailgating, defenses, escapes, twirling"),
    ("fig3_switching", "Fig. 3 - tailgating to mirroring", "Phi_e + Phi_p jumps from ~pi to ~0 "
                                                          "(paper: at t/Tmax ~ 0.15)"),
    ("fig4_pure_pursuit", "Fig. 4 - randomized pure pursuit", "minimum <T>/Tmax ~ 0.4 near N_p ~ 400; "
                                                              "learned pursuer ~0.19 (red dashed)"),
    ("fig5_angles", "Fig. 5 - angles", "fixed-frame angles and relative headings"),
    ("reduced_model", "Reduced model (Eqs. 6-7)", "mirroring/tailgating ODEs against the full simulator"),
    ("first_passage", "First passage of mirroring", "survival against the random evader"),
    ("exploitability", "Exploitability", "value gap of each phase's policies against a fresh best response"),
    ("census", "Strategy census (beyond the paper)", "share of each learner's games by strategy, won part solid"),
    ("census_training", "Census of every training game (beyond the paper)",
     "per run and phase, the share of the learner's games by strategy, won part solid"),
    ("crossplay", "Cross-play and meta-game (beyond the paper)", "every pursuer against every evader, "
                                                                  "with the Nash mixtures of the meta-game"),
    ("schemes", "Learning toward the equilibrium (beyond the paper)",
     "(a) duality gap G of alternating phases, PSRO and MMD against training games on equal budgets, band over "
     "seeds; (b) every scheme's final pursuer against every scheme's final evader"),
    ("supplementary_noise_small", "Supplementary - rotational noise", "pursuers against rotational diffusion"),
    ("supplementary_speed_ratio_small", "Supplementary - speed ratio", "pursuers against v_p / v_e"),
    ("supplementary_dipole_small", "Supplementary - dipole strength", "pursuers against D (pushers, pullers)"),
    ("supplementary_collective_small", "Beyond the paper - pack hunting and group escape",
     "<T>/Tmax against the number of pursuers (one evader) and of evaders (one pursuer), with the paper's "
     "dipoles (solid) and with D = 0 for all (dashed)"),
    ("supplementary_arena_small", "Beyond the paper - the circular arena",
     "(a) <T>/Tmax against the arena radius, the unbounded plane and the plane wall; (b) a pusher's flow "
     "inside the arena with the strain cue; (c) a learned pursuer's game in the arena"),
    ("supplementary_ablation_small", "Appendix B - feature ablation",
     "(a) <T>/Tmax of a phase-1 pursuer per feature set (Table I, without memory F7-F12, without the strain "
     "harmonics F4-F5); (b) the share of its captures by mirroring, tailgating or a switch, against the random "
     "pursuer's false-positive level (dashed); the verdicts on the paper's claims are in the studies section"),
)


def _fmt(mean, sem):
    return f"{mean:.3f} +- {sem:.3f}" if sem == sem else f"{mean:.3f}"


def _numbers(ctx) -> list[str]:
    """Rows 'quantity | paper | here' computed from the cached data."""


    rows = []
    if "scan" in ctx.work:

        best = best_persistency(reproduce_runs.scan_table(ctx))
        rows.append(f"| randomized pure pursuit, best <T>/Tmax (Fig. 4) | ~0.4 at N_p ~ 400 | "
                    f"{_fmt(best['mean_T_over_Tmax'], best['sem'])} at N_p = {int(best['N_p'])} "
                    f"({int(best['episodes'])} games per N_p) |")
    if "training" in ctx.work:
        M = ctx.plan.episodes_per_phase
        learned = reproduce_runs.learned_phase1(reproduce_runs.episodes_table(ctx), M)
        if learned is not None:
            rows.append(f"| phase-1 learned pursuer <T>/Tmax (Figs. 2a, 4) | ~0.19 | {_fmt(*learned)} "
                        f"(last {min(reproduce_runs.LAST, M)} of {M} episodes, {ctx.plan.runs} runs pooled) |")
    if "switching" in ctx.work:
        info = json.loads((ctx.work["switching"].path / "episode.json").read_text())
        if info.get("found"):
            rows.append(f"| Fig. 3 switch tailgating -> mirroring | t/Tmax ~ 0.15 | "
                        f"t/Tmax = {info['switch_t_over_Tmax']:.3f} ({info['label']}) |")
    if "audit" in ctx.work:
        records = json.loads((ctx.work["audit"].path / "audit.json").read_text())
        counts = {k: sum(r["status"] == k for r in records) for k in ("holds", "erratum", "convention")}
        rows.append(f"| equations checked symbolically | - | {len(records)}: {counts['holds']} hold, "
                    f"{counts['erratum']} errata, {counts['convention']} conventions "
                    f"([equation_audit.md](equation_audit.md)) |")
    return rows


def _phase_table(ctx) -> list[str]:

    if "training" not in ctx.work:
        return []
    last = min(reproduce_runs.LAST, ctx.plan.episodes_per_phase)
    summary = phase_summary(reproduce_runs.episodes_table(ctx), last=last)
    runs = sorted(summary["run"].unique())
    lines = ["", f"<T>/Tmax over the last {last} episodes of each phase (Fig. 2a):", "",
             "| phase | learner | " + " | ".join(f"run{r}" for r in runs) + " |",
             "|---|---|" + "---|" * len(runs)]
    for phase, g in summary.groupby("phase"):
        cells = [_fmt(*g[g["run"] == r][["mean_T_over_Tmax", "sem"]].iloc[0]) if (g["run"] == r).any() else "-"
                 for r in runs]
        lines.append(f"| {phase} | {g['learner'].iloc[0]} | " + " | ".join(cells) + " |")
    return lines


def _mixture_cells(mixture: dict) -> str:
    return ", ".join(f"{name} {w:.2f}" for name, w in sorted(mixture.items(), key=lambda kv: -kv[1]) if w > 0.005)


def _tournament_section(ctx) -> list[str]:
    """Meta-game value with both Nash mixtures, and the census table."""
    if "tournament" not in ctx.work:
        return []
    frame, meta, census = _tournament_tables(ctx)
    lines = ["", "## Who beats whom: cross-play tournament and meta-game", "",
             f"{frame['pursuer'].nunique()} pursuers x {frame['evader'].nunique()} evaders, "
             f"{ctx.plan.tournament_episodes} games per pair (a stated small size; the full-size tournament is "
             "`hydrotheory tournament --run-dirs data/training-*/ --episodes 200 --best-response ...`).", "",
             f"- meta-game value <T>/Tmax = **{meta['value']:.3f}** (pursuer minimises)",
             f"- pursuer Nash mixture: {_mixture_cells(meta['pursuer_mixture'])}",
             f"- evader Nash mixture: {_mixture_cells(meta['evader_mixture'])}", ""]
    if len(census):
        cats = list(dict.fromkeys(census["category"]))
        lines += ["Census: share of each learner's games (against its training opponent) by strategy; "
                  "the share it won in brackets.", "",
                  "| learner | role | opponent | " + " | ".join(cats) + " |", "|---|---|---|" + "---|" * len(cats)]
        for member, rows in census.groupby("member", sort=False):
            by = rows.set_index("category")
            cells = [f"{by.loc[c, 'share']:.2f} ({by.loc[c, 'won_share']:.2f})" if c in by.index else "-"
                     for c in cats]
            lines.append(f"| {member} | {rows['role'].iloc[0]} | {rows['opponent'].iloc[0]} | "
                         + " | ".join(cells) + " |")
        ctx.log(census_text(census))
    return lines


def _movies_section(ctx) -> list[str]:
    movies = ctx.__dict__.get("_movies", {})
    if not movies:
        return []
    lines = ["## Supplementary movies", ""]
    for stem, info in movies.items():
        rel = f"movies/{Path(info['path']).name}"
        lines += [f"### {stem.replace('_', ' ')}", "", f"[![{stem}](movies/{Path(info['still']).name})]({rel})", "",
                  f"{info['shows']}; {info['episode']}; {info['frames']} frames, {info['bytes'] / 1e6:.2f} MB "
                  f"{info['format']}.", ""]
    return lines


def _studies_section(ctx) -> list[str]:
    """Per study of the plan: its size, summed task time, tables and the full-size command."""
    if "supplementary" not in ctx.work or not ctx.plan.studies:
        return []
    lines = ["", "## Studies beyond the paper", "",
             "Sweeps of `hydrotheory/studies/` at the size `make figures` affords; each one's full size is one "
             "command, whose outputs are committed under `studies/<name>/`. Errors: standard error over the "
             "seeds, or over the games of a cell's one seed (then the spread between trainings is not in it).", ""]
    for s in (load_spec(name) for name in ctx.plan.studies):
        folder = ctx.work["supplementary"].path / s.name
        lines += [f"### {s.name}", "", spec_title(s), "",
                  f"Size: {spec_size(s)}. Summed task time {task_seconds(folder):.0f} s "
                  f"(one single-threaded worker per task).", ""]
        try:
            kind = study_kind(s.name)
        except ValueError:
            continue
        lines += study_tables(kind, _study_table(ctx, s.name))
        kept = ctx.final_dir is not None and (ctx.final_dir / "studies" / kind / "README.md").is_file()
        lines += [f"Full size: `{full_size_command(kind)}`"
                  + (f"; its committed results: `studies/{kind}/README.md`." if kept else
                     f" (no outputs of it in `studies/{kind}/`)."), ""]
    return lines


def readme_text(ctx) -> str:
    """The README of the output folder, from the cached data and the manifest entries so far
    (Markdown-escaped: ``<T>`` shows as written)."""
    p = ctx.plan
    lines = ["# Paper figures", "",
             "Generated by `" + ctx.command + "` (do not edit: rerun it). Reproduces Borra, Biferale, Cencini, "
             "Celani, *Phys. Rev. Fluids* **7**, 023103 (2022).", "",
             f"Parameter hash `{ctx.params.digest()}`; seed {p.seed}; scan {len(p.scan_np)} N_p x {p.scan_episodes} "
             f"games; training {p.runs} runs x {p.phases} phases x {p.episodes_per_phase} episodes. "
             "Every file's command, seeds, data and wall time: [MANIFEST.json](MANIFEST.json).", "",
             "## The paper's numbers and ours", "", "| quantity | paper | here |", "|---|---|---|",
             *_numbers(ctx), *_phase_table(ctx), *_tournament_section(ctx), *_training_census_section(ctx),
             *_schemes_section(ctx),
             *_studies_section(ctx), "",
             "## Figures", ""]
    stems = [g[0] for g in GALLERY]
    extra = sorted({Path(f).stem for f in ctx.files if f.endswith(".png")} - set(stems))
    for stem, title, what in GALLERY + tuple((s, s.replace("_", " "), "") for s in extra):
        entry = ctx.files.get(f"{stem}.png")
        if entry is None:
            reason = ctx.skipped.get(stem)
            if reason:
                lines += [f"### {title}", "", f"*Not drawn: {reason}*", ""]
            continue
        lines += [f"### {title}", "", f"![{title}]({stem}.png)", ""]
        if what:
            lines.append(f"{'Paper' if title.startswith(('Fig.', 'Table')) else 'Shows'}: {what}.")
        if entry.get("note"):
            lines.append(f"Here: {entry['note']}.")
        lines += ["", f"[PDF]({stem}.pdf)", ""]
    lines += _movies_section(ctx)
    lines += ["## Tables", "", "Table I (features): [table1.md](table1.md), [table1.tex](table1.tex).", ""]
    if ctx.skipped:
        lines += ["## Skipped", ""] + [f"- {k}: {v}" for k, v in sorted(ctx.skipped.items())] + [""]
    return markdown_escape("\n".join(lines))


def write_readme(ctx):
    path = ctx.out_dir / "README.md"
    atomic_write_text(path, readme_text(ctx))
    return path


def render_readme(ctx):
    t0 = time.perf_counter()
    path = write_readme(ctx)
    ctx.record([path], [k for k in ("scan", "training", "audit") if k in ctx.work], {"seed": ctx.plan.seed},
               time.perf_counter() - t0, "generated from the data and MANIFEST entries")


#: The data steps each renderer reads (:data:`hydrotheory.reproduce.steps.STEPS`): the pipeline draws it as
#: soon as they are done, while the training runs may still go on beside; a renderer not listed here
#: (the README, which lists every file) is drawn after the last step.
READS = {"fig1+fig5": (), "table1": (), "audit.md": ("audit",), "fig4": ("scan", "training"),
         "fig2a": ("training", "scan"), "fig2 gallery": ("training", "tournament"), "fig3": ("switching", "training"),
         "reduced model": ("reduced",), "supplementary": ("supplementary", "arena_game"),
         "exploitability": ("exploit",), "census": ("tournament", "training"), "training census": ("training",),
         "schemes": ("schemes",), "movies": ("training", "tournament")}

RENDERERS = [("fig1+fig5", render_model), ("table1", render_table1), ("audit.md", render_audit),
             ("fig4", render_fig4), ("fig2a", render_fig2a), ("fig2 gallery", render_gallery),
             ("fig3", render_fig3), ("reduced model", render_reduced), ("supplementary", render_supplementary),
             ("exploitability", render_exploit), ("census", render_tournament),
             ("training census", render_training_census), ("schemes", render_schemes),
             ("movies", render_movies),
             ("README", render_readme)]
