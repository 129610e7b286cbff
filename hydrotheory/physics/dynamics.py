r"""Equations of motion (1)-(2) for any number of swimmers, and their RK4 substep.

Each swimmer i swims with speed v_i along n_i = (cos theta_i, sin theta_i), is carried by the
sum of the flows of all other swimmers (Stokes flow is linear) and rotated by half their total
vorticity:

.. math::

    \dot{\mathbf x}_i = v_i \mathbf n_i + \sum_{j \ne i} \mathbf u^{(j)}(\mathbf x_i)  \qquad (1)

    \dot\theta_i = \Omega_i + \tfrac12 \sum_{j \ne i} \omega^{(j)}(\mathbf x_i)
                   + B_i\, \mathbf n_i^\perp \cdot \mathsf E\, \mathbf n_i                \qquad (2')

The last term is Jeffery's rotation of an elongated swimmer by the strain rate
:math:`\mathsf E = (\nabla\mathbf u + \nabla\mathbf u^T)/2` of the others' total flow, with shape
factor :math:`B_i \in [-1, 1]` (the paper's conclusions: "adding to Eq. (2) rotation by the
strain-rate tensor"); :math:`B = 1` turns the swimmer toward the extensional axis
(:mod:`hydrotheory.symbolic.jeffery`), :math:`B = 0` is the paper's swimmer and skips the term.

The paper's game is N = 2 (swimmer 0 the pursuer, 1 the evader), where each sum has the one
term of the opponent.  The flow of swimmer j is its flow model
(:mod:`hydrotheory.physics.flows`) plus the images its boundary makes.

State: an (N, 3) array of rows (x, y, theta); for N = 2 its flat view is the paper's
``(x_p, y_p, theta_p, x_e, y_e, theta_e)``.  Swimmer parameters: an (N, 7) table with columns
``V``, ``VARPI``, ``D``, ``TEAM`` (``PURSUER`` or ``EVADER``), ``FLOW`` (the flow model's
kind), ``SHAPE`` (Jeffery's B) and ``SCALE`` (the flow's strength for the adaptive substeps,
:func:`hydrotheory.physics.flows.flow_scale`), built by :func:`swimmer_table`.  A swimmer whose ``alive`` flag is 0 (a captured evader)
neither moves nor stirs the fluid.

During a decision time the controls Omega are constant; the interval is split into substeps of
classical fourth-order Runge-Kutta (global error O(h^4)), with the headings' cosines and sines
carried through the stages by exact angle addition (:func:`rotate`) so that substeps need no
library trigonometry.  With ``adaptive`` on, the number of substeps grows near contact
(:func:`substeps_for`).  A swimmer under a full-information controller has its heading imposed
at every stage by a heading law (:mod:`hydrotheory.physics.constraints`) instead.
"""
import math

import numpy as np

from hydrotheory.physics.constraints import NO_LAW, imposed_heading
from hydrotheory.core.jit import jit, leaf_jit
from hydrotheory.physics.flows import FLOW_MODELS, FREE, flow, flow_gradient_n, flow_scale, image_flow, image_gradient

__all__ = ["V", "VARPI", "D", "TEAM", "FLOW", "SHAPE", "SCALE", "PURSUER", "EVADER", "swimmer_table", "turn_rate", "rates",
           "rotate", "rotate_series", "rk4_substep", "pair_rates", "rk4_pair_substep", "rk4_pair_series", "substeps_for", "new_work", "COURANT", "C0", "S0", "OM", "GAMMA_LAW"]

V, VARPI, D, TEAM, FLOW, SHAPE, SCALE = range(7)
N_COLUMNS = 7
PURSUER, EVADER = 0.0, 1.0
#: Fraction of the local time scale covered by one adaptive substep.
COURANT = 0.04
#: Columns of the per-swimmer scratch of :func:`rk4_substep`: four stages of (vx, vy, theta rate),
#: stage x, y, cos, sin, theta, and the substep's starting cos and sin.
#: OM and GAMMA_LAW hold each swimmer's control and controller Gamma for the decision.
_K1, _K2, _K3, _K4, _XS, _YS, _CS, _SS, _TS, C0, S0, OM, GAMMA_LAW = 0, 3, 6, 9, 12, 13, 14, 15, 16, 17, 18, 19, 20
WORK_COLUMNS = 21


