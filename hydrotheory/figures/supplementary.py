"""Supplementary studies: phase-1 pursuer performance against noise, speed ratio and dipole strength.

Entry point: :func:`supplementary_figure` ``(study, table) -> Figure``, where
``table`` is the results DataFrame of a sweep of one of the packaged specs
(``hydrotheory/studies/``):

===============  =========================  ====================================================
study            spec files                 x axis
===============  =========================  ====================================================
``noise``        noise{,_small}.toml        rotational diffusion ``game.D_r`` (1/time; T0 = 10)
``speed_ratio``  speed_ratio{,_small}.toml  ``pursuer.v / evader.v`` at fixed v/varpi
``dipole``       dipole{,_small}.toml       ``pursuer.D = evader.D`` (D < 0: pullers)
===============  =========================  ====================================================

Produce the data and the figures with::

    hydrotheory sweep noise_small --out sweeps/noise_small        # ditto speed_ratio_small, dipole_small

    from hydrotheory.sweep.dask_sweep import run_studies
    tables = run_studies(["noise_small", "speed_ratio_small", "dipole_small"], "sweeps")
    for name, table in tables.items():
        supplementary_figure(name, table)           # "_small" suffix accepted

or read a finished sweep back with ``pandas.read_parquet(DIR / "results.parquet")``.

Each panel plots, for the learned pursuer (``learned_pursuer_phase1``: one
training phase of Sec. III.B, then the frozen policy on fresh games) and for
the randomized pure pursuit (``pure_pursuit_phase``, Sec. IV.A.1), the
mean over seeds (replicates) of <T>/Tmax against the uniform-random evader,
with error bars = standard error over the seeds.  Lower is a better pursuer.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from hydrotheory.figures import style

__all__ = ["supplementary_figure", "study_summary", "STUDIES", "SMALL_SPECS"]

SMALL_SPECS = ("noise_small", "speed_ratio_small", "dipole_small")

# study -> (x label, x scale, function of the table giving x)
STUDIES = {
    "noise": (r"rotational diffusion $D_r$", "symlog", lambda t: t["game.D_r"]),
    "speed_ratio": (r"speed ratio $v_p / v_e$  ($v/\varpi$ fixed)", "linear",
                    lambda t: t["pursuer.v"] / t["evader.v"]),
    "dipole": (r"dipole strength $D_p = D_e$  ($D<0$: pullers)", "linear", lambda t: t["pursuer.D"]),
}
_SERIES = (("learned_pursuer_phase1", "learned pursuer (phase 1)", style.PURSUER, "o"),
           ("pure_pursuit_phase", r"randomized pure pursuit", "k", "s"))


def _study_name(study: str) -> str:
    base = study.removesuffix("_small")
    if base not in STUDIES:
        raise ValueError(f"unknown study {study!r}; allowed: {', '.join(STUDIES)} (optionally with _small)")
    return base


def study_summary(study: str, table: pd.DataFrame, column: str = "T_over_Tmax") -> pd.DataFrame:
    """Per task and x value: mean of ``column`` over seeds, its standard error and the seed count."""
    study = _study_name(study)
    needed = {"task", "replicate", column}
    missing = sorted(needed - set(table.columns))
    if missing or len(table) == 0:
        raise ValueError(f"table needs rows with columns {sorted(needed)}; missing {missing}")
    x = STUDIES[study][2](table)
    frame = pd.DataFrame({"task": table["task"], "x": np.round(x.astype(float), 12), "y": table[column]})
    g = frame.groupby(["task", "x"], sort=True)["y"]
    out = g.agg(mean="mean", std=lambda s: s.std(ddof=1), n="count").reset_index()
    out["sem"] = out["std"] / np.sqrt(out["n"])
    return out.drop(columns="std")


def supplementary_figure(study: str, table: pd.DataFrame):
    """The figure of one study (``noise``, ``speed_ratio``, ``dipole``, or their ``_small`` specs)."""
    name = _study_name(study)
    label, scale, _ = STUDIES[name]
    summary = study_summary(name, table)
    fig = style.figure("one", aspect=0.72)
    with style.apply_style():
        ax = fig.add_subplot(1, 1, 1)
        for task, legend, color, marker in _SERIES:
            s = summary[summary["task"] == task]
            if len(s) == 0:
                continue
            ax.errorbar(s["x"], s["mean"], yerr=s["sem"].fillna(0.0), fmt=f"-{marker}", ms=3.5, mfc="white",
                        color=color, capsize=2, label=legend)
        if scale == "symlog":
            positive = summary["x"][summary["x"] > 0]
            ax.set_xscale("symlog", linthresh=float(positive.min()) if len(positive) else 1.0)
        if name == "dipole":
            ax.axvline(0.0, color="0.7", lw=0.6, zorder=0)
        seeds = int(summary["n"].max())
        ax.set_xlabel(label)
        ax.set_ylabel(r"$\langle T\rangle / T_{max}$ vs random evader")
        ax.set_ylim(0.0, 1.05 * max(1.0, float((summary["mean"] + summary["sem"].fillna(0)).max())))
        ax.set_title(f"{study}: mean $\\pm$ s.e. over {seeds} seed{'s' if seeds != 1 else ''}")
        ax.legend(frameon=False, loc="best")
        fig.tight_layout()
    return fig
