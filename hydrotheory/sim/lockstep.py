r"""The lockstep kernel: many independent games of the paper's pair, advanced one decision at a time together.

:func:`hydrotheory.sim.game.run_episode` plays one game: per decision it senses, chooses and
integrates Eqs. (1)-(2) over tau (:func:`hydrotheory.sim.step.advance`).  Here the games in play
are *lanes* of a structure of arrays (:data:`Lanes`: one row of ``S`` per state variable, one
column per game), and every decision runs in three phases:

* per lane, the step kernel's own :func:`~hydrotheory.sim.step.begin_decision` (features, actions
  drawn from the game's own Generator in swimmer order), its label row and its substep count
  (:func:`~hydrotheory.sim.step.opponent_substeps`).  A lane refined near contact (more than
  the configured minimum of substeps) is integrated right there by the step kernel's
  :func:`~hydrotheory.sim.step._advance_pair`;
* the other lanes share m = ``game.substeps`` and h = tau / m: each substep is one loop over them
  of :func:`~hydrotheory.physics.dynamics.rk4_pair_series` (branch-free, so that it vectorises),
  then, per lane, the rare step with a turn beyond the series' range redone by
  :func:`~hydrotheory.physics.dynamics.rk4_pair_substep`, the rotational-noise kicks (D_r > 0)
  from the lane's Generator, and the capture test; a captured lane stops at that substep;
* per lane, the end of the game (capture or Tmax): its results, its last row and its strategy
  labels (:func:`hydrotheory.sim.recognisers.episode_labels`, from the label rows recorded at each
  decision start with the lane's own cosines and sines of the headings,
  :func:`~hydrotheory.sim.step.label_row_of_headings`), and the lane takes the next pending
  game, or the last lane moves into it so that the loops run over live lanes only.

Every game thus performs the operations of the step kernel in the same order and consumes its
stream (start, then per decision the pursuer's and the evader's draws, then two normals per
substep) in the same order: T, capture, final state and labels are the same bits as
:func:`hydrotheory.sim.game.play_episode`'s (``tests/test_lockstep.py``).

Scope: the paper's pair (one pursuer, one evader, shapes B = 0, free space, no controller),
every policy kind without a controller.  :func:`hydrotheory.sim.game.play_episodes` takes this
path for such games and the per-game path for anything else; ``HYDROTHEORY_LOCKSTEP=0`` in the
environment (:func:`lockstep_enabled`) turns it off.
"""
from __future__ import annotations

import math
import os
from collections import namedtuple

import numpy as np
from numba.typed import List

from hydrotheory.agents.policies import CONTROLLER, N_ACTIONS
from hydrotheory.core.jit import hot_jit, jit, leaf_jit
from hydrotheory.physics.dynamics import EVADER, FLOW, SHAPE, TEAM, V, VARPI, D, rk4_pair_series, rk4_pair_substep, rotate, turn_rate
from hydrotheory.physics.flows import BOUNDARIES, FREE
from hydrotheory.sim.recognisers import UNLABELLED, episode_labels
from hydrotheory.sim.step import (LABEL_WIDTH, _advance_pair, begin_decision, label_row_of_headings,
                                  opponent_substeps, record_last)

__all__ = ["LANES", "ROW_BUDGET", "lanes_for", "Lanes", "Slots", "lockstep_enabled", "lockstep_supported", "generator_list",
           "run_lockstep"]

#: Games in play at once: enough to fill the vector units many times over, few enough that the
#: lanes' rows stay in cache and a worker's row buffers (labels) stay small.
LANES = 128
#: Bytes that the lanes' trajectory rows, recorded for the labels, may take.  Lanes are fewer when
#: games are long, down to one lane, the per-game path's single buffer.
ROW_BUDGET = 64 * 2**20


