"""The no-slip circular arena: the derived image system, the generated kernel, its large-radius
limit (the plane wall), the hard wall at the rim, the parameters and their refusals."""
import cmath
import math
from pathlib import Path

import mpmath
import numpy as np
import pandas as pd
import pytest
import sympy as sp

import hydrotheory.physics.arena_images as generated
from hydrotheory.agents.policies import pure_pursuit_policy, random_policy, straight_policy
from hydrotheory.cli import main
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.params import Params
from hydrotheory.analysis.model_games import arena_flow
from hydrotheory.figures.arena import arena_figure, arena_summary
from hydrotheory.physics.arena_images import arena_image_flow
from hydrotheory.physics.wall_images import wall_image_flow
from hydrotheory.sim.game import episode_rng, play_episode, random_start
from hydrotheory.sim.step import step_constants
from hydrotheory.sweep.spec import expand, load_spec, parse_spec
from hydrotheory.symbolic import arena
from hydrotheory.symbolic.derivations import render_derivations, run_derivation_checks

#: Unequal roles (tests/conftest.py): a role swap anywhere would change the results.
ROLES = ["pursuer.D=0.05", "evader.D=-0.02", "pursuer.varpi=2.5", "evader.v=0.12"]


def test_the_generated_kernel_is_what_the_derivation_writes():
    assert Path(generated.__file__).read_text() == arena.kernel_source()


def test_no_slip_and_stokes_hold_exactly():
    assert arena.no_slip_residual() == 0
    assert arena.stokes_residuals() == (0, 0)
    assert all(arena.exact_checks().values())


def test_no_slip_stokes_and_plane_wall_limit_hold_numerically():
    mpmath.mp.dps = 30
    res = arena.checks(samples=6)
    assert res["no slip on the circle"] < 1e-12
    assert res["incompressible"] < 1e-12
    assert res["harmonic vorticity"] < 1e-10
    assert res["plane wall as a -> inf"] < 1e-2


def test_kernel_matches_the_lambdified_derivation():
    exprs, args = arena.kernel_expressions()
    f = sp.lambdify(args, exprs, [{"log": cmath.log}, "math"])
    rng = np.random.default_rng(0)
    worst = 0.0
    for _ in range(1000):
        a = rng.uniform(0.2, 5.0)
        r0, r = a * rng.uniform(0, 0.999), a * np.sqrt(rng.uniform(0, 1))
        al, be, th = rng.uniform(-np.pi, np.pi, 3)
        x0, y0, x, y = r0 * math.cos(al), r0 * math.sin(al), r * math.cos(be), r * math.sin(be)
        n, Dv = cmath.exp(1j * th), rng.uniform(-0.1, 0.1)
        U, Ux, Uy = f(complex(x, y), complex(x, -y), complex(x0, y0), complex(x0, -y0), n, n.conjugate(), Dv, a)
        ref = np.array([U.real, U.imag, Ux.real, Uy.real, Ux.imag, Uy.imag])
        got = np.array(arena_image_flow(x, y, x0, y0, n.real, n.imag, Dv, a))
        worst = max(worst, np.abs(got - ref).max() / max(np.abs(ref).max(), 1e-300))
    assert worst < 1e-12, worst


def test_large_arena_tends_to_the_plane_wall():
    """Source at height h above the rim point (0, -a): the arena's images, velocity and gradient,
    approach the plane wall's at the same h, the gap falling as h/a."""
    rng = np.random.default_rng(1)
    for _ in range(20):
        h, th, dx, dy = rng.uniform(0.05, 1.0), rng.uniform(-np.pi, np.pi), rng.uniform(-1, 1), rng.uniform(-0.04, 1)
        ref = np.array(wall_image_flow(dx, h + dy, 0.0, h, math.cos(th), math.sin(th), 0.03))
        gaps = []
        for a in (1e2, 1e3):
            got = np.array(arena_image_flow(dx, -a + h + dy, 0.0, -a + h, math.cos(th), math.sin(th), 0.03, a))
            gaps.append(np.abs(got - ref).max() / np.abs(ref).max())
        assert gaps[1] < 2e-2 * h and gaps[0] / gaps[1] == pytest.approx(10, rel=0.05)


