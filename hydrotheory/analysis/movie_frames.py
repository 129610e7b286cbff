r"""The data of a movie of a game: both swimmers' poses in a frame of reference, their trails, the view
and the background flow (the paper's supplementary movies 1-3, Sec. IV.B and IV.C).

A movie is drawn from a trajectory (rows of :data:`hydrotheory.sim.game.TRAJECTORY_COLUMNS`) in one
of three frames of reference: ``"lab"``, the fixed frame of Eqs. (1)-(2); ``"evader"``, the evader's
body frame (:func:`hydrotheory.physics.geometry.body_frame`: the evader at the origin heading up),
as movie 1 shows the pursuer's trajectory "in the frame of reference of the evader"; ``"pursuer"``,
the same with the pursuer at the origin.  Each row is mapped with the pose of the frame's swimmer at
that row, so a trail in a body frame is the path of the other swimmer as that swimmer saw it.
Between two stored rows the frame's swimmer turns, so a trail is computed through
:data:`TRAIL_SUBSTEPS` points per decision time (:func:`between_decisions`), one continuous curve
rather than a fan of chords.

The background is one swimmer's dipole flow, Eqs. (A5) and (A7), evaluated once on a grid in its
source's body frame (:func:`hydrotheory.physics.fields.dipole_flow_grid`); the drawing carries it with
the source.  Everything here is computed before any drawing: :mod:`hydrotheory.figures.movie` only
draws :func:`movie_data`.
"""
from __future__ import annotations

import math

import numpy as np

from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.movie_options import FRAMES, MAX_FRAMES
from hydrotheory.physics.flows import FLOW_MODELS
from hydrotheory.physics.fields import dipole_flow_grid
from hydrotheory.physics.geometry import body_frame
from hydrotheory.sim.game import TRAJECTORY_COLUMNS

__all__ = ["TRAIL_SUBSTEPS", "frame_coordinates", "between_decisions", "frame_indices",
           "check_trajectory", "view_limits", "movie_data", "still_row"]

#: Points of a trail per decision time: a body frame turns with its swimmer between two stored rows,
#: so a trail drawn through the rows alone would be a fan of chords.
TRAIL_SUBSTEPS = 8

_COL = {name: i for i, name in enumerate(TRAJECTORY_COLUMNS)}
_POSE = {"pursuer": ("x_p", "y_p", "theta_p"), "evader": ("x_e", "y_e", "theta_e")}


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


def view_limits(coords, frame, params, half_width):
    """(x limits, y limits): square, around the origin in a body frame, around the game in the lab."""
    pts = np.concatenate([coords["pursuer"][:, :2], coords["evader"][:, :2]])
    if frame == "lab":
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        centre = 0.5 * (lo + hi)
        h = half_width or 0.55 * max(float((hi - lo).max()), 6.0 * params.Rc)
        return (centre[0] - h, centre[0] + h), (centre[1] - h, centre[1] + h)
    h = half_width or 1.1 * max(float(np.abs(pts).max()), 3.0 * params.Rc)
    return (-h, h), (-h, h)


def _field(params, source, frame, h):
    """``source``'s dipole flow in its body frame (at the origin, heading up) on a grid that covers a view
    of half-width ``h`` wherever the source is: (X, Y, U, V, W), or None without a flow to show."""
    if source is None or getattr(params, source).D == 0:
        return None
    reach = 2.0 * math.sqrt(2.0) * h if source != frame else 1.02 * h
    swimmer = getattr(params, source)
    return dipole_flow_grid(swimmer.D, theta=0.5 * np.pi, half_width=reach, n=121, r_min=0.5 * params.Rc,
                            kind=FLOW_MODELS[swimmer.flow])


def movie_data(traj, params, frame: str, source: str | None, half_width: float | None = None) -> dict:
    """Everything a movie of ``traj`` draws in ``frame`` with ``source``'s flow behind it (None: none).

    ``{"coords": poses of both swimmers per row, "trails": the same every 1/TRAIL_SUBSTEPS decision,
    "t", "R": per row, "view": (x limits, y limits), "field": (X, Y, U, V, W) or None,
    "substeps": TRAIL_SUBSTEPS}``.
    """
    traj = check_trajectory(traj)
    coords = frame_coordinates(traj, frame)
    view = view_limits(coords, frame, params, half_width)
    h = 0.5 * (view[0][1] - view[0][0])
    return {"coords": coords, "trails": frame_coordinates(between_decisions(traj), frame),
            "t": traj[:, _COL["t"]], "R": traj[:, _COL["R"]], "view": view,
            "field": _field(params, source, frame, h), "substeps": TRAIL_SUBSTEPS}


def still_row(traj) -> int:
    """The row a movie's still shows: the closest approach (the defense's hover, the switch's encounter)."""
    return int(np.argmin(np.asarray(traj)[:, _COL["R"]]))
