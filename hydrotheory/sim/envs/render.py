"""Frames of the game for ``render_mode="rgb_array"``: the swimmers over the flow they stir.

Each frame shows the speed |u| of the superposed flow of the live swimmers (Stokes flow is
linear: the sum of each swimmer's flow model, :func:`hydrotheory.physics.flows.flow`, Eq. (A5)
for the dipole, plus the images of the boundary, :func:`hydrotheory.physics.flows.image_flow`)
on a grid, in log scale, with the pursuers in red and the evaders in blue, their heading
arrows and their recent trails; a caught evader is drawn as a cross.  The frame follows the
game: it is centred on the live swimmers' bounding box and sized to their separation (never
smaller than a few capture radii), so the pair stays in view as it drifts.  The same state gives
the same bytes (matplotlib's Agg canvas, no randomness).

matplotlib is imported only when a frame is drawn, so the environments import without it.
The figure layer (:mod:`hydrotheory.figures`) sits above this package and is not used.
"""
from __future__ import annotations

import math
from collections import deque

import numpy as np

from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.physics.dynamics import D, EVADER, FLOW, TEAM
from hydrotheory.physics.flows import ARENA, FREE, PLANE, flow, image_flow

__all__ = ["RENDER_MODES", "RENDER_FPS", "check_render_mode", "env_frame", "frame_window", "to_pixel", "flow_speed",
           "SwimmerRenderer", "PURSUER_COLOUR", "EVADER_COLOUR"]

RENDER_MODES = ("rgb_array",)
#: Frames per second of a recorded episode: one frame per decision time.
RENDER_FPS = 10
PURSUER_COLOUR = (0.84, 0.10, 0.11)
EVADER_COLOUR = (0.12, 0.35, 0.85)
#: Half-width of the frame: this many times the swimmers' half-extent, at least MIN_HALF_RC capture radii.
MARGIN, MIN_HALF_RC = 1.6, 4.0
#: Grid points per side for the flow; points nearer a source than CORE times the half-width are masked.
GRID, CORE = 64, 0.015


def check_render_mode(render_mode) -> str | None:
    """``render_mode`` if it is None or one of :data:`RENDER_MODES`, else a one-line error."""
    if render_mode is not None and render_mode not in RENDER_MODES:
        raise HydrotheoryError(f"render_mode must be None or one of {list(RENDER_MODES)}, got {render_mode!r}")
    return render_mode


def env_frame(renderer, pair):
    """What both environments' ``render()`` returns: the frame of ``pair`` (the environment's game)
    from its ``renderer``, None without a render mode; refused before the first reset."""
    if renderer is None:
        return None
    if pair.rng is None:
        raise HydrotheoryError("render() before reset(); call reset() first")
    return renderer.frame_of(pair)


def frame_window(xy: np.ndarray, Rc: float, aspect: float = 1.0) -> tuple[float, float, float, float]:
    """(x0, x1, y0, y1) of the frame around the points ``xy`` (M, 2); ``aspect`` = width / height."""
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    cx, cy = 0.5 * (lo + hi)
    half = max(MARGIN * 0.5 * float(np.max(hi - lo)), MIN_HALF_RC * Rc)
    hx, hy = (half * aspect, half) if aspect >= 1.0 else (half, half / aspect)
    return cx - hx, cx + hx, cy - hy, cy + hy


def to_pixel(window, x: float, y: float, width: int, height: int) -> tuple[int, int]:
    """(row, column) of the image pixel that shows the point (x, y) of the frame ``window``."""
    x0, x1, y0, y1 = window
    col = int((x - x0) / (x1 - x0) * width)
    row = int((y1 - y) / (y1 - y0) * height)
    return min(max(row, 0), height - 1), min(max(col, 0), width - 1)


def _in_fluid(boundary: tuple, x: float, y: float) -> bool:
    if boundary[0] == PLANE:
        return y > 0.0
    if boundary[0] == ARENA:
        return math.hypot(x, y) < boundary[1]
    return True


def _speed_at(x, y, st, sources, table, boundary, r_core):
    ux = uy = 0.0
    for j in sources:
        xs, ys, th = st[j]
        dx, dy = x - xs, y - ys
        if math.hypot(dx, dy) < r_core:
            return math.inf
        nx, ny = math.cos(th), math.sin(th)
        fx, fy, _ = flow(int(table[j, FLOW]), dx, dy, nx, ny, table[j, D])
        ux, uy = ux + fx, uy + fy
        if boundary[0] != FREE:
            ix, iy, _ = image_flow(boundary, x, y, xs, ys, nx, ny, int(table[j, FLOW]), table[j, D])
            ux, uy = ux + ix, uy + iy
    return math.hypot(ux, uy)


