r"""What an agent senses: the opponent's velocity gradients in its own frame.

The observer alpha projects the gradient tensor ``g_ij = d u_i/d x_j`` of the
opponent's field onto its frame ``(n, n_perp)`` (Sec. II.C, Eqs. 3-5):

.. math::

    \omega = g'_{yx} - g'_{xy}, \quad
    \mathcal{L} = g'_{xx} = n_i g_{ij} n_j, \quad
    \mathcal{S} = \tfrac12 (g'_{xy} + g'_{yx}).

Evaluating these (see :mod:`hydrotheory.symbolic`) gives the paper's
``L = -D/R^2 cos(4 Phi - 2 Theta)`` and ``S = -D/R^2 sin(4 Phi - 2 Theta)``.

Observables (Appendix B): ``Rhat = sqrt(L^2 + S^2) = |D|/R^2`` and
``gamma = atan2(S, L)``.  **Convention:** with this (the paper's) definition,
``gamma = 4 Phi - 2 Theta + pi (mod 2 pi)`` for a pusher (D > 0) and
``gamma = 4 Phi - 2 Theta`` for a puller; the paper's shorthand
"gamma = 4 Phi - 2 Theta" is true up to this constant shift of pi, which only
flips the sign of the first-harmonic features and leaves learning unchanged.
For D = 0 there is no signal: ``Rhat = 0`` and ``gamma = atan2(0, 0) = 0``.

Features (Table I), stored 0-based as ``F[0..12]`` for F_1..F_13:
``F1 = Rhat, F2 = sin gamma, F3 = cos gamma, F4 = sin 2gamma, F5 = cos 2gamma,
F6 = omega``; memory ``F_i(t) = (1 - mu) F_i(t - tau) + mu F_{i-6}(t - tau)``
for i = 7..12; ``F13 = 1``.  **Memory start:** at the first decision the memory
features equal the instantaneous ones (as if the agent had seen the initial
configuration forever), so no artificial transient enters the policy.

Extended features (``features.set = "extended"``, Appendix B, the paragraph after Table I): the
18 features the paper adds in its robustness tests, F14..F31 after Table I's 13, stored as
``F[13..30]`` and defined once, in :data:`EXTENDED_FEATURES`; each is a *cue* (1, omega/Rhat,
Rhat, |omega|, Rhat^2 or log Rhat) times a harmonic (none, sin k gamma or cos k gamma).  They
carry no memory (the paper adds them plainly).  At Rhat = 0 (no signal) the features dividing by
Rhat and log Rhat are 0, as gamma = atan2(0, 0) = 0 is.  A vector is 13 wide for the sets of
Table I and 31 wide for ``extended`` (:func:`feature_width`); :func:`update_features` computes
the extended features only for a 31-wide vector.
"""
import math
from collections import namedtuple

import numpy as np

from hydrotheory.core.jit import leaf_jit
from hydrotheory.core.params import FEATURE_SETS
from hydrotheory.physics.dipole import dipole_gradient
from hydrotheory.physics.dynamics import D, FLOW
from hydrotheory.physics.flows import FREE, flow_gradient, image_gradient

__all__ = ["N_FEATURES", "feature_mask", "feature_width", "project_gradient", "frame_cues", "total_cues", "sense",
           "observables", "update_features", "extended_features", "new_features", "FEATURE_NAMES", "EXTENDED_FEATURES",
           "ExtendedFeature", "feature_names", "extended_bounds"]

#: Width of Table I's feature vector (F_1..F_13).
N_FEATURES = 13

# Cues and harmonics of the extended features: feature = cue * harmonic(k gamma).
ONE, OMEGA_OVER_RHAT, RHAT, ABS_OMEGA, RHAT_SQUARED, LOG_RHAT = range(6)
NO_HARMONIC, SIN, COS = range(3)

ExtendedFeature = namedtuple("ExtendedFeature", "number name latex cue harmonic k")

