"""One game and many games (Sec. II.A and III.B).

A game starts with the agents at distance R0, the pursuer at the origin and
the evader in a uniformly random direction, both headings uniform; or from an
explicit state ``(x_p, y_p, theta_p, x_e, y_e, theta_e)``.  At every decision
time each agent senses the opponent's gradients (:mod:`hydrotheory.physics.sensing`),
picks an action (:mod:`hydrotheory.agents.policies`) and the pair is integrated for
tau (:func:`hydrotheory.sim.step.advance`, the one step kernel).  The game ends at capture (R <= Rc, checked
at every substep) or after ``max_decisions = Tmax / tau`` decisions.  Its
duration ``T`` counts decisions, as in the paper: capture during decision k
(0-based) gives T = k + 1; no capture gives T = Tmax / tau.  The pursuer's
return is -T, the evader's +T.

Randomness: episode k of a batch with root ``seed`` draws everything (start,
actions, pure-pursuit targets, noise) from
``Generator(PCG64(SeedSequence(seed, spawn_key=(k,))))``, the k-th child of
``SeedSequence(seed).spawn``; so episode k is the same whatever the batch
size, the first index or the number of worker processes.  Per decision the
stream is consumed in a fixed order: pursuer's action, evader's action, then
the noise of each substep.
"""
from __future__ import annotations

import math
from collections import namedtuple
from dataclasses import dataclass

import numpy as np

from hydrotheory.agents.policies import N_ACTIONS, Policy, needs_features
from hydrotheory.core.batch import run_batch
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.jit import jit
from hydrotheory.core.params import Params
from hydrotheory.core.seeding import stream
from hydrotheory.physics.dynamics import WORK_COLUMNS, swimmer_table
from hydrotheory.physics.sensing import feature_width
from hydrotheory.sim.lockstep import LANES, generator_list, lanes_for, lockstep_enabled, lockstep_supported, new_lanes, run_lockstep
from hydrotheory.sim.recognisers import UNLABELLED, episode_labels, recogniser_constants, trajectory_labels
from hydrotheory.sim.starts import check_finite_end, clear_start
from hydrotheory.sim.step import (LABEL_WIDTH, TRAJECTORY_COLUMNS, Seats, advance, begin_decision, count_captures, nearest_opponents, record_last,
                                  row_width, seats_of, sensing_swimmers, step_constants)

__all__ = ["TRAJECTORY_COLUMNS", "trajectory_columns", "EpisodeResult", "episode_rng", "random_start", "team_start", "Game", "game_of", "play_game",
           "play_episode", "run_episode", "play_episodes",
           "LockstepResult", "play_lockstep"]



def trajectory_columns(n_pursuers: int = 1, n_evaders: int = 1) -> tuple:
    """Columns of a trajectory: :data:`TRAJECTORY_COLUMNS` for the pair; for teams
    ``t, x_p0, y_p0, theta_p0, ..., x_e0, ..., R, bearing_p0, ..., bearing_e0, ..., action_p0, ...``
    with R the smallest pursuer-evader distance and each bearing that of the nearest opponent."""
    if n_pursuers == 1 and n_evaders == 1:
        return TRAJECTORY_COLUMNS
    names = [f"p{i}" for i in range(n_pursuers)] + [f"e{j}" for j in range(n_evaders)]
    return (("t",) + tuple(f"{c}_{n}" for n in names for c in ("x", "y", "theta")) + ("R",)
            + tuple(f"bearing_{n}" for n in names) + tuple(f"action_{n}" for n in names))


@dataclass(frozen=True)
class EpisodeResult:
    T: int                      # duration in decision times
    captured: bool
    T_over_Tmax: float
    final_state: np.ndarray     # flat (x, y, theta) per swimmer: the paper's 6-vector for the pair
    trajectory: np.ndarray | None  # (T + 1, columns) rows of trajectory_columns(...), or None
    capture_k: np.ndarray | None = None   # per swimmer: decision count of its capture (-1: never)
    labels: int = UNLABELLED    # strategy labels (bits of hydrotheory.sim.recognisers.LABELS); -1: none


