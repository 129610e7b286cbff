r"""Full-information pursuers that set their heading directly (Appendix C).

Unlike the discrete-action policies of :mod:`hydrotheory.policies`, these
controllers impose the pursuer's heading as a kinematic constraint at every
RK4 stage, with unbounded turning rate:

* ``LAW_CONSTRAINT``: :math:`\theta_p = 2\phi_e - \Gamma - \theta_e` (Eq. C4),
  :math:`\Gamma = \pi` mirroring, :math:`\Gamma = 0` tailgating;
* ``LAW_PURSUIT``: :math:`\theta_p = \phi_e + \Gamma`, ideal pure pursuit of the
  evader (:math:`\Gamma = 0`) or of its image (:math:`\Gamma = \pi`).

The free variables are ``(x_p, y_p, x_e, y_e, theta_e)``; their rates are those
of the full simulator, :func:`hydrotheory.dynamics.rhs` (Eqs. 1-2 with the dipole
fields of Appendix A), so the pursuer is advected by the evader's flow and the
evader advected and rotated by the pursuer's.  The vorticity acting on the
pursuer is overridden by the constraint.  Substeps follow
:func:`hydrotheory.dynamics.substeps_for`; capture is checked at every substep;
rotational noise (``game.D_r``) kicks the evader's heading only.

``gammas`` is an array of Gamma per decision, the last one repeated, so a
controller can switch strategy at a chosen decision (Fig. 3).  Trajectories
use :data:`hydrotheory.game.TRAJECTORY_COLUMNS` with ``action_p = -1`` (no
discrete action).
"""
from __future__ import annotations

import math

import numpy as np

from hydrotheory._jit import jit
from hydrotheory.dynamics import D_R, RC, TAU, W_E, phys_array, rhs, substeps_for, turn_rate
from hydrotheory.game import EpisodeResult, TRAJECTORY_COLUMNS, episode_rng, random_start, record_row, sense_into
from hydrotheory.geometry import bearing_angle, wrap_angle
from hydrotheory.policies import Policy, choose_action, needs_features
from hydrotheory.sensing import N_FEATURES

__all__ = ["LAW_CONSTRAINT", "LAW_PURSUIT", "pursuer_heading", "advance_kinematic", "run_kinematic",
           "play_kinematic", "kinematic_episodes"]

LAW_CONSTRAINT, LAW_PURSUIT = 0, 1
#: Substeps per simulator substep.  The imposed heading turns at up to ~2(v_p + v_e)/R, faster
#: than any discrete action; with 3x the simulator's substeps the D = 0 runs match the reduced
#: ODE (same refinement) to < 1e-6 at every decision (worst 1e-7 over 120 random games).
REFINE = 3


@jit
def pursuer_heading(xp, yp, xe, ye, te, law, gamma):
    """The imposed theta_p (Eq. C4 or ideal pure pursuit)."""
    phi_e = math.atan2(ye - yp, xe - xp)
    if law == LAW_CONSTRAINT:
        return 2.0 * phi_e - gamma - te
    return phi_e + gamma


@jit
def _rates(xp, yp, xe, ye, te, Om_e, law, gamma, phys):
    tp = pursuer_heading(xp, yp, xe, ye, te, law, gamma)
    r = rhs(xp, yp, tp, xe, ye, te, 0.0, Om_e, phys)
    return r[0], r[1], r[3], r[4], r[5]


