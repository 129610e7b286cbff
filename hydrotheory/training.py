r"""Online learning against a frozen opponent, and the alternating phases of Sec. III.B.

One learning episode (:func:`learn_episode`) is the game loop of
:func:`hydrotheory.game.run_episode` with the natural actor-critic update of
:mod:`hydrotheory.nac` after every decision, all in one compiled call.

Credit assignment and the end of a game
---------------------------------------
Rewards are -1 per decision for the pursuer and +1 for the evader (Sec. III),
so an undiscounted return is -T / +T.  The learner discounts with gamma < 1
(``learner.gamma``) and assigns credit with eligibility traces (``learner.lam``):
a game lasts up to 5000 decisions, and one-step TD errors alone would move the
critic's information back by one decision per update.

* **Capture is terminal**: V(terminal) = 0 in the last TD error.
* **The cap Tmax is a truncation, not a terminal state.**  The observation
  carries no clock, so a time-out state is indistinguishable from any other;
  treating it as terminal would make the critic's target depend on a time it
  cannot see (Pardo et al., "Time limits in reinforcement learning", ICML 2018).
  The last TD error therefore bootstraps from V(o_T).  The evader's win at
  Tmax is still its largest return, since every decision it survives pays +1.

Feature scales
--------------
The raw features of Table I span very different ranges (Rhat = |D|/R^2 from
0.03 to 12, omega up to +-24 near contact, the harmonics within [-1, 1]).  The
stochastic updates of v and w are stable only when alpha |X|^2 stays below about
one, so the learner works on X = c * F with fixed scales c (``feature_scale``)
that bring Rhat and omega, and their memories, to order one.  This is a linear
change of variables: the saved policy ``xi_raw = xi * c`` (per column) acts on
the foundation's raw features and is exactly the policy that was played.
"""
from __future__ import annotations

import os
from collections import deque
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hydrotheory._jit import jit
from hydrotheory.dynamics import TAU, W_E, W_P, advance, phys_array
from hydrotheory.errors import HydrotheoryError
from hydrotheory.game import TRAJECTORY_COLUMNS, random_start, record_row, sense_into
from hydrotheory.geometry import bearing_angle
from hydrotheory.nac import GAMMA, compatible_features, hyper_array, nac_update, td_error
from hydrotheory import runs
from hydrotheory.params import Params
from hydrotheory.policies import (N_ACTIONS, SOFTMAX, Policy, choose_action, needs_features, sample_from,
                                  softmax_policy, softmax_probs)
from hydrotheory.runs import RunPlan
from hydrotheory.sensing import N_FEATURES

__all__ = ["learn_episode", "LearnerState", "LearnerResult", "feature_scale", "episode_stream",
           "train_episodes", "train_learner", "train_run", "train_runs"]


@jit
def _scaled(F, c, X):
    for j in range(N_FEATURES):
        X[j] = c[j] * F[j]


