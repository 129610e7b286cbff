r"""Reduced model of mirroring/tailgating (Eqs. 6-7, Appendix C) against the full simulator.

Two figures, each computed from a small data object so that ``reproduce`` can
cache the data and redraw:

* :func:`fig_reduced_model` (data of :func:`reduced_comparison_data`): R(t) and
  Phi_e(t) of the full-information pursuer in the full simulator (solid),
  Eqs. (6)-(7) (dashed) and Eqs. (6)-(7) plus the exact dipole terms (dotted),
  without hydrodynamics (left, D = 0: all three coincide) and with the paper's
  dipoles (right), the evader playing the same turning sequence.
* :func:`fig_first_passage` (data of :func:`first_passage_data`): survival
  P(T > t) of mirroring against the uniform-random evader, for v_p = v_e and
  for the paper's speeds: reduced Monte Carlo, full simulation with and
  without flows, and the Fokker-Planck / diffusion estimates.
"""
from __future__ import annotations

import numpy as np

from hydrotheory.figures import style
from hydrotheory.sim.game import episode_rng, random_start
from hydrotheory.theory.reduced import compare_full_reduced
from hydrotheory.theory import first_passage as fp

__all__ = ["reduced_comparison_data", "fig_reduced_model", "first_passage_data", "fig_first_passage"]

NO_FLOW = ["pursuer.D=0", "evader.D=0"]


def reduced_comparison_data(params, seed: int = 0, strategy: str = "mirroring", episode: int = 0) -> dict:
    """{'no_flow': frame, 'flow': frame} of :func:`hydrotheory.theory.reduced.compare_full_reduced` (about 1 s).

    The start is :func:`hydrotheory.sim.game.random_start` of ``episode_rng(seed, episode)``;
    the evader's actions are ``default_rng(seed).integers(0, 3, max_decisions)``,
    the same in both runs.
    """

    acts = np.random.default_rng(seed).integers(0, 3, params.max_decisions)
    init = random_start(params, episode_rng(seed, episode))
    out = {}
    for key, p in (("no_flow", params.with_overrides(NO_FLOW)), ("flow", params)):
        out[key] = compare_full_reduced(p, strategy, acts, init)
    out["T0"] = params.T0
    out["strategy"] = strategy
    return out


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


def first_passage_data(params, n: int = 300, seed: int = 0, *, workers: int = 1,
                       fokker_planck: bool = False) -> dict:
    """Survival curves of mirroring vs the random evader (a few seconds for n = 300).

    Returns {'t': times, 'T0': T0, case: {curve label: S(t)}} for the cases
    'v_p = v_e' and 'paper speeds'.  ``fokker_planck`` adds the Fokker-Planck
    estimate of :func:`hydrotheory.theory.first_passage.fokker_planck_survival`
    (10-30 s per case); the diffusion estimate is added for v_p = v_e.
    """

    t = np.arange(params.max_decisions + 1) * params.tau
    out = {"t": t, "T0": params.T0}
    cases = {"v_p = v_e": params.with_overrides([f"pursuer.v={params.evader.v!r}"]), "paper speeds": params}
    for case, p in cases.items():
        q = p.with_overrides(NO_FLOW)
        curves = {
            "reduced Eqs. (6)-(7), MC": fp.survival_from_samples(
                *fp.reduced_capture_times(q, "mirroring", n, seed=seed), q, t),
            "full simulation, $D=0$": fp.survival_from_samples(
                *fp.full_capture_times(q, "mirroring", n, seed=seed, workers=workers), q, t),
            "full simulation, dipoles": fp.survival_from_samples(
                *fp.full_capture_times(p, "mirroring", n, seed=seed, workers=workers), p, t),
        }
        if fokker_planck:
            curves["Fokker-Planck"] = fp.fokker_planck_survival(q, "mirroring")[1]
        if case == "v_p = v_e":
            curves["diffusion estimate"] = fp.diffusion_survival(q, t)
        out[case] = curves
    return out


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
