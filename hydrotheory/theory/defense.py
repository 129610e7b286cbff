r"""Hydrodynamic defense (Sec. IV.B): where the two dipole flows stall the pursuer.

Relative dynamics of two swimmers in the bearings of Figs. 1 and 5,
:math:`\Phi_e = \phi_e - \theta_p` (evader seen by the pursuer) and
:math:`\Phi_p = \phi_p - \theta_e` (pursuer seen by the evader).  Both flows
are radial (Eq. A5): the pursuer's flow at the evader is
:math:`(D_p/R)\cos 2\Phi_e\,\hat{\mathbf R}` and the evader's flow at the pursuer
:math:`-(D_e/R)\cos 2\Phi_p\,\hat{\mathbf R}`, with :math:`\hat{\mathbf R}` from
pursuer to evader.  Projecting Eq. (1) on :math:`\hat{\mathbf R}`,

.. math::

    \dot R = -v_p\cos\Phi_e - v_e\cos\Phi_p + \frac{D_p\cos 2\Phi_e + D_e\cos 2\Phi_p}{R}, \qquad
    R^*(\Phi_e, \Phi_p) = \frac{D_p\cos 2\Phi_e + D_e\cos 2\Phi_p}{v_p\cos\Phi_e + v_e\cos\Phi_p}

is the stall separation (where positive).  Swimming closes the gap when
:math:`c = v_p\cos\Phi_e + v_e\cos\Phi_p > 0`; pushers' flows open it when
:math:`h = D_p\cos 2\Phi_e + D_e\cos 2\Phi_p > 0`, i.e. near the swimming axes.
On the axis: head-on (Phi_e = Phi_p = 0) R* = (D_p + D_e)/(v_p + v_e) = 0.24;
from behind (Phi_e = 0, Phi_p = pi, the tailgating geometry)
R* = (D_p + D_e)/(v_p - v_e) = 1.2 for the paper's values.

For straight swimmers the bearings also move: the transverse relative
velocity turns the line of centres, :math:`\dot\phi_e = (v_p\sin\Phi_e +
v_e\sin\Phi_p)/R`, and each heading turns with half the opponent's vorticity
(Eq. A7), :math:`\dot\theta_p = (D_e/R^2)\sin 2\Phi_p`,
:math:`\dot\theta_e = (D_p/R^2)\sin 2\Phi_e`, so
:math:`\dot\Phi_e = \dot\phi_e - \dot\theta_p`, :math:`\dot\Phi_p = \dot\phi_e - \dot\theta_e`
(:func:`relative_rates`).  A stall that lasts is a fixed point of these three
rates (:func:`stall_points`); its linear stability is given by
:func:`stall_stability`.  :func:`play_straight` checks a configuration in the
full simulator.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import fsolve
from hydrotheory.sim.game import play_episode
from hydrotheory.agents.policies import straight_policy
from hydrotheory.physics.geometry import wrap_angles

__all__ = ["closing_rate", "stall_radius", "relative_rates", "stall_points", "stall_stability",
           "axis_stalls", "configuration_state", "play_straight", "stall_map"]


def _swimmers(params):
    p, e = params.pursuer, params.evader
    return p.v, e.v, p.D, e.D


def closing_rate(params, R, Phi_e, Phi_p):
    """dR/dt of two swimmers (both advection terms), any turning rates (they do not enter)."""
    vp, ve, Dp, De = _swimmers(params)
    return (-vp * np.cos(Phi_e) - ve * np.cos(Phi_p)
            + (Dp * np.cos(2 * Phi_e) + De * np.cos(2 * Phi_p)) / R)


def stall_radius(params, Phi_e, Phi_p):
    """R* where dR/dt = 0, or nan where there is none (R* <= 0: flows and swimming agree in sign)."""
    vp, ve, Dp, De = _swimmers(params)
    c = vp * np.cos(Phi_e) + ve * np.cos(Phi_p)
    h = Dp * np.cos(2 * Phi_e) + De * np.cos(2 * Phi_p)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = h / c
    return np.where((c != 0) & (r > 0), r, np.nan)


def relative_rates(params, R, Phi_e, Phi_p, Om_p=0.0, Om_e=0.0):
    """(dR/dt, dPhi_e/dt, dPhi_p/dt) for turning rates Om_p, Om_e (0: straight swimmers)."""
    vp, ve, Dp, De = _swimmers(params)
    dphi = (vp * np.sin(Phi_e) + ve * np.sin(Phi_p)) / R
    dth_p = Om_p + De * np.sin(2 * Phi_p) / R ** 2
    dth_e = Om_e + Dp * np.sin(2 * Phi_e) / R ** 2
    return closing_rate(params, R, Phi_e, Phi_p), dphi - dth_p, dphi - dth_e


def stall_stability(params, R, Phi_e, Phi_p, eps: float = 1e-6):
    """Eigenvalues of the Jacobian of :func:`relative_rates` (straight swimmers) at a point."""
    x0 = np.array([R, Phi_e, Phi_p], dtype=float)
    J = np.empty((3, 3))
    for j in range(3):
        dx = np.zeros(3)
        dx[j] = eps
        J[:, j] = (np.array(relative_rates(params, *(x0 + dx))) - np.array(relative_rates(params, *(x0 - dx)))) / (2 * eps)
    return np.linalg.eigvals(J)


def axis_stalls(params) -> list[dict]:
    """The four on-axis configurations, their R* (nan if none) and stability of the fixed point."""
    names = {(0.0, 0.0): "head-on", (0.0, math.pi): "from behind (tailgating)",
             (math.pi, 0.0): "pursuer ahead, evader chasing", (math.pi, math.pi): "back to back"}
    out = []
    for (pe, pp), name in names.items():
        R = float(stall_radius(params, pe, pp))
        ev = stall_stability(params, R, pe, pp) if np.isfinite(R) else np.full(3, np.nan)
        out.append({"configuration": name, "Phi_e": pe, "Phi_p": pp, "R_star": R,
                    "max_growth_rate": float(np.max(ev.real)) if np.isfinite(R) else float("nan")})
    return out


def stall_points(params, n_starts: int = 400, seed: int = 0, R_range=(0.02, 5.0),
                 tol: float = 1e-2) -> list[tuple]:
    """Fixed points (R*, Phi_e, Phi_p) of the straight swimmers' relative dynamics.

    Solved by ``scipy.optimize.fsolve`` from random starts, deduplicated
    within ``tol`` (angles mod 2 pi), kept where the residual is below 1e-10
    and R in ``R_range``.  The on-axis points have a neutral direction, so
    fsolve lands anywhere within ~1e-4 of them; ``tol`` merges those.  Besides the on-axis points there can be co-rotating pairs
    whose line of centres turns at the rate of both headings.
    """

    rng = np.random.default_rng(seed)
    found = []
    for _ in range(n_starts):
        x0 = [math.exp(rng.uniform(math.log(R_range[0]), math.log(R_range[1]))),
              *rng.uniform(-math.pi, math.pi, 2)]
        x, info, ier, _ = fsolve(lambda x: relative_rates(params, *x), x0, full_output=True)
        if ier != 1 or not (R_range[0] <= x[0] <= R_range[1]):
            continue
        if np.max(np.abs(relative_rates(params, *x))) > 1e-10:
            continue
        x = np.array([x[0], *wrap_angles(x[1:])])
        if not any(abs(x[0] - y[0]) < tol and np.all(np.abs(wrap_angles(x[1:] - y[1:])) < tol)
                   for y in found):
            found.append(x)
    return [tuple(float(v) for v in x) for x in sorted(found, key=lambda x: x[0])]


def configuration_state(params, R, Phi_e, Phi_p) -> np.ndarray:
    """A full state (x_p, y_p, theta_p, x_e, y_e, theta_e) with the given R and bearings.

    Pursuer at the origin, evader on the +x axis (phi_e = 0): theta_p = -Phi_e
    and theta_e = phi_p - Phi_p = pi - Phi_p.
    """
    return np.array([0.0, 0.0, -Phi_e, R, 0.0, math.pi - Phi_p])


def play_straight(params, init, n_decisions: int | None = None):
    """Both swimmers going straight from ``init`` in the full simulator; returns the trajectory."""

    p = params if n_decisions is None else params.with_overrides(
        [f"game.Tmax_over_T0={n_decisions * params.game.tau_over_T0!r}"])
    return play_episode(p, straight_policy(), straight_policy(), init=init, trajectory=True).trajectory


def stall_map(params, n: int = 181):
    """R*(Phi_e, Phi_p) on an n x n grid over [-pi, pi]^2 (nan where no stall): (Phi_e, Phi_p, R*)."""
    a = np.linspace(-math.pi, math.pi, n)
    PE, PP = np.meshgrid(a, a, indexing="ij")
    return PE, PP, stall_radius(params, PE, PP)
