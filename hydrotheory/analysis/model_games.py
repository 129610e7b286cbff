"""The data of the model's pictures: real games and one swimmer's flow (Fig. 1, the arena figure).

Fig. 1(a) shows a pusher's flow (Eqs. A5, A7) with the strain axes a pursuer senses at its position
(Eqs. 4-5), Fig. 1(b) a real game (start at R0, capture at Rc, Sec. II.A); the arena figure shows a
pusher's flow inside the no-slip circle and a game there.  The games are played and the flows
evaluated here, so that the drawing functions of :mod:`hydrotheory.figures` take only their data,
and restyling a figure recomputes nothing.
"""
from __future__ import annotations

import numpy as np

from hydrotheory.agents.policies import pure_pursuit_policy, random_policy
from hydrotheory.physics.fields import arena_flow_grid, dipole_extensional_axis, dipole_flow_grid, extensional_axis
from hydrotheory.sim.game import play_episode

__all__ = ["sketch_game", "arena_game", "model_flow", "arena_flow", "PANEL_D", "OBSERVER"]

#: Dipole strength drawn where the parameters' swimmer has none (D = 0 has no flow to show).
PANEL_D = 0.03
#: Where Fig. 1(a)'s pursuer senses the evader's flow: (x, y, heading), the evader at the origin.
OBSERVER = (-0.5, 0.55, -0.45)


def sketch_game(params, seed=0, candidates=40, min_fraction=0.04, max_fraction=0.15):
    """A real game for Fig. 1(b): the first captured in ``min_fraction <= T/Tmax <= max_fraction``.

    Pursuer: randomized pure pursuit with N_p = 400 (Sec. IV.A.1); evader: uniform
    random.  Falls back to the shortest of the ``candidates`` episodes.  Returns (episode, EpisodeResult).
    """
    best = None
    for k in range(candidates):
        res = play_episode(params, pure_pursuit_policy(400), random_policy(), seed=seed, episode=k,
                           trajectory=True)
        if res.captured and min_fraction <= res.T_over_Tmax <= max_fraction:
            return k, res
        if best is None or res.T < best[1].T:
            best = (k, res)
    return best


def arena_game(params, pursuer=None, seed=0, candidates=20, min_fraction=0.05):
    """A game for the arena figure's panel (c): ``pursuer`` (default pure pursuit, N_p = 400) against the
    random evader in the arena of ``params``; the first of ``candidates`` episodes that ends in a capture
    after at least ``min_fraction`` Tmax (so that the rim shows), else the best by (that long, captured,
    duration).  Returns (episode, EpisodeResult)."""
    if not params.arena.enabled:
        raise ValueError("arena_game needs parameters with arena.radius set")
    pursuer = pure_pursuit_policy(400) if pursuer is None else pursuer
    best, best_rank = None, None
    for k in range(candidates):
        res = play_episode(params, pursuer, random_policy(), seed=seed, episode=k, trajectory=True)
        rank = (res.T_over_Tmax >= min_fraction, bool(res.captured), res.T)
        if rank[0] and rank[1]:
            return k, res
        if best is None or rank > best_rank:
            best, best_rank = (k, res), rank
    return best


def model_flow(params) -> dict:
    """Fig. 1(a): the evader's flow on a grid around it, heading +x, and the strain cue at :data:`OBSERVER`.

    ``{"grid": (X, Y, U, V, W), "observer": (x, y, heading), "strain_axis": angle}``.
    """
    D = params.evader.D if params.evader.D != 0 else PANEL_D
    xp, yp, _ = OBSERVER
    return {"grid": dipole_flow_grid(D, n=121, r_min=0.08), "observer": OBSERVER,
            "strain_axis": dipole_extensional_axis(xp, yp, 0.0, D)}


def arena_flow(params) -> dict:
    """The arena figure's panel (b): the pursuer's flow in the arena of ``params``, its source pose, and the
    strain cue at the grid point nearest (-0.4, 0.3) radii.

    ``{"grid": (X, Y, U, V, W), "source": (x0, y0, heading), "observer": (x, y), "strain_axis": angle}``.
    """
    a = params.arena.radius
    D = params.pursuer.D if params.pursuer.D != 0 else PANEL_D
    x0, y0, th = 0.35 * a, -0.2 * a, 0.6
    X, Y, U, V, W, G = arena_flow_grid(D, x0, y0, th, a)
    i, j = np.unravel_index(np.nanargmin(np.abs(X - (-0.4 * a)) + np.abs(Y - 0.3 * a)), X.shape)
    return {"grid": (X, Y, U, V, W), "source": (x0, y0, th), "observer": (X[i, j], Y[i, j]),
            "strain_axis": extensional_axis(G[i, j])}

