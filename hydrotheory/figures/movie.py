r"""Drawing a movie of a game: both swimmers with their trails over a dipole's flow, as the paper's
supplementary movies 1-3 (Sec. IV.B and IV.C).

Drawing only: the poses in the movie's frame of reference (lab, the evader's or the pursuer's
body frame), the trails, the view and the background flow come as data, from
:func:`hydrotheory.analysis.movie_frames.movie_data`; the frames leave as RGB arrays, which
:mod:`hydrotheory.core.media` encodes (MP4 or GIF) and :mod:`hydrotheory.reproduce.movies` writes.

The background is the flow of one swimmer (the frame's own by default, the evader's in the lab
frame): the stream lines of its dipole velocity, Eq. (A5), over its vorticity, Eq. (A7), as in
Fig. 1(a).  The field is given once, on a grid in its source's body frame, and carried with
the source by an affine transform, so a frame costs a redraw, not a new flow.
"""
from __future__ import annotations

import io
import math
from dataclasses import dataclass

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import SymLogNorm, to_rgb
from matplotlib.patches import Circle
from matplotlib.transforms import Affine2D

from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.movie_options import FIELDS, FPS, FRAMES, MAX_FRAMES
from hydrotheory.figures import style

__all__ = ["FRAMES", "FIELDS", "MovieSpec", "SWIMMER_RGB", "movie_frames", "still_png"]

#: Pixel size of a movie: inches at dots per inch (a GIF of 200 frames stays a few MB).
SIZE_IN = 4.0
MOVIE_DPI = 100
#: The swimmers' colours, kept whole by a GIF's shared palette.
SWIMMER_RGB = (to_rgb(style.PURSUER), to_rgb(style.EVADER))


