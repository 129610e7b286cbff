"""``hydrotheory movie``: animate a stored game, or replay one from a training run's policies.

SOURCE is one of

* a trajectory CSV written by ``hydrotheory simulate --init ... --trajectory`` (one game: episode 0);
* a trajectory ``.npz``: a run's ``trajectories/phaseNN_KKKKK.npz`` (``--episode KKKKK``) or an
  array stored under the name ``trajectory`` (episode 0);
* a training run directory (:mod:`hydrotheory.learning.runs`): its stored trajectory of
  ``--episode N`` (of ``--phase P`` when several phases stored that episode), or with
  ``--replay SEED`` a new game, episode N of root seed SEED, between the policies both agents
  had at the end of phase P.

Every input and the output location are checked before anything is drawn; the movie is written
to a temporary name and renamed (:func:`hydrotheory.reproduce.movies.write_movie`).

Its options, and the checks of their values that ``run`` relies on:
:mod:`hydrotheory.commands.parsers.movie` (the command line runs them before importing this
module).
"""
from __future__ import annotations

import argparse
import io
import sys
import zipfile
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd

from hydrotheory.agents.policies import load_policy
from hydrotheory.commands._common import check_int, check_output_file, check_seed, params_from_args
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.io import read_bytes
from hydrotheory.core.params import Params
from hydrotheory.analysis.movie_frames import check_trajectory
from hydrotheory.core.media import movie_format
from hydrotheory.figures.movie import MovieSpec
from hydrotheory.reproduce.movies import write_movie
from hydrotheory.learning.runs import TRAJECTORY_FORMAT, policy_path, read_manifest, trajectory_path
from hydrotheory.sim.game import TRAJECTORY_COLUMNS, play_episode


# -- sources ----------------------------------------------------------------------------------------
def _one_game(episode, what: str) -> None:
    if episode not in (None, 0):
        raise HydrotheoryError(f"--episode {episode} out of range: {what} holds one game (episode 0)")


def _from_csv(path: Path, episode) -> np.ndarray:
    data = read_bytes(path, "trajectory file")
    try:
        df = pd.read_csv(io.BytesIO(data))
    except (ValueError, pd.errors.ParserError, UnicodeDecodeError) as exc:
        raise HydrotheoryError(f"trajectory file {str(path)!r} is not a readable CSV ({exc})") from None
    if tuple(df.columns) != TRAJECTORY_COLUMNS:
        raise HydrotheoryError(f"trajectory file {str(path)!r}: a movie needs the columns of one pursuer and one "
                               f"evader, {','.join(TRAJECTORY_COLUMNS)}; got {','.join(map(str, df.columns))}")
    _one_game(episode, f"{path}")
    try:
        return check_trajectory(df.to_numpy(dtype=float))
    except ValueError:
        raise HydrotheoryError(f"trajectory file {str(path)!r} holds non-numeric values") from None


def _npz_arrays(path: Path) -> dict:
    data = read_bytes(path, "trajectory file")
    try:
        with np.load(io.BytesIO(data), allow_pickle=False) as z:
            return {k: z[k] for k in z.files}
    except (ValueError, OSError, EOFError, zipfile.BadZipFile) as exc:
        raise HydrotheoryError(f"trajectory file {str(path)!r} is not a readable .npz ({exc})") from None


def _from_npz(path: Path, episode) -> np.ndarray:
    z = _npz_arrays(path)
    if "trajectory" in z:
        _one_game(episode, f"{path}")
        return check_trajectory(z["trajectory"])
    try:
        if str(z["format"]) != TRAJECTORY_FORMAT:
            raise KeyError("format")
        episodes, off, rows = [int(e) for e in z["episodes"]], z["offsets"], z["rows"]
    except (KeyError, TypeError, ValueError):
        raise HydrotheoryError(f"{path}: neither a run's trajectory file nor an array named 'trajectory'") from None
    if episode is None and len(episodes) == 1:
        episode = episodes[0]
    if episode not in episodes:
        raise HydrotheoryError(f"--episode {episode} out of range: {path} stores episode(s) "
                               f"{', '.join(map(str, episodes))}")
    i = episodes.index(episode)
    return check_trajectory(np.asarray(rows[off[i]:off[i + 1]], dtype=float))


