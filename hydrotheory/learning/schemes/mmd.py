"""Magnetic mirror descent as a scheme: its run folder, checkpoints and resume.

The learning itself (both learners in the same games, the actor pulled toward a magnet) is
:mod:`hydrotheory.learning.mmd`; this module is what ``train --scheme mmd`` and the comparison see
of it through the interface of :mod:`hydrotheory.learning.schemes.protocol` (:data:`SCHEME`).

A run directory of ``train --scheme mmd`` (:func:`train_mmd_run`), every file written atomically::

    manifest.json               scheme "mmd", its hyperparameters, parameters, plan, versions, git,
                                times, and the size and SHA-256 of every other file
    episodes.parquet            one row per game: run, episode, T, T_over_Tmax, captured
    policies/pursuer.npz        the final (or latest) policies, in the policy file format of
    policies/evader.npz         hydrotheory.agents.policies.save_policy (learner arrays included)
    policies/EEEEEEE_<role>.npz both policies after EEEEEEE games (at every checkpoint)
    checkpoint.npz              both learners, both magnets, the log so far (the commit point)

Game ``k`` of run ``r`` draws from ``SeedSequence(seed, spawn_key=(r, k))``; checkpoints fall
between games and hold every array the next game reads, so a run killed at any moment (even
``kill -9``) resumes from its last checkpoint and ends byte-identical to an uninterrupted one
(the manifest excepted: it records the resume times).
"""
from __future__ import annotations

import io
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
from tqdm.auto import tqdm

from hydrotheory.agents.policies import SOFTMAX, Policy, save_policy
from hydrotheory.core.errors import ForeignWorkError, HydrotheoryError
from hydrotheory.core.io import atomic_write_bytes, file_record, record_problem
from hydrotheory.core.params import Params
from hydrotheory.learning import runs
from hydrotheory.learning.mmd import SIDES, MmdConfig, MmdState, mmd_episodes
from hydrotheory.learning.schemes.protocol import Job, Scheme, Stored
from hydrotheory.learning.training import feature_scale
from hydrotheory.physics.sensing import feature_width

__all__ = ["SCHEME", "train_mmd_run", "load_mmd_policies", "policy_path", "read_mmd_manifest", "MMD_FORMAT",
           "MMD_CHECKPOINT_FORMAT"]

MMD_FORMAT = "hydrotheory-mmd-run-v1"
MMD_CHECKPOINT_FORMAT = "hydrotheory-mmd-checkpoint-v1"


def _checkpoint_path(d: Path) -> Path:
    return d / "checkpoint.npz"


def policy_path(d, role: str, episodes: int | None = None) -> Path:
    """``policies/<role>.npz`` (latest) or ``policies/EEEEEEE_<role>.npz`` (after ``episodes`` games)."""
    return Path(d) / "policies" / (f"{role}.npz" if episodes is None else f"{episodes:07d}_{role}.npz")


def _write_checkpoint(d: Path, done: int, state: MmdState, T, cap, params: Params, cfg: MmdConfig, plan) -> dict:
    arrays = {"params_digest": np.array(params.digest()), "mmd": np.array(repr(cfg.as_dict())),
              "seed": np.array(plan["seed"], dtype=np.uint64), "run": np.array(plan["run"], dtype=np.int64),
              "done": np.array(done, dtype=np.int64), "T": np.asarray(T, dtype=np.int64),
              "captured": np.asarray(cap, dtype=bool), **state.arrays()}
    return runs.seal_checkpoint(_checkpoint_path(d), MMD_CHECKPOINT_FORMAT, arrays)


_CHECKPOINT_KEYS = ("params_digest", "mmd", "seed", "run", "done", "T", "captured", "xi", "v", "w", "magnet")


def _read_checkpoint(d: Path, params: Params, cfg: MmdConfig, plan, on_note=None):
    """(done, state, T, captured) of the checkpoint, or None if there is none or it is damaged
    (unreadable, or its seal differs: said through ``on_note``, and the run is played again from
    its first game, which is deterministic); refuses a foreign one (another run's, or not an MMD
    checkpoint) in one line."""
    path = _checkpoint_path(d)
    if not path.exists():
        return None
    try:
        arrays = runs.open_checkpoint(path, MMD_CHECKPOINT_FORMAT, "mmd", _CHECKPOINT_KEYS)
    except runs.CheckpointDamaged as exc:
        if on_note is not None:
            on_note(f"{exc}; training the run again from its first game")
        return None
    runs.check_checkpoint_owner(path, arrays, {"params_digest": params.digest(), "mmd": repr(cfg.as_dict()),
                                               "seed": plan["seed"], "run": plan["run"]})
    state = MmdState(*(np.array(arrays[k], dtype=np.float64) for k in ("xi", "v", "w", "magnet")))
    return int(arrays["done"]), state, np.array(arrays["T"]), np.array(arrays["captured"])


