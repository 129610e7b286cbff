"""Equal-budget comparison of the training schemes by the duality gap G (alternating, PSRO, MMD).

Each scheme is trained with 3 seeds (``--seeds``) on the same budget of training games per run
(30000 at ``--scale 1``: the paper's 6 phases of 5000 games):

* ``alternating``: :func:`hydrotheory.learning.phases.train_run`, 6 phases of budget / 6 games;
  checkpoint k = the end of phase k, both agents' policies at that moment;
* ``mmd``: :func:`hydrotheory.learning.mmd.train_mmd_run` (default :class:`MmdConfig`),
  budget games each training both learners; checkpoint k = after k x budget / 6 games;
* ``psro``: :func:`hydrotheory.learning.psro.psro_iterations`, 15 iterations of 2 responses of
  budget / 30 games each; checkpoint k = the meta-Nash mixtures after iteration round(15 k / 6)
  (training games 2 i x budget / 30; the cross-play evaluation games are not training games and
  are not counted).

At every checkpoint (k = 0: the uniform pair, common to all) the duality gap
``G = max_e V(P, e) - min_p V(p, E)`` (:func:`hydrotheory.learning.gap.duality_gap`) is measured
with best responses of ``--br-episodes`` training games each (3000 at scale 1) and
``--eval-episodes`` evaluation games (500 at scale 1); G is a lower bound that grows with that
budget.  The gap's seed is ``child_seed(--gap-seed, k)``, the same for every scheme and training
seed at checkpoint k (common random numbers).  Training seeds: 0 .. seeds - 1 (alternating: run 0
of that seed; PSRO: ``child_seed(seed, 0)``, as ``train --scheme psro`` run 0).

Writes ``schemes.csv`` (one row per scheme, seed and checkpoint) and ``schemes.png`` (G against
training games: the mean over seeds per scheme, the band from the lowest to the highest seed) to
``--out``.  ``--scale`` multiplies the training budget, the best-response budget and the
evaluation games (at least 1 game per chunk, 2 evaluation games), e.g. a smoke run::

    .venv/bin/python benchmarks/schemes.py --scale 0.001 --seeds 2 --set game.Tmax_over_T0=2 --out /tmp/schemes_tiny

The full size (scale 1) trains 9 runs of 30000 games plus 2 x 7 best responses of 3000 games per
run and is hours on this machine; it has not been run here.
"""
from __future__ import annotations

import argparse
import io
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from hydrotheory.agents.policies import load_policy, softmax_policy
from hydrotheory.core.io import atomic_write_bytes, atomic_write_text
from hydrotheory.core.params import Params
from hydrotheory.core.seeding import child_seed
from hydrotheory.learning.gap import duality_gap
from hydrotheory.learning.mmd import MmdConfig, load_mmd_policies, train_mmd_run
from hydrotheory.learning.phases import train_run
from hydrotheory.learning.psro import PsroPlan, psro_iterations
from hydrotheory.learning.runs import policy_path

SCHEMES = ("alternating", "psro", "mmd")
CHECKPOINTS = 6
PSRO_ITERATIONS = 15


def _uniform_pair():
    u = softmax_policy(np.zeros((3, 13)))
    return u, u


def _alternating(params, seed, M, work: Path):
    d = train_run(params, work / f"alt{seed}", run=0, seed=seed, phases=CHECKPOINTS, episodes_per_phase=M,
                  progress=False, checkpoint_every=M, trajectory_every=M, trajectory_last=0)
    out = [(0, *_uniform_pair())]
    for k in range(1, CHECKPOINTS + 1):
        out.append((k * M, load_policy(policy_path(d, k, "pursuer")), load_policy(policy_path(d, k, "evader"))))
    return out


def _mmd(params, seed, M, work: Path):
    d = train_mmd_run(params, work / f"mmd{seed}", MmdConfig(), seed=seed, phases=CHECKPOINTS,
                      episodes_per_phase=M, checkpoint_every=M)
    out = [(0, *_uniform_pair())]
    for k in range(1, CHECKPOINTS + 1):
        pol = load_mmd_policies(d, k * M)
        out.append((k * M, pol["pursuer"], pol["evader"]))
    return out


def _psro(params, seed, e, eval_meta):
    wanted = {round(PSRO_ITERATIONS * k / CHECKPOINTS) for k in range(CHECKPOINTS + 1)}
    out = []

    def keep(i, state):
        if i in wanted:
            P, E = state.mixtures()
            out.append((2 * i * e, P, E))

    psro_iterations(params, PsroPlan(iterations=PSRO_ITERATIONS, episodes=e, eval_episodes=eval_meta,
                                     seed=child_seed(seed, 0)), on_iteration=keep)
    return out


