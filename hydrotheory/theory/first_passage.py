r"""Mirroring against a random evader as a first-hitting problem (Sec. IV.A, Appendix C).

Under the mirroring constraint the game reduces to (R, Phi_e) (Eqs. 6-7,
:mod:`hydrotheory.theory.reduced`).  For v_p = v_e the bearing is driven by the
evader alone, :math:`\dot\Phi_e = \Omega_e`, and the separation moves like the
projection of an active particle of speed V = v_p + v_e:
:math:`\dot R = -V\cos\Phi_e`.  Capture is the first passage of R to Rc.

Three estimates of the capture time, all in decision times:

* :func:`reduced_capture_times`: Monte Carlo of the reduced ODE, the evader's
  turns drawn from the same streams as the full games
  (:func:`hydrotheory.sim.game.random_start` then one ``rng.random()`` per
  decision), so that with D = 0 each reduced game *is* the corresponding full
  game of :func:`hydrotheory.sim.kinematic.kinematic_episodes`.
* :func:`straight_survival`: the exact survival for a straight evader
  (varpi_e = 0, v_p = v_e, no flows): Phi_e stays at its uniform initial
  value and T = (R0 - Rc) / (V cos Phi_0) when cos Phi_0 > 0, so
  P(T > t) = 1 - arccos(min(1, L/(V t)))/pi with L = R0 - Rc.
* :func:`diffusion_survival`: the diffusion estimate for v_p = v_e.  The
  evader's turns (0, +-varpi_e tau per decision, equiprobable) decorrelate
  cos Phi_e at the rate lambda = -ln[(1 + 2 cos varpi_e tau)/3] / tau
  (= varpi_e^2 tau / 3 for small steps), so
  :math:`X(t) = \int_0^t\cos\Phi_e` has
  Var X = t/lambda - (1 - e^{-lambda t})/lambda^2 (Phi_0 uniform) and R
  diffuses with D_R = V^2 / (2 lambda) at long times; the estimate takes R as a
  Gaussian process with that variance absorbed at Rc (method of images):
  S(t) = erf(L / sqrt(2 V^2 Var X(t))).  It ignores the ballistic start and
  the unbounded growth of R, hence it is a long-time, large-L estimate.

``mean_T_over_Tmax`` of a survival curve is the paper's <T>/Tmax with
T = min(capture time, Tmax): the integral of S over [0, Tmax], over Tmax.
"""
from __future__ import annotations

import math

import numpy as np

from hydrotheory.core.jit import jit
from hydrotheory.theory.reduced import pair_constants
from hydrotheory.sim.game import episode_rng, random_start
from hydrotheory.theory.reduced import SIGN, initial_bearing, integrate_reduced, strategy_gamma
from hydrotheory.sim.kinematic import kinematic_episodes
from hydrotheory.agents.policies import random_policy
from hydrotheory.core.errors import HydrotheoryError
from scipy.special import erf
import pandas as pd
from hydrotheory.core.stats import game_summary
from hydrotheory.theory.reduced import SIGN, strategy_gamma
from tqdm.auto import tqdm

__all__ = ["reduced_capture_times", "straight_survival", "diffusion_survival", "turn_decorrelation_rate",
           "mean_T_over_Tmax", "survival_from_samples", "full_capture_times", "first_passage_table",
           "fokker_planck_survival"]