@jit
def _rk4(s, Om_e, law, gamma, h, phys):
    """One RK4 step of (x_p, y_p, x_e, y_e, theta_e), in place on the 6-state s."""
    y0 = (s[0], s[1], s[3], s[4], s[5])
    k1 = _rates(y0[0], y0[1], y0[2], y0[3], y0[4], Om_e, law, gamma, phys)
    y = [y0[i] + 0.5 * h * k1[i] for i in range(5)]
    k2 = _rates(y[0], y[1], y[2], y[3], y[4], Om_e, law, gamma, phys)
    y = [y0[i] + 0.5 * h * k2[i] for i in range(5)]
    k3 = _rates(y[0], y[1], y[2], y[3], y[4], Om_e, law, gamma, phys)
    y = [y0[i] + h * k3[i] for i in range(5)]
    k4 = _rates(y[0], y[1], y[2], y[3], y[4], Om_e, law, gamma, phys)
    for i, j in enumerate((0, 1, 3, 4, 5)):
        s[j] = y0[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@jit
def _impose(s, law, gamma):
    """Set s[2] to the constrained heading, continuous with its previous value."""
    tp = pursuer_heading(s[0], s[1], s[3], s[4], s[5], law, gamma)
    s[2] = s[2] + wrap_angle(tp - s[2])


@jit
def advance_kinematic(s, a_e, law, gamma, phys, rng):
    """One decision time with the evader's action a_e; returns True at capture."""
    Om_e = turn_rate(a_e, phys[W_E])
    n = REFINE * substeps_for(math.hypot(s[3] - s[0], s[4] - s[1]), phys)
    h = phys[TAU] / n
    noise = math.sqrt(2.0 * phys[D_R] * h) if phys[D_R] > 0.0 else 0.0
    rc2 = phys[RC] * phys[RC]
    for _ in range(n):
        _rk4(s, Om_e, law, gamma, h, phys)
        if noise > 0.0:
            s[5] += noise * rng.standard_normal()
        _impose(s, law, gamma)
        dx, dy = s[3] - s[0], s[4] - s[1]
        if dx * dx + dy * dy <= rc2:
            return True
    return False


@jit
def run_kinematic(s, phys, mu, max_decisions, law, gammas, ke, ie, we, feat_e, rng, traj):
    """Compiled game loop (the shape of :func:`hydrotheory.game.run_episode`); returns (T, captured)."""
    Fe = np.zeros(N_FEATURES)
    probs = np.zeros(3)
    pst_e = np.zeros(1)
    half_e = 0.5 * phys[W_E] * phys[TAU]
    record = traj.shape[0] > 0
    _impose(s, law, gammas[0])
    for k in range(max_decisions):
        gamma = gammas[min(k, gammas.shape[0] - 1)]
        _impose(s, law, gamma)
        if feat_e:
            sense_into(Fe, s, False, phys, mu, k == 0)
        bear_e = bearing_angle(s[3], s[4], s[5], s[0], s[1])
        a_e = choose_action(ke, ie, we, k, Fe, bear_e, half_e, pst_e, probs, rng)
        if record:
            record_row(traj, k, s, phys[TAU], -1, a_e)
        if advance_kinematic(s, a_e, law, gamma, phys, rng):
            if record:
                record_row(traj, k + 1, s, phys[TAU], -1, -1)
            return k + 1, True
    if record:
        record_row(traj, max_decisions, s, phys[TAU], -1, -1)
    return max_decisions, False


def _gammas(strategy) -> np.ndarray:
    from hydrotheory.reduced import strategy_gamma

    if isinstance(strategy, str):
        return np.array([strategy_gamma(strategy)])
    arr = np.asarray(strategy, dtype=np.float64).reshape(-1)
    if arr.size == 0 or not np.all(np.isfinite(arr)):
        raise ValueError("gammas must be a non-empty array of finite angles")
    return arr


def play_kinematic(params, strategy, evader: Policy, *, seed: int = 0, episode: int = 0, init=None,
                   trajectory: bool = False, law: int = LAW_CONSTRAINT) -> EpisodeResult:
    """One game of the kinematic pursuer against ``evader``.

    ``strategy``: 'mirroring', 'tailgating' or an array of Gamma per decision.
    The random start (and the evader's stream) is that of
    :func:`hydrotheory.game.play_episode`; the pursuer's initial heading is
    replaced by the constrained one.
    """
    rng = episode_rng(seed, episode)
    start = random_start(params, rng)
    s = start if init is None else np.array(init, dtype=np.float64).reshape(6)
    n_max = params.max_decisions
    traj = np.zeros((n_max + 1 if trajectory else 0, len(TRAJECTORY_COLUMNS)))
    T, cap = run_kinematic(s, phys_array(params), params.features.mu, n_max, law, _gammas(strategy),
                           evader.kind, evader.ints, evader.weights, needs_features(evader.kind), rng, traj)
    return EpisodeResult(int(T), bool(cap), T / n_max, s, traj[: T + 1] if trajectory else None)


def _play_one(spec, seed, k):
    params, strategy, evader, law = spec
    res = play_kinematic(params, strategy, evader, seed=seed, episode=k, law=law)
    return res.T, res.captured


def kinematic_episodes(params, strategy, evader: Policy, n: int, *, seed: int = 0, workers: int = 1,
                       progress: bool = False, law: int = LAW_CONSTRAINT):
    """(T, captured) of ``n`` games from random starts; independent of ``workers``."""
    from hydrotheory.batch import run_batch

    return run_batch(_play_one, (params, strategy, evader, law), n, seed=seed, workers=workers,
                     progress=progress, desc=f"{strategy} vs {evader.name}")