def episode_log_bytes(run: int, T, captured, max_decisions: int) -> bytes:
    T = np.asarray(T, dtype=np.int64)
    table = pa.table({"run": np.full(len(T), run, dtype=np.int64), "episode": np.arange(len(T), dtype=np.int64),
                      "T": T, "T_over_Tmax": T / float(max_decisions), "captured": np.asarray(captured, dtype=bool)})
    buf = io.BytesIO()
    pq.write_table(table, buf)
    return buf.getvalue()


def _write_policies(d: Path, state: MmdState, c, plan, done: int, feature_set: str, latest: bool = True) -> dict:
    """Both policies after ``done`` games, and (``latest``) as the run's current policies."""
    out = {}
    for s, role in enumerate(SIDES):
        for path in (policy_path(d, role, done), policy_path(d, role))[:2 if latest else 1]:
            out[path.relative_to(d).as_posix()] = save_policy(
                path, state.xi[s] * c, critic=state.v[s] * c, advantage=state.w[s] * c, feature_scale=c,
                xi_scaled=state.xi[s], critic_scaled=state.v[s], advantage_scaled=state.w[s],
                magnet_scaled=state.magnet[s], role=np.array(role), scheme=np.array("mmd"),
                episodes=np.array(done, dtype=np.int64), run=np.array(plan["run"]),
                seed=np.array(plan["seed"], dtype=np.uint64), feature_set=np.array(feature_set))
    return out


def _new_manifest(params: Params, cfg: MmdConfig, plan: dict) -> dict:
    base = runs.new_manifest(params, runs.RunPlan())
    base.update({"format": MMD_FORMAT, "scheme": "mmd", "mmd": cfg.as_dict(), "plan": dict(plan), "files": {}})
    return base


def _check_resumable(manifest: dict, params: Params, cfg: MmdConfig, plan: dict, d: Path) -> None:
    if manifest.get("format") != MMD_FORMAT:
        raise ForeignWorkError(f"{d}: not an MMD run (format != {MMD_FORMAT!r})")
    if manifest.get("params_digest") != params.digest():
        raise ForeignWorkError(f"{d}: cannot resume with other parameters than the run was started with")
    if manifest.get("mmd") != cfg.as_dict():
        raise ForeignWorkError(f"{d}: cannot resume with other MMD hyperparameters ({cfg.as_dict()}) than the run "
                               f"was started with ({manifest.get('mmd')})")
    for name in ("run", "seed"):
        if manifest["plan"].get(name) != plan[name]:
            raise ForeignWorkError(f"{d}: cannot resume with {name} = {plan[name]}; the run was started with "
                                   f"{name} = {manifest['plan'].get(name)}")
    if plan["episodes_per_phase"] != manifest["plan"].get("episodes_per_phase"):
        raise ForeignWorkError(f"{d}: cannot resume with episodes_per_phase = {plan['episodes_per_phase']}; the run "
                               f"was started with {manifest['plan'].get('episodes_per_phase')}")
    if plan["phases"] < manifest["plan"].get("phases", 0):
        raise ForeignWorkError(f"{d}: cannot resume with phases = {plan['phases']}; the run was started "
                               f"with {manifest['plan']['phases']} (phases can only grow)")


