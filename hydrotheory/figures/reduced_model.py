r"""Reduced model of mirroring/tailgating (Eqs. 6-7, Appendix C) against the full simulator.

Two figures, each drawn from a small data object that :mod:`hydrotheory.analysis.reduced_model`
computes (``reproduce`` caches the data and redraws; drawing only here):

* :func:`fig_reduced_model` (data of :func:`~hydrotheory.analysis.reduced_model.reduced_comparison_data`): R(t) and
  Phi_e(t) of the full-information pursuer in the full simulator (solid),
  Eqs. (6)-(7) (dashed) and Eqs. (6)-(7) plus the exact dipole terms (dotted),
  without hydrodynamics (left, D = 0: all three coincide) and with the paper's
  dipoles (right), the evader playing the same turning sequence.
* :func:`fig_first_passage` (data of :func:`~hydrotheory.analysis.reduced_model.first_passage_data`): survival
  P(T > t) of mirroring against the uniform-random evader, for v_p = v_e and
  for the paper's speeds: reduced Monte Carlo, full simulation with and
  without flows, and the Fokker-Planck / diffusion estimates.
"""
from __future__ import annotations

import numpy as np

from hydrotheory.figures import style

__all__ = ["fig_reduced_model", "fig_first_passage"]


def fig_reduced_model(data):
    """2 x 2 panels: R(t) (top) and Phi_e(t) (bottom), without (left) and with (right) flows."""
    T0 = data.get("T0", 1.0)
    fig = style.figure("two", aspect=0.5)
    with style.apply_style():
        axes = fig.subplots(2, 2, sharex="col")
        for col, (key, title) in enumerate((("no_flow", "no hydrodynamics ($D=0$)"),
                                            ("flow", "with dipoles"))):
            fr = data[key]
            t = fr["t"] / T0
            for row, q in enumerate(("R", "Phi")):
                ax = axes[row, col]
                ax.plot(t, fr[f"{q}_full"], color="k", lw=1.4, label="full simulation")
                ax.plot(t, fr[f"{q}_paper"], color=style.PURSUER, ls="--", label="Eqs. (6)-(7)")
                ax.plot(t, fr[f"{q}_dipole"], color=style.EVADER, ls=":", lw=1.4,
                        label="Eqs. (6)-(7) + dipole terms")
                ax.set_ylabel(r"$R$" if q == "R" else r"$\Phi_e$ (unwrapped)")
            axes[0, col].set_title(f"{data.get('strategy', 'mirroring')}, {title}")
            axes[1, col].set_xlabel(r"$t/T_0$")
        axes[0, 0].legend(frameon=False, loc="best")
        fig.tight_layout()
    return fig


_STYLES = {"reduced Eqs. (6)-(7), MC": dict(color=style.PURSUER, ls="--", zorder=3),
           "full simulation, $D=0$": dict(color="k", lw=1.4),
           "full simulation, dipoles": dict(color=style.EVADER, lw=1.4),
           "Fokker-Planck": dict(color="tab:green", ls="-."),
           "diffusion estimate": dict(color="tab:gray", ls=":")}


def fig_first_passage(data):
    """Survival P(T > t) against t/T0, one panel per speed case."""
    t = np.asarray(data["t"]) / data.get("T0", 1.0)
    cases = [c for c in ("v_p = v_e", "paper speeds") if c in data]
    fig = style.figure("two", aspect=0.36)
    with style.apply_style():
        axes = np.atleast_1d(fig.subplots(1, len(cases), sharey=True))
        for ax, case in zip(axes, cases):
            for label, S in data[case].items():
                ax.plot(t, S, label=label, **_STYLES.get(label, {}))
            ax.set_title(f"mirroring vs random evader, {case.replace('v_p', '$v_p$').replace('v_e', '$v_e$')}")
            ax.set_xlabel(r"$t/T_0$")
            ax.set_yscale("log")
            ax.set_ylim(1e-2, 1.05)
        axes[0].set_ylabel(r"$P(T > t)$")
        axes[0].legend(frameon=False, loc="lower left")
        fig.tight_layout()
    return fig
