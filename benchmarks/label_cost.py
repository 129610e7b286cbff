"""Cost of labelling every training game: the compiled recognisers against the learning loop.

Trains a pursuer against an always-turning evader and an evader against pure pursuit (long and
short games), keeping every trajectory, then runs :func:`hydrotheory.sim.recognisers.episode_labels`
on the same rows; prints the labels' time as a share of the training time measured in the same
run (compare shares, not absolute times: the machine is shared).

    .venv/bin/python benchmarks/label_cost.py [--episodes 10] [--rounds 3]
"""
from __future__ import annotations

import argparse
import time

from hydrotheory.agents.policies import parse_policy
from hydrotheory.core.params import Params
from hydrotheory.learning.training import LearnerState, feature_scale, train_episodes
from hydrotheory.sim.recognisers import episode_labels, recogniser_constants


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=10)
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    params = Params()
    rc = recogniser_constants(params)
    for opponent, role in (("actions:+", "pursuer"), ("pure-pursuit:400", "evader")):
        state = LearnerState.uniform(feature_scale(params).shape[0])
        train_episodes(params, role, state, parse_policy(opponent), range(2), seed=1, record=lambda k: True)  # compile
        for r in range(args.rounds):
            t0 = time.perf_counter()
            played = train_episodes(params, role, state, parse_policy(opponent), range(args.episodes), seed=r + 2,
                                    record=lambda k: True)
            train = time.perf_counter() - t0
            t0 = time.perf_counter()
            for _, T, _, rows in played.trajectories:
                episode_labels(rows, T + 1, rc)
            labels = time.perf_counter() - t0
            print(f"{role:8s} vs {opponent:17s} {int(played.T.sum()):7d} decisions: training {train:6.2f} s, "
                  f"labels {labels * 1e3:7.1f} ms = {labels / train:.3f} of the training time")


if __name__ == "__main__":
    main()