def swimmer_table(params, n_pursuers: int = 1, n_evaders: int = 1) -> np.ndarray:
    """The (N, 7) parameter table: pursuers first (all with ``params.pursuer``), then evaders."""
    rows = [(a.v, a.varpi, a.D, team, FLOW_MODELS[a.flow], a.B, flow_scale(FLOW_MODELS[a.flow], a.D, params.Rc))
            for a, team, n in ((params.pursuer, PURSUER, n_pursuers), (params.evader, EVADER, n_evaders))
            for _ in range(n)]
    return np.array(rows, dtype=np.float64).reshape(-1, N_COLUMNS)


def new_work(n: int) -> np.ndarray:
    """Scratch for :func:`rk4_substep` of n swimmers: one contiguous row per quantity."""
    return np.zeros((WORK_COLUMNS, n))


@leaf_jit
def turn_rate(action, varpi):
    """Angular velocity of action 0 (straight), 1 (+, counterclockwise), 2 (-); none (-1): 0."""
    if action == 1:
        return varpi
    if action == 2:
        return -varpi
    return 0.0


@leaf_jit
def rates(x, y, c, s, alive, table, Om, boundary, out, col):
    """Right-hand side of Eqs. (1)-(2) for every swimmer, into rows ``out[col:col+3]`` (columns: swimmers).

    ``x, y``: positions; ``c, s``: cosines and sines of the headings; ``Om``: controls.  A swimmer
    of shape B != 0 also turns by B (n_perp . E n), E the strain rate of the total flow (Jeffery).
    """
    n = x.shape[0]
    for i in range(n):
        if alive[i] == 0:
            out[col, i] = 0.0
            out[col + 1, i] = 0.0
            out[col + 2, i] = 0.0
            continue
        B = table[i, SHAPE]
        ux, uy, w = 0.0, 0.0, 0.0
        gxx, gxy, gyx, gyy = 0.0, 0.0, 0.0, 0.0
        for j in range(n):
            if j != i and alive[j] != 0:
                kind, dx, dy = int(table[j, FLOW]), x[i] - x[j], y[i] - y[j]
                fx, fy, fw = flow(kind, dx, dy, c[j], s[j], table[j, D])
                ux += fx
                uy += fy
                w += fw
                if B != 0.0:
                    a, b, e, d = flow_gradient_n(kind, dx, dy, c[j], s[j], table[j, D])
                    gxx += a
                    gxy += b
                    gyx += e
                    gyy += d
        out[col, i] = table[i, V] * c[i] + ux
        out[col + 1, i] = table[i, V] * s[i] + uy
        out[col + 2, i] = Om[i] + 0.5 * w
        if B != 0.0:
            out[col + 2, i] += B * strain_along(gxx, gxy, gyx, gyy, c[i], s[i])
    # The images stay out of the free-space loop (a called kernel, not inlined: no call inside the
    # paper's pair loop, which would cost more than the dipole formula).
    if boundary[0] != FREE:
        _add_images(x, y, c, s, alive, table, boundary, out, col)


@leaf_jit
def strain_along(gxx, gxy, gyx, gyy, c, s):
    """n_perp . E n for the velocity gradient g and heading (c, s), E = (g + g^T) / 2."""
    exy = 0.5 * (gxy + gyx)
    return (gyy - gxx) * c * s + exy * (c * c - s * s)


@jit
def _add_images(x, y, c, s, alive, table, boundary, out, col):
    """Add the flow of every swimmer's images (its own included) to every live swimmer's rates,
    with the Jeffery turn of their strain for a swimmer of shape B != 0."""
    n = x.shape[0]
    for i in range(n):
        if alive[i] == 0:
            continue
        B = table[i, SHAPE]
        for j in range(n):
            if alive[j] == 0:
                continue
            kind = int(table[j, FLOW])
            fx, fy, fw = image_flow(boundary, x[i], y[i], x[j], y[j], c[j], s[j], kind, table[j, D])
            out[col, i] += fx
            out[col + 1, i] += fy
            out[col + 2, i] += 0.5 * fw
            if B != 0.0:
                a, b, e, d = image_gradient(boundary, x[i], y[i], x[j], y[j], c[j], s[j], kind, table[j, D])
                out[col + 2, i] += B * strain_along(a, b, e, d, c[i], s[i])


