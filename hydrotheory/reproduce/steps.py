"""The data steps of :func:`hydrotheory.reproduce.pipeline.reproduce`, each cached under ``data/``.

=============  ==========================================================  ==============================
step           computes                                                    used by
=============  ==========================================================  ==============================
audit          :mod:`hydrotheory.symbolic.audit`                           ``equation_audit.md``
scan           :func:`hydrotheory.analysis.baseline.pure_pursuit_scan`     Fig. 4, dashed line of Fig. 2a
training       :mod:`hydrotheory.learning.training` runs (Sec. III.B)      Figs. 2a, 2(b)-(m), 3
switching      a tailgating -> mirroring episode                           Fig. 3
supplementary  :func:`hydrotheory.sweep.dask_sweep.run_studies` on the     supplementary figures,
               ``*_small`` studies: noise, speed ratio, dipole,            their README tables
               collective, group escape, arena
arena_game     a phase-1 pursuer trained in the arena of the arena study   arena figure, panel (c)
               and a game of it (:mod:`hydrotheory.reproduce.studies`)
reduced        reduced-model comparison and first-passage                  reduced-model figures
               survival (:mod:`hydrotheory.analysis.reduced_model`)
exploit        best-response value gaps of run 0's policies                exploitability figure
               (``run_exploitability`` of
               :mod:`hydrotheory.learning.exploitability`)
tournament     cross-play of every phase learner, baseline and             census, cross-play heat map,
               targeted best response, its meta-game and census            README's meta-game
               (:func:`hydrotheory.analysis.tournament.run_tournament`)
schemes        duality gap of alternating, PSRO and MMD on equal budgets,  schemes figure, README's
               their final cross-play and census                           comparison section
               (:func:`hydrotheory.learning.comparison.run_comparison`)
=============  ==========================================================  ==============================

Each spec holds the parameters, the sizes and seeds of the plan, and a
fingerprint of the code it runs, so any change recomputes.  That code is the
data's producers alone, never a module of :mod:`hydrotheory.figures`: the
figures only draw, so restyling one redraws it and recomputes nothing.  A step whose
module is not installed (a building block still missing) is skipped with a
message; later steps that need it are skipped too.
"""
from __future__ import annotations

import importlib
import json
from dataclasses import asdict

from hydrotheory.core.io import atomic_write_text
from hydrotheory.reproduce.cache import cached, code_fingerprint
from hydrotheory.reproduce import runs as reproduce_runs
from hydrotheory.sweep.spec import load_spec
import numpy as np
import pandas as pd
from hydrotheory.symbolic.audit import as_records, render_markdown, run_audit
from hydrotheory.analysis.baseline import pure_pursuit_scan
from hydrotheory.core.io import atomic_write_text as write
from hydrotheory.sweep.dask_sweep import run_studies
from hydrotheory.analysis.reduced_model import first_passage_data, reduced_comparison_data
from hydrotheory.core.io import atomic_savez
from hydrotheory.learning.exploitability import run_exploitability
from hydrotheory.learning.runs import run_dir
from hydrotheory.analysis.tournament import BASELINES, run_tournament
from hydrotheory.learning.population import ResponseStore, population_of_runs, run_directories
from hydrotheory.reproduce.studies import ArenaGame, learned_arena_game, save_arena_game
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.learning.comparison import Sizes, run_comparison

__all__ = ["STEPS", "NEEDS", "available", "unflatten", "audit_spec"]

#: What every game runs: the packages of the step kernel, the flows and their walls, the policies.
_SIM = ("hydrotheory.sim", "hydrotheory.physics", "hydrotheory.agents")


def available(module: str) -> bool:
    """True if ``module`` imports (a missing building block makes its steps skip)."""
    try:
        importlib.import_module(module)
        return True
    except ModuleNotFoundError as exc:
        if exc.name and module.startswith(exc.name):
            return False
        raise


def _run(ctx, name, spec, compute, resumable=False):
    ctx.work[name] = cached(ctx.data_dir, name, spec, compute, force=ctx.force, resumable=resumable,
                            log=ctx.log)
    return ctx.work[name]


