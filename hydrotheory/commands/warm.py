"""Fill the compiled-kernel cache once, before many processes need it.

``python -m hydrotheory.commands.warm`` plays one labelled game of the paper's pair, two batches of
two games in the lockstep kernel (labelled and not), one game of a learning pursuer and one game of
a team, which compiles (or loads) the kernels of the game loop, the lockstep kernel, the learner,
the strategy labels and the N-swimmer path into numba's on-disk cache
(:mod:`hydrotheory.core.jit`).  ``make test`` and ``make figures`` run it first, so that their
worker processes load the kernels instead of each compiling the same ones at once.

Numba compiles one function at a time per process.  The strategy labels
(:func:`hydrotheory.sim.recognisers.episode_labels`) call none of the game's kernels, so with a
second core and an empty cache they compile in a process of their own while this one compiles the
game (:func:`labels_aside`); the game's compile then finds them in the cache.  ``simulate`` does the
same on its first run.  ``python -m hydrotheory.commands.warm labels`` compiles the labels alone.
"""
import os
import subprocess
import sys
import time

import numpy as np

from hydrotheory.agents.policies import random_policy
from hydrotheory.core.jit import is_cached
from hydrotheory.core.params import Params
from hydrotheory.learning.training import train_learner
from hydrotheory.sim.game import play_episode, play_episodes
from hydrotheory.sim.recognisers import episode_labels, recogniser_constants

__all__ = ["warm_kernels", "warm_labels", "labels_aside"]


def warm_labels() -> None:
    """Compile or load the strategy labels' kernel (the signature the game loops call)."""
    episode_labels(np.zeros((2, 12)), 2, recogniser_constants(Params()))


def labels_aside():
    """Start compiling the labels in a process of their own (a ``Popen``, to ``wait`` for or
    ``terminate``) when the cache lacks them and a second core is free to do it; else None."""
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    if cores < 2 or is_cached(episode_labels):
        return None
    return subprocess.Popen([sys.executable, "-m", "hydrotheory.commands.warm", "labels"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def warm_kernels() -> float:
    """Compile or load the game, lockstep, learner, label and team kernels; returns the seconds it took."""
    t0 = time.perf_counter()
    aside = labels_aside()
    try:
        params = Params()
        play_episode(params, random_policy(), random_policy(), seed=0, labels=True)
        for labels in (True, False):
            play_episodes(params, random_policy(), random_policy(), 2, seed=0, labels=labels)
        train_learner(params, "pursuer", random_policy(), 1, seed=0)
        teams = params.with_overrides(["game.n_pursuers=2", "game.n_evaders=2"])
        play_episode(teams, random_policy(), random_policy(), seed=0)
    finally:
        if aside is not None:
            aside.terminate()        # done or not needed any more: the labels are compiled here by now
            aside.wait()
    return time.perf_counter() - t0


if __name__ == "__main__":
    if sys.argv[1:] == ["labels"]:
        warm_labels()
    else:
        print(f"compiled kernels ready ({warm_kernels():.1f} s)")
