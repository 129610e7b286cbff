"""The no-slip circular arena: pursuit against the arena radius, the dipole's confined flow, a game.

Entry point: :func:`arena_figure` ``(table, params, flow, trajectory) -> Figure`` with the results table
of the ``arena`` sweep (``hydrotheory/studies/arena.toml``; ``arena_small`` for ``make figures``),
the parameters of the drawn game (``arena.radius`` set), the flow of panel (b)
(:func:`hydrotheory.analysis.model_games.arena_flow`) and that game's trajectory
(:func:`hydrotheory.analysis.model_games.arena_game`).  Drawing only: the flow and the game come as data.

(a) <T>/Tmax of random, pure-pursuit (N_p = 400) and learned phase-1 pursuers against the random
evader, against the arena radius (1.5-5 R0), with the unbounded plane (the paper's game) and the
no-slip plane wall as points at the right; mean over seeds, bars: the standard error of
:func:`hydrotheory.figures.collective.cell_summary` (over seeds; over games with one seed).
(b) The flow of a pusher inside the arena (Eq. A5 plus its images, :mod:`hydrotheory.symbolic.arena`):
streamlines over the vorticity, and the strain axes (the cue of Eqs. 4-5) at an observer, as in
Fig. 1(a); the rim is no-slip.  (c) One game in the arena (a given pursuer, pure pursuit by
default, against the random evader, :func:`hydrotheory.analysis.model_games.arena_game`), with the boundary circle and the
hard-wall circle Rc/2 inside it.
Pushers are drawn to the rim by their own images (at distance h, with speed D/2h for a large
arena, as at the plane wall) and often end pressed against it.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
from matplotlib.colors import SymLogNorm
from matplotlib.patches import Circle

from hydrotheory.figures import style
from hydrotheory.figures.collective import SERIES, cell_summary
from hydrotheory.figures.tracks import draw_game

__all__ = ["arena_summary", "arena_figure"]

#: Where the geometries without an arena stand on the radius axis of panel (a), and their labels.
_NO_ARENA = {"unbounded": "plane\n(no wall)", "plane wall": "plane\nwall"}


def _geometry(table: pd.DataFrame) -> pd.Series:
    """Each row's geometry: the arena radius as text, "unbounded", or "plane wall"."""
    radius = table["arena.radius"] if "arena.radius" in table else pd.Series(0.0, index=table.index)
    radius = radius.fillna(0.0).astype(float)
    wall = table["game.wall"] if "game.wall" in table else pd.Series("none", index=table.index)
    return pd.Series(np.where(radius > 0, radius.map(lambda r: f"{r:g}"),
                              np.where(wall == "plane", "plane wall", "unbounded")), index=table.index)


def arena_summary(table: pd.DataFrame, column: str = "T_over_Tmax") -> pd.DataFrame:
    """Per task and geometry: :func:`hydrotheory.figures.collective.cell_summary` of ``column``.

    ``radius`` is the arena radius (NaN without an arena), ``geometry`` its text or
    "unbounded" / "plane wall"."""
    if "task" not in table or len(table) == 0:
        raise ValueError(f"table needs rows with columns ['replicate', 'task', {column!r}]")
    frame = pd.DataFrame({"task": table["task"], "geometry": _geometry(table)})
    out = cell_summary(frame, ["task", "geometry"], table, column)
    out["radius"] = pd.to_numeric(out["geometry"], errors="coerce")
    return out.sort_values(["task", "radius"], na_position="last").reset_index(drop=True)


def _panel_radius(ax, summary):
    ticks = sorted(summary["radius"].dropna().unique())
    right = (max(ticks) if ticks else 1.0) + 1.2
    extra = {name: right + i for i, name in enumerate(_NO_ARENA)}
    for task, legend, color, marker in SERIES:
        s = summary[summary["task"] == task]
        if len(s) == 0:
            continue
        inside = s[s["radius"].notna()]
        ax.errorbar(inside["radius"], inside["mean"], yerr=inside["sem"].fillna(0.0), fmt=f"-{marker}", ms=3.5,
                    mfc="white", color=color, capsize=2, label=legend)
        for name, x in extra.items():
            row = s[s["geometry"] == name]
            if len(row):
                ax.errorbar([x], row["mean"], yerr=row["sem"].fillna(0.0), fmt=marker, ms=3.5, color=color, capsize=2)
    ax.set_xticks(ticks + list(extra.values()))
    ax.set_xticklabels([f"{t:g}" for t in ticks] + list(_NO_ARENA.values()), fontsize=6)
    ax.set_xlabel(r"arena radius $R_a / R_0$")
    ax.set_ylabel(r"$\langle T\rangle / T_{max}$")
    ax.set_ylim(0.0, 1.05)
    ax.legend(frameon=False, fontsize=6)


