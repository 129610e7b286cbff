"""Trajectories drawn as in Fig. 2(b)-(m): time runs from lighter to darker colour.

A track is a :class:`matplotlib.collections.LineCollection` whose ``gid`` is
``"track:pursuer"`` or ``"track:evader"`` and whose colour array is the time
of each segment, so tests can check both the path and the fading.
"""
from __future__ import annotations

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.colors import LinearSegmentedColormap, Normalize

from hydrotheory.figures import style
from matplotlib.colors import to_rgb
from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar

__all__ = ["fading_cmap", "draw_track", "draw_game", "unit_bar", "bar_length"]

_COLUMNS = {"t": 0, "x_p": 1, "y_p": 2, "x_e": 4, "y_e": 5}


def fading_cmap(color, light=0.15):
    """Colormap from a pale tint of ``color`` (early times) to ``color`` itself (late)."""

    rgb = np.array(to_rgb(color))
    pale = 1.0 - light * (1.0 - rgb)
    dark = 0.75 * rgb
    return LinearSegmentedColormap.from_list(f"fade-{color}", [pale, rgb, dark])


def draw_track(ax, x, y, t, color, gid, lw=0.9, t_max=None):
    """Path (x, y) with segments coloured by time t (lighter -> darker)."""
    pts = np.column_stack([x, y])
    segs = np.stack([pts[:-1], pts[1:]], axis=1)
    lc = LineCollection(segs, cmap=fading_cmap(color), lw=lw, gid=gid, capstyle="round")
    t = np.asarray(t, dtype=float)
    lc.set_array(0.5 * (t[:-1] + t[1:]))
    lc.set_norm(Normalize(float(t[0]), float(t_max if t_max is not None else t[-1])))
    ax.add_collection(lc)
    return lc


def draw_game(ax, traj, lw=0.9, t_max=None, ends=True):
    """Both tracks of a trajectory array (rows of ``TRAJECTORY_COLUMNS``)."""
    traj = np.asarray(traj)
    c = _COLUMNS
    lines = []
    for who, color, xi, yi in (("pursuer", style.PURSUER, c["x_p"], c["y_p"]),
                               ("evader", style.EVADER, c["x_e"], c["y_e"])):
        lines.append(draw_track(ax, traj[:, xi], traj[:, yi], traj[:, c["t"]], color, f"track:{who}",
                                lw=lw, t_max=t_max))
        if ends:
            ax.plot(traj[0, xi], traj[0, yi], "o", ms=3, mfc="white", mec=color, mew=0.8, zorder=4)
            ax.plot(traj[-1, xi], traj[-1, yi], "o", ms=3, color=color, zorder=4)
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    return lines


def bar_length(span: float) -> float:
    """A scale bar for a view ``span`` data units wide: the largest 1, 2 or 5 times a power of ten
    that is at most a quarter of the span (so it reads at a glance and fits beside the track)."""
    if not span > 0 or not np.isfinite(span):
        raise ValueError(f"span must be a positive finite length, got {span!r}")
    quarter = span / 4.0
    power = 10.0 ** np.floor(np.log10(quarter))
    return float(max(m * power for m in (1.0, 2.0, 5.0) if m * power <= quarter * (1 + 1e-12)))


def unit_bar(ax, length=1.0, label="1"):
    """Bar of ``length`` data units at the bottom right (Fig. 2 caption)."""

    bar = AnchoredSizeBar(ax.transData, length, label, "lower right", pad=0.3, borderpad=0.3,
                          sep=2, frameon=False, size_vertical=0, fontproperties={"size": 6})
    bar.set_gid("unit-bar")
    ax.add_artist(bar)
    return bar
