r"""Natural actor-critic for the softmax-linear policy of Sec. III.A (compiled update rules).

The learner is algorithm 4 of Bhatnagar, Sutton, Ghavamzadeh & Lee,
"Natural actor-critic algorithms", Automatica 45, 2471 (2009) ("natural-gradient
actor-critic with advantage parameters"), adapted to the episodic game of the
paper and given eligibility traces.  Notation: o_t the observation at decision t,
a_t the action, r_{t+1} the reward, X_t = c * F(o_t) the n features (the 13 of Table I,
or 31 for ``features.set = "extended"``, Appendix B) multiplied elementwise by fixed scales c
(``feature_scale``; see :mod:`hydrotheory.learning.training` for why), xi the (3, n) actor
weights acting on X; every kernel reads n from the arrays it is given.

Policy (Sec. III.A)::

    pi(a|o) = exp(X(o) . xi_a) / sum_b exp(X(o) . xi_b)

Compatible features (Bhatnagar et al., Sec. 3, psi = grad_xi log pi), shape (3, n)::

    psi_t[b, j] = (1[b == a_t] - pi(b|o_t)) X_t[j]

TD error of the linear critic V(o) = v . X(o) (Bhatnagar et al., Eq. 9, with the
average reward J replaced by a discount gamma, because the return here is the
episode duration: with r = -1 every step the average reward of the restarted
chain is -1 for every policy and carries no signal)::

    delta_t = r_{t+1} + gamma * (1 - terminal_{t+1}) * v . X_{t+1} - v . X_t

Eligibility traces (Sutton & Barto 2018, Sec. 12.2, backward view of TD(lambda));
both reset to zero at the start of an episode::

    e_t = gamma * lam * e_{t-1} + X_t               (critic trace, shape (n,))
    z_t = gamma * lam * z_{t-1} + psi_t             (actor trace,  shape (3, n))

Critic (Bhatnagar et al., algorithms 1-4, step "v_{t+1} = v_t + alpha_t delta_t f(s_t)",
with the trace e_t in place of f(s_t))::

    v <- v + alpha_critic * delta_t * e_t

Advantage weights (Bhatnagar et al., algorithm 4,
"w_{t+1} = [I - alpha_t psi psi^T] w_t + alpha_t delta_t psi").  With traces the
TD error is replaced by its backward-view sum: sum_k (gamma lam)^k delta_{t+k}
is the lambda-return advantage, and E[psi_t sum_k (gamma lam)^k delta_{t+k}] =
E[delta_t z_t], so this is stochastic descent on E[(A^lambda_t - psi_t . w)^2],
whose minimiser is the natural gradient F^{-1} grad J (Fisher matrix
F = E[psi psi^T]); for lam = 0 and ridge = 0 it is exactly algorithm 4.  A
Tikhonov term (``ridge`` = eps) damps the near-null directions of F (collinear
features), so that w tends to (F + eps I)^{-1} grad J::

    w <- w + alpha_advantage * (delta_t * z_t - psi_t * (psi_t . w) - eps * w)

(psi_t . w is the Frobenius product sum_{b,j} psi_t[b, j] w[b, j], taken with
the w of before the update.)

Actor along the natural gradient, projected (Bhatnagar et al., algorithm 4,
"theta_{t+1} = Gamma(theta_t + beta_t w_{t+1})", Gamma the projection onto a
compact set).  Here Gamma is the box |xi[b, j]| <= B (``xi_bound``, on the
scaled features; B = 0 switches it off)::

    xi <- clip(xi + alpha_actor * w, -B, B)

Why the box matters here: without it the natural-gradient steps drive the
softmax to a deterministic policy within a phase (mean max_a pi ~ 0.97-0.99).
A deterministic pursuer that the next evader traps (twirling) then captures
in none of the 5000 games of its next phase, sees the same return -Tmax in
every game and can never learn again (measured in benchmarks/training.py);
a uniform-random pursuer captures that evader in half of its games.  With
a bound the logits stay within a few units and the policy keeps exploring:
with the default B = 4 the pursuer recovers in phase 3 in 2 of 3 runs of
seed 0 (1 of 3 at B = 0), and the third run is dominated by the evader, as
one of the paper's runs in Fig. 2a.

Order within one decision: traces e, z; critic v; advantage w; actor xi with
the new w.  delta_t is computed with the v of before the update, psi_t with
the policy that chose a_t (xi of before the update).

All step sizes are constant (the paper, footnote 41: "a fixed learning rate").
Algorithm 3 of the same paper (an explicit running inverse of the Fisher matrix,
39 x 39) would give the same direction at a higher cost per step and is not used.
"""
from __future__ import annotations

