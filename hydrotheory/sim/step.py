r"""The one step kernel: N swimmers over one decision time, their captures, their choices.

Every game of the package -- the paper's episode (:mod:`hydrotheory.sim.game`), the learner's
episode (:mod:`hydrotheory.learning.training`), the full-information controllers
(:mod:`hydrotheory.sim.kinematic`) and the environments (:mod:`hydrotheory.sim.envs`) -- is a
loop over decisions that calls three kernels of this module:

* :func:`choose_all`: each swimmer's action from its policy (the random stream is consumed
  in swimmer order: pursuers, then evaders);
* :func:`advance`: Eqs. (1)-(2) integrated over tau (RK4 substeps of
  :mod:`hydrotheory.physics.dynamics`, Euler-Maruyama rotational noise, headings imposed by
  controllers), with capture checked after every substep;
* :func:`sense_all`: every swimmer that needs features senses the others' total flow gradient
  (:func:`hydrotheory.physics.sensing.sense`).

Capture: a live evader within Rc of any pursuer is captured; it stops, and its flow is removed.
Teammates are not captured; they are discs of diameter Rc that cannot overlap
(:func:`_keep_apart`): the point-dipole field (Appendix A) holds only outside a body length, and two
point swimmers of one team passing through each other would sense and be moved by a field without
bound.
:func:`advance` returns at the first substep after which no evader is left (for the paper's pair,
the state is then the one at that substep) and otherwise finishes the decision.

Why the agents' layer sits below this one: the compiled loop calls the policies' compiled action
choice and the controllers' heading laws, so :mod:`hydrotheory.agents` is imported here, never
the other way round.

The paper's pair (two live opponents of shape B = 0, free space, no controller) takes the
register path :func:`_advance_pair`: the same operations in the same order as the general
substep, without its scratch array and loops over swimmers, so the same bits at a lower cost.

Noise: with D_r > 0, after every substep each free swimmer (no imposed heading) draws one
normal ``sqrt(2 D_r h) N(0, 1)`` kick on its heading, in swimmer order.  Substeps: the
configured minimum, refined near contact (``adaptive``) from the smallest separation of live
swimmers, times ``REFINE`` when a heading is imposed (its turning rate is unbounded).

Glossary of the names every kernel of the game loop takes (one place for all of them):

``st``
    the state, (N, 3) rows (x, y, theta), pursuers first, then evaders.
``alive``
    (N,) 1 for a swimmer still in the game, 0 for a captured evader (its flow removed).
``table``
    the swimmers' parameters, (N, columns) rows v, varpi, D, team, flow model, shape B, flow scale
    (:func:`hydrotheory.physics.dynamics.swimmer_table`; column indices ``V``, ``VARPI``, ``D``, ...).
``consts``
    :data:`StepConstants`: Rc, tau, D_r, the minimum substeps, adaptive refinement, the boundary.
``seats``
    :data:`Seats`: each swimmer's policy as arrays (its kind, schedule, softmax weights,
    controller law); a *seat* is the place in the game that a policy plays.
``needs``
    (N,) whether each swimmer senses the flow (its policy reads features).
``mu``
    the memory rate of the features with memory, F7 - F12 of Table I (:mod:`hydrotheory.physics.sensing`).
``F``
    (N, n) features of each swimmer as its policy reads them (n = 13, or 31 for ``extended``).
``target``
    (N,) the opponent each swimmer aims at and measures its bearing to (the nearest at the
    decision's start; for the pair, each other).
``pstate``
    (N, 1) a policy's own state between decisions (pure pursuit's current target direction).
``probs``
    (N, 3) the action probabilities of each swimmer's last choice (the learner's compatible features).
``actions``
    (N,) the chosen action codes: 0 straight, 1 (+, counterclockwise), 2 (-, clockwise).
``work``
    scratch of the RK4 substep, one row per quantity (:data:`hydrotheory.physics.dynamics.WORK_COLUMNS`).
``traj``
    the rows to record (:func:`record_row`): trajectory rows (:data:`TRAJECTORY_COLUMNS`), the
    pair's narrower label rows (:data:`LABEL_COLUMNS`), or an empty array not to record.
``rng``
    the game's Generator: every draw of the game comes from it, in the order of
    :mod:`hydrotheory.sim.game`.
"""
from __future__ import annotations

