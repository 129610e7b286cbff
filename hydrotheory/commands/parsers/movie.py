"""``hydrotheory movie``: its options, and the checks of the movie's own settings."""
from __future__ import annotations

import math

from hydrotheory.commands.parsers.common import add_param_options, check_int
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.movie_options import FIELDS, FPS, FRAMES, MAX_FRAMES

MAX_MOVIE_FRAMES = 10_000


def register(sub):
    p = sub.add_parser(
        "movie", help="animate a game (trajectory CSV/NPZ, or an episode of a training run)",
        description="Animate a game: both swimmers with trails over a dipole's flow, time and R on screen. "
                    "SOURCE: a trajectory .csv (simulate --trajectory), a trajectory .npz, or a training run "
                    "directory. Writes FILE.mp4 (ffmpeg) or FILE.gif (pillow; also when ffmpeg is missing).")
    p.add_argument("source", metavar="RUN_OR_TRAJECTORY", help="a run directory (runK/) or a trajectory CSV of simulate --trajectory")
    p.add_argument("--episode", type=int, metavar="N",
                   help="episode to show (run directory: required; a CSV holds episode 0 only)")
    p.add_argument("--phase", type=int, metavar="P", help="run directory: the phase (1-based) of the episode")
    p.add_argument("--replay", type=int, metavar="SEED",
                   help="run directory: play episode N of root seed SEED anew with the phase-P policies")
    p.add_argument("--frame", default="lab", metavar="|".join(FRAMES),
                   help="frame of reference (evader: the evader at the origin heading up, as movie 1)")
    p.add_argument("--field", default="auto", metavar="|".join(FIELDS),
                   help="whose flow is the background (auto: the frame's own swimmer, the evader in the lab)")
    p.add_argument("--frames", type=int, default=MAX_FRAMES, metavar="N",
                   help=f"at most N frames, rows subsampled evenly (default {MAX_FRAMES})")
    p.add_argument("--fps", type=int, default=FPS, help=f"frames per second (default {FPS})")
    p.add_argument("--half-width", type=float, metavar="L", help="half the side of the view (default: fit the game)")
    p.add_argument("--trail", type=int, metavar="K", help="trails of the last K decision times (default: all)")
    p.add_argument("--out", required=True, metavar="FILE.mp4|FILE.gif",
                   help="the movie (MP4 needs ffmpeg; without it a GIF of the same name is written)")
    add_param_options(p)
    return p


def check(args) -> None:
    """Frame, field, frames, speed, trail and view; the source and the output are checked by the command."""
    if args.frame not in FRAMES:
        raise HydrotheoryError(f"--frame must be one of {', '.join(FRAMES)}, got {args.frame!r}")
    if args.field not in FIELDS:
        raise HydrotheoryError(f"--field must be one of {', '.join(FIELDS)}, got {args.field!r}")
    check_int("--frames", args.frames, 2, MAX_MOVIE_FRAMES)
    check_int("--fps", args.fps, 1, 120)
    if args.trail is not None:
        check_int("--trail", args.trail, 1, 10**9)
    if args.half_width is not None and not (math.isfinite(args.half_width) and args.half_width > 0):
        raise HydrotheoryError(f"--half-width must be a positive number, got {args.half_width!r}")