#: The extended features F14..F31 in the order Appendix B lists them: "cos(3 gamma), sin(4 gamma),
#: cos(3 gamma), cos(4 gamma), omega cos(gamma)/Rhat, ..., |omega| and omega/Rhat", then the
#: "separate batch" Rhat^2 and log Rhat.  **Ambiguity of the paper:** it prints cos(3 gamma) twice;
#: the first is read as sin(3 gamma) (F14), the harmonic the list would otherwise lack.
EXTENDED_FEATURES = tuple(ExtendedFeature(14 + m, *row) for m, row in enumerate((
    ("sin_3gamma", r"\sin 3\gamma(t)", ONE, SIN, 3),
    ("sin_4gamma", r"\sin 4\gamma(t)", ONE, SIN, 4),
    ("cos_3gamma", r"\cos 3\gamma(t)", ONE, COS, 3),
    ("cos_4gamma", r"\cos 4\gamma(t)", ONE, COS, 4),
    ("omega_cos_gamma_over_Rhat", r"\omega(t)\cos\gamma(t)/\hat{R}(t)", OMEGA_OVER_RHAT, COS, 1),
    ("omega_sin_gamma_over_Rhat", r"\omega(t)\sin\gamma(t)/\hat{R}(t)", OMEGA_OVER_RHAT, SIN, 1),
    ("omega_sin_2gamma_over_Rhat", r"\omega(t)\sin 2\gamma(t)/\hat{R}(t)", OMEGA_OVER_RHAT, SIN, 2),
    ("omega_cos_2gamma_over_Rhat", r"\omega(t)\cos 2\gamma(t)/\hat{R}(t)", OMEGA_OVER_RHAT, COS, 2),
    ("Rhat_cos_gamma", r"\hat{R}(t)\cos\gamma(t)", RHAT, COS, 1),
    ("Rhat_sin_gamma", r"\hat{R}(t)\sin\gamma(t)", RHAT, SIN, 1),
    ("Rhat_sin_2gamma", r"\hat{R}(t)\sin 2\gamma(t)", RHAT, SIN, 2),
    ("Rhat_cos_2gamma", r"\hat{R}(t)\cos 2\gamma(t)", RHAT, COS, 2),
    ("Rhat_sin_3gamma", r"\hat{R}(t)\sin 3\gamma(t)", RHAT, SIN, 3),
    ("Rhat_cos_3gamma", r"\hat{R}(t)\cos 3\gamma(t)", RHAT, COS, 3),
    ("abs_omega", r"|\omega(t)|", ABS_OMEGA, NO_HARMONIC, 0),
    ("omega_over_Rhat", r"\omega(t)/\hat{R}(t)", OMEGA_OVER_RHAT, NO_HARMONIC, 0),
    ("Rhat_squared", r"\hat{R}(t)^2", RHAT_SQUARED, NO_HARMONIC, 0),
    ("log_Rhat", r"\log\hat{R}(t)", LOG_RHAT, NO_HARMONIC, 0),
)))
# (cue, harmonic, k) per extended feature, the table the compiled kernel reads
_EXTENDED_CODES = np.array([(f.cue, f.harmonic, f.k) for f in EXTENDED_FEATURES], dtype=np.int64)
if FEATURE_SETS["extended"] != tuple(range(1, N_FEATURES + len(EXTENDED_FEATURES) + 1)):
    raise RuntimeError("core.params.FEATURE_SETS['extended'] must number Table I and EXTENDED_FEATURES")


def feature_width(name: str) -> int:
    """Width of the feature vector of the set ``name``: 13 for the sets of Table I, 31 for ``extended``."""
    return max(N_FEATURES, max(FEATURE_SETS[name]))


def feature_mask(name: str) -> np.ndarray:
    """1.0 for the features of the set ``name`` (:data:`hydrotheory.core.params.FEATURE_SETS`), 0.0 for
    the dropped ones, in the order of F[0..width - 1]."""
    mask = np.zeros(feature_width(name))
    mask[[i - 1 for i in FEATURE_SETS[name]]] = 1.0
    return mask