import math
from collections import namedtuple

import numpy as np

from hydrotheory.physics.constraints import NO_LAW, imposed_heading
from hydrotheory.agents.policies import CONTROLLER, N_ACTIONS, PURE_PURSUIT, choose_action, needs_features
from hydrotheory.core.jit import hot_jit, jit, leaf_jit
from hydrotheory.physics.dynamics import (C0, COURANT, D, EVADER, FLOW, GAMMA_LAW, OM, S0, SCALE, SHAPE, TEAM, V, VARPI,
                                          rk4_pair_substep, rk4_substep, rotate, substeps_for, turn_rate)
from hydrotheory.physics.flows import ARENA, BOUNDARIES, FREE, PLANE, boundary_of
from hydrotheory.physics.geometry import bearing_angle, wrap_angle
from hydrotheory.physics.sensing import N_FEATURES, sense

__all__ = ["TRAJECTORY_COLUMNS", "StepConstants", "step_constants", "Seats", "seats_of", "sensing_swimmers", "REFINE", "impose_all", "advance",
           "begin_decision", "count_captures", "record_last", "choose_all", "sense_all",
           "nearest_opponents", "min_distance", "opponent_substeps", "row_width", "record_row",
           "LABEL_COLUMNS", "LABEL_WIDTH", "label_row", "label_row_of_headings", "label_rows_of"]

#: Columns of a trajectory row of the pair (:func:`record_row`; teams: :func:`hydrotheory.sim.game.trajectory_columns`).
TRAJECTORY_COLUMNS = ("t", "x_p", "y_p", "theta_p", "x_e", "y_e", "theta_e", "R", "Phi_e", "Phi_p",
                      "action_p", "action_e")

#: Columns of a label row: what the strategy recognisers (:mod:`hydrotheory.sim.recognisers`)
#: read of the pair's decision, without inverse trigonometry (:func:`label_row`).
LABEL_COLUMNS = ("t", "x_e", "y_e", "theta_e", "cos_theta_e", "sin_theta_e", "R", "cos_Phi_e", "cos_Phi_p",
                 "cos_Sigma", "action_e")
LABEL_WIDTH = len(LABEL_COLUMNS)

#: Substeps per simulator substep while a controller imposes a heading.  The imposed heading turns
#: at up to ~2(v_p + v_e)/R, faster than any discrete action; with 3x the substeps the D = 0 runs
#: match the reduced ODE (same refinement) to < 1e-6 at every decision.
REFINE = 3

#: Constants of the step kernel (all floats, so that one compiled signature serves every game);
#: ``boundary`` is the (kind, size) pair of :func:`hydrotheory.physics.flows.boundary_of`: the
#: circular arena carries its radius.
StepConstants = namedtuple("StepConstants", "Rc tau D_r substeps adaptive boundary")

#: Policies of all swimmers as arrays for compiled code: ``kinds`` (N,), ``schedule`` (N, L) with
#: ``n_schedule`` (N,) used entries (:meth:`~hydrotheory.agents.policies.Policy.schedule`), softmax
#: weights ``xi`` (N, 3, n) with n the width of the game's feature set (13, or 31 for
#: ``extended``), and for controllers ``laws`` (N,) and ``Gammas`` (N, G) with
#: ``n_Gammas`` (N,) used entries.
Seats = namedtuple("Seats", "kinds schedule n_schedule xi laws Gammas n_Gammas")


def step_constants(params) -> StepConstants:
    g = params.game
    boundary = boundary_of(ARENA, params.arena.radius) if params.arena.enabled else boundary_of(BOUNDARIES[g.wall])
    return StepConstants(float(params.Rc), float(params.tau), float(g.D_r), float(g.substeps),
                         1.0 if g.adaptive else 0.0, boundary)


