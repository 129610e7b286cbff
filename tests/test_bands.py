"""The percentile-bootstrap band of a mean across runs, and the figures that draw it."""
import matplotlib
import numpy as np
import pandas as pd
import pytest
from scipy import stats

from hydrotheory.figures.bands import bootstrap_band
from hydrotheory.figures.fig2_coevolution import fig2a_bands, run_curves

matplotlib.use("Agg")


def test_two_runs_band_spans_the_two_runs():
    # Two runs: a resample's mean is a (1/4), (a + b)/2 (1/2) or b (1/4), so the 2.5% and 97.5%
    # quantiles of the resampled means are the two runs themselves, point by point.
    a = np.array([0.1, 0.5, 0.9, 0.3])
    b = np.array([0.4, 0.2, 0.9, 0.7])
    mean, lo, hi = bootstrap_band(np.stack([a, b]), resamples=4000)
    np.testing.assert_array_equal(mean, (a + b) / 2)
    np.testing.assert_array_equal(lo, np.minimum(a, b))
    np.testing.assert_array_equal(hi, np.maximum(a, b))


def test_agrees_with_scipy_percentile_bootstrap():
    x = np.random.default_rng(3).gamma(2.0, size=(12, 3))    # skewed: the interval is not symmetric
    _, lo, hi = bootstrap_band(x, resamples=20000, seed=1)
    ref = stats.bootstrap((x,), np.mean, axis=0, method="percentile", confidence_level=0.95,
                          n_resamples=20000, random_state=np.random.default_rng(2))
    width = ref.confidence_interval.high - ref.confidence_interval.low
    # Two independent Monte Carlo estimates of the same quantiles: a few percent of the width apart.
    np.testing.assert_allclose(lo, ref.confidence_interval.low, atol=0.03 * width.max())
    np.testing.assert_allclose(hi, ref.confidence_interval.high, atol=0.03 * width.max())
    assert np.all(hi - x.mean(0) != x.mean(0) - lo)           # not a mean +- symmetric half-width


def test_band_is_seeded_contains_the_mean_and_narrows_with_confidence():
    x = np.random.default_rng(0).normal(size=(6, 5))
    m1, lo1, hi1 = bootstrap_band(x, seed=7)
    m2, lo2, hi2 = bootstrap_band(x, seed=7)
    np.testing.assert_array_equal(np.stack([lo1, hi1]), np.stack([lo2, hi2]))
    assert np.all((lo1 <= m1) & (m1 <= hi1))
    _, lo5, hi5 = bootstrap_band(x, seed=7, confidence=0.5)
    assert np.all(hi5 - lo5 < hi1 - lo1)


def test_one_run_has_no_width_and_bad_input_is_refused():
    m, lo, hi = bootstrap_band([[0.2, 0.3]])
    np.testing.assert_array_equal(lo, m) and np.testing.assert_array_equal(hi, m)
    for bad, kw in (([[np.nan, 1.0], [0.0, 1.0]], {}), ([[1.0]], {"confidence": 1.0}), ([[1.0]], {"resamples": 0})):
        with pytest.raises(ValueError):
            bootstrap_band(bad, **kw)


def test_fig2a_band_is_the_bootstrap_of_the_runs_running_means():
    rng = np.random.default_rng(4)
    rows = [(run, p, k, rng.random()) for run in range(3) for p in (1, 2) for k in range(30)]
    df = pd.DataFrame(rows, columns=["run", "phase", "episode", "T_over_Tmax"])
    fig = fig2a_bands(df, episodes_per_phase=30, window=5, points=60)
    ax = fig.axes[0]
    band = [c for c in ax.collections if "bootstrap band, 3 runs" in c.get_label()]
    assert len(band) == 1
    curves = run_curves(df, episodes_per_phase=30, window=5)
    stack = np.stack([y for _, y in curves.values()])
    _, lo, hi = bootstrap_band(stack)
    verts = band[0].get_paths()[0].vertices
    assert np.isclose(verts[:, 1].min(), lo.min()) and np.isclose(verts[:, 1].max(), hi.max())
    mean_line = [ln for ln in ax.get_lines() if ln.get_label() == "mean of run0-run2"]
    assert len(mean_line) == 1
    np.testing.assert_allclose(mean_line[0].get_ydata(), stack.mean(0))
    matplotlib.pyplot.close(fig)
