"""Worker pools load the kernels the parent compiled: every learning game has the one signature
that :func:`compile_learning` compiles, so no training worker compiles its own."""
import numpy as np

from hydrotheory.agents.mixtures import Mixture
from hydrotheory.agents.policies import pure_pursuit_policy, random_policy, softmax_policy
from hydrotheory.core.params import Params
from hydrotheory.learning.training import LearnerState, compile_learning, feature_scale, learn_episode, train_episodes

SHORT = "game.Tmax_over_T0=0.05"


def _train(params, role, opponent):
    state = LearnerState.uniform(feature_scale(params).shape[0])
    train_episodes(params, role, state, opponent, range(1), seed=3, record=lambda k: True)


def test_every_learning_game_has_the_signature_compile_learning_compiles():
    base = Params().with_overrides([SHORT, "pursuer.D=0.05", "evader.D=0.02", "evader.v=0.08"])
    compile_learning(base)
    compiled = set(learn_episode.signatures)
    assert len(compiled) == 1
    xi = np.random.default_rng(0).normal(size=(3, 13))
    _train(base, "pursuer", random_policy())
    _train(base, "evader", pure_pursuit_policy(50))
    _train(base, "evader", Mixture((softmax_policy(xi), random_policy()), np.array([0.5, 0.5])))
    _train(base.with_overrides(["features.set=extended"]), "pursuer", random_policy())
    _train(base.with_overrides(["game.n_pursuers=2", "game.n_evaders=2"]), "pursuer", random_policy())
    _train(base.with_overrides(["game.D_r=0.1", "game.wall=plane"]), "evader", random_policy())
    assert set(learn_episode.signatures) == compiled
