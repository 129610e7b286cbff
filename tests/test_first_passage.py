"""Mirroring as a first-hitting problem: Monte Carlo of Eqs. (6)-(7) against exact and Fokker-Planck results."""
import math

import numpy as np
import pytest

from hydrotheory.theory import first_passage as fp
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.sim.game import episode_rng, random_start
from hydrotheory.core.params import Params
from hydrotheory.theory.reduced import initial_bearing

EQUAL_NO_FLOW = ["pursuer.v=0.1", "pursuer.D=0", "evader.D=0"]


def test_straight_evader_capture_time_is_exact_per_game():
    """varpi_e = 0, v_p = v_e: Phi_e is frozen and T = (R0 - Rc)/(2 v cos Phi_0), game by game."""
    p = Params().with_overrides(EQUAL_NO_FLOW + ["evader.varpi=0", "game.Tmax_over_T0=10"])
    T, cap = fp.reduced_capture_times(p, "mirroring", 400, seed=7)
    L, V = p.game.R0 - p.Rc, 0.2
    for k in range(400):
        phi0 = initial_bearing(random_start(p, episode_rng(7, k)), "mirroring")
        t_cap = L / (V * math.cos(phi0)) if math.cos(phi0) > 0 else math.inf
        if t_cap > p.Tmax:
            assert not cap[k] and T[k] == p.max_decisions
        else:
            assert cap[k] and T[k] == math.ceil(t_cap / p.tau - 1e-9)


def test_straight_survival_matches_its_samples():
    p = Params().with_overrides(EQUAL_NO_FLOW + ["evader.varpi=0", "game.Tmax_over_T0=5"])
    T, cap = fp.reduced_capture_times(p, "mirroring", 1500, seed=1)
    t = np.linspace(0, p.Tmax, 501)
    ks = np.max(np.abs(fp.survival_from_samples(T, cap, p, t) - fp.straight_survival(p, t)))
    assert ks < 1.63 / math.sqrt(1500) + 0.005          # 99% Kolmogorov bound plus the tau rounding


def test_reduced_monte_carlo_is_the_full_game_without_flows():
    p = Params().with_overrides(EQUAL_NO_FLOW)
    T_red, c_red = fp.reduced_capture_times(p, "mirroring", 30, seed=2)
    T_full, c_full = fp.full_capture_times(p, "mirroring", 30, seed=2)
    assert np.array_equal(c_red, c_full) and np.array_equal(T_red, T_full)


def test_reduced_with_dipole_terms_is_the_full_game_with_flows(roles):
    params = roles
    T_red, c_red = fp.reduced_capture_times(params, "mirroring", 30, seed=3, hydrodynamics=True)
    T_full, c_full = fp.full_capture_times(params, "mirroring", 30, seed=3)
    assert np.array_equal(c_red, c_full)
    assert np.max(np.abs(T_red - T_full)) <= 1            # a capture substep may straddle a decision


def test_turn_decorrelation_rate():
    rng = np.random.default_rng(0)
    varpi, tau, n = 3.0, 0.1, 40
    acts = rng.integers(0, 3, (20000, n))
    steps = np.select([acts == 1, acts == 2], [varpi * tau, -varpi * tau], 0.0)
    corr = np.mean(np.cos(steps.sum(axis=1)))
    lam = fp.turn_decorrelation_rate(varpi, tau)
    assert corr == pytest.approx(math.exp(-lam * n * tau), abs=0.02)
    assert lam == pytest.approx(varpi ** 2 * tau / 3, rel=0.01)


@pytest.mark.parametrize("over,hydro", [(["pursuer.v=0.1"], False), ([], False), ([], True)])
def test_fokker_planck_matches_monte_carlo(over, hydro):
    """Diffusion of Phi_e is the small-step limit of the random turns: FP and MC survival agree."""
    p = Params().with_overrides(over + ([] if hydro else ["pursuer.D=0", "evader.D=0"]) + ["game.Tmax_over_T0=10"])
    t, S = fp.fokker_planck_survival(p, "mirroring", hydrodynamics=hydro)
    T, cap = fp.reduced_capture_times(p, "mirroring", 1500, seed=4, hydrodynamics=hydro)
    ks = np.max(np.abs(fp.survival_from_samples(T, cap, p, t) - S))
    assert ks < (0.06 if hydro else 0.05)               # 99% Kolmogorov bound 0.042, plus the grid
    assert S[0] == 1.0 and np.all(np.diff(S) <= 1e-12)    # a survival curve


def test_diffusion_estimate_is_a_survival_curve_and_needs_equal_speeds(params):
    p = Params().with_overrides(EQUAL_NO_FLOW)
    S = fp.diffusion_survival(p, np.linspace(0, p.Tmax, 200))
    assert S[0] == 1.0 and np.all(np.diff(S) <= 0) and 0 < S[-1] < 1
    with pytest.raises(HydrotheoryError, match="pursuer.v"):
        fp.diffusion_survival(params, 1.0)
    with pytest.raises(HydrotheoryError, match="pursuer.v"):
        fp.straight_survival(params, 1.0)
