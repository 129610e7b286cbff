"""A training run on disk: manifest, episode log, per-phase policies, sampled trajectories, checkpoint.

Layout of one run directory (every file written to a temporary name and renamed)::

    manifest.json                  parameters, seed, run, phase plan, package versions,
                                   git commit + dirty flag, start / resume / end times,
                                   size and SHA-256 of every other file ("files")
    episodes.parquet               one row per finished episode: run, phase, learner,
                                   episode (0-based within its phase), T, T_over_Tmax, captured,
                                   labels (the bits of hydrotheory.sim.recognisers.LABELS, -1:
                                   not labelled) and one boolean column per label (null where
                                   not labelled: teams, or games logged before labels existed)
    policies/phaseNN_pursuer.npz   both agents' policies at the end of phase NN (1-based),
    policies/phaseNN_evader.npz    loadable by hydrotheory.agents.policies.load_policy
    trajectories/phaseNN_KKKKK.npz the sampled trajectory of episode KKKKK (0-based) of phase NN
    checkpoint.npz                 learner states + episode log so far (the commit point)

The checkpoint is written last at every save, so a run killed at any moment
(even ``kill -9``) restarts from a consistent state; anything written after the
last checkpoint is recomputed identically and overwritten (never deleted first).
Checkpoints carry a SHA-256 checksum of their arrays, the parameter digest,
seed, run and phase length; a foreign one is refused before anything is touched.

Integrity: the manifest's ``files`` table holds the size and SHA-256 of every
file of the run, updated at every save just before the checkpoint, so it always
covers every file the checkpoint counts on.  On resume :func:`inspect_run` checks
them: a damaged or missing checkpoint is rebuilt from the last phase end (its
policy files hold both learners' states, ``episodes.parquet`` the log), the
episode log from the checkpoint, and policies or trajectories by replaying their
phases (:mod:`hydrotheory.learning.phases`).

Random generators: every learning episode draws from its own stream
``SeedSequence(seed, spawn_key=(run, phase, episode))`` and checkpoints fall
between episodes, so the generator state at a checkpoint is fully determined
by (seed, run, done), which the checkpoint stores; no bit-generator state
needs to be pickled.

This module only reads and writes; the learning itself is in
:mod:`hydrotheory.learning.training`, the phases that use these files in
:mod:`hydrotheory.learning.phases`.
"""
from __future__ import annotations

import fcntl

import io
import json
import platform
import re
import subprocess
import zipfile
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from hydrotheory.core.errors import ForeignWorkError, HydrotheoryError
from hydrotheory.sim.game import TRAJECTORY_COLUMNS
from hydrotheory.sim.recognisers import LABELS, UNLABELLED
from hydrotheory.core.io import (array_checksum, atomic_savez, atomic_write_bytes, atomic_write_text, record_problem,
                                 remove_stale_temps)
from hydrotheory.physics.sensing import N_FEATURES, feature_width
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
           "Checkpoint", "Trajectory", "RunData", "load_run", "load_runs", "run_dir", "phase_summary",
           "RunState", "inspect_run", "CheckpointDamaged", "ManifestDamaged", "RunLock", "array_checksum",
           "start_record", "start_arrays", "seal_checkpoint", "open_checkpoint",
           "check_checkpoint_owner", "ForeignCheckpoint", "recorded_scheme"]

RUN_FORMAT = "hydrotheory-run-v1"
CHECKPOINT_FORMAT = "hydrotheory-checkpoint-v1"
TRAJECTORY_FORMAT = "hydrotheory-trajectories-v1"
EPISODE_COLUMNS = ("run", "phase", "learner", "episode", "T", "T_over_Tmax", "captured", "labels", *LABELS)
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


def new_manifest(params, plan: RunPlan, start: dict | None = None) -> dict:
    """A run's manifest before its first file; ``scheme`` is the paper's alternating phases unless a
    scheme's writer (MMD, PSRO) replaces it with its own name and hyperparameters.  ``start``: the
    :func:`start_record` of a run whose learner starts from a saved policy (absent: both uniform)."""
    manifest = {"format": RUN_FORMAT, "scheme": "alternating", "plan": plan.__dict__.copy(),
                "params": params.to_dict(), "params_digest": params.digest(), "versions": _versions(),
                "git": _git_state(), "started": _now(), "resumed": [], "finished": None, "files": {}}
    if start is not None:
        manifest["start"] = start
    return manifest