def seats_of(policies, n_features: int = N_FEATURES) -> Seats:
    """Pack a list of :class:`hydrotheory.agents.policies.Policy`, one per swimmer, for features
    ``n_features`` wide (a softmax policy's xi must be that wide; the other kinds read no xi)."""
    n = len(policies)
    schedules = [p.schedule() for p in policies]
    width = max([1] + [s.shape[0] for s in schedules])
    gwidth = max([1] + [p.Gammas.shape[1] for p in policies if p.kind == CONTROLLER])
    schedule = np.zeros((n, width), dtype=np.int64)
    xi = np.zeros((n, N_ACTIONS, n_features))
    Gammas = np.zeros((n, gwidth))
    laws = np.full(n, NO_LAW, dtype=np.int64)
    n_schedule, n_Gammas = np.zeros(n, dtype=np.int64), np.ones(n, dtype=np.int64)
    for i, (p, s) in enumerate(zip(policies, schedules)):
        schedule[i, :s.shape[0]] = s
        n_schedule[i] = s.shape[0]
        if p.kind == CONTROLLER:
            laws[i] = p.law
            Gammas[i, :p.Gammas.shape[1]] = p.Gammas[0]
            n_Gammas[i] = p.Gammas.shape[1]
        elif needs_features(p.kind):
            xi[i] = p.xi
    kinds = np.array([p.kind for p in policies], dtype=np.int64)
    return Seats(kinds, schedule, n_schedule, xi, laws, Gammas, n_Gammas)


def sensing_swimmers(policies) -> np.ndarray:
    """Which swimmers need features (those whose policy reads them)."""
    return np.array([needs_features(p.kind) for p in policies], dtype=np.bool_)


@leaf_jit
def min_distance(st, alive, table, opponents_only, live_only=True):
    """Smallest separation of live swimmers (of pursuer-evader pairs only, if ``opponents_only``;
    of all swimmers, captured ones included, unless ``live_only``)."""
    best = math.inf
    n = st.shape[0]
    for i in range(n):
        for j in range(i + 1, n):
            if live_only and (alive[i] == 0 or alive[j] == 0):
                continue
            if opponents_only and table[i, TEAM] == table[j, TEAM]:
                continue
            best = min(best, math.hypot(st[j, 0] - st[i, 0], st[j, 1] - st[i, 1]))
    return best


@leaf_jit
def nearest_opponents(st, alive, table, out):
    """out[i]: index of the nearest live swimmer of the other team (-1 if none)."""
    n = st.shape[0]
    for i in range(n):
        best, arg = math.inf, -1
        for j in range(n):
            if j == i or alive[j] == 0 or table[j, TEAM] == table[i, TEAM]:
                continue
            d2 = (st[j, 0] - st[i, 0]) ** 2 + (st[j, 1] - st[i, 1]) ** 2
            if d2 < best:
                best, arg = d2, j
        out[i] = arg


@leaf_jit
def _capture(st, alive, table, rc2):
    """Mark live evaders within Rc of a live pursuer as captured; returns (newly captured, evaders left)."""
    n = st.shape[0]
    caught, left = 0, 0
    for j in range(n):
        if table[j, TEAM] != EVADER or alive[j] == 0:
            continue
        for i in range(n):
            if table[i, TEAM] == EVADER or alive[i] == 0:
                continue
            dx, dy = st[j, 0] - st[i, 0], st[j, 1] - st[i, 1]
            if dx * dx + dy * dy <= rc2:
                alive[j] = 0
                caught += 1
                break
        left += alive[j]
    return caught, left


@jit
def _impose(st, alive, laws, Gamma, target):
    """Set each controlled swimmer's heading to its law, continuous with its previous value."""
    for i in range(st.shape[0]):
        law = laws[i]
        if law == NO_LAW or alive[i] == 0 or target[i] < 0:
            continue
        j = target[i]
        tp = imposed_heading(st[i, 0], st[i, 1], st[j, 0], st[j, 1], st[j, 2], law, Gamma[i])
        st[i, 2] = st[i, 2] + wrap_angle(tp - st[i, 2])


