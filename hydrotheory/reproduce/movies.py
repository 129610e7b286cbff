"""Movie files of a game, and the paper's supplementary movies 1-3 from the Fig. 2 gallery.

Three parts meet here, each in its own layer: the movie's data
(:func:`hydrotheory.analysis.movie_frames.movie_data`: poses in the frame of reference, trails,
view, background flow), its drawing (:func:`hydrotheory.figures.movie.movie_frames`: RGB frames)
and its encoding (:mod:`hydrotheory.core.media`: MP4 through ffmpeg when it is on the path, else an
animated GIF through pillow).  :func:`write_movie` joins them and writes the file atomically;
:func:`paper_movies` renders movies 1-3 from the gallery picks, with a still PNG of each.
"""
from __future__ import annotations

import sys
from pathlib import Path

from hydrotheory.analysis.movie_frames import check_trajectory, frame_indices, movie_data, still_row
from hydrotheory.core.io import atomic_write_bytes
from hydrotheory.core.media import gif_bytes, movie_format, mp4_bytes
from hydrotheory.core.movie_options import FPS, MAX_FRAMES
from hydrotheory.figures.movie import SWIMMER_RGB, MovieSpec, movie_frames, still_png

__all__ = ["PAPER_MOVIES", "write_movie", "write_still", "paper_movies"]


def _data(traj, params, spec: MovieSpec) -> dict:
    spec.validate()
    return movie_data(check_trajectory(traj), params, spec.frame, spec.source(), spec.half_width)


def write_movie(traj, params, out, spec: MovieSpec = MovieSpec()) -> dict:
    """Animate ``traj`` into ``out`` (.mp4 or .gif, see :func:`hydrotheory.core.media.movie_format`), atomically.

    Returns ``{"path", "format", "frames", "bytes", "note"}``; ``note`` says when an MP4 became a GIF.
    """
    spec.validate()
    traj = check_trajectory(traj)
    path, kind, note = movie_format(out)
    rows = frame_indices(len(traj), spec.max_frames)
    data = _data(traj, params, spec)
    if kind == "gif":
        frames = movie_frames(data, params, spec, rows, last_first=True)
        payload = gif_bytes(frames, next(frames), spec.fps, SWIMMER_RGB)
    else:
        payload = mp4_bytes(movie_frames(data, params, spec, rows), spec.fps)
    atomic_write_bytes(path, payload)
    return {"path": str(path), "format": kind, "frames": len(rows), "bytes": len(payload), "note": note}


def write_still(traj, params, out, row: int, spec: MovieSpec = MovieSpec()) -> str:
    """One frame of the movie (row ``row`` of ``traj``) as a PNG at the figures' resolution."""
    atomic_write_bytes(out, still_png(_data(traj, params, spec), params, spec, row))
    return str(out)


#: Movies 1-3: (stem, Fig. 2 panels that show it, best first, frame of reference, what it shows).
PAPER_MOVIES = (
    ("movie1_defense", ("h",), "evader", "hydrodynamic defense, in the evader's frame (Sec. IV.B)"),
    ("movie2_answer_to_defense", ("e", "f"), "evader",
     "the pursuer's countermoves to the defense, in the evader's frame (Sec. IV.C)"),
    ("movie3_evader_induced_switch", ("k",), "lab",
     "linear escapes and turns making the pursuer switch between mirroring and tailgating (Sec. IV.C)"),
)


def paper_movies(out_dir, picks: dict, params, *, suffix: str = ".mp4", max_frames: int = MAX_FRAMES,
                 fps: int = FPS) -> dict:
    """Movies 1-3 and a still PNG each from the Fig. 2 gallery ``picks``.

    ``picks`` maps a panel letter to ``(summary, trajectory)`` or None, as
    :func:`hydrotheory.reproduce.runs.gallery_from_runs` returns.  Writes ``out_dir/<stem>.mp4`` (a
    ``.gif`` when ffmpeg is missing or ``suffix=".gif"``) and ``out_dir/<stem>.png``; the still shows the
    closest approach (:func:`hydrotheory.analysis.movie_frames.still_row`).  Returns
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
        info["still"] = write_still(traj, params, out_dir / f"{stem}.png", still_row(traj), spec)
        info["episode"] = label
        info["shows"] = what
        done[stem] = info
    return done
