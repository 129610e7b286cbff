r"""A no-slip plane wall: the image system of a point force and of the force dipole (2D Blake).

The fluid fills :math:`y > 0` above a no-slip wall :math:`y = 0`.  A point force at
:math:`\mathbf x_0 = (x_0, h)` has, at the mirror point :math:`\mathbf x_0^* = (x_0, -h)`, an
image system made of an opposite Stokeslet, a Stokes doublet and a source dipole -- the
two-dimensional analogue of Blake's solution (J. R. Blake, Proc. Camb. Phil. Soc. 70, 303, 1971).
Here the coefficients are not copied but *solved for* (:func:`solve_image_coefficients`): the
velocity on the wall, a rational function of x plus logarithms, must vanish identically, which
gives a linear system for the unknown strengths of the candidate singularities at
:math:`\mathbf x_0^*` (Stokeslets, their first derivatives, source dipoles).  With
:math:`\mathsf G` the Stokeslet of Eq. (A3) without its prefactor and
:math:`\mathbf R = \mathbf x - \mathbf x_0^*`, the solution is

.. math::

    \mathbf u = \mathsf G(\mathbf x - \mathbf x_0)\mathbf F - \mathsf G(\mathbf R)\mathbf F
      - 2h\,\big(F_x\,\partial_x \mathsf G_{\cdot y} + F_y\,\partial_x \mathsf G_{\cdot x}\big)(\mathbf R)
      + 2h^2\,\big(F_x \nabla\tfrac{R_x}{R^2} - F_y \nabla\tfrac{R_y}{R^2}\big).

The force dipole of Appendix A is the derivative of this field along the swimmer's axis with
respect to the source position (Eq. A4 with the images): :func:`dipole_with_images`, normalised
so that its free-space part is Eq. (A5).  The source dipole of a squirmer
(:func:`hydrotheory.symbolic.swimmers.source_dipole`) is the Laplacian, with respect to the
source position, of the Stokeslet along the swimmer's axis (times -D/2); the Laplacian in x_0
keeps the velocity zero on the wall for every x_0 and Stokes' equations in x, so the same
operator on the wall Stokeslet gives its image system: :func:`source_dipole_with_images`.  Checks (:func:`checks`, listed by ``hydrotheory
verify``): the velocity vanishes on the wall, the flow is incompressible and its vorticity
harmonic in the fluid (so Stokes' equations hold with a pressure), and far from the wall the
images fade.
"""
from functools import lru_cache

import sympy as sp

from hydrotheory.symbolic import emitter
from hydrotheory.symbolic.dipole import D, dipole_velocity, heading
from hydrotheory.symbolic.flow import X, Y, divergence, laplacian, vorticity
from hydrotheory.symbolic.swimmers import source_dipole

__all__ = ["H", "X0", "THETA0", "stokeslet", "image_basis", "solve_image_coefficients", "wall_stokeslet",
           "dipole_with_images", "image_part", "source_dipole_with_images", "source_image_part",
           "source_kernel_expressions", "source_kernel_source", "checks"]

H = sp.Symbol("h", positive=True)
X0 = sp.Symbol("x_0", real=True)
THETA0 = sp.Symbol("theta_0", real=True)


def stokeslet(dx, dy):
    """G_ij of Eq. (A3) without 1/(4 pi nu) and with the reference length 1."""
    r2 = dx**2 + dy**2
    xs = (dx, dy)
    return sp.Matrix(2, 2, lambda i, j: -sp.KroneckerDelta(i, j) * sp.log(r2) / 2 + xs[i] * xs[j] / r2)


def image_basis(x0=X0, h=H):
    """Candidate singularities at the mirror point: Stokeslets, their derivatives, source dipoles."""
    Rx, Ry = X - x0, Y + h
    G = stokeslet(Rx, Ry)
    basis = {f"stokeslet_{a}": G[:, j] for j, a in enumerate("xy")}
    for j, a in enumerate("xy"):
        for k, b in enumerate("xy"):
            basis[f"d{b}_stokeslet_{a}"] = G[:, j].diff((X, Y)[k])
    for k, (a, Rk) in enumerate(zip("xy", (Rx, Ry))):
        phi = Rk / (Rx**2 + Ry**2)
        basis[f"source_dipole_{a}"] = sp.Matrix([phi.diff(X), phi.diff(Y)])
    return basis


def _wall_equations(u):
    eqs = []
    for comp in u.subs(Y, 0):
        num = sp.expand(sp.numer(sp.together(sp.expand_log(comp, force=True))))
        logs = num.atoms(sp.log)
        for L in logs:
            eqs += sp.Poly(num.coeff(L), X).coeffs()
        eqs += sp.Poly(sp.expand(num.subs({L: 0 for L in logs})), X).coeffs()
    return eqs