@leaf_jit
def _keep_apart(st, alive, table, d_min):
    """Hard core between teammates: two live swimmers of one team closer than ``d_min`` (= Rc) are
    moved apart symmetrically along their line of centres to ``d_min``, headings kept.  Opponents
    never need it: an evader is captured at Rc."""
    n = st.shape[0]
    for i in range(n):
        for j in range(i + 1, n):
            if alive[i] == 0 or alive[j] == 0 or table[i, TEAM] != table[j, TEAM]:
                continue
            dx, dy = st[j, 0] - st[i, 0], st[j, 1] - st[i, 1]
            r = math.hypot(dx, dy)
            if r >= d_min:
                continue
            if r == 0.0:                     # coincident centres: part them along x
                dx, dy, r = 1.0, 0.0, 1.0
            push = 0.5 * (d_min - r) / r
            st[i, 0] -= push * dx
            st[i, 1] -= push * dy
            st[j, 0] += push * dx
            st[j, 1] += push * dy


@jit
def _keep_above_wall(st, y_min):
    """Hard wall: a swimmer's centre stays y_min = Rc/2 above the wall y = 0; it slides along it."""
    for i in range(st.shape[0]):
        if st[i, 1] < y_min:
            st[i, 1] = y_min


@jit
def _keep_inside_arena(st, r_max):
    """Hard wall of the arena: a swimmer's centre stays within r_max = R_a - Rc/2 of the centre, i.e.
    at least Rc/2 inside the no-slip circle; one that would leave is put back radially onto the
    circle of radius r_max (its heading kept), so it slides along the rim."""
    for i in range(st.shape[0]):
        r = math.hypot(st[i, 0], st[i, 1])
        if r > r_max:
            st[i, 0] *= r_max / r
            st[i, 1] *= r_max / r


@jit
def _image_substeps(st, alive, table, boundary, tau, Rc):
    """Substeps that keep a swimmer near a wall (``boundary``: PLANE, or the arena's code -R_a) from
    outrunning its own image.

    A swimmer at distance h from the wall and its image are s = 2h apart (s >= Rc: the hard wall),
    and the image's flow turns and moves it on the time scales of a pair at that separation
    (s^2/|D| and s/(v + |D|/s)), while an RK stage that crossed the wall would meet the image's
    singularity.  The pair rule of :func:`hydrotheory.physics.dynamics.substeps_for` is applied with
    the smallest image separation reachable within tau, bounded below by Rc, and the summed flow
    scales (the |D| of a dipole) of the live swimmers (any of whose images may lie that close)."""
    d = 0.0
    for i in range(st.shape[0]):
        if alive[i] != 0:
            d += table[i, SCALE]
    need = 1
    for i in range(st.shape[0]):
        if alive[i] == 0:
            continue
        v = table[i, V]
        gap = st[i, 1] if boundary[0] == PLANE else boundary[1] - math.hypot(st[i, 0], st[i, 1])
        s = max(2.0 * gap, Rc)
        s = max(s - 2.0 * tau * (v + d / s), Rc)
        h = COURANT * s / (v + d / s + 1e-300)
        if d > 0.0:
            h = min(h, COURANT * s * s / d)
        need = max(need, min(int(math.ceil(tau / h)), 100_000))
    return need


@leaf_jit
def impose_all(st, alive, seats, k, target):
    """At a decision's start, controlled swimmers take the heading of their law with that decision's Gamma."""
    for i in range(st.shape[0]):
        if seats.laws[i] != NO_LAW and alive[i] != 0 and target[i] >= 0:
            j = target[i]
            Gamma = seats.Gammas[i, min(k, seats.n_Gammas[i] - 1)]
            tp = imposed_heading(st[i, 0], st[i, 1], st[j, 0], st[j, 1], st[j, 2], seats.laws[i], Gamma)
            st[i, 2] = st[i, 2] + wrap_angle(tp - st[i, 2])


