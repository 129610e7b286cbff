r"""A no-slip circular arena: the flow of a point force and of the force dipole inside a circle.

The fluid fills the disc :math:`|\mathbf x| < a` (:math:`a = R_a`, the arena radius, centred at
the origin) and sticks to its rim.  Plane Stokes flow is written with two Goursat functions
:math:`\varphi, \psi` analytic in the fluid (N. I. Muskhelishvili, *Some basic problems of the
mathematical theory of elasticity*, 1953, Sec. 32-41; for Stokes flow W. E. Langlois, *Slow
viscous flow*, 1964, Ch. VI), with :math:`z = x + iy` and :math:`U = u_x + iu_y`,

.. math::

    U = \varphi(z) - z\,\overline{\varphi'(z)} - \overline{\psi(z)},
    \qquad p = -4\mu\,\mathrm{Re}\,\varphi'(z),

which is divergence-free and solves :math:`\mu\Delta\mathbf u = \nabla p` for any analytic pair
(:func:`stokes_residuals` checks both).  The Stokeslet of Eq. (A3) (without its prefactor, as in
:mod:`hydrotheory.symbolic.wall`) at :math:`z_0` with force :math:`f = F_x + iF_y` is
:math:`\varphi_0 = -\tfrac f2\log(z - z_0) + \tfrac f2`,
:math:`\psi_0 = \tfrac{\bar f}2\log(z - z_0) + \tfrac f2\,\bar z_0/(z - z_0)`.

**Circle theorem.**  On :math:`|z| = a`, :math:`\bar z = a^2/z`, so the no-slip condition
:math:`U = 0`, conjugated, reads :math:`\psi(z) = \tilde\varphi(a^2/z) - (a^2/z)\varphi'(z)` with
:math:`\tilde\varphi(w) = \overline{\varphi(\bar w)}`: the interior form of the circle theorem
for plane Stokes flow (A. Avudainayagam and B. Jothiram, "A circle theorem for plane Stokes
flows", Q. J. Mech. Appl. Math. 40, 1987).  Continued into the disc, this defines :math:`\psi`
once :math:`\varphi = \varphi_0 + \varphi_1` is chosen so that the right-hand side minus
:math:`\psi_0` keeps no singularity inside (at :math:`z_0` and at the centre).  The logarithms
are removed by :math:`\tfrac f2\log(1 - \bar z_0 z/a^2)`, the poles by a pole at the inverse
point :math:`z_0^* = a^2/\bar z_0` and a rigid rotation; dropping what cancels (constants and
real multiples of :math:`z` in :math:`\varphi_1` change nothing), the image functions are

.. math::

    \varphi_1 = \tfrac f2\log\Big(1 - \frac{\bar z_0 z}{a^2}\Big)
        - \frac{\bar f}{2}\,\frac{(a^2 - |z_0|^2)\,z^2}{a^2\,(a^2 - \bar z_0 z)},

    \psi_1 = -\tfrac{\bar f}2\log(a^2 - \bar z_0 z) + \tfrac f2\,\frac{\bar z_0^2}{a^2 - \bar z_0 z}
        + \tfrac{\bar f}2\,\frac{(a^2 - |z_0|^2)(2a^2 - \bar z_0 z)}{(a^2 - \bar z_0 z)^2}
        + \tfrac{\bar f}2 ,

singular only at the inverse point, outside the arena (the Kelvin images of the source), and
regular at :math:`z_0 = 0`.  The force dipole of Appendix A is the derivative of the Stokeslet
along the swimmer's axis with respect to the source position (Eq. A4 with the images),
:math:`(\mathbf n\cdot\nabla_0) = n\,\partial_{z_0} + \bar n\,\partial_{\bar z_0}` with
:math:`n = e^{i\theta}`, normalised so that its free-space part is Eq. (A5), as for the plane
wall.  Expressions are kept in :math:`z, \bar z, z_0, \bar z_0, n, \bar n` as independent symbols
(Wirtinger calculus: :math:`\partial_x = \partial_z + \partial_{\bar z}`,
:math:`\partial_y = i(\partial_z - \partial_{\bar z})`); conjugation swaps each pair.  The image
part is what the compiled kernel of :mod:`hydrotheory.physics.arena_images` evaluates in complex
arithmetic (full field = free-space field + image field).

Checks (:func:`checks` and :func:`exact_checks`, listed by ``hydrotheory verify``): the
Stokeslet's velocity vanishes on the circle identically and the dipole's at sampled points,
Stokes' equations hold inside (symbolically for the images, numerically for the whole dipole
field), and for a source at a fixed distance h from the rim the image field tends to that of the
plane wall (:mod:`hydrotheory.symbolic.wall`) as the radius grows, the gap falling as h/a.
"""
import math
import random
from functools import lru_cache

