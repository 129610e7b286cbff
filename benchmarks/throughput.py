"""Speed of the game loop, measured against earlier commits in one interleaved run.

Prints one table: decisions per second of this tree and of each baseline commit, and their
ratios, for

* ``play``: random against random games (the paper's parameters), in-process after warm-up;
* ``learn``: a pursuer learning against the uniform evader (``train_learner``: natural
  actor-critic updates at every decision, strategy labels of every game);
* ``lockstep``: 512 random-against-random games in one ``play_episodes`` call, in-process (the
  lockstep kernel where the tree has it, the per-game loop otherwise);
* ``teams N``: N/2 random pursuers against N/2 random evaders, N = 2, 4, 8, 16 (trees that
  have teams), and each N's cost per decision relative to the pair of the same tree;
* ``cold start``: seconds of a whole ``hydrotheory simulate --episodes 1`` process with an
  empty numba cache (``--cold``; minutes per tree).

Every number comes from a fresh interpreter on one core (``taskset`` when available) with
``PYTHONPATH`` set to the tree measured; baselines are checked out in temporary worktrees.
Rounds interleave the trees (this, base 1, base 2, this, ...) because the machine's speed
drifts by tens of percent over minutes: compare the ratios of one run, not absolute figures
across runs.  The table shows the best of the rounds for each tree.

    .venv/bin/python benchmarks/throughput.py [--baselines fec5eee,3c3f1d3] [--rounds 3] [--cold]
"""
from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time

MEASURE = r"""
import os, sys, time
mode, episodes, repeats, tree = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
# The layout is read from the files of the tree measured: an import attempt would fall through to
# the editable install of another tree for a module the measured one lacks.
layered = os.path.exists(os.path.join(tree, "hydrotheory", "sim", "game.py"))
if layered:
    from hydrotheory.sim.game import play_episode, play_episodes
    from hydrotheory.core.params import Params
    from hydrotheory.agents.policies import random_policy
    from hydrotheory.learning.training import train_learner
else:                                                 # the flat layout before the layered package
    from hydrotheory.game import play_episode, play_episodes
    from hydrotheory.params import Params
    from hydrotheory.policies import random_policy
    from hydrotheory.training import train_learner
assert os.path.abspath(play_episode.__code__.co_filename).startswith(os.path.abspath(tree)), "measured another tree"
p = Params()
if mode.startswith("teams"):
    if not layered:
        print("nan")
        sys.exit()
    from hydrotheory.sim.game import episode_rng, game_of, play_game, team_start
    n = int(mode[5:])
    half = n // 2
    game = game_of(p, [random_policy()] * n, n_pursuers=half)

    def decisions(k):
        rng = episode_rng(0, k)
        return play_game(game, team_start(p, half, half, rng), rng).T
elif mode == "lockstep":
    def decisions(k):   # 512 games per call
        return int(play_episodes(p, random_policy(), random_policy(), 512, seed=k)[0].sum())
elif mode == "learn":
    def decisions(k):   # a pursuer learning against the uniform evader, 10 games per call
        return int(train_learner(p, "pursuer", random_policy(), 10, seed=k).T.sum())
else:
    def decisions(k):
        return play_episode(p, random_policy(), random_policy(), seed=0, episode=k).T
decisions(99)  # warm-up / compile
best = 0.0
for _ in range(repeats):
    t0, n_dec = time.perf_counter(), 0
    for k in range(episodes):
        n_dec += decisions(k)
    best = max(best, n_dec / (time.perf_counter() - t0))
print(best)
"""

#: Games per repeat of each mode (learn: calls of 10 games; teams: fewer games as N grows).
EPISODES = {"play": 40, "learn": 10, "lockstep": 1, "teams2": 40, "teams4": 20, "teams8": 8, "teams16": 4}


def _pinned(cmd: list) -> list:
    return (["taskset", "-c", "0"] + cmd) if shutil.which("taskset") else cmd