def reduced_capture_times(params, strategy: str = "mirroring", n: int = 1000, *, seed: int = 0,
                          first: int = 0, hydrodynamics: bool = False, progress: bool = False):
    """(T, captured) of ``n`` reduced games against the uniform-random evader.

    Episode k uses ``episode_rng(seed, k)``: three draws for
    :func:`hydrotheory.sim.game.random_start` (angle alpha of the evader, theta_p,
    theta_e) set Phi_0 = theta_e - alpha + Gamma (the bearing once the
    constraint holds, :func:`hydrotheory.theory.reduced.initial_bearing`); then one
    draw per decision picks the evader's action.  ``hydrodynamics`` adds the
    exact dipole terms (the reduced model is then exact for the full game).
    """

    strategy_gamma(strategy)
    if n < 0:
        raise ValueError("number of episodes must be >= 0")
    phys, m = pair_constants(params), params.max_decisions
    empty_a, empty_o = np.zeros(0, dtype=np.int64), np.zeros(0)
    T = np.empty(n, dtype=np.int64)
    cap = np.empty(n, dtype=bool)
    it = range(n)
    if progress:
        it = tqdm(it, unit="ep", desc=f"reduced {strategy}", leave=False)
    for j in it:
        rng = episode_rng(seed, first + j)
        s = random_start(params, rng)
        T[j], cap[j] = integrate_reduced(float(np.hypot(s[3] - s[0], s[4] - s[1])),
                                         initial_bearing(s, strategy), empty_a, SIGN[strategy],
                                         hydrodynamics, phys, m, rng, empty_o, empty_o)
    return T, cap


def full_capture_times(params, strategy: str = "mirroring", n: int = 1000, *, seed: int = 0,
                       workers: int = 1, progress: bool = False):
    """(T, captured) of the kinematic (full-information) pursuer in the full simulator."""

    return kinematic_episodes(params, strategy, random_policy(), n, seed=seed, workers=workers,
                              progress=progress)


def turn_decorrelation_rate(varpi_e: float, tau: float) -> float:
    """lambda with <cos(Phi(t) - Phi(0))> = exp(-lambda t) for the uniform-random turns."""
    return -math.log((1.0 + 2.0 * math.cos(varpi_e * tau)) / 3.0) / tau


def _check_equal_speeds(params):

    if abs(params.pursuer.v - params.evader.v) > 1e-12 * max(params.evader.v, 1e-300):
        raise HydrotheoryError(f"this estimate needs pursuer.v = evader.v, got {params.pursuer.v} "
                               f"and {params.evader.v}")


def straight_survival(params, t):
    """Exact P(T > t) for a straight evader under mirroring, v_p = v_e, no flows."""
    _check_equal_speeds(params)
    t = np.asarray(t, dtype=float)
    L, V = params.game.R0 - params.Rc, params.pursuer.v + params.evader.v
    with np.errstate(divide="ignore"):
        ratio = np.where(t > 0, L / (V * np.where(t > 0, t, 1.0)), np.inf)
    return 1.0 - np.arccos(np.minimum(1.0, ratio)) / np.pi


def diffusion_survival(params, t):
    """Diffusion (Gaussian-process) estimate of P(T > t) for mirroring, v_p = v_e, no flows."""
    _check_equal_speeds(params)

    t = np.asarray(t, dtype=float)
    L, V = params.game.R0 - params.Rc, params.pursuer.v + params.evader.v
    lam = turn_decorrelation_rate(params.evader.varpi, params.tau)
    var_x = t / lam - (1.0 - np.exp(-lam * t)) / lam ** 2
    with np.errstate(divide="ignore", invalid="ignore"):
        s = erf(L / np.sqrt(2.0 * V * V * var_x))
    return np.where(t > 0, s, 1.0)


def mean_T_over_Tmax(params, survival, n: int = 20001) -> float:
    """<min(T, Tmax)>/Tmax = (1/Tmax) int_0^Tmax S(t) dt for a survival function S(params, t)."""
    t = np.linspace(0.0, params.Tmax, n)
    return float(np.trapezoid(survival(params, t), t) / params.Tmax)


def survival_from_samples(T, captured, params, t):
    """Empirical P(capture time > t) from (T in decisions, captured) samples; censored at Tmax."""
    T = np.asarray(T, dtype=float) * params.tau
    captured = np.asarray(captured, dtype=bool)
    t = np.asarray(t, dtype=float)
    times = np.sort(T[captured])
    return 1.0 - np.searchsorted(times, t, side="right") / len(T)