# Taylor coefficients (-1)^k / (2k)! and (-1)^k / (2k+1)! for rotate.
_C1, _C2, _C3, _C4, _C5, _C6 = (-1 / 2, 1 / 24, -1 / 720, 1 / 40320, -1 / 3628800, 1 / 479001600)
_S1, _S2, _S3, _S4, _S5, _S6 = (-1 / 6, 1 / 120, -1 / 5040, 1 / 362880, -1 / 39916800, 1 / 6227020800)


@leaf_jit
def rotate(c, s, d):
    """(cos, sin) of theta + d from c = cos(theta), s = sin(theta).

    For |d| <= 0.5 the Taylor series to order 13 (truncation < 3e-17) replaces
    the library calls: substeps then need no trigonometry at all.
    """
    if abs(d) > 0.5:
        cd, sd = math.cos(d), math.sin(d)
        return c * cd - s * sd, s * cd + c * sd
    return rotate_series(c, s, d)


@leaf_jit
def rotate_series(c, s, d):
    """:func:`rotate` by its Taylor series alone, exact to < 3e-17 for |d| <= 0.5: no branch and no
    library call, so that a loop over many games of it vectorises (:mod:`hydrotheory.sim.lockstep`)."""
    q = d * d
    cd = 1.0 + q * (_C1 + q * (_C2 + q * (_C3 + q * (_C4 + q * (_C5 + q * _C6)))))
    sd = d * (1.0 + q * (_S1 + q * (_S2 + q * (_S3 + q * (_S4 + q * (_S5 + q * _S6))))))
    return c * cd - s * sd, s * cd + c * sd


@leaf_jit
def _stage(st, work, law, Gamma, target, frac, k, h, controlled):
    """Stage state x0 + frac h k into the stage columns; imposed headings from their law."""
    n = st.shape[0]
    for i in range(n):
        d = frac * h
        work[_XS, i] = st[i, 0] + d * work[k, i]
        work[_YS, i] = st[i, 1] + d * work[k + 1, i]
        work[_TS, i] = st[i, 2] + d * work[k + 2, i]
        work[_CS, i], work[_SS, i] = rotate(work[C0, i], work[S0, i], d * work[k + 2, i])
    if controlled:
        _impose_stage(work, law, Gamma, target)


@leaf_jit
def _impose_stage(work, law, Gamma, target):
    """Headings of the swimmers under a heading law, from the stage state of their targets."""
    for i in range(work.shape[1]):
        if law[i] != NO_LAW:
            j = target[i]
            tp = imposed_heading(work[_XS, i], work[_YS, i], work[_XS, j], work[_YS, j], work[_TS, j], law[i],
                                 Gamma[i])
            work[_CS, i], work[_SS, i] = math.cos(tp), math.sin(tp)


@leaf_jit
def rk4_substep(st, alive, table, Om, law, Gamma, target, boundary, h, work, controlled):
    """One classical RK4 step of size h for all swimmers, in place on ``st`` (N, 3).

    ``work[C0], work[S0]`` hold the headings' cosines and sines at the start and are
    advanced to the end of the step.  Swimmers with a heading law have their heading imposed at
    every stage (their theta rate is not used).
    """
    n = st.shape[0]
    for i in range(n):
        work[_XS, i] = st[i, 0]
        work[_YS, i] = st[i, 1]
        work[_TS, i] = st[i, 2]
        work[_CS, i] = work[C0, i]
        work[_SS, i] = work[S0, i]
    if controlled:
        _impose_stage(work, law, Gamma, target)
    xs, ys, cs, ss = work[_XS], work[_YS], work[_CS], work[_SS]
    rates(xs, ys, cs, ss, alive, table, Om, boundary, work, _K1)
    _stage(st, work, law, Gamma, target, 0.5, _K1, h, controlled)
    rates(xs, ys, cs, ss, alive, table, Om, boundary, work, _K2)
    _stage(st, work, law, Gamma, target, 0.5, _K2, h, controlled)
    rates(xs, ys, cs, ss, alive, table, Om, boundary, work, _K3)
    _stage(st, work, law, Gamma, target, 1.0, _K3, h, controlled)
    rates(xs, ys, cs, ss, alive, table, Om, boundary, work, _K4)
    h6 = h / 6.0
    for i in range(n):
        dx = h6 * (work[_K1, i] + 2.0 * work[_K2, i] + 2.0 * work[_K3, i] + work[_K4, i])
        dy = h6 * (work[_K1 + 1, i] + 2.0 * work[_K2 + 1, i] + 2.0 * work[_K3 + 1, i] + work[_K4 + 1, i])
        dt = h6 * (work[_K1 + 2, i] + 2.0 * work[_K2 + 2, i] + 2.0 * work[_K3 + 2, i] + work[_K4 + 2, i])
        st[i, 0] = st[i, 0] + dx
        st[i, 1] = st[i, 1] + dy
        if law[i] == NO_LAW:      # an imposed heading is set by the step kernel after the substep
            st[i, 2] = st[i, 2] + dt
            work[C0, i], work[S0, i] = rotate(work[C0, i], work[S0, i], dt)