@hot_jit
def advance(st, alive, actions, table, consts, seats, k, target, work, rng, traj):
    """Record decision k's row if ``traj`` records, then evolve all swimmers over one decision
    time; returns the number of evaders captured.

    ``actions`` (N,) from :func:`choose_all`; ``k`` the decision (it selects each controller's
    Gamma); ``target`` (N,) the nearest opponents (:func:`nearest_opponents`), chased by the
    controllers; ``work`` scratch of :func:`hydrotheory.physics.dynamics.new_work`.
    ``rng`` (a numpy Generator) is used only if D_r > 0.  The row is recorded here, not at the
    decision's start, because the cosines and sines of the headings computed here for the
    substeps are those a label row needs (four trigonometric calls were 90% of its cost).
    """
    n = st.shape[0]
    Om, Gamma = work[OM], work[GAMMA_LAW]
    controlled = False
    for i in range(n):
        Om[i] = turn_rate(actions[i], table[i, VARPI])
        Gamma[i] = seats.Gammas[i, min(k, seats.n_Gammas[i] - 1)]
        controlled = controlled or seats.laws[i] != NO_LAW
    pair = n == 2 and not controlled and consts.boundary[0] == FREE and _free_pair(alive, table)
    for i in range(n):
        work[C0, i] = math.cos(st[i, 2])
        work[S0, i] = math.sin(st[i, 2])
    if traj.shape[0] > 0:
        _record_decision(traj, k, st, alive, table, consts.tau, actions, target, work)
    m = _substeps(st, alive, table, consts, work[C0], work[S0])
    if consts.boundary[0] != FREE and consts.adaptive != 0.0:    # a wall or the arena: mind the images
        m = max(m, _image_substeps(st, alive, table, consts.boundary, consts.tau, consts.Rc))
    if controlled:
        m *= REFINE
    h = consts.tau / m
    noise = math.sqrt(2.0 * consts.D_r * h) if consts.D_r > 0.0 else 0.0
    rc2 = consts.Rc * consts.Rc
    if pair:
        heads = (work[C0, 0], work[S0, 0], work[C0, 1], work[S0, 1])
        return _advance_pair(st, alive, table, Om, m, h, noise, rc2, rng, heads)
    caught = 0
    for _ in range(m):
        rk4_substep(st, alive, table, Om, seats.laws, Gamma, target, consts.boundary, h, work, controlled)
        if n > 2:                                # a team of two or more: no overlap within it
            _keep_apart(st, alive, table, consts.Rc)
        if consts.boundary[0] == PLANE:
            _keep_above_wall(st, 0.5 * consts.Rc)
        elif consts.boundary[0] == ARENA:
            _keep_inside_arena(st, consts.boundary[1] - 0.5 * consts.Rc)
        if noise > 0.0:
            for i in range(n):
                if alive[i] == 0 or seats.laws[i] != NO_LAW:
                    continue
                kick = noise * rng.standard_normal()
                st[i, 2] += kick
                work[C0, i], work[S0, i] = rotate(work[C0, i], work[S0, i], kick)
        if controlled:
            _impose(st, alive, seats.laws, Gamma, target)
        got, left = _capture(st, alive, table, rc2)
        caught += got
        if left == 0:
            break
    return caught


