"""Targets of the learner: phase-1 quality, evader counter-learning, speed, memory, disk.

    nice .venv/bin/python benchmarks/training.py --out /tmp/paper_runs           # train + report
    nice .venv/bin/python benchmarks/training.py --out /tmp/paper_runs --report  # report an existing run
    nice .venv/bin/python benchmarks/training.py --tune                          # hyperparameter scan

Training is ``phases.train_runs`` (what ``hydrotheory train`` calls) with the
paper's plan: 3 runs x 6 phases x 5000 episodes, seed 0, one process per run.  The report prints the wall time, decisions per second (sum of T over
all episodes / wall time), the peak resident memory of the worker processes
(``resource.getrusage(RUSAGE_CHILDREN).ru_maxrss``: the largest child, i.e.
an upper bound per run), the size of each run directory, the per-phase table
(mean T/Tmax of the last 500 episodes, sem) and the frozen phase-1 pursuer of
each run against the uniform evader on 1000 fresh games (seeds 10_000 + run,
disjoint from training streams, which are keyed by (seed, run, phase, episode)).

How the LearnerParams defaults were chosen
------------------------------------------
The paper does not print its hyperparameters.  An earlier session chose the
defaults (alpha_critic = alpha_advantage = 0.01, alpha_actor = 1e-4,
lam = 0.95, gamma = 0.99, ridge = 0.01, scale_Rhat = 1/8, scale_omega = 1/16)
by short phase-1 experiments whose log was not kept.  ``--tune`` redoes the
check: each hyperparameter is varied one at a time around the defaults and
the pursuer is trained for 3000 episodes against the uniform evader, seeds
0, 1, 2, scoring the mean T/Tmax of the last 500 episodes (lower is better;
per-seed sem about 0.01).  Measured 2026-12-13 with this script::

    config                   seed 0 seed 1 seed 2   mean
    default                  0.149  0.168  0.157    0.158
    alpha_actor=3e-05        0.157  0.153  0.172    0.161
    alpha_actor=0.0003       0.258  0.175  0.178    0.204
    alpha_critic=0.003       0.161  0.299  0.166    0.209
    alpha_critic=0.03        0.151  0.179  0.155    0.162
    alpha_advantage=0.003    0.169  0.134  0.147    0.150
    alpha_advantage=0.03     0.154  0.161  0.160    0.158
    lam=0.8                  0.156  0.142  0.145    0.148
    lam=0.99                 0.176  0.155  0.154    0.162
    ridge=0                  0.760  0.831  0.775    0.788
    ridge=0.1                0.171  0.162  0.176    0.170
    gamma=0.98               0.145  0.142  0.134    0.140
    gamma=0.995              0.163  0.156  0.131    0.150

Reading: the defaults sit on a plateau; no single change is better by more
than the seed-to-seed spread, a 3x larger actor step or a 3x smaller critic
step makes some seeds lock into a poor policy, and without the ridge the
advantage weights drift and the pursuer never learns (0.79).  This scan was
measured before ``xi_bound`` existed, i.e. with B = 0 (no projection).

The actor bound B (``learner.xi_bound``, Bhatnagar's projection Gamma)
----------------------------------------------------------------------
Paper-sized runs (``hydrotheory train --runs 3 --phases 6
--episodes-per-phase 5000 --seed 0``, 2-core machine shared with other jobs),
mean T/Tmax of the last 500 episodes (sem <= 0.02), 2026-12-13::

    B = 0 (no projection)        B = 2                  B = 3                  B = 4 (default)
    ph  run0  run1  run2         run0  run1  run2       run0  run1  run2       run0  run1  run2
    1P  0.158 0.157 0.165        0.210 0.268 0.239      0.191 0.208 0.167      0.173 0.165 0.173
    2E  1.000 1.000 1.000        0.999 0.980 0.958      1.000 1.000 1.000      1.000 1.000 1.000
    3P  0.498 1.000 1.000        0.298 0.344 0.336      1.000 0.516 1.000      1.000 0.163 0.566
    4E  0.798 1.000 1.000        0.983 0.798 0.617      1.000 0.996 1.000      1.000 0.975 0.858
    5P  0.771 1.000 1.000        0.378 0.222 0.327      1.000 0.074 1.000      1.000 0.676 0.112
    6E  0.769 1.000 1.000        0.997 0.999 1.000      1.000 1.000 1.000      1.000 0.972 0.916

Without the bound every phase-2 evader twirls (one turn direction ~100% of
its decisions: the paper's "twirling trap", Fig. 2(l)-(m), which the paper
finds only in later phases) and the near-deterministic pursuers of runs 1
and 2 (mean max_a pi 0.97-0.99 along their games) capture in 0 of the 5000
games of phase 3, so they see return -Tmax in every game and never learn
again; a uniform-random pursuer captures the same run-1 evader in 48% of 200
games.  A smaller actor step (alpha_actor = 3e-5, B = 0, run 1) stays
trapped (0.154, 0.974, 0.996).  B = 2 never traps but misses the phase-1
target in 2 runs; B = 3 and B = 4 meet it, B = 4 with 2 of 3 runs
co-evolving.  Which runs get trapped varies with B, so this is one seed's
evidence, not a tuned optimum.

B = 0 run, learner's action frequencies (0, +, -) in the last 10 sampled
episodes of each phase::

    run 0: 1: .60 .20 .20 | 2: .00 1.0 .00 | 3: .93 .02 .05 | 4: .97 .02 .02 | 5: 1.0 .00 .00 | 6: .97 .01 .01
    run 1: 1: .52 .24 .24 | 2: .00 .00 1.0 | 3: .34 .66 .00 | 4: .00 .00 1.0 | 5: .34 .66 .00 | 6: .00 .00 1.0
    run 2: 1: .00 .50 .50 | 2: .03 .97 .00 | 3: .00 .18 .82 | 4: .04 .96 .00 | 5: .00 .18 .82 | 6: .04 .96 .00

Speed and size (same command): B = 0, 2 worker processes (the earlier
default), load average 4-6 from other jobs: wall 709.7 s, 3.70e8 decisions
(5.2e5 per wall second, 8.0e5 per CPU second: 460 s user), largest worker
274 MiB RSS, run directories 22-28 MiB.  B = 3, 3 processes, load ~1: wall
221.5 s (195% CPU, 431 s user).  B = 4 (defaults, kept as /tmp/paper_runs),
3 processes, load ~3: wall 254.2 s (181% CPU, 458 s user), 3.43e8 decisions
(1.35e6 per wall second, 7.5e5 per CPU second), peak RSS of the process tree
423 MB (``/usr/bin/time -v``), run directories 20-28 MiB with 180 sampled
trajectories each.  Its frozen phase-1 pursuers against the uniform evader,
1000 fresh games: 0.187, 0.180, 0.165 (sem 0.007-0.008); learner's action
frequencies (0, +, -) in the last sampled episodes of each phase::

    run 0: 1: .24 .38 .38 | 2: .00 .00 1.0 | 3: .31 .68 .02 | 4: .00 .00 1.0 | 5: .31 .68 .01 | 6: .00 .00 1.0
    run 1: 1: .00 .50 .50 | 2: .14 .00 .86 | 3: .00 .53 .47 | 4: .04 .33 .62 | 5: .00 .46 .54 | 6: .03 .69 .28
    run 2: 1: .23 .39 .38 | 2: .31 .01 .68 | 3: .04 .57 .39 | 4: .42 .00 .58 | 5: .21 .41 .39 | 6: .20 .44 .37
"""
from __future__ import annotations