@leaf_jit
def pair_rates(x0, y0, c0, s0, x1, y1, c1, s1, sw, Om0, Om1):
    """:func:`rates` of two live swimmers of shape B = 0 in free space, in registers: Eqs. (1)-(2)
    with each swimmer carried by the other's dipole flow, Eqs. (A5) and (A7).

    ``sw = (v_0, D_0, flow kind_0, v_1, D_1, flow kind_1)``.  The operations are those of
    :func:`rates` in the same order (the sums start from 0.0, as there), so the results are the
    same bits; ``tests/test_dynamics.py`` holds the two equal.
    """
    v0, D0, k0, v1, D1, k1 = sw
    ux0, uy0, w0 = flow(k1, x0 - x1, y0 - y1, c1, s1, D1)       # swimmer 1's flow at swimmer 0
    ux1, uy1, w1 = flow(k0, x1 - x0, y1 - y0, c0, s0, D0)
    return (v0 * c0 + (0.0 + ux0), v0 * s0 + (0.0 + uy0), Om0 + 0.5 * (0.0 + w0),
            v1 * c1 + (0.0 + ux1), v1 * s1 + (0.0 + uy1), Om1 + 0.5 * (0.0 + w1))


# A compiled call, not inlined IR: compiled once, LLVM still inlines it into the substep loop, and
# numba's typing of ``advance`` shrinks (benchmarks/throughput.py: faster, and a shorter cold start).
@jit
def rk4_pair_substep(q, sw, Om0, Om1, h):
    """:func:`rk4_substep` for the paper's pair (two free swimmers of shape 0, free space), on the
    register state ``q = (x0, y0, theta0, cos0, sin0, x1, y1, theta1, cos1, sin1)``; returns it
    advanced by h.  Same stages, same operations, same bits as :func:`rk4_substep`, without the
    scratch array or the loops over swimmers (the pair's hot loop)."""
    x0, y0, t0, c0, s0, x1, y1, t1, c1, s1 = q
    d = 0.5 * h
    k1 = pair_rates(x0, y0, c0, s0, x1, y1, c1, s1, sw, Om0, Om1)
    ca, sa = rotate(c0, s0, d * k1[2])
    cb, sb = rotate(c1, s1, d * k1[5])
    k2 = pair_rates(x0 + d * k1[0], y0 + d * k1[1], ca, sa, x1 + d * k1[3], y1 + d * k1[4], cb, sb, sw, Om0, Om1)
    ca, sa = rotate(c0, s0, d * k2[2])
    cb, sb = rotate(c1, s1, d * k2[5])
    k3 = pair_rates(x0 + d * k2[0], y0 + d * k2[1], ca, sa, x1 + d * k2[3], y1 + d * k2[4], cb, sb, sw, Om0, Om1)
    d = 1.0 * h
    ca, sa = rotate(c0, s0, d * k3[2])
    cb, sb = rotate(c1, s1, d * k3[5])
    k4 = pair_rates(x0 + d * k3[0], y0 + d * k3[1], ca, sa, x1 + d * k3[3], y1 + d * k3[4], cb, sb, sw, Om0, Om1)
    h6 = h / 6.0
    dt0 = h6 * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2])
    dt1 = h6 * (k1[5] + 2.0 * k2[5] + 2.0 * k3[5] + k4[5])
    c0, s0 = rotate(c0, s0, dt0)
    c1, s1 = rotate(c1, s1, dt1)
    return (x0 + h6 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
            y0 + h6 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]), t0 + dt0, c0, s0,
            x1 + h6 * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3]),
            y1 + h6 * (k1[4] + 2.0 * k2[4] + 2.0 * k3[4] + k4[4]), t1 + dt1, c1, s1)


