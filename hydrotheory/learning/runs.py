"""A training run on disk: manifest, episode log, per-phase policies, sampled trajectories, checkpoint.

Layout of one run directory (every file written to a temporary name and renamed)::

    manifest.json                  parameters, seed, run, phase plan, package versions,
                                   git commit + dirty flag, start / resume / end times
    episodes.parquet               one row per finished episode: run, phase, learner,
                                   episode (0-based within its phase), T, T_over_Tmax, captured
    policies/phaseNN_pursuer.npz   both agents' policies at the end of phase NN (1-based),
    policies/phaseNN_evader.npz    loadable by hydrotheory.agents.policies.load_policy
    trajectories/phaseNN_KKKKK.npz the sampled trajectory of episode KKKKK (0-based) of phase NN
    checkpoint.npz                 learner states + episode log so far (the commit point)

The checkpoint is written last at every save, so a run killed at any moment
(even ``kill -9``) restarts from a consistent state; anything written after the
last checkpoint is recomputed identically and overwritten.  Checkpoints carry a
SHA-256 checksum of their arrays, the parameter digest, seed, run and phase
length; a corrupted or foreign one is refused before anything is touched.

Random generators: every learning episode draws from its own stream
``SeedSequence(seed, spawn_key=(run, phase, episode))`` and checkpoints fall
between episodes, so the generator state at a checkpoint is fully determined
by (seed, run, done), which the checkpoint stores; no bit-generator state
needs to be pickled.

This module only reads and writes; the learning itself is in
:mod:`hydrotheory.learning.training`, which imports it.
"""
from __future__ import annotations

import hashlib
import io
import json
import platform
import subprocess
import zipfile
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.sim.game import TRAJECTORY_COLUMNS
from hydrotheory.core.io import atomic_savez, atomic_write_bytes, atomic_write_text
import numba
import pyarrow
import hydrotheory
import pyarrow as pa
import pyarrow.parquet as pq
from hydrotheory.agents.policies import save_policy
import pandas as pd
from hydrotheory.agents.policies import load_policy
from hydrotheory.core.stats import mean_sem

__all__ = ["RUN_FORMAT", "CHECKPOINT_FORMAT", "EPISODE_COLUMNS", "ROLES", "role_of_phase", "RunPlan",
           "Checkpoint", "Trajectory", "RunData", "load_run", "load_runs", "run_dir", "phase_summary"]

RUN_FORMAT = "hydrotheory-run-v1"
CHECKPOINT_FORMAT = "hydrotheory-checkpoint-v1"
TRAJECTORY_FORMAT = "hydrotheory-trajectories-v1"
EPISODE_COLUMNS = ("run", "phase", "learner", "episode", "T", "T_over_Tmax", "captured")
ROLES = ("pursuer", "evader")
_STATE_KEYS = ("xi", "v", "w")


def role_of_phase(phase: int) -> str:
    """Phase 1, 3, 5, ... train the pursuer; 2, 4, 6, ... the evader (Sec. III.B)."""
    return ROLES[(phase - 1) % 2]


def run_dir(out_dir, run: int) -> Path:
    return Path(out_dir) / f"run{run}"


@dataclass(frozen=True)
class RunPlan:
    """What a run does; everything but ``phases`` and ``checkpoint_every`` must match on resume."""

    run: int = 0
    seed: int = 0
    phases: int = 6
    episodes_per_phase: int = 5000
    checkpoint_every: int = 250
    trajectory_every: int = 250
    trajectory_last: int = 10

    def validate(self) -> None:
        for name, lo in (("run", 0), ("seed", 0), ("phases", 1), ("episodes_per_phase", 1),
                         ("checkpoint_every", 1), ("trajectory_every", 1), ("trajectory_last", 0)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < lo:
                raise HydrotheoryError(f"{name} must be an integer >= {lo}, got {value!r}")
        if self.seed >= 2**63:
            raise HydrotheoryError(f"seed must be an integer in [0, 2^63), got {self.seed}")

    def records(self, phase: int, episode: int) -> bool:
        """Whether episode ``episode`` (0-based) of a phase keeps its trajectory."""
        return episode % self.trajectory_every == 0 or episode >= self.episodes_per_phase - self.trajectory_last


# -- paths ------------------------------------------------------------------------------------
def manifest_path(d) -> Path:
    return Path(d) / "manifest.json"


def checkpoint_path(d) -> Path:
    return Path(d) / "checkpoint.npz"


def episodes_path(d) -> Path:
    return Path(d) / "episodes.parquet"


def policy_path(d, phase: int, role: str) -> Path:
    return Path(d) / "policies" / f"phase{phase:02d}_{role}.npz"


def trajectory_path(d, phase: int, episode: int) -> Path:
    return Path(d) / "trajectories" / f"phase{phase:02d}_{episode:05d}.npz"


# -- manifest ---------------------------------------------------------------------------------
def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


def _git_state() -> dict:
    """Commit of the checkout this package runs from, and whether tracked files differ from it."""
    root = Path(__file__).resolve().parents[2]
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True,
                                timeout=10, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=root,
                               capture_output=True, text=True, timeout=10, check=True).stdout.strip() != ""
        return {"commit": commit, "dirty": dirty}
    except (OSError, subprocess.SubprocessError):
        return {"commit": None, "dirty": None}


