"""The population of a cross-play tournament drawn from training runs on disk.

:mod:`hydrotheory.analysis.tournament` plays a population; this module fills one from the
run directories of :mod:`hydrotheory.learning.runs` (the learner of every phase of every run,
Sec. III.B) and trains targeted best responses with the learner of the phases
(:func:`hydrotheory.learning.exploitability.best_response`).  Both ``hydrotheory tournament`` and the
figures pipeline use it, so they build the same population from the same runs.

With a :class:`ResponseStore`, every targeted best response is also kept on disk: its policy as
``<role>_<target>.npz`` (the format of :func:`hydrotheory.agents.policies.save_policy`, with the
target, both roles, the training budget and seed recorded) and a few of its games against the
frozen target, trajectories included, as ``<role>_<target>_games.npz`` (``role`` is the
responder's seat).  A stored policy whose recorded identity (target policy, budget, seed,
parameters) matches is reused instead of trained again; stored games are reused on the same terms.
Game k of a response is episode k under :func:`response_game_seed`, so reloading the policy and
replaying that episode gives the same game.
"""
from __future__ import annotations

import json
import re
import sys
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hydrotheory.agents.policies import Policy, load_policy, save_policy
from hydrotheory.analysis.tournament import (Population, baseline_members, phase_member, policy_digest,
                                             targeted_best_responses)
from hydrotheory.core.batch import thread_map
from hydrotheory.core.errors import HydrotheoryError, PolicyFileError
from hydrotheory.core.io import read_sealed_npz, sealed_savez
from hydrotheory.core.params import Params
from hydrotheory.core.seeding import child_seed
from hydrotheory.learning.exploitability import best_response
from hydrotheory.learning.runs import load_run, role_of_phase
from hydrotheory.sim.game import play_episode

__all__ = ["run_directories", "run_population", "train_response", "population_of_runs", "ResponseStore",
           "ResponseGames", "kept_best_responses", "response_stem", "response_game_seed", "stored_response_games",
           "RESPONSE_FORMAT"]

#: Format tag of a stored best response's identity and of its games file.
RESPONSE_FORMAT = "hydrotheory-best-response-v1"


def run_directories(paths) -> list[Path]:
    """Each path as a run directory, or the run*/ directories it holds."""
    dirs = []
    for raw in paths:
        d = Path(raw)
        found = [d] if (d / "manifest.json").exists() else sorted(
            p for p in d.glob("run*") if (p / "manifest.json").exists())
        if not found:
            raise HydrotheoryError(f"{d}: not a training run directory (no manifest.json) and no run*/ inside")
        dirs += found
    return dirs


def _names(dirs: list[Path]) -> list[str]:
    """Directory names, with the parent folder prepended where two runs share a name."""
    base = [d.name for d in dirs]
    return [f"{d.parent.name}/{d.name}" if base.count(d.name) > 1 else d.name for d in dirs]


def run_population(dirs, params: Params | None) -> tuple[list, Params]:
    """The phase learners of every run and the parameters they were trained with.

    ``params`` given: every run must have been trained with them; else all runs must agree.
    """
    members, found = [], None
    for d, name in zip(dirs, _names(dirs)):
        data = load_run(d)
        run_params = Params.from_dict(data.manifest["params"])
        want = params or found or run_params
        if run_params.digest() != want.digest():
            raise HydrotheoryError(f"{d}: trained with other parameters than "
                                   f"{'--config/--set' if params else dirs[0]} (digest {run_params.digest()} "
                                   f"!= {want.digest()})")
        found = want
        phases = sorted({ph for ph, _ in data.policies})
        if not phases:
            raise HydrotheoryError(f"{d}: no policies (policies/phaseNN_ROLE.npz); has the run finished a phase?")
        members += [phase_member(name, ph, role_of_phase(ph), data.policies[(ph, role_of_phase(ph))])
                    for ph in phases if (ph, role_of_phase(ph)) in data.policies]
    return members, found


def train_response(params, policy, role, episodes, seed):
    """A best response to ``policy`` (of ``role``) by the learner of the training phases."""
    return best_response(params, policy, role, episodes, seed=seed).policy