# -- equation audit -------------------------------------------------------------------
def step_audit(ctx):
    if not available("hydrotheory.symbolic.audit"):
        return ctx.skip("audit", "hydrotheory.symbolic.audit is not installed")

    def compute(path, resume):

        entries = run_audit(list(ctx.plan.audit_equations) or None)
        atomic_write_text(path / "equation_audit.md", render_markdown(entries))
        atomic_write_text(path / "audit.json", json.dumps(as_records(entries), indent=2) + "\n")

    _run(ctx, "audit", audit_spec(ctx.plan), compute)


def audit_spec(plan) -> dict:
    spec = {"code": code_fingerprint("hydrotheory.symbolic")}
    if plan.audit_equations:  # the full audit keeps the key it always had
        spec["equations"] = list(plan.audit_equations)
    return spec


# -- randomized pure-pursuit scan, Fig. 4 ---------------------------------------------
def scan_spec(ctx) -> dict:
    return {"params": ctx.params.to_dict(), "n_p": list(ctx.plan.scan_np), "episodes": ctx.plan.scan_episodes,
            "seed": ctx.plan.seed, "code": code_fingerprint("hydrotheory.analysis.baseline", *_SIM)}


def step_scan(ctx):
    if not available("hydrotheory.analysis.baseline"):
        return ctx.skip("scan", "hydrotheory.analysis.baseline is not installed")

    def compute(path, resume):

        df = pure_pursuit_scan(ctx.params, list(ctx.plan.scan_np), ctx.plan.scan_episodes, seed=ctx.plan.seed,
                               workers=ctx.workers, progress=ctx.progress)
        write(path / "pure_pursuit_scan.csv", df.to_csv(index=False, float_format="%.17g"))

    _run(ctx, "scan", scan_spec(ctx), compute)


# -- training runs, Fig. 2 ------------------------------------------------------------
def training_spec(ctx) -> dict:
    p = ctx.plan
    return {"params": ctx.params.to_dict(), "runs": p.runs, "phases": p.phases,
            "episodes_per_phase": p.episodes_per_phase, "seed": p.seed,
            "code": code_fingerprint("hydrotheory.learning.training", "hydrotheory.learning.phases", "hydrotheory.learning.nac",
                                     "hydrotheory.learning.runs", *_SIM)}


def step_training(ctx):

    missing = [m for m in ("hydrotheory.learning.training", "hydrotheory.learning.runs") if not available(m)]
    if missing:
        return ctx.skip("training", f"{', '.join(missing)} not installed")

    def compute(path, resume):
        reproduce_runs.train(ctx, path, resume)

    work = _run(ctx, "training", training_spec(ctx), compute, resumable=True)
    reproduce_runs.check_runs(ctx, work.path)


# -- the switching episode of Fig. 3 ------------------------------------------------------------
def step_switching(ctx):

    if "training" not in ctx.work:
        return ctx.skip("switching", "needs the training runs")
    spec = {"training": ctx.work["training"].spec, "search": ctx.plan.switch_search,
            "code": code_fingerprint("hydrotheory.analysis.strategies", "hydrotheory.analysis.switching",
                                     "hydrotheory.reproduce.runs", *_SIM)}
    _run(ctx, "switching", spec, lambda path, resume: reproduce_runs.find_switching(ctx, path))


# -- supplementary studies, at the *_small size -------------------------------------
def supplementary_spec(ctx) -> dict:

    specs = [load_spec(s) for s in ctx.plan.studies]
    return {"studies": {s.name: s.source for s in specs},
            "code": code_fingerprint("hydrotheory.sweep.dask_sweep", "hydrotheory.sweep.spec", "hydrotheory.sweep.tasks",
                                     "hydrotheory.learning.training", "hydrotheory.learning.nac", "hydrotheory.analysis.baseline",
                                     "hydrotheory.analysis.strategies", "hydrotheory.analysis.census",
                                     "hydrotheory.analysis.tournament", *_SIM)}


