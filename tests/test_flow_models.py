"""Every registered flow model (:data:`hydrotheory.physics.flows.FLOW_MODELS`) against its sympy
field, its speed bound for the adaptive substeps, and a game stirred by it against DOP853; the
source dipole's wall images (the force dipole's are in ``tests/test_wall.py``).

The sympy fields come from :mod:`hydrotheory.symbolic.swimmers` (the force dipole of Eq. A5
from the Stokeslet, the source dipole from its stream function), lambdified; the kernels are the
game loop's own.  A new model is one entry of ``FIELDS``.
"""
import math
from pathlib import Path

import mpmath
import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as hs
from scipy.integrate import solve_ivp

from conftest import pair_stepper
from hydrotheory.core.errors import HydrotheoryError, ParameterError
from hydrotheory.core.params import FLOW_MODEL_NAMES, Params
from hydrotheory.physics.dynamics import SCALE, swimmer_table
from hydrotheory.physics.flows import FLOW_MODELS, flow, flow_gradient, flow_gradient_n, flow_scale
import hydrotheory.physics.wall_source_images as generated
from hydrotheory.agents.policies import straight_policy
from hydrotheory.sim.game import play_episode
from hydrotheory.symbolic import wall
from hydrotheory.symbolic.flow import X, Y, vorticity
from hydrotheory.symbolic.swimmers import force_dipole, source_dipole

STRENGTH, THETA = sp.Symbol("s", real=True), sp.Symbol("theta", real=True)
FIELDS = {"dipole": force_dipole(STRENGTH), "source_dipole": source_dipole(STRENGTH)}


def test_every_model_has_a_sympy_field_and_a_kind():
    assert set(FIELDS) == set(FLOW_MODEL_NAMES) == set(FLOW_MODELS)
    assert sorted(FLOW_MODELS.values()) == list(range(len(FLOW_MODELS)))


def _lambdified(name):
    u = FIELDS[name](THETA)
    grad = [[u[i].diff(v) for v in (X, Y)] for i in range(2)]
    omega = u[1].diff(X) - u[0].diff(Y)
    args = (X, Y, THETA, STRENGTH)
    return (sp.lambdify(args, list(u), "math"), sp.lambdify(args, grad, "math"), sp.lambdify(args, omega, "math"))


LAMBDIFIED = {name: _lambdified(name) for name in FIELDS}
_POINTS = dict(r=hs.floats(0.05, 5.0), phi=hs.floats(-math.pi, math.pi), theta=hs.floats(-10.0, 10.0),
               s=hs.floats(-0.2, 0.2).filter(lambda s: abs(s) > 1e-4))


@pytest.mark.parametrize("name", sorted(FIELDS))
@settings(max_examples=150, deadline=None)
@given(**_POINTS)
def test_kernels_equal_the_sympy_field(name, r, phi, theta, s):
    kind = FLOW_MODELS[name]
    dx, dy = r * math.cos(phi), r * math.sin(phi)
    u, g, w = (f(dx, dy, theta, s) for f in LAMBDIFIED[name])
    ux, uy, omega = flow(kind, dx, dy, math.cos(theta), math.sin(theta), s)
    scale = abs(s) / r**3                   # the gradient's size; the velocity's is below it
    assert np.allclose([ux, uy], u, rtol=1e-11, atol=1e-13 * scale * r)
    assert np.isclose(omega, w, rtol=1e-11, atol=1e-13 * scale)
    want = np.array(g).ravel()
    assert np.allclose(flow_gradient(kind, dx, dy, theta, s), want, rtol=1e-10, atol=1e-12 * scale)
    assert np.allclose(flow_gradient_n(kind, dx, dy, math.cos(theta), math.sin(theta), s), want, rtol=1e-10,
                       atol=1e-12 * scale)


