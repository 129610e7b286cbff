r"""Far fields of other swimmers, for extending the analysis beyond the pusher dipole.

A *field* is a function ``theta -> u(x, y)`` giving the velocity of a swimmer
at the origin with heading ``theta``; every function of
:mod:`~hydrotheory.symbolic.cues` accepts one.

* :func:`force_dipole` -- Eq. (A5); ``D > 0`` pusher, ``D < 0`` puller.
* :func:`source_dipole` -- the potential (source) dipole of a squirmer-like body,

  .. math::

      \bm u = \frac{B}{r^2}\Big[2\frac{(\bm n\cdot\bm x)\,\bm x}{r^2} - \bm n\Big],
      \qquad \Psi = B\,\frac{\bm n\times\bm x}{r^2},

  irrotational, decaying as :math:`1/r^2`, and *polar*: it changes sign under
  ``theta -> theta + pi``, so it breaks the fore-aft (nematic) symmetry of the
  force dipole while keeping parity.
* :func:`superpose` -- the sum of several fields (Stokes flow is linear).
"""
import sympy as sp

from hydrotheory.symbolic.dipole import D, dipole_velocity, heading
from hydrotheory.symbolic.flow import X, Y, velocity_from_stream

__all__ = ["B", "force_dipole", "source_dipole", "source_dipole_stream", "superpose"]

B = sp.Symbol("B", real=True, nonzero=True)


def force_dipole(strength=D):
    """Field of a force dipole of intensity ``strength`` (Eq. A5)."""
    return lambda theta: dipole_velocity(strength, theta)


def source_dipole_stream(strength=B, theta=sp.Symbol("theta", real=True)):
    """Stream function ``B (n x x)/r^2`` of the source dipole."""
    n = heading(theta)
    return strength * (n[0] * Y - n[1] * X) / (X**2 + Y**2)


def source_dipole(strength=B):
    """Field of a source dipole of strength ``strength`` (``B > 0``: forward flow ahead)."""
    return lambda theta: velocity_from_stream(source_dipole_stream(strength, theta))


def superpose(*fields):
    """Field of several singularities at the same point with the same heading."""
    return lambda theta: sum((f(theta) for f in fields), sp.zeros(2, 1))