import argparse
import resource
import sys
import time
from pathlib import Path

TUNE_GRID = {
    "alpha_actor": (3e-5, 3e-4),
    "alpha_critic": (0.003, 0.03),
    "alpha_advantage": (0.003, 0.03),
    "lam": (0.8, 0.99),
    "ridge": (0.0, 0.1),
    "gamma": (0.98, 0.995),
}


def _du(path: Path) -> int:
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file())


def train(out: Path, runs: int, phases: int, episodes: int, seed: int) -> float:
    from hydrotheory.core.params import Params
    from hydrotheory.learning.phases import train_runs

    t0 = time.perf_counter()
    train_runs(Params(), out, runs_=runs, seed=seed, phases=phases, episodes_per_phase=episodes, progress=True)
    wall = time.perf_counter() - t0
    rss = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    rss_self = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"\nwall time {wall:.1f} s; peak RSS largest worker {rss:.0f} MiB, parent {rss_self:.0f} MiB")
    return wall


def report(out: Path, wall: float | None, eval_games: int) -> None:
    import numpy as np
    import pandas as pd

    from hydrotheory.sim.game import play_episodes
    from hydrotheory.core.params import Params
    from hydrotheory.agents.policies import random_policy
    from hydrotheory.learning.runs import load_runs, phase_summary

    params = Params()
    data = load_runs(out)
    episodes = pd.concat([r.episodes for r in data], ignore_index=True)
    decisions = int(episodes["T"].sum())
    print(f"{len(data)} runs, {len(episodes)} episodes, {decisions} decisions")
    if wall is not None:
        print(f"decisions per second (all runs, wall): {decisions / wall:.3g}")
    for r in data:
        print(f"run {r.run}: directory {_du(r.path) / 2**20:.1f} MiB, {len(r.trajectories)} trajectories, "
              f"started {r.manifest['started']}, finished {r.manifest['finished']}")
    table = phase_summary(episodes, last=500)
    wide = table.pivot(index="phase", columns="run", values="mean_T_over_Tmax")
    wide.insert(0, "learner", [("pursuer", "evader")[(p - 1) % 2] for p in wide.index])
    print("\nmean T/Tmax, last 500 episodes of each phase (sem <= "
          f"{table['sem'].max():.3f}):")
    print(wide.to_string(float_format=lambda x: f"{x:.3f}"))
    p1 = table[table.phase == 1].set_index("run")["mean_T_over_Tmax"]
    p2 = table[table.phase == 2].set_index("run")["mean_T_over_Tmax"]
    print("\nphase 1 <= 0.22 in every run:", bool((p1 <= 0.22).all()),
          "| phase 2 >= 2 x phase 1 in runs:", [int(r) for r in p1.index if p2.get(r, 0) >= 2 * p1[r]])
    print("\nlearner's action frequencies (0, +, -) in the last sampled episodes of each phase:")
    for r in data:
        cells = []
        for phase in sorted({t.phase for t in r.trajectories}):
            col = 10 if phase % 2 == 1 else 11              # action_p / action_e
            last = sorted((t for t in r.trajectories if t.phase == phase), key=lambda t: t.episode)[-10:]
            acts = np.concatenate([t.data[:-1, col] for t in last]).astype(int)
            cells.append(f"{phase}: " + " ".join(f"{f:.2f}" for f in np.bincount(acts, minlength=3) / len(acts)))
        print(f"  run {r.run}: " + " | ".join(cells))
    for r in data:
        if (1, "pursuer") not in r.policies:
            continue
        T, cap = play_episodes(params, r.policies[(1, "pursuer")], random_policy(), eval_games,
                               seed=10_000 + r.run, workers=1)
        x = T / params.max_decisions
        print(f"run {r.run}: frozen phase-1 pursuer vs uniform evader, {eval_games} fresh games: "
              f"T/Tmax = {x.mean():.3f} +- {x.std(ddof=1) / np.sqrt(len(x)):.3f}, captured {cap.mean():.3f}")