import mpmath
import sympy as sp

from hydrotheory.symbolic import emitter, wall
from hydrotheory.symbolic.dipole import D, dipole_velocity, heading
from hydrotheory.symbolic.flow import X, Y

__all__ = ["A", "Z", "ZB", "Z0", "ZB0", "N", "NB", "conj", "goursat_images", "stokeslet_images",
           "stokeslet_free", "dipole_normalisation", "dipole_images", "kernel_expressions", "kernel_source",
           "no_slip_residual", "stokes_residuals", "exact_checks", "checks"]

A = sp.Symbol("a", positive=True)
Z, ZB, Z0, ZB0 = sp.symbols("z zb z0 zb0")
N, NB = sp.symbols("n nb")                         # e^{i theta} and its conjugate
_F, _FB = sp.symbols("f fb")                       # the point force F_x + i F_y and its conjugate
_PAIRS = ((Z, ZB), (Z0, ZB0), (N, NB), (_F, _FB))


def conj(expr):
    """Complex conjugate: swap every symbol with its conjugate partner and I with -I (a, D are real)."""
    swap = {s: t for p, q in _PAIRS for s, t in ((p, q), (q, p))}
    return expr.subs(swap, simultaneous=True).subs(sp.I, -sp.I)


def goursat_images(f=_F, fb=_FB, z=Z, z0=Z0, zb0=ZB0, a=A):
    """(phi_1, psi_1) of the images of the force f at z0 inside |z| < a (module docstring)."""
    w, m = a**2 - zb0 * z, a**2 - z0 * zb0
    phi = f / 2 * sp.log(1 - zb0 * z / a**2) - fb / 2 * m * z**2 / (a**2 * w)
    psi = -fb / 2 * sp.log(w) + f / 2 * zb0**2 / w + fb / 2 * m * (2 * a**2 - zb0 * z) / w**2 + fb / 2
    return phi, psi


def _velocity(phi, psi):
    """U = phi(z) - z conj(phi'(z)) - conj(psi(z)) of Goursat functions of z."""
    return phi - Z * conj(sp.diff(phi, Z)) - conj(psi)


def stokeslet_images(f=_F, fb=_FB):
    """U = u_x + i u_y of the images of the force f at z0 (a function of z, zb, z0, zb0)."""
    return _velocity(*goursat_images(f, fb))


def stokeslet_free(f=_F, fb=_FB):
    """U of the free-space Stokeslet, G(x - x0) F of :func:`hydrotheory.symbolic.wall.stokeslet`."""
    return (-f / 2 * (sp.log(Z - Z0) + sp.log(ZB - ZB0)) + f / 2
            + fb / 2 * (Z - Z0) / (ZB - ZB0))


@lru_cache(maxsize=None)
def dipole_normalisation():
    """kappa with kappa (n . grad_x0) G(x - x0) n = Eq. (A5) for a dipole of strength D at x0."""
    x0, y0, th = sp.symbols("x_0 y_0 theta_0", real=True)
    n = heading(th)
    free = wall.stokeslet(X - x0, Y - y0) * n
    ddir = free.diff(x0) * n[0] + free.diff(y0) * n[1]
    target = dipole_velocity(D, th, X - x0, Y - y0)
    point = {X: sp.Rational(7, 5), Y: sp.Rational(2, 3), x0: sp.Rational(1, 4), y0: sp.Rational(1, 2),
             th: sp.Rational(1, 3)}
    return sp.nsimplify(sp.simplify(target[0].subs(point) / ddir[0].subs(point)) / D) * D


def _dipole_of(U):
    """kappa (n d_z0 + nb d_zb0) U with the force along the heading (f = n)."""
    d = N * sp.diff(U, Z0) + NB * sp.diff(U, ZB0)
    return dipole_normalisation() * d.subs({_F: N, _FB: NB}, simultaneous=True)