# learn_episode calls kernels of nac.py, policies.py, dynamics.py; hydrotheory._jit keys the
# on-disk cache on every package source, so an edit to any of them recompiles it.
@jit
def learn_episode(s, phys, mu, max_decisions, learner_is_pursuer, c, hp, xi, v, w,
                  ko, io, wo, opp_feat, rng, traj):
    """Play one game from state ``s`` while the learner updates (xi, v, w) in place.

    ``c``: feature scales (13,); ``hp``: :func:`hydrotheory.nac.hyper_array`;
    ``xi`` (3, 13), ``v`` (13,), ``w`` (3, 13): the learner's actor, critic and
    advantage weights on the scaled features; (ko, io, wo): the frozen
    opponent's policy arrays, ``opp_feat`` whether it senses.  The random
    stream is consumed as in ``run_episode``: pursuer's action, evader's
    action, substep noise.  Returns (T, captured).
    """
    F = np.zeros(N_FEATURES)          # learner's raw features (with memory)
    F_next = np.zeros(N_FEATURES)
    X = np.zeros(N_FEATURES)          # scaled features
    X_next = np.zeros(N_FEATURES)
    Fo = np.zeros(N_FEATURES)         # opponent's features
    e = np.zeros(N_FEATURES)
    z = np.zeros((3, N_FEATURES))
    psi = np.zeros((3, N_FEATURES))
    probs = np.zeros(3)
    oprobs = np.zeros(3)
    pst = np.zeros(1)
    reward = -1.0 if learner_is_pursuer else 1.0
    half_o = 0.5 * phys[TAU] * (phys[W_E] if learner_is_pursuer else phys[W_P])
    record = traj.shape[0] > 0
    sense_into(F, s, learner_is_pursuer, phys, mu, True)
    _scaled(F, c, X)
    for k in range(max_decisions):
        if opp_feat:
            sense_into(Fo, s, not learner_is_pursuer, phys, mu, k == 0)
        if learner_is_pursuer:
            softmax_probs(xi, X, probs)
            a_p = sample_from(probs, rng.random())
            bear_e = bearing_angle(s[3], s[4], s[5], s[0], s[1])
            a_e = choose_action(ko, io, wo, k, Fo, bear_e, half_o, pst, oprobs, rng)
            a = a_p
        else:
            bear_p = bearing_angle(s[0], s[1], s[2], s[3], s[4])
            a_p = choose_action(ko, io, wo, k, Fo, bear_p, half_o, pst, oprobs, rng)
            softmax_probs(xi, X, probs)
            a_e = sample_from(probs, rng.random())
            a = a_e
        if record:
            record_row(traj, k, s, phys[TAU], a_p, a_e)
        captured = advance(s, a_p, a_e, phys, rng)
        if not captured:
            F_next[:] = F
            sense_into(F_next, s, learner_is_pursuer, phys, mu, False)
            _scaled(F_next, c, X_next)
        compatible_features(X, probs, a, psi)
        delta = td_error(reward, v, X, X_next, hp[GAMMA], captured)
        nac_update(xi, v, w, e, z, X, psi, delta, hp)
        if captured:
            if record:
                record_row(traj, k + 1, s, phys[TAU], -1, -1)
            return k + 1, True
        F[:] = F_next
        X[:] = X_next
    if record:
        record_row(traj, max_decisions, s, phys[TAU], -1, -1)
    return max_decisions, False


# -- the learner's state and one learner against a frozen opponent ----------------------------
@dataclass
class LearnerState:
    """Actor ``xi`` (3, 13), critic ``v`` (13,), advantage weights ``w`` (3, 13), on scaled features."""

    xi: np.ndarray
    v: np.ndarray
    w: np.ndarray

    @classmethod
    def uniform(cls) -> "LearnerState":
        """xi = 0: pi(a|o) = 1/3 for every observation (Sec. III.B), critic and w zero."""
        return cls(np.zeros((N_ACTIONS, N_FEATURES)), np.zeros(N_FEATURES), np.zeros((N_ACTIONS, N_FEATURES)))

    @classmethod
    def from_raw(cls, xi, critic=None, advantage=None, *, scale) -> "LearnerState":
        """From weights on the raw features (what policy files hold); exact for power-of-two scales."""
        c = np.asarray(scale)
        xi = softmax_policy(xi).weights / c
        v = np.zeros(N_FEATURES) if critic is None else np.array(critic, dtype=np.float64).reshape(N_FEATURES) / c
        w = (np.zeros((N_ACTIONS, N_FEATURES)) if advantage is None
             else np.array(advantage, dtype=np.float64).reshape(N_ACTIONS, N_FEATURES) / c)
        return cls(np.ascontiguousarray(xi), v, w)

    def copy(self) -> "LearnerState":
        return LearnerState(self.xi.copy(), self.v.copy(), self.w.copy())

    def as_dict(self) -> dict:
        return {"xi": self.xi, "v": self.v, "w": self.w}

    def policy(self, scale, name: str = "softmax-linear") -> Policy:
        """The softmax-linear policy being played, on the foundation's raw features."""
        return Policy(SOFTMAX, weights=np.ascontiguousarray(self.xi * scale), name=name)


def feature_scale(params: Params) -> np.ndarray:
    """Scales c of the 13 features inside the learner (module docstring): Rhat, omega and memories."""
    c = np.ones(N_FEATURES)
    c[[0, 6]] = params.learner.scale_Rhat
    c[[5, 11]] = params.learner.scale_omega
    return c


def episode_stream(seed: int, key: tuple) -> np.random.Generator:
    """Random stream of one learning episode: ``SeedSequence(seed, spawn_key=key)``, e.g. (run, phase, episode)."""
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed, spawn_key=tuple(int(k) for k in key))))