@lru_cache(maxsize=None)
def solve_image_coefficients():
    """{force direction: {singularity: strength}} making the velocity vanish on y = 0 (x_0 = 0).

    The combination ``d_x G_.x + d_y G_.y`` vanishes identically (the Stokeslet is divergence-free in
    its second index), so its free coefficient is set to zero.
    """
    basis = image_basis(0, H)
    names = list(basis)
    out = {}
    for a, Fv in (("x", sp.Matrix([1, 0])), ("y", sp.Matrix([0, 1]))):
        c = sp.symbols(f"c_{a}_0:{len(names)}")
        u = stokeslet(X, Y - H) * Fv + sum((ci * basis[n] for ci, n in zip(c, names)), sp.zeros(2, 1))
        (sol,) = sp.solve(_wall_equations(u), c, dict=True)
        free = {ci: 0 for ci in c if ci not in sol}
        out[a] = {n: sp.simplify(sol.get(ci, ci).subs(free)) for ci, n in zip(c, names)}
    return out


def wall_stokeslet(Fx, Fy, x0=X0, h=H, images_only=False):
    """Velocity of the force (Fx, Fy) at (x0, h) above the wall, images included (or images only)."""
    coeffs = solve_image_coefficients()
    basis = image_basis(x0, h)
    u = sp.zeros(2, 1) if images_only else stokeslet(X - x0, Y - h) * sp.Matrix([Fx, Fy])
    for a, Fa in (("x", Fx), ("y", Fy)):
        for name, c in coeffs[a].items():
            if c != 0:
                u += Fa * c * basis[name]
    return u


def _normalisation():
    """kappa with kappa (n . grad_x0) G(x - x0) n = Eq. (A5) for a dipole of strength D at x0."""
    n = heading(THETA0)
    free = stokeslet(X - X0, Y - H) * n
    ddir = free.diff(X0) * n[0] + free.diff(H) * n[1]
    target = dipole_velocity(D, THETA0, X - X0, Y - H)
    point = {X: sp.Rational(7, 5), Y: sp.Rational(2, 3), X0: sp.Rational(1, 4), H: sp.Rational(1, 2),
             THETA0: sp.Rational(1, 3)}
    return sp.nsimplify(sp.simplify(target[0].subs(point) / ddir[0].subs(point)) / D) * D


def dipole_with_images(x0=X0, h=H, theta=THETA0, strength=D, images_only=False):
    """Velocity of the force dipole at (x0, h) with heading theta above the wall (free part = Eq. A5)."""
    n = heading(THETA0)
    u = wall_stokeslet(n[0], n[1], X0, H, images_only)
    du = u.diff(X0) * n[0] + u.diff(H) * n[1]
    kappa = _normalisation().subs(D, strength)
    return (kappa * du).subs({X0: x0, H: h, THETA0: theta}, simultaneous=True)


def image_part(x0=X0, h=H, theta=THETA0, strength=D):
    """The dipole's wall-induced flow, from the image singularities alone: regular at the swimmer."""
    return dipole_with_images(x0, h, theta, strength, images_only=True)


def kernel_expressions():
    """(u_x, u_y, g_xx, g_xy, g_yx, g_yy) of :func:`image_part` at (x, y) for a dipole at (x0, h)
    with heading vector (nx, ny): what the compiled kernel of :mod:`hydrotheory.physics.wall_images`
    evaluates.  Returns the expressions and their arguments (x, y, x0, h, nx, ny, D)."""
    nx, ny = sp.symbols("nx ny", real=True)
    u = image_part().subs({sp.cos(THETA0): nx, sp.sin(THETA0): ny})
    exprs = [u[0], u[1], u[0].diff(X), u[0].diff(Y), u[1].diff(X), u[1].diff(Y)]
    return exprs, (X, Y, X0, H, nx, ny, D)


def _wall_kernel_source(name: str, singularity: str, writer: str, test: str, exprs, args) -> str:
    """The generated module of the wall's image kernel ``name`` for ``singularity`` (the one emitter,
    :mod:`hydrotheory.symbolic.emitter`)."""
    return emitter.kernel_source(emitter.KernelSpec(
        doc=f"""Flow of the images of a {singularity} above the no-slip wall y = 0: generated, do not edit.

Written by :func:`hydrotheory.symbolic.wall.{writer}` from the sympy derivation of
:mod:`hydrotheory.symbolic.wall`; ``tests/{test}`` checks that this file is what the
derivation generates and compares the kernel with the lambdified expressions.
""",
        imports="from math import log, sqrt  # noqa: F401  (used by the generated code, if at all)",
        name=name, signature=", ".join(str(a) for a in args),
        summary=f"(u_x, u_y, g_xx, g_xy, g_yx, g_yy) at (x, y) of the images of the "
                f"{singularity.removeprefix('force ')} (x0, h, nx, ny, D).",
        exprs=exprs))


def kernel_source() -> str:
    """Source of :mod:`hydrotheory.physics.wall_images`, generated from :func:`kernel_expressions`."""
    return _wall_kernel_source("wall_image_flow", "force dipole", "kernel_source", "test_wall.py", *kernel_expressions())


