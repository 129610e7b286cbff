"""Sweep task functions: ``task(params, seed, **args) -> dict of scalars``.

Each task is a plain importable function, so a Dask worker anywhere can run
it; its keyword arguments are declared in ``TASKS`` (default and allowed
range) and checked by :func:`check_task_args` before a sweep starts.  Every
task reports the same performance columns for its pursuer, measured on fresh
episodes against the uniform-random evader (the phase-1 opponent, Sec. III.B):

``T_over_Tmax``        mean normalised duration <T>/Tmax (lower: better pursuer)
``T_over_Tmax_sem``    its standard error over episodes
``capture_fraction``   fraction of episodes ending in capture

The ``*_labels`` tasks (one pursuer against one evader) add the strategy census of their
evaluation games for the feature ablation of Appendix B (mirroring and tailgating of Sec. IV.A
and Appendix C, recognised by :mod:`hydrotheory.analysis.strategies`; each game counted once, in
the pursuer category of :func:`hydrotheory.analysis.census.categories`: ``switch`` = a switch or
both relations held, else ``mirroring``, else ``tailgating``):

``<category>_of_captures``  share of the captured games in that category (NaN: no capture)
``<category>_of_games``     share of all games in that category
``games_with_capture``      the number of captured games
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hydrotheory.analysis.census import categories
from hydrotheory.analysis.tournament import play_labelled
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.params import Params
from hydrotheory.sim.game import episode_rng, play_episode, play_episodes, team_start
from hydrotheory.agents.policies import pure_pursuit_policy, random_policy
from hydrotheory.learning.training import train_learner
from hydrotheory.core.seeding import child_seed
from hydrotheory.core.stats import mean_sem

__all__ = ["TASKS", "check_task_args", "pure_pursuit_phase", "random_pursuer_phase", "learned_pursuer_phase1",
           "random_pursuer_labels", "learned_pursuer_labels", "performance", "team_performance",
           "labelled_performance", "strategy_shares", "STRATEGY_CATEGORIES"]

#: The pursuer census categories the ``*_labels`` tasks report (``other`` is the rest).
STRATEGY_CATEGORIES = ("mirroring", "tailgating", "switch")


@dataclass(frozen=True)
class Arg:
    default: int
    lo: int
    hi: int


def performance(T: np.ndarray, captured: np.ndarray, params: Params) -> dict:
    """The shared performance columns from episode durations (in decisions)."""
    mean, sem = mean_sem(np.asarray(T, dtype=np.float64) / params.max_decisions)
    return {"T_over_Tmax": mean, "T_over_Tmax_sem": sem,
            "capture_fraction": float(np.mean(captured)), "episodes": int(len(T))}


def team_performance(params: Params, pursuer, evader, episodes: int, seed: int) -> dict:
    """:func:`performance` of ``episodes`` games; with teams also the first capture and who it was.

    Also ``first_capture_over_Tmax``: the mean time of the first capture (Tmax if none; ``_sem``
    its standard error over the games).  Extra columns for teams: ``first_caught_evader0``, the
    share of games whose first capture is evader 0 (the one next to pursuer 0 at the start);
    ``capture_fraction`` is the share of games in which every evader was caught.  With several
    evaders, among the ``games_with_capture``: ``first_caught_ahead``, the share whose first
    capture is the evader most nearly ahead of a pursuer at the start (largest cosine between a
    pursuer's heading and the direction from it to the evader), and with three or more
    ``first_caught_isolated``, the share whose first capture is the evader farthest from its
    nearest fellow at the start (chance: 1 / n_evaders for both)."""
    g = params.game
    if g.n_pursuers == 1 and g.n_evaders == 1:
        T, cap = play_episodes(params, pursuer, evader, episodes, seed=seed)
        out = performance(T, cap, params)   # the one capture is the first
        return out | {"first_capture_over_Tmax": out["T_over_Tmax"],
                      "first_capture_over_Tmax_sem": out["T_over_Tmax_sem"]}
    T, cap, first, first0, picks = [], [], [], [], []
    for k in range(episodes):
        res = play_episode(params, pursuer, evader, seed=seed, episode=k)
        caught = res.capture_k[g.n_pursuers:]
        T.append(res.T)
        cap.append(res.captured)
        hit = caught[caught > 0]
        first.append(hit.min() if hit.size else params.max_decisions)
        first0.append(bool(hit.size) and caught[0] == hit.min())
        if hit.size:
            start = team_start(params, g.n_pursuers, g.n_evaders, episode_rng(seed, k))
            picks.append((int(np.flatnonzero(caught == hit.min())[0]), *_singled_out(start, g.n_pursuers)))
    out = performance(np.array(T), np.array(cap), params)
    out["first_capture_over_Tmax"], out["first_capture_over_Tmax_sem"] = mean_sem(
        np.array(first, dtype=np.float64) / params.max_decisions)
    out["first_caught_evader0"] = float(np.mean(first0))
    return out | _first_caught_shares(picks, g.n_evaders)


def _singled_out(start: np.ndarray, n_pursuers: int) -> tuple[int, int]:
    """At the start (N, 3): the evader most nearly ahead of a pursuer, and the most isolated evader
    (farthest from its nearest fellow; -1 with fewer than three evaders, where none stands out)."""
    p, e = start[:n_pursuers], start[n_pursuers:]
    bearing = np.arctan2(e[None, :, 1] - p[:, None, 1], e[None, :, 0] - p[:, None, 0]) - p[:, None, 2]
    ahead = int(np.argmax(np.cos(bearing).max(axis=0)))
    if len(e) < 3:
        return ahead, -1
    gaps = np.hypot(e[:, None, 0] - e[None, :, 0], e[:, None, 1] - e[None, :, 1])
    np.fill_diagonal(gaps, np.inf)
    return ahead, int(np.argmax(gaps.min(axis=1)))


def _first_caught_shares(picks: list, n_evaders: int) -> dict:
    """Shares of the first captures that took the evader ahead / the isolated one (NaN: no capture)."""
    if n_evaders < 2:
        return {}
    first, ahead, isolated = np.array(picks, dtype=np.int64).reshape(-1, 3).T
    out = {"games_with_capture": int(len(first)),
           "first_caught_ahead": float(np.mean(first == ahead)) if len(first) else math.nan}
    if n_evaders >= 3:
        out["first_caught_isolated"] = float(np.mean(first == isolated)) if len(first) else math.nan
    return out


def pure_pursuit_phase(params: Params, seed: int, *, episodes: int = 1000, N_p: int = 400) -> dict:
    """Randomized pure pursuit with persistency N_p (Sec. IV.A.1) against the random evader."""
    return team_performance(params, pure_pursuit_policy(N_p), random_policy(), episodes, seed)


def random_pursuer_phase(params: Params, seed: int, *, episodes: int = 1000) -> dict:
    """Uniform-random pursuers against the random evader: the baseline of no strategy."""
    return team_performance(params, random_policy(), random_policy(), episodes, seed)


def _phase1_learner(params: Params, seed: int, episodes: int, last: int):
    """The phase-1 learner of stream ``seed`` (key (0,)) and its training columns."""
    learned = train_learner(params, "pursuer", random_policy(), episodes, seed=seed, key=(0,))
    tail = np.asarray(learned.T[-min(last, episodes):], dtype=np.float64) / params.max_decisions
    return learned, {"train_last_T_over_Tmax": float(tail.mean()), "train_episodes": int(episodes)}


def learned_pursuer_phase1(params: Params, seed: int, *, episodes: int = 5000, eval_episodes: int = 1000,
                           last: int = 500) -> dict:
    """Phase 1 of the training scheme (Sec. III.B): the pursuer learns against the random evader.

    Reports the frozen learned pursuer on ``eval_episodes`` fresh episodes
    (the shared columns) and the mean T/Tmax of the last ``last`` training
    episodes (``train_last_T_over_Tmax``, the paper's Fig. 2a measure).  The
    learner is :func:`hydrotheory.learning.training.train_learner` (training episode k
    draws from ``SeedSequence(seed, spawn_key=(0, k))``); the evaluation games
    use the independent seed ``child_seed(seed, 1)``.
    """
    learned, train = _phase1_learner(params, seed, episodes, last)
    out = team_performance(params, learned.policy, random_policy(), eval_episodes, child_seed(seed, 1))
    return out | train


# -- the strategy census of the feature ablation (Appendix B) ----------------------------------
def strategy_shares(games) -> dict:
    """The census columns of the module docstring from labelled games (``PairGames``)."""
    cat, captured = categories(games, "pursuer"), np.asarray(games.captured, dtype=bool)
    n = int(captured.sum())
    out = {"games_with_capture": n}
    for c in STRATEGY_CATEGORIES:
        out[f"{c}_of_captures"] = float(np.mean(cat[captured] == c)) if n else math.nan
        out[f"{c}_of_games"] = float(np.mean(cat == c))
    return out


def _check_one_against_one(params: Params, task: str) -> None:
    g = params.game
    if g.n_pursuers != 1 or g.n_evaders != 1:
        raise HydrotheoryError(f"{task}: the strategy labels need one pursuer and one evader; got "
                               f"game.n_pursuers = {g.n_pursuers}, game.n_evaders = {g.n_evaders} (allowed: 1)")


def labelled_performance(params: Params, pursuer, evader, episodes: int, seed: int) -> dict:
    """:func:`team_performance` of one pursuer against one evader (the same games: recording a
    trajectory changes no random draw) plus :func:`strategy_shares` of those games."""
    games = play_labelled(params, pursuer, evader, 0, episodes, seed)
    out = performance(games.T, games.captured, params)
    out |= {"first_capture_over_Tmax": out["T_over_Tmax"], "first_capture_over_Tmax_sem": out["T_over_Tmax_sem"]}
    return out | strategy_shares(games)


def random_pursuer_labels(params: Params, seed: int, *, episodes: int = 1000) -> dict:
    """:func:`random_pursuer_phase` with the strategy census: the labels' false-positive level
    (a pursuer with no strategy), the reference of the ablation of Appendix B."""
    _check_one_against_one(params, "random_pursuer_labels")
    return labelled_performance(params, random_policy(), random_policy(), episodes, seed)


def learned_pursuer_labels(params: Params, seed: int, *, episodes: int = 5000, eval_episodes: int = 1000,
                           last: int = 500) -> dict:
    """:func:`learned_pursuer_phase1` (same learner, same evaluation games, same columns) with the
    strategy census of its evaluation games: which strategies a phase-1 pursuer learns with the
    feature set ``features.set`` (Appendix B)."""
    _check_one_against_one(params, "learned_pursuer_labels")
    learned, train = _phase1_learner(params, seed, episodes, last)
    out = labelled_performance(params, learned.policy, random_policy(), eval_episodes, child_seed(seed, 1))
    return out | train


TASKS = {
    "random_pursuer_phase": (random_pursuer_phase, {"episodes": Arg(1000, 1, 10**7)}),
    "pure_pursuit_phase": (pure_pursuit_phase, {"episodes": Arg(1000, 1, 10**7), "N_p": Arg(400, 1, 10**7)}),
    "learned_pursuer_phase1": (learned_pursuer_phase1, {"episodes": Arg(5000, 1, 10**7),
                                                        "eval_episodes": Arg(1000, 1, 10**7),
                                                        "last": Arg(500, 1, 10**7)}),
    "random_pursuer_labels": (random_pursuer_labels, {"episodes": Arg(1000, 1, 10**7)}),
    "learned_pursuer_labels": (learned_pursuer_labels, {"episodes": Arg(5000, 1, 10**7),
                                                        "eval_episodes": Arg(1000, 1, 10**7),
                                                        "last": Arg(500, 1, 10**7)}),
}


def check_task_args(task: str, given: dict, where: str) -> dict:
    """The full keyword arguments of ``task``: defaults filled in, every value range-checked."""
    _, declared = TASKS[task]
    if not isinstance(given, dict):
        raise HydrotheoryError(f"{where} must be a table")
    unknown = sorted(set(given) - set(declared))
    if unknown:
        raise HydrotheoryError(f"{where}: unknown argument {unknown[0]!r}; allowed: {', '.join(sorted(declared))}")
    out = {}
    for name, arg in declared.items():
        value = given.get(name, arg.default)
        if isinstance(value, bool) or not isinstance(value, int) or not arg.lo <= value <= arg.hi:
            raise HydrotheoryError(f"{where}: {name} must be an integer in [{arg.lo}, {arg.hi}], got {value!r}")
        out[name] = value
    return out


def run_task(task: str, params: Params, seed: int, args: dict) -> dict:
    """Run one task by name (what a sweep worker executes)."""
    func, _ = TASKS[task]
    return func(params, seed, **args)
