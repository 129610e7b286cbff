"""Movie files from frames: MP4 through ffmpeg where it is on the path, else an animated GIF.

The frames come in as (H, W, 3) uint8 arrays (drawn by :mod:`hydrotheory.figures.movie`); this
module only encodes them, so that a drawing module never starts a process and an encoder never
draws.  The bytes come back whole: the caller writes them atomically.
"""
from __future__ import annotations

import io
import itertools
import os
import subprocess
import tempfile
from pathlib import Path

import numpy as np
from matplotlib import animation
from PIL import Image

from hydrotheory.core.errors import HydrotheoryError

__all__ = ["SUFFIXES", "movie_format", "gif_bytes", "mp4_bytes"]

#: Movie file types: MP4 needs ffmpeg on the path, GIF is written with pillow.
SUFFIXES = (".mp4", ".gif")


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


def _palette_source(last_frame, keep) -> Image.Image:
    """The last frame (every trail whole) above a band of the colours ``keep`` (RGB in [0, 1]), so that
    the shared palette keeps them however few pixels they cover."""
    w = last_frame.shape[1]
    band = np.zeros((16, w, 3), dtype=np.uint8)
    for i, color in enumerate(keep):
        band[:, i * w // len(keep):(i + 1) * w // len(keep)] = np.round(255 * np.array(color))
    return Image.fromarray(np.concatenate([last_frame, band]))


def gif_bytes(frames, last_frame, fps: int, keep) -> bytes:
    """Animated GIF with one shared palette (:func:`_palette_source`), so that every frame keeps the
    colours ``keep`` and pillow stores only what changes from one frame to the next."""
    palette = _palette_source(last_frame, keep).quantize(colors=128, method=Image.Quantize.MEDIANCUT,
                                                         dither=Image.Dither.NONE)
    images = [Image.fromarray(rgb).quantize(palette=palette, dither=Image.Dither.NONE) for rgb in frames]
    buf = io.BytesIO()
    images[0].save(buf, format="GIF", save_all=True, append_images=images[1:], duration=round(1000 / fps),
                   loop=0)
    return buf.getvalue()


def mp4_bytes(frames, fps: int) -> bytes:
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