def lanes_for(rows: int, lanes: int = LANES) -> int:
    """Lanes for games of ``rows`` recorded label rows within :data:`ROW_BUDGET`."""
    return max(1, min(lanes, ROW_BUDGET // max(1, rows * LABEL_WIDTH * 8)))


#: Rows of ``Lanes.S``: the register state of :func:`~hydrotheory.physics.dynamics.rk4_pair_substep`.
X0, Y0, T0, C0, S0, X1, Y1, T1, C1, S1 = range(10)

#: The lanes' hot data, one column per lane in play: ``S`` (10, L) the pair's state, ``Om`` (2, L)
#: the decision's controls, ``act`` (L,) 1 while the lane integrates in the common loop, ``cap``
#: (L,) 1 once captured in this decision, ``flag`` (L,) the substep to redo, ``slot`` (L,) the
#: lane's row of :data:`Slots`.
Lanes = namedtuple("Lanes", "S Om act cap flag slot")
#: The lanes' cold data, by slot: ``game`` index in the batch, ``k`` decisions played, features
#: ``F`` (L, 2, width), pure-pursuit offsets ``pstate`` (L, 2, 1), trajectory rows ``traj``
#: (L, rows, LABEL_WIDTH) label rows (rows = 0: none recorded).
Slots = namedtuple("Slots", "game k F pstate traj")
#: Per-decision scratch of :func:`begin_decision`, shared by the lanes (each fills it before use).
Scratch = namedtuple("Scratch", "st alive probs actions target Om")


def lockstep_enabled() -> bool:
    """The switch: ``HYDROTHEORY_LOCKSTEP=0`` plays every game by the per-game path."""
    return os.environ.get("HYDROTHEORY_LOCKSTEP", "1").strip() != "0"


def lockstep_supported(params, policies) -> bool:
    """Whether games of ``policies`` under ``params`` are the lockstep kernel's: the paper's pair of
    shape B = 0 in free space, no controller."""
    g = params.game
    return (g.n_pursuers == 1 and g.n_evaders == 1 and len(policies) == 2 and BOUNDARIES[g.wall] == FREE
            and not params.arena.enabled and params.pursuer.B == 0.0 and params.evader.B == 0.0
            and all(p.kind != CONTROLLER for p in policies))


def new_lanes(n_lanes: int, width: int, rows: int):
    """(Lanes, Slots, Scratch) for ``n_lanes`` games with features ``width`` wide, ``rows`` rows each."""
    lanes = Lanes(np.zeros((10, n_lanes)), np.zeros((2, n_lanes)), np.zeros(n_lanes, dtype=np.int64),
                  np.zeros(n_lanes, dtype=np.int64), np.zeros(n_lanes, dtype=np.int64),
                  np.arange(n_lanes, dtype=np.int64))
    slots = Slots(np.zeros(n_lanes, dtype=np.int64), np.zeros(n_lanes, dtype=np.int64),
                  np.zeros((n_lanes, 2, width)), np.zeros((n_lanes, 2, 1)), np.zeros((n_lanes, rows, LABEL_WIDTH)))
    scratch = Scratch(np.zeros((2, 3)), np.ones(2, dtype=np.int64), np.zeros((2, N_ACTIONS)),
                      np.zeros(2, dtype=np.int64), np.array([1, 0], dtype=np.int64), np.zeros(2))
    return lanes, slots, scratch


@leaf_jit
def _load(lanes, slots, i, g, starts):
    """Lane i (its slot) takes game g from its start; a fresh game's features and targets are zero."""
    s = lanes.slot[i]
    slots.game[s] = g
    slots.k[s] = 0
    slots.F[s] = 0.0
    slots.pstate[s] = 0.0
    S = lanes.S
    S[X0, i], S[Y0, i], S[T0, i] = starts[g, 0], starts[g, 1], starts[g, 2]
    S[X1, i], S[Y1, i], S[T1, i] = starts[g, 3], starts[g, 4], starts[g, 5]


@leaf_jit
def _to_scratch(S, i, st):
    st[0, 0], st[0, 1], st[0, 2] = S[X0, i], S[Y0, i], S[T0, i]
    st[1, 0], st[1, 1], st[1, 2] = S[X1, i], S[Y1, i], S[T1, i]


@leaf_jit
def _from_scratch(S, i, st):
    S[X0, i], S[Y0, i], S[T0, i] = st[0, 0], st[0, 1], st[0, 2]
    S[X1, i], S[Y1, i], S[T1, i] = st[1, 0], st[1, 1], st[1, 2]


@hot_jit
def _decide(lanes, slots, w, i, rng, table, consts, seats, needs, mu, n_min):
    """Decision start of lane i (its game's Generator ``rng``) as in
    :func:`hydrotheory.sim.game.run_episode` and :func:`~hydrotheory.sim.step.advance`; a lane
    refined near contact is integrated here."""
    s = lanes.slot[i]
    st, alive = w.st, w.alive
    _to_scratch(lanes.S, i, st)
    alive[0], alive[1] = 1, 1
    traj, k = slots.traj[s], slots.k[s]
    begin_decision(st, alive, table, consts, seats, needs, mu, k, slots.F[s], w.target, slots.pstate[s],
                   w.probs, w.actions, rng)
    m = opponent_substeps(st, 0, 1, table, consts) if consts.adaptive != 0.0 else n_min
    w.Om[0] = turn_rate(w.actions[0], table[0, VARPI])
    w.Om[1] = turn_rate(w.actions[1], table[1, VARPI])
    lanes.cap[i] = 0
    heads = (math.cos(st[0, 2]), math.sin(st[0, 2]), math.cos(st[1, 2]), math.sin(st[1, 2]))
    if traj.shape[0] > 0:          # the label row, with the cosines and sines the substeps use
        label_row_of_headings(traj[k], k * consts.tau, st[0, 0], st[0, 1], heads[0], heads[1], st[1, 0], st[1, 1],
                              st[1, 2], heads[2], heads[3], w.actions[1])
    if m == n_min:
        S = lanes.S
        S[C0, i], S[S0, i], S[C1, i], S[S1, i] = heads
        lanes.Om[0, i], lanes.Om[1, i] = w.Om[0], w.Om[1]
        lanes.act[i] = 1
        return
    h = consts.tau / m
    noise = math.sqrt(2.0 * consts.D_r * h) if consts.D_r > 0.0 else 0.0
    lanes.cap[i] = _advance_pair(st, alive, table, w.Om, m, h, noise, consts.Rc * consts.Rc, rng, heads)
    lanes.act[i] = 0
    _from_scratch(lanes.S, i, st)


@leaf_jit
def _lane_state(S, i):
    return (S[X0, i], S[Y0, i], S[T0, i], S[C0, i], S[S0, i], S[X1, i], S[Y1, i], S[T1, i], S[C1, i], S[S1, i])


@hot_jit
def _series_substep(S, Om, act, flag, n, sw, h):
    """One RK4 substep of every active lane (the vectorised loop): lanes whose step stayed within
    the series' range are written, the others flagged for :func:`_redo_substep`."""
    for i in range(n):
        q, ok = rk4_pair_series(_lane_state(S, i), sw, Om[0, i], Om[1, i], h)
        a = act[i] != 0
        put = a & ok
        flag[i] = 1 if a & (not ok) else 0
        S[X0, i] = q[0] if put else S[X0, i]
        S[Y0, i] = q[1] if put else S[Y0, i]
        S[T0, i] = q[2] if put else S[T0, i]
        S[C0, i] = q[3] if put else S[C0, i]
        S[S0, i] = q[4] if put else S[S0, i]
        S[X1, i] = q[5] if put else S[X1, i]
        S[Y1, i] = q[6] if put else S[Y1, i]
        S[T1, i] = q[7] if put else S[T1, i]
        S[C1, i] = q[8] if put else S[C1, i]
        S[S1, i] = q[9] if put else S[S1, i]


@leaf_jit
def _store(S, i, q):
    S[X0, i], S[Y0, i], S[T0, i], S[C0, i], S[S0, i] = q[0], q[1], q[2], q[3], q[4]
    S[X1, i], S[Y1, i], S[T1, i], S[C1, i], S[S1, i] = q[5], q[6], q[7], q[8], q[9]


@leaf_jit
def _redo_substep(S, Om, flag, n, sw, h):
    """The flagged lanes' substep by :func:`rk4_pair_substep` (a turn beyond |d| = 0.5)."""
    for i in range(n):
        if flag[i] != 0:
            _store(S, i, rk4_pair_substep(_lane_state(S, i), sw, Om[0, i], Om[1, i], h))


@leaf_jit
def _kick(S, i, noise, rng):
    """The rotational-noise kicks after a substep, pursuer then evader, as in :func:`_advance_pair`."""
    kick = noise * rng.standard_normal()
    S[C0, i], S[S0, i] = rotate(S[C0, i], S[S0, i], kick)
    S[T0, i] = S[T0, i] + kick
    kick = noise * rng.standard_normal()
    S[C1, i], S[S1, i] = rotate(S[C1, i], S[S1, i], kick)
    S[T1, i] = S[T1, i] + kick


@leaf_jit
def _capture_test(S, act, cap, n, rc2):
    """Capture within Rc after a substep (the squares of :func:`_advance_pair`); a captured lane stops."""
    for i in range(n):
        dx, dy = S[X1, i] - S[X0, i], S[Y1, i] - S[Y0, i]
        hit = 1 if (dx * dx + dy * dy <= rc2) & (act[i] != 0) else 0
        cap[i] = cap[i] | hit
        act[i] = act[i] & (1 - hit)


@jit
def _common_substeps(lanes, slots, n, gens, sw, n_min, h, noise, rc2):
    """The substeps of every lane of the common count n_min (the second phase)."""
    S, Om, act = lanes.S, lanes.Om, lanes.act
    for _ in range(n_min):
        _series_substep(S, Om, act, lanes.flag, n, sw, h)
        _redo_substep(S, Om, lanes.flag, n, sw, h)
        if noise > 0.0:
            for i in range(n):
                if act[i] != 0:
                    _kick(S, i, noise, gens[slots.game[lanes.slot[i]]])
        _capture_test(S, act, lanes.cap, n, rc2)


@hot_jit
def _finish(lanes, slots, w, i, table, tau, max_decisions, T, captured, final):
    """End of lane i's decision: returns False if its game goes on; else writes its results (and
    the last row, as :func:`~hydrotheory.sim.step.record_last`) and returns True."""
    s = lanes.slot[i]
    k = slots.k[s]
    if lanes.cap[i] == 0 and k + 1 < max_decisions:
        slots.k[s] = k + 1
        return False
    g = slots.game[s]
    st, alive = w.st, w.alive
    _to_scratch(lanes.S, i, st)
    alive[0], alive[1] = 1, 1 - lanes.cap[i]
    n = k + 1
    record_last(slots.traj[s], n, st, alive, table, tau, w.actions, w.target)
    T[g] = n
    captured[g] = lanes.cap[i] != 0
    for c in range(3):
        final[g, c] = st[0, c]
        final[g, 3 + c] = st[1, c]
    return True


@jit
def _labels(slots, s, T, rc):
    """The strategy labels of the game in slot s, which has ended (-1 if no rows are recorded)."""
    traj = slots.traj[s]
    g = slots.game[s]
    return episode_labels(traj, T[g] + 1, rc) if traj.shape[0] > 0 else UNLABELLED


@leaf_jit
def _move(lanes, dst, src):
    """Lane src's hot data into lane dst (the slot goes along)."""
    for r in range(10):
        lanes.S[r, dst] = lanes.S[r, src]
    lanes.cap[dst] = lanes.cap[src]
    lanes.slot[dst], lanes.slot[src] = lanes.slot[src], lanes.slot[dst]


@jit
def _list_of(rng):
    out = List()
    out.append(rng)
    return out


@jit
def _push(out, rng):
    out.append(rng)


def generator_list(gens) -> List:
    """The typed List of the Generators ``gens`` (one or more) that :func:`run_lockstep` takes.

    Built by two compiled kernels of this module, so that the list's methods come from numba's
    on-disk cache: ``typed.List``'s own methods, called from Python, are compiled anew in every
    process, which cost most of a warm process's first game."""
    it = iter(gens)
    out = _list_of(next(it))
    for rng in it:
        _push(out, rng)
    return out


@jit
def run_lockstep(starts, gens, table, consts, seats, needs, mu, max_decisions, rc, lanes, slots, w,
                 T, captured, final, bits):
    """Play game g = 0 .. G-1 from ``starts[g]`` (G, 6) with Generator ``gens[g]`` (a typed List, each
    already past its start draws) in the lanes of :func:`new_lanes`; writes T[g], captured[g],
    final[g] (the flat 6-state) and bits[g] (labels if ``slots.traj`` records rows, else -1).

    ``table``, ``consts``, ``seats``, ``needs``, ``mu``: the pair's :class:`hydrotheory.sim.game.Game`;
    ``rc``: its recogniser constants."""
    n_games = starts.shape[0]
    n = min(lanes.act.shape[0], n_games)
    for i in range(n):
        _load(lanes, slots, i, i, starts)
    pending = n
    n_min = int(consts.substeps)
    w.alive[0], w.alive[1] = 1, 1
    sw = (table[0, V], table[0, D], int(table[0, FLOW]), table[1, V], table[1, D], int(table[1, FLOW]))
    h = consts.tau / n_min
    noise = math.sqrt(2.0 * consts.D_r * h) if consts.D_r > 0.0 else 0.0
    rc2 = consts.Rc * consts.Rc
    while n > 0:
        for i in range(n):
            _decide(lanes, slots, w, i, gens[slots.game[lanes.slot[i]]], table, consts, seats, needs, mu, n_min)
        _common_substeps(lanes, slots, n, gens, sw, n_min, h, noise, rc2)
        i = 0
        while i < n:
            if not _finish(lanes, slots, w, i, table, consts.tau, max_decisions, T, captured, final):
                i += 1
                continue
            if slots.traj.shape[1] > 0:
                bits[slots.game[lanes.slot[i]]] = _labels(slots, lanes.slot[i], T, rc)
            if pending < n_games:
                _load(lanes, slots, i, pending, starts)
                pending += 1
                i += 1
            else:
                n -= 1
                _move(lanes, i, n)
