"""``hydrotheory baseline``: the randomized pure-pursuit scan of Fig. 4 (Sec. III.A.1)."""
from __future__ import annotations

import argparse
import os

from hydrotheory.commands._common import add_param_options, default_workers, params_from_args
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.analysis.baseline import check_scan, parse_np_list
import time
from pathlib import Path
from hydrotheory.analysis.baseline import best_persistency, pure_pursuit_scan
from hydrotheory.core.stats import game_summary
from hydrotheory.core.io import atomic_write_text
from hydrotheory.agents.policies import load_policy
from hydrotheory.sim.game import play_episodes
from hydrotheory.agents.policies import random_policy
from hydrotheory.figures import style
from hydrotheory.figures.fig4_pure_pursuit import fig4_pure_pursuit_scan

DEFAULT_NP_TEXT = "1,5,20,50,100,200,400,800,1600,5000"


def register(sub) -> None:
    p = sub.add_parser(
        "baseline", help="randomized pure-pursuit scan over the persistency N_p (Fig. 4)",
        description="Play the randomized pure pursuer against the uniform-random evader for each N_p "
                    "and write DIR/pure_pursuit_scan.csv (N_p, episodes, mean_T_over_Tmax, sem, "
                    "capture_fraction).")
    p.add_argument("--np", dest="n_p", default=DEFAULT_NP_TEXT, metavar="LIST",
                   help=f"comma-separated persistencies (default {DEFAULT_NP_TEXT})")
    p.add_argument("--episodes", type=int, default=2000, metavar="N", help="games per N_p (default 2000)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (created if needed)")
    p.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    p.add_argument("--learned", metavar="POLICY.npz",
                   help="also play this learned pursuer against the random evader (same seed) "
                        "and draw it on the figure")
    p.add_argument("--figure", action="store_true", help="also write DIR/fig4_pure_pursuit.pdf/.png")
    add_param_options(p)
    p.set_defaults(func=run)


def check_output_dir(path: str) -> None:
    """Refuse an output folder that cannot be created or written, before any work."""
    path = os.path.abspath(path)
    if os.path.exists(path) and not os.path.isdir(path):
        raise HydrotheoryError(f"--out {path!r} exists and is not a folder")
    probe = path
    while not os.path.exists(probe):
        probe = os.path.dirname(probe)
    if not os.path.isdir(probe) or not os.access(probe, os.W_OK | os.X_OK):
        raise HydrotheoryError(f"--out {path!r} cannot be created: {probe!r} is not a writable folder")


def run(args: argparse.Namespace) -> int:

    params = params_from_args(args)
    n_p = parse_np_list(args.n_p)
    check_scan(n_p, args.episodes)
    if args.workers is not None and args.workers < 1:
        raise HydrotheoryError(f"--workers must be >= 1, got {args.workers}")
    learned = None
    if args.learned:
        learned = load_policy(args.learned)
    check_output_dir(args.out)
    return _scan(params, n_p, learned, args)


def _scan(params, n_p, learned, args) -> int:


    workers = args.workers or default_workers()
    t0 = time.perf_counter()
    scan = pure_pursuit_scan(params, n_p, args.episodes, seed=args.seed, workers=workers, progress=True)
    out = Path(args.out)
    atomic_write_text(out / "pure_pursuit_scan.csv", scan.to_csv(index=False, float_format="%.17g"))
    best = best_persistency(scan)
    print(f"wrote {out / 'pure_pursuit_scan.csv'} ({len(scan)} N_p x {args.episodes} games, "
          f"{time.perf_counter() - t0:.1f} s, {workers} workers)")
    print(f"minimum <T>/Tmax = {best['mean_T_over_Tmax']:.4f} +- {best['sem']:.4f} (sem) at N_p = {int(best['N_p'])}, "
          f"capture fraction {best['capture_fraction']:.3f}")
    learned_point = None
    if learned is not None:

        T, cap = play_episodes(params, learned, random_policy(), args.episodes, seed=args.seed,
                               workers=workers, progress=True)
        learned_point = game_summary(T, cap, params.max_decisions)
        print(f"learned pursuer {learned.name}: <T>/Tmax = {learned_point['mean_T_over_Tmax']:.4f} "
              f"+- {learned_point['sem']:.4f} (sem)")
    if args.figure:

        lp = None if learned_point is None else (learned_point["mean_T_over_Tmax"], learned_point["sem"])
        paths = style.save(fig4_pure_pursuit_scan(scan, learned=lp), out / "fig4_pure_pursuit")
        print("wrote " + ", ".join(paths))
    return 0
