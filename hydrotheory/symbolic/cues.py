r"""Hydrodynamic cues in the observer's frame (Sec. II.C, Eqs. 3-5; Appendix B).

Agent :math:`\alpha` at :math:`\bm x_\alpha` with heading :math:`\theta_\alpha` senses
the gradient of the field of agent :math:`\beta` (heading :math:`\theta_\beta`), with
:math:`\bm x_\alpha - \bm x_\beta = R\,\bm n(\phi_\alpha)`,
:math:`\phi_\alpha = \phi_\beta + \pi`, bearing :math:`\Phi = \phi_\beta - \theta_\alpha`
and relative heading :math:`\Theta = \theta_\beta - \theta_\alpha`.

**Derivation.** The field is rotation covariant, :math:`\bm u(Q\bm x; \theta + a)
= Q\bm u(\bm x; \theta)` (checked by :func:`is_rotation_covariant`), so the
observer-frame components :math:`g' = Q^T g Q` depend on relative angles only and
can be computed with :math:`\theta_\alpha = 0`.  For the force dipole this gives

.. math::

    \omega = \frac{2D}{R^2}\sin(2\Phi - 2\Theta), \qquad
    \mathcal L + i\mathcal S = -\frac{D}{R^2}\,e^{i(4\Phi - 2\Theta)},

hence Eqs. (4)-(5) as printed, :math:`\hat R = \sqrt{\mathcal L^2 + \mathcal S^2}
= |D|/R^2` and

.. math::

    \gamma = \operatorname{atan2}(\mathcal S, \mathcal L) \equiv 4\Phi - 2\Theta + \pi
    \pmod{2\pi}\ (D > 0), \qquad \equiv 4\Phi - 2\Theta\ (D < 0).

**Symmetries** (:data:`TRANSFORMS`): the fore-aft flip :math:`\Theta\to\Theta+\pi`,
the bearing flip :math:`\Phi\to\Phi+\pi` and their combination (parity, a point
reflection of the source about the observer) leave :math:`(\omega, \mathcal L,
\mathcal S)` unchanged; the mirror :math:`(\Phi,\Theta)\to(-\Phi,-\Theta)` maps them
to :math:`(-\omega, \mathcal L, -\mathcal S)`.  Parity holds for any covariant
field; the two single flips need the nematic (fore-aft symmetric) dipole.
"""
from functools import lru_cache

import sympy as sp

from hydrotheory.symbolic.dipole import D, dipole_velocity
from hydrotheory.symbolic.flow import X, Y, at_point, frame_components, gradient_tensor, rotation
from hydrotheory.symbolic.identities import check_equal

__all__ = ["R", "PHI", "THETA", "THETA_OBS", "TRANSFORMS", "observer_gradient", "frame_cues",
           "is_rotation_covariant", "complex_strain", "closed_form_cues", "observables",
           "gamma_offset", "transform", "is_invariant", "mirror_image"]

R = sp.Symbol("R", positive=True)
PHI, THETA, THETA_OBS = sp.symbols("Phi Theta theta_alpha", real=True)

#: Substitutions on (Phi, Theta) behind the 180-degree ambiguity (Sec. II.C).
TRANSFORMS = {
    "fore-aft flip": {THETA: THETA + sp.pi},
    "bearing flip": {PHI: PHI + sp.pi},
    "parity": {PHI: PHI + sp.pi, THETA: THETA + sp.pi},
    "mirror": {PHI: -PHI, THETA: -THETA},
}


def _dipole(theta):
    return dipole_velocity(D, theta)


def is_rotation_covariant(field=_dipole):
    """Verdict on ``u(Q x; theta + a) = Q u(x; theta)`` for ``field(theta) -> u(x, y)``."""
    a, th = sp.symbols("a theta_s", real=True)
    q = rotation(a)
    rotated = q.T * sp.Matrix([X, Y])  # the field at Q x, written with x = Q^T (Q x)
    lhs = field(th + a)
    rhs = q * field(th).subs({X: rotated[0], Y: rotated[1]}, simultaneous=True)
    return check_equal(lhs, rhs)


