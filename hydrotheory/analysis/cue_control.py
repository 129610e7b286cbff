r"""A pursuer that holds mirroring/tailgating from the strain cue alone (Appendix C): its scans.

The law itself (its weights, :func:`cue_weights`) is :mod:`hydrotheory.agents.cue`, so that every
command takes ``cue`` as a policy KIND (:func:`hydrotheory.agents.policies.parse_policy`); here are the
scans of its band, gain and offset and the comparison with other pursuers.

How well the law does (its <T>/Tmax against the uniform-random evader, over its band, gain and
offset, beside pure pursuit, a learned pursuer and the full-information controllers) is printed
by ``benchmarks/reduced_theory.py --part cue``.
"""
from __future__ import annotations

import pandas as pd

from hydrotheory.agents.cue import cue_weights, target_gamma
from hydrotheory.agents.policies import cue_policy, random_policy
from hydrotheory.core.stats import game_summary
from hydrotheory.sim.game import play_episodes

__all__ = ["target_gamma", "cue_weights", "cue_policy", "cue_scan", "compare_pursuers"]



def cue_scan(params, bands=(0.0, 0.1, 0.2, 0.43, 0.7), betas=(50.0,), episodes: int = 500, *, seed: int = 0,
             workers: int = 1, progress: bool = False, offsets=(0.0,)):
    """<T>/Tmax of the cue pursuer against the uniform-random evader over a (band, beta, offset) grid."""


    rows = []
    for offset in offsets:
        for beta in betas:
            for band in bands:
                T, cap = play_episodes(params, cue_policy(params, band, beta, offset), random_policy(), episodes,
                                       seed=seed, workers=workers, progress=progress)
                rows.append({"band": band, "beta": beta, "offset": offset,
                             **game_summary(T, cap, params.max_decisions)})
    return pd.DataFrame(rows)


def compare_pursuers(params, pursuers: dict, episodes: int = 500, *, seed: int = 0, workers: int = 1,
                     progress: bool = False):
    """<T>/Tmax against the random evader for named pursuers (Policy objects, same seeds)."""


    rows = []
    for name, pol in pursuers.items():
        T, cap = play_episodes(params, pol, random_policy(), episodes, seed=seed, workers=workers,
                               progress=progress)
        rows.append({"pursuer": name, **game_summary(T, cap, params.max_decisions)})
    return pd.DataFrame(rows)