def first_passage_table(params, n: int = 500, *, seed: int = 0, workers: int = 1, progress: bool = False):
    """Mirroring capture times: reduced MC vs full simulation, with and without flows.

    Rows: case ('v_p = v_e' with the pursuer slowed to the evader's speed, and
    'paper speeds'), hydrodynamics on/off, method ('reduced Eqs. 6-7',
    'reduced + dipole terms', 'full simulation', 'diffusion estimate');
    columns mean_T_over_Tmax, sem, capture_fraction, median_T (in T0).
    Also returns the raw samples {(case, flows, method): (T, captured)}.
    """


    cases = {"v_p = v_e": params.with_overrides([f"pursuer.v={params.evader.v!r}"]),
             "paper speeds": params}
    rows, samples = [], {}
    for case, p in cases.items():
        for flows in (False, True):
            q = p if flows else p.with_overrides(["pursuer.D=0", "evader.D=0"])
            runs = {"reduced Eqs. 6-7": reduced_capture_times(q, "mirroring", n, seed=seed),
                    "full simulation": full_capture_times(q, "mirroring", n, seed=seed, workers=workers,
                                                          progress=progress)}
            if flows:
                runs["reduced + dipole terms"] = reduced_capture_times(q, "mirroring", n, seed=seed,
                                                                       hydrodynamics=True)
            for method, (T, cap) in runs.items():
                samples[(case, flows, method)] = (T, cap)
                pt = game_summary(T, cap, q.max_decisions)
                med = float(np.median(np.where(cap, T, q.max_decisions))) * q.tau / q.T0
                rows.append({"case": case, "hydrodynamics": flows, "method": method, **pt, "median_T_T0": med})
            if case == "v_p = v_e" and not flows:
                rows.append({"case": case, "hydrodynamics": False, "method": "diffusion estimate",
                             "episodes": 0, "mean_T_over_Tmax": mean_T_over_Tmax(q, diffusion_survival),
                             "sem": float("nan"),
                             "capture_fraction": float(1.0 - diffusion_survival(q, q.Tmax)),
                             "median_T_T0": _median_time(q, diffusion_survival) / q.T0})
    return pd.DataFrame(rows), samples


def _median_time(params, survival) -> float:
    t = np.linspace(0.0, params.Tmax, 50001)
    s = survival(params, t)
    below = np.flatnonzero(s <= 0.5)
    return float(t[below[0]]) if below.size else float("inf")


@jit
def _fp_march(P, a, b, lam, dR, dphi, dt, sub, S):
    """Upwind finite-volume steps of :func:`fokker_planck_survival`; S[k] = mass left at decision k."""
    n_R, n_phi = P.shape
    FP = np.zeros(n_phi)
    FR = np.zeros(n_phi)
    new = np.zeros_like(P)
    captured = 0.0
    for k in range(S.shape[0] - 1):
        for _ in range(sub):
            for i in range(n_R):
                for j in range(n_phi):                                  # flux through face j + 1/2
                    jn = (j + 1) % n_phi
                    bb = b[i, j]
                    FP[j] = (max(bb, 0.0) * P[i, j] + min(bb, 0.0) * P[i, jn]) / dphi \
                        - lam * (P[i, jn] - P[i, j]) / (dphi * dphi)
                for j in range(n_phi):
                    al, ah = a[i, j], a[i + 1, j]                       # at faces i - 1/2, i + 1/2
                    lo = min(al, 0.0) * P[i, j] / dR if i == 0 else (
                        (max(al, 0.0) * P[i - 1, j] + min(al, 0.0) * P[i, j]) / dR)
                    hi = max(ah, 0.0) * P[i, j] / dR if i == n_R - 1 else (
                        (max(ah, 0.0) * P[i, j] + min(ah, 0.0) * P[i + 1, j]) / dR)
                    if i == 0:
                        captured -= dt * lo                             # only outflow at Rc
                    new[i, j] = P[i, j] - dt * (hi - lo) - dt * (FP[j] - FP[(j - 1) % n_phi])
            P[:, :] = new
        S[k + 1] = 1.0 - captured