@leaf_jit
def _substeps(st, alive, table, consts, c, s):
    """Substeps of the decision: the configured minimum, or with ``adaptive`` the largest need of
    any pair of live swimmers, each pair judged on its own speeds and dipoles (a distant swimmer
    does not refine a close pair's neighbours, nor does the size of the crowd):

    * opponents, which meet at capture, by their separation: the pair rule of
      :func:`hydrotheory.physics.dynamics.substeps_for` (for the paper's pair exactly the rule,
      hence the bits, of the two-swimmer game);
    * teammates, which the hard core holds Rc apart, by their relative approach
      (:func:`_teammate_substeps`).

    ``c``, ``s``: the headings' cosines and sines (read for teammates only)."""
    n_min = int(consts.substeps)
    if consts.adaptive == 0.0:
        return n_min
    m = n_min
    n = st.shape[0]
    for i in range(n):
        if alive[i] == 0:
            continue
        for j in range(i + 1, n):
            if alive[j] == 0:
                continue
            if table[i, TEAM] != table[j, TEAM]:
                need = opponent_substeps(st, i, j, table, consts)
            else:
                dx, dy = st[j, 0] - st[i, 0], st[j, 1] - st[i, 1]
                r = math.hypot(dx, dy)
                closing = -((table[j, V] * c[j] - table[i, V] * c[i]) * dx
                            + (table[j, V] * s[j] - table[i, V] * s[i]) * dy) / r
                need = _teammate_substeps(r, max(closing, 0.0), table[i, V] + table[j, V],
                                          table[i, SCALE] + table[j, SCALE], consts.tau, consts.Rc)
            m = max(m, need)
    return m


@leaf_jit
def opponent_substeps(st, i, j, table, consts):
    """Substeps that opponents i and j need (adaptive): the pair rule of
    :func:`hydrotheory.physics.dynamics.substeps_for` at their separation, with their own speeds
    and dipoles."""
    r = math.hypot(st[j, 0] - st[i, 0], st[j, 1] - st[i, 1])
    return substeps_for(r, table[i, V] + table[j, V], table[i, SCALE] + table[j, SCALE], consts.tau, consts.Rc,
                        consts.substeps, True)


@leaf_jit
def _teammate_substeps(r, closing, vs, ds, tau, Rc):
    """Substeps for two teammates at separation r closing at ``closing`` by swimming: the time
    scales of :func:`hydrotheory.physics.dynamics.substeps_for` (crossing time and dipole time
    r^2/|D|) at the separation they can reach within tau, their swimming approach plus the bound
    ds/r of their flows, never below the hard core's Rc.  Teammates swimming apart or side by side
    are judged at their present separation."""
    reach = max(r - tau * (closing + ds / r), Rc)
    h = COURANT * reach / (vs + ds / reach + 1e-300)
    if ds > 0.0:
        h = min(h, COURANT * reach * reach / ds)
    return min(int(math.ceil(tau / h)), 100_000)


@leaf_jit
def _free_pair(alive, table):
    """Two live opponents of shape B = 0: the paper's pair, which :func:`_advance_pair` integrates."""
    return (alive[0] != 0 and alive[1] != 0 and table[0, TEAM] != table[1, TEAM]
            and table[0, SHAPE] == 0.0 and table[1, SHAPE] == 0.0)


@leaf_jit
def _advance_pair(st, alive, table, Om, m, h, noise, rc2, rng, heads):
    """The substeps of :func:`advance` for the paper's pair in free space, with the state in
    registers (:func:`hydrotheory.physics.dynamics.rk4_pair_substep`): the same operations, noise
    draws and capture test in the same order as the general loop, hence the same bits.
    ``heads``: (cos theta_0, sin theta_0, cos theta_1, sin theta_1) of the state ``st``."""
    e = 1 if table[1, TEAM] == EVADER else 0
    sw = (table[0, V], table[0, D], int(table[0, FLOW]), table[1, V], table[1, D], int(table[1, FLOW]))
    q = (st[0, 0], st[0, 1], st[0, 2], heads[0], heads[1], st[1, 0], st[1, 1], st[1, 2], heads[2], heads[3])
    caught = 0
    for _ in range(m):
        q = rk4_pair_substep(q, sw, Om[0], Om[1], h)
        if noise > 0.0:
            x0, y0, t0, c0, s0, x1, y1, t1, c1, s1 = q
            kick = noise * rng.standard_normal()
            c0, s0 = rotate(c0, s0, kick)
            t0 += kick
            kick = noise * rng.standard_normal()
            c1, s1 = rotate(c1, s1, kick)
            t1 += kick
            q = (x0, y0, t0, c0, s0, x1, y1, t1, c1, s1)
        dx, dy = q[5] - q[0], q[6] - q[1]     # a - b = -(b - a) exactly: the squares of _capture
        if dx * dx + dy * dy <= rc2:
            alive[e] = 0
            caught = 1
            break
    st[0, 0], st[0, 1], st[0, 2] = q[0], q[1], q[2]
    st[1, 0], st[1, 1], st[1, 2] = q[5], q[6], q[7]
    return caught