def write_manifest(d, manifest: dict) -> None:
    atomic_write_text(manifest_path(d), json.dumps(manifest, indent=2, sort_keys=True) + "\n")


_PLAN_KEYS = ("run", "seed", "phases", "episodes_per_phase", "trajectory_every", "trajectory_last")


def read_manifest(d) -> dict:
    """The run's manifest, refused with one line if unreadable or not a complete run manifest."""
    path = manifest_path(d)
    try:
        manifest = json.loads(path.read_text())
    except FileNotFoundError:
        raise HydrotheoryError(f"{path}: no manifest; not a training run directory") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ManifestDamaged(f"{path}: unreadable manifest ({exc})") from None
    if not isinstance(manifest, dict) or manifest.get("format") != RUN_FORMAT:
        raise ForeignWorkError(f"{path}: not a hydrotheory run manifest (format != {RUN_FORMAT!r})")
    plan = manifest.get("plan")
    if not isinstance(plan, dict) or not all(isinstance(plan.get(k), int) for k in _PLAN_KEYS):
        raise HydrotheoryError(f"{path}: malformed manifest, 'plan' must hold the integers {', '.join(_PLAN_KEYS)}")
    if not isinstance(manifest.get("params"), dict) or not isinstance(manifest.get("files", {}), dict):
        raise HydrotheoryError(f"{path}: malformed manifest ('params' and 'files' must be tables)")
    return manifest


def read_scheme_manifest(d, fmt: str, table: str, scheme: str) -> dict:
    """The manifest of a run directory of another scheme (format ``fmt``, holding the table
    ``table``), refused in one line if it is not one."""
    path = manifest_path(d)
    try:
        manifest = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise ManifestDamaged(f"{path}: unreadable manifest ({exc})") from None
    if not isinstance(manifest, dict) or manifest.get("format") != fmt or not isinstance(manifest.get(table), dict):
        raise ForeignWorkError(f"{path}: not {scheme} run manifest (format != {fmt!r})")
    return manifest


def recorded_scheme(d) -> str:
    """The name of the learning scheme a run folder's manifest records (``"scheme"``).  A manifest
    that cannot be read or records no scheme is refused in one line naming the file: every run
    folder this package writes records its scheme, so one without it is damaged or foreign."""
    path = manifest_path(d)
    try:
        manifest = json.loads(path.read_text())
    except FileNotFoundError:
        raise HydrotheoryError(f"{path}: no manifest; not a training run directory") from None
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise ManifestDamaged(f"{path}: unreadable manifest ({exc})") from None
    name = manifest.get("scheme") if isinstance(manifest, dict) else None
    if not isinstance(name, str) or not name:
        raise ManifestDamaged(f"{path}: records no learning scheme ('scheme')")
    return name


def _param_diff(old: dict, new: dict) -> list[str]:
    """Fields whose stored and requested values differ (compared as JSON, so 4 and 4.0 differ)."""
    names = {f"{s}.{k}" for tree in (old, new) for s, sub in tree.items() if isinstance(sub, dict) for k in sub}
    return sorted(n for n in names if json.dumps(_lookup(old, n)) != json.dumps(_lookup(new, n)))


def check_resumable(manifest: dict, params, plan: RunPlan, where, start: dict | None = None) -> None:
    """Refuse to resume a run with other parameters or another plan than it was started with, or
    from another saved policy (``start``; None: as the run was started)."""
    if start is not None and manifest.get("start") != start:
        stored = manifest.get("start")
        was = (f"from {stored['source'].get('target', '?')!r}" if isinstance(stored, dict)
               and isinstance(stored.get("source"), dict) else "with both learners uniform")
        raise ForeignWorkError(f"{where}: cannot resume from the {start['role']} policy "
                               f"{start['source'].get('target', '?')!r}; the run was started {was}")
    if manifest.get("params_digest") != params.digest() or manifest.get("params") != params.to_dict():
        diff = _param_diff(manifest.get("params", {}), params.to_dict())
        shown = ", ".join(f"{n} = {_lookup(params.to_dict(), n)!r} (run: {_lookup(manifest['params'], n)!r})"
                          for n in diff[:3])
        raise ForeignWorkError(f"{where}: cannot resume with other parameters than the run was started with "
                               f"({shown or 'the stored digest differs'})")
    stored = manifest["plan"]
    for name in ("run", "seed", "episodes_per_phase", "trajectory_every", "trajectory_last"):
        if stored.get(name) != getattr(plan, name):
            raise ForeignWorkError(f"{where}: cannot resume with {name} = {getattr(plan, name)}; "
                                   f"the run was started with {name} = {stored.get(name)}")
    if plan.phases < stored["phases"]:
        raise ForeignWorkError(f"{where}: cannot resume with phases = {plan.phases}; the run was started with "
                               f"phases = {stored['phases']} (phases can only grow)")