def observer_gradient(field=_dipole, theta_obs=0):
    """Lab-frame gradient of the source's field at the observer, in ``R, Phi, Theta``."""
    phi_alpha = PHI + theta_obs + sp.pi
    g = gradient_tensor(field(THETA + theta_obs))
    return at_point(g, R * sp.cos(phi_alpha), R * sp.sin(phi_alpha))


@lru_cache(maxsize=None)
def frame_cues(field=_dipole, theta_obs=0):
    """``(omega, L, S)`` felt by the observer in its own frame, Eqs. (3)-(5), unsimplified."""
    return tuple(frame_components(observer_gradient(field, theta_obs), theta_obs))


def complex_strain(cues=None):
    """``L + i S`` rewritten with exponentials: ``-D/R^2 exp(i(4 Phi - 2 Theta))`` for the dipole."""
    _, L, S = frame_cues() if cues is None else cues
    return sp.simplify(sp.expand((L + sp.I * S).rewrite(sp.exp)))


@lru_cache(maxsize=None)
def closed_form_cues(cues=None):
    """``(omega, L, S)`` in closed form, obtained from :func:`complex_strain`.

    For a single-harmonic strain ``A exp(i chi)`` (the force dipole) this returns
    ``(A cos chi, A sin chi)``; otherwise the simplified components.
    """
    cues = frame_cues() if cues is None else cues
    z = complex_strain(cues)
    if len(z.atoms(sp.exp)) != 1:  # not a single harmonic (other swimmers): just simplify
        return tuple(sp.simplify(c) for c in cues)
    (phase_factor,) = z.atoms(sp.exp)
    phase = sp.expand(sp.log(phase_factor).expand(force=True) / sp.I)
    amplitude = sp.simplify(z / phase_factor)
    return sp.simplify(cues[0]), amplitude * sp.cos(phase), amplitude * sp.sin(phase)


def observables(omega, L, S):
    """Appendix B: ``(omega, Rhat, gamma) = (omega, sqrt(L^2 + S^2), atan2(S, L))``."""
    return omega, sp.sqrt(L**2 + S**2), sp.atan2(S, L)


def gamma_offset(strength):
    """The ``delta`` in ``{0, pi}`` with ``gamma = 4 Phi - 2 Theta + delta (mod 2 pi)``.

    Decided by comparing ``(cos gamma, sin gamma) = (L, S)/Rhat`` with
    ``(cos, sin)(4 Phi - 2 Theta + delta)``; ``strength`` is a signed symbol for ``D``.
    """
    _, L, S = closed_form_cues(frame_cues(lambda th: dipole_velocity(strength, th)))
    rhat = sp.simplify(sp.sqrt(L**2 + S**2))  # |D|/R^2
    for delta in (sp.Integer(0), sp.pi):
        chi = 4 * PHI - 2 * THETA + delta
        if check_equal([L / rhat, S / rhat], [sp.cos(chi), sp.sin(chi)]):
            return delta
    raise ValueError("gamma is not 4 Phi - 2 Theta up to 0 or pi")


def transform(cues, name):
    """Apply one of :data:`TRANSFORMS` to expressions in ``Phi, Theta``."""
    return [sp.sympify(c).subs(TRANSFORMS[name], simultaneous=True) for c in cues]


def mirror_image(cues):
    """How the cues change under the mirror: ``(omega, L, S) -> (-omega, L, -S)``."""
    omega, L, S = cues
    return [-omega, L, -S]


def is_invariant(cues, name):
    """Verdict on ``cues`` being unchanged by ``TRANSFORMS[name]``
    (for ``"mirror"``: changed into :func:`mirror_image`)."""
    expected = mirror_image(cues) if name == "mirror" else cues
    return check_equal(transform(cues, name), expected)
