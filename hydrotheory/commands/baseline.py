"""``hydrotheory baseline``: the randomized pure-pursuit scan of Fig. 4 (Sec. IV.A.1).

Its options, and the checks of their values that ``run`` relies on:
:mod:`hydrotheory.commands.parsers.baseline` (the command line runs them before importing this
module).
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

from hydrotheory.agents.policies import MAX_PERSISTENCY, load_policy, random_policy
from hydrotheory.analysis.baseline import best_persistency, check_scan, parse_np_list, pure_pursuit_scan
from hydrotheory.commands._common import check_output_dir, default_workers, params_from_args
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.io import atomic_write_text
from hydrotheory.core.stats import game_summary
from hydrotheory.figures import style
from hydrotheory.figures.fig4_pure_pursuit import fig4_pure_pursuit_scan
from hydrotheory.sim.game import play_episodes

SCAN_FILE = "pure_pursuit_scan.csv"
FIGURE_STEM = "fig4_pure_pursuit"


def _n_p_values(text: str) -> tuple:
    n_p = parse_np_list(text)
    too_big = [v for v in n_p if v > MAX_PERSISTENCY]
    if too_big:
        raise HydrotheoryError(f"--np: N_p must be an integer in [1, {MAX_PERSISTENCY}], got {too_big[0]}")
    return n_p


def _check_outputs(args) -> None:
    """The folder and every file the scan will write, before any game."""
    check_output_dir(args.out, "--out", parents=True)
    out = Path(args.out)
    names = [SCAN_FILE] + ([f"{FIGURE_STEM}.pdf", f"{FIGURE_STEM}.png"] if args.figure else [])
    for name in names:
        if (out / name).is_dir():
            raise HydrotheoryError(f"--out {args.out!r}: {name} there is a folder; the scan writes a file of that name")


def run(args: argparse.Namespace) -> int:
    params = params_from_args(args)
    n_p = _n_p_values(args.n_p)
    check_scan(n_p, args.episodes)
    learned = load_policy(args.learned, "pursuer", args.allow_role_swap) if args.learned else None
    _check_outputs(args)
    return _scan(params, n_p, learned, args)


def _scan(params, n_p, learned, args) -> int:
    workers = args.workers or default_workers()
    t0 = time.perf_counter()
    scan = pure_pursuit_scan(params, n_p, args.episodes, seed=args.seed, workers=workers, progress=True)
    out = Path(args.out)
    atomic_write_text(out / SCAN_FILE, scan.to_csv(index=False, float_format="%.17g"))
    best = best_persistency(scan)
    print(f"wrote {out / SCAN_FILE} ({len(scan)} N_p x {args.episodes} games, "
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
        paths = style.save(fig4_pure_pursuit_scan(scan, learned=lp), out / FIGURE_STEM)
        print("wrote " + ", ".join(paths))
    return 0