@pytest.mark.parametrize("name", sorted(FIELDS))
@settings(max_examples=150, deadline=None)
@given(**_POINTS)
def test_the_flow_scale_bounds_the_speed_outside_half_a_capture_radius(name, r, phi, theta, s):
    """|u| <= flow_scale / r for r >= Rc / 2: what the adaptive substeps assume of every model."""
    Rc = 0.1
    r = max(r, Rc / 2)
    u = LAMBDIFIED[name][0](r * math.cos(phi), r * math.sin(phi), theta, s)
    assert math.hypot(*u) <= flow_scale(FLOW_MODELS[name], s, Rc) / r * (1 + 1e-12)


def test_the_swimmer_table_carries_each_swimmers_model_and_scale():
    p = Params().with_overrides(["evader.flow=source_dipole", "evader.D=0.02", "pursuer.D=0.05"])
    t = swimmer_table(p)
    assert t[0, SCALE] == 0.05 and t[1, SCALE] == pytest.approx(2 * 0.02 / p.Rc)
    assert swimmer_table(Params())[:, SCALE].tolist() == [0.03, 0.03]


def _rhs(p, Om_p, Om_e):
    """Eqs. (1)-(2) with each swimmer carried and turned by the other's sympy field."""
    u = {side: LAMBDIFIED[getattr(p, side).flow] for side in ("pursuer", "evader")}

    def rhs(t, y):
        xp, yp, tp, xe, ye, te = y
        ue = u["evader"][0](xp - xe, yp - ye, te, p.evader.D)          # the evader's flow at the pursuer
        we = u["evader"][2](xp - xe, yp - ye, te, p.evader.D)
        up = u["pursuer"][0](xe - xp, ye - yp, tp, p.pursuer.D)
        wp = u["pursuer"][2](xe - xp, ye - yp, tp, p.pursuer.D)
        return [p.pursuer.v * math.cos(tp) + ue[0], p.pursuer.v * math.sin(tp) + ue[1], Om_p + 0.5 * we,
                p.evader.v * math.cos(te) + up[0], p.evader.v * math.sin(te) + up[1], Om_e + 0.5 * wp]
    return rhs


@pytest.mark.parametrize("pursuer, evader", [("dipole", "source_dipole"), ("source_dipole", "dipole"),
                                             ("source_dipole", "source_dipole")])
def test_a_game_stirred_by_each_model_matches_solve_ivp(pursuer, evader):
    """Unequal speeds, strengths and turning rates, so that a swapped field fails."""
    p = Params().with_overrides([f"pursuer.flow={pursuer}", f"evader.flow={evader}", "pursuer.D=0.05",
                                 "evader.D=-0.02", "pursuer.varpi=2.5", "pursuer.v=0.06", "evader.v=0.13"])
    rng = np.random.default_rng(3)
    acts = np.column_stack([rng.integers(0, 3, 120), rng.choice([0, 0, 0, 1, 2], 120)]).repeat(3, axis=0)
    s = np.array([0.0, 0.0, 0.4, 0.5, 0.2, 0.3])     # the faster evader mostly swims on, away
    ref = s.copy()
    step = pair_stepper(p)
    rate = lambda side, a: (0.0, getattr(p, side).varpi, -getattr(p, side).varpi)[a]   # noqa: E731
    worst, n = 0.0, 0
    for a_p, a_e in acts:
        sol = solve_ivp(_rhs(p, rate("pursuer", a_p), rate("evader", a_e)), (0.0, p.tau), ref, method="DOP853",
                        rtol=1e-12, atol=1e-13)
        ref = sol.y[:, -1]
        if step(s, int(a_p), int(a_e), np.random.default_rng(0)) or math.hypot(ref[3] - ref[0], ref[4] - ref[1]) < 2 * p.Rc:
            break                                   # near contact the reference needs its event
        worst, n = max(worst, np.abs(s - ref).max()), n + 1
    assert n >= 100 and worst <= 1e-6, (n, worst)