def step_supplementary(ctx):
    if not ctx.plan.studies:
        return ctx.skip("supplementary", "plan.studies is empty")
    if not available("hydrotheory.sweep.dask_sweep"):
        return ctx.skip("supplementary", "hydrotheory.sweep.dask_sweep is not installed")

    def compute(path, resume):  # the sweep resumes task by task on its own

        run_studies(list(ctx.plan.studies), path, workers=ctx.workers, progress=ctx.progress)

    _run(ctx, "supplementary", supplementary_spec(ctx), compute, resumable=True)


# -- the learned game of the arena figure ------------------------------------------------------
def _arena_study(ctx):
    """The first arena study of the plan (its [base] parameters play the drawn game), or None."""
    for s in ctx.plan.studies:
        spec = load_spec(s)
        if spec.name.removesuffix("_small") == "arena":
            return spec
    return None


def step_arena_game(ctx):
    spec = _arena_study(ctx)
    if spec is None:
        return ctx.skip("arena_game", "no arena study in plan.studies")
    game = ArenaGame(float(ctx.plan.arena_game_radius), ctx.plan.arena_game_episodes)
    key = {"base": spec.base.to_dict(), "game": asdict(game), "seed": ctx.plan.seed,
           "code": code_fingerprint("hydrotheory.reproduce.studies", "hydrotheory.analysis.model_games",
                                    "hydrotheory.learning.training", "hydrotheory.learning.nac", *_SIM)}
    _run(ctx, "arena_game", key,
         lambda path, resume: save_arena_game(path, learned_arena_game(spec.base, game, ctx.plan.seed)))


# -- reduced model (Eqs. 6-7) against the full simulator ----------------------------------------
def _flatten(data: dict, prefix="") -> dict:
    """Nested dicts of arrays / DataFrames / scalars -> flat ``{"a::b": array}`` for npz (no pickle)."""

    out = {}
    for key, value in data.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(_flatten(value, name + "::"))
        elif hasattr(value, "columns"):
            out.update({f"{name}::{c}": value[c].to_numpy() for c in value.columns})
            out[f"{name}::__frame__"] = np.array(list(value.columns))
        else:
            out[name] = np.asarray(value)
    return out


def unflatten(z) -> dict:
    """Inverse of :func:`_flatten` for a loaded npz (frames come back as DataFrames)."""

    tree: dict = {}
    for key in z.files:
        *path, leaf = key.split("::")
        node = tree
        for p in path:
            node = node.setdefault(p, {})
        node[leaf] = z[key][()] if z[key].ndim == 0 else z[key]

    def build(node):
        if isinstance(node, dict) and "__frame__" in node:
            return pd.DataFrame({c: node[c] for c in node["__frame__"]})
        if isinstance(node, dict):
            return {k: build(v) for k, v in node.items()}
        return node.item() if hasattr(node, "item") and getattr(node, "ndim", 1) == 0 else node
    return build(tree)


def step_reduced(ctx):
    if not available("hydrotheory.analysis.reduced_model"):
        return ctx.skip("reduced", "hydrotheory.analysis.reduced_model is not installed")
    spec = {"params": ctx.params.to_dict(), "seed": ctx.plan.seed, "n": ctx.plan.first_passage,
            "code": code_fingerprint("hydrotheory.analysis.reduced_model", "hydrotheory.theory.reduced",
                                     "hydrotheory.theory.first_passage", "hydrotheory.sim.kinematic", *_SIM)}

    def compute(path, resume):

        atomic_savez(path / "reduced.npz", **_flatten(reduced_comparison_data(ctx.params, seed=ctx.plan.seed)))
        atomic_savez(path / "first_passage.npz", **_flatten(first_passage_data(
            ctx.params, ctx.plan.first_passage, seed=ctx.plan.seed, workers=ctx.workers)))

    _run(ctx, "reduced", spec, compute)