def tune(episodes: int, seeds: int) -> None:
    """One-at-a-time scan around the LearnerParams defaults (phase 1, last 500 episodes)."""
    import dataclasses

    import numpy as np

    from hydrotheory.core.params import Params
    from hydrotheory.agents.policies import random_policy
    from hydrotheory.learning.training import train_learner

    base = Params()
    configs = [("default", base.learner)]
    for name, values in TUNE_GRID.items():
        configs += [(f"{name}={v:g}", dataclasses.replace(base.learner, **{name: v})) for v in values]
    print(f"phase 1, {episodes} episodes, seeds 0..{seeds - 1}; mean T/Tmax of the last 500 episodes")
    for label, learner in configs:
        p = dataclasses.replace(base, learner=learner)
        scores = []
        for s in range(seeds):
            res = train_learner(p, "pursuer", random_policy(), episodes, seed=s)
            scores.append((res.T[-500:] / p.max_decisions).mean())
        print(f"  {label:24s} " + " ".join(f"{x:.3f}" for x in scores) + f"   mean {np.mean(scores):.3f}",
              flush=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("/tmp/paper_runs"))
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--phases", type=int, default=6)
    ap.add_argument("--episodes-per-phase", type=int, default=5000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--eval-games", type=int, default=1000)
    ap.add_argument("--report", action="store_true", help="only report an existing run directory")
    ap.add_argument("--tune", action="store_true", help="hyperparameter scan instead of the paper run")
    ap.add_argument("--tune-episodes", type=int, default=3000)
    ap.add_argument("--tune-seeds", type=int, default=3)
    args = ap.parse_args(argv)
    if args.tune:
        tune(args.tune_episodes, args.tune_seeds)
        return 0
    wall = None
    if not args.report:
        wall = train(args.out, args.runs, args.phases, args.episodes_per_phase, args.seed)
    report(args.out, wall, args.eval_games)
    return 0


if __name__ == "__main__":
    sys.exit(main())
