"""``hydrotheory sweep``: its options, and the checks of the cluster options."""
from __future__ import annotations

from hydrotheory.commands.parsers.common import check_workers
from hydrotheory.core.errors import HydrotheoryError


def register(sub):
    p = sub.add_parser(
        "sweep", help="run a parameter sweep (Dask distributed), resumably",
        description="Expand SPEC (a TOML sweep spec, or the name of a packaged study such as noise_small) "
                    "into tasks and run them on a local Dask cluster, or on a running scheduler with "
                    "--scheduler. Finished tasks are skipped on rerun; the table goes to DIR/results.parquet.")
    p.add_argument("spec", metavar="SPEC.toml", help="a spec file, or the name of a packaged study (e.g. noise_small)")
    p.add_argument("--out", required=True, metavar="DIR", help="results folder (created; reused on rerun)")
    p.add_argument("--scheduler", metavar="tcp://HOST:8786", help="address of a running Dask scheduler")
    p.add_argument("--workers", type=int, default=None,
                   help="worker processes of the local cluster (default: all cores)")
    p.add_argument("--force", action="store_true",
                   help="replace DIR if it holds the sweep of another spec (the old results stay until the new "
                        "sweep is complete)")
    p.add_argument("--dry-run", action="store_true", help="validate and list the tasks, run nothing")
    return p


def check(args) -> None:
    """--workers and --scheduler; the spec and the output folder are checked by the command."""
    check_workers(args.workers)
    if args.scheduler and args.workers is not None:
        raise HydrotheoryError("--workers sizes the local cluster; with --scheduler the cluster's workers are used")
    if args.scheduler and "://" not in args.scheduler:
        raise HydrotheoryError(f"--scheduler expects an address like tcp://host:8786, got {args.scheduler!r}")