@lru_cache(maxsize=None)
def dipole_images():
    """U of the dipole's images: the arena-induced flow, regular inside the arena."""
    return sp.simplify(_dipole_of(stokeslet_images()))


@lru_cache(maxsize=None)
def _dipole_free():
    return _dipole_of(stokeslet_free())


def kernel_expressions():
    """U, dU/dx, dU/dy of :func:`dipole_images` (complex, in z, zb, z0, zb0, n, nb, D, a): what the
    kernel of :mod:`hydrotheory.physics.arena_images` evaluates; u_x = Re U, u_y = Im U,
    g_xx = Re dU/dx, g_yx = Im dU/dx, g_xy = Re dU/dy, g_yy = Im dU/dy."""
    U = dipole_images()
    dU = sp.diff(U, Z), sp.diff(U, ZB)
    return [U, dU[0] + dU[1], sp.I * (dU[0] - dU[1])], (Z, ZB, Z0, ZB0, N, NB, D, A)


def kernel_source() -> str:
    """Source of :mod:`hydrotheory.physics.arena_images`, generated from :func:`kernel_expressions`
    by the one emitter (:mod:`hydrotheory.symbolic.emitter`), in complex arithmetic."""
    exprs, _ = kernel_expressions()
    return emitter.kernel_source(emitter.KernelSpec(
        doc="""Flow of the images of a force dipole inside the no-slip circle |x| = a: generated, do not edit.

Written by :func:`hydrotheory.symbolic.arena.kernel_source` from the sympy derivation of
:mod:`hydrotheory.symbolic.arena` (complex Goursat functions, evaluated in complex arithmetic);
``tests/test_arena.py`` checks that this file is what the derivation generates and compares the
kernel with the lambdified expressions.
""",
        imports="from cmath import log  # noqa: F401  (used by the generated code, if at all)",
        name="arena_image_flow", signature="x, y, x_0, y_0, nx, ny, D, a",
        summary="(u_x, u_y, g_xx, g_xy, g_yx, g_yy) at (x, y) of the images of the dipole (x0, y0, nx, ny, D) "
                "in the arena a.",
        exprs=exprs,
        preamble=("    z, zb = complex(x, y), complex(x, -y)",
                  "    z0, zb0 = complex(x_0, y_0), complex(x_0, -y_0)",
                  "    n, nb = complex(nx, ny), complex(nx, -ny)"),
        outputs=("U", "Ux", "Uy"), returns="    return U.real, U.imag, Ux.real, Uy.real, Ux.imag, Uy.imag"))


@lru_cache(maxsize=None)
def no_slip_residual():
    """The Stokeslet's whole velocity (free + images) on the circle, zb = a^2/z, simplified: 0 when it holds."""
    U = (stokeslet_free() + stokeslet_images()).subs(ZB, A**2 / Z)
    U = U.replace(lambda e: isinstance(e, sp.log), lambda L: _split_log(L.args[0]))
    return sp.simplify(sp.expand_log(U, force=True))


def _split_log(arg):
    """log of a rational function as the sum of the logs of its factors (branches aside: U is single-valued)."""
    n, d = sp.fraction(sp.together(arg))
    out = 0
    for part, sign in ((n, 1), (d, -1)):
        c, factors = sp.factor_list(part)
        out += sign * (sp.log(c) + sum(k * sp.log(b) for b, k in factors))
    return out


@lru_cache(maxsize=None)
def stokes_residuals():
    """(div u, mu Lap U - grad p) of the Stokeslet's images with p = -2 mu (phi' + conj phi'), simplified.

    With d_z = (d_x - i d_y)/2: div u = 2 Re d_z U, Lap = 4 d_z d_zb, grad p = p_x + i p_y = 2 d_zb p."""
    mu = sp.Symbol("mu", positive=True)
    phi, _ = goursat_images()
    U = stokeslet_images()
    dz = sp.diff(U, Z)
    p = -2 * mu * (sp.diff(phi, Z) + conj(sp.diff(phi, Z)))
    div = sp.simplify(dz + conj(dz))
    stokes = sp.simplify(4 * mu * sp.diff(U, Z, ZB) - 2 * sp.diff(p, ZB))
    return div, stokes


