"""``hydrotheory sweep SPEC.toml --out DIR``: a parameter grid on Dask distributed."""
from __future__ import annotations

import argparse
from pathlib import Path

from hydrotheory.commands._common import check_workers
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.sweep.dask_sweep import check_out, expand, load_spec, run_sweep


def register(sub) -> None:
    p = sub.add_parser(
        "sweep", help="run a parameter sweep (Dask distributed), resumably",
        description="Expand SPEC (a TOML sweep spec, or the name of a packaged study such as noise_small) "
                    "into tasks and run them on a local Dask cluster, or on a running scheduler with "
                    "--scheduler. Finished tasks are skipped on rerun; the table goes to DIR/results.parquet.")
    p.add_argument("spec", metavar="SPEC.toml")
    p.add_argument("--out", required=True, metavar="DIR", help="results folder (created; reused on rerun)")
    p.add_argument("--scheduler", metavar="tcp://HOST:8786", help="address of a running Dask scheduler")
    p.add_argument("--workers", type=int, default=None,
                   help="worker processes of the local cluster (default: all cores)")
    p.add_argument("--dry-run", action="store_true", help="validate and list the tasks, run nothing")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    spec = load_spec(args.spec)
    tasks = expand(spec)
    check_workers(args.workers)
    if args.scheduler and args.workers is not None:
        raise HydrotheoryError("--workers sizes the local cluster; with --scheduler the cluster's workers are used")
    if args.scheduler and "://" not in args.scheduler:
        raise HydrotheoryError(f"--scheduler expects an address like tcp://host:8786, got {args.scheduler!r}")
    if args.dry_run:
        for t in tasks:
            point = ", ".join(f"{k}={v}" for k, v in t.point.items())
            print(f"{t.key}  seed={t.seed}  {point}")
        print(f"{len(tasks)} tasks")
        return 0
    check_out(Path(args.out))
    table = run_sweep(spec, args.out, scheduler=args.scheduler, workers=args.workers, progress=True)
    _summary(table, spec)
    print(f"{len(table)} tasks -> {args.out}/results.parquet")
    return 0


def _summary(table, spec) -> None:
    """Mean +- standard error over replicates of T/Tmax per task and grid point."""
    cols = ["task", *spec.varied]
    g = table.groupby(cols, sort=False)["T_over_Tmax"]
    summary = g.agg(["mean", "sem", "count"]).reset_index()
    print(summary.to_string(index=False, float_format=lambda v: f"{v:.4f}"))