def _laplacian_normalisation():
    """kappa with kappa Lap_x0 G(x - x0) n = the source dipole of strength D at x0."""
    n = heading(THETA0)
    free = stokeslet(X - X0, Y - H) * n
    lap = free.diff(X0, 2) + free.diff(H, 2)
    target = source_dipole(D)(THETA0).subs({X: X - X0, Y: Y - H}, simultaneous=True)
    point = {X: sp.Rational(7, 5), Y: sp.Rational(2, 3), X0: sp.Rational(1, 4), H: sp.Rational(1, 2),
             THETA0: sp.Rational(1, 3)}
    return sp.nsimplify(sp.simplify(target[0].subs(point) / lap[0].subs(point)) / D) * D


def source_dipole_with_images(x0=X0, h=H, theta=THETA0, strength=D, images_only=False):
    """Velocity of the source dipole at (x0, h) with heading theta above the wall (free part: the
    field of :func:`hydrotheory.symbolic.swimmers.source_dipole`)."""
    n = heading(THETA0)
    u = wall_stokeslet(n[0], n[1], X0, H, images_only)
    lap = u.diff(X0, 2) + u.diff(H, 2)
    kappa = _laplacian_normalisation().subs(D, strength)
    return (kappa * lap).subs({X0: x0, H: h, THETA0: theta}, simultaneous=True)


def source_image_part(x0=X0, h=H, theta=THETA0, strength=D):
    """The source dipole's wall-induced flow, from the image singularities alone."""
    return source_dipole_with_images(x0, h, theta, strength, images_only=True)


def source_kernel_expressions():
    """:func:`kernel_expressions` for the source dipole's images (:func:`source_image_part`)."""
    nx, ny = sp.symbols("nx ny", real=True)
    u = sp.expand_trig(source_image_part()).subs({sp.cos(THETA0): nx, sp.sin(THETA0): ny})
    exprs = [u[0], u[1], u[0].diff(X), u[0].diff(Y), u[1].diff(X), u[1].diff(Y)]
    return exprs, (X, Y, X0, H, nx, ny, D)


def source_kernel_source() -> str:
    """Source of :mod:`hydrotheory.physics.wall_source_images`, generated from
    :func:`source_kernel_expressions`."""
    return _wall_kernel_source("wall_source_image_flow", "source dipole", "source_kernel_source",
                               "test_flow_models.py", *source_kernel_expressions())


def checks(samples=200, seed=3, source=False):
    """Numerical checks at random points: no slip on the wall, div u = 0 and a harmonic vorticity
    in the fluid, the image flow fading away from the wall as 1/h (the force dipole's images;
    the source dipole's, with ``source``, fade as 1/h^2).  Returns {name: worst residual relative
    to the free-space field's size, D/r for the force dipole and D/r^2 for the source dipole}."""
    import random

    rnd = random.Random(seed)
    u = source_dipole_with_images() if source else dipole_with_images()
    args = (X, Y, X0, H, THETA0, D)
    f_u = sp.lambdify(args, list(u), "mpmath")
    f_div = sp.lambdify(args, divergence(u), "mpmath")
    f_lap = sp.lambdify(args, laplacian(vorticity(u)), "mpmath")
    f_img = sp.lambdify(args, list(source_image_part() if source else image_part()), "mpmath")
    power, fade = (2, 4.0) if source else (1, 2.0)
    fades = "images fade as 1/h^2" if source else "images fade as 1/h"
    worst = dict.fromkeys(("no slip on y = 0", "incompressible", "harmonic vorticity", fades), 0.0)
    for _ in range(samples):
        x0, h, th = rnd.uniform(-1, 1), rnd.uniform(0.2, 1.5), rnd.uniform(-3, 3)
        xw = rnd.uniform(-3, 3)
        scale = 1 / abs(complex(xw - x0, h)) ** power
        worst["no slip on y = 0"] = max(worst["no slip on y = 0"], *(abs(c) / scale for c in f_u(xw, 0, x0, h, th, 1)))
        xi, yi = rnd.uniform(-3, 3), rnd.uniform(0.05, 3)
        r = abs(complex(xi - x0, yi - h))
        if r < 0.05:
            continue
        worst["incompressible"] = max(worst["incompressible"], abs(f_div(xi, yi, x0, h, th, 1)) * r**(1 + power))
        worst["harmonic vorticity"] = max(worst["harmonic vorticity"],
                                          abs(f_lap(xi, yi, x0, h, th, 1)) * r**(3 + power))
        near, far = (max(abs(c) for c in f_img(x0 + 0.3, hh + 0.2, x0, hh, th, 1)) for hh in (1e4, 2e4))
        worst[fades] = max(worst[fades], abs(float(near / far) - fade))
    return {k: float(v) for k, v in worst.items()}
