"""``hydrotheory simulate``: one game from a given start, or many from random starts."""
from __future__ import annotations

import argparse

from hydrotheory.commands._common import add_param_options, check_output_path, default_workers, params_from_args
from hydrotheory.core.errors import HydrotheoryError
import math
import numpy as np
from hydrotheory.agents.policies import parse_policy
from hydrotheory.sim.game import TRAJECTORY_COLUMNS, play_episode
from hydrotheory.core.io import atomic_write_text
import pandas as pd
from hydrotheory.sim.game import play_episodes
from hydrotheory.core.stats import mean_sem


def register(sub) -> None:
    p = sub.add_parser(
        "simulate", help="play games between two policies",
        description="Play one game (--init) or many (--episodes). KIND is random, straight, "
                    "actions:SEQ (comma-separated 0,+,-; last repeated), pure-pursuit:N_P, or a policy .npz file.")
    p.add_argument("--pursuer", required=True, metavar="KIND")
    p.add_argument("--evader", required=True, metavar="KIND")
    p.add_argument("--init", metavar="XP,YP,THETA_P,XE,YE,THETA_E", help="explicit initial state")
    p.add_argument("--trajectory", metavar="FILE.csv", help="with --init: write the trajectory")
    p.add_argument("--episodes", type=int, metavar="N", help="number of games from random starts")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", metavar="FILE.csv", help="with --episodes: one row per game")
    p.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    add_param_options(p)
    p.set_defaults(func=run)


def _parse_init(text: str):

    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise HydrotheoryError(f"--init expects six numbers XP,YP,THETA_P,XE,YE,THETA_E, got {text!r}") from None
    if len(values) != 6 or not all(math.isfinite(v) for v in values):
        raise HydrotheoryError(f"--init expects six finite numbers XP,YP,THETA_P,XE,YE,THETA_E, got {text!r}")
    return values


def run(args: argparse.Namespace) -> int:



    params = params_from_args(args)
    pursuer, evader = parse_policy(args.pursuer), parse_policy(args.evader)
    if (args.init is None) == (args.episodes is None):
        raise HydrotheoryError("give exactly one of --init (one game) or --episodes N (many games)")
    if args.init is not None:
        if args.out:
            raise HydrotheoryError("--out goes with --episodes; use --trajectory with --init")
        init = _parse_init(args.init)
        if math.hypot(init[3] - init[0], init[4] - init[1]) <= params.Rc:
            raise HydrotheoryError(f"--init: the agents start within the capture radius Rc = {params.Rc:g}")
        if args.trajectory:
            check_output_path(args.trajectory)
        return _one_game(params, pursuer, evader, init, args)
    if args.episodes < 1:
        raise HydrotheoryError(f"--episodes must be >= 1, got {args.episodes}")
    if args.trajectory:
        raise HydrotheoryError("--trajectory goes with --init")
    if args.out:
        check_output_path(args.out)
    return _many_games(params, pursuer, evader, args)


def _one_game(params, pursuer, evader, init, args) -> int:

    res = play_episode(params, pursuer, evader, seed=args.seed, init=init, trajectory=bool(args.trajectory))
    print(f"T = {res.T} decisions, T/Tmax = {res.T_over_Tmax:.6f}, "
          f"{'captured' if res.captured else 'not captured (evader wins)'}")
    if args.trajectory:

        df = pd.DataFrame(res.trajectory, columns=list(TRAJECTORY_COLUMNS))
        df["action_p"] = df["action_p"].astype(int)
        df["action_e"] = df["action_e"].astype(int)
        atomic_write_text(args.trajectory, df.to_csv(index=False, float_format="%.17g"))
    return 0


def _many_games(params, pursuer, evader, args) -> int:


    workers = args.workers or default_workers()
    T, cap = play_episodes(params, pursuer, evader, args.episodes, seed=args.seed, workers=workers,
                           progress=True)
    x = T / params.max_decisions
    mean, sem = mean_sem(x)
    print(f"{args.episodes} games: mean T/Tmax = {mean:.4f} +- {sem:.4f} (sem), "
          f"capture fraction {cap.mean():.4f}")
    if args.out:
        df = pd.DataFrame({"episode": np.arange(args.episodes), "seed": args.seed, "T": T,
                           "T_over_Tmax": x, "captured": cap})
        atomic_write_text(args.out, df.to_csv(index=False, float_format="%.17g"))
    return 0
