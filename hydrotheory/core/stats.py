"""Mean and standard error, in one place: every table and figure of the package uses these.

>>> mean, sem = mean_sem([0.25, 0.5, 0.75])
>>> mean, round(sem, 6)          # sem = std(ddof=1) / sqrt(3) = 0.25 / sqrt(3)
(0.5, 0.144338)
>>> mean_sem([1.0])[1]
nan
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["mean_sem", "game_summary"]


def mean_sem(values) -> tuple[float, float]:
    """Sample mean and its standard error ``std(ddof=1) / sqrt(n)`` (NaN for fewer than two values)."""
    x = np.asarray(values, dtype=np.float64)
    sem = float(x.std(ddof=1) / math.sqrt(len(x))) if len(x) > 1 else float("nan")
    return float(x.mean()), sem


def game_summary(T, captured, max_decisions: int) -> dict:
    """Mean T/Tmax, its standard error and the capture fraction of one batch of games."""
    mean, sem = mean_sem(np.asarray(T, dtype=np.float64) / max_decisions)
    return {"episodes": len(T), "mean_T_over_Tmax": mean, "sem": sem,
            "capture_fraction": float(np.mean(captured))}
