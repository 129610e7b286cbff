"""Cost of labelling every training game: the learning loop with and without its labels.

Labelling a game costs twice: the loop records one row per decision into a scratch buffer
(label rows, :func:`hydrotheory.sim.step.record_row`), and :func:`hydrotheory.sim.recognisers.episode_labels`
reads the rows once the game ends.  This plays the same learning games (a pursuer against an
always-turning evader, an evader against pure pursuit: long and short games) three ways through
:func:`hydrotheory.learning.training.learn_episode` -- no rows, rows, rows and labels -- in
interleaved rounds, and prints each cost as a share of the unlabelled loop's time (compare shares,
not absolute times: the machine is shared).

    .venv/bin/python benchmarks/label_cost.py [--episodes 10] [--rounds 3]
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from hydrotheory.agents.policies import N_ACTIONS, SOFTMAX, Policy, parse_policy
from hydrotheory.core.params import Params
from hydrotheory.learning.nac import hyper_array
from hydrotheory.learning.training import LearnerState, feature_scale, learn_episode, learners_of, one_side
from hydrotheory.sim.game import episode_rng, game_of, team_start
from hydrotheory.sim.recognisers import episode_labels
from hydrotheory.sim.step import LABEL_WIDTH

WAYS = ("no rows", "rows", "rows + labels")


def _player(params: Params, role: str, opponent: str):
    """play(way, episodes, seed) -> (decisions, seconds): a fresh learner's games, played ``way``."""
    learner = Policy(SOFTMAX, xi=np.zeros((N_ACTIONS, 13)), name="learner")
    is_p = role == "pursuer"
    seats = [learner, parse_policy(opponent)] if is_p else [parse_policy(opponent), learner]
    game = game_of(params, seats, 1)
    me = 0 if is_p else 1
    needs = game.needs.copy()
    needs[me] = False                              # the learner senses its own features
    lr = learners_of(np.array([me]), np.array([me]), feature_scale(params), hyper_array(params.learner))
    full = np.zeros((params.max_decisions + 1, LABEL_WIDTH))
    none = full[:0]

    def play(way: str, episodes: int, seed: int):
        state = LearnerState.uniform(13)
        sides = one_side(me, state.xi, state.v, state.w)
        decisions, t0 = 0, time.process_time()
        for k in range(episodes):
            rng = episode_rng(seed, k)
            T, _ = learn_episode(team_start(params, 1, 1, rng), game.table, game.consts, game.seats, needs,
                                 game.mu, params.max_decisions, lr, sides, rng, none if way == "no rows" else full)
            if way == "rows + labels":
                episode_labels(full, T + 1, game.recognise)
            decisions += T
        return decisions, time.process_time() - t0

    return play


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=10)
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    params = Params()
    for role, opponent in (("pursuer", "actions:+"), ("evader", "pure-pursuit:400")):
        play = _player(params, role, opponent)
        for way in WAYS:
            play(way, 2, 1)                                          # compile or load
        best = {way: np.inf for way in WAYS}
        for r in range(args.rounds):
            for way in WAYS:                                         # interleaved: the same games each way
                decisions, seconds = play(way, args.episodes, r + 2)
                best[way] = min(best[way], seconds / decisions)
        base = best["no rows"]
        print(f"{role:8s} vs {opponent:17s} {base * 1e9:6.0f} ns per decision without labels; "
              f"rows +{best['rows'] / base - 1:.3f}, rows and labels +{best['rows + labels'] / base - 1:.3f} "
              f"of that time (best of {args.rounds} rounds of {args.episodes} games)")


if __name__ == "__main__":
    main()