def test_the_source_dipole_is_refused_where_it_has_no_images():
    with pytest.raises(ParameterError, match="evader.flow = source_dipole has no images for the arena"):
        Params().with_overrides(["evader.flow=source_dipole", "arena.radius=3.0"])
    assert Params().with_overrides(["evader.flow=source_dipole", "game.wall=plane"]).evader.flow == "source_dipole"
    with pytest.raises(ParameterError, match="pursuer.flow must be one of dipole, source_dipole"):
        Params().with_overrides(["pursuer.flow=squirmer"])
    from hydrotheory.sim.envs.swimmers import Swimmers
    with pytest.raises(HydrotheoryError, match="observation bounds are derived for the force dipole"):
        Swimmers(Params().with_overrides(["evader.flow=source_dipole"]))


def test_the_paper_flow_leaves_the_digest_unchanged():
    """Runs stored before swimmers had a flow model keep their digest."""
    p = Params()
    assert "flow" not in p.to_dict()["pursuer"]
    assert p.with_overrides(["evader.flow=source_dipole"]).digest() != p.digest()
    assert p.with_overrides(["evader.flow=dipole"]).digest() == p.digest()


def test_the_source_dipoles_wall_kernel_is_what_the_derivation_writes():
    assert Path(generated.__file__).read_text() == wall.source_kernel_source()


def test_the_source_dipoles_wall_kernel_matches_the_lambdified_derivation():
    exprs, args = wall.source_kernel_expressions()
    f = sp.lambdify(args, exprs, "math")
    rng = np.random.default_rng(1)
    worst = 0.0
    for _ in range(500):
        x0, h = rng.uniform(-2, 2), rng.uniform(0.05, 2)
        x, y, th, Dv = rng.uniform(-3, 3), rng.uniform(0.0, 3), rng.uniform(-np.pi, np.pi), rng.uniform(-0.1, 0.1)
        ref = np.array(f(x, y, x0, h, math.cos(th), math.sin(th), Dv))
        got = np.array(generated.wall_source_image_flow(x, y, x0, h, math.cos(th), math.sin(th), Dv))
        worst = max(worst, np.abs(got - ref).max() / max(np.abs(ref).max(), 1e-300))
    assert worst < 1e-11, worst


def test_the_source_dipole_with_its_images_has_no_slip_and_solves_stokes():
    mpmath.mp.dps = 30
    res = wall.checks(samples=15, source=True)
    assert res["no slip on y = 0"] < 1e-12 and res["incompressible"] < 1e-12
    assert res["harmonic vorticity"] < 1e-10 and res["images fade as 1/h^2"] < 1e-3
    free = wall.source_dipole_with_images() - wall.source_image_part()
    want = source_dipole(wall.D)(wall.THETA0).subs({X: X - wall.X0, Y: Y - wall.H}, simultaneous=True)
    assert sp.simplify(free - want) == sp.zeros(2, 1)


def test_a_lone_source_dipole_moves_and_turns_as_its_images_predict():
    """A motionless source dipole at height h is carried by its images at u(x0, h) and turned at
    omega/2 there; the simulator, the other swimmer far away and silent, agrees."""
    u = wall.source_image_part()
    at = {X: wall.X0, Y: wall.H}
    for D_val in (0.03, -0.02):
        h0, th0 = 0.5, 0.7
        vals = {wall.X0: 0.0, wall.H: h0, wall.THETA0: th0, wall.D: D_val}
        uy = float(u[1].subs(at).subs(vals))
        rot = float((vorticity(u) / 2).subs(at).subs(vals))
        assert abs(uy) > 1e-3 and abs(rot) > 1e-4                # the images do act on it
        p = Params().with_overrides(["game.wall=plane", "pursuer.v=0", f"pursuer.D={D_val}", "evader.D=0",
                                     "evader.v=0", "game.Tmax_over_T0=0.1", "pursuer.flow=source_dipole"])
        tr = play_episode(p, straight_policy(), straight_policy(), init=[0, h0, th0, 50, 50, 0],
                          trajectory=True).trajectory
        dt = tr[1, 0]
        assert (tr[1, 2] - tr[0, 2]) / dt == pytest.approx(uy, rel=0.02)
        assert (tr[1, 3] - tr[0, 3]) / dt == pytest.approx(rot, rel=0.02)