def _repair(d: Path, params: Params, cfg: MmdConfig, plan: dict, files: dict, got, on_note) -> None:
    """Rewrite the files of the games done whose bytes differ from the manifest's record.

    The log and the policies after the checkpoint's ``done`` games come from the checkpoint; an
    older snapshot ``policies/EEEEEEE_<role>.npz`` is replayed from the first game (the run is
    deterministic), so it costs as many games as it lies from the start.  Files beyond the
    checkpoint are rewritten by the games that follow anyway."""
    done, state, T_all, cap_all = got
    c = feature_scale(params)
    bad = sorted(rel for rel, rec in files.items() if rel != "checkpoint.npz" and record_problem(d / rel, rec))
    snapshots = {rel: int(Path(rel).name[:7]) for rel in bad if _SNAPSHOT.fullmatch(rel)}
    if "episodes.parquet" in bad:
        files["episodes.parquet"] = atomic_write_bytes(runs.episodes_path(d), episode_log_bytes(
            plan["run"], T_all, cap_all, params.max_decisions))
    if set(bad) & {f"policies/{r}.npz" for r in SIDES} or done in snapshots.values():
        files.update(_write_policies(d, state, c, plan, done, params.features.set))
    older = sorted({e for e in snapshots.values() if e < done})
    replay, at = MmdState.uniform(c.shape[0]), 0
    for e in older:
        mmd_episodes(params, cfg, replay, range(at, e), seed=plan["seed"], key=(plan["run"],))
        files.update(_write_policies(d, replay, c, plan, e, params.features.set, latest=False))
        at = e
    rebuilt = [rel for rel in bad if rel in ("episodes.parquet", f"policies/{SIDES[0]}.npz", f"policies/{SIDES[1]}.npz")
               or snapshots.get(rel, done + 1) <= done]
    if rebuilt and on_note is not None:
        on_note(f"{d}: rebuilt {len(rebuilt)} damaged or missing file(s): {', '.join(rebuilt)}"
                + (f" (replayed {older[-1]} games)" if older else ""))


_SNAPSHOT = re.compile(r"policies/\d{7}_(pursuer|evader)\.npz")


