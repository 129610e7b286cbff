"""Adapters between :mod:`hydrotheory.reproduce.pipeline` and the runs and baselines.

* :func:`train` / :func:`check_runs`: the training runs of Fig. 2 (Sec. III.B)
  through the alternating scheme of :data:`hydrotheory.learning.schemes.SCHEMES`, in parallel processes;
* :func:`learned_phase1`: the phase-1 pursuer's <T>/Tmax over the last episodes
  of phase 1 (the red dashed line of Fig. 4, paper ~0.19);
* :func:`fig4`, :func:`fig2a`: the figures of the baseline and learner helpers
  fed from the cached data;
* :func:`gallery_picks`: Fig. 2(b)-(m) episodes chosen by strategy recognition, from the
  training runs first (their stored trajectories, then the logged games whose labels fit an empty
  panel, replayed), then from the recorded games of the tournament's targeted best responses
  against their frozen targets, panels still empty from designed controllers (each game not of a
  training run named on its panel);
* :func:`find_switching`: the tailgating -> mirroring episode of Fig. 3
  (:func:`hydrotheory.analysis.switching.switching_episode`), written into the cache.
"""
from __future__ import annotations

import json
import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np

from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.io import atomic_savez, atomic_write_text
from hydrotheory.learning.phases import replay_games
from hydrotheory.learning.runs import RunPlan, load_runs
from hydrotheory.learning.schemes import scheme_named
from hydrotheory.learning.schemes.protocol import Job
import pandas as pd
from hydrotheory.figures.fig4_pure_pursuit import fig4_pure_pursuit_scan
from hydrotheory.analysis.baseline import best_persistency
from hydrotheory.figures.fig2_coevolution import fig2a_coevolution
from hydrotheory.analysis.designed_games import designed_games
from hydrotheory.analysis.gallery_picker import describe_episode, fill_gallery, logged_candidates, pick_in_order
from hydrotheory.learning.population import stored_response_games
from hydrotheory.analysis.switching import switching_episode
from hydrotheory.core.stats import mean_sem

__all__ = ["train", "check_runs", "load", "learned_phase1", "scan_table", "fig4", "fig2a",
           "gallery_from_runs", "gallery_picks", "response_summaries", "find_switching", "LAST",
           "BEST_RESPONSES"]

#: Episodes at the end of a phase averaged for its performance (Fig. 2a plateaus, Fig. 4 red line).
LAST = 500


# -- training -----------------------------------------------------------------------------------
def train(ctx, path, resume):
    """Train ``plan.runs`` runs into ``path/run<r>``; ``resume`` continues interrupted ones."""

    path = Path(path)
    if resume:  # a run folder killed before its manifest was written cannot resume: start it again
        for d in path.glob("run*"):
            if d.is_dir() and not (d / "manifest.json").exists():
                shutil.rmtree(d)
    p = ctx.plan
    # 3 runs on 2 cores: all at once (the OS shares the cores) ends sooner than 2 + 1.
    workers = min(p.runs, 2 * ctx.workers) if ctx.workers > 1 else 1
    plan = {"runs": p.runs, "seed": p.seed, "phases": p.phases, "episodes_per_phase": p.episodes_per_phase,
            **{k: getattr(RunPlan, k) for k in ("checkpoint_every", "trajectory_every", "trajectory_last")}}
    scheme_named("alternating").train(Job(ctx.params, path, plan, resume=resume, workers=workers,
                                          progress=ctx.progress, say=_quiet, stop=ctx.stop))
    check_runs(ctx, path)


def _quiet(message: str) -> None:
    """The pipeline's runs report through its own log and figures, not the command's summary table."""


def check_runs(ctx, path):
    """Refuse runs that are unfinished or were made with other parameters (never mix)."""

    runs = load_runs(path)
    p = ctx.plan
    if len(runs) != p.runs:
        raise HydrotheoryError(f"{path}: {len(runs)} runs, the plan asks for {p.runs}; rerun with --force")
    for r in runs:
        plan = r.manifest.get("plan", {})
        if not r.complete or plan.get("phases") != p.phases or plan.get("episodes_per_phase") != p.episodes_per_phase:
            raise HydrotheoryError(f"{r.path}: run unfinished or of another size; rerun with --force")
        digest = r.manifest.get("param_hash") or r.manifest.get("params_digest")
        if digest is not None and digest != ctx.params.digest():
            raise HydrotheoryError(f"{r.path}: trained with other parameters ({digest}); rerun with --force")
    ctx.__dict__["_runs"] = runs   # what load(ctx) returns from now on
    return runs


def load(ctx):
    """The cached runs (read once per reproduce call)."""
    if "_runs" not in ctx.__dict__:

        ctx.__dict__["_runs"] = load_runs(ctx.work["training"].path)
    return ctx.__dict__["_runs"]


def episodes_table(ctx):

    return pd.concat([r.episodes for r in load(ctx)], ignore_index=True)


def learned_phase1(episodes, episodes_per_phase, last=LAST):
    """(mean, sem) of T/Tmax over the last ``last`` episodes of phase 1, all runs pooled."""
    last = min(last, episodes_per_phase)
    sel = episodes[(episodes["phase"] == 1) & (episodes["episode"] >= episodes_per_phase - last)]
    x = sel["T_over_Tmax"].to_numpy(dtype=float)
    if len(x) == 0:
        return None
    return mean_sem(x)


def scan_table(ctx):

    return pd.read_csv(ctx.work["scan"].path / "pure_pursuit_scan.csv")