# -- exploitability of the trained policies -----------------------------------------------------
def step_exploit(ctx):
    if "training" not in ctx.work:
        return ctx.skip("exploit", "needs the training runs")
    if not available("hydrotheory.learning.exploitability"):
        return ctx.skip("exploit", "hydrotheory.learning.exploitability is not installed")
    p = ctx.plan
    spec = {"training": ctx.work["training"].spec, "episodes": p.exploit_episodes, "eval": p.exploit_eval,
            "seed": p.seed, "code": code_fingerprint("hydrotheory.learning.exploitability", "hydrotheory.learning.training", *_SIM)}

    def compute(path, resume):

        table = run_exploitability(run_dir(ctx.work["training"].path, 0), episodes=p.exploit_episodes,
                                   eval_episodes=p.exploit_eval, seed=p.seed, last=min(500, p.episodes_per_phase),
                                   workers=ctx.workers, progress=ctx.progress)
        write(path / "exploitability.csv", table.to_csv(index=False, float_format="%.17g"))

    _run(ctx, "exploit", spec, compute)


# -- cross-play tournament, meta-game and census ------------------------------------------------
def step_tournament(ctx):
    if "training" not in ctx.work:
        return ctx.skip("tournament", "needs the training runs")
    p = ctx.plan
    spec = {"training": ctx.work["training"].spec, "episodes": p.tournament_episodes,
            "targets": [list(t) for t in p.tournament_targets], "br_episodes": p.tournament_br_episodes,
            "baselines": list(BASELINES), "seed": p.seed, "br_games": p.tournament_br_games,
            "code": code_fingerprint("hydrotheory.analysis.tournament", "hydrotheory.analysis.strategies",
                                     "hydrotheory.analysis.census", "hydrotheory.learning.population",
                                     "hydrotheory.learning.exploitability", "hydrotheory.learning.training", *_SIM)}

    def compute(path, resume):  # finished pairs under path/pairs and stored best responses are reused
        store = ResponseStore(path / reproduce_runs.BEST_RESPONSES, p.tournament_br_games)
        population, params = population_of_runs(run_directories([ctx.work["training"].path]), ctx.params,
                                                BASELINES, p.tournament_targets, p.tournament_br_episodes,
                                                p.seed, progress=ctx.progress, store=store, workers=ctx.workers)
        run_tournament(population, params, p.tournament_episodes, p.seed, path, workers=ctx.workers,
                       progress=ctx.progress)

    _run(ctx, "tournament", spec, compute, resumable=True)


# -- equal-budget comparison of the training schemes by their duality gap ---------------------
def step_schemes(ctx):
    sizes = ctx.plan.schemes
    if sizes is None:
        return ctx.skip("schemes", "plan.schemes is None")
    if not isinstance(sizes, Sizes):
        raise HydrotheoryError(f"plan.schemes must be a hydrotheory.learning.comparison.Sizes or None, "
                               f"got {type(sizes).__name__}")
    spec = {"params": ctx.params.to_dict(), "sizes": asdict(sizes),
            "code": code_fingerprint("hydrotheory.learning.comparison", "hydrotheory.learning.exploitability",
                                     "hydrotheory.learning.psro", "hydrotheory.learning.mmd", "hydrotheory.learning.schemes",
                                     "hydrotheory.learning.phases", "hydrotheory.learning.training",
                                     "hydrotheory.learning.nac", "hydrotheory.analysis.tournament",
                                     "hydrotheory.analysis.strategies", "hydrotheory.analysis.census", *_SIM)}

    def compute(path, resume):  # finished units under path/units are reused on a resume
        run_comparison(ctx.params, sizes, path, workers=ctx.workers, log=ctx.log)

    _run(ctx, "schemes", spec, compute, resumable=True)


#: The steps in the order they start.  The training runs come first: with several cores the
#: pipeline runs them beside the steps that do not read them (:data:`NEEDS`).
STEPS = [("training", step_training), ("audit", step_audit), ("scan", step_scan),
         ("supplementary", step_supplementary), ("arena_game", step_arena_game), ("reduced", step_reduced),
         ("schemes", step_schemes), ("switching", step_switching), ("exploit", step_exploit),
         ("tournament", step_tournament)]
#: The work each step reads from other steps: it starts only once they are done.
NEEDS = {"switching": ("training",), "exploit": ("training",), "tournament": ("training",)}
