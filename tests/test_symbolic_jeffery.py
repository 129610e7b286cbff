"""Jeffery's strain rotation (Eq. 2 plus B n_perp.E n): derived from the director equation, the
right fixed points, and the compiled rates with B != 0 (test_symbolic_motion ties them)."""
import math

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

from hydrotheory.core.params import Params
from hydrotheory.physics.dynamics import SHAPE, swimmer_table
from hydrotheory.symbolic import jeffery
from hydrotheory.symbolic.flow import X, Y, vorticity

TH, B = sp.symbols("theta B", real=True)


def test_director_equation_gives_half_vorticity_plus_strain_term():
    a, b, c, d = sp.symbols("a b c d", real=True)
    u = sp.Matrix([a * X + b * Y, c * X + d * Y])          # any linear flow
    rate = jeffery.heading_rate_from_director(u, TH, B)
    assert sp.simplify(rate - (vorticity(u) / 2 + B * jeffery.jeffery_rate(u, TH))) == 0


def test_rod_turns_to_the_extensional_axis_and_disc_to_the_compressional():
    e = sp.Symbol("e", positive=True)
    u = sp.Matrix([e * X, -e * Y])                         # extension along x
    for shape, stable in ((1, 0.0), (-1, math.pi / 2)):
        rate = sp.lambdify(TH, jeffery.heading_rate_from_director(u, TH, shape).subs(e, 0.7))
        sol = solve_ivp(lambda t, y: [rate(y[0])], (0, 40), [0.9], rtol=1e-10, atol=1e-12)
        assert abs(sol.y[0, -1] - stable) < 1e-6
    assert sp.simplify(jeffery.heading_rate_from_director(u, TH, 0)) == 0   # a disc ignores pure strain


def test_shape_parameter_reaches_the_swimmer_table_and_is_bounded():
    p = Params().with_overrides(["pursuer.B=0.8"])
    assert swimmer_table(p)[0, SHAPE] == 0.8 and swimmer_table(p)[1, SHAPE] == 0.0
    for bad in ("1.5", "-1.01"):
        try:
            Params().with_overrides([f"evader.B={bad}"])
        except ValueError as exc:
            assert "evader.B" in str(exc) and "[-1, 1]" in str(exc)
        else:
            raise AssertionError("B outside [-1, 1] accepted")


def test_an_elongated_pusher_aligns_with_the_straining_flow_of_another():
    """Two pushers side by side: the strain of one turns an elongated other, a disc does not."""
    from hydrotheory.agents.policies import straight_policy
    from hydrotheory.sim.game import play_episode

    base = Params().with_overrides(["game.Tmax_over_T0=0.2"])
    init = [0.0, 0.0, 0.0, 0.0, 0.3, 1.0]
    runs = {}
    for b in (0.0, 0.9):
        p = base.with_overrides([f"evader.B={b}", "pursuer.D=0.05"])
        runs[b] = play_episode(p, straight_policy(), straight_policy(), init=init, trajectory=True).trajectory
    turn_disc = runs[0.0][-1, 6] - runs[0.0][0, 6]
    turn_rod = runs[0.9][-1, 6] - runs[0.9][0, 6]
    assert abs(turn_rod - turn_disc) > 1e-3