def test_a_lone_dipole_drifts_radially_as_derived():
    """Its own images move a dipole at radius r0 outward at D r0 cos(2 theta) / (a^2 - r0^2), theta
    from the tangent: a pusher parallel to the rim is drawn to it (D/2h at the plane wall's limit)."""
    r0, th = sp.Symbol("r0", positive=True), sp.Symbol("theta", real=True)
    n = sp.I * sp.exp(sp.I * th)
    U = arena.dipole_images().subs({arena.Z: r0, arena.ZB: r0, arena.Z0: r0, arena.ZB0: r0, arena.N: n,
                                    arena.NB: sp.conjugate(n)})
    u_r = sp.re(sp.expand_complex(U))
    assert sp.simplify(u_r - arena.D * r0 * sp.cos(2 * th) / (arena.A**2 - r0**2)) == 0


def test_a_lone_pusher_near_the_rim_feels_the_plane_wall_law():
    """Self-induced velocity at distance h from the rim of a large arena: u_n = -D cos(2 theta')/(2h)
    toward the rim (theta' from the tangent), as the plane wall gives; at the centre, nothing."""
    a, h, D = 200.0, 0.5, 0.03
    for th in (0.0, 0.3, 1.2):
        ux, uy, *_ = arena_image_flow(0.0, -a + h, 0.0, -a + h, math.cos(th), math.sin(th), D, a)
        assert uy == pytest.approx(-D * math.cos(2 * th) / (2 * h), rel=0.02)
    assert np.allclose(arena_image_flow(0.0, 0.0, 0.0, 0.0, 0.6, 0.8, D, 1.5)[:2], 0.0, atol=1e-15)


def test_swimmers_never_leave_the_arena_and_start_inside():
    """A game whose swimmers end up pressed against the rim and sliding along it: the centres stay
    Rc/2 inside, and no substep outruns the images (they would blow up at the rim)."""
    p = Params().with_overrides(["arena.radius=2", "game.Tmax_over_T0=13"])
    r_max = p.arena.radius - 0.5 * p.Rc
    assert np.hypot(*random_start(p, episode_rng(2022, 2)).reshape(2, 3)[:, :2].T).max() <= 1.0 + 1e-15
    res = play_episode(p, pure_pursuit_policy(400), random_policy(), seed=2022, episode=2, trajectory=True)
    tr = res.trajectory
    r = np.hypot(tr[:, [1, 4]], tr[:, [2, 5]])
    assert r.max() <= r_max + 1e-12
    assert (r > r_max - 1e-9).any(axis=1).sum() > 50    # at the rim for many decisions: the hard wall works
    speed = np.hypot(np.diff(tr[:, [1, 4]], axis=0), np.diff(tr[:, [2, 5]], axis=0)) / p.tau
    bound = max(p.pursuer.v, p.evader.v) + 2 * (abs(p.pursuer.D) + abs(p.evader.D)) / p.Rc
    assert speed.max() < bound and np.abs(np.diff(tr[:, [3, 6]], axis=0)).max() < 1.0
    assert step_constants(p).boundary == (2.0, 2.0)


def test_without_an_arena_nothing_changes():
    base, zero = Params().with_overrides(ROLES), Params().with_overrides(ROLES + ["arena.radius=0"])
    assert "arena" not in base.to_dict() and base.to_toml() == zero.to_toml() and base.digest() == zero.digest()
    assert step_constants(base) == step_constants(zero) and step_constants(base).boundary == (0.0, 0.0)
    games = [play_episode(q, random_policy(), straight_policy(), seed=5, init=[0, 0, 0.3, 0.6, 0.2, 2.0],
                          trajectory=True).trajectory for q in (base, zero)]
    assert games[0].tobytes() == games[1].tobytes()
    assert Params.from_dict(Params().with_overrides(["arena.radius=3"]).to_dict()).arena.radius == 3.0


@pytest.mark.parametrize("extra, needle", [
    (["--set", "arena.radius=0.04"], "arena.radius = 0.04 is out of range"),
    (["--set", "arena.radius=1.0"], "arena.radius = 1.0 is out of range"),
    (["--set", "arena.radius=3", "--set", "game.wall=plane"], "game.wall = plane"),
    (["--set", "arena.radius=inf"], "arena.radius must be a finite number"),
])
def test_bad_arenas_are_one_line_and_write_nothing(tmp_path, capsys, extra, needle):
    out = tmp_path / "g.csv"
    assert main(["simulate", "--pursuer", "random", "--evader", "random", "--episodes", "2", "--workers", "1",
                 "--out", str(out), *extra]) == 2
    err = capsys.readouterr().err.strip()
    assert needle in err and len(err.splitlines()) == 1
    assert not any(tmp_path.iterdir())


