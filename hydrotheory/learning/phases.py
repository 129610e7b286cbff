"""The alternating training phases of Sec. III.B, one run directory each, several runs in parallel.

Phase 1 trains the pursuer against the frozen uniform evader, phase 2 the evader
against the frozen phase-1 pursuer, and so on; both start at xi = 0 (uniform
policies), or one of them from a saved policy (``start``, a
:func:`hydrotheory.learning.runs.start_record` kept in the run's manifest, so that replays and
repairs start where training did).  Each phase is a sequence of online-learning episodes of
:func:`hydrotheory.learning.training.train_episodes`; this module adds the bookkeeping:
checkpoints every few hundred episodes and at each phase end
(:mod:`hydrotheory.learning.runs` owns the files), exact resume after a kill, one
process per run with a progress bar each.  Split from :mod:`hydrotheory.learning.training`
so that the learner itself (the compiled loop and its state) reads on its own.

Resume repairs what it finds damaged (:func:`hydrotheory.learning.runs.inspect_run`):
the checkpoint and the episode log are rebuilt from each other and from the phase-end
policies; a damaged policy or trajectory is rebuilt by replaying its phase from the
end of the previous one in a scratch folder (learning is deterministic in the seed),
and copied in only once complete.  No finished file is deleted before its
replacement exists.

Ctrl-C: worker processes ignore it and the parent terminates them; each run stays
resumable from its last checkpoint.
"""
from __future__ import annotations

import os
import shutil
from collections import deque
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from hydrotheory.learning import runs
from hydrotheory.core.batch import children_ignore_interrupts, ignore_interrupts, stop_workers
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.io import atomic_write_bytes, bytes_record, check_output_dir, file_record
from hydrotheory.core.params import Params
from hydrotheory.agents.policies import Policy
from hydrotheory.learning.runs import RunPlan
from hydrotheory.learning.training import LearnerState, compile_learning, feature_scale, train_episodes
from hydrotheory.physics.sensing import feature_width
import multiprocessing as mp
import queue as queue_module
from tqdm.auto import tqdm

__all__ = ["train_run", "train_runs", "replay_games"]

#: Scratch folder, inside a run directory, where damaged files are rebuilt by replay.
REBUILD_DIR = ".rebuild"


def say(message: str) -> None:
    """One line to the user that does not tear the progress bars."""
    tqdm.write(message)


# -- alternating phases and the run directory --------------------------------------------------
def _opponent(states: dict, role: str, scale) -> Policy:
    other = "evader" if role == "pursuer" else "pursuer"
    return states[other].policy(scale, name=f"frozen {other}")


def _only_leftovers(d: Path) -> bool:
    """A folder holding nothing but a lock and temporaries: a run killed before its manifest."""
    return all(p.name == "run.lock" or p.name.endswith(".tmp") for p in d.iterdir())


def _start_or_resume(params: Params, d: Path, plan: RunPlan, resume: bool, start: dict | None = None):
    """Validate everything and return the manifest (None: a fresh run) before any file is written."""
    if start is not None:
        runs.start_arrays(start, feature_width(params.features.set))
    if runs.manifest_path(d).exists():
        if not resume:
            raise HydrotheoryError(f"{d}: a run already exists there; pass resume=True (--resume) to continue it")
        manifest = runs.read_manifest(d)
        runs.check_resumable(manifest, params, plan, d, start)
        try:
            runs.read_checkpoint(d, params, plan)        # a foreign checkpoint is refused here
        except runs.CheckpointDamaged:
            pass                                         # a damaged or missing one is rebuilt
        return manifest
    if d.exists() and not d.is_dir():
        raise HydrotheoryError(f"{d}: exists and is not a folder")
    if d.exists() and not _only_leftovers(d):
        raise runs.ManifestDamaged(f"{d}: folder exists, is not empty and has no manifest; refusing to write into it")
    return None