def flow_speed(st, alive, table, boundary, window, n: int = GRID) -> np.ndarray:
    """|u| of the live swimmers' superposed flow on an n x n grid over ``window`` (row 0 at the top);
    NaN outside the fluid, inf within a small core around each source, where the far field diverges."""
    x0, x1, y0, y1 = window
    xs = np.linspace(x0, x1, n)
    ys = np.linspace(y1, y0, n)
    sources = [j for j in range(st.shape[0]) if alive[j]]
    r_core = CORE * max(x1 - x0, y1 - y0)
    out = np.full((n, n), np.nan)
    for r, y in enumerate(ys):
        for c, x in enumerate(xs):
            if _in_fluid(boundary, x, y):
                out[r, c] = _speed_at(float(x), float(y), st, sources, table, boundary, r_core)
    return out


class SwimmerRenderer:
    """Trails of the swimmers and the frame of the current state, ``size`` = (width, height) pixels."""

    def __init__(self, Rc: float, boundary: tuple, size: tuple[int, int] = (480, 480), trail: int = 60):
        self.Rc, self.boundary = float(Rc), (float(boundary[0]), float(boundary[1]))
        self.width, self.height = int(size[0]), int(size[1])
        self.trails: deque = deque(maxlen=int(trail))
        self.window = None

    def reset(self, st: np.ndarray) -> None:
        self.trails.clear()
        self.record(st)

    def record(self, st: np.ndarray) -> None:
        self.trails.append(np.array(st[:, :2], dtype=np.float64))

    @classmethod
    def of(cls, swimmers, render_mode):
        """The renderer of :class:`hydrotheory.sim.envs.swimmers.Swimmers` for ``render_mode`` (None: none)."""
        if check_render_mode(render_mode) is None:
            return None
        return cls(swimmers.params.Rc, swimmers.game.consts.boundary)

    def frame_of(self, swimmers) -> np.ndarray:
        """:meth:`frame` of the swimmers' current state, at time k tau."""
        return self.frame(swimmers.st, swimmers.alive, swimmers.game.table, swimmers.k * swimmers.params.tau)

    def frame(self, st: np.ndarray, alive: np.ndarray, table: np.ndarray, time: float) -> np.ndarray:
        """The (height, width, 3) uint8 image of the state ``st`` (N, 3), in matplotlib's default style
        whatever the caller's rcParams."""
        from matplotlib import style

        with style.context("default"):
            return self._draw(st, alive, table, time)

    def _draw(self, st, alive, table, time) -> np.ndarray:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        live = np.asarray(alive) != 0
        self.window = frame_window(st[live, :2] if live.any() else st[:, :2], self.Rc, self.width / self.height)
        fig = Figure(figsize=(self.width / 100, self.height / 100), dpi=100)
        canvas = FigureCanvasAgg(fig)
        ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
        self._draw_flow(ax, st, alive, table)
        self._draw_boundary(ax)
        self._draw_swimmers(ax, st, alive, table)
        ax.text(0.02, 0.98, f"t = {time:.2f}", transform=ax.transAxes, va="top", ha="left", fontsize=9)
        ax.set_xlim(self.window[0], self.window[1])
        ax.set_ylim(self.window[2], self.window[3])
        ax.set_axis_off()
        canvas.draw()
        return np.asarray(canvas.buffer_rgba())[..., :3].copy()

    def _draw_flow(self, ax, st, alive, table) -> None:
        from matplotlib.colors import LogNorm

        speed = flow_speed(st, alive, table, self.boundary, self.window)
        finite = speed[np.isfinite(speed) & (speed > 0)]
        if finite.size == 0:
            return
        norm = LogNorm(vmin=float(np.percentile(finite, 2)), vmax=float(np.percentile(finite, 99)))
        x0, x1, y0, y1 = self.window
        ax.imshow(np.clip(speed, norm.vmin, norm.vmax), cmap="Greys", norm=norm, extent=(x0, x1, y0, y1),
                  origin="upper", interpolation="bilinear", alpha=0.8, zorder=0)

    def _draw_boundary(self, ax) -> None:
        from matplotlib.patches import Circle

        if self.boundary[0] == PLANE:
            ax.axhline(0.0, color="k", lw=2.5, zorder=1)
        elif self.boundary[0] == ARENA:
            ax.add_patch(Circle((0.0, 0.0), self.boundary[1], fill=False, color="k", lw=2.5, zorder=1))

    def _draw_swimmers(self, ax, st, alive, table) -> None:
        trails = np.stack(list(self.trails)) if self.trails else st[None, :, :2]
        arrow = 0.12 * (self.window[3] - self.window[2])
        for i in range(st.shape[0]):
            colour = EVADER_COLOUR if table[i, TEAM] == EVADER else PURSUER_COLOUR
            ax.plot(trails[:, i, 0], trails[:, i, 1], color=colour, lw=1.5, alpha=0.5, zorder=2)
            x, y, th = st[i]
            if alive[i]:
                ax.arrow(x, y, arrow * math.cos(th), arrow * math.sin(th), color=colour, width=0.08 * arrow,
                         head_width=0.3 * arrow, length_includes_head=True, zorder=3)
                ax.plot([x], [y], "o", color=colour, ms=12, mec="white", mew=1.0, zorder=4)
            else:
                ax.plot([x], [y], "x", color=colour, ms=12, mew=3.0, zorder=4)