def _rim(ax, params, hard_wall=True):
    a = params.arena.radius
    ax.add_patch(Circle((0, 0), a, fill=False, color="k", lw=1.0, gid="arena-rim"))
    if hard_wall:
        ax.add_patch(Circle((0, 0), a - 0.5 * params.Rc, fill=False, color="0.5", lw=0.4, ls=":", gid="hard-wall"))


def _panel_flow(ax, params, flow):
    a = params.arena.radius
    x0, y0, th = flow["source"]
    X, Y, U, V, W = flow["grid"]
    lim = np.nanmax(np.abs(W))
    mesh = ax.pcolormesh(X, Y, W, cmap="PuOr", norm=SymLogNorm(lim / 300, vmin=-lim, vmax=lim), shading="auto",
                         gid="vorticity", rasterized=True)
    style.vorticity_colorbar(ax, mesh)
    ax.streamplot(X[0], Y[:, 0], np.nan_to_num(U), np.nan_to_num(V), density=0.9, color="0.35", linewidth=0.5,
                  arrowsize=0.5)
    ax.annotate("", (x0 + 0.2 * a * math.cos(th), y0 + 0.2 * a * math.sin(th)), (x0, y0),
                arrowprops={"arrowstyle": "->", "color": style.PURSUER, "lw": 1.0})
    ax.plot([x0], [y0], "o", color=style.PURSUER, ms=3)
    xo, yo = flow["observer"]
    ang = flow["strain_axis"]
    for phi, ls in ((ang, "-"), (ang + math.pi / 2, "--")):
        ax.plot([xo - 0.1 * a * math.cos(phi), xo + 0.1 * a * math.cos(phi)],
                [yo - 0.1 * a * math.sin(phi), yo + 0.1 * a * math.sin(phi)], color="k", lw=0.7, ls=ls,
                gid="strain-axes")
    ax.plot([xo], [yo], "o", color=style.EVADER, ms=3)
    _rim(ax, params, hard_wall=False)
    ax.set_xlim(-1.02 * a, 1.02 * a)
    ax.set_ylim(-1.02 * a, 1.02 * a)
    ax.set_aspect("equal")
    ax.set_axis_off()


def _panel_game(ax, params, trajectory):
    draw_game(ax, trajectory)
    _rim(ax, params)
    a = params.arena.radius
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlim(-1.05 * a, 1.05 * a)
    ax.set_ylim(-1.05 * a, 1.05 * a)
    ax.set_axis_off()


def arena_figure(table: pd.DataFrame, params, flow, trajectory, label: str = ""):
    """Three panels: (a) <T>/Tmax against the arena radius, (b) the confined dipole flow ``flow``
    (:func:`hydrotheory.analysis.model_games.arena_flow`), (c) a game (``label``: what played it, written
    under the arena)."""
    if not params.arena.enabled:
        raise ValueError("arena_figure needs parameters with arena.radius set (panels b and c)")
    fig = style.figure("two", aspect=0.33)
    with style.apply_style():
        axes = fig.subplots(1, 3, gridspec_kw={"width_ratios": [1.4, 1, 1]})
        _panel_radius(axes[0], arena_summary(table))
        _panel_flow(axes[1], params, flow)
        _panel_game(axes[2], params, np.asarray(trajectory))
        axes[2].text(0.5, -0.02, f"$R_a = {params.arena.radius:g}\\,R_0$" + (f"\n{label}" if label else ""),
                     transform=axes[2].transAxes, fontsize=5.5, ha="center", va="top")
        for ax, letter in zip(axes, "abc"):
            ax.set_title(f"({letter})", loc="left", fontsize=8)
            ax.set_gid(f"panel:{letter}")
        fig.tight_layout(pad=0.8)
    return fig
