"""Run a parameter sweep on Dask distributed, resumably.

:func:`run_sweep` expands a spec (:mod:`hydrotheory.sweep.spec`) into keyed
tasks, skips those whose result is already on disk, runs the rest on a Dask
cluster (a ``LocalCluster`` with one single-threaded worker process per core
by default, or an existing scheduler) and writes ``results.parquet``, one row
per task, in the spec's task order.

Layout of ``out_dir``::

    spec.toml              the spec as given
    tasks/<key>.json       one finished task: key, task, seed, parameters, result, sealed by its
                           SHA-256 (a damaged record is computed again, with one line saying so)
    results.parquet        the table (rewritten at the end of every run)

Fault tolerance: a result file is written atomically by the client as soon
as its task completes, under the task's key, so a rerun skips finished tasks
and a task that ran twice (Dask retries the tasks of a worker that dies)
simply rewrites the same file with the same bytes.  Tasks are deterministic
in their seed, so the table does not depend on worker count, order or
retries.  Result files are written by the client, so remote workers need no
shared file system.  Ctrl-C: the local cluster's workers are forked by a fork
server started with SIGINT ignored, so only the client reacts; it kills them
at once (a task in flight is simply recomputed on rerun) and the command ends
with one line.  :func:`run_studies` runs several specs on one cluster
and computes a task that several of them share (same key and seed) once.
"""
from __future__ import annotations

import contextlib
import logging
import multiprocessing.forkserver
import os
import signal
import sys
import time
from pathlib import Path

import pandas as pd

from hydrotheory.core.batch import children_ignore_interrupts
from hydrotheory.core.errors import HydrotheoryError, StorageError
from hydrotheory.core.io import (atomic_write_bytes, atomic_write_text, check_output_dir, read_sealed_json, remove_stale_temps,
                                 sealed_json_text)
from hydrotheory.sweep.guard import check_not_foreign, replace_when_complete, spec_difference
from hydrotheory.sweep.spec import SweepSpec, Task, expand, load_spec
from hydrotheory.sweep.tasks import run_task
import io
from tqdm.auto import tqdm

__all__ = ["run_sweep", "run_studies", "pending_tasks", "load_spec", "expand", "results_table", "execute_task",
           "local_cluster", "flat_params", "check_out"]

RESULT_FORMAT = "hydrotheory-sweep-task-v1"


def execute_task(task: str, params, seed: int, args: dict) -> dict:
    """What a worker runs: the task function, timed."""

    start = time.perf_counter()
    result = run_task(task, params, seed, args)
    return {"result": result, "elapsed_s": time.perf_counter() - start}


def _record_path(out_dir: Path, task: Task) -> Path:
    return out_dir / "tasks" / f"{task.key}.json"


def _note(message: str) -> None:
    tqdm.write(message, file=sys.stderr)


def _read_record(out_dir: Path, task: Task, note=None) -> dict | None:
    """The stored result of ``task``, or None if absent, damaged (its SHA-256 seal; records from
    before the seal are read as before), not a record, or for another seed; ``note`` hears one line
    for each record found damaged or foreign (it is computed again)."""
    path = _record_path(out_dir, task)
    rec, problem = read_sealed_json(path, unsealed_ok=True)
    if rec is not None and not isinstance(rec.get("result"), dict):
        rec, problem = None, "not a task record"
    elif rec is not None and (rec.get("format") != RESULT_FORMAT or rec.get("key") != task.key
                              or rec.get("seed") != task.seed):
        rec, problem = None, "the record of another task or seed"
    if rec is None and problem != "missing" and note is not None:
        note(f"[sweep] {path}: {problem}; computing the task again")
    return rec


def _write_record(out_dir: Path, task: Task, outcome: dict) -> dict:
    rec = {"format": RESULT_FORMAT, "key": task.key, "task": task.task, "replicate": task.replicate,
           "seed": task.seed, "args": task.args, "point": task.point, "params": task.params.to_dict(),
           "result": outcome["result"], "elapsed_s": outcome["elapsed_s"]}
    atomic_write_text(_record_path(out_dir, task), sealed_json_text(rec, indent=1, sort_keys=True))
    return rec


def flat_params(params) -> dict:
    """Every parameter as a column ``section.field`` (the varied ones included)."""
    return {f"{sec}.{k}": v for sec, fields in params.to_dict().items() for k, v in fields.items()}


def results_table(tasks: list[Task], records: dict[str, dict]) -> pd.DataFrame:
    """One row per task: key, task, replicate, seed, every parameter, the result scalars (timings stay in ``tasks/*.json``)."""
    rows = []
    for t in tasks:
        rows.append({"key": t.key, "task": t.task, "replicate": t.replicate, "seed": t.seed,
                     "params_digest": t.params.digest(), **flat_params(t.params), **records[t.key]["result"]})
    return pd.DataFrame(rows)