def train_mmd_run(params: Params, out_dir, cfg: MmdConfig, *, run: int = 0, seed: int = 0, phases: int = 6,
                  episodes_per_phase: int = 5000, checkpoint_every: int = 250, resume: bool = False,
                  on_episode=None, on_note=None) -> Path:
    """Train one MMD run (module docstring) of ``phases x episodes_per_phase`` games into ``out_dir``.

    The equal budget of the alternating scheme: as many games, each one training both learners
    (``phases`` only counts games here; nothing alternates).  Checkpoints every
    ``checkpoint_every`` games and at the end; ``resume=True`` continues from the last checkpoint
    (``phases`` may grow) and first rebuilds every damaged or missing file of the games done
    (:func:`_repair`), telling ``on_note(message)``.  ``on_episode(k, T, captured)`` after every
    game.  Returns the folder.
    """
    for name, value, lo in (("run", run, 0), ("seed", seed, 0), ("phases", phases, 1),
                            ("episodes_per_phase", episodes_per_phase, 1), ("checkpoint_every", checkpoint_every, 1)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < lo:
            raise HydrotheoryError(f"{name} must be an integer >= {lo}, got {value!r}")
    d = Path(out_dir)
    episodes = int(phases) * int(episodes_per_phase)
    plan = {"run": int(run), "seed": int(seed), "phases": int(phases), "episodes_per_phase": int(episodes_per_phase),
            "episodes": episodes, "checkpoint_every": int(checkpoint_every)}
    if not d.parent.is_dir():
        raise HydrotheoryError(f"output folder {str(d.parent)!r} does not exist")
    manifest = None
    if runs.manifest_path(d).exists():
        if not resume:
            raise HydrotheoryError(f"{d}: a run already exists there; pass resume=True (--resume) to continue it")
        manifest = read_mmd_manifest(d)
        _check_resumable(manifest, params, cfg, plan, d)
    elif d.exists() and any(p.name != "run.lock" and not p.name.endswith(".tmp") for p in d.iterdir()):
        raise runs.ManifestDamaged(f"{d}: folder exists, is not empty and has no manifest; refusing to write into it")
    d.mkdir(exist_ok=True)
    with runs.RunLock(d):
        runs.remove_stale(d)
        got = _read_checkpoint(d, params, cfg, plan, on_note) if manifest is not None else None
        if manifest is None:
            manifest = _new_manifest(params, cfg, plan)
        else:
            manifest["resumed"].append({"time": runs._now(), "git": runs._git_state(), "phases": int(phases)})
            manifest["plan"].update(phases=int(phases), episodes=episodes, checkpoint_every=int(checkpoint_every))
            manifest["finished"] = None
        done, state, T_all, cap_all = got if got is not None else (
            0, MmdState.uniform(feature_width(params.features.set)), np.zeros(0, np.int64), np.zeros(0, bool))
        c, files = feature_scale(params), manifest.setdefault("files", {})
        if got is not None:
            _repair(d, params, cfg, plan, files, got, on_note)
        runs.write_manifest(d, manifest)
        while done < episodes:
            end = min(episodes, (done // checkpoint_every + 1) * checkpoint_every)
            T, cap = mmd_episodes(params, cfg, state, range(done, end), seed=seed, key=(run,), on_episode=on_episode)
            T_all, cap_all, done = np.concatenate([T_all, T]), np.concatenate([cap_all, cap]), end
            files["episodes.parquet"] = atomic_write_bytes(runs.episodes_path(d), episode_log_bytes(
                run, T_all, cap_all, params.max_decisions))
            files.update(_write_policies(d, state, c, plan, done, params.features.set))
            runs.write_manifest(d, manifest)
            _write_checkpoint(d, done, state, T_all, cap_all, params, cfg, plan)
        files["checkpoint.npz"] = file_record(_checkpoint_path(d))
        manifest["finished"] = runs._now()
        runs.write_manifest(d, manifest)
    return d


def read_mmd_manifest(d) -> dict:
    """The manifest of an MMD run directory, refused in one line if it is not one."""
    return runs.read_scheme_manifest(d, MMD_FORMAT, "plan", "an MMD")


def load_mmd_policies(d, episodes: int | None = None) -> dict:
    """{role: Policy} of an MMD run directory: the latest, or after ``episodes`` games."""
    from_file = {}
    for role in SIDES:
        with np.load(policy_path(d, role, episodes), allow_pickle=False) as z:
            from_file[role] = Policy(SOFTMAX, xi=np.array(z["xi"], dtype=np.float64), name=f"mmd {role}")
    return from_file


# -- behind the interface -------------------------------------------------------------------------
_FLAGS = (("mmd_eta", "eta"), ("mmd_alpha", "alpha"), ("mmd_magnet_rate", "magnet_rate"))


def _options(values: dict, params: Params) -> MmdConfig:
    return MmdConfig(**values)


def _identity(cfg: MmdConfig) -> dict:
    return {"mmd": cfg.as_dict()}


def _train(job: Job) -> list[Path]:
    """The runs one after another, a progress bar each, and a line of results after each."""
    plan, dirs = job.plan, []
    for r in range(plan["runs"]):
        d = runs.run_dir(job.out, r)
        total = plan["phases"] * plan["episodes_per_phase"]
        with tqdm(total=total, unit="ep", desc=f"mmd run {r}", dynamic_ncols=True, disable=not job.progress) as bar:
            train_mmd_run(job.params, d, job.options, run=r, seed=plan["seed"], phases=plan["phases"],
                          episodes_per_phase=plan["episodes_per_phase"], checkpoint_every=plan["checkpoint_every"],
                          resume=job.resume, on_episode=lambda k, T, cap: bar.update(k + 1 - bar.n),
                          on_note=job.note)
        ep = pd.read_parquet(runs.episodes_path(d))
        last = min(500, len(ep))
        job.say(f"mmd run {r}: {d}; mean T/Tmax over the last {last} games {ep.T_over_Tmax.tail(last).mean():.3f}; "
                f"policies {d}/policies/pursuer.npz, evader.npz")
        dirs.append(d)
    return dirs


def _stored(d) -> Stored:
    manifest = read_mmd_manifest(d)
    plan = manifest["plan"]
    kept = {k: plan[k] for k in ("seed", "phases", "episodes_per_phase", "checkpoint_every")}
    cfg = MmdConfig(**manifest["mmd"])
    return Stored(kept, Params.from_dict(manifest["params"]), cfg.as_dict(), _identity(cfg))


def _snapshots(params: Params, seed: int, budget, work: Path) -> list:
    M = budget.chunk_games
    d = train_mmd_run(params, work / "run", MmdConfig(), seed=seed, phases=budget.chunks, episodes_per_phase=M,
                      checkpoint_every=min(M, budget.resume_every), resume=True)
    out = []
    for j in (round(budget.chunks * k / budget.checkpoints) for k in range(1, budget.checkpoints + 1)):
        pol = load_mmd_policies(d, j * M)
        out.append((j * M, pol["pursuer"], pol["evader"]))
    return out


SCHEME = Scheme(name="mmd", summary="magnetic mirror descent: both learners in the same games, "
                "phases x episodes-per-phase games", flags=_FLAGS, options=_options, identity=_identity,
                train=_train, stored=_stored, snapshots=_snapshots)