@leaf_jit
def choose_all(st, alive, table, seats, k, F, target, pstate, probs, consts, actions, rng):
    """Every live swimmer's action at decision k, in swimmer order (:func:`choose_action`)."""
    for i in range(st.shape[0]):
        if alive[i] == 0:
            actions[i] = -1
            continue
        j = target[i]
        # only pure pursuit reads the true bearing: the other kinds skip its atan2
        bear = (bearing_angle(st[i, 0], st[i, 1], st[i, 2], st[j, 0], st[j, 1])
                if j >= 0 and seats.kinds[i] == PURE_PURSUIT else 0.0)
        ni = seats.n_schedule[i]
        actions[i] = choose_action(seats.kinds[i], seats.schedule[i, :ni], seats.xi[i], k, F[i], bear,
                                   0.5 * table[i, VARPI] * consts.tau, pstate[i], probs[i], rng)


@leaf_jit
def sense_all(F, st, alive, table, needs, mu, first, boundary):
    """Features of every live swimmer that needs them (Table I, with memory mu)."""
    for i in range(st.shape[0]):
        if needs[i] and alive[i] != 0:
            sense(F[i], st, alive, table, i, mu, first, boundary)


@hot_jit
def begin_decision(st, alive, table, consts, seats, needs, mu, k, F, target, pstate, probs, actions, rng):
    """Decision k up to the integration: headings of controllers imposed, features sensed,
    actions chosen (in swimmer order); :func:`advance` records the row and integrates."""
    impose_all(st, alive, seats, k, target)
    sense_all(F, st, alive, table, needs, mu, k == 0, consts.boundary)
    choose_all(st, alive, table, seats, k, F, target, pstate, probs, consts, actions, rng)


@leaf_jit
def count_captures(table, alive, capture_k, k):
    """Give each newly captured evader its capture time k + 1 (in decisions); returns evaders left."""
    left = 0
    for j in range(table.shape[0]):
        if table[j, TEAM] == EVADER:
            if alive[j] == 0 and capture_k[j] < 0:
                capture_k[j] = k + 1
            left += alive[j]
    return left


@leaf_jit
def _record_decision(traj, k, st, alive, table, tau, actions, target, work):
    """Row k at the decision's start: a label row from the headings' cosines and sines in
    ``work`` (:func:`label_row_of_headings`), else :func:`record_row`."""
    if traj.shape[1] == LABEL_WIDTH:
        label_row_of_headings(traj[k], k * tau, st[0, 0], st[0, 1], work[C0, 0], work[S0, 0], st[1, 0], st[1, 1],
                              st[1, 2], work[C0, 1], work[S0, 1], actions[1])
    else:
        record_row(traj, k, st, alive, table, tau, actions, target)


@jit
def record_last(traj, k, st, alive, table, tau, actions, target):
    """The row after the last decision (actions -1), if ``traj`` records."""
    if traj.shape[0] > 0:
        actions[:] = -1
        record_row(traj, k, st, alive, table, tau, actions, target)


def row_width(n: int) -> int:
    """Columns of a trajectory row: t, (x, y, theta) per swimmer, R, each bearing, each action."""
    return 2 + 5 * n


