"""Drawing the geometry of the game: swimmers, headings and labelled angles (Figs. 1c-d, 5).

Every angle drawn here is computed by :mod:`hydrotheory.physics.geometry` from an actual
state ``s = (x_p, y_p, theta_p, x_e, y_e, theta_e)``, so the sketch cannot drift
from the conventions the simulator uses.  Each arc is a
:class:`matplotlib.patches.Arc` whose ``gid`` is ``"angle:<name>"`` (e.g.
``angle:Phi_e``) and which spans exactly the signed angle it represents, so a
test can read the drawn value back.
"""
from __future__ import annotations

import math

import numpy as np
from matplotlib.patches import Arc, Circle, FancyArrowPatch

from hydrotheory.figures import style
from hydrotheory.physics.geometry import bearing_angle, relative_heading, wrap_angle

__all__ = ["configuration_angles", "legible_state", "draw_swimmer", "draw_angle", "draw_direction",
           "reference_line", "agents", "frame_axes", "normalized_state"]


def configuration_angles(state) -> dict:
    """All angles of Figs. 1(c)-(d) and 5 for one state, wrapped to (-pi, pi].

    phi_e: direction of x_e - x_p; phi_p = phi_e + pi (Fig. 5a);
    Phi_e = phi_e - theta_p, Phi_p = phi_p - theta_e (bearings, Fig. 1d);
    Theta_e = theta_e - theta_p, Theta_p = theta_p - theta_e (Fig. 5b).
    """
    xp, yp, tp, xe, ye, te = (float(v) for v in state)
    phi_e = math.atan2(ye - yp, xe - xp)
    return {
        "theta_p": wrap_angle(tp), "theta_e": wrap_angle(te),
        "phi_e": wrap_angle(phi_e), "phi_p": wrap_angle(phi_e + math.pi),
        "Phi_e": bearing_angle(xp, yp, tp, xe, ye), "Phi_p": bearing_angle(xe, ye, te, xp, yp),
        "Theta_e": relative_heading(tp, te), "Theta_p": relative_heading(te, tp),
        "R": math.hypot(xe - xp, ye - yp),
    }


def legible_state(trajectory, lo_deg: float = 25.0, hi_deg: float = 150.0) -> np.ndarray:
    """First recorded state whose angles are all large enough to draw clearly.

    ``trajectory`` rows follow :data:`hydrotheory.sim.game.TRAJECTORY_COLUMNS`; the
    state is columns 1-6.  Falls back to the first row when none qualifies.
    The state is returned as :func:`normalized_state` draws it.
    """
    names = ("theta_p", "theta_e", "phi_e", "Phi_e", "Phi_p", "Theta_e")
    rows = np.asarray(trajectory)
    for row in rows:
        ang = configuration_angles(row[1:7])
        if all(lo_deg <= abs(math.degrees(ang[n])) <= hi_deg for n in names):
            return normalized_state(row[1:7])
    return normalized_state(rows[0, 1:7])


def normalized_state(state) -> np.ndarray:
    """The state translated to put the pursuer at the origin and scaled to R = 1.

    Every angle of :func:`configuration_angles` is invariant under both, so the
    sketch shows the true angles at a legible size.
    """
    s = np.array(state, dtype=float)
    R = math.hypot(s[3] - s[0], s[4] - s[1])
    return np.array([0.0, 0.0, s[2], (s[3] - s[0]) / R, (s[4] - s[1]) / R, s[5]])


def draw_direction(ax, x, y, angle, length, color, **kw):
    """An arrow of ``length`` from (x, y) along ``angle``."""
    arrow = FancyArrowPatch((x, y), (x + length * math.cos(angle), y + length * math.sin(angle)),
                            arrowstyle="-|>", mutation_scale=7, color=color, lw=kw.pop("lw", 1.0),
                            shrinkA=0, shrinkB=0, **kw)
    ax.add_patch(arrow)
    return arrow


def draw_swimmer(ax, x, y, theta, color, label=None, size=0.06, arrow=0.3):
    """A discoid swimmer with its heading n = (cos theta, sin theta) (Sec. II.B)."""
    ax.add_patch(Circle((x, y), size, color=color, zorder=4, gid=f"swimmer:{label}"))
    draw_direction(ax, x, y, theta, arrow, color, zorder=5)
    if label:  # behind the swimmer, away from its heading arrow
        ax.annotate(label, (x, y), xytext=(-11 * math.cos(theta), -11 * math.sin(theta)),
                    textcoords="offset points", color=color, fontsize=8, ha="center", va="center")


def draw_angle(ax, x, y, start, sweep, radius, name, tex, color="k", label_pos=1.35):
    """Arc at (x, y) from direction ``start`` through the signed angle ``sweep`` (radians).

    The arc runs counterclockwise from min to max of (start, start + sweep), so
    its span ``theta2 - theta1`` equals ``|sweep|`` in degrees.
    """
    a0, a1 = sorted((math.degrees(start), math.degrees(start + sweep)))
    arc = Arc((x, y), 2 * radius, 2 * radius, theta1=a0, theta2=a1, color=color, lw=0.8,
              gid=f"angle:{name}")
    ax.add_patch(arc)
    mid = start + 0.5 * sweep
    ax.text(x + label_pos * radius * math.cos(mid), y + label_pos * radius * math.sin(mid), tex,
            color=color, ha="center", va="center", fontsize=7)
    return arc


def reference_line(ax, x, y, angle, length, **kw):
    """Dashed line from (x, y) along ``angle`` (the direction an angle is measured from)."""
    kw.setdefault("color", "0.5")
    kw.setdefault("lw", 0.6)
    kw.setdefault("ls", "--")
    ax.plot([x, x + length * math.cos(angle)], [y, y + length * math.sin(angle)], **kw)


def agents(ax, state, arrow=0.3):
    """Both swimmers of ``state`` and the line joining them."""
    xp, yp, tp, xe, ye, te = (float(v) for v in state)
    ax.plot([xp, xe], [yp, ye], color="0.6", lw=0.6, zorder=1)
    draw_swimmer(ax, xp, yp, tp, style.PURSUER, "p", arrow=arrow)
    draw_swimmer(ax, xe, ye, te, style.EVADER, "e", arrow=arrow)


def frame_axes(ax, state, pad=0.45):
    """Equal-aspect limits around both agents, no ticks (a sketch)."""
    xs, ys = np.array([state[0], state[3]]), np.array([state[1], state[4]])
    ax.set_xlim(xs.min() - pad, xs.max() + pad)
    ax.set_ylim(ys.min() - pad, ys.max() + pad)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
