"""Fig. 2(a): co-evolution of pursuer and evader over alternating learning phases.

For every run, the running average of T/Tmax over ``window`` episodes (centred:
the paper's footnote, "the average over the previous and following 50
episodes"), plotted against the episode count over all phases.  Phase
boundaries are marked by vertical lines and every phase is labelled by its
learner (pursuer phases shaded red, evader phases blue); the randomized
pure-pursuit minimum of Sec. IV.A.1 is a dashed grey line when given.  Runs
are drawn in purple, green and black as in the paper, then further colours, and named as their
folders (run0, run1, ...).

:func:`fig2a_bands` is its companion: the mean over the runs of the same running average with the
95% bootstrap confidence band across runs (:func:`hydrotheory.figures.bands.bootstrap_band`).
"""
from __future__ import annotations

import numpy as np

from hydrotheory.figures import style
from hydrotheory.figures.bands import CONFIDENCE, bootstrap_band

__all__ = ["RUN_COLOURS", "running_mean", "fig2a_coevolution", "fig2a_bands", "run_curves"]

RUN_COLOURS = ("tab:purple", "tab:green", "k", "tab:orange", "tab:cyan", "tab:brown")
_NEEDED = ("run", "phase", "episode", "T_over_Tmax")


def running_mean(x, window: int) -> np.ndarray:
    """Centred moving average of ``x`` over ``window`` points (fewer at the ends, never padded).

    Point i averages x[i - window//2 : i - window//2 + window], clipped to the data.
    """
    x = np.asarray(x, dtype=np.float64)
    c = np.concatenate([[0.0], np.cumsum(x)])
    i = np.arange(len(x))
    lo = np.clip(i - window // 2, 0, len(x))
    hi = np.clip(i - window // 2 + window, 0, len(x))
    return (c[hi] - c[lo]) / (hi - lo)


def _check(episodes, episodes_per_phase, window):
    missing = [c for c in _NEEDED if c not in getattr(episodes, "columns", ())]
    if missing or len(episodes) == 0:
        raise ValueError(f"episodes needs rows with columns {_NEEDED}; missing {missing}")
    for name, value in (("episodes_per_phase", episodes_per_phase), ("window", window)):
        if isinstance(value, bool) or int(value) != value or value < 1:
            raise ValueError(f"{name} must be an integer >= 1, got {value!r}")


def _phases_panel(ax, phases: int, M: int) -> None:
    """Shaded phases with their learners, boundaries as vertical lines."""
    for p in range(1, phases + 1):
        pursuer = p % 2 == 1
        ax.axvspan((p - 1) * M, p * M, color=style.PURSUER if pursuer else style.EVADER, alpha=0.06, lw=0)
        if p > 1:
            ax.axvline((p - 1) * M, color="0.5", lw=0.6)
        ax.text((p - 0.5) * M, 1.07, f"{p}: {'pursuer' if pursuer else 'evader'}", ha="center", va="bottom",
                color=style.PURSUER if pursuer else style.EVADER, fontsize=7)


def _finish(fig, ax, phases, M, window, baseline) -> None:
    if baseline is not None:
        ax.axhline(float(baseline), color="0.45", ls="--", lw=0.9, label=f"pure pursuit {float(baseline):.2f}")
    ax.set_xlim(0, phases * M)
    ax.set_ylim(0.0, 1.05)
    ax.set_xlabel("episode")
    ax.set_ylabel(r"$T/T_{max}$" + f" (running mean, {int(window)})")
    ax.legend(frameon=False, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    fig.tight_layout()


def run_curves(episodes, *, episodes_per_phase, window=100):
    """``{run: (x, running mean of T/Tmax)}``, x the episode count over all phases, run by run."""
    _check(episodes, episodes_per_phase, window)
    M, curves = int(episodes_per_phase), {}
    for run, g in episodes.groupby("run", sort=True):
        g = g.sort_values(["phase", "episode"])
        x = (g["phase"].to_numpy() - 1) * M + g["episode"].to_numpy()
        curves[int(run)] = (x, running_mean(g["T_over_Tmax"].to_numpy(), int(window)))
    return curves


def fig2a_bands(episodes, *, episodes_per_phase, baseline=None, window=100, points=500):
    """The mean over runs of Fig. 2a's running average with its 95% bootstrap band across runs.

    Drawn at about ``points`` episodes (every k-th) that every run has; the legend says how many
    runs the band is over.
    """
    curves = run_curves(episodes, episodes_per_phase=episodes_per_phase, window=window)
    common = np.array(sorted(set.intersection(*(set(x.tolist()) for x, _ in curves.values()))))
    common = common[:: max(1, len(common) // int(points))]
    stack = np.stack([y[np.searchsorted(x, common)] for x, y in curves.values()])
    mean, lo, hi = bootstrap_band(stack)
    M, phases = int(episodes_per_phase), int(episodes["phase"].max())
    fig = style.figure("two", aspect=0.32)
    with style.apply_style():
        ax = fig.add_subplot(1, 1, 1)
        _phases_panel(ax, phases, M)
        ax.fill_between(common, lo, hi, color="tab:purple", alpha=0.3, lw=0,
                        label=f"{CONFIDENCE:.0%} bootstrap band, {len(curves)} runs")
        ax.plot(common, mean, color="tab:purple", lw=0.9, label=f"mean of run{min(curves)}-run{max(curves)}")
        _finish(fig, ax, phases, M, window, baseline)
    return fig


def fig2a_coevolution(episodes, *, episodes_per_phase, baseline=None, window=100):
    """Running average of T/Tmax for every run across phases (Fig. 2a).

    ``episodes``: DataFrame with the episodes.parquet columns (run, phase,
    learner, episode, T, T_over_Tmax, captured), one or more runs;
    ``baseline``: the randomized pure-pursuit minimum <T>/Tmax, drawn dashed.
    """
    curves = run_curves(episodes, episodes_per_phase=episodes_per_phase, window=window)
    M, phases = int(episodes_per_phase), int(episodes["phase"].max())
    fig = style.figure("two", aspect=0.32)
    with style.apply_style():
        ax = fig.add_subplot(1, 1, 1)
        _phases_panel(ax, phases, M)
        for i, (run, (x, y)) in enumerate(curves.items()):
            ax.plot(x, y, color=RUN_COLOURS[i % len(RUN_COLOURS)], lw=0.8, label=f"run{run}")
        _finish(fig, ax, phases, M, window, baseline)
    return fig
