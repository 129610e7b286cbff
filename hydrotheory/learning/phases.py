"""The alternating training phases of Sec. III.B, one run directory each, several runs in parallel.

Phase 1 trains the pursuer against the frozen uniform evader, phase 2 the evader
against the frozen phase-1 pursuer, and so on; both start at xi = 0 (uniform
policies).  Each phase is a sequence of online-learning episodes of
:func:`hydrotheory.learning.training.train_episodes`; this module adds the bookkeeping:
checkpoints every few hundred episodes and at each phase end
(:mod:`hydrotheory.learning.runs` owns the files), exact resume after a kill, one
process per run with a progress bar each.  Split from :mod:`hydrotheory.learning.training`
so that the learner itself (the compiled loop and its state) reads on its own.
"""
from __future__ import annotations

import os
from collections import deque
from pathlib import Path

import numpy as np

from hydrotheory.learning import runs
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.params import Params
from hydrotheory.agents.policies import Policy
from hydrotheory.learning.runs import RunPlan
from hydrotheory.learning.training import LearnerState, feature_scale, train_episodes
import multiprocessing as mp
from concurrent.futures import ProcessPoolExecutor
import fcntl
from tqdm import tqdm

__all__ = ["train_run", "train_runs"]


# -- alternating phases and the run directory --------------------------------------------------
def _opponent(states: dict, role: str, scale) -> Policy:
    other = "evader" if role == "pursuer" else "pursuer"
    return states[other].policy(scale, name=f"frozen {other}")


def _start_or_resume(params: Params, d: Path, plan: RunPlan, resume: bool):
    """Validate everything and return (manifest, checkpoint) before any file is written."""
    if runs.manifest_path(d).exists():
        if not resume:
            raise HydrotheoryError(f"{d}: a run already exists there; pass resume=True (--resume) to continue it")
        manifest = runs.read_manifest(d)
        runs.check_resumable(manifest, params, plan, d)
        ckpt = runs.read_checkpoint(d, params, plan) if runs.checkpoint_path(d).exists() else None
        return manifest, ckpt
    # A run killed between creating its folder and writing its manifest leaves only the lock and temps.
    if d.exists() and any(p.name != "run.lock" and not p.name.endswith(".tmp") for p in d.iterdir()):
        raise HydrotheoryError(f"{d}: folder exists, is not empty and has no manifest; refusing to write into it")
    return None, None


def train_run(params: Params, out_dir, *, run: int = 0, seed: int = 0, phases: int = 6,
              episodes_per_phase: int = 5000, resume: bool = False, progress=True,
              checkpoint_every: int = 250, trajectory_every: int = 250, trajectory_last: int = 10) -> Path:
    """Train one run of alternating phases (Sec. III.B) into ``out_dir`` (its own run directory).

    Phase 1 trains the pursuer against the frozen uniform evader, phase 2 the
    evader against the frozen phase-1 pursuer, and so on; both start at xi = 0.
    Episode k of phase p draws from ``SeedSequence(seed, spawn_key=(run, p, k))``.
    Checkpoints every ``checkpoint_every`` episodes and at every phase end;
    ``resume=True`` continues from the last checkpoint and ends byte-identical
    to an uninterrupted run (``phases`` may grow on resume).  ``progress`` is a
    bool (tqdm bar) or a callable ``(run, phase, episode, running_mean)``.
    Returns the run directory.
    """
    plan = RunPlan(run=run, seed=seed, phases=phases, episodes_per_phase=episodes_per_phase,
                   checkpoint_every=checkpoint_every, trajectory_every=trajectory_every,
                   trajectory_last=trajectory_last)
    plan.validate()
    d = Path(out_dir)
    if not d.parent.is_dir():
        raise HydrotheoryError(f"output folder {str(d.parent)!r} does not exist")
    manifest, ckpt = _start_or_resume(params, d, plan, resume)
    d.mkdir(exist_ok=True)
    with _locked(d):
        return _train_locked(params, d, plan, manifest, ckpt, progress)