def population_of_runs(dirs, params: Params | None, baselines, targets=(), br_episodes: int = 3000,
                       seed: int = 0, progress: bool = False,
                       store: "ResponseStore | None" = None, workers: int = 1) -> tuple[Population, Params]:
    """Phase learners of ``dirs`` plus ``baselines`` plus a best response to each (role, name) target.

    Unknown targets are refused before any training.  With ``store``, each best response is
    saved (or reused from there) and ``store.games`` of its games against its target are saved.
    """
    members, params = run_population(dirs, params)
    population = Population().add(*members, *baseline_members(params, baselines))
    for role, name in targets:
        population.member(role, name)
    if targets and store is None:
        population = targeted_best_responses(params, population, list(targets), br_episodes, seed,
                                             train_response, progress=progress, workers=workers)
    elif targets:
        population = kept_best_responses(params, population, targets, br_episodes, seed, store, progress, workers)
    return population, params


# -- best responses kept on disk --------------------------------------------------------------
@dataclass(frozen=True)
class ResponseStore:
    """Where the targeted best responses are kept, and how many games of each are recorded."""

    path: Path          # folder of <role>_<target>.npz and <role>_<target>_games.npz
    games: int = 12     # games with trajectories of each response against its frozen target

    def __post_init__(self):
        if isinstance(self.games, bool) or not isinstance(self.games, (int, np.integer)) or self.games < 1:
            raise HydrotheoryError(f"recorded best-response games must be an integer >= 1, got {self.games!r}")


@dataclass(frozen=True)
class ResponseGames:
    """Recorded games of a best response (``role``) against its frozen ``target`` (the other role)."""

    target: str
    role: str                 # the responder's seat
    seed: int                 # game k is episode k under this seed (:func:`response_game_seed`)
    T: np.ndarray             # (games,) durations in decisions
    captured: np.ndarray      # (games,) bool
    trajectories: tuple       # one (rows, len(TRAJECTORY_COLUMNS)) array per game
    policy_path: Path         # the response's policy file


def _other(role: str) -> str:
    return "evader" if role == "pursuer" else "pursuer"


def response_stem(role: str, target: str) -> str:
    """File stem of the best response of seat ``role`` to ``target``: ``<role>_<target>``, with
    ``+`` spelled ``plus`` and any other character outside ``[A-Za-z0-9.-]`` as ``_``."""
    return f"{role}_{re.sub(r'[^A-Za-z0-9.-]', '_', target.replace('+', 'plus'))}"


def response_game_seed(training_seed: int) -> int:
    """Seed of a response's recorded games, apart from its training episodes."""
    return child_seed(training_seed, 1)


def _identity(target: str, target_policy: Policy, role: str, episodes: int, seed: int, params) -> str:
    return json.dumps({"format": RESPONSE_FORMAT, "target": target, "target_policy": policy_digest(target_policy),
                       "role": role, "episodes": int(episodes), "seed": int(seed), "params": params.digest()},
                      sort_keys=True)


def _recorded(path: Path, key: str):
    """The scalar ``key`` of an npz file as text, or None if the file or entry is missing or unreadable."""
    try:
        with np.load(path, allow_pickle=False) as z:
            return str(z[key]) if key in z.files and z[key].ndim == 0 else None
    except (OSError, ValueError, EOFError, zipfile.BadZipFile):
        return None


def _say_damaged(path: Path, problem: str, redo: str) -> None:
    print(f"[best responses] {path}: {problem}; {redo}", file=sys.stderr, flush=True)


def _stored_policy(path: Path, identity: str, role: str) -> Policy | None:
    """The policy stored at ``path`` if intact and its recorded identity matches (else None: train
    again; a damaged file is said in one line)."""
    arrays, problem = read_sealed_npz(path, unsealed_ok=True)
    if arrays is None:
        if problem != "missing":
            _say_damaged(path, problem, "training it again")
        return None
    if "identity" not in arrays or str(arrays["identity"]) != identity:
        return None
    try:
        return load_policy(path, seat=role)
    except PolicyFileError as exc:
        _say_damaged(path, str(exc), "training it again")
        return None


def _check_stems(targets) -> None:
    stems = [response_stem(_other(role), name) for role, name in targets]
    if len(set(stems)) != len(stems):
        raise HydrotheoryError(f"two best-response targets share a file name: {stems}")


