r"""The data of the reduced-model figures: Eqs. (6)-(7) (Appendix C) against the full simulator.

* :func:`reduced_comparison_data`: R(t) and Phi_e(t) of the full-information pursuer in the full
  simulator, in Eqs. (6)-(7) and in Eqs. (6)-(7) plus the exact dipole terms, without hydrodynamics
  (D = 0) and with the paper's dipoles, the evader playing the same turning sequence.
* :func:`first_passage_data`: survival P(T > t) of mirroring against the uniform-random evader, for
  v_p = v_e and for the paper's speeds: reduced Monte Carlo, full simulation with and without flows,
  and the Fokker-Planck / diffusion estimates.

Both return small dicts of arrays that ``reproduce`` caches; :mod:`hydrotheory.figures.reduced_model`
draws them.
"""
from __future__ import annotations

import numpy as np

from hydrotheory.sim.game import episode_rng, random_start
from hydrotheory.theory import first_passage as fp
from hydrotheory.theory.reduced import compare_full_reduced

__all__ = ["NO_FLOW", "reduced_comparison_data", "first_passage_data"]

#: Overrides that switch both swimmers' dipoles off.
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