class _locked:
    """An exclusive flock on ``run.lock``: two processes never train the same run (released at death)."""

    def __init__(self, d: Path):
        self.path = d / "run.lock"

    def __enter__(self):

        self.fh = open(self.path, "a")
        try:
            fcntl.flock(self.fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            self.fh.close()
            raise HydrotheoryError(f"{self.path.parent}: another process is training this run") from None
        return self

    def __exit__(self, *exc):
        self.fh.close()


def _train_locked(params, d, plan, manifest, ckpt, progress) -> Path:
    M, c = plan.episodes_per_phase, feature_scale(params)
    if manifest is None:
        manifest = runs.new_manifest(params, plan)
    else:
        manifest["resumed"].append({"time": runs._now(), "git": runs._git_state(), "phases": plan.phases})
        manifest["plan"]["phases"] = plan.phases
        manifest["finished"] = None
    if ckpt is None:
        ckpt = runs.Checkpoint(0, {r: LearnerState.uniform().as_dict() for r in runs.ROLES},
                               np.zeros(0, np.int64), np.zeros(0, bool))
    runs.remove_after(d, ckpt.done, M)
    runs.write_manifest(d, manifest)
    states = {r: LearnerState(**ckpt.states[r]) for r in runs.ROLES}
    T_log, cap_log = [ckpt.T], [ckpt.captured]
    done = ckpt.done
    report = _progress(plan, progress, np.concatenate(T_log) / params.max_decisions, params.max_decisions)
    try:
        while done < plan.phases * M:
            phase, start = done // M + 1, done % M
            role = runs.role_of_phase(phase)
            stop = min(M, (start // plan.checkpoint_every + 1) * plan.checkpoint_every)
            T, cap, trajs = train_episodes(params, role, states[role], _opponent(states, role, c), range(start, stop),
                                           seed=plan.seed, key=(plan.run, phase), record=lambda k: plan.records(phase, k),
                                           on_episode=lambda k, T, cap: report(phase, k, T))
            T_log.append(T)
            cap_log.append(cap)
            done += stop - start
            _save(params, d, plan, phase, start, done, states, T_log, cap_log, trajs, c)
    finally:
        report(None, None, None)
    manifest["finished"] = runs._now()
    runs.write_manifest(d, manifest)
    return d


def _save(params, d, plan, phase, start, done, states, T_log, cap_log, trajs, c) -> None:
    """Write the chunk's trajectories, the log, the phase-end policies; the checkpoint last."""
    M = plan.episodes_per_phase
    runs.write_trajectories(d, phase, trajs)
    T_all, cap_all = np.concatenate(T_log), np.concatenate(cap_log)
    runs.write_episode_log(d, runs.episode_table(plan.run, M, T_all, cap_all, params.max_decisions))
    if done % M == 0:
        runs.write_phase_policies(d, phase, {r: s.as_dict() for r, s in states.items()}, c, plan)
    runs.write_checkpoint(d, runs.Checkpoint(done, {r: s.as_dict() for r, s in states.items()}, T_all, cap_all),
                          params, plan)
    T_log[:] = [T_all]
    cap_log[:] = [cap_all]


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
    """Pool initializer: the progress queue is inherited at process start (no manager process to outlive us)."""
    global _QUEUE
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
               progress: bool = True, **options) -> list[Path]:
    """Train runs 0 .. runs_-1 into ``out_dir/run<r>`` in parallel processes (one tqdm bar each).

    ``workers`` defaults to one process per run, up to 4 per core: a run is
    sequential, so 3 runs on 2 cores finish in 1.5 run-times when the cores are
    shared by 3 processes, against 2 run-times with 2 processes (run 2 waiting).
    Every run is validated (parameters, existing directories, checkpoints) before
    any process starts.  Run r is the same whatever ``workers``: its streams are
    (seed, r, phase, episode).  Extra ``options`` go to :func:`train_run`.
    Returns the run directories.
    """
    out = Path(out_dir)
    if isinstance(runs_, bool) or not isinstance(runs_, int) or runs_ < 1:
        raise HydrotheoryError(f"runs must be an integer >= 1, got {runs_!r}")
    if not out.parent.is_dir():
        raise HydrotheoryError(f"output folder {str(out.parent)!r} does not exist")
    jobs = []
    for r in range(runs_):
        kw = dict(run=r, seed=seed, phases=phases, episodes_per_phase=episodes_per_phase, resume=resume, **options)
        plan = RunPlan(**{k: v for k, v in kw.items() if k in RunPlan.__dataclass_fields__})
        plan.validate()
        _start_or_resume(params, runs.run_dir(out, r), plan, resume)
        jobs.append((params, runs.run_dir(out, r), kw))
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise HydrotheoryError(f"workers must be an integer >= 1, got {workers!r}")
    out.mkdir(exist_ok=True)
    workers = max(1, min(workers or 4 * len(os.sched_getaffinity(0)), runs_))
    if workers == 1:
        for params_, d, kw in jobs:
            train_run(params_, d, progress=progress, **kw)
        return [d for _, d, _ in jobs]
    return _parallel(jobs, workers, progress, phases * episodes_per_phase)


def _parallel(jobs, workers: int, progress: bool, total: int) -> list[Path]:

    ctx = mp.get_context("spawn")
    queue = ctx.Queue()
    try:
        bars = {}
        if progress:
            bars = {kw["run"]: tqdm(total=total, unit="ep", desc=f"run {kw['run']}", position=i, dynamic_ncols=True)
                    for i, (_, _, kw) in enumerate(jobs)}
        with ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_init_worker,
                                 initargs=(queue,)) as pool:
            futures = [pool.submit(_run_worker, job) for job in jobs]
            pending, M = len(jobs), jobs[0][2]["episodes_per_phase"]
            while pending:
                try:
                    run, phase, k, mean = queue.get(timeout=0.5)
                except Exception:        # queue.Empty; also check for a failed worker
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
            for f in futures:
                f.result()
        for bar in bars.values():
            bar.close()
    finally:
        queue.close()
        queue.join_thread()
    return [d for _, d, _ in jobs]