@dataclass(frozen=True)
class Game:
    """Everything the compiled loop needs besides the state: swimmers, constants, policies."""

    table: np.ndarray           # (N, 5) swimmer parameters (physics.dynamics)
    consts: tuple               # StepConstants
    seats: Seats
    needs: np.ndarray           # (N,) bool: swimmer reads features
    mu: float
    max_decisions: int
    recognise: tuple | None = None   # RecogniserConstants of the pair (None for teams: no labels)


def game_of(params: Params, policies, n_pursuers: int = 1) -> Game:
    """A game with one policy per swimmer, pursuers first: the paper's ``[pursuer, evader]`` by default.

    A policy file trained with another feature set than ``features.set`` is refused: its weights
    on the features that set drops were never learned; so is a softmax policy whose xi is not as
    wide as the set's features (13, or 31 for ``extended``)."""
    width = feature_width(params.features.set)
    for p in policies:
        if p.features and needs_features(p.kind) and p.features != params.features.set:
            raise HydrotheoryError(f"policy {p.name or 'softmax-linear'} was trained with features.set = "
                                   f"{p.features!r}, but this game has features.set = {params.features.set!r}; "
                                   f"pass --set features.set={p.features}")
        if needs_features(p.kind) and p.xi.shape[1] != width:
            raise HydrotheoryError(f"policy {p.name or 'softmax-linear'} weighs {p.xi.shape[1]} features, but "
                                   f"features.set = {params.features.set!r} has {width}")
    table = swimmer_table(params, n_pursuers, len(policies) - n_pursuers)
    pair = n_pursuers == 1 and len(policies) == 2
    return Game(table, step_constants(params), seats_of(policies, width), sensing_swimmers(policies),
                params.features.mu, params.max_decisions, recogniser_constants(params) if pair else None)


def episode_rng(seed: int, episode: int) -> np.random.Generator:
    """The random stream of episode ``episode`` under root ``seed``."""
    return stream(seed, (episode,))


def random_start(params: Params, rng: np.random.Generator) -> np.ndarray:
    """The paper's start (Sec. III.B): pursuer at the origin, evader at distance R0 in a random
    direction, random headings; the flat 6-vector (x_p, y_p, theta_p, x_e, y_e, theta_e)."""
    return team_start(params, 1, 1, rng).reshape(6)


def team_start(params: Params, n_pursuers: int, n_evaders: int, rng: np.random.Generator) -> np.ndarray:
    """Start of a game between teams, as an (N, 3) state, pursuers first.

    Pursuers stand equally spaced on a circle of radius R0/2 around the origin (at the origin
    when alone), the circle turned by a random angle; evader j starts at distance R0 from
    pursuer ``j mod n_pursuers`` in a uniformly random direction; every heading is uniform.
    Draws, in order: the evaders' directions, every heading (pursuers first), then the
    circle's angle if there are several pursuers.  With a plane wall (``game.wall = "plane"``)
    the configuration is raised until its lowest swimmer is R0 above the wall.  For one pursuer and one evader this is the
    paper's start, drawn exactly as ``2 pi rng.random(3) = (alpha, theta_p, theta_e)``.  A team start
    with two swimmers closer than Rc (or one outside the fluid) is drawn again from the same stream
    (:func:`hydrotheory.sim.starts.clear_start`).
    """
    return clear_start(params, lambda: _team_draw(params, n_pursuers, n_evaders, rng), n_pursuers)


def _team_draw(params: Params, n_pursuers: int, n_evaders: int, rng: np.random.Generator) -> np.ndarray:
    """One draw of :func:`team_start`'s configuration, unchecked."""
    n = n_pursuers + n_evaders
    u = 2.0 * np.pi * rng.random(n_evaders + n)
    R0 = params.game.R0
    st = np.zeros((n, 3))
    st[:, 2] = u[n_evaders:]
    if n_pursuers > 1:
        turn = 2.0 * np.pi * rng.random()
        for i in range(n_pursuers):
            a = turn + 2.0 * np.pi * i / n_pursuers
            st[i, 0], st[i, 1] = 0.5 * R0 * math.cos(a), 0.5 * R0 * math.sin(a)
    for j in range(n_evaders):
        host = st[j % n_pursuers]
        st[n_pursuers + j, 0] = host[0] + R0 * math.cos(u[j])
        st[n_pursuers + j, 1] = host[1] + R0 * math.sin(u[j])
    if params.game.wall == "plane":            # the whole start raised: lowest swimmer R0 above the wall
        st[:, 1] += R0 - st[:, 1].min()
    return st


