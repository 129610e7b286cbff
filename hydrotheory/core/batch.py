"""Many independent games over worker processes, for controllers outside ``hydrotheory.agents.policies``.

The same contract as :func:`hydrotheory.sim.game.play_episodes`: episode k draws
from ``episode_rng(seed, k)``, so results do not depend on the number of
workers or on the chunking.  ``play_one(spec, seed, k)`` must be a module-level
function returning ``(T, captured)``; ``spec`` is whatever it needs (picklable).

Ctrl-C: the terminal sends SIGINT to the whole process group, workers
included.  Workers are started ignoring it (:func:`children_ignore_interrupts`:
they inherit SIG_IGN from the instant they exist), so only the parent reacts:
it terminates the workers (:func:`stop_workers`) and raises
``KeyboardInterrupt`` -- one line from the command, no traceback per worker.
"""
from __future__ import annotations

import contextlib
import itertools
import os
import signal
import threading
from concurrent.futures import ProcessPoolExecutor

import numpy as np
from tqdm.auto import tqdm

__all__ = ["run_batch", "thread_map", "ignore_interrupts", "children_ignore_interrupts", "stop_workers", "worker_pool"]


def ignore_interrupts(*_) -> None:
    """Pool initializer: leave Ctrl-C to the parent, which stops the pool."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


@contextlib.contextmanager
def children_ignore_interrupts():
    """Processes started in this block (fork, spawn or a fork server) inherit SIGINT ignored.

    This process itself ignores Ctrl-C only while the block runs: keep it to the
    starting of the processes (milliseconds), not their work.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


def stop_workers(pool: ProcessPoolExecutor) -> None:
    """Cancel what is queued and terminate the worker processes now (they are mid-game, not mid-write)."""
    processes = list(getattr(pool, "_processes", {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for p in processes:
        with contextlib.suppress(OSError, ValueError):
            p.terminate()
    for p in processes:
        with contextlib.suppress(OSError, ValueError, AssertionError):
            p.join(timeout=5)


@contextlib.contextmanager
def worker_pool(workers: int, **kwargs):
    """A ProcessPoolExecutor whose workers ignore Ctrl-C and are terminated if the parent stops early.

    The worker processes are started here, at once (a no-op job per worker makes the pool start them),
    so that the moment this process ignores Ctrl-C is the start alone, not the queuing of the work.
    """
    pool = ProcessPoolExecutor(max_workers=workers, initializer=ignore_interrupts, **kwargs)
    try:
        with children_ignore_interrupts():
            for _ in range(workers):
                pool.submit(os.getpid)
        yield pool
    except BaseException:
        stop_workers(pool)
        raise
    pool.shutdown()


def thread_map(fn, items, workers: int) -> list:
    """``[fn(x) for x in items]`` over ``workers`` threads, in order; the first error is raised.

    For jobs whose time is spent in the compiled kernels, which release the GIL (``nogil``): a
    best response's training games, one per job, share the cores without worker processes (nothing
    to start or pickle).  The threads are daemons and this thread waits in short joins, so Ctrl-C
    stops the command at once (a job still running ends with the process)."""
    items = list(items)
    out, errors, lock, next_index = [None] * len(items), [], threading.Lock(), [0]

    def work():
        while not errors:
            with lock:
                i = next_index[0]
                next_index[0] += 1
            if i >= len(items):
                return
            try:
                out[i] = fn(items[i])
            except BaseException as exc:         # re-raised in the caller's thread
                errors.append(exc)

    if workers <= 1 or len(items) <= 1:
        return [fn(x) for x in items]
    threads = [threading.Thread(target=work, daemon=True, name=f"thread_map {k}")
               for k in range(min(workers, len(items)))]
    for t in threads:
        t.start()
    for t in threads:
        while t.is_alive():
            t.join(0.2)
    if errors:
        raise errors[0]
    return out


def _chunk(args):
    play_one, spec, seed, indices, play_chunk = args
    if play_chunk is not None:
        return indices, np.asarray(play_chunk(spec, seed, indices), dtype=np.int64).reshape(len(indices), -1)
    rows = [play_one(spec, seed, int(k)) for k in indices]
    return indices, np.array(rows, dtype=np.int64).reshape(len(indices), -1)


def run_batch(play_one, spec, n: int, *, seed: int = 0, first: int = 0, workers: int = 1,
              progress: bool = False, desc: str = "games", chunk: int = 50, play_chunk=None):
    """Play episodes ``first .. first + n - 1``; returns (T, captured) arrays, then one int64 array
    per further integer that ``play_one`` returns (e.g. the games' labels).

    ``play_chunk(spec, seed, indices)``, if given, plays a whole chunk at once (the lockstep kernel,
    :mod:`hydrotheory.sim.lockstep`) and returns its rows, one per index, as ``play_one`` would."""
    if n < 0:
        raise ValueError("number of episodes must be >= 0")
    idx = np.arange(first, first + n)
    workers = max(1, min(workers, -(-n // chunk) or 1, os.cpu_count() or 1))
    # With a pool, this process plays the first game alone: it compiles (or loads) the kernels
    # once and fills the on-disk cache before the workers start, so they never compile in parallel.
    head = [_chunk((play_one, spec, seed, idx[:1], play_chunk))] if workers > 1 else []
    rest = idx[len(head):]
    jobs = [(play_one, spec, seed, rest[i:i + chunk], play_chunk) for i in range(0, rest.size, chunk)]
    out = None
    with tqdm(total=n, unit="ep", desc=desc, leave=False, disable=not progress) as bar, \
            (worker_pool(workers) if workers > 1 else contextlib.nullcontext()) as pool:
        for ids, part in itertools.chain(head, pool.map(_chunk, jobs) if pool else map(_chunk, jobs)):
            if out is None:
                out = np.empty((n, part.shape[1]), dtype=np.int64)
            out[ids - first] = part
            bar.update(len(ids))
    if out is None:
        out = np.empty((0, 2), dtype=np.int64)
    return (out[:, 0].copy(), out[:, 1].astype(bool), *(out[:, j].copy() for j in range(2, out.shape[1])))
