"""``hydrotheory baseline``: its options, and the checks that need no parameters."""
from __future__ import annotations

from hydrotheory.analysis.defaults import DEFAULT_EPISODES, DEFAULT_NP
from hydrotheory.commands.parsers.common import (MAX_EPISODES, add_param_options, add_role_swap_option, check_int,
                                                 check_seed, check_workers)

DEFAULT_NP_TEXT = ",".join(map(str, DEFAULT_NP))


def register(sub):
    p = sub.add_parser(
        "baseline", help="randomized pure-pursuit scan over the persistency N_p (Fig. 4)",
        description="Play the randomized pure pursuer against the uniform-random evader for each N_p "
                    "and write DIR/pure_pursuit_scan.csv (N_p, episodes, mean_T_over_Tmax, sem, "
                    "capture_fraction).")
    p.add_argument("--np", dest="n_p", default=DEFAULT_NP_TEXT, metavar="LIST",
                   help=f"comma-separated persistencies (default {DEFAULT_NP_TEXT})")
    p.add_argument("--episodes", type=int, default=DEFAULT_EPISODES, metavar="N",
                   help=f"games per N_p (default {DEFAULT_EPISODES})")
    p.add_argument("--seed", type=int, default=0, help="root seed of the games")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (created if needed)")
    p.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    p.add_argument("--learned", metavar="POLICY.npz",
                   help="also play this learned pursuer against the random evader (same seed) "
                        "and draw it on the figure")
    p.add_argument("--figure", action="store_true", help="also write DIR/fig4_pure_pursuit.pdf/.png")
    add_role_swap_option(p)
    add_param_options(p)
    return p


def check(args) -> None:
    """Games, seed and workers; the N_p list, the policy and the outputs are checked by the command."""
    check_int("--episodes", args.episodes, 1, MAX_EPISODES)
    check_seed(args.seed)
    check_workers(args.workers)