@jit
def run_episode(st, table, consts, seats, needs, mu, max_decisions, rng, traj, capture_k):
    """Compiled game loop; evolves ``st`` (N, 3) in place, returns (T, every evader captured).

    ``traj`` has shape (max_decisions + 1, row_width(N)) to record, or (0, ...) not to;
    ``capture_k[j]`` receives the decision count at which evader j was caught (-1: never).
    """
    n = st.shape[0]
    alive = np.ones(n, dtype=np.int64)
    F = np.zeros((n, seats.xi.shape[2]))      # the width of the game's feature set
    probs = np.zeros((n, N_ACTIONS))
    pstate = np.zeros((n, 1))
    actions = np.zeros(n, dtype=np.int64)
    target = np.zeros(n, dtype=np.int64)
    work = np.zeros((WORK_COLUMNS, n))
    nearest_opponents(st, alive, table, target)
    for k in range(max_decisions):
        begin_decision(st, alive, table, consts, seats, needs, mu, k, F, target, pstate, probs, actions, rng)
        if advance(st, alive, actions, table, consts, seats, k, target, work, rng, traj) > 0:
            if count_captures(table, alive, capture_k, k) == 0:
                record_last(traj, k + 1, st, alive, table, consts.tau, actions, target)
                return k + 1, True
        if n > 2:
            nearest_opponents(st, alive, table, target)
    record_last(traj, max_decisions, st, alive, table, consts.tau, actions, target)
    return max_decisions, False


def play_game(game: Game, start: np.ndarray, rng: np.random.Generator, *, trajectory: bool = False,
              labels: bool = False) -> EpisodeResult:
    """Play one game from ``start`` (flat or (N, 3)).

    ``labels``: the pair's strategy labels (:func:`hydrotheory.sim.recognisers.episode_labels`),
    from label rows recorded into a scratch buffer, or from the trajectory if it is kept anyway
    (the same bits); recording draws nothing, so T is the same either way.
    """
    st = np.array(start, dtype=np.float64).reshape(-1, 3)
    n = st.shape[0]
    label = labels and game.recognise is not None
    rows = (game.max_decisions + 1) if (trajectory or label) else 0
    traj = np.zeros((rows, row_width(n))) if trajectory else np.empty((rows, LABEL_WIDTH if label else row_width(n)))
    capture_k = np.full(n, -1, dtype=np.int64)
    T, captured = run_episode(st, game.table, game.consts, game.seats, game.needs, game.mu, game.max_decisions,
                              rng, traj, capture_k)
    if label:
        bits = int((trajectory_labels if trajectory else episode_labels)(traj, T + 1, game.recognise))
    else:
        bits = UNLABELLED
    return EpisodeResult(int(T), bool(captured), T / game.max_decisions, st.reshape(-1),
                         traj[: T + 1] if trajectory else None, capture_k, bits)


def play_episode(params: Params, pursuer: Policy, evader: Policy, *, seed: int = 0, episode: int = 0,
                 init=None, trajectory: bool = False, labels: bool = False) -> EpisodeResult:
    """Play one game; ``init`` overrides the random start (the stream is still used for actions);
    ``labels``: with the pair's strategy labels (:attr:`EpisodeResult.labels`).

    With teams (``game.n_pursuers``, ``game.n_evaders``) every pursuer plays ``pursuer`` and every
    evader ``evader``; T is the capture of the last evader (Tmax if one survives).
    """
    n_p, n_e = params.game.n_pursuers, params.game.n_evaders
    rng = episode_rng(seed, episode)
    start = team_start(params, n_p, n_e, rng)
    s = start if init is None else np.array(init, dtype=np.float64).reshape(n_p + n_e, 3)
    game = game_of(params, [pursuer] * n_p + [evader] * n_e, n_p)
    return play_game(game, s, rng, trajectory=trajectory, labels=labels)


def _play_one(spec, seed, k):
    params, pursuer, evader, labels = spec
    res = play_episode(params, pursuer, evader, seed=seed, episode=k, labels=labels)
    g = params.game
    check_finite_end(res.final_state, g.n_pursuers, g.n_evaders, res.T, what=f"game {k} (seed {seed})")
    return (res.T, res.captured, res.labels) if labels else (res.T, res.captured)