# -- figures fed from the cache -----------------------------------------------------------------
def fig4(ctx):
    """Fig. 4: the scan, with the phase-1 pursuer's <T>/Tmax when the runs exist."""

    learned = None
    if "training" in ctx.work:
        learned = learned_phase1(episodes_table(ctx), ctx.plan.episodes_per_phase)
    scan = scan_table(ctx)
    return fig4_pure_pursuit_scan(scan, learned, best=best_persistency(scan), label_learned="phase-1 pursuer")


def fig2a(ctx):
    """Fig. 2(a): co-evolution of <T>/Tmax over the phases, the best pure pursuit dashed."""

    baseline = float(best_persistency(scan_table(ctx))["mean_T_over_Tmax"]) if "scan" in ctx.work else None
    window = max(1, min(100, ctx.plan.episodes_per_phase // 5))
    return fig2a_coevolution(episodes_table(ctx), episodes_per_phase=ctx.plan.episodes_per_phase,
                             baseline=baseline, window=window)


#: Games per designed pair offered to the panels no learned game fills (Fig. 2 fallback).
DESIGNED_GAMES = 12
#: Folder of the tournament step holding the targeted best responses and their recorded games.
BEST_RESPONSES = "best_responses"


def response_summaries(games, params) -> list:
    """``(EpisodeSummary, trajectory)`` of every recorded game of the best responses ``games``
    (:class:`hydrotheory.learning.population.ResponseGames`), captioned
    ``<role>'s best response to <target>, game k`` (``evader's best response ...``:
    :data:`hydrotheory.analysis.gallery_picker.EVADER_RESPONSE`, a game of a trained evader)."""
    out = []
    for g in games:
        for k, traj in enumerate(g.trajectories):
            s = describe_episode(traj, params, -1, 0, k, bool(g.captured[k]))
            out.append((replace(s, source=f"{g.role}'s best response to {g.target}, game {k}"), traj))
    return out


def _stored_summaries(runs, params) -> list:
    return [(describe_episode(t.data, params, t.run, t.phase, t.episode, t.captured), t.data)
            for r in runs for t in r.trajectories]


#: A logged training game is replayed for the gallery only within this many games of its phase.
REPLAY_LIMIT = 1000


def replayed_summaries(runs, params, letters, limit: int = REPLAY_LIMIT) -> list:
    """``(EpisodeSummary, trajectory)`` of the logged training games that may fill the panels
    ``letters`` (:func:`hydrotheory.analysis.gallery_picker.logged_candidates`), replayed
    (:func:`hydrotheory.learning.phases.replay_games`); none if ``letters`` is empty."""
    out = []
    for r in runs:
        if not letters or "labels" not in r.episodes:
            continue
        for (run, phase), episodes in logged_candidates(r.episodes, letters, limit).items():
            for k, T, cap, rows in replay_games(r.path, phase, episodes):
                out.append((describe_episode(rows, params, run, phase, k, cap), rows))
    return out


def gallery_from_runs(runs, params, designed: int = DESIGNED_GAMES, seed: int = 0, responses=(),
                      replay: int = REPLAY_LIMIT):
    """Fig. 2(b)-(m) from loaded runs: ({letter: (EpisodeSummary, trajectory) or None}, n labelled).

    Panels no stored trajectory fills are offered the logged training games whose labels fit them,
    replayed within the first ``replay`` games of their phase (:func:`replayed_summaries`; 0:
    none), then the recorded games of the best responses ``responses``
    (:func:`response_summaries`), then ``designed`` games of each designed pair
    (:func:`hydrotheory.analysis.designed_games.designed_games`, seed ``seed``; 0: none), whose
    captions say ``designed:``; n counts the stored trajectories only."""
    stored = _stored_summaries(runs, params)
    chosen = pick_in_order([s for s, _ in stored])
    empty = {k for k, v in chosen.items() if v is None}
    replayed = replayed_summaries(runs, params, empty, replay) if replay else []
    offered = response_summaries(responses, params)
    trajs = {s.key: traj for s, traj in stored + replayed + offered}
    chosen = pick_in_order([s for s, _ in stored], [s for s, _ in replayed], [s for s, _ in offered])
    if designed and any(s is None for s in chosen.values()):
        games = designed_games(params, designed, seed)
        trajs |= {s.key: traj for s, traj in games}
        chosen = fill_gallery(chosen, [s for s, _ in games])
    return {k: (None if s is None else (s, trajs[s.key])) for k, s in chosen.items()}, len(stored)


def _response_games(ctx) -> list:
    """The recorded best-response games of the cached tournament (none without one)."""
    if "tournament" not in ctx.work:
        return []
    return stored_response_games(Path(ctx.work["tournament"].path) / BEST_RESPONSES)


def gallery_picks(ctx):
    """:func:`gallery_from_runs` on the cached runs and best responses (labelled once per reproduce call)."""
    if "_gallery" not in ctx.__dict__:
        ctx.__dict__["_gallery"] = gallery_from_runs(load(ctx), ctx.params, seed=ctx.plan.seed,
                                                     responses=_response_games(ctx))
    return ctx.__dict__["_gallery"]


# -- Fig. 3: an episode switching tailgating -> mirroring ---------------------------------------
def find_switching(ctx, path):
    """Write ``episode.json`` (found, label, switch) and ``trajectory.npz`` into ``path``."""
    traj, _, info = switching_episode(load(ctx), ctx.params, ctx.plan.switch_search, ctx.plan.seed,
                                      ctx.progress)
    if traj is not None:
        atomic_savez(Path(path) / "trajectory.npz", trajectory=np.asarray(traj, dtype=float))
    atomic_write_text(Path(path) / "episode.json", json.dumps(info, indent=2) + "\n")
    return info