def _versions() -> dict:

    return {"python": platform.python_version(), "numpy": np.__version__, "numba": numba.__version__,
            "pyarrow": pyarrow.__version__, "hydrotheory": getattr(hydrotheory, "__version__", "unknown")}


def new_manifest(params, plan: RunPlan) -> dict:
    return {"format": RUN_FORMAT, "plan": plan.__dict__.copy(), "params": params.to_dict(),
            "params_digest": params.digest(), "versions": _versions(), "git": _git_state(),
            "started": _now(), "resumed": [], "finished": None}


def write_manifest(d, manifest: dict) -> None:
    atomic_write_text(manifest_path(d), json.dumps(manifest, indent=2, sort_keys=True) + "\n")


def read_manifest(d) -> dict:
    path = manifest_path(d)
    try:
        manifest = json.loads(path.read_text())
    except FileNotFoundError:
        raise HydrotheoryError(f"{path}: no manifest; not a training run directory") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise HydrotheoryError(f"{path}: unreadable manifest ({exc})") from None
    if not isinstance(manifest, dict) or manifest.get("format") != RUN_FORMAT:
        raise HydrotheoryError(f"{path}: not a hydrotheory run manifest (format != {RUN_FORMAT!r})")
    return manifest


def check_resumable(manifest: dict, params, plan: RunPlan, where) -> None:
    """Refuse to resume a run with other parameters or another plan than it was started with."""
    if manifest.get("params_digest") != params.digest() or manifest.get("params") != params.to_dict():
        old = manifest.get("params", {})
        new = params.to_dict()
        diff = [f"{s}.{k}" for s in new for k in new[s] if old.get(s, {}).get(k) != new[s][k]]
        raise HydrotheoryError(f"{where}: cannot resume with other parameters than the run was started with "
                               f"(differs: {', '.join(diff) or 'sections'})")
    stored = manifest.get("plan", {})
    for name in ("run", "seed", "episodes_per_phase", "trajectory_every", "trajectory_last"):
        if stored.get(name) != getattr(plan, name):
            raise HydrotheoryError(f"{where}: cannot resume with {name} = {getattr(plan, name)}; "
                                   f"the run was started with {name} = {stored.get(name)}")


# -- checkpoint -------------------------------------------------------------------------------
@dataclass
class Checkpoint:
    """Everything needed to continue a run: finished episodes, learner states, the log so far."""

    done: int                                   # finished episodes over all phases
    states: dict                                # role -> {"xi", "v", "w"} on scaled features
    T: np.ndarray                               # (done,) int64
    captured: np.ndarray                        # (done,) bool


