r"""Deciding whether two symbolic expressions agree: the one judge of every check.

An identity ``a == b`` is accepted when ``a - b`` vanishes.  The test runs in
two stages:

1. **exact** -- cheap rewrites (``expand``, ``expand_trig``), then a polynomial
   reduction modulo :math:`\cos^2 + \sin^2 = 1`, then ``simplify``, reduce the
   difference to ``0``;
2. **high-precision sampling** -- otherwise the difference is evaluated at
   several random exact rational points with 50 significant digits.  A single
   point where it is not zero *disproves* the identity; when it vanishes at all
   points the identity is accepted and the method is reported as ``"sampled"``.

For angles an identity modulo :math:`2\pi` (or any period) is tested the same
way, requiring the difference to be an integer multiple of the period.

Sampling draws positive values for symbols declared ``positive`` (distances,
speeds), negative for ``negative`` ones, and values in ``(-3, 3)`` otherwise,
with a fixed seed, so a verdict is reproducible.
"""
from dataclasses import dataclass
import random

import mpmath
import sympy as sp

__all__ = ["Verdict", "check_zero", "check_equal", "is_equal", "sample_points"]

_DIGITS = 50
_TOL = mpmath.mpf(10) ** -30
_SAMPLES = 5
_SIMPLIFY_MAX_OPS = 300
_EXACT_MAX_OPS = 1500


@dataclass(frozen=True)
class Verdict:
    """Outcome of an identity check: whether it holds and how this was decided."""

    holds: bool
    method: str  # "exact", "sampled", or "counterexample"

    def __bool__(self):
        return self.holds


def _components(expr):
    if isinstance(expr, (sp.MatrixBase, list, tuple)):
        return [sp.sympify(e) for e in sp.flatten(list(expr))]
    return [sp.sympify(expr)]


def sample_points(symbols, n=_SAMPLES, seed=20220223):
    """``n`` dictionaries mapping each symbol to a random exact rational value."""
    rng = random.Random(seed)
    pts = []
    for _ in range(n):
        pt = {}
        for s in sorted(symbols, key=str):
            q = sp.Rational(rng.randint(200, 3000), 1000)
            if s.is_positive or s.is_nonnegative:
                pt[s] = q
            elif s.is_negative or s.is_nonpositive:
                pt[s] = -q
            else:
                pt[s] = q * rng.choice((-1, 1))
        pts.append(pt)
    return pts


def _trig_polynomial_zero(e):
    """Exact test for rational expressions in ``sin``/``cos`` of symbols.

    After ``expand_trig`` the numerator is a polynomial in ``c_k = cos(a_k)``,
    ``s_k = sin(a_k)`` (and other atoms); it vanishes identically iff its
    remainder modulo the ideal ``{c_k^2 + s_k^2 - 1}`` does.
    """
    num = sp.numer(sp.together(sp.expand_trig(e)))
    angles = {a.args[0] for a in num.atoms(sp.sin, sp.cos)}
    if not all(a.is_Symbol for a in angles):
        return False
    gens, rels, subs = [], [], {}
    for k, a in enumerate(sorted(angles, key=str)):
        c, s = sp.Dummy(f"c{k}"), sp.Dummy(f"s{k}")
        subs.update({sp.cos(a): c, sp.sin(a): s})
        gens += [c, s]
        rels.append(c**2 + s**2 - 1)
    poly = sp.expand(num.subs(subs))
    if poly == 0 or not rels or not poly.is_polynomial(*gens):
        return poly == 0
    others = sorted(poly.free_symbols - set(gens), key=str)
    _, rem = sp.reduced(poly, rels, *gens, *others)
    return sp.expand(rem) == 0


def _exactly_multiple(d, period):
    """True if ``d`` reduces exactly to 0 (or an integer multiple of ``period``)."""
    q = d if period is None else d / period
    for rewrite in (sp.expand, lambda e: sp.expand(sp.expand_trig(e))):
        r = rewrite(q)
        if r == 0 or (period is not None and r.is_integer):
            return True
    if period is None and _trig_polynomial_zero(d):
        return True
    if sp.count_ops(q) <= _SIMPLIFY_MAX_OPS:  # simplify is slow on large expressions
        r = sp.simplify(q)
        return r == 0 or (period is not None and bool(r.is_integer))
    return False


def _sampled_multiple(d, period, points):
    """Evaluate with mpmath at 50 digits: is ``d`` a multiple of ``period`` (or 0) everywhere?"""
    syms = sorted(d.free_symbols, key=str)
    f = sp.lambdify(syms, d if period is None else d / period, "mpmath")
    with mpmath.workdps(_DIGITS):
        for pt in points:
            val = mpmath.mpmathify(f(*(mpmath.mpf(pt[s].p) / pt[s].q for s in syms)))
            if isinstance(val, mpmath.mpc) and abs(val.imag) > _TOL:
                return False
            val = mpmath.re(val)
            off = val if period is None else val - mpmath.nint(val)
            if not mpmath.isfinite(val) or abs(off) > _TOL:
                return False
    return True


def check_zero(expr, period=None, exact=True):
    """Verdict on ``expr == 0`` (modulo ``period`` when given), componentwise.

    ``exact=False`` (or expressions too large to rewrite quickly) skips the exact
    stage after the sampling has confirmed the identity.
    """
    comps = [sp.sympify(c).doit() for c in _components(expr)]
    if all(c == 0 for c in comps):
        return Verdict(True, "exact")
    points = sample_points(set().union(*(c.free_symbols for c in comps)))
    if not all(_sampled_multiple(c, period, points) for c in comps):
        return Verdict(False, "counterexample")
    exact = exact and sum(sp.count_ops(c) for c in comps) <= _EXACT_MAX_OPS
    if exact and all(_exactly_multiple(c, period) for c in comps):
        return Verdict(True, "exact")
    return Verdict(True, "sampled")


def check_equal(a, b, period=None, exact=True):
    """Verdict on ``a == b`` componentwise (modulo ``period`` when given)."""
    ca, cb = _components(a), _components(b)
    if len(ca) != len(cb):
        return Verdict(False, "counterexample")
    return check_zero([x - y for x, y in zip(ca, cb)], period, exact)


def is_equal(a, b, period=None, exact=True):
    """``bool`` shortcut of :func:`check_equal`."""
    return check_equal(a, b, period, exact).holds
