"""``hydrotheory simulate``: its options, and the checks that need no parameters."""
from __future__ import annotations

from hydrotheory.commands.parsers.common import (MAX_EPISODES, add_param_options, add_role_swap_option, check_int,
                                                 check_seed, check_workers)
from hydrotheory.core.errors import HydrotheoryError


def register(sub):
    p = sub.add_parser(
        "simulate", help="play games between two policies",
        description="Play one game (--init) or many (--episodes). KIND is random, straight, "
                    "actions:SEQ (comma-separated 0,+,-; last repeated), pure-pursuit:N_P, mirroring or tailgating (the "
                    "full-information controllers of Appendix C), cue (a pursuer holding them from the strain cue "
                    "alone), or a policy .npz file.")
    p.add_argument("--pursuer", required=True, metavar="KIND", help="the pursuer's policy (a KIND above)")
    p.add_argument("--evader", required=True, metavar="KIND", help="the evader's policy (a KIND above)")
    p.add_argument("--init", metavar="XP,YP,THETA_P,XE,YE,THETA_E",
                   help="explicit initial state: x, y, theta per swimmer, pursuers first (teams: 3 numbers each)")
    p.add_argument("--trajectory", metavar="FILE.csv", help="with --init: write the trajectory")
    p.add_argument("--episodes", type=int, metavar="N", help="number of games from random starts")
    p.add_argument("--seed", type=int, default=0, help="root seed of the starts and the policies' draws")
    p.add_argument("--out", metavar="FILE.csv", help="with --episodes: one row per game")
    p.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    add_role_swap_option(p)
    add_param_options(p)
    return p


def check(args) -> None:
    """One of --init / --episodes, and the options that go with it; the start itself and the output
    files are checked by the command, with the parameters."""
    if (args.init is None) == (args.episodes is None):
        raise HydrotheoryError("give exactly one of --init (one game) or --episodes N (many games)")
    check_seed(args.seed)
    check_workers(args.workers)
    if args.init is not None:
        if args.out:
            raise HydrotheoryError("--out goes with --episodes; use --trajectory with --init")
        return
    check_int("--episodes", args.episodes, 1, MAX_EPISODES)
    if args.trajectory:
        raise HydrotheoryError("--trajectory goes with --init")