@leaf_jit
def substeps_for(R, vsum, dsum, tau, Rc, n_min, adaptive):
    """Substeps for the next decision: the minimum, refined near contact if adaptive.

    ``R`` is the smallest separation, ``vsum`` the largest closing speed by swimming and
    ``dsum`` the summed |D| of the swimmers.  The separation reachable within tau is bounded
    below by R - tau (vsum + dsum/R); at that distance a substep must not exceed COURANT times
    the dipole time scale R^2/dsum nor COURANT times the crossing time R / (vsum + dsum/R).
    """
    n = int(n_min)
    if not adaptive:
        return n
    r = max(R - tau * (vsum + dsum / R), 0.5 * Rc)
    h = COURANT * r / (vsum + dsum / r + 1e-300)
    if dsum > 0.0:
        h = min(h, COURANT * r * r / dsum)
    need = int(math.ceil(tau / h))
    return max(n, min(need, 100_000))


@leaf_jit
def rk4_pair_series(q, sw, Om0, Om1, h):
    """:func:`rk4_pair_substep` with every turn by :func:`rotate_series`; returns (q advanced by h,
    ok).  ``ok``: every turn of the step was within |d| <= 0.5, where :func:`rotate` takes the
    same series, so the result is the same bits as :func:`rk4_pair_substep`'s; otherwise the
    caller redoes the step with it.  Branch-free, for the lockstep kernel's loop over games
    (:mod:`hydrotheory.sim.lockstep`); ``tests/test_lockstep.py`` holds the two equal."""
    x0, y0, t0, c0, s0, x1, y1, t1, c1, s1 = q
    d = 0.5 * h
    k1 = pair_rates(x0, y0, c0, s0, x1, y1, c1, s1, sw, Om0, Om1)
    big = max(abs(d * k1[2]), abs(d * k1[5]))
    ca, sa = rotate_series(c0, s0, d * k1[2])
    cb, sb = rotate_series(c1, s1, d * k1[5])
    k2 = pair_rates(x0 + d * k1[0], y0 + d * k1[1], ca, sa, x1 + d * k1[3], y1 + d * k1[4], cb, sb, sw, Om0, Om1)
    big = max(big, max(abs(d * k2[2]), abs(d * k2[5])))
    ca, sa = rotate_series(c0, s0, d * k2[2])
    cb, sb = rotate_series(c1, s1, d * k2[5])
    k3 = pair_rates(x0 + d * k2[0], y0 + d * k2[1], ca, sa, x1 + d * k2[3], y1 + d * k2[4], cb, sb, sw, Om0, Om1)
    d = 1.0 * h
    big = max(big, max(abs(d * k3[2]), abs(d * k3[5])))
    ca, sa = rotate_series(c0, s0, d * k3[2])
    cb, sb = rotate_series(c1, s1, d * k3[5])
    k4 = pair_rates(x0 + d * k3[0], y0 + d * k3[1], ca, sa, x1 + d * k3[3], y1 + d * k3[4], cb, sb, sw, Om0, Om1)
    h6 = h / 6.0
    dt0 = h6 * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2])
    dt1 = h6 * (k1[5] + 2.0 * k2[5] + 2.0 * k3[5] + k4[5])
    big = max(big, max(abs(dt0), abs(dt1)))
    c0, s0 = rotate_series(c0, s0, dt0)
    c1, s1 = rotate_series(c1, s1, dt1)
    return ((x0 + h6 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
             y0 + h6 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]), t0 + dt0, c0, s0,
             x1 + h6 * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3]),
             y1 + h6 * (k1[4] + 2.0 * k2[4] + 2.0 * k3[4] + k4[4]), t1 + dt1, c1, s1), big <= 0.5)
