"""``hydrotheory reproduce``: its options, and the checks that need no plan or parameters."""
from __future__ import annotations

from hydrotheory.commands.parsers.common import (MAX_EPISODES, add_param_options, check_int, check_seed,
                                                 check_workers)


def register(sub):
    p = sub.add_parser(
        "reproduce", help="regenerate every paper figure and table",
        description="Run whatever is missing (equation audit, pure-pursuit scan, training runs, "
                    "supplementary studies at small size) with the paper's parameters, caching data under --data keyed by a parameter hash, then render "
                    "Figs. 1-5, Table I, the equation audit and the extra figures into --out with a MANIFEST.json "
                    "and a README.md comparing with the paper's numbers.")
    p.add_argument("--out", default="paper_figures", metavar="DIR", help="output folder (default: paper_figures)")
    p.add_argument("--data", default="data", metavar="DIR", help="cache of computed data (default: data)")
    p.add_argument("--quick", action="store_true", help="smaller scan and training (minutes, not the paper's sizes)")
    p.add_argument("--force", action="store_true", help="recompute all data even if a matching cache exists; also replaces a finished --out of another plan or parameters (the old results stay until the new ones are complete)")
    p.add_argument("--seed", type=int, default=0, help="root seed of every step (default 0)")
    p.add_argument("--episodes-per-phase", type=int, metavar="M", help="override the training phase length")
    p.add_argument("--scan-episodes", type=int, metavar="N", help="override the games per scan point")
    p.add_argument("--no-studies", action="store_true", help="skip the supplementary sweep studies")
    p.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    add_param_options(p)
    return p


def check(args) -> None:
    """Seed, scan games and workers; the phase length (bounded by the plan's phases) is checked by the command."""
    check_seed(args.seed)
    check_int("--scan-episodes", args.scan_episodes, 1, MAX_EPISODES)
    check_workers(args.workers)
