r"""Movies of a game: both swimmers with their trails over a dipole's flow, as the paper's
supplementary movies 1-3 (Sec. IV.B and IV.C).

A movie is drawn from a trajectory (rows of :data:`hydrotheory.sim.game.TRAJECTORY_COLUMNS`) in
one of three frames of reference:

* ``"lab"``: the fixed frame of Eqs. (1)-(2);
* ``"evader"``: the evader's body frame, the evader at the origin heading up (+y), as movie 1
  shows the pursuer's trajectory "in the frame of reference of the evader";
* ``"pursuer"``: the same with the pursuer at the origin.

The body frame of a swimmer at :math:`(x_0, y_0)` heading :math:`\theta_0` maps a point and a
heading as

.. math::

    \begin{pmatrix} x' \\ y' \end{pmatrix}
      = \mathrm{Rot}\left(\tfrac{\pi}{2} - \theta_0\right)
        \begin{pmatrix} x - x_0 \\ y - y_0 \end{pmatrix},
    \qquad \theta' = \theta - \theta_0 + \tfrac{\pi}{2},

a rigid motion, so distances (R) and the bearing angles :math:`\Phi_e, \Phi_p` of Fig. 1(d),
which are relative angles, are the same in every frame.  Each row is mapped with the pose of
the frame's swimmer at that row, so a trail in a body frame is the path of the other swimmer
as that swimmer saw it (the pursuer's path around the evader in movie 1).  Between two stored rows
the frame's swimmer turns, so the trail is drawn through :data:`TRAIL_SUBSTEPS` points per decision
time (:func:`between_decisions`: positions linear, headings at a constant turning rate), one
continuous curve rather than a fan of chords.

The background is the flow of one swimmer (the frame's own by default, the evader's in the lab
frame): the stream lines of its dipole velocity, Eq. (A5), over its vorticity, Eq. (A7), as in
Fig. 1(a).  The field is computed once, on a grid in its source's body frame, and carried with
the source by an affine transform, so a frame costs a redraw, not a new flow.

:func:`frame_coordinates` and :func:`frame_indices` are pure functions (tests check them);
:func:`write_movie` draws and writes the file atomically: MP4 through ffmpeg when it is on the
path, else an animated GIF through pillow.  :func:`paper_movies` renders movies 1-3 from the
Fig. 2 gallery picks, with a still PNG of each.
"""
from __future__ import annotations

import io
import itertools
import math
import os
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib import animation
from matplotlib.colors import SymLogNorm, to_rgb
from matplotlib.patches import Circle
from matplotlib.transforms import Affine2D
from PIL import Image

from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.io import atomic_write_bytes
from hydrotheory.figures import style
from hydrotheory.figures.fig1_model import dipole_flow_grid
from hydrotheory.figures.movie_options import FIELDS, FPS, FRAMES, MAX_FRAMES
from hydrotheory.sim.game import TRAJECTORY_COLUMNS

__all__ = ["FRAMES", "FIELDS", "SUFFIXES", "PAPER_MOVIES", "MovieSpec", "body_frame", "frame_coordinates",
           "between_decisions", "TRAIL_SUBSTEPS", "frame_indices", "check_trajectory", "movie_format", "write_movie", "write_still", "paper_movies"]

#: Movie file types: MP4 needs ffmpeg on the path, GIF is written with pillow.
SUFFIXES = (".mp4", ".gif")
#: Points of a trail per decision time: a body frame turns with its swimmer between two stored rows,
#: so a trail drawn through the rows alone would be a fan of chords.
TRAIL_SUBSTEPS = 8
#: Pixel size of a movie: inches at dots per inch (a GIF of 200 frames stays a few MB).
SIZE_IN = 4.0
MOVIE_DPI = 100

_COL = {name: i for i, name in enumerate(TRAJECTORY_COLUMNS)}
_POSE = {"pursuer": ("x_p", "y_p", "theta_p"), "evader": ("x_e", "y_e", "theta_e")}


# -- frames of reference (pure functions) -------------------------------------------------------
def body_frame(x, y, theta, x0, y0, theta0):
    """Point(s) ``(x, y)`` and heading(s) ``theta`` in the frame of a swimmer at ``(x0, y0)`` heading
    ``theta0``, turned so that its heading points up; arrays broadcast.  Returns ``(x', y', theta')``
    with ``theta'`` wrapped to [-pi, pi)."""
    a = 0.5 * np.pi - np.asarray(theta0, dtype=float)
    c, s = np.cos(a), np.sin(a)
    dx, dy = np.asarray(x, dtype=float) - x0, np.asarray(y, dtype=float) - y0
    th = np.asarray(theta, dtype=float) + a
    return c * dx - s * dy, s * dx + c * dy, (th + np.pi) % (2.0 * np.pi) - np.pi