def exact_checks():
    """{name: True/False}: the symbolic statements (no slip on the circle, Stokes inside)."""
    div, stokes = stokes_residuals()
    return {"no slip on the circle (Stokeslet, exact)": no_slip_residual() == 0,
            "Stokes equations inside (images, exact)": div == 0 and stokes == 0}


def _complex_of(expr):
    """Lambdify a complex expression of (z, zb, z0, zb0, n, nb, D, a) as a function of real (x, y, x0, y0, theta, D, a)."""
    f = sp.lambdify((Z, ZB, Z0, ZB0, N, NB, D, A), expr, "mpmath")

    def g(x, y, x0, y0, th, Dv, a):
        z, z0, n = mpmath.mpc(x, y), mpmath.mpc(x0, y0), mpmath.expj(th)
        return f(z, z.conjugate(), z0, z0.conjugate(), n, n.conjugate(), Dv, a)
    return g


def checks(samples=100, seed=3):
    """Numerical checks of the dipole at random configurations (mpmath): no slip on the circle,
    div u = 0 and a harmonic vorticity inside (whole field, free + images), and the large-radius
    limit: a source at distance h from the rim, a point near it, radii 1e3 h and 1e4 h, the image
    field against the plane wall's (:func:`hydrotheory.symbolic.wall.image_part`); the gap must be
    O(h/a), so its residual is the gap at 1e4 h plus the deviation of the tenfold fall from 10.
    Returns {name: worst residual relative to the free-space dipole's size D/r}."""
    rnd = random.Random(seed)
    img, free = dipole_images(), _dipole_free()
    U = img + free
    dz = sp.diff(U, Z)
    f_U, f_img = _complex_of(U), _complex_of(img)
    f_div = _complex_of(dz + conj(dz))                      # div u = 2 Re d_z U
    f_lapw = _complex_of(4 * sp.diff((dz - conj(dz)) / sp.I, Z, ZB))   # Lap omega, omega = 2 Im d_z U
    f_wall = sp.lambdify((X, Y, wall.X0, wall.H, wall.THETA0, D), list(wall.image_part()), "mpmath")
    names = ("no slip on the circle", "incompressible", "harmonic vorticity", "plane wall as a -> inf")
    worst = dict.fromkeys(names, 0.0)
    for _ in range(samples):
        a = rnd.uniform(0.5, 3.0)
        r0, al, th = a * rnd.uniform(0.0, 0.95), rnd.uniform(-3.2, 3.2), rnd.uniform(-3.2, 3.2)
        x0, y0 = r0 * math.cos(al), r0 * math.sin(al)
        s = rnd.uniform(-3.2, 3.2)
        xw, yw = a * math.cos(s), a * math.sin(s)
        scale = 1 / abs(complex(xw - x0, yw - y0))
        worst[names[0]] = max(worst[names[0]], float(abs(f_U(xw, yw, x0, y0, th, 1, a))) / scale)
        rr = a * rnd.uniform(0.0, 0.99) ** 0.5
        xi, yi = rr * math.cos(s + 1), rr * math.sin(s + 1)
        r = abs(complex(xi - x0, yi - y0))
        if r > 0.05:
            worst[names[1]] = max(worst[names[1]], float(abs(f_div(xi, yi, x0, y0, th, 1, a))) * r**2)
            worst[names[2]] = max(worst[names[2]], float(abs(f_lapw(xi, yi, x0, y0, th, 1, a))) * r**4)
        # the rim near (0, -a) is the wall y' = y + a = 0: a source at height h, a point near it
        h, dx, dy = rnd.uniform(0.2, 1.0), rnd.uniform(-0.5, 0.5), rnd.uniform(-0.15, 0.5)
        ref = f_wall(dx, h + dy, 0, h, th, 1)
        gaps = []
        for big in (1e3, 1e4):
            got = f_img(dx, -big + h + dy, 0, -big + h, th, 1, big)
            gaps.append(max(abs(got.real - ref[0]), abs(got.imag - ref[1])) * h)
        worst[names[3]] = max(worst[names[3]], float(gaps[1]) + abs(float(gaps[0] / gaps[1]) - 10.0) / 10.0)
    return {k: float(v) for k, v in worst.items()}
