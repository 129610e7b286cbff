"""Natural actor-critic updates (hydrotheory.learning.nac) against a plain-numpy transcription of its docstring."""
import numpy as np
import pytest

from hydrotheory.learning.nac import compatible_features, critic_value, hyper_array, nac_update, td_error
from hydrotheory.core.params import LearnerParams


def ref_probs(xi, X):
    z = xi @ X
    z = np.exp(z - z.max())
    return z / z.sum()


def ref_step(xi, v, w, e, z, X, X_next, a, r, terminal, hp):
    """One decision of the module docstring, written from the equations (no numba, no shared code)."""
    a_c, a_w, a_a, lam, gamma, eps, bound = hp
    pi = ref_probs(xi, X)
    psi = np.outer(np.eye(3)[a] - pi, X)                        # psi[b, j] = (1[b==a] - pi_b) X_j
    delta = r + (0.0 if terminal else gamma * v @ X_next) - v @ X
    e = gamma * lam * e + X
    z = gamma * lam * z + psi
    v = v + a_c * delta * e
    w = w + a_w * (delta * z - psi * np.sum(psi * w) - eps * w)
    xi = xi + a_a * w
    if bound > 0:
        xi = np.clip(xi, -bound, bound)                           # the projection Gamma onto the box
    return xi, v, w, e, z, delta


@pytest.fixture
def hp():
    # Step sizes far above the defaults so that every term moves the numbers visibly.
    return hyper_array(LearnerParams(alpha_critic=0.05, alpha_advantage=0.2, alpha_actor=0.3, lam=0.9,
                                     gamma=0.97, ridge=0.1, xi_bound=0.0))


def test_hyper_array_layout():
    lp = LearnerParams()
    assert list(hyper_array(lp)) == [lp.alpha_critic, lp.alpha_advantage, lp.alpha_actor, lp.lam, lp.gamma,
                                     lp.ridge, lp.xi_bound]


def test_compatible_features_are_the_gradient_of_log_pi():
    rng = np.random.default_rng(3)
    xi, X = rng.normal(size=(3, 13)), rng.normal(size=13)
    for a in range(3):
        psi = np.zeros((3, 13))
        probs = ref_probs(xi, X)
        compatible_features(X, probs, a, psi)
        num = np.zeros((3, 13))
        h = 1e-6
        for b in range(3):
            for j in range(13):
                d = np.zeros((3, 13))
                d[b, j] = h
                num[b, j] = (np.log(ref_probs(xi + d, X)[a]) - np.log(ref_probs(xi - d, X)[a])) / (2 * h)
        np.testing.assert_allclose(psi, num, atol=1e-8)
        assert np.allclose(psi.sum(axis=0), 0.0)     # sum_b psi[b, j] = 0: the softmax shift invariance


def test_td_error_terminal_and_bootstrap():
    rng = np.random.default_rng(1)
    v, X, Xn = rng.normal(size=(3, 13))
    assert critic_value(v, X) == pytest.approx(v @ X)
    assert td_error(-1.0, v, X, Xn, 0.9, False) == pytest.approx(-1.0 + 0.9 * v @ Xn - v @ X)
    assert td_error(-1.0, v, X, Xn, 0.9, True) == pytest.approx(-1.0 - v @ X)


@pytest.mark.parametrize("bound", [0.0, 0.35])
@pytest.mark.parametrize("terminal_at", [None, 5])
def test_nac_update_matches_plain_numpy_over_several_steps(hp, terminal_at, bound):
    from hydrotheory.agents.policies import softmax_probs

    hp = hp.copy()
    hp[-1] = bound

    rng = np.random.default_rng(7)
    xi, v, w = rng.normal(size=(3, 13)) * 0.3, rng.normal(size=13) * 0.3, rng.normal(size=(3, 13)) * 0.3
    e, z = np.zeros(13), np.zeros((3, 13))
    ref = [a.copy() for a in (xi, v, w, e, z)]
    Xs = rng.normal(size=(9, 13))
    for t in range(8):
        X, X_next, a, r = Xs[t], Xs[t + 1], int(rng.integers(3)), float(rng.choice([-1.0, 1.0]))
        terminal = t == terminal_at
        probs, psi = np.zeros(3), np.zeros((3, 13))
        softmax_probs(xi, X, probs)
        compatible_features(X, probs, a, psi)
        delta = td_error(r, v, X, X_next, hp[4], terminal)
        nac_update(xi, v, w, e, z, X, psi, delta, hp)
        *ref, d_ref = ref_step(*ref, X, X_next, a, r, terminal, hp)
        assert delta == pytest.approx(d_ref, rel=1e-12, abs=1e-12)
        for got, want in zip((xi, v, w, e, z), ref):
            np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
        if terminal:
            e[:], z[:] = 0.0, 0.0            # a new episode resets the traces (docstring)
            ref[3][:], ref[4][:] = 0.0, 0.0
    assert not np.allclose(xi, Xs[0])        # the actor did move
    if bound:
        assert np.abs(xi).max() == bound and np.isclose(np.abs(xi), bound).sum() > 3   # the box was active
    else:
        assert np.abs(xi).max() > 0.35


def test_actor_moves_along_the_advantage_weights(hp):
    """xi_new - xi_old = alpha_actor * w_new exactly (the natural-gradient step)."""
    rng = np.random.default_rng(11)
    xi, v, w = rng.normal(size=(3, 13)), rng.normal(size=13), rng.normal(size=(3, 13))
    e, z, X = np.zeros(13), np.zeros((3, 13)), rng.normal(size=13)
    psi = np.zeros((3, 13))
    compatible_features(X, ref_probs(xi, X), 1, psi)
    xi0 = xi.copy()
    nac_update(xi, v, w, e, z, X, psi, 0.7, hp)
    np.testing.assert_allclose(xi - xi0, hp[2] * w, rtol=1e-12, atol=1e-15)
