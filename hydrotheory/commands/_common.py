"""Options shared by several subcommands: ``--config FILE.toml`` and ``--set``."""
from __future__ import annotations

import os

from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.params import Params


def add_param_options(parser) -> None:
    parser.add_argument("--config", metavar="FILE.toml", help="parameters file (defaults: the paper's)")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="SECTION.FIELD=VALUE",
                        help="override one parameter, e.g. --set pursuer.D=0 (repeatable)")


def params_from_args(args):

    params = Params.from_toml(args.config) if args.config else Params()
    return params.with_overrides(args.overrides) if args.overrides else params


def default_workers() -> int:
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1)


def check_output_path(path) -> None:
    """Refuse an output path whose folder does not exist, before any work is done."""
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise HydrotheoryError(f"output folder {folder!r} does not exist")
