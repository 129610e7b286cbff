"""The default randomized pure-pursuit scan of Fig. 4: wall time, minimum, N_p, sem.

Runs :func:`hydrotheory.analysis.baseline.pure_pursuit_scan` with the defaults of
``hydrotheory baseline`` (N_p = 1, 5, 20, 50, 100, 200, 400, 800, 1600, 5000;
2000 games each; seed 0; all cores) and prints the wall time and the row of
the minimum.  ``--out FILE.csv`` also writes the scan.

    .venv/bin/python benchmarks/pure_pursuit_scan.py [--episodes 2000] [--seed 0] [--workers N]

Measured (2 cores shared with other jobs, 2 workers, seed 0, 2000 games per
N_p): 67 s wall; minimum <T>/Tmax = 0.3868 +- 0.0092 (sem) at N_p = 400
(capture fraction 0.741); the paper reports a minimum of about 0.4 near N_p = 400.
"""
from __future__ import annotations

import argparse
import time


def main() -> None:
    from hydrotheory.analysis.baseline import DEFAULT_EPISODES, DEFAULT_NP, best_persistency, pure_pursuit_scan
    from hydrotheory.commands._common import default_workers
    from hydrotheory.core.params import Params

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=DEFAULT_EPISODES)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--out", default=None, help="also write the scan as CSV")
    args = ap.parse_args()
    workers = args.workers or default_workers()
    t0 = time.perf_counter()
    scan = pure_pursuit_scan(Params(), DEFAULT_NP, args.episodes, seed=args.seed, workers=workers, progress=True)
    wall = time.perf_counter() - t0
    best = best_persistency(scan)
    print(scan.to_string(index=False))
    print(f"wall time {wall:.1f} s ({len(DEFAULT_NP)} N_p x {args.episodes} games, {workers} workers)")
    print(f"minimum <T>/Tmax = {best['mean_T_over_Tmax']:.4f} +- {best['sem']:.4f} (sem) "
          f"at N_p = {int(best['N_p'])}")
    if args.out:
        from hydrotheory.core.io import atomic_write_text

        atomic_write_text(args.out, scan.to_csv(index=False, float_format="%.17g"))


if __name__ == "__main__":
    main()
