"""Hydrodynamic defense: closing speed and stall separation against the full simulator."""
import math

import numpy as np
import pytest

from hydrotheory.theory import defense
from conftest import pair_rates
from hydrotheory.physics.geometry import bearing_angle


def bearings(s):
    return (math.hypot(s[3] - s[0], s[4] - s[1]), bearing_angle(s[0], s[1], s[2], s[3], s[4]),
            bearing_angle(s[3], s[4], s[5], s[0], s[1]))


@pytest.mark.parametrize("om", [(0.0, 0.0), (4.5, -3.0)])
def test_relative_rates_match_the_simulator_rhs(roles, om):
    """Chain rule on dynamics.rhs (Eqs. 1-2) by central differences, at random configurations."""
    rng = np.random.default_rng(0)
    for _ in range(50):
        s = np.array([*rng.normal(size=2), rng.uniform(-3, 3), *rng.normal(size=2), rng.uniform(-3, 3)])
        if bearings(s)[0] < 0.1:
            continue
        ds = pair_rates(s, om[0], om[1], roles)
        h = 1e-6
        num = (np.array(bearings(s + h * ds)) - np.array(bearings(s - h * ds))) / (2 * h)
        num[1:] = np.angle(np.exp(1j * num[1:] * 2 * h)) / (2 * h)   # unwrap across +-pi
        ana = np.array(defense.relative_rates(roles, *bearings(s), Om_p=om[0], Om_e=om[1]))
        assert np.allclose(num, ana, rtol=1e-6, atol=1e-7)


def test_axis_stall_radii(params):
    p, e = params.pursuer, params.evader
    assert defense.stall_radius(params, 0.0, 0.0) == pytest.approx((p.D + e.D) / (p.v + e.v))
    assert defense.stall_radius(params, 0.0, 0.0) == pytest.approx(0.24)
    assert defense.stall_radius(params, 0.0, math.pi) == pytest.approx(1.2)
    assert np.isnan(defense.stall_radius(params, math.pi, math.pi))       # swimming apart, flows push apart
    # across the axes the flows pull pushers together: no stall side by side
    assert np.isnan(defense.stall_radius(params, math.pi / 2, -math.pi / 2))


def test_no_flow_no_stall(params):
    p0 = params.with_overrides(["pursuer.D=0", "evader.D=0"])
    _, _, R = defense.stall_map(p0, 61)
    assert np.all(np.isnan(R))


def test_stall_from_behind_holds_in_the_simulator(roles):
    """Pursuer straight behind a straight evader, both on the axis: R settles at (D_p + D_e)/(v_p - v_e)."""
    p, e = roles.pursuer, roles.evader
    R_star = (p.D + e.D) / (p.v - e.v)
    assert defense.stall_radius(roles, 0.0, math.pi) == pytest.approx(R_star)
    tr = defense.play_straight(roles, defense.configuration_state(roles, 2 * R_star, 0.0, math.pi), 3000)
    assert len(tr) == 3001                      # never captured
    assert abs(tr[-1, 7] - R_star) < 1e-3
    assert tr[:, 7].min() > R_star - 1e-6       # approached from above, never overshot


def test_head_on_stall_is_a_saddle(params):
    """Head-on the pair stalls at 0.24, then a saddle instability (rate ~ 1/T0 unit) ends it."""
    tr = defense.play_straight(params, defense.configuration_state(params, 1.0, 0.0, 0.0), 3000)
    near = np.flatnonzero(np.abs(tr[:, 7] - 0.24) < 1e-3)
    assert near.size > 200 and tr[:, 7][: near[0]].min() > 0.24   # approaches from above, dwells
    growth = max(r["max_growth_rate"] for r in defense.axis_stalls(params) if r["configuration"] == "head-on")
    assert growth > 0.5


def test_off_axis_corotating_stall(params):
    pts = [x for x in defense.stall_points(params, n_starts=200) if abs(x[1]) > 0.1]
    assert len(pts) == 2 and abs(pts[0][0] - pts[1][0]) < 1e-8      # a mirror-image pair
    R, pe, pp = pts[0]
    assert abs(defense.closing_rate(params, R, pe, pp)) < 1e-10
    tr = defense.play_straight(params, defense.configuration_state(params, R, pe, pp), 200)
    assert np.max(np.abs(tr[:, 7] - R)) < 1e-6
    assert np.max(np.abs(tr[:, 8] - pe)) < 1e-6 and np.max(np.abs(tr[:, 9] - pp)) < 1e-6
