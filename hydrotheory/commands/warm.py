"""Fill the compiled-kernel cache once, before many processes need it.

``python -m hydrotheory.commands.warm`` plays one labelled game of the paper's pair, two batches of
two games in the lockstep kernel (labelled and not), one game of a learning pursuer and one game of
a team, which compiles (or loads) the kernels of the game loop, the lockstep kernel, the learner,
the strategy labels and the N-swimmer path into numba's on-disk cache
(:mod:`hydrotheory.core.jit`).  ``make test`` and ``make figures`` run it first, so that their
worker processes load the kernels instead of each compiling the same ones at once.
"""
import time

from hydrotheory.agents.policies import random_policy
from hydrotheory.core.params import Params
from hydrotheory.learning.training import train_learner
from hydrotheory.sim.game import play_episode, play_episodes

__all__ = ["warm_kernels"]


def warm_kernels() -> float:
    """Compile or load the game, lockstep, learner, label and team kernels; returns the seconds it took."""
    t0 = time.perf_counter()
    params = Params()
    play_episode(params, random_policy(), random_policy(), seed=0, labels=True)
    for labels in (True, False):
        play_episodes(params, random_policy(), random_policy(), 2, seed=0, labels=labels)
    train_learner(params, "pursuer", random_policy(), 1, seed=0)
    teams = params.with_overrides(["game.n_pursuers=2", "game.n_evaders=2"])
    play_episode(teams, random_policy(), random_policy(), seed=0)
    return time.perf_counter() - t0


if __name__ == "__main__":
    print(f"compiled kernels ready ({warm_kernels():.1f} s)")
