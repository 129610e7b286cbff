"""One game and many games (Sec. II.A and III.B).

A game starts with the agents at distance R0, the pursuer at the origin and
the evader in a uniformly random direction, both headings uniform; or from an
explicit state ``(x_p, y_p, theta_p, x_e, y_e, theta_e)``.  At every decision
time each agent senses the opponent's gradients (:mod:`hydrotheory.sensing`),
picks an action (:mod:`hydrotheory.policies`) and the pair is integrated for
tau (:mod:`hydrotheory.dynamics`).  The game ends at capture (R <= Rc, checked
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
from dataclasses import dataclass

import numpy as np

from hydrotheory._jit import jit
from hydrotheory.dynamics import TAU, W_E, W_P, D_E, D_P, advance, phys_array
from hydrotheory.geometry import bearing_angle
from hydrotheory.params import Params
from hydrotheory.policies import Policy, choose_action, needs_features
from hydrotheory.sensing import N_FEATURES, frame_cues, observables, update_features

__all__ = ["TRAJECTORY_COLUMNS", "EpisodeResult", "episode_rng", "random_start", "play_episode", "run_episode",
           "sense_into", "record_row",
           "play_episodes"]

TRAJECTORY_COLUMNS = ("t", "x_p", "y_p", "theta_p", "x_e", "y_e", "theta_e", "R", "Phi_e", "Phi_p",
                      "action_p", "action_e")


@dataclass(frozen=True)
class EpisodeResult:
    T: int                      # duration in decision times
    captured: bool
    T_over_Tmax: float
    final_state: np.ndarray
    trajectory: np.ndarray | None  # (T + 1, 12) rows of TRAJECTORY_COLUMNS, or None


def episode_rng(seed: int, episode: int) -> np.random.Generator:
    """The random stream of episode ``episode`` under root ``seed``."""
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed, spawn_key=(episode,))))


def random_start(params: Params, rng: np.random.Generator) -> np.ndarray:
    """Agents at distance R0 in a random direction, random headings (Sec. III.B)."""
    alpha, th_p, th_e = 2.0 * np.pi * rng.random(3)
    R0 = params.game.R0
    return np.array([0.0, 0.0, th_p, R0 * math.cos(alpha), R0 * math.sin(alpha), th_e])


@jit
def sense_into(F, s, observer_is_pursuer, phys, mu, first):
    """Sense the opponent (Eqs. 3-5), update the features F of Table I in place."""
    if observer_is_pursuer:
        w, L, S = frame_cues(s[0], s[1], s[2], s[3], s[4], s[5], phys[D_E])
    else:
        w, L, S = frame_cues(s[3], s[4], s[5], s[0], s[1], s[2], phys[D_P])
    w, Rhat, gamma = observables(w, L, S)
    update_features(F, w, Rhat, gamma, mu, first)


@jit
def record_row(traj, k, s, tau, a_p, a_e):
    traj[k, 0] = k * tau
    for i in range(6):
        traj[k, 1 + i] = s[i]
    traj[k, 7] = math.hypot(s[3] - s[0], s[4] - s[1])
    traj[k, 8] = bearing_angle(s[0], s[1], s[2], s[3], s[4])
    traj[k, 9] = bearing_angle(s[3], s[4], s[5], s[0], s[1])
    traj[k, 10] = a_p
    traj[k, 11] = a_e


@jit
def run_episode(s, phys, mu, max_decisions, kp, ip, wp, ke, ie, we, feat_p, feat_e, rng, traj):
    """Compiled game loop; evolves ``s`` in place, returns (T, captured).

    ``traj`` has shape (max_decisions + 1, 12) to record, or (0, 12) not to.
    """
    Fp = np.zeros(N_FEATURES)
    Fe = np.zeros(N_FEATURES)
    probs = np.zeros(3)
    pst_p = np.zeros(1)
    pst_e = np.zeros(1)
    half_p = 0.5 * phys[W_P] * phys[TAU]
    half_e = 0.5 * phys[W_E] * phys[TAU]
    record = traj.shape[0] > 0
    for k in range(max_decisions):
        if feat_p:
            sense_into(Fp, s, True, phys, mu, k == 0)
        if feat_e:
            sense_into(Fe, s, False, phys, mu, k == 0)
        bear_p = bearing_angle(s[0], s[1], s[2], s[3], s[4])   # Phi_e, seen by the pursuer
        bear_e = bearing_angle(s[3], s[4], s[5], s[0], s[1])   # Phi_p, seen by the evader
        a_p = choose_action(kp, ip, wp, k, Fp, bear_p, half_p, pst_p, probs, rng)
        a_e = choose_action(ke, ie, we, k, Fe, bear_e, half_e, pst_e, probs, rng)
        if record:
            record_row(traj, k, s, phys[TAU], a_p, a_e)
        if advance(s, a_p, a_e, phys, rng):
            if record:
                record_row(traj, k + 1, s, phys[TAU], -1, -1)
            return k + 1, True
    if record:
        record_row(traj, max_decisions, s, phys[TAU], -1, -1)
    return max_decisions, False


def play_episode(params: Params, pursuer: Policy, evader: Policy, *, seed: int = 0, episode: int = 0,
                 init=None, trajectory: bool = False) -> EpisodeResult:
    """Play one game; ``init`` overrides the random start (the stream is still used for actions)."""
    rng = episode_rng(seed, episode)
    start = random_start(params, rng)
    s = start if init is None else np.array(init, dtype=np.float64).reshape(6)
    n_max = params.max_decisions
    traj = np.zeros((n_max + 1 if trajectory else 0, len(TRAJECTORY_COLUMNS)))
    T, captured = run_episode(s, phys_array(params), params.features.mu, n_max,
                              pursuer.kind, pursuer.ints, pursuer.weights,
                              evader.kind, evader.ints, evader.weights,
                              needs_features(pursuer.kind), needs_features(evader.kind), rng, traj)
    return EpisodeResult(int(T), bool(captured), T / n_max, s, traj[: T + 1] if trajectory else None)


def _play_one(spec, seed, k):
    params, pursuer, evader = spec
    res = play_episode(params, pursuer, evader, seed=seed, episode=k)
    return res.T, res.captured


def play_episodes(params: Params, pursuer: Policy, evader: Policy, n: int, *, seed: int = 0,
                  first: int = 0, workers: int = 1, progress: bool = False, chunk: int = 50):
    """Play episodes ``first .. first + n - 1``; returns (T, captured) arrays.

    Results do not depend on ``workers`` or ``chunk``: each episode owns its stream
    (the worker pool is :func:`hydrotheory.batch.run_batch`).
    """
    from hydrotheory.batch import run_batch

    return run_batch(_play_one, (params, pursuer, evader), n, seed=seed, first=first, workers=workers,
                     progress=progress, desc=f"{pursuer.name} vs {evader.name}", chunk=chunk)
