r"""Reduced (R, Phi_e) dynamics of mirroring and tailgating (Eqs. 6-7, Appendix C).

A pursuer that keeps :math:`\theta_p + \theta_e = 2\phi_e - \Gamma_\pm` (Eq. C4;
:math:`\Gamma_+ = \pi` mirroring, :math:`\Gamma_- = 0` tailgating) reduces the
game to two variables,

.. math::

    \dot R = -(v_p \pm v_e)\cos\Phi_e + \frac{D_p + D_e}{R}\cos 2\Phi_e, \qquad
    \dot\Phi_e = \Omega_e - \frac{v_p \mp v_e}{R}\sin\Phi_e + \frac{D_p}{R^2}\sin 2\Phi_e .

Without the dipole terms these are the paper's Eqs. (6)-(7) = (C10).  The
dipole terms are exact, not a model: the flow of a dipole is purely radial
(Eq. A5), so it changes R by :math:`(D_p\cos 2\Phi_e + D_e\cos 2\Phi_p)/R` and
leaves :math:`\dot\phi_e` alone; under the constraint
:math:`\Phi_p = \Gamma + \pi - \Phi_e`, so :math:`\cos 2\Phi_p = \cos 2\Phi_e`;
and the evader's heading also turns by half the pursuer's vorticity
:math:`\omega^{(p)}/2 = D_p\sin(2\Phi_e)/R^2` (Eq. A7).  (The paper's Eq. C8
has :math:`\sin(\theta_p - \phi_p)`; the derivation needs
:math:`\sin(\theta_p - \phi_e)`, see :mod:`hydrotheory.symbolic.mirroring`.)

:func:`integrate_reduced` integrates these ODEs decision by decision with RK4 and
``REFINE`` times the simulator's substeps (:func:`hydrotheory.physics.dynamics.substeps_for`),
driven by a sequence of evader actions; the full-information controller that
enforces the constraint in the full simulator lives in
:mod:`hydrotheory.sim.kinematic`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from collections import namedtuple

from hydrotheory.agents.controllers import GAMMA, SIGN, strategy_gamma
from hydrotheory.core.jit import jit
from hydrotheory.physics.dynamics import substeps_for, turn_rate
from hydrotheory.sim.step import REFINE
import pandas as pd
from hydrotheory.sim.kinematic import play_kinematic
from hydrotheory.agents.policies import sequence_policy
from hydrotheory.physics.geometry import wrap_angles

#: The pair's constants for the compiled reduced integrator.
PairConstants = namedtuple("PairConstants", "v_p v_e D_p D_e varpi_e tau Rc substeps adaptive")


def pair_constants(params) -> PairConstants:
    p, e, g = params.pursuer, params.evader, params.game
    return PairConstants(p.v, e.v, p.D, e.D, e.varpi, params.tau, params.Rc, float(g.substeps),
                         1.0 if g.adaptive else 0.0)

__all__ = ["GAMMA", "SIGN", "strategy_gamma", "PairConstants", "pair_constants", "reduced_rhs", "integrate_reduced", "ReducedPath",
           "solve_reduced", "initial_bearing", "compare_full_reduced", "departure"]

@jit
def reduced_rhs(R, Phi, Om_e, v_p, v_e, sign, D_p, D_e):
    """(dR/dt, dPhi_e/dt): Eqs. (6)-(7) for D_p = D_e = 0, plus the exact dipole terms."""
    c, s = math.cos(Phi), math.sin(Phi)
    dR = -(v_p + sign * v_e) * c + (D_p + D_e) * (c * c - s * s) / R
    dPhi = Om_e - (v_p - sign * v_e) * s / R + D_p * 2.0 * s * c / (R * R)
    return dR, dPhi


@jit
def _rk4(R, Phi, Om, h, v_p, v_e, sign, D_p, D_e):
    k1 = reduced_rhs(R, Phi, Om, v_p, v_e, sign, D_p, D_e)
    k2 = reduced_rhs(R + 0.5 * h * k1[0], Phi + 0.5 * h * k1[1], Om, v_p, v_e, sign, D_p, D_e)
    k3 = reduced_rhs(R + 0.5 * h * k2[0], Phi + 0.5 * h * k2[1], Om, v_p, v_e, sign, D_p, D_e)
    k4 = reduced_rhs(R + h * k3[0], Phi + h * k3[1], Om, v_p, v_e, sign, D_p, D_e)
    return (R + h / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
            Phi + h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]))


@jit
def integrate_reduced(R0, Phi0, actions, sign, hydro, phys, max_decisions, rng, out_R, out_Phi):
    """Integrate (R, Phi_e) over up to ``max_decisions`` decisions; returns (T, captured).

    ``actions`` are the evader's (0, 1 '+', 2 '-'), the last one repeated; an
    empty array means a uniform-random evader drawing one ``rng.random()`` per
    decision, as :func:`hydrotheory.agents.policies.choose_action` does.  ``hydro``
    adds the dipole terms.  ``out_R``/``out_Phi`` (length max_decisions + 1, or 0)
    receive the values at decision times; after capture they hold the capture
    substep's values at index T.
    """
    D_p = phys.D_p if hydro else 0.0
    D_e = phys.D_e if hydro else 0.0
    record = out_R.shape[0] > 0
    R, Phi = R0, Phi0
    if record:
        out_R[0], out_Phi[0] = R, Phi
    for k in range(max_decisions):
        if actions.shape[0] == 0:
            a = min(int(rng.random() * 3.0), 2)
        else:
            a = actions[min(k, actions.shape[0] - 1)]
        Om = turn_rate(a, phys.varpi_e)
        n = REFINE * substeps_for(R, phys.v_p + phys.v_e, abs(phys.D_p) + abs(phys.D_e), phys.tau, phys.Rc,
                                  phys.substeps, phys.adaptive != 0.0)
        h = phys.tau / n
        for _ in range(n):
            R, Phi = _rk4(R, Phi, Om, h, phys.v_p, phys.v_e, sign, D_p, D_e)
            if R <= phys.Rc:
                if record:
                    out_R[k + 1], out_Phi[k + 1] = R, Phi
                return k + 1, True
        if record:
            out_R[k + 1], out_Phi[k + 1] = R, Phi
    return max_decisions, False


@dataclass(frozen=True)
class ReducedPath:
    t: np.ndarray        # decision times, length T + 1
    R: np.ndarray
    Phi_e: np.ndarray    # unwrapped
    T: int
    captured: bool


def initial_bearing(state, strategy: str) -> float:
    """Phi_e once the constraint holds: theta_e - phi_e + Gamma (the evader's state sets it)."""
    xp, yp, _, xe, ye, te = np.asarray(state, dtype=float)
    return float(te - math.atan2(ye - yp, xe - xp) + strategy_gamma(strategy))


def solve_reduced(params, strategy: str, R0: float, Phi0: float, evader_actions, *,
                  hydrodynamics: bool = False, max_decisions: int | None = None) -> ReducedPath:
    """(R, Phi_e) driven by the evader's action sequence (last action repeated)."""
    acts = np.asarray(evader_actions, dtype=np.int64)
    if acts.ndim != 1 or acts.size == 0 or acts.min() < 0 or acts.max() > 2:
        raise ValueError("evader_actions must be a non-empty sequence of 0, 1 (+) or 2 (-)")
    n = params.max_decisions if max_decisions is None else int(max_decisions)
    out_R, out_Phi = np.zeros(n + 1), np.zeros(n + 1)
    strategy_gamma(strategy)
    T, cap = integrate_reduced(float(R0), float(Phi0), acts, SIGN[strategy], hydrodynamics,
                               pair_constants(params), n, np.random.default_rng(0), out_R, out_Phi)
    return ReducedPath(np.arange(T + 1) * params.tau, out_R[:T + 1], out_Phi[:T + 1], int(T), bool(cap))


def compare_full_reduced(params, strategy: str, evader_actions, init):
    """The kinematic pursuer in the full simulator against the reduced ODEs, same evader actions.

    Returns a DataFrame over decision times with ``R_full, Phi_full`` (the
    simulator), ``R_paper, Phi_paper`` (Eqs. 6-7, no dipole terms) and
    ``R_dipole, Phi_dipole`` (with the dipole terms); rows stop before the first
    capture among the three (Phi unwrapped, relative to the full run).
    """


    acts = np.asarray(evader_actions, dtype=np.int64)
    res = play_kinematic(params, strategy, sequence_policy(acts), init=init, trajectory=True)
    full = res.trajectory
    R0 = float(full[0, 7])
    Phi0 = initial_bearing(init, strategy)
    paper = solve_reduced(params, strategy, R0, Phi0, acts)
    dipole = solve_reduced(params, strategy, R0, Phi0, acts, hydrodynamics=True)
    # Decision times only: a capture row holds the state at a substep, which may differ by one
    # substep between integrators when R crosses Rc within their O(h^4) difference.
    n = min(r.T if r.captured else r.T + 1 for r in (res, paper, dipole))
    phi_full = np.unwrap(full[:n, 8])

    def near(phi):  # the branch of the unwrapped angle closest to the full run's
        return phi_full + wrap_angles(phi[:n] - phi_full)

    return pd.DataFrame({"t": full[:n, 0], "R_full": full[:n, 7], "Phi_full": phi_full,
                         "R_paper": paper.R[:n], "Phi_paper": near(paper.Phi_e),
                         "R_dipole": dipole.R[:n], "Phi_dipole": near(dipole.Phi_e)})


def departure(frame, model: str = "paper", tol: float = 0.01):
    """First row where |R_full - R_model| > tol: (t, R_full there, max |dR|, max |dPhi|); t = nan if never."""
    dR = np.abs(frame["R_full"] - frame[f"R_{model}"]).to_numpy()
    dPhi = np.abs(frame["Phi_full"] - frame[f"Phi_{model}"]).to_numpy()
    over = np.flatnonzero(dR > tol)
    t, R = (float("nan"), float("nan")) if over.size == 0 else (
        float(frame["t"].iloc[over[0]]), float(frame["R_full"].iloc[over[0]]))
    return t, R, float(dR.max()), float(dPhi.max())
