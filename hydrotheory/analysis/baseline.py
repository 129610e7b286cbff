r"""Randomized pure pursuit scanned over its persistency N_p (Sec. IV.A.1, Fig. 4).

The pursuer heads for the evader (:math:`\Phi_e = 0`) or for its image
(:math:`\Phi_e = \pi`), redrawing the target with probability 1/2 every N_p
decisions (:func:`hydrotheory.agents.policies.pure_pursuit_policy`); the evader is
uniform random.  For each N_p the scan plays ``episodes`` games and reports the
mean of T/Tmax, its standard error (sample standard deviation / sqrt(n)) and
the fraction of captures.  The paper finds the minimum
:math:`\langle T\rangle/T_{max} \approx 0.4` near N_p = 400.

Every N_p uses the same root seed, so the games of different points start
from the same configurations (common random numbers: the differences between
points are less noisy than the points themselves).  Results do not depend on
the number of worker processes.
"""
from __future__ import annotations

import math

import numpy as np

from hydrotheory.analysis.defaults import DEFAULT_EPISODES, DEFAULT_NP
from hydrotheory.core.errors import HydrotheoryError
import pandas as pd
from hydrotheory.sim.game import play_episodes
from hydrotheory.agents.policies import pure_pursuit_policy, random_policy
from hydrotheory.core.stats import game_summary
from tqdm.auto import tqdm

__all__ = ["DEFAULT_NP", "DEFAULT_EPISODES", "SCAN_COLUMNS", "parse_np_list", "check_scan",
           "pure_pursuit_scan", "best_persistency"]

SCAN_COLUMNS = ("N_p", "episodes", "mean_T_over_Tmax", "sem", "capture_fraction")


def parse_np_list(text: str) -> tuple[int, ...]:
    """'1,5,20' -> (1, 5, 20); refuses anything but integers >= 1."""
    items = [t.strip() for t in str(text).split(",")]
    try:
        values = tuple(int(t) for t in items)
    except ValueError:
        raise HydrotheoryError(f"--np expects comma-separated integers >= 1, got {text!r}") from None
    check_scan(values, 1)
    return values


def check_scan(n_p_values, episodes) -> None:
    """Refuse an empty grid, N_p < 1 or non-integer, repeated N_p, or episodes < 1."""
    values = list(n_p_values)
    if not values:
        raise HydrotheoryError("N_p grid is empty; give at least one integer N_p >= 1")
    for v in values:
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
            raise HydrotheoryError(f"N_p values must be integers >= 1, got {v!r}")
    if len(set(values)) != len(values):
        raise HydrotheoryError(f"N_p values must be distinct, got {values}")
    if isinstance(episodes, bool) or not isinstance(episodes, (int, np.integer)) or episodes < 1:
        raise HydrotheoryError(f"episodes must be an integer >= 1, got {episodes!r}")


def pure_pursuit_scan(params, n_p_values=DEFAULT_NP, episodes: int = DEFAULT_EPISODES, seed: int = 0,
                      workers: int = 1, progress: bool = False):
    """The Fig. 4 scan as a DataFrame with columns :data:`SCAN_COLUMNS`, one row per N_p."""


    values = [int(v) if isinstance(v, (np.integer,)) else v for v in n_p_values]
    check_scan(values, episodes)
    rows = []
    bar = None
    if progress:
        bar = tqdm(total=len(values), unit="N_p", desc="pure-pursuit scan")
    try:
        for n_p in values:
            T, cap = play_episodes(params, pure_pursuit_policy(n_p), random_policy(), int(episodes),
                                   seed=seed, workers=workers, progress=progress)
            rows.append({"N_p": int(n_p), **game_summary(T, cap, params.max_decisions)})
            if bar is not None:
                bar.update(1)
                bar.set_postfix(N_p=n_p, T=f"{rows[-1]['mean_T_over_Tmax']:.3f}")
    finally:
        if bar is not None:
            bar.close()
    return pd.DataFrame(rows, columns=list(SCAN_COLUMNS))


def best_persistency(scan):
    """The row of the scan with the smallest mean T/Tmax (first one on ties)."""
    return scan.loc[scan["mean_T_over_Tmax"].idxmin()]