def _check_role(role: str) -> bool:
    if role not in ("pursuer", "evader"):
        raise HydrotheoryError(f"learner role must be 'pursuer' or 'evader', got {role!r}")
    return role == "pursuer"


def train_episodes(params: Params, role: str, state: LearnerState, opponent: Policy, episodes, *,
                   seed: int, key: tuple = (), record=None, on_episode=None):
    """Online learning over ``episodes`` (iterable of ints); ``state`` is updated in place.

    Episode ``k`` draws from ``episode_stream(seed, key + (k,))``.  ``record(k)``
    says whether to keep its trajectory; ``on_episode(k, T, captured)`` is called
    after each.  Returns (T, captured, trajectories) with trajectories a list of
    (k, T, captured, rows).
    """
    is_p = _check_role(role)
    phys, mu, n_max = phys_array(params), params.features.mu, params.max_decisions
    c, hp = feature_scale(params), hyper_array(params.learner)
    full = np.zeros((n_max + 1, len(TRAJECTORY_COLUMNS)))
    none = np.zeros((0, len(TRAJECTORY_COLUMNS)))
    opp_feat = needs_features(opponent.kind)
    Ts, caps, trajs = [], [], []
    for k in episodes:
        rng = episode_stream(seed, tuple(key) + (k,))
        s = random_start(params, rng)
        keep = record is not None and record(k)
        T, cap = learn_episode(s, phys, mu, n_max, is_p, c, hp, state.xi, state.v, state.w,
                               opponent.kind, opponent.ints, opponent.weights, opp_feat, rng, full if keep else none)
        Ts.append(T)
        caps.append(cap)
        if keep:
            trajs.append((k, int(T), bool(cap), full[:T + 1].copy()))
        if on_episode is not None:
            on_episode(k, T, cap)
    return np.array(Ts, dtype=np.int64), np.array(caps, dtype=bool), trajs


@dataclass(frozen=True)
class LearnerResult:
    """What :func:`train_learner` returns: weights on the raw features and the episode log."""

    xi: np.ndarray           # (3, 13) actor on raw features: softmax_policy(xi) plays it
    critic: np.ndarray       # (13,) V(o) = critic . F(o)
    advantage: np.ndarray    # (3, 13) last natural-gradient estimate, raw coordinates
    state: LearnerState      # the learner's own arrays (exact continuation)
    T: np.ndarray            # (episodes,) durations in decisions
    captured: np.ndarray     # (episodes,) bool

    @property
    def policy(self) -> Policy:
        return softmax_policy(self.xi)


def train_learner(params: Params, role: str, opponent: Policy, episodes: int, *, seed: int = 0,
                  key: tuple = (0,), xi=None, critic=None, state: LearnerState | None = None,
                  progress: bool = False) -> LearnerResult:
    """Train one learner (``"pursuer"`` or ``"evader"``) against a frozen ``opponent`` for ``episodes`` games.

    Starts from ``state`` (exact), or from raw-feature ``xi`` / ``critic``
    (e.g. a policy file's arrays), or uniform.  Episode k uses the stream
    ``SeedSequence(seed, spawn_key=key + (k,))``.  Used for best responses.
    """
    _check_role(role)
    if isinstance(episodes, bool) or int(episodes) != episodes or episodes < 0:
        raise HydrotheoryError(f"episodes must be an integer >= 0, got {episodes!r}")
    c = feature_scale(params)
    if state is not None:
        st = state.copy()
    elif xi is not None:
        st = LearnerState.from_raw(xi, critic, scale=c)
    else:
        st = LearnerState.uniform()
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=int(episodes), unit="ep", desc=f"{role} vs {opponent.name or 'opponent'}")
    try:
        T, cap, _ = train_episodes(params, role, st, opponent, range(int(episodes)), seed=seed, key=key,
                                   on_episode=(lambda k, T, cap: bar.update(1)) if bar else None)
    finally:
        if bar is not None:
            bar.close()
    return LearnerResult(st.xi * c, st.v * c, st.w * c, st, T, cap)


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
        import fcntl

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
        from tqdm import tqdm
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
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    ctx = mp.get_context("spawn")
    queue = ctx.Queue()
    try:
        bars = {}
        if progress:
            from tqdm import tqdm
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
