"""The lockstep kernel against the per-game path, in one interleaved run on one core.

Prints two tables:

* ``kernel``: decisions per second of ``play_episodes`` over ``--games`` random-vs-random games
  of the paper (in one fresh interpreter per measurement, after a warm-up), per-game path
  (``lockstep=False``) and lockstep path, without and with strategy labels, and their ratio;
* ``simulate``: wall seconds of a whole ``hydrotheory simulate --pursuer random --evader random
  --episodes N --workers 1`` process (the CSV written, labels included, numba cache warm) with
  ``HYDROTHEORY_LOCKSTEP=1`` and ``=0``, and of a baseline commit (``--baseline``, checked out in
  a temporary worktree; empty: none).

Rounds interleave the variants (old, new, old, new, ...) because the machine's speed drifts over
minutes: compare the ratios of one run.  Each table shows the best of the rounds.

    .venv/bin/python benchmarks/lockstep.py [--games 512] [--episodes 3000] [--rounds 2]
                                           [--baseline fec5eee] [--core 1]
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
import sys, time
games, lockstep, labels = int(sys.argv[1]), sys.argv[2] == "1", sys.argv[3] == "1"
from hydrotheory.agents.policies import random_policy
from hydrotheory.core.params import Params
from hydrotheory.sim.game import play_episodes
p, r = Params(), random_policy()
play_episodes(p, r, r, 4, seed=1, lockstep=lockstep, labels=labels)       # warm-up: load the cache
t0 = time.perf_counter()
T = play_episodes(p, r, r, games, seed=0, lockstep=lockstep, labels=labels)[0]
print(T.sum() / (time.perf_counter() - t0))
"""


def _pinned(cmd: list, core: int) -> list:
    return (["taskset", "-c", str(core)] + cmd) if shutil.which("taskset") else cmd


def kernel_rate(tree: str, games: int, lockstep: bool, labels: bool, core: int) -> float:
    """Decisions per second of ``play_episodes`` in a fresh interpreter."""
    env = dict(os.environ, PYTHONPATH=tree, OMP_NUM_THREADS="1")
    out = subprocess.run(_pinned([sys.executable, "-c", MEASURE, str(games), str(int(lockstep)), str(int(labels))],
                                 core), env=env, capture_output=True, text=True, check=True, cwd=tree)
    return float(out.stdout.strip().splitlines()[-1])


def simulate_seconds(tree: str, episodes: int, lockstep: bool, core: int, out: str) -> float:
    """Wall seconds of a whole ``simulate --episodes`` process."""
    env = dict(os.environ, PYTHONPATH=tree, OMP_NUM_THREADS="1", HYDROTHEORY_LOCKSTEP="1" if lockstep else "0")
    cmd = [sys.executable, "-m", "hydrotheory.cli", "simulate", "--pursuer", "random", "--evader", "random",
           "--episodes", str(episodes), "--seed", "0", "--workers", "1", "--out", out]
    t0 = time.perf_counter()
    subprocess.run(_pinned(cmd, core), env=env, capture_output=True, check=True, cwd=tree)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--games", type=int, default=512, help="games of the kernel measurement")
    ap.add_argument("--episodes", type=int, default=3000, help="episodes of the simulate process")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--baseline", default="fec5eee", help="commit whose simulate to time as well ('' for none)")
    ap.add_argument("--core", type=int, default=1, help="the core every measurement is pinned to")
    args = ap.parse_args()
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    with tempfile.TemporaryDirectory() as tmp:
        trees = {"lockstep": (here, True), "per-game": (here, False)}
        if args.baseline:
            wt = os.path.join(tmp, "base")
            subprocess.run(["git", "-C", here, "worktree", "add", "--detach", wt, args.baseline], check=True,
                           capture_output=True)
            trees[args.baseline] = (wt, False)
        try:
            for name, (tree, on) in trees.items():     # warm (or fill) each tree's numba cache
                simulate_seconds(tree, 1, on, args.core, os.path.join(tmp, "warm.csv"))
            kernel, whole = {}, {}
            for r in range(args.rounds):
                for labels in (False, True):
                    for on in (False, True):
                        v = kernel_rate(here, args.games, on, labels, args.core)
                        key = (on, labels)
                        kernel[key] = max(kernel.get(key, 0.0), v)
                        print(f"round {r + 1} kernel lockstep={on} labels={labels}: {v:12,.0f} decisions/s",
                              file=sys.stderr)
                for name in reversed(list(trees)):
                    tree, on = trees[name]
                    s = simulate_seconds(tree, args.episodes, on, args.core, os.path.join(tmp, f"{name}.csv"))
                    whole[name] = min(whole.get(name, float("inf")), s)
                    print(f"round {r + 1} simulate {name}: {s:.2f} s", file=sys.stderr)
            same = open(os.path.join(tmp, "lockstep.csv"), "rb").read() == open(os.path.join(tmp, "per-game.csv"),
                                                                                 "rb").read()
        finally:
            if args.baseline:
                subprocess.run(["git", "-C", here, "worktree", "remove", "--force", trees[args.baseline][0]],
                               capture_output=True)
    print(f"\nbest of {args.rounds} interleaved rounds, core {args.core}")
    print(f"{'kernel, ' + str(args.games) + ' games':<28s}{'per-game':>14s}{'lockstep':>14s}{'ratio':>8s}")
    for labels in (False, True):
        old, new = kernel[(False, labels)], kernel[(True, labels)]
        print(f"{'decisions/s, labels ' + ('on' if labels else 'off'):<28s}{old:14,.0f}{new:14,.0f}{new / old:8.2f}")
    print(f"\n{'simulate --episodes ' + str(args.episodes):<28s}{'seconds':>14s}{'lockstep over it':>18s}")
    for name, s in whole.items():
        print(f"{name:<28s}{s:14.2f}{whole['lockstep'] and s / whole['lockstep']:18.2f}")
    print(f"CSV of lockstep on and off byte-identical: {same}")


if __name__ == "__main__":
    main()