def _checksum(arrays: dict) -> str:
    h = hashlib.sha256()
    for key in sorted(arrays):
        a = np.ascontiguousarray(arrays[key])
        h.update(f"{key}|{a.dtype.str}|{a.shape}|".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def write_checkpoint(d, ckpt: Checkpoint, params, plan: RunPlan) -> None:
    arrays = {"params_digest": np.array(params.digest()), "seed": np.array(plan.seed, dtype=np.uint64),
              "run": np.array(plan.run, dtype=np.int64), "done": np.array(ckpt.done, dtype=np.int64),
              "episodes_per_phase": np.array(plan.episodes_per_phase, dtype=np.int64),
              "T": np.asarray(ckpt.T, dtype=np.int64), "captured": np.asarray(ckpt.captured, dtype=bool)}
    for role in ROLES:
        for key in _STATE_KEYS:
            arrays[f"{role}_{key}"] = np.asarray(ckpt.states[role][key], dtype=np.float64)
    atomic_savez(checkpoint_path(d), format=np.array(CHECKPOINT_FORMAT), checksum=np.array(_checksum(arrays)),
                 **arrays)


def read_checkpoint(d, params, plan: RunPlan) -> Checkpoint:
    """Load and verify the checkpoint; refuse a corrupted or foreign one with a clear message."""
    path = checkpoint_path(d)
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files}
    except FileNotFoundError:
        raise HydrotheoryError(f"{path}: no checkpoint to resume from") from None
    except (ValueError, OSError, EOFError, KeyError, zipfile.BadZipFile) as exc:
        raise HydrotheoryError(f"{path}: corrupted checkpoint, refused ({exc})") from None
    if "format" not in arrays or str(arrays.pop("format")) != CHECKPOINT_FORMAT:
        raise HydrotheoryError(f"{path}: not a hydrotheory checkpoint (missing or foreign 'format')")
    stored = str(arrays.pop("checksum", ""))
    if stored != _checksum(arrays):
        raise HydrotheoryError(f"{path}: corrupted checkpoint, refused (checksum mismatch)")
    checks = {"params_digest": params.digest(), "seed": plan.seed, "run": plan.run,
              "episodes_per_phase": plan.episodes_per_phase}
    for key, want in checks.items():
        got = arrays[key].item() if key != "params_digest" else str(arrays[key])
        if got != want:
            raise HydrotheoryError(f"{path}: checkpoint belongs to another run ({key} = {got!r}, expected {want!r})")
    done = int(arrays["done"])
    if arrays["T"].shape != (done,) or arrays["captured"].shape != (done,):
        raise HydrotheoryError(f"{path}: corrupted checkpoint, refused (log length != {done})")
    states = {role: {key: np.array(arrays[f"{role}_{key}"]) for key in _STATE_KEYS} for role in ROLES}
    return Checkpoint(done, states, np.array(arrays["T"]), np.array(arrays["captured"]))


# -- episode log, policies, trajectories ------------------------------------------------------
def episode_table(run: int, episodes_per_phase: int, T, captured, max_decisions: int):
    """The episode log as a pyarrow Table with :data:`EPISODE_COLUMNS`."""

    T = np.asarray(T, dtype=np.int64)
    n = len(T)
    idx = np.arange(n)
    phase = (idx // episodes_per_phase + 1).astype(np.int64)
    learner = pa.array([role_of_phase(int(p)) for p in phase], type=pa.string()).dictionary_encode()
    return pa.table({"run": np.full(n, run, dtype=np.int64), "phase": phase, "learner": learner,
                     "episode": (idx % episodes_per_phase).astype(np.int64), "T": T,
                     "T_over_Tmax": T / float(max_decisions), "captured": np.asarray(captured, dtype=bool)})


def write_episode_log(d, table) -> None:

    buf = io.BytesIO()
    pq.write_table(table, buf)
    atomic_write_bytes(episodes_path(d), buf.getvalue())


def write_phase_policies(d, phase: int, states: dict, scale: np.ndarray, plan: RunPlan) -> None:
    """Both agents at the end of ``phase``: raw-feature xi and critic, plus the learner's own arrays."""

    for role in ROLES:
        st = states[role]
        save_policy(policy_path(d, phase, role), st["xi"] * scale, critic=st["v"] * scale,
                    advantage=st["w"] * scale, feature_scale=scale, xi_scaled=st["xi"], critic_scaled=st["v"],
                    advantage_scaled=st["w"], role=np.array(role), phase=np.array(phase), run=np.array(plan.run),
                    seed=np.array(plan.seed, dtype=np.uint64), learner=np.array(role_of_phase(phase)))


def write_trajectories(d, phase: int, items: list) -> None:
    """Sampled trajectories ``items = [(episode, T, captured, rows), ...]``, one file per episode.

    One file per episode (not per checkpoint chunk) keeps the directory the same
    whatever the checkpoint spacing, before and after a resume.
    """
    for item in items:
        _write_trajectory_file(trajectory_path(d, phase, item[0]), phase, [item])


def _write_trajectory_file(path, phase: int, items: list) -> None:
    lengths = np.array([len(it[3]) for it in items], dtype=np.int64)
    arrays = {"format": np.array(TRAJECTORY_FORMAT), "columns": np.array(TRAJECTORY_COLUMNS),
              "phase": np.array(phase, dtype=np.int64),
              "episodes": np.array([it[0] for it in items], dtype=np.int64),
              "T": np.array([it[1] for it in items], dtype=np.int64),
              "captured": np.array([it[2] for it in items], dtype=bool),
              "offsets": np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64),
              "rows": np.concatenate([it[3] for it in items]).astype(np.float32)}
    buf = io.BytesIO()
    np.savez_compressed(buf, **arrays)
    atomic_write_bytes(path, buf.getvalue())


