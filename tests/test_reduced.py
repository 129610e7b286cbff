"""Reduced (R, Phi_e) dynamics (Eqs. 6-7) against the kinematic pursuer in the full simulator."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from conftest import reference_rhs
from hydrotheory.sim import kinematic
from hydrotheory.theory import reduced
from hydrotheory.sim.game import episode_rng, random_start
from hydrotheory.core.params import Params
from hydrotheory.agents.policies import random_policy, sequence_policy
from hydrotheory.analysis.strategies import bearing_sum

NO_FLOW = ["pursuer.D=0", "evader.D=0"]


def evader_actions(seed, n=5000):
    return np.random.default_rng(seed).integers(0, 3, n)


def start(params, k):
    return random_start(params, episode_rng(0, k))


@pytest.mark.parametrize("strategy", ["mirroring", "tailgating"])
def test_no_flow_full_simulation_matches_reduced_ode(strategy):
    p = Params().with_overrides(NO_FLOW)
    for k in range(8):
        frame = reduced.compare_full_reduced(p, strategy, evader_actions(k), start(p, k))
        assert len(frame) > 20
        assert np.max(np.abs(frame.R_full - frame.R_paper)) < 1e-6
        assert np.max(np.abs(frame.Phi_full - frame.Phi_paper)) < 1e-6


def test_refinements_agree():
    assert reduced.REFINE == kinematic.REFINE


@pytest.mark.parametrize("strategy", ["mirroring", "tailgating"])
def test_constraint_holds_in_the_trajectory(strategy, params):
    tr = kinematic.play_kinematic(params, strategy, random_policy(), seed=4, trajectory=True).trajectory
    target = 0.0 if strategy == "mirroring" else math.pi
    dev = np.angle(np.exp(1j * (bearing_sum(tr) - target)))
    assert np.max(np.abs(dev)) < 1e-9            # Eq. C1 at every decision, with the flows on


def paper_rhs(t, y, om, p, sign):
    """Eqs. (6)-(7) as printed (upper sign mirroring)."""
    R, Phi = y
    return [-(p.pursuer.v + sign * p.evader.v) * math.cos(Phi),
            om - (p.pursuer.v - sign * p.evader.v) * math.sin(Phi) / R]


@pytest.mark.parametrize("strategy,sign", [("mirroring", 1), ("tailgating", -1)])
def test_reduced_ode_matches_solve_ivp(strategy, sign, params):
    acts = evader_actions(3, 300)
    path = reduced.solve_reduced(params, strategy, 1.0, 0.7, acts, max_decisions=300)
    y = [1.0, 0.7]
    rates = (0.0, params.evader.varpi, -params.evader.varpi)
    for k in range(min(path.T, 300) - 1):
        sol = solve_ivp(paper_rhs, (0, params.tau), y, args=(rates[acts[k]], params, sign),
                        method="DOP853", rtol=1e-12, atol=1e-13)
        y = sol.y[:, -1]
        assert abs(y[0] - path.R[k + 1]) < 1e-8 and abs(y[1] - path.Phi_e[k + 1]) < 1e-8


def test_kinematic_pursuer_matches_solve_ivp_with_flows(roles):
    params = roles
    """The constrained full dynamics, typed independently (conftest's Eqs. 1-2), with the dipoles on."""
    acts = evader_actions(5, 200)
    init = np.array([0.0, 0.0, 0.0, 0.8, 0.3, 1.0])
    tr = kinematic.play_kinematic(params, "mirroring", sequence_policy(acts), init=init,
                                  trajectory=True).trajectory
    rates = (0.0, params.evader.varpi, -params.evader.varpi)

    def f(t, y, om):
        xp, yp, xe, ye, te = y
        tp = 2 * math.atan2(ye - yp, xe - xp) - math.pi - te
        d = reference_rhs([xp, yp, tp, xe, ye, te], 0.0, om, params)
        return [d[0], d[1], d[3], d[4], d[5]]

    y = init[[0, 1, 3, 4, 5]]
    for k in range(min(len(tr) - 2, 200)):
        y = solve_ivp(f, (0, params.tau), y, args=(rates[acts[k]],), method="DOP853",
                      rtol=1e-12, atol=1e-13).y[:, -1]
        assert np.max(np.abs(y - tr[k + 1, [1, 2, 4, 5, 6]])) < 1e-7


@pytest.mark.parametrize("strategy", ["mirroring", "tailgating"])
def test_with_flows_the_dipole_terms_are_exact_and_eqs_6_7_depart(strategy, roles):
    params = roles
    frame = reduced.compare_full_reduced(params, strategy, evader_actions(1), start(params, 1))
    assert np.max(np.abs(frame.R_full - frame.R_dipole)) < 1e-6
    assert np.max(np.abs(frame.Phi_full - frame.Phi_dipole)) < 1e-6
    t, R, dR, _ = reduced.departure(frame, "paper", tol=0.01)
    # (D_p + D_e)/R0 = 0.06 per unit time against swimming 0.05-0.25: apart within a few decisions.
    assert t <= 1.0 and dR > 0.1


def test_tailgating_fails_for_equal_speeds():
    p = Params().with_overrides(NO_FLOW + ["pursuer.v=0.1"])
    for k in range(3):
        path = reduced.solve_reduced(p, "tailgating", 1.0, 0.3 + k, evader_actions(k))
        assert not path.captured and path.T == p.max_decisions
        assert np.max(np.abs(path.R - 1.0)) < 1e-12          # Eq. (6) with v_p = v_e: Rdot = 0
        res = kinematic.play_kinematic(p, "tailgating", random_policy(), seed=2, episode=k, trajectory=True)
        assert not res.captured and res.T_over_Tmax == 1.0
        assert np.max(np.abs(res.trajectory[:, 7] - 1.0)) < 1e-9


def test_mirroring_equal_speeds_catches_what_tailgating_cannot():
    p = Params().with_overrides(NO_FLOW + ["pursuer.v=0.1"])
    T, cap = kinematic.kinematic_episodes(p, "mirroring", random_policy(), 20, seed=0)
    assert cap.mean() > 0.5


def test_switching_gammas(params):
    gam = np.r_[np.zeros(100), np.full(1, math.pi)]
    tr = kinematic.play_kinematic(params, gam, random_policy(), seed=1, trajectory=True).trajectory
    sig = np.abs(bearing_sum(tr))
    assert np.all(sig[:100] > math.pi - 1e-9) and np.all(sig[101:] < 1e-9)


def test_bad_strategy_is_refused(params):
    from hydrotheory.core.errors import HydrotheoryError

    with pytest.raises(HydrotheoryError, match="mirroring"):
        reduced.solve_reduced(params, "parallel", 1.0, 0.0, [0])
