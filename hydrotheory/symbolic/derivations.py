r"""Checks of the derivations that go beyond the paper: the walls and Jeffery's rotation.

:mod:`~hydrotheory.symbolic.audit` judges the paper's printed equations; the flows this package
adds (a no-slip plane wall, :mod:`~hydrotheory.symbolic.wall`; a no-slip circular arena,
:mod:`~hydrotheory.symbolic.arena`; the strain rotation of an elongated swimmer,
:mod:`~hydrotheory.symbolic.jeffery`) are derived here and have no printed equation to compare
with.  Each check is a property of the derived flow -- exact (sympy simplifies the residual to
zero) or numerical (the worst residual at random points, 30 digits, against a tolerance) --
and :func:`run_derivation_checks` reports its status: ``holds`` or ``fails``.
``hydrotheory verify`` lists them under the equation audit.
"""
from dataclasses import dataclass

import mpmath
import sympy as sp

from hydrotheory.symbolic import arena, jeffery, wall
from hydrotheory.symbolic.flow import X, Y, vorticity

__all__ = ["DerivationCheck", "run_derivation_checks", "render_derivations", "HOLDS", "FAILS"]

HOLDS, FAILS = "holds", "fails"


@dataclass(frozen=True)
class DerivationCheck:
    derivation: str          # "plane wall (symbolic.wall)", ...
    check: str               # what is checked
    status: str              # holds / fails
    residual: str            # "exact" or the worst numerical residual and its tolerance

    def as_dict(self) -> dict:
        return {"derivation": self.derivation, "check": self.check, "status": self.status,
                "residual": self.residual}


def _exact(derivation, check, ok):
    return DerivationCheck(derivation, check, HOLDS if ok else FAILS, "exact")


def _numerical(derivation, results, tolerances):
    return [DerivationCheck(derivation, name, HOLDS if results[name] < tol else FAILS,
                            f"{results[name]:.1e} (< {tol:g})") for name, tol in tolerances.items()]


def _jeffery_checks():
    th, B = sp.symbols("theta B", real=True)
    a, b, c, d, e = sp.symbols("a b c d e", real=True)
    u = sp.Matrix([a * X + b * Y, c * X + d * Y])
    rate = jeffery.heading_rate_from_director(u, th, B)
    name = "Jeffery rotation (symbolic.jeffery)"
    strain = sp.Matrix([e * X, -e * Y])
    return [_exact(name, "director equation gives omega/2 + B n_perp.E n (any linear flow)",
                   sp.simplify(rate - (vorticity(u) / 2 + B * jeffery.jeffery_rate(u, th))) == 0),
            _exact(name, "a disc (B = 0) ignores a pure strain",
                   sp.simplify(jeffery.heading_rate_from_director(strain, th, 0)) == 0)]


def _wall_checks(samples):
    name = "plane wall (symbolic.wall)"
    c = wall.solve_image_coefficients()
    h = wall.H
    blake = (c["x"]["stokeslet_x"] == -1 and c["y"]["stokeslet_y"] == -1 and c["x"]["dx_stokeslet_y"] == -2 * h
             and c["x"]["source_dipole_x"] == 2 * h**2 and c["y"]["source_dipole_y"] == -2 * h**2)
    out = [_exact(name, "image strengths solved from no slip are Blake's (2D)", blake)]
    return out + _numerical(name, wall.checks(samples=samples),
                            {"no slip on y = 0": 1e-12, "incompressible": 1e-12, "harmonic vorticity": 1e-10,
                             "images fade as 1/h": 1e-3})


def _arena_checks(samples):
    name = "circular arena (symbolic.arena)"
    out = [_exact(name, k, v) for k, v in arena.exact_checks().items()]
    return out + _numerical(name, arena.checks(samples=samples),
                            {"no slip on the circle": 1e-12, "incompressible": 1e-12, "harmonic vorticity": 1e-10,
                             "plane wall as a -> inf": 1e-2})


def run_derivation_checks(samples: int = 20, only=None) -> list[DerivationCheck]:
    """Every check (or those of the derivations named in ``only``: "wall", "arena", "jeffery"),
    numerical ones at ``samples`` random configurations with 30 significant digits."""
    parts = {"jeffery": _jeffery_checks, "wall": lambda: _wall_checks(samples),
             "arena": lambda: _arena_checks(samples)}
    out = []
    with mpmath.workdps(30):
        for key, build in parts.items():
            if only is None or key in only:
                out += build()
    return out


def render_derivations(checks) -> str:
    """Plain-text table for the terminal."""
    rows = [("Derivation", "Status", "Check", "Residual")] + [(c.derivation, c.status, c.check, c.residual)
                                                           for c in checks]
    widths = [max(len(r[i]) for r in rows) for i in range(3)]
    return "\n".join(f"{a:<{widths[0]}}  {b:<{widths[1]}}  {c:<{widths[2]}}  {d}" for a, b, c, d in rows)