def train_run(params: Params, out_dir, *, run: int = 0, seed: int = 0, phases: int = 6,
              episodes_per_phase: int = 5000, resume: bool = False, progress=True,
              checkpoint_every: int = 250, trajectory_every: int = 250, trajectory_last: int = 10,
              start: dict | None = None) -> Path:
    """Train one run of alternating phases (Sec. III.B) into ``out_dir`` (its own run directory).

    Phase 1 trains the pursuer against the frozen uniform evader, phase 2 the
    evader against the frozen phase-1 pursuer, and so on; both start at xi = 0, or
    ``start``'s role from its :func:`~hydrotheory.learning.runs.start_record` (on resume, None
    continues as the run was started; another record is refused).  Episode k of phase p draws from ``SeedSequence(seed, spawn_key=(run, p, k))``.
    Checkpoints every ``checkpoint_every`` episodes and at every phase end;
    ``resume=True`` continues from the last checkpoint, repairing damaged files,
    and ends byte-identical to an uninterrupted run (``phases`` may grow on
    resume).  ``progress`` is a bool (tqdm bar) or a callable
    ``(run, phase, episode, running_mean)``.  Returns the run directory.
    """
    plan = RunPlan(run=run, seed=seed, phases=phases, episodes_per_phase=episodes_per_phase,
                   checkpoint_every=checkpoint_every, trajectory_every=trajectory_every,
                   trajectory_last=trajectory_last)
    plan.validate()
    d = Path(out_dir)
    if not d.parent.is_dir():
        raise HydrotheoryError(f"output folder {str(d.parent)!r} does not exist")
    manifest = _start_or_resume(params, d, plan, resume, start)
    d.mkdir(exist_ok=True)
    with runs.RunLock(d):
        return _train_locked(params, d, plan, manifest, progress, start)


def _train_locked(params, d, plan, manifest, progress, start=None) -> Path:
    runs.remove_stale(d)
    if manifest is None:
        manifest = runs.new_manifest(params, plan, start)
        ckpt = runs.Checkpoint.start(feature_width(params.features.set), start)
    else:
        ckpt = _repaired(params, d, plan, manifest)
        manifest["resumed"].append({"time": runs._now(), "git": runs._git_state(), "phases": plan.phases})
        manifest["plan"]["phases"] = plan.phases
        manifest["finished"] = None
    runs.write_manifest(d, manifest)
    report = _progress(plan, progress, ckpt.T / params.max_decisions, params.max_decisions)
    try:
        _advance(params, d, plan, manifest, ckpt, report, plan.phases * plan.episodes_per_phase)
    finally:
        report(None, None, None)
    if runs.checkpoint_path(d).exists():
        manifest["files"]["checkpoint.npz"] = file_record(runs.checkpoint_path(d))
    manifest["finished"] = runs._now()
    runs.write_manifest(d, manifest)
    return d


