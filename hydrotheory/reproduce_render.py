"""Rendering step of :func:`hydrotheory.reproduce.reproduce`: every figure and table.

Each renderer reads finished work from the context (never computes long work
itself), draws with a figure function of :mod:`hydrotheory.figures`, saves
``<stem>.pdf`` and ``<stem>.png`` with :func:`hydrotheory.figures.style.save`
and records the files in the manifest.  A renderer whose data or figure
function is missing is skipped with a message.
"""
from __future__ import annotations

import time

from hydrotheory.io import atomic_write_text
from hydrotheory.reproduce_steps import available

__all__ = ["RENDERERS"]


def _save(ctx, fig, stem, sources, seeds, t0, note=""):
    import matplotlib.pyplot as plt

    from hydrotheory.figures import style

    paths = style.save(fig, ctx.out_dir / stem)
    plt.close(fig)
    ctx.record(paths, sources, seeds, time.perf_counter() - t0, note)


def render_model(ctx):
    """Fig. 1 and Fig. 5 from a real game (pure pursuit N_p = 400 against a random evader)."""
    from hydrotheory.figures.angle_sketch import legible_state
    from hydrotheory.figures.fig1_model import fig1_model, sketch_game
    from hydrotheory.figures.fig5_angles import fig5_angles

    t0 = time.perf_counter()
    k, res = sketch_game(ctx.params, seed=ctx.plan.seed)
    note = f"game: pure-pursuit:400 vs random, seed {ctx.plan.seed}, episode {k}, T = {res.T} decisions"
    seeds = {"game_seed": ctx.plan.seed, "episode": k}
    _save(ctx, fig1_model(ctx.params, res.trajectory, label=f"seed {ctx.plan.seed}, episode {k}"),
          "fig1_model", [], seeds, t0, note)
    t0 = time.perf_counter()
    _save(ctx, fig5_angles(legible_state(res.trajectory)), "fig5_angles", [], seeds, t0, note)


def render_table1(ctx):
    from hydrotheory.tables import table1_latex, table1_markdown

    t0 = time.perf_counter()
    mu = ctx.params.features.mu
    atomic_write_text(ctx.out_dir / "table1.md", table1_markdown(mu))
    atomic_write_text(ctx.out_dir / "table1.tex", table1_latex(mu))
    ctx.record([ctx.out_dir / "table1.md", ctx.out_dir / "table1.tex"], [], {}, time.perf_counter() - t0,
               "generated from hydrotheory.sensing.FEATURE_NAMES and update_features")


def render_audit(ctx):
    if "audit" not in ctx.work:
        return ctx.skip("equation_audit.md", "no audit")
    t0 = time.perf_counter()
    text = (ctx.work["audit"].path / "equation_audit.md").read_text()
    atomic_write_text(ctx.out_dir / "equation_audit.md", text)
    ctx.record([ctx.out_dir / "equation_audit.md"], ["audit"], {}, time.perf_counter() - t0)


def render_fig4(ctx):
    from hydrotheory import reproduce_runs

    if "scan" not in ctx.work:
        return ctx.skip("fig4_pure_pursuit", "no pure-pursuit scan")
    if not available("hydrotheory.figures.fig4_pure_pursuit"):
        return ctx.skip("fig4_pure_pursuit", "hydrotheory.figures.fig4_pure_pursuit (issue 4) not installed")
    t0 = time.perf_counter()
    fig = reproduce_runs.fig4(ctx)
    _save(ctx, fig, "fig4_pure_pursuit", ["scan", "training"], {"seed": ctx.plan.seed}, t0)


def render_fig2a(ctx):
    from hydrotheory import reproduce_runs

    if "training" not in ctx.work:
        return ctx.skip("fig2a_coevolution", "no training runs")
    if not available("hydrotheory.figures.fig2_coevolution"):
        return ctx.skip("fig2a_coevolution", "hydrotheory.figures.fig2_coevolution (issue 5) not installed")
    t0 = time.perf_counter()
    _save(ctx, reproduce_runs.fig2a(ctx), "fig2a_coevolution", ["training", "scan"], {"seed": ctx.plan.seed}, t0)


def render_gallery(ctx):
    from hydrotheory import reproduce_runs
    from hydrotheory.figures.fig2_gallery import fig2_gallery

    if "training" not in ctx.work:
        return ctx.skip("fig2_strategies", "no training runs")
    t0 = time.perf_counter()
    picks, n = reproduce_runs.gallery_picks(ctx)
    empty = sorted(k for k, v in picks.items() if v is None)
    note = f"{n} stored trajectories labelled" + (f"; no episode recognised for panels {','.join(empty)}"
                                                  if empty else "")
    if empty:
        ctx.log(f"[fig2_strategies] {note}")
    _save(ctx, fig2_gallery(picks, unit=ctx.params.game.R0), "fig2_strategies", ["training"],
          {"seed": ctx.plan.seed}, t0, note)


def render_fig3(ctx):
    import json

    import numpy as np

    from hydrotheory.figures.fig3_switching import fig3_switching, tail_to_mirror_switch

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
    _save(ctx, fig, "fig3_switching", ["switching", "training"], {"seed": ctx.plan.seed}, t0, info["label"])


RENDERERS = [("fig1+fig5", render_model), ("table1", render_table1), ("audit.md", render_audit),
             ("fig4", render_fig4), ("fig2a", render_fig2a), ("fig2 gallery", render_gallery),
             ("fig3", render_fig3)]
