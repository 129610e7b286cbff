"""Fill the compiled-kernel cache once, before many processes need it.

``python -m hydrotheory.commands.warm`` plays one labelled game of the paper's pair, two batches of
two games in the lockstep kernel (labelled and not), one game of a learning pursuer and one game of
a team, which compiles (or loads) the kernels of the game loop, the lockstep kernel, the learner,
the strategy labels and the N-swimmer path into numba's on-disk cache
(:mod:`hydrotheory.core.jit`).  ``make test`` and ``make figures`` run it first, so that their
worker processes load the kernels instead of each compiling the same ones at once.

Numba compiles one function at a time per process, so with a second core the work is shared by
two.  The strategy labels (:func:`hydrotheory.sim.recognisers.episode_labels`) call none of the
game's kernels: they compile in a process of their own while this one compiles the game
(:func:`labels_aside`; ``simulate`` does the same on its first run).  The learner's loop calls the
game's step kernels, which it would compile again by itself (measured: more than the game and the
learner in sequence), so it starts aside only once the game's kernels are in the cache, and
compiles while this process compiles the lockstep kernel.  ``python -m hydrotheory.commands.warm
labels`` (or ``learner``) compiles one part alone.
"""
import os
import subprocess
import sys
import time

import numpy as np

from hydrotheory.agents.policies import random_policy
from hydrotheory.core.jit import is_cached
from hydrotheory.core.params import Params
from hydrotheory.learning.training import learn_episode, train_learner
from hydrotheory.sim.game import play_episode, play_episodes
from hydrotheory.sim.recognisers import episode_labels, recogniser_constants, trajectory_labels
from hydrotheory.sim.step import LABEL_WIDTH, row_width

__all__ = ["warm_kernels", "warm_labels", "warm_learner", "labels_aside"]


def warm_labels() -> None:
    """Compile or load the strategy labels' kernels (from label rows, as the game loops call
    them, and from a kept trajectory)."""
    rc = recogniser_constants(Params())
    episode_labels(np.zeros((2, LABEL_WIDTH)), 2, rc)
    trajectory_labels(np.zeros((2, row_width(2))), 2, rc)


def warm_learner() -> None:
    """Compile or load the learner's loop (one learning game)."""
    train_learner(Params(), "pursuer", random_policy(), 1, seed=0)


def _aside(part: str, kernel):
    """Start compiling ``part`` (``labels`` or ``learner``) in a process of its own (a ``Popen``, to
    ``wait`` for or ``terminate``) when the cache lacks ``kernel`` and a second core is free; else None."""
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    if cores < 2 or is_cached(kernel):
        return None
    return subprocess.Popen([sys.executable, "-m", "hydrotheory.commands.warm", part],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def labels_aside():
    """:func:`_aside` for the strategy labels."""
    return _aside("labels", episode_labels)


def warm_kernels() -> float:
    """Compile or load the game, lockstep, learner, label and team kernels; returns the seconds it took."""
    t0 = time.perf_counter()
    asides = [labels_aside()]
    try:
        params = Params()
        play_episode(params, random_policy(), random_policy(), seed=0, labels=True)
        asides.append(_aside("learner", learn_episode))     # the game's kernels are cached now
        for labels in (True, False):
            play_episodes(params, random_policy(), random_policy(), 2, seed=0, labels=labels)
        teams = params.with_overrides(["game.n_pursuers=2", "game.n_evaders=2"])
        play_episode(teams, random_policy(), random_policy(), seed=0)
        if asides[1] is not None:
            asides[1].wait()
        warm_learner()               # loads what the process aside compiled (or compiles it here)
    finally:
        for aside in asides:
            if aside is not None:
                aside.terminate()    # done or not needed any more
                aside.wait()
    return time.perf_counter() - t0


_PARTS = {"labels": warm_labels, "learner": warm_learner}

if __name__ == "__main__":
    if len(sys.argv) == 2 and sys.argv[1] in _PARTS:
        _PARTS[sys.argv[1]]()
    else:
        print(f"compiled kernels ready ({warm_kernels():.1f} s)")
