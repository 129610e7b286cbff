"""Fig. 4: <T>/Tmax of the randomized pure pursuit against its persistency N_p.

Circles with standard-error bars (the scan of :func:`hydrotheory.analysis.baseline.pure_pursuit_scan`),
a black line at the best N_p's value (given, from :func:`hydrotheory.analysis.baseline.best_persistency`), and, when given, a red dashed line at a
learned pursuer's <T>/Tmax (with a shaded band for its standard error).
"""
from __future__ import annotations

from hydrotheory.figures import style

__all__ = ["fig4_pure_pursuit_scan"]

#: The scan's columns the figure draws.
_DRAWN = ("N_p", "mean_T_over_Tmax", "sem")


def _learned(learned):
    if learned is None:
        return None, None
    if isinstance(learned, (tuple, list)):
        return float(learned[0]), float(learned[1])
    return float(learned), None


def fig4_pure_pursuit_scan(scan, learned=None, *, best, label_learned: str = "learned pursuer"):
    """The figure for a scan DataFrame; ``best``: its row of the best persistency
    (:func:`hydrotheory.analysis.baseline.best_persistency`); ``learned`` is a mean T/Tmax or (mean, sem)."""
    missing = [c for c in _DRAWN if c not in scan.columns]
    if missing or len(scan) == 0:
        raise ValueError(f"scan needs rows with columns {list(_DRAWN)}; missing {missing}")
    scan = scan.sort_values("N_p")
    fig = style.figure("one", aspect=0.72)
    with style.apply_style():
        ax = fig.add_subplot(1, 1, 1)
        ax.errorbar(scan["N_p"], scan["mean_T_over_Tmax"], yerr=scan["sem"], fmt="o", ms=4, mfc="white",
                    color="k", capsize=2, label="randomized pure pursuit", zorder=3)
        ax.axhline(best["mean_T_over_Tmax"], color="k", lw=0.8,
                   label=rf"best $N_p = {int(best['N_p'])}$: {best['mean_T_over_Tmax']:.3f}")
        mean, sem = _learned(learned)
        if mean is not None:
            ax.axhline(mean, color=style.PURSUER, ls="--", lw=1.0, label=f"{label_learned}: {mean:.3f}")
            if sem is not None and sem > 0:
                ax.axhspan(mean - sem, mean + sem, color=style.PURSUER, alpha=0.15, lw=0)
        ax.set_xscale("log")
        ax.set_xlabel(r"persistency $N_p$")
        ax.set_ylabel(r"$\langle T\rangle / T_{max}$")
        top = max(1.0, float((scan["mean_T_over_Tmax"] + scan["sem"].fillna(0)).max()))
        ax.set_ylim(0.0, 1.05 * top)
        ax.legend(frameon=False, loc="upper right")
        fig.tight_layout()
    return fig