def _lookup(tree: dict, name: str):
    section, _, key = name.partition(".")
    sub = tree.get(section)
    return sub.get(key) if isinstance(sub, dict) else None


# -- checkpoint -------------------------------------------------------------------------------
@dataclass
class Checkpoint:
    """Everything needed to continue a run: finished episodes, learner states, the log so far."""

    done: int                                   # finished episodes over all phases
    states: dict                                # role -> {"xi", "v", "w"} on scaled features
    T: np.ndarray                               # (done,) int64
    captured: np.ndarray                        # (done,) bool
    labels: np.ndarray | None = None            # (done,) int64 label bits; None: all unlabelled

    def __post_init__(self):
        if self.labels is None:
            self.labels = np.full(len(self.T), UNLABELLED, dtype=np.int64)

    @classmethod
    def start(cls, width: int = N_FEATURES, start: dict | None = None) -> "Checkpoint":
        """Nothing done yet: both learners uniform (xi = 0, critic and advantage 0), on features
        ``width`` wide (13, or 31 for ``features.set = "extended"``); a :func:`start_record` puts its
        role's learner at its saved state instead."""
        zero = {"xi": np.zeros((3, width)), "v": np.zeros(width), "w": np.zeros((3, width))}
        states = {r: {k: a.copy() for k, a in zero.items()} for r in ROLES}
        if start is not None:
            states[start["role"]] = start_arrays(start, width)
        return cls(0, states, np.zeros(0, np.int64), np.zeros(0, bool), np.zeros(0, np.int64))


# -- a run that starts one learner from a saved policy -----------------------------------------
def start_record(role: str, state: dict, source: dict) -> dict:
    """What a run starting ``role``'s learner at ``state`` ({"xi", "v", "w"} on the scaled features)
    keeps in its manifest: the arrays themselves (JSON floats read back exactly, so a replay or a
    repair starts where training did) and ``source``, the file they came from and its sha256."""
    if role not in ROLES:
        raise HydrotheoryError(f"a run's start role must be one of {ROLES}, got {role!r}")
    return {"role": role, "source": dict(source),
            **{k: np.asarray(state[k], dtype=np.float64).tolist() for k in ("xi", "v", "w")}}


def start_arrays(start: dict, width: int) -> dict:
    """The {"xi", "v", "w"} arrays of a :func:`start_record`, checked against the feature width."""
    try:
        arrays = {k: np.array(start[k], dtype=np.float64) for k in ("xi", "v", "w")}
    except (KeyError, TypeError, ValueError) as exc:
        raise ManifestDamaged(f"the run's start record is not readable ({type(exc).__name__})") from None
    shapes = {"xi": (3, width), "v": (width,), "w": (3, width)}
    if any(arrays[k].shape != shapes[k] or not np.isfinite(arrays[k]).all() for k in arrays):
        raise ManifestDamaged(f"the run's start record does not hold finite arrays of {width} features")
    return arrays


class ManifestDamaged(HydrotheoryError):
    """A run folder whose manifest is unreadable or missing while files of the run are there: the run
    cannot be checked against its plan, so it is neither continued nor overwritten unasked."""


class CheckpointDamaged(HydrotheoryError):
    """The checkpoint is missing, truncated or fails its checksum (it can be rebuilt)."""

    def __init__(self, path, problem: str):
        message = f"{path}: no checkpoint to resume from" if problem == "missing" else \
            f"{path}: corrupted checkpoint ({problem})"
        super().__init__(message, problem)

    @property
    def problem(self) -> str:
        return self.args[1]


