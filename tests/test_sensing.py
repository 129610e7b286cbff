"""Fields, cues and the features of Table I against independent computations."""
import math

import numpy as np
from scipy.special import softmax

from hydrotheory.physics.dipole import dipole_gradient, dipole_velocity, dipole_vorticity
from hydrotheory.sim.game import play_episode
from hydrotheory.core.params import Params
from hydrotheory.agents.policies import softmax_policy, softmax_probs
from hydrotheory.physics.sensing import frame_cues, observables, update_features


def test_gradient_is_the_derivative_of_the_velocity():
    """Central differences of Eq. (A5) reproduce the gradient tensor and the vorticity (A7)."""
    rng = np.random.default_rng(0)
    for _ in range(200):
        r, phi, th, D = rng.uniform(0.05, 2), rng.uniform(-np.pi, np.pi), rng.uniform(-np.pi, np.pi), 0.03
        x, y = r * math.cos(phi), r * math.sin(phi)
        h = 1e-5 * r
        ux1, uy1 = dipole_velocity(x + h, y, th, D)
        ux0, uy0 = dipole_velocity(x - h, y, th, D)
        vx1, vy1 = dipole_velocity(x, y + h, th, D)
        vx0, vy0 = dipole_velocity(x, y - h, th, D)
        fd = np.array([(ux1 - ux0), (vx1 - vx0), (uy1 - uy0), (vy1 - vy0)]) / (2 * h)
        g = np.array(dipole_gradient(x, y, th, D))
        scale = D / r**2
        assert np.abs(fd - g).max() < 1e-6 * scale
        assert abs((g[2] - g[1]) - dipole_vorticity(x, y, th, D)) < 1e-10 * scale
        assert abs(g[0] + g[3]) < 1e-10 * scale   # incompressible


def test_velocity_is_radial_with_the_dipole_pattern():
    """Eq. (A5): along the axis a pusher pushes outward (D/r), across it pulls inward."""
    D = 0.03
    assert np.allclose(dipole_velocity(0.5, 0.0, 0.0, D), (D / 0.5, 0.0))
    assert np.allclose(dipole_velocity(-0.5, 0.0, 0.0, D), (-D / 0.5, 0.0))
    assert np.allclose(dipole_velocity(0.0, 0.5, 0.0, D), (0.0, -D / 0.5))


def _plain_features(obs, mu):
    """Table I with the memory rule, written out in plain Python."""
    feats, prev = [], None
    for w, Rhat, g in obs:
        inst = [Rhat, math.sin(g), math.cos(g), math.sin(2 * g), math.cos(2 * g), w]
        mem = inst[:] if prev is None else [(1 - mu) * prev[6 + i] + mu * prev[i] for i in range(6)]
        prev = inst + mem + [1.0]
        feats.append(prev)
    return np.array(feats)


def test_feature_memory_rule():
    rng = np.random.default_rng(1)
    obs = [(rng.normal(), rng.uniform(0, 5), rng.uniform(-np.pi, np.pi)) for _ in range(30)]
    F = np.zeros(13)
    got = []
    for k, o in enumerate(obs):
        update_features(F, *o, 0.3, k == 0)
        got.append(F.copy())
    assert np.allclose(np.array(got), _plain_features(obs, 0.3), atol=1e-15)


def test_softmax_probs_match_scipy():
    rng = np.random.default_rng(2)
    out = np.zeros(3)
    for _ in range(50):
        xi, F = rng.normal(scale=3, size=(3, 13)), rng.normal(scale=3, size=13)
        softmax_probs(xi, F, out)
        assert np.allclose(out, softmax(xi @ F), rtol=1e-12)


def test_uniform_softmax_policy_is_uniform():
    p = Params().with_overrides(["game.Tmax_over_T0=40"])
    res = play_episode(p, softmax_policy(np.zeros((3, 13))), softmax_policy(np.zeros((3, 13))),
                       init=[0, 0, 0, 0, 30, 0], trajectory=True, seed=1)
    counts = np.bincount(res.trajectory[:-1, 10].astype(int), minlength=3) / res.T
    assert np.allclose(counts, 1 / 3, atol=0.03)


def test_strongly_biased_policy_follows_its_weights():
    xi = np.zeros((3, 13))
    xi[2, 12] = 50.0   # bias feature F13 = 1 favours action '-'
    p = Params().with_overrides(["game.Tmax_over_T0=2"])
    res = play_episode(p, softmax_policy(xi), softmax_policy(np.zeros((3, 13))), trajectory=True)
    assert set(res.trajectory[:-1, 10].astype(int)) == {2}


def test_no_signal_without_hydrodynamics():
    w, L, S = frame_cues(0.0, 0.0, 0.3, 0.4, 0.2, 1.0, 0.0)
    assert observables(w, L, S) == (0.0, 0.0, 0.0)