#: Table I, in the code's order (LaTeX strings used by the Table I generator).
FEATURE_NAMES = (
    r"\hat{R}(t)", r"\sin\gamma(t)", r"\cos\gamma(t)", r"\sin 2\gamma(t)", r"\cos 2\gamma(t)",
    r"\omega(t)",
) + tuple(
    rf"(1-\mu)\,\mathcal{{F}}_{{{i}}}(t-\tau)+\mu\,\mathcal{{F}}_{{{i - 6}}}(t-\tau)" for i in range(7, 13)
) + ("1",)


def feature_names(name: str = "table1") -> tuple:
    """LaTeX definitions of the features of the set ``name``, F_1 first (Table I, then F14..F31)."""
    extra = tuple(f.latex for f in EXTENDED_FEATURES) if feature_width(name) > N_FEATURES else ()
    return FEATURE_NAMES + extra


def _cue_interval(cue, rhat_lo, rhat_hi, omega_hi, ratio_hi):
    if cue == ONE:
        return 1.0, 1.0
    if cue == OMEGA_OVER_RHAT:
        return -ratio_hi, ratio_hi
    if cue == RHAT:
        return rhat_lo, rhat_hi
    if cue == ABS_OMEGA:
        return 0.0, omega_hi
    if cue == RHAT_SQUARED:
        return rhat_lo * rhat_lo, rhat_hi * rhat_hi
    if rhat_hi == 0.0:                     # no signal: log Rhat is 0 by convention
        return 0.0, 0.0
    if rhat_lo <= 0.0:
        raise ValueError(f"log Rhat needs a positive lower bound of Rhat, got {rhat_lo!r}")
    return math.log(rhat_lo), math.log(rhat_hi)


def extended_bounds(rhat_lo: float, rhat_hi: float, omega_hi: float, ratio_hi: float) -> tuple:
    """(lo, hi) arrays bounding F14..F31 when rhat_lo <= Rhat <= rhat_hi, |omega| <= omega_hi and
    |omega| / Rhat <= ratio_hi (interval products of each cue and its harmonic, within [-1, 1])."""
    lo, hi = np.zeros(len(EXTENDED_FEATURES)), np.zeros(len(EXTENDED_FEATURES))
    for m, f in enumerate(EXTENDED_FEATURES):
        a, b = _cue_interval(f.cue, rhat_lo, rhat_hi, omega_hi, ratio_hi)
        if f.harmonic != NO_HARMONIC:
            a, b = -max(abs(a), abs(b)), max(abs(a), abs(b))
        lo[m], hi[m] = a, b
    return lo, hi


@leaf_jit
def project_gradient(gxx, gxy, gyx, gyy, theta_obs):
    """(omega, L, S) of the gradient g in the observer frame (n, n_perp) at heading theta_obs (Eqs. 3-5)."""
    c, s = math.cos(theta_obs), math.sin(theta_obs)
    # g' = Q^T g Q with Q = [n, n_perp], n = (c, s), n_perp = (-s, c)
    gn_x = gxx * c + gxy * s          # (g n)_x
    gn_y = gyx * c + gyy * s          # (g n)_y
    gp_x = -gxx * s + gxy * c         # (g n_perp)_x
    gp_y = -gyx * s + gyy * c         # (g n_perp)_y
    L = c * gn_x + s * gn_y           # n . g n
    g_yx = -s * gn_x + c * gn_y       # n_perp . g n
    g_xy = c * gp_x + s * gp_y        # n . g n_perp
    return g_yx - g_xy, L, 0.5 * (g_xy + g_yx)


@leaf_jit
def frame_cues(x_obs, y_obs, theta_obs, x_src, y_src, theta_src, D_src):
    """(omega, L, S) of one dipole source's field at the observer, in the observer frame (Eqs. 3-5)."""
    gxx, gxy, gyx, gyy = dipole_gradient(x_obs - x_src, y_obs - y_src, theta_src, D_src)
    return project_gradient(gxx, gxy, gyx, gyy, theta_obs)


