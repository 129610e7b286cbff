"""Fig. 5: the angles entering the dynamics and the cues, drawn from an actual state.

(a) Angular positions in the fixed frame: phi_e, the direction of x_e - x_p,
measured at the pursuer, and phi_p = phi_e + pi, measured at the evader.
(b) Relative headings Theta_e = theta_e - theta_p (at the evader, from a copy of
the pursuer's heading) and Theta_p = theta_p - theta_e (at the pursuer); with
the bearings of Fig. 1(d) they fix the gradients of Eqs. (3)-(5).
All values come as data, from :func:`hydrotheory.physics.geometry.angle_sketch`.
"""
from __future__ import annotations

from hydrotheory.figures import style
from hydrotheory.figures.angle_sketch import agents, draw_angle, frame_axes, reference_line

__all__ = ["fig5_angles"]


def _panel_positions(ax, s, ang):
    agents(ax, s)
    for who, (x, y), color in (("e", s[:2], style.PURSUER), ("p", s[3:5], style.EVADER)):
        reference_line(ax, x, y, 0.0, 0.4)
        draw_angle(ax, x, y, 0.0, ang[f"phi_{who}"], 0.22, f"phi_{who}", rf"$\phi_{who}$", color)


def _panel_headings(ax, s, ang):
    agents(ax, s)
    # Theta_e at the evader, measured from the pursuer's heading; Theta_p the converse.
    reference_line(ax, s[3], s[4], s[2], 0.35)
    draw_angle(ax, s[3], s[4], s[2], ang["Theta_e"], 0.2, "Theta_e", r"$\Theta_e$", style.EVADER)
    reference_line(ax, s[0], s[1], s[5], 0.35)
    draw_angle(ax, s[0], s[1], s[5], ang["Theta_p"], 0.2, "Theta_p", r"$\Theta_p$", style.PURSUER)


def fig5_angles(sketch):
    """Fig. 5 for ``sketch`` = :func:`hydrotheory.physics.geometry.angle_sketch` of a state (drawn at R = 1)."""
    s, ang = sketch["state"], sketch["angles"]
    fig = style.figure("one", aspect=0.5)
    axes = fig.subplots(1, 2)
    _panel_positions(axes[0], s, ang)
    _panel_headings(axes[1], s, ang)
    for ax, letter in zip(axes, "ab"):
        frame_axes(ax, s)
        ax.set_title(f"({letter})", loc="left", fontsize=8)
        ax.set_gid(f"panel:{letter}")
    fig.tight_layout(pad=0.3)
    return fig
