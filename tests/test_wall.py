"""The no-slip plane wall: the derived image system, the generated kernel, what the wall does to a
lone swimmer, and the hard-wall rule."""
import math
from pathlib import Path

import mpmath
import numpy as np
import pytest
import sympy as sp

import hydrotheory.physics.wall_images as generated
from hydrotheory.agents.policies import random_policy, straight_policy
from hydrotheory.core.params import Params
from hydrotheory.physics.wall_images import wall_image_flow
from hydrotheory.sim.game import play_episode, random_start, episode_rng
from hydrotheory.symbolic import wall
from hydrotheory.symbolic.flow import X, Y, vorticity


def test_the_generated_kernel_is_what_the_derivation_writes():
    assert Path(generated.__file__).read_text() == wall.kernel_source()


def test_image_coefficients_are_blakes_in_two_dimensions():
    c = wall.solve_image_coefficients()
    h = wall.H
    assert c["x"]["stokeslet_x"] == -1 and c["y"]["stokeslet_y"] == -1
    assert c["x"]["dx_stokeslet_y"] == -2 * h and c["y"]["dx_stokeslet_x"] == -2 * h
    assert c["x"]["source_dipole_x"] == 2 * h**2 and c["y"]["source_dipole_y"] == -2 * h**2


def test_no_slip_stokes_and_decay_hold():
    mpmath.mp.dps = 30
    res = wall.checks(samples=30)
    assert res["no slip on y = 0"] < 1e-12
    assert res["incompressible"] < 1e-12
    assert res["harmonic vorticity"] < 1e-10
    assert res["images fade as 1/h"] < 1e-3


def test_kernel_matches_the_lambdified_derivation():
    exprs, args = wall.kernel_expressions()
    f = sp.lambdify(args, exprs, "math")
    rng = np.random.default_rng(0)
    worst = 0.0
    for _ in range(1000):
        x0, h = rng.uniform(-2, 2), rng.uniform(0.05, 2)
        x, y = rng.uniform(-3, 3), rng.uniform(0.0, 3)
        th = rng.uniform(-np.pi, np.pi)
        Dv = rng.uniform(-0.1, 0.1)
        ref = np.array(f(x, y, x0, h, math.cos(th), math.sin(th), Dv))
        got = np.array(wall_image_flow(x, y, x0, h, math.cos(th), math.sin(th), Dv))
        worst = max(worst, np.abs(got - ref).max() / max(np.abs(ref).max(), 1e-300))
    assert worst < 1e-12, worst


def test_a_lone_swimmer_feels_its_images_as_the_derivation_predicts():
    """Self-induced motion at height h: u_y = -D cos(2 theta)/(2h), dtheta/dt = -D sin(2 theta)/(4 h^2):
    a pusher parallel to the wall is drawn to it and turned parallel, a puller pushed away."""
    u = wall.image_part()
    at = {X: wall.X0, Y: wall.H}
    th, h, D = wall.THETA0, wall.H, wall.D
    assert sp.simplify(u[1].subs(at) + D * sp.cos(2 * th) / (2 * h)) == 0
    assert sp.simplify(vorticity(u).subs(at) / 2 + D * sp.sin(2 * th) / (4 * h**2)) == 0
    # the simulator: a motionless pusher, the other swimmer far away and silent
    for D_val, sign in ((0.03, -1), (-0.03, 1)):
        p = Params().with_overrides(["game.wall=plane", "pursuer.v=0", f"pursuer.D={D_val}", "evader.D=0",
                                     "evader.v=0", "game.Tmax_over_T0=0.1"])
        h0, th0 = 0.5, 0.2
        tr = play_episode(p, straight_policy(), straight_policy(), init=[0, h0, th0, 50, 50, 0],
                          trajectory=True).trajectory
        dt = tr[1, 0]
        vy = (tr[1, 2] - tr[0, 2]) / dt
        assert vy == pytest.approx(-D_val * math.cos(2 * th0) / (2 * h0), rel=0.02)
        assert np.sign(vy) == sign
        dth = (tr[1, 3] - tr[0, 3]) / dt
        assert dth == pytest.approx(-D_val * math.sin(2 * th0) / (4 * h0**2), rel=0.02)


def test_swimmers_never_cross_the_wall_and_start_above_it():
    p = Params().with_overrides(["game.wall=plane", "game.Tmax_over_T0=20"])
    for k in range(5):
        s0 = random_start(p, episode_rng(2, k))
        assert min(s0[1], s0[4]) == pytest.approx(p.game.R0)
        tr = play_episode(p, random_policy(), random_policy(), seed=2, episode=k, trajectory=True).trajectory
        assert tr[:, [2, 5]].min() >= 0.5 * p.Rc - 1e-15