@leaf_jit
def total_cues(st, alive, table, i, boundary):
    """(omega, L, S) felt by swimmer i: the summed gradient of every other live swimmer's flow.

    Stokes flow is linear, so the gradient at swimmer i is the sum of the gradients of the
    other swimmers' flows (for the paper's pair, the opponent's alone); the observer projects
    that total onto its own frame.  ``st`` (N, 3) rows (x, y, theta); ``table`` the swimmer
    table of :mod:`hydrotheory.physics.dynamics`.
    """
    gxx = 0.0
    gxy = 0.0
    gyx = 0.0
    gyy = 0.0
    for j in range(st.shape[0]):
        if alive[j] == 0:
            continue
        if j != i:
            a, b, c, d = flow_gradient(int(table[j, FLOW]), st[i, 0] - st[j, 0], st[i, 1] - st[j, 1], st[j, 2],
                                       table[j, D])
            gxx += a
            gxy += b
            gyx += c
            gyy += d
        if boundary[0] != FREE:    # images of every swimmer, the observer's own included
            a, b, c, d = image_gradient(boundary, st[i, 0], st[i, 1], st[j, 0], st[j, 1], math.cos(st[j, 2]),
                                        math.sin(st[j, 2]), int(table[j, FLOW]), table[j, D])
            gxx += a
            gxy += b
            gyx += c
            gyy += d
    return project_gradient(gxx, gxy, gyx, gyy, st[i, 2])


@leaf_jit
def sense(F, st, alive, table, i, mu, first, boundary):
    """Swimmer i senses the flows of the others; its features F (Table I's 13, and F14..F31 when F
    is 31 wide) are updated in place."""
    w, L, S = total_cues(st, alive, table, i, boundary)
    w, Rhat, gamma = observables(w, L, S)
    update_features(F, w, Rhat, gamma, mu, first)


@leaf_jit
def observables(omega, L, S):
    """Observables o = (omega, Rhat, gamma) of Appendix B."""
    return omega, math.sqrt(L * L + S * S), math.atan2(S, L)


@leaf_jit
def update_features(F, omega, Rhat, gamma, mu, first):
    """Advance the 13 features of Table I in place with a new observation, and F14..F31
    (:func:`extended_features`) when ``F`` is 31 wide."""
    if first:
        for i in range(6):
            F[6 + i] = 0.0
    else:
        for i in range(6):
            F[6 + i] = (1.0 - mu) * F[6 + i] + mu * F[i]
    F[0] = Rhat
    F[1] = math.sin(gamma)
    F[2] = math.cos(gamma)
    F[3] = math.sin(2.0 * gamma)
    F[4] = math.cos(2.0 * gamma)
    F[5] = omega
    if first:
        for i in range(6):
            F[6 + i] = F[i]
    F[12] = 1.0
    if F.shape[0] > N_FEATURES:
        extended_features(F, omega, Rhat, gamma)


@leaf_jit
def _cue(cue, omega, Rhat, ratio, log_rhat):
    if cue == ONE:
        return 1.0
    if cue == OMEGA_OVER_RHAT:
        return ratio
    if cue == RHAT:
        return Rhat
    if cue == ABS_OMEGA:
        return abs(omega)
    if cue == RHAT_SQUARED:
        return Rhat * Rhat
    return log_rhat


@leaf_jit
def extended_features(F, omega, Rhat, gamma):
    """F14..F31 of :data:`EXTENDED_FEATURES` (Appendix B) into F[13..30], without memory; the
    features dividing by Rhat and log Rhat are 0 at Rhat = 0 (no signal)."""
    ratio = omega / Rhat if Rhat > 0.0 else 0.0
    log_rhat = math.log(Rhat) if Rhat > 0.0 else 0.0
    for m in range(_EXTENDED_CODES.shape[0]):
        x = _cue(_EXTENDED_CODES[m, 0], omega, Rhat, ratio, log_rhat)
        harmonic, k = _EXTENDED_CODES[m, 1], _EXTENDED_CODES[m, 2]
        if harmonic == SIN:
            x *= math.sin(k * gamma)
        elif harmonic == COS:
            x *= math.cos(k * gamma)
        F[N_FEATURES + m] = x


def new_features(name: str = "table1"):
    """A feature vector of the set ``name`` before the first observation."""
    return np.zeros(feature_width(name))