import numpy as np

from hydrotheory.core.jit import leaf_jit
from hydrotheory.agents.policies import N_ACTIONS

__all__ = ["ALPHA_CRITIC", "ALPHA_ADVANTAGE", "ALPHA_ACTOR", "LAM", "DISCOUNT", "RIDGE", "XI_BOUND", "hyper_array",
           "compatible_features", "critic_value", "td_error", "nac_update", "mmd_actor_step"]

ALPHA_CRITIC, ALPHA_ADVANTAGE, ALPHA_ACTOR, LAM, DISCOUNT, RIDGE, XI_BOUND = range(7)


def hyper_array(learner) -> np.ndarray:
    """Pack :class:`hydrotheory.core.params.LearnerParams` into the compiled layout."""
    return np.array([learner.alpha_critic, learner.alpha_advantage, learner.alpha_actor,
                     learner.lam, learner.gamma, learner.ridge, learner.xi_bound])


@leaf_jit
def compatible_features(X, probs, a, psi):
    """psi[b, j] = (1[b == a] - pi(b|o)) X[j] = d log pi(a|o) / d xi[b, j], into ``psi``."""
    for b in range(N_ACTIONS):
        g = (1.0 if b == a else 0.0) - probs[b]
        for j in range(X.shape[0]):
            psi[b, j] = g * X[j]


@leaf_jit
def critic_value(v, X):
    """Linear critic V(o) = v . X(o)."""
    tot = 0.0
    for j in range(X.shape[0]):
        tot += v[j] * X[j]
    return tot


@leaf_jit
def td_error(r, v, X, X_next, gamma, terminal):
    """delta = r + gamma V(o') - V(o), with V(o') = 0 at a terminal step (capture)."""
    boot = 0.0 if terminal else gamma * critic_value(v, X_next)
    return r + boot - critic_value(v, X)


@leaf_jit
def nac_update(xi, v, w, e, z, X, psi, delta, hp):
    """One decision's update, in place: traces, critic, advantage weights, actor.

    ``psi`` must already hold the compatible features of (o_t, a_t) under the
    policy that chose a_t; ``delta`` is the TD error of that step.  Order of the
    module docstring: traces, then v, then w, then xi with the new w, projected.
    """
    gl = hp[DISCOUNT] * hp[LAM]
    a_c, a_w, a_a, eps, bound = hp[ALPHA_CRITIC], hp[ALPHA_ADVANTAGE], hp[ALPHA_ACTOR], hp[RIDGE], hp[XI_BOUND]
    for j in range(X.shape[0]):
        e[j] = gl * e[j] + X[j]
        v[j] += a_c * delta * e[j]
    psi_w = 0.0
    for b in range(N_ACTIONS):
        for j in range(X.shape[0]):
            z[b, j] = gl * z[b, j] + psi[b, j]
            psi_w += psi[b, j] * w[b, j]
    for b in range(N_ACTIONS):
        for j in range(X.shape[0]):
            w[b, j] += a_w * (delta * z[b, j] - psi[b, j] * psi_w - eps * w[b, j])
            xi[b, j] += a_a * w[b, j]
            if bound > 0.0:                 # the projection Gamma onto the box |xi| <= B
                xi[b, j] = min(max(xi[b, j], -bound), bound)


@leaf_jit
def mmd_actor_step(xi, w, magnet, eta, alpha):
    """Magnetic mirror descent's actor step (Sokota et al., ICLR 2023) on the logits of the
    softmax-linear policy, in place (any 2-d shape):
    xi <- (xi + eta w + eta alpha magnet) / (1 + eta alpha)  (:mod:`hydrotheory.learning.mmd`)."""
    s = 1.0 / (1.0 + eta * alpha)
    for b in range(xi.shape[0]):
        for j in range(xi.shape[1]):
            xi[b, j] = (xi[b, j] + eta * w[b, j] + eta * alpha * magnet[b, j]) * s
