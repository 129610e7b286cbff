"""Decisions per second of random-vs-random games on one core, against a baseline commit and
against the number of swimmers.

Compiled: the numba game loop after warm-up, best of several repeats.  ``--baseline REV`` checks
out REV of this repository in a temporary worktree and measures its game loop in a subprocess
within the same run, so the two numbers share the machine's state (compare their ratio, not
absolute figures across runs).  ``--teams`` adds the N-swimmer table: N/2 random pursuers
against N/2 random evaders, every swimmer carried by and sensing the flows of all others.
The same for a pursuer learning against the uniform evader (``train_learner``, natural
actor-critic updates at every decision).  Plain: the same functions interpreted (NUMBA_DISABLE_JIT=1, a subprocess).

    .venv/bin/python benchmarks/throughput.py [--episodes 40] [--baseline a95796c [--rounds 3]] [--teams] [--plain]
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

MEASURE = """
import sys, time
import os
# Decide the layout from the files of the tree measured: an import attempt would fall through to
# the editable install of the working tree for a module the old tree lacks.
if os.path.exists(os.path.join(sys.argv[4], "hydrotheory", "sim", "game.py")):
    from hydrotheory.sim.game import play_episode
    from hydrotheory.core.params import Params
    from hydrotheory.agents.policies import random_policy
    from hydrotheory.learning.training import train_learner
else:                                                 # the flat layout before the layered package
    from hydrotheory.game import play_episode
    from hydrotheory.params import Params
    from hydrotheory.policies import random_policy
    from hydrotheory.training import train_learner
assert os.path.dirname(os.path.dirname(os.path.abspath(play_episode.__code__.co_filename))).startswith(
    os.path.abspath(sys.argv[4])), "measured a module outside the tree"
episodes, repeats, max_decisions = (int(a) for a in sys.argv[1:4])
p = Params()
if max_decisions > 0:
    p = p.with_overrides([f"game.Tmax_over_T0={max_decisions * p.game.tau_over_T0}"])
learn = sys.argv[5] == "learn"


def decisions(k):
    if learn:   # a pursuer learning against the uniform evader, 10 games per call
        return int(train_learner(p, "pursuer", random_policy(), 10, seed=k).T.sum())
    return play_episode(p, random_policy(), random_policy(), seed=0, episode=k).T


decisions(99)  # warm-up / compile
best = 0.0
for _ in range(repeats):
    t0, n = time.perf_counter(), 0
    for k in range(episodes):
        n += decisions(k)
    best = max(best, n / (time.perf_counter() - t0))
print(best)
"""


def pair_rate(path: str, episodes: int, repeats: int = 3, max_decisions: int = 0, plain: bool = False,
              mode: str = "play") -> float:
    """Decisions per second of the package at ``path`` (a source tree), in a fresh interpreter:
    random against random games (``mode="play"``) or a pursuer learning (``"learn"``)."""
    env = dict(os.environ, PYTHONPATH=path, OMP_NUM_THREADS="1")
    if plain:
        env["NUMBA_DISABLE_JIT"] = "1"
    out = subprocess.run([sys.executable, "-c", MEASURE, str(episodes), str(repeats), str(max_decisions), path, mode],
                         env=env, capture_output=True, text=True, check=True, cwd=path)
    return float(out.stdout.strip().splitlines()[-1])


def team_rate(n: int, episodes: int, repeats: int = 3) -> float:
    """Decisions per second of n/2 random pursuers against n/2 random evaders."""
    from hydrotheory.agents.policies import random_policy
    from hydrotheory.core.params import Params
    from hydrotheory.sim.game import episode_rng, game_of, play_game, team_start

    p = Params()
    half = n // 2
    game = game_of(p, [random_policy()] * n, n_pursuers=half)
    play_game(game, team_start(p, half, half, episode_rng(99, 0)), episode_rng(99, 0))
    best = 0.0
    for _ in range(repeats):
        t0, total = time.perf_counter(), 0
        for k in range(episodes):
            rng = episode_rng(0, k)
            total += play_game(game, team_start(p, half, half, rng), rng)[0]
        best = max(best, total / (time.perf_counter() - t0))
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=40)
    ap.add_argument("--baseline", metavar="REV", help="git revision to compare against, in the same run")
    ap.add_argument("--rounds", type=int, default=3, help="rounds of (this tree, baseline) measurements")
    ap.add_argument("--teams", action="store_true", help="decisions/s for N = 2, 4, 8, 16 swimmers")
    ap.add_argument("--plain", action="store_true", help="also the interpreted loop (slow)")
    args = ap.parse_args()
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    modes = (("play", args.episodes), ("learn", max(2, args.episodes // 4)))
    if not args.baseline:
        for m, e in modes:
            print(f"{m:5s} compiled (numba, 1 core), this tree : {pair_rate(here, e, mode=m):,.0f} decisions/s")
    else:
        # Rounds of (this tree, baseline) back to back: the machine's speed drifts by tens of
        # percent over minutes, so each ratio compares neighbours and the median is reported.
        with tempfile.TemporaryDirectory() as tmp:
            wt = os.path.join(tmp, "baseline")
            subprocess.run(["git", "-C", here, "worktree", "add", "--detach", wt, args.baseline], check=True,
                           capture_output=True)
            try:
                rows = [(m, pair_rate(here, e, mode=m), pair_rate(wt, e, mode=m))
                        for _ in range(args.rounds) for m, e in modes]
            finally:
                subprocess.run(["git", "-C", here, "worktree", "remove", "--force", wt], check=True)
        print(f"{'mode':5s} {'this tree':>12s} {args.baseline:>12s} {'ratio':>6s}   (decisions/s, 1 core)")
        for m, this, base in rows:
            print(f"{m:5s} {this:12,.0f} {base:12,.0f} {this / base:6.3f}")
        for m, _ in modes:
            r = sorted(this / base for mm, this, base in rows if mm == m)
            print(f"{m:5s} median ratio this / {args.baseline}: {r[len(r) // 2]:.3f} (range {r[0]:.3f}-{r[-1]:.3f})")
    if args.teams:
        print(f"{'N':>3s} {'decisions/s':>12s} {'swimmer-decisions/s':>20s}")
        for n in (2, 4, 8, 16):
            r = team_rate(n, max(4, args.episodes // n))
            print(f"{n:3d} {r:12,.0f} {n * r:20,.0f}")
    if args.plain:
        current = pair_rate(here, args.episodes)
        plain = pair_rate(here, 1, repeats=1, max_decisions=3000, plain=True)
        print(f"plain Python/numpy loop : {plain:,.0f} decisions/s ({current / plain:,.0f}x slower)")


if __name__ == "__main__":
    main()