def _usable_cores() -> int:
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1)


def _start_forkserver_ignoring_interrupts() -> None:
    """Ctrl-C reaches the whole process group.  The cluster's worker processes are forked by
    multiprocessing's fork server, started here with SIGINT ignored, so they inherit SIG_IGN and
    only this process reacts (it then stops them)."""
    with children_ignore_interrupts():           # a no-op once the server runs
        multiprocessing.forkserver.ensure_running()


def _stop_now(cluster) -> None:
    """After Ctrl-C: kill the worker processes (mid-task, nothing to save) and silence the close."""
    logging.getLogger("distributed").setLevel(logging.CRITICAL)
    for nanny in list(getattr(cluster, "workers", {}).values()):
        pid = getattr(getattr(nanny, "process", None), "pid", None)
        if pid:
            with contextlib.suppress(OSError):
                os.kill(pid, signal.SIGKILL)


@contextlib.contextmanager
def local_cluster(workers: int | None = None):
    """A LocalCluster of single-threaded worker processes (default: one per usable core), closed on exit.

    The workers ignore Ctrl-C; on Ctrl-C here they are killed at once and the cluster closed.
    """
    from distributed import LocalCluster

    import dask

    _start_forkserver_ignoring_interrupts()
    with dask.config.set({"distributed.worker.multiprocessing-method": "forkserver"}):
        cluster = LocalCluster(n_workers=workers or _usable_cores(), threads_per_worker=1, processes=True,
                               # no dashboard, and the scheduler's HTTP routes on a free port: a
                               # second sweep on the machine must not warn that 8787 is taken
                               dashboard_address=":0", scheduler_kwargs={"dashboard": False},
                               # a task's error reaches the caller through its future; the workers'
                               # own error logs are the noise of a loaded machine's shutdown (a
                               # heartbeat that misses the closing scheduler), printed past the command
                               silence_logs=logging.CRITICAL)
    try:
        yield cluster
    except KeyboardInterrupt:
        _stop_now(cluster)
        raise
    finally:
        cluster.close(timeout=10)


@contextlib.contextmanager
def _client(scheduler: str | None, workers: int | None):
    """A distributed Client on ``scheduler``, or on a fresh LocalCluster closed on exit.

    The connection timeout is Dask's ``distributed.comm.timeouts.connect``
    (30 s by default; environment ``DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT``).
    """
    import dask
    from distributed import Client

    if scheduler:
        try:
            client = Client(scheduler, timeout=dask.config.get("distributed.comm.timeouts.connect"))
        except (OSError, TimeoutError) as exc:
            raise HydrotheoryError(f"scheduler {scheduler!r}: cannot connect ({exc})") from None
        with client:
            yield client
        return
    with local_cluster(workers) as cluster, Client(cluster) as client:
        yield client


@contextlib.contextmanager
def _session(scheduler: str | None, workers: int | None, needed: bool):
    """A client when there is work (connecting first, so a bad address fails before any file), else None."""
    if not needed:
        yield None
        return
    with _client(scheduler, workers) as client:
        yield client


def _compute(todo: list[Task], dest, client, progress) -> tuple[dict, list]:
    """Run ``todo`` once each on ``client``; write each finished record under every folder of ``dest``.

    ``dest`` is one folder, or ``{(key, seed): [folders]}`` when several sweeps
    share a task.  Returns ({(key, seed): record}, [(key, error), ...]).
    """
    from distributed import as_completed

    if not isinstance(dest, dict):
        dest = {(t.key, t.seed): [Path(dest)] for t in todo}
    records, failures = {}, []
    bar = None
    if progress:
        bar = tqdm(total=len(todo), unit="task", desc="sweep")
    try:
        futures = {client.submit(execute_task, t.task, t.params, t.seed, t.args,
                                 key=f"hydrotheory-{t.key}-s{t.seed}", pure=False): t for t in todo}
        for fut in as_completed(futures):
            task = futures[fut]
            try:
                outcome = fut.result()
                for folder in dest[(task.key, task.seed)]:
                    records[(task.key, task.seed)] = _write_record(folder, task, outcome)
            except StorageError:      # the disk, not the task: stop (finished records stay)
                raise
            except Exception as exc:  # noqa: BLE001 - reported below, the sweep goes on
                failures.append((task.key, f"{type(exc).__name__}: {exc}"))
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    return records, failures


def check_out(out_dir: Path) -> None:
    """Refuse an output folder that cannot hold a sweep (not a folder, read-only, a file where one goes)."""
    check_output_dir(out_dir, "--out", parents=True)
    for sub in ("tasks", "spec.toml", "results.parquet"):
        p = out_dir / sub
        if p.exists() and p.is_dir() != (sub == "tasks"):
            raise HydrotheoryError(f"--out {str(out_dir)!r}: {sub} there is a {'file' if sub == 'tasks' else 'folder'}")