def fokker_planck_survival(params, strategy: str = "mirroring", *, hydrodynamics: bool = False, n_phi: int = 48,
                           dR: float = 0.025, R_max: float | None = None, courant: float = 0.4):
    r"""Survival S(t) from the Fokker-Planck equation of Eqs. (6)-(7) with Phi_e diffusing.

    .. math::

        \partial_t P = -\partial_R(\dot R\,P) - \partial_\Phi(\dot\Phi_{det} P) + \lambda\,\partial_\Phi^2 P,

    :math:`\dot R = -(v_p \pm v_e)\cos\Phi`, :math:`\dot\Phi_{det} = -(v_p \mp v_e)\sin\Phi / R`,
    with the evader's random turns replaced by diffusion of rate
    lambda (:func:`turn_decorrelation_rate`), exact when tau -> 0 at fixed
    lambda.  ``hydrodynamics`` adds the exact dipole terms of
    :func:`hydrotheory.theory.reduced.reduced_rhs`, (D_p + D_e) cos 2Phi / R to R-dot
    and D_p sin 2Phi / R^2 to Phi-dot (stiff near Rc: more, shorter steps).
    Explicit first-order upwind finite volumes on R in [Rc, R_max],
    Phi periodic; P starts at R0 with Phi uniform; the flux through Rc is the
    capture rate, the flux through R_max is counted as never captured
    (R_max defaults to R0 + 1.5 sqrt(2 D_R Tmax), D_R = V^2/(2 lambda), bounded by
    R0 + V Tmax; a walker that far out rarely returns before Tmax).
    Returns (t, S) sampled at every decision time up to Tmax.
    """

    strategy_gamma(strategy)
    sg = SIGN[strategy]
    vp, ve = params.pursuer.v, params.evader.v
    V, dv = vp + sg * ve, vp - sg * ve
    lam = turn_decorrelation_rate(params.evader.varpi, params.tau)
    Rc, R0, Tmax = params.Rc, params.game.R0, params.Tmax
    if R_max is None:
        spread = 1.5 * math.sqrt(2.0 * V * V / (2.0 * max(lam, 1e-12)) * Tmax)
        R_max = R0 + min(abs(V) * Tmax, spread) + 2 * dR
    n_R = max(4, int(math.ceil((R_max - Rc) / dR)))
    dR = (R_max - Rc) / n_R
    dphi = 2.0 * math.pi / n_phi
    Rc_cells = Rc + (np.arange(n_R) + 0.5) * dR
    phi = (np.arange(n_phi) + 0.5) * dphi
    phi_faces = (np.arange(n_phi) + 1.0) * dphi          # face j + 1/2
    R_faces = Rc + np.arange(n_R + 1) * dR
    Dp, De = (params.pursuer.D, params.evader.D) if hydrodynamics else (0.0, 0.0)
    a = -V * np.cos(phi)[None, :] + (Dp + De) * np.cos(2 * phi)[None, :] / R_faces[:, None]   # R-dot at R faces
    b = (-dv * np.sin(phi_faces)[None, :] / Rc_cells[:, None]
         + Dp * np.sin(2 * phi_faces)[None, :] / Rc_cells[:, None] ** 2)                    # Phi-dot at Phi faces
    rate = max(np.abs(a).max() / dR, np.abs(b).max() / dphi, 2.0 * lam / dphi ** 2, 1e-12)
    n_out = params.max_decisions
    sub = max(1, int(math.ceil(params.tau * rate / courant)))
    dt = params.tau / sub
    P = np.zeros((n_R, n_phi))
    i0 = min(n_R - 1, int((R0 - Rc) / dR))
    P[i0, :] = 1.0 / n_phi                                              # cell masses
    S = np.empty(n_out + 1)
    S[0] = 1.0
    _fp_march(P, a, b, lam, dR, dphi, dt, sub, S)
    return np.arange(n_out + 1) * params.tau, S
