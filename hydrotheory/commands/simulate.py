"""``hydrotheory simulate``: one game from a given start, or many from random starts.

Its options, and the checks of their values that ``run`` relies on:
:mod:`hydrotheory.commands.parsers.simulate` (the command line runs them before importing this
module).
"""
from __future__ import annotations

import argparse
import math

import numpy as np
import pandas as pd

from hydrotheory.agents.policies import parse_policy
from hydrotheory.commands._common import check_output_file, default_workers, params_from_args
from hydrotheory.commands.warm import labels_aside
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.io import atomic_write_text
from hydrotheory.core.stats import mean_sem
from hydrotheory.sim.game import play_episode, play_episodes, trajectory_columns
from hydrotheory.sim.recognisers import LABELS
from hydrotheory.sim.starts import check_finite_end, check_start

#: Bounds of an explicit start: positions within 1e6 R0 of the origin, headings within 1e6 rad,
#: so that the game stays far from overflow (and a start is a place, not a numerical accident).
MAX_POSITION_OVER_R0 = 1e6
MAX_HEADING = 1e6


def _parse_init(text: str, params):
    """The 3 N numbers of --init (x, y, theta per swimmer, pursuers first), finite and within bounds,
    a place in the fluid with every two swimmers Rc apart (:func:`hydrotheory.sim.starts.check_start`)."""
    g = params.game
    n = g.n_pursuers + g.n_evaders
    what = ("six numbers XP,YP,THETA_P,XE,YE,THETA_E" if n == 2 else
            f"{3 * n} numbers (x, y, theta for each of {g.n_pursuers} pursuers, then {g.n_evaders} evaders)")
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise HydrotheoryError(f"--init expects {what}, got {text!r}") from None
    if len(values) != 3 * n or not all(math.isfinite(v) for v in values):
        raise HydrotheoryError(f"--init expects {what}, finite, got {len(values)} values: {text!r}")
    st = np.array(values).reshape(n, 3)
    far = MAX_POSITION_OVER_R0 * g.R0
    if np.abs(st[:, :2]).max() > far:
        raise HydrotheoryError(f"--init: positions must lie in [-{far:g}, {far:g}] (1e6 R0), got {text!r}")
    if np.abs(st[:, 2]).max() > MAX_HEADING:
        raise HydrotheoryError(f"--init: headings must lie in [-{MAX_HEADING:g}, {MAX_HEADING:g}] rad, got {text!r}")
    check_start(params, st)
    return values


def _check(args, params):
    """The start and the output location, before any game is played (the rest:
    :func:`hydrotheory.commands.parsers.simulate.check`); returns the initial state or None."""
    if args.init is not None:
        init = _parse_init(args.init, params)
        if args.trajectory:
            check_output_file(args.trajectory, "--trajectory")
        return init
    if args.out:
        check_output_file(args.out, "--out")
    return None


def run(args: argparse.Namespace) -> int:
    params = params_from_args(args)
    init = _check(args, params)
    pursuer = parse_policy(args.pursuer, "pursuer", args.allow_role_swap, params)
    evader = parse_policy(args.evader, "evader", args.allow_role_swap, params)
    if init is not None:
        return _one_game(params, pursuer, evader, init, args)
    g = params.game
    aside = labels_aside() if g.n_pursuers == g.n_evaders == 1 else None   # a first run: the pair's
    try:                                                                   # labels compile beside the game
        return _many_games(params, pursuer, evader, args)
    finally:
        if aside is not None:
            aside.terminate()
            aside.wait()


def _one_game(params, pursuer, evader, init, args) -> int:
    res = play_episode(params, pursuer, evader, seed=args.seed, init=init, trajectory=bool(args.trajectory))
    check_finite_end(res.final_state, params.game.n_pursuers, params.game.n_evaders, res.T, res.trajectory)
    print(f"T = {res.T} decisions, T/Tmax = {res.T_over_Tmax:.6f}, "
          f"{'captured' if res.captured else 'not captured (evader wins)'}")
    if args.trajectory:
        df = pd.DataFrame(res.trajectory, columns=list(trajectory_columns(params.game.n_pursuers,
                                                                          params.game.n_evaders)))
        for col in [c for c in df.columns if c.startswith("action_")]:
            df[col] = df[col].astype(int)
        atomic_write_text(args.trajectory, df.to_csv(index=False, float_format="%.17g"))
    return 0


def _many_games(params, pursuer, evader, args) -> int:
    workers = args.workers or default_workers()
    T, cap, bits = play_episodes(params, pursuer, evader, args.episodes, seed=args.seed, workers=workers,
                                 progress=True, labels=True)
    x = T / params.max_decisions
    mean, sem = mean_sem(x)
    print(f"{args.episodes} games: mean T/Tmax = {mean:.4f} +- {sem:.4f} (sem), "
          f"capture fraction {cap.mean():.4f}")
    flags = {name: (bits >> b) & 1 == 1 for b, name in enumerate(LABELS)}
    if bits.min(initial=0) >= 0:          # teams are not labelled
        print("strategy labels, share of games: " + ", ".join(f"{k} {v.mean():.3f}" for k, v in flags.items()))
    if args.out:
        df = pd.DataFrame({"episode": np.arange(args.episodes), "seed": args.seed, "T": T,
                           "T_over_Tmax": x, "captured": cap, "labels": bits,
                           **{k: np.where(bits < 0, None, v) for k, v in flags.items()}})
        atomic_write_text(args.out, df.to_csv(index=False, float_format="%.17g"))
    return 0