@jit
def record_row(traj, k, st, alive, table, tau, actions, target):
    """Row k: t, the state, R, the bearings of the targets and the actions; or, if ``traj`` is
    :data:`LABEL_WIDTH` wide (never a trajectory's width 2 + 5N), the pair's label row.

    R is the smallest distance of a pursuer to a live evader (to any evader once all are
    captured); ``target`` the opponents chosen at the decision's start, so that for the pair the
    bearings are (Phi_e, Phi_p) and the last row still shows the captured evader; actions are
    -1 after the last decision.
    """
    if traj.shape[1] == LABEL_WIDTH:
        label_row(traj[k], k * tau, st[0, 0], st[0, 1], st[0, 2], st[1, 0], st[1, 1], st[1, 2], actions[1])
        return
    n = st.shape[0]
    traj[k, 0] = k * tau
    for i in range(n):
        traj[k, 1 + 3 * i] = st[i, 0]
        traj[k, 2 + 3 * i] = st[i, 1]
        traj[k, 3 + 3 * i] = st[i, 2]
    R = min_distance(st, alive, table, True)
    traj[k, 1 + 3 * n] = R if R < math.inf else min_distance(st, alive, table, True, False)
    for i in range(n):
        j = target[i]
        traj[k, 2 + 3 * n + i] = bearing_angle(st[i, 0], st[i, 1], st[i, 2], st[j, 0], st[j, 1]) if j >= 0 else 0.0
        traj[k, 2 + 4 * n + i] = actions[i]


@leaf_jit
def label_row(out, t, x_p, y_p, theta_p, x_e, y_e, theta_e, action_e):
    r"""The label row of the pair (:data:`LABEL_COLUMNS`) at time t.

    With the separation d = x_e - x_p, R = |d| and the headings e_i = (cos theta_i, sin theta_i),
    the bearings of Fig. 1d (:func:`~hydrotheory.physics.geometry.bearing_angle`) have
    cos Phi_e = d.e_p / R and cos Phi_p = -d.e_e / R, and their sum Sigma = Phi_e + Phi_p of
    Eq. (C1) has

        cos Sigma = -[(d_x^2 - d_y^2) cos(theta_p + theta_e) + 2 d_x d_y sin(theta_p + theta_e)] / R^2,

    (Sigma = 2 atan2(d_y, d_x) + pi - theta_p - theta_e; ``tests/test_online_labels.py`` derives
    it in sympy and checks it against the angles).  So the bands |Sigma| < tol and |Sigma - pi| < tol are cos Sigma > cos tol
    and cos Sigma < -cos tol, the defense's flows read cos Phi directly, and the recognisers need
    no arctangent: a row costs four cosines and sines of the headings and one square root.
    """
    label_row_of_headings(out, t, x_p, y_p, math.cos(theta_p), math.sin(theta_p), x_e, y_e, theta_e,
                          math.cos(theta_e), math.sin(theta_e), action_e)


@leaf_jit
def label_row_of_headings(out, t, x_p, y_p, cp, sp, x_e, y_e, theta_e, ce, se, action_e):
    """:func:`label_row` with the cosines and sines of the headings given (a loop that has them
    already: the same bits)."""
    dx, dy = x_e - x_p, y_e - y_p
    r2 = max(dx * dx + dy * dy, 1e-300)        # the hard core keeps R > 0; no 0 / 0 even so
    r = math.sqrt(r2)
    out[0], out[1], out[2], out[3], out[4], out[5], out[6] = t, x_e, y_e, theta_e, ce, se, r
    out[7] = (dx * cp + dy * sp) / r
    out[8] = -(dx * ce + dy * se) / r
    out[9] = -((dx * dx - dy * dy) * (cp * ce - sp * se) + 2.0 * dx * dy * (cp * se + sp * ce)) / r2
    out[10] = action_e


@jit
def label_rows_of(traj, n):
    """The label rows of the first ``n`` rows of a pair's trajectory (:data:`TRAJECTORY_COLUMNS`):
    the rows its game would have recorded for its labels alone, bit for bit."""
    out = np.empty((n, LABEL_WIDTH))
    for k in range(n):
        row = traj[k]
        label_row(out[k], row[0], row[1], row[2], row[3], row[4], row[5], row[6], row[11])
    return out
