"""Drawing the geometry of the game: swimmers, headings and labelled angles (Figs. 1c-d, 5).

Every angle drawn here is given, computed by :mod:`hydrotheory.physics.geometry` from an actual
state ``s = (x_p, y_p, theta_p, x_e, y_e, theta_e)``
(:func:`~hydrotheory.physics.geometry.configuration_angles`), so the sketch cannot drift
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

__all__ = ["draw_swimmer", "draw_angle", "draw_direction", "reference_line", "agents", "frame_axes"]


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
