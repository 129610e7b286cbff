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
"""
import math

import numpy as np

from hydrotheory.core.jit import leaf_jit
from hydrotheory.core.params import FEATURE_SETS
from hydrotheory.physics.dipole import dipole_gradient
from hydrotheory.physics.dynamics import D, FLOW
from hydrotheory.physics.flows import FREE, flow_gradient, image_gradient

__all__ = ["N_FEATURES", "feature_mask", "project_gradient", "frame_cues", "total_cues", "sense", "observables", "update_features", "new_features",
           "FEATURE_NAMES"]

N_FEATURES = 13


def feature_mask(name: str) -> np.ndarray:
    """1.0 for the features of the set ``name`` (:data:`hydrotheory.core.params.FEATURE_SETS`), 0.0 for
    the dropped ones, in the order of F[0..12]."""
    mask = np.zeros(N_FEATURES)
    mask[[i - 1 for i in FEATURE_SETS[name]]] = 1.0
    return mask

#: Table I, in the code's order (LaTeX strings used by the Table I generator).
FEATURE_NAMES = (
    r"\hat{R}(t)", r"\sin\gamma(t)", r"\cos\gamma(t)", r"\sin 2\gamma(t)", r"\cos 2\gamma(t)",
    r"\omega(t)",
) + tuple(
    rf"(1-\mu)\,\mathcal{{F}}_{{{i}}}(t-\tau)+\mu\,\mathcal{{F}}_{{{i - 6}}}(t-\tau)" for i in range(7, 13)
) + ("1",)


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
        if boundary != FREE:    # images of every swimmer, the observer's own included
            a, b, c, d = image_gradient(boundary, st[i, 0], st[i, 1], st[j, 0], st[j, 1], math.cos(st[j, 2]),
                                        math.sin(st[j, 2]), int(table[j, FLOW]), table[j, D])
            gxx += a
            gxy += b
            gyx += c
            gyy += d
    return project_gradient(gxx, gxy, gyx, gyy, st[i, 2])


@leaf_jit
def sense(F, st, alive, table, i, mu, first, boundary):
    """Swimmer i senses the flows of the others; its 13 features F of Table I are updated in place."""
    w, L, S = total_cues(st, alive, table, i, boundary)
    w, Rhat, gamma = observables(w, L, S)
    update_features(F, w, Rhat, gamma, mu, first)


@leaf_jit
def observables(omega, L, S):
    """Observables o = (omega, Rhat, gamma) of Appendix B."""
    return omega, math.sqrt(L * L + S * S), math.atan2(S, L)


@leaf_jit
def update_features(F, omega, Rhat, gamma, mu, first):
    """Advance the 13 features of Table I in place with a new observation."""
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


def new_features():
    """A feature vector before the first observation."""
    return np.zeros(N_FEATURES)
