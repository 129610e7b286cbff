"""What several subcommands share: ``--config`` / ``--set``, and the checks every command runs
on its numbers and output locations before any computation."""
from __future__ import annotations

import os
import tomllib

from hydrotheory.core.errors import HydrotheoryError, ParameterError
from hydrotheory.core.io import check_output_dir, check_output_file, read_text
from hydrotheory.core.params import Params

__all__ = ["add_param_options", "params_from_args", "default_workers", "check_int", "check_seed", "check_workers",
           "check_output_file", "check_output_dir", "add_role_swap_option", "MAX_EPISODES", "MAX_WORKERS"]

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


def params_from_args(args) -> Params:
    """The paper's parameters, or those of ``--config``, with the ``--set`` overrides applied."""
    params = _from_config(args.config) if args.config else Params()
    return params.with_overrides(args.overrides) if args.overrides else params


def _from_config(path) -> Params:
    text = read_text(path, "config file")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"config file {str(path)!r} is not valid TOML: {exc}") from None
    return Params.from_dict(data)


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
