"""``hydrotheory sweep SPEC.toml --out DIR``: a parameter grid on Dask distributed.

Its options, and the checks of their values that ``run`` relies on:
:mod:`hydrotheory.commands.parsers.sweep` (the command line runs them before importing this
module).
"""
from __future__ import annotations

import argparse
from pathlib import Path

from hydrotheory.sweep.dask_sweep import check_out, expand, load_spec, run_sweep


def run(args: argparse.Namespace) -> int:
    spec = load_spec(args.spec)
    tasks = expand(spec)
    if args.dry_run:
        for t in tasks:
            point = ", ".join(f"{k}={v}" for k, v in t.point.items())
            print(f"{t.key}  seed={t.seed}  {point}")
        print(f"{len(tasks)} tasks")
        return 0
    check_out(Path(args.out))
    table = run_sweep(spec, args.out, scheduler=args.scheduler, workers=args.workers, progress=True,
                      force=args.force)
    _summary(table, spec)
    print(f"{len(table)} tasks -> {args.out}/results.parquet")
    return 0


def _summary(table, spec) -> None:
    """Mean +- standard error over replicates of T/Tmax per task and grid point."""
    cols = ["task", *spec.varied]
    g = table.groupby(cols, sort=False)["T_over_Tmax"]
    summary = g.agg(["mean", "sem", "count"]).reset_index()
    print(summary.to_string(index=False, float_format=lambda v: f"{v:.4f}"))