def _run_params(d: Path, manifest: dict, args) -> Params:
    if args.config or args.overrides:
        raise HydrotheoryError(f"{d} is a training run: it carries its own parameters (drop --config / --set)")
    return Params.from_dict(manifest["params"])


def _stored_phases(d: Path, episode: int, phases: int) -> list[int]:
    return [p for p in range(1, phases + 1) if trajectory_path(d, p, episode).is_file()]


def _check_run(d: Path, args):
    """(params, phase, episode) of a run directory's request, every bound checked."""
    manifest = read_manifest(d)
    params = _run_params(d, manifest, args)
    plan = manifest["plan"]
    phases, per_phase = plan["phases"], plan["episodes_per_phase"]
    if args.episode is None:
        raise HydrotheoryError(f"{d} is a training run: say which episode with --episode N (0-based, "
                               f"< {per_phase} within a phase)")
    if args.replay is not None:
        check_seed(args.replay, "--replay")
        if args.phase is None:
            raise HydrotheoryError("--replay plays the policies of one phase: say which with --phase P")
        check_int("--phase", args.phase, 1, phases)
        check_int("--episode", args.episode, 0, 2**63 - 1)
        for role in ("pursuer", "evader"):
            if not policy_path(d, args.phase, role).is_file():
                raise HydrotheoryError(f"{d}: no {role} policy for phase {args.phase} (phase not finished)")
        return params, args.phase, args.episode
    check_int("--episode", args.episode, 0, per_phase - 1)
    if args.phase is not None:
        check_int("--phase", args.phase, 1, phases)
        if not trajectory_path(d, args.phase, args.episode).is_file():
            raise HydrotheoryError(f"{d}: episode {args.episode} of phase {args.phase} was not stored "
                                   f"(stored: every {plan['trajectory_every']}th and the last "
                                   f"{plan['trajectory_last']} of a phase); --replay SEED plays a new game")
        return params, args.phase, args.episode
    found = _stored_phases(d, args.episode, phases)
    if not found:
        raise HydrotheoryError(f"{d}: no phase stored episode {args.episode} (stored: every "
                               f"{plan['trajectory_every']}th and the last {plan['trajectory_last']} of a phase)")
    if len(found) > 1:
        raise HydrotheoryError(f"{d}: episode {args.episode} is stored for phases {', '.join(map(str, found))}; "
                               f"choose one with --phase P")
    return params, found[0], args.episode


def _spec(args) -> MovieSpec:
    """The movie's settings (checked one by one in :func:`hydrotheory.commands.parsers.movie.check`)."""
    spec = MovieSpec(frame=args.frame, field=args.field, max_frames=args.frames, fps=args.fps,
                     half_width=args.half_width, trail=args.trail)
    spec.validate()
    return spec


def run(args: argparse.Namespace) -> int:
    spec = _spec(args)
    out, _, note = movie_format(args.out)          # suffix, and the GIF an MP4 falls back to
    check_output_file(out, "--out")
    src = Path(args.source)
    if not src.exists():
        raise HydrotheoryError(f"{args.source!r} does not exist (give a trajectory .csv or .npz, or a run directory)")
    if src.is_dir():
        params, phase, episode = _check_run(src, args)
        if args.replay is not None:
            pursuer = load_policy(policy_path(src, phase, "pursuer"))
            evader = load_policy(policy_path(src, phase, "evader"))
            traj = play_episode(params, pursuer, evader, seed=args.replay, episode=episode, trajectory=True).trajectory
            label = f"phase {phase} policies, seed {args.replay}, episode {episode}"
        else:
            traj = _from_npz(trajectory_path(src, phase, episode), episode)
            label = f"phase {phase}, episode {episode}"
    else:
        if args.phase is not None or args.replay is not None:
            raise HydrotheoryError("--phase and --replay go with a training run directory")
        suffix = src.suffix.lower()
        if suffix not in (".csv", ".npz"):
            raise HydrotheoryError(f"{args.source!r}: a trajectory file ends in .csv or .npz")
        params = params_from_args(args)
        traj = _from_csv(src, args.episode) if suffix == ".csv" else _from_npz(src, args.episode)
        label = src.name
    if note:
        print(f"hydrotheory movie: {note}", file=sys.stderr)
    info = write_movie(traj, params, out, replace(spec, title=label))
    print(f"wrote {info['path']}: {info['frames']} frames, {info['bytes'] / 1e6:.2f} MB ({info['format']})")
    return 0
