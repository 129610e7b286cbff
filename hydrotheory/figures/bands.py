"""95% bootstrap confidence bands of a mean across runs (or seeds), drawn around the mean curve.

:func:`bootstrap_band` is the percentile bootstrap of the mean (Efron and Tibshirani 1993,
Sec. 13.3; the interval estimate of rliable, Agarwal et al. 2021, for one task): resample the
runs with replacement ``resamples`` times, take the mean curve of each resample, and the band is the
``(1 - confidence) / 2`` and ``(1 + confidence) / 2`` quantiles of those means, point by point.
With few runs the band is narrow and rough (three runs have ten distinct resamples); the
figures say how many runs each band is over.
"""
from __future__ import annotations

import numpy as np

__all__ = ["bootstrap_band", "CONFIDENCE", "RESAMPLES"]

CONFIDENCE = 0.95
RESAMPLES = 2000


def bootstrap_band(samples, *, confidence: float = CONFIDENCE, resamples: int = RESAMPLES, seed: int = 0):
    """``(mean, lo, hi)`` of ``samples`` (runs along axis 0, points along the rest).

    The percentile bootstrap interval of the mean over the runs at each point; one run gives
    ``lo = hi = mean``.  NaN-free input only: a point missing in one run has no band.
    """
    x = np.asarray(samples, dtype=np.float64)
    if x.ndim == 0 or x.shape[0] < 1 or not np.all(np.isfinite(x)):
        raise ValueError(f"samples must be finite with at least one run along axis 0, got shape {x.shape}")
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must lie in (0, 1), got {confidence}")
    if int(resamples) != resamples or resamples < 1:
        raise ValueError(f"resamples must be an integer >= 1, got {resamples}")
    n = x.shape[0]
    mean = x.mean(axis=0)
    if n == 1:
        return mean, mean.copy(), mean.copy()
    # Counts of each run in each resample: the resampled mean is a weighted mean, which needs
    # (resamples, n) numbers instead of (resamples, n, points).
    counts = np.random.default_rng(seed).multinomial(n, np.full(n, 1.0 / n), size=int(resamples))
    means = counts @ x.reshape(n, -1) / n
    alpha = (1.0 - confidence) / 2.0
    lo, hi = np.quantile(means, [alpha, 1.0 - alpha], axis=0)
    return mean, lo.reshape(mean.shape), hi.reshape(mean.shape)
