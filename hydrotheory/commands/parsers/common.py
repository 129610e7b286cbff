"""What several parsers share: ``--config`` / ``--set``, ``--allow-role-swap``, and the range
checks of counts, seeds and worker numbers."""
from __future__ import annotations

import os

from hydrotheory.core.errors import HydrotheoryError

__all__ = ["add_param_options", "add_role_swap_option", "default_workers", "check_int", "check_seed",
           "check_workers", "MAX_EPISODES", "MAX_WORKERS", "MAX_SEED"]

#: Games or episodes one command may be asked for: beyond it the logs alone would not fit in memory.
MAX_EPISODES = 10**7
MAX_WORKERS = 1024
MAX_SEED = 2**63 - 1


def add_param_options(parser) -> None:
    parser.add_argument("--config", metavar="FILE.toml", help="parameters file (defaults: the paper's)")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="SECTION.FIELD=VALUE",
                        help="override one parameter, e.g. --set pursuer.D=0 (repeatable)")


def add_role_swap_option(parser) -> None:
    parser.add_argument("--allow-role-swap", action="store_true",
                        help="play a policy file in the other seat than the role it records")


def default_workers() -> int:
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1)


def check_int(option: str, value, lo: int, hi: int) -> None:
    """Refuse ``value`` unless it is an integer in [lo, hi]; the message names the option and the range."""
    if value is None:
        return
    if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
        raise HydrotheoryError(f"{option} must be an integer in [{lo}, {hi}], got {value!r}")


def check_seed(value, option: str = "--seed") -> None:
    check_int(option, value, 0, MAX_SEED)


def check_workers(value) -> None:
    check_int("--workers", value, 1, MAX_WORKERS)