def write_checkpoint(d, ckpt: Checkpoint, params, plan: RunPlan) -> dict:
    arrays = {"params_digest": np.array(params.digest()), "seed": np.array(plan.seed, dtype=np.uint64),
              "run": np.array(plan.run, dtype=np.int64), "done": np.array(ckpt.done, dtype=np.int64),
              "episodes_per_phase": np.array(plan.episodes_per_phase, dtype=np.int64),
              "T": np.asarray(ckpt.T, dtype=np.int64), "captured": np.asarray(ckpt.captured, dtype=bool),
              "labels": np.asarray(ckpt.labels, dtype=np.int64)}
    for role in ROLES:
        for key in _STATE_KEYS:
            arrays[f"{role}_{key}"] = np.asarray(ckpt.states[role][key], dtype=np.float64)
    return seal_checkpoint(checkpoint_path(d), CHECKPOINT_FORMAT, arrays)


# -- the sealed checkpoint every scheme writes --------------------------------------------------
class ForeignCheckpoint(HydrotheoryError):
    """A readable file in a checkpoint's place that is not a checkpoint of this scheme: refused,
    nothing touched (it may be someone's work)."""


def seal_checkpoint(path, fmt: str, arrays: dict) -> dict:
    """Write ``arrays`` atomically as the checkpoint ``path`` of format tag ``fmt``, sealed by the
    SHA-256 of the arrays (:func:`hydrotheory.core.io.array_checksum`).  The one writer of the
    commit point of every scheme's run folder; returns the file record."""
    return atomic_savez(path, format=np.array(fmt), checksum=np.array(array_checksum(arrays)), **arrays)


def _checkpoint_arrays(path: Path) -> dict:
    try:
        data = np.load(path, allow_pickle=False)
    except FileNotFoundError:
        raise CheckpointDamaged(path, "missing") from None
    except (ValueError, OSError, EOFError, KeyError, zipfile.BadZipFile) as exc:
        raise CheckpointDamaged(path, str(exc)) from None
    if not isinstance(data, np.lib.npyio.NpzFile):
        raise ForeignCheckpoint(f"{path}: not a hydrotheory checkpoint (a bare .npy array)")
    try:
        with data:
            return {k: data[k] for k in data.files}
    except (ValueError, OSError, EOFError, KeyError, AttributeError, zipfile.BadZipFile) as exc:
        raise CheckpointDamaged(path, str(exc)) from None


def open_checkpoint(path, fmt: str, scheme: str, keys=()) -> dict:
    """The arrays of the checkpoint ``path`` written by :func:`seal_checkpoint` with format ``fmt``
    (format and seal removed).  :class:`CheckpointDamaged` where it is missing, unreadable, fails
    its seal or lacks one of ``keys`` (a run can rebuild it); :class:`ForeignCheckpoint`, naming the
    file and ``scheme``, where it is not a checkpoint of that scheme."""
    arrays = _checkpoint_arrays(Path(path))
    if "format" not in arrays or str(arrays.pop("format")) != fmt:
        raise ForeignCheckpoint(f"{path}: not a hydrotheory checkpoint of {scheme} (missing or foreign 'format')")
    if str(arrays.pop("checksum", "")) != array_checksum(arrays) or not set(keys) <= set(arrays):
        raise CheckpointDamaged(path, "checksum mismatch")
    return arrays


def check_checkpoint_owner(path, arrays: dict, want: dict) -> None:
    """Refuse, in one line, a checkpoint whose recorded identity (``want``: key -> value; strings
    compared as text, numbers as scalars) is another run's."""
    for key, value in want.items():
        got = str(arrays[key]) if isinstance(value, str) else arrays[key].item()
        if got != value:
            raise HydrotheoryError(f"{path}: checkpoint belongs to another run ({key} = {got!r}, expected {value!r})")


def read_checkpoint(d, params, plan: RunPlan) -> Checkpoint:
    """Load and verify the checkpoint: :class:`CheckpointDamaged` if damaged, a plain refusal if foreign."""
    path = checkpoint_path(d)
    arrays = open_checkpoint(path, CHECKPOINT_FORMAT, "the alternating phases")
    check_checkpoint_owner(path, arrays, {"params_digest": params.digest(), "seed": plan.seed, "run": plan.run,
                                          "episodes_per_phase": plan.episodes_per_phase})
    done = int(arrays["done"])
    labels = arrays.get("labels")            # older checkpoints: games logged before labels existed
    if arrays["T"].shape != (done,) or arrays["captured"].shape != (done,) or (
            labels is not None and labels.shape != (done,)):
        raise CheckpointDamaged(path, f"log length != {done}")
    states = {role: {key: np.array(arrays[f"{role}_{key}"]) for key in _STATE_KEYS} for role in ROLES}
    return Checkpoint(done, states, np.array(arrays["T"]), np.array(arrays["captured"]),
                      None if labels is None else np.array(labels))


