"""The three supplementary studies at their make-figures size, timed.

Runs ``noise_small``, ``speed_ratio_small`` and ``dipole_small`` together on one
LocalCluster (:func:`hydrotheory.sweep.dask_sweep.run_studies`; a task shared by the specs
runs once), writes ``OUT/<study>/results.parquet`` and ``OUT/<study>.pdf/.png``,
and prints per study and task the mean +- s.e. over seeds of <T>/Tmax and of the
capture fraction, the wall time and the summed task time.  A rerun into the same
``OUT`` only redraws (finished tasks are skipped).

    nice .venv/bin/python benchmarks/supplementary.py --out /tmp/eco_sweeps [--workers 2] [--full]

Measured (2-core machine shared with other jobs, load 6-7, ``--workers 2``): 54
tasks, 42 distinct, 77 s wall, 137 s summed task time; the tables are the same
bytes on a rerun from scratch.  Mean +- s.e. over 3 seeds of <T>/Tmax against
the random evader (learned: phase-1 pursuer after 1000 games, 200 fresh games;
pure pursuit N_p = 400, 200 games)::

    D_r             0       0.1     1.0
    learned       0.18(1) 0.23(5) 0.70(4)
    pure pursuit  0.41(1) 0.39(1) 0.35(1)

    v_p/v_e         1       1.5     2
    learned       0.52(1) 0.18(1) 0.13(3)
    pure pursuit  0.64(1) 0.41(1) 0.34(1)

    D_p = D_e     -0.03     0      0.03
    learned       0.12(1) 0.94(2) 0.18(1)
    pure pursuit  0.28(2) 0.33(1) 0.41(1)
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--workers", type=int, default=None, help="local worker processes (default: all cores)")
    ap.add_argument("--scheduler", default=None, help="a running Dask scheduler instead of a LocalCluster")
    ap.add_argument("--full", action="store_true", help="the full-size studies (cluster size, about 3 core-hours)")
    args = ap.parse_args()

    from hydrotheory.figures import style
    from hydrotheory.figures.supplementary import SMALL_SPECS, study_summary, supplementary_figure
    from hydrotheory.sweep.dask_sweep import run_studies

    specs = ["noise", "speed_ratio", "dipole"] if args.full else list(SMALL_SPECS)
    t0 = time.perf_counter()
    tables = run_studies(specs, args.out, scheduler=args.scheduler, workers=args.workers, progress=True)
    wall = time.perf_counter() - t0
    elapsed = {}
    for name, table in tables.items():
        style.save(supplementary_figure(name, table), args.out / name)
        T = study_summary(name, table)
        cap = study_summary(name, table, "capture_fraction")
        T["capture"], T["capture_sem"] = cap["mean"], cap["sem"]
        print(f"\n{name}  (x = {name.removesuffix('_small')} axis; <T>/Tmax vs the random evader)")
        print(T.to_string(index=False, float_format=lambda v: f"{v:.3f}"))
        for path in (args.out / name / "tasks").glob("*.json"):
            rec = json.loads(path.read_text())
            elapsed[(rec["key"], rec["seed"])] = rec["elapsed_s"]
    print(f"\n{sum(len(t) for t in tables.values())} tasks ({len(elapsed)} distinct), wall {wall:.0f} s, "
          f"summed task time {sum(elapsed.values()):.0f} s")


if __name__ == "__main__":
    main()