#: Results of :func:`play_lockstep`, one entry per game: T, captured, final (G, 6) states, labels.
LockstepResult = namedtuple("LockstepResult", "T captured final labels")


def play_lockstep(params: Params, pursuer: Policy, evader: Policy, episodes, *, seed: int = 0,
                  labels: bool = False, lanes: int = LANES) -> LockstepResult:
    """Play the episodes ``episodes`` (indices) of the paper's pair in the lockstep kernel
    (:mod:`hydrotheory.sim.lockstep`): the same bits as :func:`play_episode` for each, whose
    ``labels`` come from rows recorded per lane.  Only for games :func:`lockstep_supported` accepts."""
    episodes = np.asarray(episodes, dtype=np.int64).reshape(-1)
    game = game_of(params, [pursuer, evader])
    n = episodes.size
    starts, gens = np.empty((n, 6)), []
    for j, k in enumerate(episodes):
        rng = episode_rng(seed, int(k))
        starts[j] = random_start(params, rng)
        gens.append(rng)
    T, captured = np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.bool_)
    final, bits = np.zeros((n, 6)), np.full(n, UNLABELLED, dtype=np.int64)
    if n:
        rows = game.max_decisions + 1 if labels else 0
        hot, cold, scratch = new_lanes(min(lanes_for(rows, lanes), n), game.seats.xi.shape[2], rows)
        run_lockstep(starts, generator_list(gens), game.table, game.consts, game.seats, game.needs, game.mu, game.max_decisions,
                     recogniser_constants(params), hot, cold, scratch, T, captured, final, bits)
    return LockstepResult(T, captured, final, bits)


def _play_chunk(spec, seed, indices):
    params, pursuer, evader, labels = spec
    res = play_lockstep(params, pursuer, evader, indices, seed=seed, labels=labels)
    for j in np.flatnonzero(~np.isfinite(res.final).all(axis=1)):
        check_finite_end(res.final[j], 1, 1, res.T[j], what=f"game {indices[j]} (seed {seed})")
    cols = (res.T, res.captured, res.labels) if labels else (res.T, res.captured)
    return np.stack([np.asarray(c, dtype=np.int64) for c in cols], axis=1)


#: Games per chunk of the lockstep path: a worker's chunk fills its lanes many times over.
LOCKSTEP_CHUNK = 4096


def play_episodes(params: Params, pursuer: Policy, evader: Policy, n: int, *, seed: int = 0,
                  first: int = 0, workers: int = 1, progress: bool = False, chunk: int = 50,
                  labels: bool = False, lockstep: bool | None = None):
    """Play episodes ``first .. first + n - 1``; returns (T, captured) arrays, and with ``labels``
    a third, each game's strategy labels (:attr:`EpisodeResult.labels`).

    Results do not depend on ``workers`` or ``chunk``: each episode owns its stream
    (the worker pool is :func:`hydrotheory.core.batch.run_batch`).  The paper's pair plays in the
    lockstep kernel (:func:`play_lockstep`, the same bits), each worker over its own chunk of
    games, unless ``lockstep`` is False or ``HYDROTHEORY_LOCKSTEP=0``
    (:func:`hydrotheory.sim.lockstep.lockstep_enabled`); other games play one at a time.
    A game that ends in a non-finite state is refused in one line naming it, the swimmer and the
    decision (:func:`hydrotheory.sim.starts.check_finite_end`): nothing of the batch is returned.
    """
    use = lockstep_enabled() if lockstep is None else lockstep
    spec = (params, pursuer, evader, labels)
    desc = f"{pursuer.name} vs {evader.name}"
    if use and lockstep_supported(params, [pursuer, evader]):
        per_worker = -(-max(n - 1, 1) // max(workers, 1))
        return run_batch(_play_one, spec, n, seed=seed, first=first, workers=workers, progress=progress, desc=desc,
                         chunk=max(chunk, min(per_worker, LOCKSTEP_CHUNK)), play_chunk=_play_chunk)
    return run_batch(_play_one, spec, n, seed=seed, first=first, workers=workers,
                     progress=progress, desc=desc, chunk=chunk)