def _figure(table: pd.DataFrame) -> bytes:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(5.5, 3.8), constrained_layout=True)
    for scheme, g in table.groupby("scheme", sort=False):
        s = g.groupby("checkpoint").agg(x=("training_episodes", "mean"), mean=("gap", "mean"), lo=("gap", "min"),
                                        hi=("gap", "max"))
        line, = ax.plot(s.x, s["mean"], marker="o", label=f"{scheme} ({g.seed.nunique()} seeds)")
        ax.fill_between(s.x, s.lo, s.hi, color=line.get_color(), alpha=0.2, lw=0)
    b = table.iloc[0]
    ax.set_xlabel("training games")
    ax.set_ylabel("duality gap G (units of Tmax)")
    ax.set_title(f"best responses of {int(b.br_episodes)} games, {int(b.eval_episodes)} evaluation games",
                 fontsize=9)
    ax.legend(fontsize=8)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=150)
    plt.close(fig)
    return buf.getvalue()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scale", type=float, default=1.0, help="multiplies every budget (1: 30000 training games)")
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--schemes", default=",".join(SCHEMES))
    ap.add_argument("--br-episodes", type=int, default=3000, help="best-response games at scale 1")
    ap.add_argument("--eval-episodes", type=int, default=500, help="evaluation games at scale 1")
    ap.add_argument("--psro-eval-episodes", type=int, default=200, help="PSRO cross-play games at scale 1")
    ap.add_argument("--gap-seed", type=int, default=2023)
    ap.add_argument("--set", dest="overrides", action="append", default=[], metavar="SECTION.FIELD=VALUE")
    ap.add_argument("--out", type=Path, required=True)
    args = ap.parse_args()
    params = Params().with_overrides(args.overrides) if args.overrides else Params()
    schemes = [s for s in args.schemes.split(",") if s]
    if not all(s in SCHEMES for s in schemes) or args.scale <= 0 or args.seeds < 1:
        ap.error(f"--schemes from {SCHEMES}, --scale > 0, --seeds >= 1")
    budget = 30000 * args.scale
    M = max(1, round(budget / CHECKPOINTS))
    e = max(1, round(budget / (2 * PSRO_ITERATIONS)))
    br = max(1, round(args.br_episodes * args.scale))
    ev = max(2, round(args.eval_episodes * args.scale))
    ev_meta = max(2, round(args.psro_eval_episodes * args.scale))
    print(f"budget per run: alternating/mmd {CHECKPOINTS} x {M} games, psro {PSRO_ITERATIONS} x 2 x {e}; "
          f"best responses {br} games, evaluation {ev} games")
    args.out.mkdir(parents=True, exist_ok=True)
    rows, t0 = [], time.time()
    with tempfile.TemporaryDirectory(prefix="schemes-", dir=args.out) as tmp:
        for scheme in schemes:
            for seed in range(args.seeds):
                t = time.time()
                if scheme == "alternating":
                    points = _alternating(params, seed, M, Path(tmp))
                elif scheme == "mmd":
                    points = _mmd(params, seed, M, Path(tmp))
                else:
                    points = _psro(params, seed, e, ev_meta)
                t_train = time.time() - t
                for k, (games, P, E) in enumerate(points):
                    g = duality_gap(params, P, E, episodes=br, eval_episodes=ev, seed=child_seed(args.gap_seed, k))
                    rows.append({"scheme": scheme, "seed": seed, "checkpoint": k, "training_episodes": games,
                                 **{f: getattr(g, f) for f in ("gap", "gap_sem", "upper", "lower", "value")},
                                 "br_episodes": br, "eval_episodes": ev})
                print(f"{scheme} seed {seed}: train {t_train:.0f} s, gaps {time.time() - t - t_train:.0f} s; "
                      "G = " + " ".join(f"{r['gap']:.3f}" for r in rows if r["scheme"] == scheme
                                        and r["seed"] == seed))
    table = pd.DataFrame(rows)
    atomic_write_text(args.out / "schemes.csv", table.to_csv(index=False, float_format="%.17g"))
    atomic_write_bytes(args.out / "schemes.png", _figure(table))
    print(table.groupby(["scheme", "checkpoint"]).gap.agg(["mean", "min", "max"]).to_string())
    print(f"wrote {args.out / 'schemes.csv'} and {args.out / 'schemes.png'} in {time.time() - t0:.0f} s")


if __name__ == "__main__":
    main()