def _poses(traj, who):
    return np.column_stack([traj[:, _COL[c]] for c in _POSE[who]])


def frame_coordinates(traj, frame: str) -> dict:
    """Poses of both swimmers in ``frame``: ``{"pursuer": (n, 3), "evader": (n, 3)}`` of (x, y, theta).

    Row k is mapped with the pose of the frame's swimmer at row k; in ``"evader"`` the evader is
    (0, 0, pi/2) at every row (up to rounding), in ``"pursuer"`` the pursuer.
    """
    if frame not in FRAMES:
        raise HydrotheoryError(f"unknown frame {frame!r}; choose one of {', '.join(FRAMES)}")
    traj = np.asarray(traj, dtype=float)
    poses = {who: _poses(traj, who) for who in _POSE}
    if frame == "lab":
        return poses
    x0, y0, th0 = poses[frame].T
    return {who: np.column_stack(body_frame(p[:, 0], p[:, 1], p[:, 2], x0, y0, th0)) for who, p in poses.items()}


def between_decisions(traj, substeps: int = TRAIL_SUBSTEPS) -> np.ndarray:
    """``traj`` with ``substeps - 1`` rows inserted between each two: positions and every other column
    linear in time, headings linear in their unwrapped angle (a constant turning rate over a decision
    time).  Row ``k * substeps`` is row ``k``; :func:`frame_coordinates` of it gives a continuous
    trail in a body frame."""
    traj = np.asarray(traj, dtype=float)
    if len(traj) < 2 or substeps == 1:
        return traj.copy()
    s = np.arange(substeps) / substeps
    out = traj.copy()
    thetas = [_COL[c] for c in ("theta_p", "theta_e")]
    out[:, thetas] = np.unwrap(traj[:, thetas], axis=0)
    a, b = out[:-1], out[1:]
    dense = (a[:, None, :] + s[None, :, None] * (b - a)[:, None, :]).reshape(-1, traj.shape[1])
    return np.vstack([dense, out[-1:]])


def frame_indices(n_rows: int, max_frames: int = MAX_FRAMES) -> np.ndarray:
    """Rows shown as frames: all of them, or ``max_frames`` evenly spaced ones, first and last included."""
    if n_rows < 1 or max_frames < 2:
        raise HydrotheoryError(f"a movie needs at least one row and max_frames >= 2, got {n_rows} rows, "
                               f"max_frames {max_frames}")
    if n_rows <= max_frames:
        return np.arange(n_rows)
    return np.round(np.linspace(0, n_rows - 1, max_frames)).astype(np.int64)


def check_trajectory(traj) -> np.ndarray:
    """The trajectory as a float array, refused with one line unless it is a finite pair game."""
    traj = np.asarray(traj, dtype=float)
    if traj.ndim != 2 or traj.shape[1] != len(TRAJECTORY_COLUMNS):
        raise HydrotheoryError(f"a movie needs a trajectory of one pursuer and one evader "
                               f"({len(TRAJECTORY_COLUMNS)} columns {','.join(TRAJECTORY_COLUMNS)}), "
                               f"got shape {traj.shape}")
    if len(traj) == 0:
        raise HydrotheoryError("the trajectory has no rows")
    if not np.isfinite(traj).all():
        raise HydrotheoryError("the trajectory holds non-finite values")
    return traj