def _stored(out_dir: Path, tasks: list[Task]) -> dict:
    """{(key, seed): record} of the tasks already finished under ``out_dir`` (reads only)."""
    return {(t.key, t.seed): rec for t in tasks if (rec := _read_record(out_dir, t, _note)) is not None}


def _prepare(spec: SweepSpec, out_dir: Path) -> None:
    out_dir.mkdir(parents=True, exist_ok=True)
    remove_stale_temps(out_dir / "tasks")
    atomic_write_text(out_dir / "spec.toml", spec.source)


def _raise_failures(failures, n) -> None:
    if failures:
        raise HydrotheoryError(f"{len(failures)} of {n} tasks failed (rerun to retry them); "
                               f"first: {failures[0][0]}: {failures[0][1]}")


def run_sweep(spec, out_dir, scheduler: str | None = None, workers: int | None = None,
              progress: bool = True, force: bool = False) -> pd.DataFrame:
    """Run (or finish) a sweep and return its results table, also written to ``out_dir/results.parquet``.

    ``spec`` is a :class:`SweepSpec`, a path to a TOML spec or a packaged
    study name.  ``scheduler`` is the address of a running Dask scheduler
    (``tcp://host:8786``); without it a LocalCluster of ``workers`` processes
    (default: all usable cores) is started and closed.  An ``out_dir`` holding the
    sweep of another spec is refused (:mod:`hydrotheory.sweep.guard`), or with ``force``
    replaced once the new sweep is complete.
    """
    spec = spec if isinstance(spec, SweepSpec) else load_spec(spec)
    _check_workers(workers)
    out_dir = Path(out_dir)
    check_out(out_dir)
    if force and spec_difference(out_dir, spec) is not None:
        return replace_when_complete(out_dir, spec, lambda stage: run_sweep(spec, stage, scheduler, workers, progress))
    check_not_foreign(out_dir, spec)
    tasks = expand(spec)
    records = _stored(out_dir, tasks)
    todo = [t for t in tasks if (t.key, t.seed) not in records]
    with _session(scheduler, workers, bool(todo)) as client:
        _prepare(spec, out_dir)
        if todo:
            done, failures = _compute(todo, out_dir, client, progress)
            records.update(done)
            _raise_failures(failures, len(todo))
    return _finish(out_dir, tasks, records)


def _check_workers(workers) -> None:
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise HydrotheoryError(f"workers must be an integer >= 1, got {workers!r}")


def _finish(out_dir: Path, tasks: list[Task], records: dict) -> pd.DataFrame:
    table = results_table(tasks, {t.key: records[(t.key, t.seed)] for t in tasks})
    _write_parquet(out_dir / "results.parquet", table)
    return table


def pending_tasks(spec, out_dir) -> list[Task]:
    """The tasks of ``spec`` without a valid result under ``out_dir``."""
    spec = spec if isinstance(spec, SweepSpec) else load_spec(spec)
    return [t for t in expand(spec) if _read_record(Path(out_dir), t) is None]


def run_studies(specs, out_root, scheduler: str | None = None, workers: int | None = None,
                progress: bool = True) -> dict:
    """Several sweeps on one cluster; ``out_root/<spec name>/`` each.  Returns {name: table}.

    Every spec is loaded and expanded (validated) before anything runs.  A
    task shared by several specs (same key and seed, e.g. the paper's point
    on every axis) runs once and its record is written into each folder.  A
    cluster is started (or the scheduler contacted) only if some task is pending.
    """
    specs = [s if isinstance(s, SweepSpec) else load_spec(s) for s in specs]
    _check_workers(workers)
    out_root = Path(out_root)
    names = [s.name for s in specs]
    if len(set(names)) != len(names):
        raise HydrotheoryError(f"run_studies: two specs share a name ({names})")
    plans = []
    for s in specs:
        check_out(out_root / s.name)
        tasks = expand(s)
        plans.append((s, out_root / s.name, tasks, _stored(out_root / s.name, tasks)))
    todo, dest = {}, {}
    for _, folder, tasks, records in plans:
        for t in tasks:
            if (t.key, t.seed) not in records:
                todo.setdefault((t.key, t.seed), t)
                dest.setdefault((t.key, t.seed), []).append(folder)
    with _session(scheduler, workers, bool(todo)) as client:
        for s, folder, _, _ in plans:
            _prepare(s, folder)
        if todo:
            done, failures = _compute(list(todo.values()), dest, client, progress)
            _raise_failures(failures, len(todo))
            for *_, records in plans:
                records.update(done)
    return {s.name: _finish(folder, tasks, records) for s, folder, tasks, records in plans}


def _write_parquet(path: Path, table: pd.DataFrame) -> None:

    buf = io.BytesIO()
    table.to_parquet(buf, index=False, engine="pyarrow")
    atomic_write_bytes(path, buf.getvalue())