# -- drawing --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class MovieSpec:
    """What a movie shows: frame of reference, background flow, frames, speed, labels.

    ``half_width``: half the side of the view (data units); None fits the game.  ``trail``: how
    many decision times of past path each swimmer drags (None: the whole past).
    """

    frame: str = "lab"
    field: str = "auto"
    max_frames: int = MAX_FRAMES
    fps: int = FPS
    half_width: float | None = None
    trail: int | None = None
    title: str = ""

    def validate(self) -> None:
        if self.frame not in FRAMES:
            raise HydrotheoryError(f"unknown frame {self.frame!r}; choose one of {', '.join(FRAMES)}")
        if self.field not in FIELDS:
            raise HydrotheoryError(f"unknown field {self.field!r}; choose one of {', '.join(FIELDS)}")
        for name, lo, hi in (("max_frames", 2, 100_000), ("fps", 1, 120)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not lo <= v <= hi:
                raise HydrotheoryError(f"{name} must be an integer in [{lo}, {hi}], got {v!r}")
        if self.half_width is not None and not (math.isfinite(self.half_width) and self.half_width > 0):
            raise HydrotheoryError(f"half_width must be a positive number, got {self.half_width!r}")
        if self.trail is not None and (isinstance(self.trail, bool) or not isinstance(self.trail, (int, np.integer))
                                       or self.trail < 1):
            raise HydrotheoryError(f"trail must be an integer >= 1 (decision times), got {self.trail!r}")

    def source(self) -> str | None:
        """Whose flow the background shows (None: no background)."""
        if self.field == "none":
            return None
        if self.field == "auto":
            return "evader" if self.frame == "lab" else self.frame
        return self.field


def _background(ax, params, source, grid, view, colour=True):
    """Stream lines (Eq. A5) over the vorticity (Eq. A7) of ``source``'s dipole, drawn in its body frame
    (at the origin, heading up) from ``grid`` = (X, Y, U, V, W); returns the artists to carry.

    The colour scale is logarithmic down to a tenth of the vorticity 2|D|/r^2 at ``r = view`` (half the
    view's side), so the four lobes show across the whole picture.  ``colour=False`` draws the stream
    lines alone (a field carried across a GIF's frames would otherwise change every pixel of every frame).
    """
    D = getattr(params, source).D
    X, Y, U, V, W = grid
    lim = 2.0 * abs(D) / params.Rc ** 2
    floor = min(0.2 * abs(D) / view ** 2, 0.5 * lim)
    artists = []
    if colour:
        artists.append(ax.pcolormesh(X, Y, W, cmap="PuOr", norm=SymLogNorm(floor, vmin=-lim, vmax=lim),
                                     shading="auto", alpha=0.55, zorder=0, edgecolors="none", antialiased=False,
                                     gid=f"vorticity:{source}"))
    sp = ax.streamplot(X[0], Y[:, 0], np.nan_to_num(U), np.nan_to_num(V), density=1.0, color="0.45",
                       linewidth=0.5, arrowsize=0.6, zorder=1)
    sp.lines.set_gid(f"streamlines:{source}")
    return artists + [sp.lines, sp.arrows]


class _Scene:
    """The artists of one movie, and how to move them to a row.

    What moves (swimmers, trails, clock; the field when carried) is ``animated``: the rest is drawn
    once and blitted under every frame.
    """

    def __init__(self, data, params, spec: MovieSpec, dpi: int = MOVIE_DPI):
        self.data, self.params, self.spec = data, params, spec
        self.coords = data["coords"]
        self.trails = data["trails"]              # rows k * substeps
        self.substeps = data["substeps"]
        self.source = spec.source()
        self.carried = self.source is not None and self.source != spec.frame
        with style.apply_style():
            self.fig = style.figure(SIZE_IN, aspect=1.0, dpi=dpi)
            ax = self.ax = self.fig.add_axes((0.02, 0.02, 0.96, 0.96))
            xl, yl = data["view"]
            h = 0.5 * (xl[1] - xl[0])
            self.arrow = 0.12 * h
            ax.set_xlim(*xl)
            ax.set_ylim(*yl)
            ax.set_aspect("equal")
            ax.set_xticks([])
            ax.set_yticks([])
            for side in ax.spines.values():
                side.set_visible(True)
            self.field = []
            if data["field"] is not None:   # a carried field covers the view wherever its source is
                self.field = _background(ax, params, self.source, data["field"], h, colour=not self.carried)
            self.rc = ax.add_patch(Circle((0, 0), params.Rc, fill=False, color=style.EVADER, lw=0.6, ls="--",
                                          zorder=3, gid="Rc"))
            self.parts = {}
            for who, color in (("pursuer", style.PURSUER), ("evader", style.EVADER)):
                trail, = ax.plot([], [], color=color, lw=0.9, alpha=0.7, zorder=2, gid=f"trail:{who}")
                body, = ax.plot([], [], "o", ms=5, color=color, zorder=5, gid=f"swimmer:{who}")
                head, = ax.plot([], [], color=color, lw=1.4, zorder=5, gid=f"heading:{who}")
                self.parts[who] = (trail, body, head)
            self.clock = ax.text(0.02, 0.98, "", transform=ax.transAxes, va="top", ha="left", fontsize=8,
                                 family="monospace", zorder=6, gid="clock",
                                 bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.7, "pad": 1.5})
            name = {"lab": "lab frame", "evader": "evader's frame", "pursuer": "pursuer's frame"}[spec.frame]
            ax.text(0.98, 0.02, name + (f"\n{spec.title}" if spec.title else ""), transform=ax.transAxes,
                    va="bottom", ha="right", fontsize=7, color="0.3", zorder=6)
        self.moving = ([a for part in self.parts.values() for a in part] + [self.rc, self.clock]
                       + (self.field if self.carried else []))
        self.moving.sort(key=lambda a: a.get_zorder())
        self._under = None

    def show(self, k: int) -> None:
        """Move every artist to row ``k``."""
        k0 = 0 if self.spec.trail is None else max(0, k - self.spec.trail)
        for who, (trail, body, head) in self.parts.items():
            P = self.coords[who]
            own = who == self.spec.frame        # a body frame's own swimmer stays put: no trail
            Q = self.trails[who][k0 * self.substeps:k * self.substeps + 1]
            trail.set_data(([], []) if own else (Q[:, 0], Q[:, 1]))
            x, y, th = P[k]
            body.set_data([x], [y])
            head.set_data([x, x + self.arrow * math.cos(th)], [y, y + self.arrow * math.sin(th)])
        xe, ye, _ = self.coords["evader"][k]
        self.rc.set_center((xe, ye))
        if self.carried:
            x, y, th = self.coords[self.source][k]
            carry = Affine2D().rotate(th - 0.5 * np.pi).translate(x, y) + self.ax.transData
            for artist in self.field:
                artist.set_transform(carry)
        self.clock.set_text(f"t = {self.data['t'][k]:7.2f}\nR = {self.data['R'][k]:7.4f}")

    def rgb(self, k: int) -> np.ndarray:
        """Frame of row ``k`` as an (H, W, 3) uint8 array: the still part blitted, the moving part drawn."""
        canvas = self.fig.canvas
        if self._under is None:
            for a in self.moving:
                a.set_animated(True)
            canvas.draw()
            self._under = canvas.copy_from_bbox(self.fig.bbox)
        self.show(k)
        canvas.restore_region(self._under)
        for a in self.moving:
            self.ax.draw_artist(a)
        return np.asarray(canvas.buffer_rgba())[:, :, :3].copy()

    def close(self) -> None:
        plt.close(self.fig)


def movie_frames(data, params, spec: MovieSpec, rows, *, last_first: bool = False):
    """The frames of rows ``rows`` of :func:`~hydrotheory.analysis.movie_frames.movie_data` ``data``, as
    (H, W, 3) uint8 arrays; ``last_first``: the last row's frame comes first as well (a GIF's palette is
    drawn from it, every trail whole).  A generator, closing its figure when done."""
    spec.validate()
    scene = _Scene(data, params, spec)
    try:
        if last_first:
            yield scene.rgb(int(rows[-1]))
        for k in rows:
            yield scene.rgb(int(k))
    finally:
        scene.close()


def still_png(data, params, spec: MovieSpec, row: int) -> bytes:
    """One frame of the movie (row ``row``) as PNG bytes at the figures' resolution."""
    spec.validate()
    n = len(data["t"])
    if not -n <= row < n:
        raise HydrotheoryError(f"row {row} outside the trajectory's {n} rows")
    scene = _Scene(data, params, spec, dpi=style.DPI)
    try:
        scene.show(row % n)
        buf = io.BytesIO()
        scene.fig.savefig(buf, format="png", dpi=style.DPI, metadata={"Software": None})
    finally:
        scene.close()
    return buf.getvalue()
