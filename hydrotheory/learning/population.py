"""The population of a cross-play tournament drawn from training runs on disk.

:mod:`hydrotheory.analysis.tournament` plays a population; this module fills one from the
run directories of :mod:`hydrotheory.learning.runs` (the learner of every phase of every run,
Sec. III.B) and trains targeted best responses with the learner of the phases
(:func:`hydrotheory.learning.exploit.best_response`).  Both ``hydrotheory tournament`` and the
figures pipeline use it, so they build the same population from the same runs.
"""
from __future__ import annotations

from pathlib import Path

from hydrotheory.analysis.tournament import Population, baseline_members, phase_member, targeted_best_responses
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.params import Params
from hydrotheory.learning.exploit import best_response
from hydrotheory.learning.runs import load_run, role_of_phase

__all__ = ["run_directories", "run_population", "train_response", "population_of_runs"]


def run_directories(paths) -> list[Path]:
    """Each path as a run directory, or the run*/ directories it holds."""
    dirs = []
    for raw in paths:
        d = Path(raw)
        found = [d] if (d / "manifest.json").exists() else sorted(
            p for p in d.glob("run*") if (p / "manifest.json").exists())
        if not found:
            raise HydrotheoryError(f"{d}: not a training run directory (no manifest.json) and no run*/ inside")
        dirs += found
    return dirs


def _names(dirs: list[Path]) -> list[str]:
    """Directory names, with the parent folder prepended where two runs share a name."""
    base = [d.name for d in dirs]
    return [f"{d.parent.name}/{d.name}" if base.count(d.name) > 1 else d.name for d in dirs]


def run_population(dirs, params: Params | None) -> tuple[list, Params]:
    """The phase learners of every run and the parameters they were trained with.

    ``params`` given: every run must have been trained with them; else all runs must agree.
    """
    members, found = [], None
    for d, name in zip(dirs, _names(dirs)):
        data = load_run(d)
        run_params = Params.from_dict(data.manifest["params"])
        want = params or found or run_params
        if run_params.digest() != want.digest():
            raise HydrotheoryError(f"{d}: trained with other parameters than "
                                   f"{'--config/--set' if params else dirs[0]} (digest {run_params.digest()} "
                                   f"!= {want.digest()})")
        found = want
        phases = sorted({ph for ph, _ in data.policies})
        if not phases:
            raise HydrotheoryError(f"{d}: no policies (policies/phaseNN_ROLE.npz); has the run finished a phase?")
        members += [phase_member(name, ph, role_of_phase(ph), data.policies[(ph, role_of_phase(ph))])
                    for ph in phases if (ph, role_of_phase(ph)) in data.policies]
    return members, found


def train_response(params, policy, role, episodes, seed):
    """A best response to ``policy`` (of ``role``) by the learner of the training phases."""
    return best_response(params, policy, role, episodes, seed=seed).policy


def population_of_runs(dirs, params: Params | None, baselines, targets=(), br_episodes: int = 3000,
                       seed: int = 0, progress: bool = False) -> tuple[Population, Params]:
    """Phase learners of ``dirs`` plus ``baselines`` plus a best response to each (role, name) target.

    Unknown targets are refused before any training.
    """
    members, params = run_population(dirs, params)
    population = Population().add(*members, *baseline_members(params, baselines))
    for role, name in targets:
        population.member(role, name)
    if targets:
        population = targeted_best_responses(params, population, list(targets), br_episodes, seed,
                                             train_response, progress=progress)
    return population, params