def rate(tree: str, mode: str, repeats: int = 3) -> float:
    """Decisions per second of ``mode`` for the package at ``tree``, in a fresh interpreter."""
    env = dict(os.environ, PYTHONPATH=tree, OMP_NUM_THREADS="1")
    out = subprocess.run(_pinned([sys.executable, "-c", MEASURE, mode, str(EPISODES[mode]), str(repeats), tree]),
                         env=env, capture_output=True, text=True, check=True, cwd=tree)
    return float(out.stdout.strip().splitlines()[-1])


def cold_start(tree: str) -> float:
    """Seconds of ``simulate --episodes 1`` with an empty numba cache (a whole process)."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, PYTHONPATH=tree, NUMBA_CACHE_DIR=cache, OMP_NUM_THREADS="1")
        t0 = time.perf_counter()
        subprocess.run(_pinned([sys.executable, "-m", "hydrotheory.cli", "simulate", "--pursuer", "random",
                                "--evader", "random", "--episodes", "1", "--seed", "0"]),
                       env=env, capture_output=True, check=True, cwd=tree)
        return time.perf_counter() - t0


def _table(trees: dict, best: dict, modes: list) -> None:
    names = list(trees)
    head = f"{'what':<22s}" + "".join(f"{n:>14s}" for n in names) + "".join(f"{'/ ' + n:>12s}" for n in names[1:])
    print(head)
    for mode in modes:
        vals = [best[n].get(mode, float("nan")) for n in names]
        unit = "s" if mode == "cold" else "decisions/s"
        label = {"cold": "cold start (s)"}.get(mode, f"{mode} ({unit})")
        row = f"{label:<22s}" + "".join(f"{v:14,.1f}" if mode == "cold" else f"{v:14,.0f}" for v in vals)
        # ratios > 1 mean this tree is better: faster rate, or a shorter cold start
        ratios = [(b / vals[0] if mode == "cold" else vals[0] / b) if b == b and b > 0 else float("nan")
                  for b in vals[1:]]
        print(row + "".join(f"{r:12.2f}" for r in ratios))
    teams = [m for m in modes if m.startswith("teams")]
    if teams:
        print("\ncost per decision relative to the pair (teams2) of the same tree:")
        for mode in teams:
            print(f"{'N = ' + mode[5:]:<22s}" + "".join(
                f"{best[n]['teams2'] / best[n][mode]:14.1f}" if best[n].get(mode, 0) > 0 else f"{'n/a':>14s}"
                for n in names))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baselines", default="fec5eee,3c3f1d3", help="commits to compare against (comma-separated)")
    ap.add_argument("--rounds", type=int, default=2, help="interleaved rounds over all trees")
    ap.add_argument("--no-teams", action="store_true", help="skip the N-swimmer rows")
    ap.add_argument("--cold", action="store_true", help="also the cold start of each tree (one round)")
    args = ap.parse_args()
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    commit = subprocess.run(["git", "-C", here, "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    modes = ["play", "learn", "lockstep"] + ([] if args.no_teams else ["teams2", "teams4", "teams8", "teams16"])
    with tempfile.TemporaryDirectory() as tmp:
        trees = {f"this ({commit})": here}
        for rev in filter(None, args.baselines.split(",")):
            wt = os.path.join(tmp, rev)
            subprocess.run(["git", "-C", here, "worktree", "add", "--detach", wt, rev], check=True, capture_output=True)
            trees[rev] = wt
        try:
            best = {n: {} for n in trees}
            for r in range(args.rounds):
                for mode in modes:
                    for name, tree in trees.items():
                        v = rate(tree, mode)
                        best[name][mode] = v if v != v else max(best[name].get(mode, 0.0), v)  # nan: no teams
                        print(f"round {r + 1} {mode:8s} {name:>16s}: {v:12,.0f} decisions/s", file=sys.stderr)
            if args.cold:
                for name, tree in trees.items():
                    best[name]["cold"] = cold_start(tree)
                    print(f"cold start {name:>16s}: {best[name]['cold']:.1f} s", file=sys.stderr)
                modes.append("cold")
        finally:
            for name, tree in trees.items():
                if tree != here:
                    subprocess.run(["git", "-C", here, "worktree", "remove", "--force", tree], capture_output=True)
    print(f"\nbest of {args.rounds} interleaved rounds, one core each; ratios: this tree over the baseline")
    _table(trees, best, modes)


if __name__ == "__main__":
    main()