def remove_after(d, done: int, episodes_per_phase: int) -> None:
    """Delete files written after the checkpoint at ``done`` episodes (they are recomputed) and stale temps."""
    d = Path(d)
    for sub in ("trajectories", "policies"):
        for path in (d / sub).glob("*.npz") if (d / sub).is_dir() else ():
            stem = path.stem                      # phaseNN_SSSSS or phaseNN_role
            phase = int(stem[5:7])
            tail = stem[8:]
            first = (phase - 1) * episodes_per_phase + (int(tail) if tail.isdigit() else episodes_per_phase - 1)
            if first >= done:
                path.unlink()
    for tmp in list(d.glob(".*.tmp")) + list(d.glob("*/.*.tmp")):
        tmp.unlink()


# -- reading a run back -----------------------------------------------------------------------
@dataclass(frozen=True)
class Trajectory:
    """One sampled episode: ``data`` has shape (T + 1, 12), columns ``TRAJECTORY_COLUMNS``."""

    run: int
    phase: int
    episode: int
    learner: str
    T: int
    captured: bool
    data: np.ndarray


@dataclass
class RunData:
    """A run read back: ``episodes`` (pandas DataFrame), ``policies[(phase, role)]`` (Policy),
    ``policy_files[(phase, role)]`` (paths), ``trajectories`` (list of :class:`Trajectory`)."""

    path: Path
    manifest: dict
    episodes: object
    policies: dict = field(default_factory=dict)
    policy_files: dict = field(default_factory=dict)
    trajectories: list = field(default_factory=list)

    @property
    def run(self) -> int:
        return int(self.manifest["plan"]["run"])

    @property
    def complete(self) -> bool:
        return self.manifest.get("finished") is not None


def load_run(d) -> RunData:
    """Read one run directory (complete or not) back into memory."""


    d = Path(d)
    manifest = read_manifest(d)
    run = int(manifest["plan"]["run"])
    path = episodes_path(d)
    episodes = pd.read_parquet(path) if path.exists() else pd.DataFrame(columns=list(EPISODE_COLUMNS))
    if "learner" in episodes:
        episodes["learner"] = episodes["learner"].astype(str)
    data = RunData(d, manifest, episodes)
    for path in sorted((d / "policies").glob("phase*_*.npz")):
        key = (int(path.stem[5:7]), path.stem[8:])
        data.policy_files[key] = path
        data.policies[key] = load_policy(path)
    for path in sorted((d / "trajectories").glob("phase*_*.npz")):
        with np.load(path, allow_pickle=False) as z:
            if str(z["format"]) != TRAJECTORY_FORMAT:
                raise HydrotheoryError(f"{path}: not a hydrotheory trajectory file")
            phase, off, rows = int(z["phase"]), z["offsets"], z["rows"].astype(np.float64)
            for i, ep in enumerate(z["episodes"]):
                data.trajectories.append(Trajectory(run, phase, int(ep), role_of_phase(phase), int(z["T"][i]),
                                                    bool(z["captured"][i]), rows[off[i]:off[i + 1]]))
    return data


def load_runs(out_dir) -> list[RunData]:
    """Every ``run*`` directory under ``out_dir`` (as written by ``train_runs``), ordered by run."""
    dirs = [p for p in Path(out_dir).glob("run*") if (p / "manifest.json").exists()]
    if not dirs:
        raise HydrotheoryError(f"{out_dir}: no run directories (run0, run1, ...) with a manifest")
    runs = [load_run(p) for p in dirs]
    return sorted(runs, key=lambda r: r.run)


# -- summaries ----------------------------------------------------------------------------------
def phase_summary(episodes, last: int = 500):
    """Mean T/Tmax over the last ``last`` episodes of every (run, phase), with its standard error.

    ``episodes``: a DataFrame with :data:`EPISODE_COLUMNS` (one or more runs).
    Returns a DataFrame with columns run, phase, learner, episodes, mean_T_over_Tmax,
    sem (sample std / sqrt(n); NaN for a single episode), sorted by run and phase.
    A phase still in progress uses the episodes it has.
    """

    if isinstance(last, bool) or not isinstance(last, (int, np.integer)) or last < 1:
        raise HydrotheoryError(f"last must be an integer >= 1, got {last!r}")
    missing = [c for c in ("run", "phase", "episode", "T_over_Tmax") if c not in episodes]
    if missing:
        raise HydrotheoryError(f"episode table lacks column(s) {', '.join(missing)}")
    cols = ["run", "phase", "learner", "episodes", "mean_T_over_Tmax", "sem"]
    rows = []
    for (run, phase), g in episodes.groupby(["run", "phase"], sort=True):
        x = g.sort_values("episode")["T_over_Tmax"].to_numpy(dtype=np.float64)[-last:]
        mean, sem = mean_sem(x)
        rows.append((int(run), int(phase), role_of_phase(int(phase)), len(x), mean, sem))
    return pd.DataFrame(rows, columns=cols)