def movie_format(path) -> tuple[Path, str, str]:
    """``(path written, "mp4" or "gif", note)`` for a requested ``path``: MP4 falls back to a GIF beside
    it when ffmpeg is not on the path, and ``note`` says so (empty otherwise)."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        raise HydrotheoryError(f"{str(path)!r}: a movie file ends in {' or '.join(SUFFIXES)}")
    if suffix == ".gif":
        return path, "gif", ""
    if animation.FFMpegWriter.isAvailable():
        return path, "mp4", ""
    gif = path.with_suffix(".gif")
    return gif, "gif", f"ffmpeg is not on the path: writing an animated GIF {gif} instead of {path}"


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


def _view(coords, frame, params, half_width):
    """(x limits, y limits): square, around the origin in a body frame, around the game in the lab."""
    pts = np.concatenate([coords["pursuer"][:, :2], coords["evader"][:, :2]])
    if frame == "lab":
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        centre = 0.5 * (lo + hi)
        h = half_width or 0.55 * max(float((hi - lo).max()), 6.0 * params.Rc)
        return (centre[0] - h, centre[0] + h), (centre[1] - h, centre[1] + h)
    h = half_width or 1.1 * max(float(np.abs(pts).max()), 3.0 * params.Rc)
    return (-h, h), (-h, h)


def _strength(params, who):
    D = getattr(params, who).D
    return D if D != 0 else None


def _background(ax, params, source, extent, view, colour=True):
    """Stream lines (Eq. A5) over the vorticity (Eq. A7) of ``source``'s dipole, drawn in its body frame
    (at the origin, heading up) on a grid of half-width ``extent``; returns the artists to carry.

    The colour scale is logarithmic down to a tenth of the vorticity 2|D|/r^2 at ``r = view`` (half the
    view's side), so the four lobes show across the whole picture.  ``colour=False`` draws the stream
    lines alone (a field carried across a GIF's frames would otherwise change every pixel of every frame).
    """
    D = _strength(params, source)
    if D is None:
        return []
    X, Y, U, V, W = dipole_flow_grid(D, theta=0.5 * np.pi, half_width=extent, n=121, r_min=0.5 * params.Rc)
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

    def __init__(self, traj, params, spec: MovieSpec, dpi: int = MOVIE_DPI):
        self.traj, self.params, self.spec = traj, params, spec
        self.coords = frame_coordinates(traj, spec.frame)
        self.trails = frame_coordinates(between_decisions(traj), spec.frame)   # rows k * TRAIL_SUBSTEPS
        self.source = spec.source()
        self.carried = self.source is not None and self.source != spec.frame
        with style.apply_style():
            self.fig = style.figure(SIZE_IN, aspect=1.0, dpi=dpi)
            ax = self.ax = self.fig.add_axes((0.02, 0.02, 0.96, 0.96))
            xl, yl = _view(self.coords, spec.frame, params, spec.half_width)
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
            if self.source is not None:   # a carried field must cover the view wherever its source is
                reach = 2.0 * math.sqrt(2.0) * h if self.carried else 1.02 * h
                self.field = _background(ax, params, self.source, reach, h, colour=not self.carried)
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
            Q = self.trails[who][k0 * TRAIL_SUBSTEPS:k * TRAIL_SUBSTEPS + 1]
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
        row = self.traj[k]
        self.clock.set_text(f"t = {row[_COL['t']]:7.2f}\nR = {row[_COL['R']]:7.4f}")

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


def _palette_source(last_frame) -> Image.Image:
    """The last frame (both trails whole) above a band of the swimmers' colours, so that the shared
    palette keeps them however few pixels they cover."""
    w = last_frame.shape[1]
    band = np.zeros((16, w, 3), dtype=np.uint8)
    for i, color in enumerate((style.PURSUER, style.EVADER)):
        band[:, i * w // 2:(i + 1) * w // 2] = np.round(255 * np.array(to_rgb(color)))
    return Image.fromarray(np.concatenate([last_frame, band]))


def _gif_bytes(frames, last_frame, fps: int) -> bytes:
    """Animated GIF with one shared palette (:func:`_palette_source`), so that every frame keeps the
    swimmers' colours and pillow stores only what changes from one frame to the next."""
    palette = _palette_source(last_frame).quantize(colors=128, method=Image.Quantize.MEDIANCUT,
                                                   dither=Image.Dither.NONE)
    images = [Image.fromarray(rgb).quantize(palette=palette, dither=Image.Dither.NONE) for rgb in frames]
    buf = io.BytesIO()
    images[0].save(buf, format="GIF", save_all=True, append_images=images[1:], duration=round(1000 / fps),
                   loop=0)
    return buf.getvalue()


def _mp4_bytes(frames, fps: int) -> bytes:
    """H.264 MP4: raw RGB frames piped into the ffmpeg that matplotlib's writer uses (its command line),
    written in a scratch folder and read back whole."""
    frames = iter(frames)
    first = next(frames)
    h, w = first.shape[:2]
    with tempfile.TemporaryDirectory(prefix="hydrotheory-movie-") as tmp:
        path = os.path.join(tmp, "movie.mp4")
        cmd = [str(animation.FFMpegWriter.bin_path()), "-y", "-loglevel", "error", "-f", "rawvideo",
               "-vcodec", "rawvideo", "-s", f"{w}x{h}", "-pix_fmt", "rgb24", "-framerate", str(fps), "-i", "pipe:",
               "-vcodec", "libx264", "-pix_fmt", "yuv420p", "-crf", "23", "-movflags", "+faststart", path]
        with subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
                              stderr=subprocess.PIPE) as proc:
            try:
                for rgb in itertools.chain([first], frames):
                    proc.stdin.write(rgb.tobytes())
                proc.stdin.close()
            except BrokenPipeError:
                pass
            err = proc.stderr.read().decode(errors="replace").strip()
            if proc.wait() != 0:
                raise HydrotheoryError(f"ffmpeg failed to write the movie: {err.splitlines()[-1] if err else proc.returncode}")
        return Path(path).read_bytes()


def write_movie(traj, params, out, spec: MovieSpec = MovieSpec()) -> dict:
    """Animate ``traj`` into ``out`` (.mp4 or .gif, see :func:`movie_format`), atomically.

    Returns ``{"path", "format", "frames", "bytes", "note"}``; ``note`` says when an MP4 became a GIF.
    """
    spec.validate()
    traj = check_trajectory(traj)
    path, kind, note = movie_format(out)
    rows = frame_indices(len(traj), spec.max_frames)
    scene = _Scene(traj, params, spec)
    try:
        frames = (scene.rgb(int(k)) for k in rows)
        if kind == "gif":
            data = _gif_bytes(frames, scene.rgb(int(rows[-1])), spec.fps)
        else:
            data = _mp4_bytes(frames, spec.fps)
    finally:
        scene.close()
    atomic_write_bytes(path, data)
    return {"path": str(path), "format": kind, "frames": len(rows), "bytes": len(data), "note": note}


def write_still(traj, params, out, row: int, spec: MovieSpec = MovieSpec()) -> str:
    """One frame of the movie (row ``row`` of ``traj``) as a PNG at the figures' resolution."""
    spec.validate()
    traj = check_trajectory(traj)
    if not -len(traj) <= row < len(traj):
        raise HydrotheoryError(f"row {row} outside the trajectory's {len(traj)} rows")
    scene = _Scene(traj, params, spec, dpi=style.DPI)
    try:
        scene.show(row % len(traj))
        buf = io.BytesIO()
        scene.fig.savefig(buf, format="png", dpi=style.DPI, metadata={"Software": None})
    finally:
        scene.close()
    atomic_write_bytes(out, buf.getvalue())
    return str(out)


# -- the paper's supplementary movies --------------------------------------------------------------
#: Movies 1-3: (stem, Fig. 2 panels that show it, best first, frame of reference, what it shows).
PAPER_MOVIES = (
    ("movie1_defense", ("h",), "evader", "hydrodynamic defense, in the evader's frame (Sec. IV.B)"),
    ("movie2_answer_to_defense", ("e", "f"), "evader",
     "the pursuer's countermoves to the defense, in the evader's frame (Sec. IV.C)"),
    ("movie3_evader_induced_switch", ("k",), "lab",
     "linear escapes and turns making the pursuer switch between mirroring and tailgating (Sec. IV.C)"),
)


def _still_row(traj) -> int:
    """The still shows the closest approach (the defense's hover, the switch's encounter)."""
    return int(np.argmin(traj[:, _COL["R"]]))


def paper_movies(out_dir, picks: dict, params, *, suffix: str = ".mp4", max_frames: int = MAX_FRAMES,
                 fps: int = FPS) -> dict:
    """Movies 1-3 and a still PNG each from the Fig. 2 gallery ``picks``.

    ``picks`` maps a panel letter to ``(summary, trajectory)`` or None, as
    :func:`hydrotheory.reproduce.runs.gallery_from_runs` returns.  Writes ``out_dir/<stem>.mp4`` (a
    ``.gif`` when ffmpeg is missing or ``suffix=".gif"``) and ``out_dir/<stem>.png``.  Returns
    ``{stem: {"path", "format", "frames", "bytes", "note", "still", "episode"}}``, or
    ``{stem: None}`` for a movie whose panels are all empty.
    """
    out_dir = Path(out_dir)
    done = {}
    said = False
    for stem, letters, frame, what in PAPER_MOVIES:
        pick = next((picks[k] for k in letters if picks.get(k) is not None), None)
        if pick is None:
            done[stem] = None
            continue
        summary, traj = pick
        label = summary.caption() if hasattr(summary, "caption") else str(summary)
        spec = MovieSpec(frame=frame, max_frames=max_frames, fps=fps, title=label)
        info = write_movie(traj, params, out_dir / f"{stem}{suffix}", spec)
        if info["note"] and not said:
            print(f"movies: {info['note']}", file=sys.stderr)
            said = True
        info["still"] = write_still(traj, params, out_dir / f"{stem}.png", _still_row(np.asarray(traj)), spec)
        info["episode"] = label
        info["shows"] = what
        done[stem] = info
    return done
