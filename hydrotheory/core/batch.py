"""Many independent games over worker processes, for controllers outside ``hydrotheory.agents.policies``.

The same contract as :func:`hydrotheory.sim.game.play_episodes`: episode k draws
from ``episode_rng(seed, k)``, so results do not depend on the number of
workers or on the chunking.  ``play_one(spec, seed, k)`` must be a module-level
function returning ``(T, captured)``; ``spec`` is whatever it needs (picklable).
"""
from __future__ import annotations

import os
from concurrent.futures import ProcessPoolExecutor

import numpy as np
from tqdm import tqdm

__all__ = ["run_batch"]


def _chunk(args):
    play_one, spec, seed, indices = args
    out = np.empty((len(indices), 2), dtype=np.int64)
    for j, k in enumerate(indices):
        out[j] = play_one(spec, seed, int(k))
    return indices, out


def run_batch(play_one, spec, n: int, *, seed: int = 0, first: int = 0, workers: int = 1,
              progress: bool = False, desc: str = "games", chunk: int = 50):
    """Play episodes ``first .. first + n - 1``; returns (T, captured) arrays."""
    if n < 0:
        raise ValueError("number of episodes must be >= 0")
    idx = np.arange(first, first + n)
    jobs = [(play_one, spec, seed, idx[i:i + chunk]) for i in range(0, n, chunk)]
    T = np.empty(n, dtype=np.int64)
    cap = np.empty(n, dtype=bool)
    bar = None
    if progress:
        bar = tqdm(total=n, unit="ep", desc=desc, leave=False)
    workers = max(1, min(workers, len(jobs) or 1, os.cpu_count() or 1))
    pool = ProcessPoolExecutor(max_workers=workers) if workers > 1 else None
    try:
        for ids, out in (pool.map(_chunk, jobs) if pool else map(_chunk, jobs)):
            T[ids - first] = out[:, 0]
            cap[ids - first] = out[:, 1].astype(bool)
            if bar is not None:
                bar.update(len(ids))
    finally:
        if pool is not None:
            pool.shutdown()
        if bar is not None:
            bar.close()
    return T, cap
