"""Decisions per second of random-vs-random games on one core (issue 2, item 9).

Compiled: the numba game loop after warm-up, best of several repeats.
Plain: the same functions interpreted (NUMBA_DISABLE_JIT=1, a subprocess), i.e.
the identical algorithm as a plain Python/numpy loop.  Prints both and the ratio.

    .venv/bin/python benchmarks/throughput.py [--episodes 40] [--plain-decisions 3000]
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time


def measure(episodes: int, repeats: int = 3, max_decisions: int | None = None) -> float:
    from hydrotheory.sim.game import play_episode
    from hydrotheory.core.params import Params
    from hydrotheory.agents.policies import random_policy

    p = Params()
    if max_decisions is not None:
        p = p.with_overrides([f"game.Tmax_over_T0={max_decisions * p.game.tau_over_T0}"])
    play_episode(p, random_policy(), random_policy(), seed=99)  # warm-up / compile
    best = 0.0
    for _ in range(repeats):
        t0, n = time.perf_counter(), 0
        for k in range(episodes):
            n += play_episode(p, random_policy(), random_policy(), seed=0, episode=k).T
        best = max(best, n / (time.perf_counter() - t0))
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=40)
    ap.add_argument("--plain-decisions", type=int, default=3000)
    args = ap.parse_args()
    if os.environ.get("_HT_PLAIN"):
        print(measure(1, repeats=1, max_decisions=args.plain_decisions))
        return
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    compiled = measure(args.episodes)
    env = dict(os.environ, NUMBA_DISABLE_JIT="1", _HT_PLAIN="1")
    out = subprocess.run([sys.executable, __file__, "--plain-decisions", str(args.plain_decisions)],
                         env=env, capture_output=True, text=True, check=True)
    plain = float(out.stdout.strip().splitlines()[-1])
    print(f"compiled (numba, 1 core): {compiled:,.0f} decisions/s")
    print(f"plain Python/numpy loop : {plain:,.0f} decisions/s")
    print(f"ratio                   : {compiled / plain:,.0f}x")


if __name__ == "__main__":
    main()