def _stored_train(store: ResponseStore, population: Population, targets):
    """A ``train`` for :func:`targeted_best_responses` that saves each response, or reuses a stored one."""
    _check_stems(targets)
    names: dict = {}        # (role, policy digest) -> target names; one of the same digest trains as the other
    for role, name in targets:
        names.setdefault((role, policy_digest(population.member(role, name).policy)), []).append(name)

    def train(params, policy, role, episodes, seed):
        target, responder = names[(role, policy_digest(policy))].pop(0), _other(role)
        path = Path(store.path) / f"{response_stem(responder, target)}.npz"
        identity = _identity(target, policy, responder, episodes, seed, params)
        found = _stored_policy(path, identity, responder)
        if found is not None:
            return found
        trained = train_response(params, policy, role, episodes, seed)
        save_policy(path, trained.xi, role=responder, target=target, target_role=role, episodes=int(episodes),
                    seed=int(seed), params_digest=params.digest(), identity=identity)
        return trained
    return train


def kept_best_responses(params, population: Population, targets, episodes: int, seed: int, store: ResponseStore,
                        progress: bool = False, workers: int = 1) -> Population:
    """:func:`hydrotheory.analysis.tournament.targeted_best_responses` with every response saved in
    ``store`` (or reused from there) and ``store.games`` of its games against its target recorded,
    on ``workers`` threads."""
    population = targeted_best_responses(params, population, list(targets), episodes, seed,
                                         _stored_train(store, population, targets), progress=progress,
                                         workers=workers)
    thread_map(lambda t: _save_response_games(store, params, population, *t), list(targets), workers)
    return population


def _save_response_games(store: ResponseStore, params, population: Population, role: str, target: str) -> None:
    """Play and save ``store.games`` games of ``br:<target>`` against ``target`` (reused if stored)."""
    stem = response_stem(_other(role), target)
    policy_file = Path(store.path) / f"{stem}.npz"
    seed = response_game_seed(int(_recorded(policy_file, "seed")))
    target_policy = population.member(role, target).policy
    response = population.member(_other(role), f"br:{target}").policy
    identity = json.dumps({"format": RESPONSE_FORMAT, "policy": _recorded(policy_file, "identity"),
                           "response": policy_digest(response), "games": store.games, "seed": seed}, sort_keys=True)
    path = Path(store.path) / f"{stem}_games.npz"
    arrays, problem = read_sealed_npz(path)
    if arrays is not None and "identity" in arrays and str(arrays["identity"]) == identity:
        return
    if problem not in (None, "missing"):
        _say_damaged(path, problem, "playing its games again")
    pair = (target_policy, response) if role == "pursuer" else (response, target_policy)
    results = [play_episode(params, *pair, seed=seed, episode=k, trajectory=True) for k in range(store.games)]
    trajs = [np.asarray(r.trajectory, dtype=float) for r in results]
    sealed_savez(path, format=np.array(RESPONSE_FORMAT), identity=np.array(identity), target=np.array(target),
                 role=np.array(_other(role)), seed=np.array(seed), T=np.array([r.T for r in results], dtype=np.int64),
                 captured=np.array([r.captured for r in results], dtype=bool),
                 lengths=np.array([len(t) for t in trajs], dtype=np.int64),
                 trajectory=np.concatenate(trajs))


def _read_games(path: Path) -> ResponseGames | None:
    try:
        with np.load(path, allow_pickle=False) as z:
            if "format" not in z.files or str(z["format"]) != RESPONSE_FORMAT:
                return None
            lengths, rows = np.array(z["lengths"]), np.array(z["trajectory"])
            games = ResponseGames(str(z["target"]), str(z["role"]), int(z["seed"]), np.array(z["T"]),
                                  np.array(z["captured"]), tuple(np.split(rows, np.cumsum(lengths)[:-1])),
                                  path.with_name(path.name.removesuffix("_games.npz") + ".npz"))
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
        return None
    n = len(games.T)
    ok = len(games.captured) == n == len(games.trajectories) and int(lengths.sum()) == len(rows)
    return games if ok else None


def stored_response_games(folder) -> list[ResponseGames]:
    """The recorded games of every best response saved under ``folder``, by file name (unreadable
    or foreign files are left out)."""
    folder = Path(folder)
    found = [_read_games(p) for p in sorted(folder.glob("*_games.npz"))] if folder.is_dir() else []
    return [g for g in found if g is not None]
