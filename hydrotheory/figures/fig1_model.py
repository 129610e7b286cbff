"""Fig. 1: the model -- dipole flow and cue, a game, and the angles of the geometry.

Drawing only: the flow, the game and the angles come as data (:mod:`hydrotheory.analysis.model_games`,
:mod:`hydrotheory.physics.geometry`).
(a) The force-dipole flow of a pusher (Eq. A5) from :mod:`hydrotheory.physics.dipole`:
streamlines over its vorticity (Eq. A7), with the strain axes the opponent
senses at its position (Eqs. 4-5) and its three actions {0, +, -} (Sec. III).
(b) A real simulated game: start at distance R0, capture at Rc (Sec. II.A).
(c) Heading angles theta_p, theta_e in the fixed frame; (d) bearing angles
Phi_e, Phi_p (Sec. II.C), both drawn from a state of the game in (b).
"""
from __future__ import annotations

import math

import numpy as np
from matplotlib.colors import SymLogNorm
from matplotlib.patches import Circle

from hydrotheory.figures import style
from hydrotheory.figures.angle_sketch import (agents, draw_angle, draw_direction, draw_swimmer, frame_axes,
                                              reference_line)
from hydrotheory.figures.tracks import draw_game

__all__ = ["fig1_model"]


def _panel_flow(ax, flow):
    X, Y, U, V, W = flow["grid"]
    lim = np.nanmax(np.abs(W))
    mesh = ax.pcolormesh(X, Y, W, cmap="PuOr", norm=SymLogNorm(lim / 30, vmin=-lim, vmax=lim), shading="auto",
                         gid="vorticity", rasterized=True)
    style.vorticity_colorbar(ax, mesh)
    ax.streamplot(X[0], Y[:, 0], np.nan_to_num(U), np.nan_to_num(V), density=0.8, color="0.35",
                  linewidth=0.5, arrowsize=0.5)
    draw_swimmer(ax, 0.0, 0.0, 0.0, style.EVADER, "e", arrow=0.35)
    ax.text(0.2, 0.06, r"$v_e$", color=style.EVADER, fontsize=7)
    ax.text(0.97, 0.03, r"$\omega^{(e)}$", transform=ax.transAxes, fontsize=7, ha="right")
    xp, yp, tp = flow["observer"]
    draw_swimmer(ax, xp, yp, tp, style.PURSUER, "p", arrow=0.3)
    for sign, code in ((0, "0"), (+1, "+"), (-1, "\u2212")):  # actions: Omega = 0, +varpi, -varpi
        a = tp + 0.8 * sign
        if sign:
            draw_direction(ax, xp, yp, a, 0.24, style.PURSUER, lw=0.6, ls=":")
        ax.text(xp + 0.36 * math.cos(a), yp + 0.36 * math.sin(a), code, color=style.PURSUER, fontsize=6,
                ha="center", va="center")
    a = flow["strain_axis"]
    for ang, ls in ((a, "-"), (a + math.pi / 2, "--")):
        ax.plot([xp - 0.14 * math.cos(ang), xp + 0.14 * math.cos(ang)],
                [yp - 0.14 * math.sin(ang), yp + 0.14 * math.sin(ang)], color="k", lw=0.7, ls=ls,
                gid="strain-axes")
    ax.text(xp - 0.12, yp + 0.2, r"$\nabla\mathbf{u}^{(e)}$", fontsize=7, ha="center")
    ax.set_xlim(-1, 1)
    ax.set_ylim(-1, 1)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])


def _panel_game(ax, params, traj):
    draw_game(ax, traj)
    x0 = traj[0]
    ax.plot([x0[1], x0[4]], [x0[2], x0[5]], color="k", lw=0.7, ls="--", gid="R0")
    ax.annotate(r"$R_0$", (0.5 * (x0[1] + x0[4]), 0.5 * (x0[2] + x0[5])), xytext=(3, 3),
                textcoords="offset points", fontsize=7)
    xe, ye = traj[-1, 4], traj[-1, 5]
    ax.add_patch(Circle((xe, ye), params.Rc, fill=False, color="k", lw=0.6, gid="Rc"))
    ax.annotate(r"$R_c$", (xe, ye), xytext=(8, -10), textcoords="offset points", fontsize=7,
                arrowprops={"arrowstyle": "-", "lw": 0.5})
    ax.set_xticks([])
    ax.set_yticks([])


def _panel_headings(ax, s, ang):
    agents(ax, s)
    for who, (x, y), color in (("p", s[:2], style.PURSUER), ("e", s[3:5], style.EVADER)):
        reference_line(ax, x, y, 0.0, 0.35)
        draw_angle(ax, x, y, 0.0, ang[f"theta_{who}"], 0.16, f"theta_{who}", rf"$\theta_{who}$", color)
    frame_axes(ax, s)
    ax.annotate("", (0.25, 0.05), (0.05, 0.05), xycoords="axes fraction",
                arrowprops={"arrowstyle": "->", "lw": 0.6})
    ax.annotate("", (0.05, 0.25), (0.05, 0.05), xycoords="axes fraction",
                arrowprops={"arrowstyle": "->", "lw": 0.6})
    ax.text(0.26, 0.05, "$x$", transform=ax.transAxes, fontsize=7, va="center")
    ax.text(0.05, 0.27, "$y$", transform=ax.transAxes, fontsize=7, ha="center")


def _panel_bearings(ax, s, ang):
    agents(ax, s)
    draw_angle(ax, s[0], s[1], s[2], ang["Phi_e"], 0.2, "Phi_e", r"$\Phi_e$", style.PURSUER)
    draw_angle(ax, s[3], s[4], s[5], ang["Phi_p"], 0.2, "Phi_p", r"$\Phi_p$", style.EVADER)
    frame_axes(ax, s)


def fig1_model(params, trajectory, flow, sketch, label=""):
    """Fig. 1 from the parameters, a game trajectory (rows of ``TRAJECTORY_COLUMNS``), the flow of panel
    (a) (:func:`hydrotheory.analysis.model_games.model_flow`) and the state drawn in panels (c)-(d)
    (:func:`hydrotheory.physics.geometry.trajectory_sketch` of the trajectory: its first legible state).
    """
    fig = style.figure("one", aspect=1.0)
    axes = fig.subplots(2, 2)
    s, ang = sketch["state"], sketch["angles"]
    _panel_flow(axes[0, 0], flow)
    _panel_game(axes[0, 1], params, np.asarray(trajectory))
    _panel_headings(axes[1, 0], s, ang)
    _panel_bearings(axes[1, 1], s, ang)
    for ax, letter in zip(axes.flat, "abcd"):
        ax.set_title(f"({letter})", loc="left", fontsize=8)
        ax.set_gid(f"panel:{letter}")
    if label:
        axes[0, 1].text(0.02, 0.02, label, transform=axes[0, 1].transAxes, fontsize=5, color="0.4")
    fig.tight_layout(pad=0.3)
    return fig