# -- episode log, policies, trajectories ------------------------------------------------------
def episode_table(run: int, episodes_per_phase: int, ckpt: "Checkpoint", max_decisions: int):
    """The episode log of ``ckpt`` as a pyarrow Table with :data:`EPISODE_COLUMNS`."""

    T = np.asarray(ckpt.T, dtype=np.int64)
    n = len(T)
    idx = np.arange(n)
    phase = (idx // episodes_per_phase + 1).astype(np.int64)
    learner = pa.array([role_of_phase(int(p)) for p in phase], type=pa.string()).dictionary_encode()
    bits = np.asarray(ckpt.labels, dtype=np.int64)
    unknown = bits < 0
    flags = {name: pa.array((bits >> b) & 1 == 1, mask=unknown, type=pa.bool_()) for b, name in enumerate(LABELS)}
    return pa.table({"run": np.full(n, run, dtype=np.int64), "phase": phase, "learner": learner,
                     "episode": (idx % episodes_per_phase).astype(np.int64), "T": T,
                     "T_over_Tmax": T / float(max_decisions), "captured": np.asarray(ckpt.captured, dtype=bool),
                     "labels": bits, **flags})


def episode_log_bytes(table) -> bytes:
    buf = io.BytesIO()
    pq.write_table(table, buf)
    return buf.getvalue()


def write_episode_log(d, table) -> dict:
    return atomic_write_bytes(episodes_path(d), episode_log_bytes(table))


def write_phase_policies(d, phase: int, states: dict, scale: np.ndarray, plan: RunPlan, feature_set: str) -> dict:
    """Both agents at the end of ``phase``: raw-feature xi and critic, plus the learner's own arrays.

    Returns ``{relative path: file record}``.
    """
    out = {}
    for role in ROLES:
        st = states[role]
        path = policy_path(d, phase, role)
        out[_rel(d, path)] = save_policy(
            path, st["xi"] * scale, critic=st["v"] * scale, advantage=st["w"] * scale, feature_scale=scale,
            xi_scaled=st["xi"], critic_scaled=st["v"], advantage_scaled=st["w"], role=np.array(role),
            phase=np.array(phase), run=np.array(plan.run), seed=np.array(plan.seed, dtype=np.uint64),
            learner=np.array(role_of_phase(phase)), feature_set=np.array(feature_set))
    return out


def read_phase_states(d, phase: int) -> dict:
    """Both learners' states at the end of ``phase``, from its policy files (the scaled arrays)."""
    states = {}
    for role in ROLES:
        with np.load(policy_path(d, phase, role), allow_pickle=False) as z:
            states[role] = {"xi": np.array(z["xi_scaled"], dtype=np.float64),
                            "v": np.array(z["critic_scaled"], dtype=np.float64),
                            "w": np.array(z["advantage_scaled"], dtype=np.float64)}
    return states


def write_trajectories(d, phase: int, items: list) -> dict:
    """Sampled trajectories ``items = [(episode, T, captured, rows), ...]``, one file per episode.

    One file per episode (not per checkpoint chunk) keeps the directory the same
    whatever the checkpoint spacing, before and after a resume.  Returns
    ``{relative path: file record}``.
    """
    out = {}
    for item in items:
        path = trajectory_path(d, phase, item[0])
        out[_rel(d, path)] = _write_trajectory_file(path, phase, [item])
    return out


def _write_trajectory_file(path, phase: int, items: list) -> dict:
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
    return atomic_write_bytes(path, buf.getvalue())


# -- which file belongs to which episode ------------------------------------------------------
_TRAJECTORY_NAME = re.compile(r"^trajectories/phase(\d{2})_(\d{5})\.npz$")
_POLICY_NAME = re.compile(r"^policies/phase(\d{2})_(pursuer|evader)\.npz$")


def _rel(d, path) -> str:
    return Path(path).relative_to(d).as_posix()


def file_phase(rel: str) -> int | None:
    """The phase a run file belongs to (None for the log, the checkpoint and foreign files)."""
    m = _TRAJECTORY_NAME.match(rel) or _POLICY_NAME.match(rel)
    return int(m.group(1)) if m else None


def needed_from(rel: str, episodes_per_phase: int) -> int | None:
    """Finished episodes from which ``rel`` exists (a trajectory after its episode, a policy at its phase end)."""
    m = _TRAJECTORY_NAME.match(rel)
    if m:
        return (int(m.group(1)) - 1) * episodes_per_phase + int(m.group(2)) + 1
    m = _POLICY_NAME.match(rel)
    return int(m.group(1)) * episodes_per_phase if m else None


def expected_files(plan: RunPlan, done: int) -> list[str]:
    """Every trajectory and policy file a run has once ``done`` episodes are finished."""
    M, out = plan.episodes_per_phase, []
    for phase in range(1, done // M + 2):
        last = min(M, done - (phase - 1) * M)
        out += [f"trajectories/phase{phase:02d}_{k:05d}.npz" for k in range(max(last, 0)) if plan.records(phase, k)]
        if phase * M <= done:
            out += [f"policies/phase{phase:02d}_{role}.npz" for role in ROLES]
    return out


def remove_stale(d) -> None:
    """Temporary files left by a killed writer of this run (files of a live writer stay)."""
    remove_stale_temps(d, recursive=True)


# -- integrity on resume ------------------------------------------------------------------------
@dataclass
class RunState:
    """Where a resumed run stands, found by :func:`inspect_run` before anything is written."""

    ckpt: Checkpoint          # the state training continues from
    checkpoint_ok: bool       # ckpt is the checkpoint on disk (else rebuilt, to be written)
    log_ok: bool              # episodes.parquet agrees with ckpt's log (or runs ahead of it)
    damaged: dict             # {relative path: problem}: policies and trajectories before ckpt.done
    notes: list               # one line per finding, for the user


def _loads(path: Path) -> bool:
    """Whether a run file without a recorded checksum (an older run) at least reads back."""
    try:
        if path.parent.name == "policies":
            load_policy(path)
            return True
        with np.load(path, allow_pickle=False) as z:
            return str(z["format"]) == TRAJECTORY_FORMAT
    except (HydrotheoryError, ValueError, OSError, EOFError, KeyError, TypeError, AttributeError,
            zipfile.BadZipFile):
        return False


def file_problem(d, rel: str, table: dict) -> str | None:
    """What is wrong with run file ``rel`` (None: intact), by its recorded checksum where there is one."""
    path = Path(d) / rel
    if rel in table:
        return record_problem(path, table[rel])
    if not path.is_file():
        return "missing"
    return None if _loads(path) else "unreadable"


def _read_log(path: Path, M: int):
    """(T, captured, labels) of an episode log in phase order, or None if unreadable or out of order
    (a log written before labels existed reads as unlabelled)."""
    try:
        table = pq.read_table(path)
        names = ["phase", "episode", "T", "captured"] + (["labels"] if "labels" in table.column_names else [])
        t = table.select(names).to_pydict()
    except (OSError, ValueError, KeyError, pa.ArrowException):
        return None
    n = len(t["T"])
    if t["phase"] != [i // M + 1 for i in range(n)] or t["episode"] != [i % M for i in range(n)]:
        return None
    labels = np.asarray(t["labels"], dtype=np.int64) if "labels" in t else np.full(n, UNLABELLED, dtype=np.int64)
    return np.asarray(t["T"], dtype=np.int64), np.asarray(t["captured"], dtype=bool), labels


def _parquet_log(d, table: dict, M: int):
    """The log of episodes.parquet if it matches its recorded checksum (or an older run records none)."""
    path = episodes_path(d)
    rec = table.get("episodes.parquet")
    if not path.is_file() or (rec is not None and record_problem(path, rec) is not None):
        return None
    return _read_log(path, M)


def _phase_end(d, table: dict, plan: RunPlan, phases: int, log, width: int,
               table_start: dict | None = None) -> tuple[Checkpoint, str]:
    """The latest phase end whose policies are intact and whose log is known, else the run's start
    (``table_start``: its :func:`start_record`, None for uniform learners)."""
    M = plan.episodes_per_phase
    for p in range(min(phases, len(log[0]) // M) if log is not None else 0, 0, -1):
        if any(file_problem(d, _rel(d, policy_path(d, p, r)), table) is not None for r in ROLES):
            continue
        try:
            states = read_phase_states(d, p)
        except (KeyError, ValueError, OSError, EOFError, zipfile.BadZipFile):
            continue
        return (Checkpoint(p * M, states, log[0][:p * M], log[1][:p * M], log[2][:p * M]),
                f"rebuilt from the end of phase {p} (policies/phase{p:02d}_*.npz, episodes.parquet)")
    return (Checkpoint.start(width, table_start), "no intact phase end to rebuild it from; the run restarts from "
            "episode 0")


def _log_ok(d, ckpt: Checkpoint, params, plan: RunPlan) -> bool:
    """episodes.parquet equals the log of ``ckpt``, or extends it (a kill right after writing it)."""
    path = episodes_path(d)
    if not path.is_file():
        return False
    now = episode_table(plan.run, plan.episodes_per_phase, ckpt, params.max_decisions)
    if path.read_bytes() == episode_log_bytes(now):
        return True
    log = _read_log(path, plan.episodes_per_phase)
    return (log is not None and len(log[0]) > ckpt.done and np.array_equal(log[0][:ckpt.done], ckpt.T)
            and np.array_equal(log[1][:ckpt.done], ckpt.captured) and np.array_equal(log[2][:ckpt.done], ckpt.labels))


def inspect_run(d, manifest: dict, params, plan: RunPlan) -> RunState:
    """Check a run's files against its manifest and checkpoint; decide what to rebuild (reads only)."""
    d, table, notes = Path(d), manifest.get("files", {}), []
    try:
        ckpt, ckpt_ok = read_checkpoint(d, params, plan), True
    except CheckpointDamaged as exc:
        log = _parquet_log(d, table, plan.episodes_per_phase)
        ckpt, how = _phase_end(d, table, plan, manifest["plan"]["phases"], log, feature_width(params.features.set),
                               manifest.get("start"))
        ckpt_ok = False
        if checkpoint_path(d).exists():
            notes.append(f"{d}: checkpoint.npz damaged ({exc.problem}); {how}")
        elif any(needed_from(r, plan.episodes_per_phase) for r in table):
            notes.append(f"{d}: checkpoint.npz missing; {how}")
    damaged = {rel: problem for rel in expected_files(plan, ckpt.done)
               if (problem := file_problem(d, rel, table)) is not None}
    log_ok = ckpt.done == 0 or _log_ok(d, ckpt, params, plan)
    if not log_ok:
        notes.append(f"{d}: episodes.parquet {'damaged' if episodes_path(d).exists() else 'missing'}; "
                     f"rebuilt from the checkpoint's log")
    return RunState(ckpt, ckpt_ok, log_ok, damaged, notes)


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
    """Read one run directory (complete or not) back into memory; foreign files in it are ignored."""
    d = Path(d)
    manifest = read_manifest(d)
    run = int(manifest["plan"]["run"])
    path = episodes_path(d)
    try:
        episodes = pd.read_parquet(path) if path.exists() else pd.DataFrame(columns=list(EPISODE_COLUMNS))
    except (OSError, ValueError, pa.ArrowException) as exc:
        raise HydrotheoryError(f"{path}: unreadable episode log ({exc}); "
                               "train --resume rebuilds it from the checkpoint") from None
    if "learner" in episodes:
        episodes["learner"] = episodes["learner"].astype(str)
    data = RunData(d, manifest, episodes)
    for path in sorted((d / "policies").glob("phase*_*.npz")):
        if _POLICY_NAME.match(_rel(d, path)):
            key = (int(path.stem[5:7]), path.stem[8:])
            data.policy_files[key] = path
            data.policies[key] = load_policy(path)
    for path in sorted((d / "trajectories").glob("phase*_*.npz")):
        if _TRAJECTORY_NAME.match(_rel(d, path)):
            data.trajectories += _read_trajectories(path, run)
    return data


def _read_trajectories(path: Path, run: int) -> list:
    try:
        with np.load(path, allow_pickle=False) as z:
            if str(z["format"]) != TRAJECTORY_FORMAT:
                raise HydrotheoryError(f"{path}: not a hydrotheory trajectory file")
            phase, off, rows = int(z["phase"]), z["offsets"], z["rows"].astype(np.float64)
            return [Trajectory(run, phase, int(ep), role_of_phase(phase), int(z["T"][i]), bool(z["captured"][i]),
                               rows[off[i]:off[i + 1]]) for i, ep in enumerate(z["episodes"])]
    except (ValueError, OSError, EOFError, KeyError, TypeError, AttributeError, zipfile.BadZipFile) as exc:
        raise HydrotheoryError(f"{path}: unreadable trajectory file ({exc})") from None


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


class RunLock:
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