def _advance(params, d, plan, manifest, ckpt, report, stop: int) -> None:
    """Train from ``ckpt`` until ``stop`` episodes are done, saving at every checkpoint boundary."""
    M, c = plan.episodes_per_phase, feature_scale(params)
    states = {r: LearnerState(**ckpt.states[r]) for r in runs.ROLES}
    log = [(ckpt.T, ckpt.captured, ckpt.labels)]
    done = ckpt.done
    while done < stop:
        phase, start = done // M + 1, done % M
        role = runs.role_of_phase(phase)
        end = min(M, (start // plan.checkpoint_every + 1) * plan.checkpoint_every, stop - (phase - 1) * M)
        played = train_episodes(params, role, states[role], _opponent(states, role, c), range(start, end),
                                seed=plan.seed, key=(plan.run, phase), record=lambda k: plan.records(phase, k),
                                on_episode=lambda k, T, cap: report(phase, k, T))
        log.append(played[:3])
        done += end - start
        _save(params, d, plan, manifest, (phase, done), states, log, played.trajectories, c)


def _save(params, d, plan, manifest, at, states, log, trajs, c) -> None:
    """Write the chunk's trajectories, the log, the phase-end policies, the manifest; the checkpoint last.

    The manifest's checksums are written before the checkpoint, so they always
    cover every file the checkpoint on disk counts on.  ``log``: the (T, captured, labels) chunks
    so far, joined into one in place.
    """
    phase, done = at
    M, files = plan.episodes_per_phase, manifest.setdefault("files", {})
    files.update(runs.write_trajectories(d, phase, trajs))
    joined = tuple(np.concatenate(part) for part in zip(*log))
    as_dicts = {r: s.as_dict() for r, s in states.items()}
    ckpt = runs.Checkpoint(done, as_dicts, *joined)
    files["episodes.parquet"] = runs.write_episode_log(d, runs.episode_table(plan.run, M, ckpt, params.max_decisions))
    if done % M == 0:
        files.update(runs.write_phase_policies(d, phase, as_dicts, c, plan, params.features.set))
    runs.write_manifest(d, manifest)
    runs.write_checkpoint(d, ckpt, params, plan)
    log[:] = [joined]


# -- games of a finished phase, played again -------------------------------------------------------
def replay_games(d, phase: int, episodes) -> list:
    """Trajectories of ``episodes`` (0-based, within ``phase``) of the run in ``d``, by replaying the
    phase from its start: the learner continues from the end of the previous phase (in phase 1
    from the run's start: uniform, or the saved policy its manifest records) against the same frozen opponent and the same per-episode streams, so episode k is
    the game it was in training.  Returns ``[(k, T, captured, rows), ...]``; a replayed game whose T
    differs from the run's log is refused (the code changed since the run was trained).  Costs the
    games of the phase up to the last episode asked for."""
    d = Path(d)
    manifest = runs.read_manifest(d)
    params, plan = Params.from_dict(manifest["params"]), manifest["plan"]
    wanted = sorted({int(k) for k in episodes})
    if not wanted or wanted[0] < 0 or wanted[-1] >= plan["episodes_per_phase"] or not 1 <= phase <= plan["phases"]:
        raise HydrotheoryError(f"{d}: replay needs episodes in 0..{plan['episodes_per_phase'] - 1} of a phase in "
                               f"1..{plan['phases']}, got phase {phase}, episodes {wanted}")
    c = feature_scale(params)
    raw = (runs.read_phase_states(d, phase - 1) if phase > 1
           else runs.Checkpoint.start(feature_width(params.features.set), manifest.get("start")).states)
    states = {r: LearnerState(**raw[r]) for r in runs.ROLES}
    role = runs.role_of_phase(phase)
    played = train_episodes(params, role, states[role], _opponent(states, role, c), range(wanted[-1] + 1),
                            seed=plan["seed"], key=(plan["run"], phase), record=set(wanted).__contains__)
    log = runs.load_run(d).episodes
    logged = log[log.phase == phase].set_index("episode")["T"]
    for k, T, _, _ in played.trajectories:
        if k in logged.index and int(logged[k]) != T:
            raise HydrotheoryError(f"{d}: replaying phase {phase} episode {k} gives T = {T}, the log says "
                                   f"{int(logged[k])}; the code or libraries changed since the run was trained")
    return played.trajectories


# -- repairs on resume ---------------------------------------------------------------------------
def _repaired(params, d: Path, plan: RunPlan, manifest: dict) -> runs.Checkpoint:
    """The checkpoint to continue from, after rebuilding whatever :func:`runs.inspect_run` found damaged."""
    state = runs.inspect_run(d, manifest, params, plan)
    for note in state.notes:
        say(note)
    files = manifest.setdefault("files", {})
    if state.damaged:
        _rebuild_by_replay(params, d, plan, state, files, manifest.get("start"))
    ckpt = state.ckpt
    if not state.log_ok:
        files["episodes.parquet"] = runs.write_episode_log(
            d, runs.episode_table(plan.run, plan.episodes_per_phase, ckpt, params.max_decisions))
    for rel in [*runs.expected_files(plan, ckpt.done), "episodes.parquet"]:
        if rel not in files and (d / rel).is_file():   # an older run without checksums: record them now
            files[rel] = file_record(d / rel)
    if not state.checkpoint_ok and ckpt.done > 0:
        runs.write_manifest(d, manifest)
        files["checkpoint.npz"] = runs.write_checkpoint(d, ckpt, params, plan)
    return ckpt


def _rebuild_by_replay(params, d: Path, plan: RunPlan, state, files: dict, run_start: dict | None) -> None:
    """Replay the phases holding damaged files in a scratch folder, then copy those files in
    (``run_start``: the run's start record, for a replay of phase 1)."""
    M, ckpt = plan.episodes_per_phase, state.ckpt
    phases = sorted({runs.file_phase(rel) for rel in state.damaged})
    first, last = phases[0], phases[-1]
    for rel, problem in sorted(state.damaged.items()):
        say(f"{d}: {rel} {problem}; rebuilding it by replaying phase {runs.file_phase(rel)}")
    start = runs.Checkpoint.start(feature_width(params.features.set), run_start)
    if first > 1:   # the previous phase end is intact: the damage found starts at `first`
        n = (first - 1) * M
        start = runs.Checkpoint(n, runs.read_phase_states(d, first - 1), ckpt.T[:n], ckpt.captured[:n], ckpt.labels[:n])
    scratch = d / REBUILD_DIR
    shutil.rmtree(scratch, ignore_errors=True)
    scratch.mkdir()
    try:
        _advance(params, scratch, plan, runs.new_manifest(params, plan, run_start), start, lambda *a: None,
                 min(last * M, ckpt.done))
        for rel in sorted(state.damaged):
            _copy_rebuilt(scratch / rel, d / rel, files, rel)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def _copy_rebuilt(src: Path, dst: Path, files: dict, rel: str) -> None:
    data = src.read_bytes()
    record = bytes_record(data)
    old = files.get(rel)
    if old is not None and old.get("sha256") != record["sha256"]:
        raise HydrotheoryError(f"{dst}: replaying its phase gives other bytes than the run recorded (the code or "
                               "libraries changed since it was trained); retrain into a new folder")
    files[rel] = atomic_write_bytes(dst, data)


def _progress(plan: RunPlan, progress, history: np.ndarray, max_decisions: int):
    """A callback (phase, episode, T) feeding a tqdm bar or a user function; phase None closes it."""
    window = deque(history[-100:].tolist(), maxlen=100)
    bar = None
    if progress is True:
        bar = tqdm(total=plan.phases * plan.episodes_per_phase, initial=len(history), unit="ep",
                   desc=f"run {plan.run}", dynamic_ncols=True)

    def report(phase, k, T):
        if phase is None:
            if bar is not None:
                bar.close()
            return
        window.append(T / max_decisions)
        mean = sum(window) / len(window)
        if bar is not None:
            bar.update(1)
            if k % 20 == 0 or k == plan.episodes_per_phase - 1:
                bar.set_postfix_str(f"phase {phase} ({runs.role_of_phase(phase)}) ep {k} "
                                    f"<T/Tmax>_100 = {mean:.3f}", refresh=False)
        elif callable(progress):
            progress(plan.run, phase, k, mean)
    return report


# -- several runs in parallel processes --------------------------------------------------------
_QUEUE = None


def _init_worker(queue):
    """Pool initializer: the progress queue is inherited at process start (no manager process to
    outlive us); Ctrl-C is left to the parent, which stops the workers."""
    global _QUEUE
    ignore_interrupts()
    _QUEUE = queue


def _run_worker(job):
    """Process entry: one run; progress goes to the parent through the queue; exits if the parent dies."""
    params, d, kwargs = job
    parent = os.getppid()

    def tell(run, phase, k, mean):
        if os.getppid() != parent:          # parent killed (e.g. kill -9): stop, the checkpoint stays valid
            os._exit(1)
        if k % 10 == 0 or k == kwargs["episodes_per_phase"] - 1:
            _QUEUE.put((run, phase, k, mean))

    train_run(params, d, progress=tell, **kwargs)
    _QUEUE.put((kwargs["run"], None, None, None))
    return kwargs["run"]


def train_runs(params: Params, out_dir, *, runs_: int = 3, seed: int = 0, phases: int = 6,
               episodes_per_phase: int = 5000, resume: bool = False, workers: int | None = None,
               progress: bool = True, stop=None, **options) -> list[Path]:
    """Train runs 0 .. ``runs_ - 1`` into ``out_dir/run<r>`` in parallel processes (one tqdm bar each).

    ``workers`` defaults to one process per run, up to 4 per core: a run is
    sequential, so 3 runs on 2 cores finish in 1.5 run-times when the cores are
    shared by 3 processes, against 2 run-times with 2 processes (run 2 waiting).
    Every run is validated (parameters, existing directories, checkpoints) before
    any process starts.  ``stop``: a ``threading.Event`` whose setting stops the worker processes
    as Ctrl-C does (their checkpoints stay resumable), for a caller that trains in a thread of its own.  Run r is the same whatever ``workers``: its streams are
    (seed, r, phase, episode).  Extra ``options`` go to :func:`train_run`.
    Returns the run directories.
    """
    out = Path(out_dir)
    if isinstance(runs_, bool) or not isinstance(runs_, int) or runs_ < 1:
        raise HydrotheoryError(f"runs must be an integer >= 1, got {runs_!r}")
    check_output_dir(out, "output folder")          # missing parents are created with it
    jobs = []
    for r in range(runs_):
        kw = dict(run=r, seed=seed, phases=phases, episodes_per_phase=episodes_per_phase, resume=resume, **options)
        plan = RunPlan(**{k: v for k, v in kw.items() if k in RunPlan.__dataclass_fields__})
        plan.validate()
        _start_or_resume(params, runs.run_dir(out, r), plan, resume, options.get("start"))
        jobs.append((params, runs.run_dir(out, r), kw))
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise HydrotheoryError(f"workers must be an integer >= 1, got {workers!r}")
    out.mkdir(parents=True, exist_ok=True)
    workers = max(1, min(workers or 4 * len(os.sched_getaffinity(0)), runs_))
    if workers == 1:
        for params_, d, kw in jobs:
            train_run(params_, d, progress=progress, **kw)
        return [d for _, d, _ in jobs]
    compile_learning(params)              # once here, so that the workers load the kernels
    return _parallel(jobs, workers, progress, phases * episodes_per_phase, stop)


def _parallel(jobs, workers: int, progress: bool, total: int, stop=None) -> list[Path]:
    ctx = mp.get_context("spawn")
    queue = ctx.Queue()
    bars = {}
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_init_worker, initargs=(queue,))
    try:
        if progress:
            bars = {kw["run"]: tqdm(total=total, unit="ep", desc=f"run {kw['run']}", position=i, dynamic_ncols=True)
                    for i, (_, _, kw) in enumerate(jobs)}
        with children_ignore_interrupts():    # submitting starts the worker processes
            futures = [pool.submit(_run_worker, job) for job in jobs]
        _follow(queue, futures, bars, jobs[0][2]["episodes_per_phase"], stop)
        for f in futures:
            f.result()
        pool.shutdown()
    except BaseException:
        stop_workers(pool)            # Ctrl-C or a failed run: no worker outlives the command
        queue.cancel_join_thread()
        raise
    finally:
        for bar in bars.values():
            bar.close()
        queue.close()
    return [d for _, d, _ in jobs]


def _follow(queue, futures, bars: dict, M: int, stop=None) -> None:
    """Feed the progress bars from the workers' messages until every run has finished (or
    ``stop`` is set: KeyboardInterrupt, which the caller answers by stopping the workers)."""
    pending = len(futures)
    while pending:
        if stop is not None and stop.is_set():
            raise KeyboardInterrupt
        try:
            run, phase, k, mean = queue.get(timeout=0.5)
        except queue_module.Empty:    # also check for a failed worker
            for f in futures:
                if f.done() and f.exception() is not None:
                    raise f.exception()
            continue
        if phase is None:
            pending -= 1
        elif run in bars:
            bars[run].n = (phase - 1) * M + k + 1
            bars[run].set_postfix_str(f"phase {phase} ({runs.role_of_phase(phase)}) ep {k} "
                                      f"<T/Tmax>_100 = {mean:.3f}", refresh=False)
            bars[run].refresh()