def test_a_start_outside_the_arena_is_refused(tmp_path, capsys):
    traj = tmp_path / "t.csv"
    assert main(["simulate", "--pursuer", "random", "--evader", "random", "--init", "0,0,0,1.49,0,0",
                 "--trajectory", str(traj), "--set", "arena.radius=1.5"]) == 2
    err = capsys.readouterr().err.strip()
    assert "--init" in err and "arena.radius" in err and len(err.splitlines()) == 1
    assert not any(tmp_path.iterdir())
    assert main(["train", "--runs", "1", "--phases", "1", "--episodes-per-phase", "2", "--out", str(tmp_path / "r"),
                 "--set", "arena.radius=1.01"]) == 2
    assert "arena.radius" in capsys.readouterr().err and not any(tmp_path.iterdir())


def test_verify_lists_the_derivation_checks():
    checks = run_derivation_checks(samples=1, only=("jeffery", "arena"))
    names = {c.derivation for c in checks}
    assert names == {"Jeffery rotation (symbolic.jeffery)", "circular arena (symbolic.arena)"}
    assert all(c.status == "holds" for c in checks)
    assert "plane wall as a -> inf" in render_derivations(checks)


def test_arena_summary_and_figure():
    rows = [{"task": task, "replicate": rep, "game.wall": wall, "T_over_Tmax": 0.1 * (1 + rep) + 0.01 * i,
             **({"arena.radius": r} if r else {})}
            for task in ("random_pursuer_phase", "pure_pursuit_phase", "learned_pursuer_phase1")
            for i, (r, wall) in enumerate(((1.5, "none"), (3.0, "none"), (None, "none"), (None, "plane")))
            for rep in range(3)]
    summary = arena_summary(pd.DataFrame(rows))
    assert set(summary["geometry"]) == {"1.5", "3", "unbounded", "plane wall"}
    row = summary[(summary.task == "pure_pursuit_phase") & (summary.geometry == "3")].iloc[0]
    assert row["mean"] == pytest.approx(0.21) and row["sem"] == pytest.approx(0.1 / math.sqrt(3)) and row["seeds"] == 3
    p = Params().with_overrides(ROLES + ["arena.radius=2", "game.Tmax_over_T0=1"])
    traj = play_episode(p, random_policy(), random_policy(), seed=1, trajectory=True).trajectory
    fig = arena_figure(pd.DataFrame(rows), p, arena_flow(p), traj)
    gids = {a.get_gid() for ax in fig.axes for a in ax.patches}
    assert {"arena-rim", "hard-wall"} <= gids
    assert [ax.get_gid() for ax in fig.axes] == ["panel:a", "panel:b", "panel:c"]


def test_the_arena_studies_expand_and_linked_points_must_differ():
    for name in ("arena", "arena_small"):
        spec = load_spec(name)
        tasks = expand(spec)
        assert len(tasks) == 3 * 6 * spec.replicates and spec.replicates == (3 if name == "arena" else 1)
        geoms = {(t.params.arena.radius, t.params.game.wall) for t in tasks}
        assert geoms == {(1.5, "none"), (2.0, "none"), (3.0, "none"), (5.0, "none"), (0.0, "none"), (0.0, "plane")}
    text = 'name = "x"\n[[linked]]\n"arena.radius" = [2.0, 2.0]\n"game.wall" = ["none", "none"]\n'
    with pytest.raises(HydrotheoryError, match="points of a \\[\\[linked\\]\\] table repeat"):
        parse_spec(text)


def test_swimmers_pressed_against_the_plane_wall_stay_finite():
    """The same substep rule at the plane wall (image separation 2y): a pursuer sliding along it
    moves at a bounded speed (an RK stage across y = 0 used to make swimmers jump)."""
    p = Params().with_overrides(["game.wall=plane", "game.Tmax_over_T0=20"])
    tr = play_episode(p, pure_pursuit_policy(400), random_policy(), seed=2022, episode=8, trajectory=True).trajectory
    assert tr[:, [2, 5]].min() >= 0.5 * p.Rc - 1e-15 and (tr[:, 2] < 0.5 * p.Rc + 1e-9).sum() > 50
    speed = np.hypot(np.diff(tr[:, [1, 4]], axis=0), np.diff(tr[:, [2, 5]], axis=0)) / p.tau
    assert speed.max() < p.pursuer.v + 2 * (p.pursuer.D + p.evader.D) / p.Rc
    assert np.abs(np.diff(tr[:, [3, 6]], axis=0)).max() < 1.0
