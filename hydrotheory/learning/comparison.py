r"""Equal-budget comparison of the training schemes by their duality gap G, and the final cross-play.

Which of the three schemes of this package comes nearest to an equilibrium of the pursuit-evasion
game on the same number of training games?

* ``alternating``: the paper's alternating phases (Borra et al. 2022, Sec. III.B),
  :func:`hydrotheory.learning.phases.train_run`, 6 phases of budget / 6 games;
* ``mmd``: magnetic mirror descent (Sokota et al., ICLR 2023),
  :func:`hydrotheory.learning.schemes.mmd.train_mmd_run`, budget games each training both learners;
* ``psro``: policy-space response oracles (Lanctot et al., NeurIPS 2017),
  :func:`hydrotheory.learning.psro.psro_iterations`, ``psro_iterations`` rounds of two responses
  of budget / (2 psro_iterations) games each; its output is the pair of meta-Nash mixtures (the
  cross-play games of the meta-game are evaluation, not training, and are not counted).

Checkpoint k = 1 .. C (C = ``checkpoints`` <= 6) is the end of phase round(6 k / C) of
alternating, the same number of games of MMD, and PSRO iteration round(I k / C); checkpoint 0
is the uniform pair xi = 0, common to all schemes and seeds, so its gap is measured once.  At
every checkpoint :func:`hydrotheory.learning.exploitability.duality_gap` measures
``G = max_e V(P, e) - min_p V(p, E)`` with best responses of ``br_episodes`` games and
``eval_episodes`` evaluation games (the last checkpoint: ``final_br_episodes``, the budget of the
goal), seed ``child_seed(gap_seed, k)`` for every scheme and training seed (common random
numbers).  G is a lower bound that grows with the best-response budget, which is stated with
every number.

Then every scheme's final pursuer plays every scheme's final evader (the uniform mixture of the
final policies of its seeds; a PSRO side is a mixture already), ``crossplay_episodes`` games per
pair (:func:`hydrotheory.learning.exploitability.mixed_value`).  The scheme with the lowest mean final G
is the *best*; the bracket of the game value is read from its final gaps (the lower ends
``min_p V(p, E)`` and upper ends ``max_e V(P, e)`` of its seeds: the value lies in
[max lower, min upper] as far as the best responses found), and the strategy census of its final
pursuer against its final evader, seed by seed, uses the recognisers of
:func:`hydrotheory.analysis.tournament.play_labelled` and the categories of
:func:`hydrotheory.analysis.census.categories`.  The goal checked is "final G <= 0.2 Tmax in
every seed"; the README states for each scheme whether the numbers reach it.

Why a module of its own and not a ``hydrotheory`` subcommand: the comparison is one computation
with resumable units shared by ``make figures`` (step ``schemes`` of
:mod:`hydrotheory.reproduce.steps`, at the size :data:`SIZES` ``["small"]``) and by the larger
study; the command-line package sits above ``reproduce``, so the logic lives here and both call
it.  Drawing sits in the layers above (:mod:`hydrotheory.figures.schemes` draws,
:mod:`hydrotheory.reproduce.schemes` runs and draws), so the one-line command that also draws
the figure is the latter's::

    python -m hydrotheory.reproduce.schemes --out paper_figures/studies/schemes --size large

(``python -m hydrotheory.learning.comparison`` takes the same options and writes everything but
the figure).  ``--size`` picks a row of :data:`SIZES`; ``--budget``, ``--br-episodes`` and the
other fields of :class:`Sizes` override single sizes; ``--workers`` runs units in parallel
processes (a unit's numbers do not depend on it); ``--status`` prints where each unit of a long
comparison stands (:func:`progress_rows`), computing nothing.

Output folder (every file written atomically)::

    units/uniform.npz, units/<scheme>-seed<s>.npz   one finished unit each: its identity (sizes,
                                        parameters, code), the gap rows, the final policies, and
                                        a SHA-256 over its arrays; a unit whose file is intact
                                        and whose identity matches is reused, any other is
                                        recomputed and replaces the old file only when complete
    .work/<unit>/                       a unit in progress, kept when the computation is killed: its
                                        training run (resumed from its last checkpoint, byte-identical
                                        to an uninterrupted one) and one gap<k>.json per checkpoint
                                        measured; reused only under the same identity, removed once
                                        the unit file is written
    units/crossplay.npz                 the final cross-play and census games, keyed likewise
    schemes.csv                         scheme, seed, checkpoint, training_episodes, G, G_sem,
                                        upper, lower, value, br_episodes, eval_episodes
    crossplay.csv                       pursuer_scheme, evader_scheme, episodes, mean_T_over_Tmax, sem
    census.csv                          best scheme's census: seed, role, category, share, won_share
    summary.json                        sizes, best scheme, bracket, goal verdicts
    schemes.png, schemes.pdf            :func:`hydrotheory.figures.schemes.schemes_figure` (when
                                        drawn by that module; ``make figures`` draws its own copy)
    README.md                           generated from the csv files
    manifest.json                       command, git commit, sizes, wall times, size and SHA-256 of every file
"""
from __future__ import annotations

import argparse
import hashlib
import importlib
import json
import multiprocessing as mp
import shutil
import sys
import time
import zipfile
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path

import numpy as np
import pandas as pd

from hydrotheory.agents.mixtures import Mixture, as_mixture
from hydrotheory.agents.policies import SOFTMAX, Policy
from hydrotheory.analysis.census import EVADER_CATEGORIES, PURSUER_CATEGORIES, categories
from hydrotheory.analysis.tournament import PairGames, play_labelled
from hydrotheory.core.batch import children_ignore_interrupts, ignore_interrupts, stop_workers
from hydrotheory.core.errors import HydrotheoryError, ParameterError
from hydrotheory.core.entry import OneLineParser, guarded, interrupted, output_lock, quiet_resource_tracker
from hydrotheory.core.markdown import markdown_escape
from hydrotheory.core.io import (atomic_savez, atomic_write_text, check_output_dir, file_record, read_sealed_json,
                                 sealed_json_text, staging_dir, swap_dirs)
from hydrotheory.core.params import Params
from hydrotheory.core.seeding import child_seed
from hydrotheory.learning.exploitability import GapResult, duality_gap, mixed_value
from hydrotheory.learning.schemes import SCHEMES as _REGISTRY
from hydrotheory.learning.schemes import scheme_named
from hydrotheory.learning.schemes.protocol import Budget
from hydrotheory.learning import runs
from hydrotheory.physics.sensing import feature_width

__all__ = ["SCHEMES", "PHASES", "GOAL", "Sizes", "SIZES", "CSV_COLUMNS", "run_comparison", "progress_rows", "readme_text",
           "summary_of", "summary_lines", "finished_difference", "main"]

SCHEMES = tuple(_REGISTRY)        # every registered scheme, in the registry's order
PHASES = 6                  # the paper's alternating phases; the budget is split into as many chunks
GOAL = 0.2                  # final G <= GOAL (units of Tmax) in every seed
CSV_COLUMNS = ("scheme", "seed", "checkpoint", "training_episodes", "G", "G_sem", "upper", "lower", "value",
               "br_episodes", "eval_episodes")
UNIT_FORMAT = "hydrotheory-scheme-unit-v1"
_GAP_FIELDS = ("gap", "gap_sem", "upper", "lower", "value")
#: Modules whose source decides a unit's numbers (part of its identity).
_CODE = ("hydrotheory.sim", "hydrotheory.physics", "hydrotheory.agents", "hydrotheory.learning.training",
         "hydrotheory.learning.nac", "hydrotheory.learning.phases", "hydrotheory.learning.mmd",
         "hydrotheory.learning.psro", "hydrotheory.learning.schemes", "hydrotheory.learning.exploitability",
         "hydrotheory.analysis.strategies", "hydrotheory.analysis.census", "hydrotheory.analysis.tournament", "hydrotheory.learning.comparison")


@dataclass(frozen=True)
class Sizes:
    """Sizes of a comparison (the paper's budget by default).

    budget: training games per run (a multiple of 6 is split exactly); checkpoints: C, the gaps
    measured after 1 .. C of 6 equal chunks (and at the uniform start); br_episodes /
    eval_episodes: training and evaluation games of each best response of the gap; seeds: training
    seeds 0 .. seeds - 1 per scheme; psro_iterations / psro_eval_episodes: PSRO rounds and games
    per meta-game entry; crossplay_episodes: games per pair of the final cross-play and per seed
    of the census; gap_seed: root seed of the gaps, the cross-play and the census;
    final_br_episodes: best-response games at the last checkpoint (None: ``br_episodes``), where
    the goal is judged.

    The defaults are the paper's budget: 30000 training games per run, best responses of 3000 games
    at every checkpoint; ``SIZES["paper"]`` raises the last to the goal's 10000.
    """

    budget: int = 30000
    checkpoints: int = 3
    br_episodes: int = 3000
    eval_episodes: int = 500
    seeds: int = 3
    psro_iterations: int = 15
    psro_eval_episodes: int = 50
    crossplay_episodes: int = 200
    gap_seed: int = 2023
    final_br_episodes: int | None = None

    def __post_init__(self):
        bounds = {"budget": (PHASES, 10**7), "checkpoints": (1, PHASES), "br_episodes": (1, 10**7),
                  "eval_episodes": (2, 10**7), "seeds": (1, 100), "psro_iterations": (1, 1000),
                  "psro_eval_episodes": (2, 10**6), "crossplay_episodes": (1, 10**6), "gap_seed": (0, 2**63 - 1),
                  "final_br_episodes": (1, 10**7)}
        for name, (lo, hi) in bounds.items():
            v = getattr(self, name)
            if name == "final_br_episodes" and v is None:
                continue
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not lo <= v <= hi:
                raise ParameterError(f"sizes.{name} must be an integer in [{lo}, {hi}], got {v!r}")
        if self.psro_iterations < self.checkpoints or 2 * self.psro_iterations > self.budget:
            raise ParameterError(f"sizes.psro_iterations must lie in [checkpoints, budget / 2] = "
                                 f"[{self.checkpoints}, {self.budget // 2}], got {self.psro_iterations}")

    def br_games(self, k: int) -> int:
        """Best-response training games of the gap at checkpoint k (0 .. checkpoints)."""
        last = self.br_episodes if self.final_br_episodes is None else self.final_br_episodes
        return last if k == self.checkpoints else self.br_episodes

    @property
    def phase_games(self) -> int:
        """Games of one of the 6 chunks (an alternating phase)."""
        return max(1, round(self.budget / PHASES))

    @property
    def response_games(self) -> int:
        """Training games of one PSRO response."""
        return max(1, round(self.budget / (2 * self.psro_iterations)))

    def text(self) -> str:
        final = ("" if self.br_games(self.checkpoints) == self.br_episodes
                 else f" ({self.br_games(self.checkpoints)} at the last)")
        return (f"{self.budget} training games per run, {self.seeds} seeds per scheme, G at {self.checkpoints} "
                f"checkpoints with best responses of {self.br_episodes} games{final} and {self.eval_episodes} "
                f"evaluation games, PSRO {self.psro_iterations} iterations (responses of {self.response_games} games, "
                f"{self.psro_eval_episodes} games per meta-game entry), final cross-play {self.crossplay_episodes} "
                f"games per pair, gap seed {self.gap_seed}")


#: Named sizes: ``smoke`` for tests and ``reproduce --quick``, ``small`` for ``make figures``,
#: ``large`` for the committed study (about 45 minutes on one core), ``paper`` the full budget
#: (hours on two cores; resumable).
SIZES = {
    "smoke": Sizes(budget=12, checkpoints=2, br_episodes=3, eval_episodes=3, seeds=2, psro_iterations=2,
                   psro_eval_episodes=2, crossplay_episodes=3),
    "small": Sizes(budget=240, checkpoints=2, br_episodes=50, eval_episodes=24, seeds=3, psro_iterations=3,
                   psro_eval_episodes=10, crossplay_episodes=20),
    "large": Sizes(budget=2400, checkpoints=3, br_episodes=500, eval_episodes=80, seeds=3, psro_iterations=6,
                   psro_eval_episodes=20, crossplay_episodes=60),
    "paper": Sizes(final_br_episodes=10000),
}
#: Games between the checkpoints of a training run inside a unit: what a kill can cost.
_RESUME_EVERY = 1000


# -- the checkpoints of each scheme: (training games, pursuer, evader) -----------------------------
def _uniform(params: Params) -> Policy:
    return Policy(SOFTMAX, xi=np.zeros((3, feature_width(params.features.set))), name="uniform")


def _budget(sizes: Sizes) -> Budget:
    """The sizes as every scheme reads them (:class:`hydrotheory.learning.schemes.protocol.Budget`)."""
    return Budget(chunk_games=sizes.phase_games, chunks=PHASES, checkpoints=sizes.checkpoints,
                  iterations=sizes.psro_iterations, response_games=sizes.response_games,
                  eval_episodes=sizes.psro_eval_episodes, resume_every=_RESUME_EVERY)


# -- units: one (scheme, seed), or the uniform start ------------------------------------------------
@dataclass(frozen=True)
class _Unit:
    scheme: str          # a scheme, or "uniform" for checkpoint 0
    seed: int            # training seed (0 for the uniform start)

    @property
    def stem(self) -> str:
        return "uniform" if self.scheme == "uniform" else f"{self.scheme}-seed{self.seed}"


def _code_digest() -> str:
    h = hashlib.sha256()
    for name in sorted(_CODE):
        path = Path(importlib.import_module(name).__file__)
        for f in sorted(path.parent.rglob("*.py")) if path.name == "__init__.py" else [path]:
            h.update(f.name.encode())
            h.update(f.read_bytes())
    return h.hexdigest()[:16]


def _identity(unit: _Unit, params: Params, sizes: Sizes, code: str) -> str:
    keep = asdict(sizes) if unit.scheme != "uniform" else {
        k: getattr(sizes, k) for k in ("br_episodes", "eval_episodes", "gap_seed")}
    return json.dumps({"format": UNIT_FORMAT, "unit": unit.stem, "sizes": keep, "params": params.digest(),
                       "code": code}, sort_keys=True)


def _digest(arrays: dict) -> str:
    h = hashlib.sha256()
    for k in sorted(arrays):
        a = np.ascontiguousarray(arrays[k])
        h.update(f"{k}:{a.dtype.str}:{a.shape}".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _load_unit(path: Path) -> dict | None:
    """Every array of a unit file as stored, unchecked (None if it cannot be read)."""
    try:
        with np.load(path, allow_pickle=False) as z:
            return {k: np.array(z[k]) for k in z.files}
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
        return None


def _read_unit(path: Path, identity: str) -> dict | None:
    """The arrays of an intact unit file of this identity, else None (it is computed again)."""
    arrays = _load_unit(path)
    if arrays is None:
        return None
    checksum = str(arrays.pop("checksum", ""))
    if str(arrays.get("identity", "")) != identity or checksum != _digest(arrays):
        return None
    return arrays


def _write_unit(path: Path, arrays: dict) -> None:
    atomic_savez(path, checksum=np.array(_digest(arrays)), **arrays)


def _side_arrays(prefix: str, side) -> dict:
    m = as_mixture(side)
    return {f"{prefix}_xi": np.stack([np.asarray(p.xi, dtype=np.float64) for p in m.policies]),
            f"{prefix}_weights": np.asarray(m.weights, dtype=np.float64)}


def _side(arrays: dict, prefix: str, name: str) -> Mixture:
    xi = arrays[f"{prefix}_xi"]
    return Mixture(tuple(Policy(SOFTMAX, xi=np.ascontiguousarray(x), name=f"{name}{i}") for i, x in enumerate(xi)),
                   arrays[f"{prefix}_weights"], name=name)


def _text(path: Path) -> str | None:
    """A small text file's content, None if it cannot be read."""
    try:
        return path.read_text()
    except (OSError, UnicodeDecodeError):
        return None


def _scratch(d: Path, identity: str, fresh: bool = False) -> Path:
    """The work folder of a unit: kept if it belongs to this identity, else emptied and stamped."""
    stamp = d / "identity.json"
    if not fresh and _text(stamp) == identity:
        return d
    shutil.rmtree(d, ignore_errors=True)
    d.mkdir(parents=True)
    atomic_write_text(stamp, identity)
    return d


def _points(unit: _Unit, params: Params, sizes: Sizes, scratch: Path, identity: str) -> list:
    """(training games, pursuer, evader) at each checkpoint; a training run that cannot be resumed
    (damaged beyond repair) is started again once."""
    if unit.scheme == "uniform":
        u = _uniform(params)
        return [(0, u, u)]
    try:
        return scheme_named(unit.scheme).snapshots(params, unit.seed, _budget(sizes), scratch)
    except HydrotheoryError:
        return scheme_named(unit.scheme).snapshots(params, unit.seed, _budget(sizes),
                                                   _scratch(scratch, identity, fresh=True))


def _gap(params: Params, sizes: Sizes, k: int, pair: tuple, scratch: Path) -> GapResult:
    """The gap at checkpoint k, read from ``gap<k>.json`` of the work folder when measured before."""
    path = scratch / f"gap{k}.json"
    doc, problem = read_sealed_json(path)
    try:
        if doc is not None:
            return GapResult(**doc)
    except TypeError:
        problem = "not a gap record"
    if problem != "missing":
        print(f"[schemes] {path}: {problem}; measuring the gap again", file=sys.stderr, flush=True)
    g = duality_gap(params, pair[0], pair[1], episodes=sizes.br_games(k), eval_episodes=sizes.eval_episodes,
                    seed=child_seed(sizes.gap_seed, k))
    atomic_write_text(path, sealed_json_text(g.as_dict()))
    return g


def _compute_unit(job) -> tuple[str, float]:
    """Process entry: train one unit, measure its gaps, write its file; returns (stem, wall s).

    Its work folder survives a kill, so a rerun resumes the training from its last checkpoint and
    skips the gaps already measured; the numbers are those of an uninterrupted computation."""
    unit, params, sizes, identity, path, work = job
    t0 = time.perf_counter()
    scratch = _scratch(Path(work) / unit.stem, identity)
    points = _points(unit, params, sizes, scratch, identity)
    ks = [0] if unit.scheme == "uniform" else list(range(1, sizes.checkpoints + 1))
    gaps = [_gap(params, sizes, k, (P, E), scratch) for k, (_, P, E) in zip(ks, points)]
    arrays = {"identity": np.array(identity), "checkpoint": np.array(ks, dtype=np.int64),
              "training_episodes": np.array([g for g, _, _ in points], dtype=np.int64),
              **{f: np.array([getattr(g, f) for g in gaps], dtype=np.float64) for f in _GAP_FIELDS},
              **_side_arrays("pursuer", points[-1][1]), **_side_arrays("evader", points[-1][2])}
    _write_unit(Path(path), arrays)
    shutil.rmtree(scratch, ignore_errors=True)
    return unit.stem, time.perf_counter() - t0


def _units(sizes: Sizes, schemes) -> list[_Unit]:
    return [_Unit("uniform", 0)] + [_Unit(s, seed) for s in schemes for seed in range(sizes.seeds)]


def _run_units(jobs: list, workers: int, log) -> dict:
    """Compute the missing units, ``workers`` processes at a time; {stem: wall s}."""
    walls = {}
    if workers <= 1 or len(jobs) <= 1:
        for job in jobs:
            stem, wall = _compute_unit(job)
            walls[stem] = wall
            log(f"[schemes] {stem}: {wall:.0f} s")
        return walls
    pool = ProcessPoolExecutor(max_workers=min(workers, len(jobs)), mp_context=mp.get_context("spawn"),
                               initializer=ignore_interrupts)
    try:
        with children_ignore_interrupts():
            futures = [pool.submit(_compute_unit, job) for job in jobs]
        for f in as_completed(futures):                  # logged as they finish, not in submission order
            stem, wall = f.result()
            walls[stem] = wall
            log(f"[schemes] {stem}: {wall:.0f} s")
        pool.shutdown()
    except BaseException:
        stop_workers(pool)
        raise
    return walls


# -- where a long comparison stands -----------------------------------------------------------------
def _games_done(run: Path, sizes: Sizes) -> int:
    """Training games behind the last checkpoint of a unit's run (0: none readable yet)."""
    try:
        with np.load(run / "checkpoint.npz", allow_pickle=False) as z:
            if "history" in z.files:                      # PSRO: two responses per iteration done
                return 2 * (len(json.loads(str(z["history"]))) - 1) * sizes.response_games
            return int(z["done"])
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
        return 0


def progress_rows(params: Params, sizes: Sizes, out, schemes=SCHEMES) -> list[dict]:
    """Where each unit of the comparison in ``out`` stands, read from its files without computing:
    state (done, in progress, not started, or stale: work of other sizes, parameters or code, which
    a run would start again, with ``why``: the parts of its identity that differ, or ``damaged``),
    training games behind its last checkpoint, gaps measured."""
    out, code = Path(out), _code_digest()
    rows = []
    for u in _units(sizes, _check_schemes(schemes)):
        identity = _identity(u, params, sizes, code)
        budget, gaps = (0, 1) if u.scheme == "uniform" else (sizes.budget, sizes.checkpoints)
        work, unit_file = out / ".work" / u.stem, out / "units" / f"{u.stem}.npz"
        why = ""
        if _read_unit(unit_file, identity) is not None:
            state, games, measured = "done", budget, gaps
        else:
            stamp = _text(work / "identity.json")
            mine = stamp == identity
            unseen = stamp is None and not unit_file.exists()
            state = "in progress" if mine else "not started" if unseen else "stale"
            if state == "stale":
                why = _stale_why(stamp if stamp is not None else _unit_identity(unit_file), identity)
            games = _games_done(work / "run", sizes) if mine else 0
            measured = len(list(work.glob("gap*.json"))) if mine else 0
        rows.append({"unit": u.stem, "state": state, "why": why, "training_games": games, "budget": budget,
                     "gaps": measured, "checkpoints": gaps})
    return rows


def _unit_identity(path: Path) -> str | None:
    """The identity a unit file claims, read without checking its checksum (None if unreadable)."""
    arrays = _load_unit(path)
    return None if arrays is None or "identity" not in arrays else str(arrays["identity"])


def _stale_why(stamp: str | None, identity: str) -> str:
    """Which parts of a stale unit's identity differ from this run's: sizes, params, code (with both
    digests, since work of older code is the usual case), or ``damaged`` when none do."""
    try:
        theirs, ours = json.loads(stamp), json.loads(identity)
    except (TypeError, ValueError):
        return "unreadable identity"
    if not isinstance(theirs, dict):
        return "unreadable identity"
    differ = [k for k in ("format", "sizes", "params") if theirs.get(k) != ours[k]]
    if theirs.get("code") != ours["code"]:
        differ.append(f"code {theirs.get('code')} not {ours['code']}")
    return ", ".join(differ) or "damaged"


def _status_lines(rows: list[dict]) -> list[str]:
    lines = [f"{'unit':<20} {'state':<12} {'training games':>15}  gaps"]
    lines += [f"{r['unit']:<20} {r['state']:<12} {r['training_games']:>7}/{r['budget']:<7}  {r['gaps']}/{r['checkpoints']}"
              + (f"  ({r['why']})" if r["why"] else "") for r in rows]
    return lines


# -- the final cross-play and the census of the best scheme ----------------------------------------
def _pooled(finals: list[Mixture], name: str) -> Mixture:
    """The uniform mixture over seeds of each seed's final side (a mixture of mixtures, flattened)."""
    policies = tuple(p for m in finals for p in m.policies)
    weights = np.concatenate([m.weights / len(finals) for m in finals])
    return Mixture(policies, weights / weights.sum(), name=name)


def _labelled(params, P: Mixture, E: Mixture, n: int, seed: int) -> PairGames:
    """n games of two mixtures (members drawn per game as in mixed_value), each game labelled."""
    games = []
    for k in range(n):
        p, e = P.policies[P.member(seed, (k, 0))], E.policies[E.member(seed, (k, 1))]
        games.append(play_labelled(params, p, e, k, 1, seed))
    return PairGames(np.concatenate([g.T for g in games]), np.concatenate([g.captured for g in games]),
                     np.concatenate([g.labels for g in games]))


def _census_rows(games: PairGames, seed: int) -> list[dict]:
    rows = []
    for role, names in (("pursuer", PURSUER_CATEGORIES), ("evader", EVADER_CATEGORIES)):
        cat = categories(games, role)
        won = games.captured if role == "pursuer" else ~games.captured
        rows += [{"seed": seed, "role": role, "category": c, "episodes": len(cat), "share": float(np.mean(cat == c)),
                  "won_share": float(np.mean((cat == c) & won))} for c in names]
    return rows


def _best(table: pd.DataFrame) -> str:
    last = table[table.checkpoint == table.checkpoint.max()]
    means = last.groupby("scheme", sort=False).G.mean()
    return str(means.idxmin())


def _final_games(params, sizes: Sizes, schemes, finals: dict, best: str) -> dict:
    """Arrays of the cross-play matrix (pursuer scheme x evader scheme) and the best scheme's census games."""
    n, seed = sizes.crossplay_episodes, child_seed(sizes.gap_seed, 10**6)
    pooled = {role: {s: _pooled([finals[(s, k)][role] for k in range(sizes.seeds)], f"{s} {role}")
                     for s in schemes} for role in ("pursuer", "evader")}
    mean = np.zeros((len(schemes), len(schemes)))
    sem = np.zeros_like(mean)
    for a, sp in enumerate(schemes):
        for b, se in enumerate(schemes):
            mean[a, b], sem[a, b], _ = mixed_value(params, pooled["pursuer"][sp], pooled["evader"][se], n, seed)
    out = {"crossplay_mean": mean, "crossplay_sem": sem}
    for k in range(sizes.seeds):
        g = _labelled(params, finals[(best, k)]["pursuer"], finals[(best, k)]["evader"], n,
                      child_seed(sizes.gap_seed, 10**6 + 1 + k))
        out.update({f"census{k}_T": g.T, f"census{k}_captured": g.captured, f"census{k}_labels": g.labels})
    return out


# -- tables, summary, README -----------------------------------------------------------------------
def _gap_table(units: dict, sizes: Sizes, schemes) -> pd.DataFrame:
    rows = []
    u = units["uniform"]
    for s in schemes:
        for seed in range(sizes.seeds):
            a = units[f"{s}-seed{seed}"]
            for src, i in [(u, 0)] + [(a, i) for i in range(len(a["checkpoint"]))]:
                rows.append({"scheme": s, "seed": seed, "checkpoint": int(src["checkpoint"][i]),
                             "training_episodes": int(src["training_episodes"][i]),
                             "G": float(src["gap"][i]), "G_sem": float(src["gap_sem"][i]),
                             "upper": float(src["upper"][i]), "lower": float(src["lower"][i]),
                             "value": float(src["value"][i]),
                             "br_episodes": sizes.br_games(int(src["checkpoint"][i])),
                             "eval_episodes": sizes.eval_episodes})
    return pd.DataFrame(rows, columns=list(CSV_COLUMNS))


def _crossplay_table(arrays: dict, schemes, n: int) -> pd.DataFrame:
    return pd.DataFrame([{"pursuer_scheme": sp, "evader_scheme": se, "episodes": n,
                          "mean_T_over_Tmax": float(arrays["crossplay_mean"][a, b]),
                          "sem": float(arrays["crossplay_sem"][a, b])}
                         for a, sp in enumerate(schemes) for b, se in enumerate(schemes)])


def _census_table(arrays: dict, seeds: int) -> pd.DataFrame:
    rows = []
    for k in range(seeds):
        rows += _census_rows(PairGames(arrays[f"census{k}_T"], arrays[f"census{k}_captured"],
                                       arrays[f"census{k}_labels"]), k)
    return pd.DataFrame(rows)


def summary_of(table: pd.DataFrame, best: str) -> dict:
    """Best scheme, its bracket of the game value and the goal verdict per scheme, from the gap table."""
    last = table[table.checkpoint == table.checkpoint.max()]
    b = last[last.scheme == best]
    goal = {s: bool((g.G <= GOAL).all()) for s, g in last.groupby("scheme", sort=False)}
    firm = {s: bool((g.G + 2 * g.G_sem <= GOAL).all()) for s, g in last.groupby("scheme", sort=False)}
    return {"best": best, "goal": f"final G <= {GOAL} Tmax in every seed", "goal_reached": goal,
            "goal_reached_beyond_noise": firm,
            "bracket": {"lower": float(b.lower.max()), "upper": float(b.upper.min()),
                        "per_seed": [{"seed": int(r.seed), "lower": float(r.lower), "upper": float(r.upper),
                                      "G": float(r.G)} for r in b.itertuples()]}}


def _cells(g: pd.DataFrame) -> str:
    return " | ".join(f"{r.G:.3f} +- {r.G_sem:.3f}" for r in g.sort_values("checkpoint").itertuples())


def summary_lines(table: pd.DataFrame, crossplay: pd.DataFrame, census: pd.DataFrame) -> list[str]:
    """Markdown of the results, every number rendered from the three tables."""
    best = _best(table)
    s = summary_of(table, best)
    first = table.iloc[0]
    ks = sorted(table.checkpoint.unique())
    games = table.groupby("checkpoint").training_episodes.apply(lambda x: "/".join(map(str, sorted(set(x)))))
    last_br = int(table[table.checkpoint == table.checkpoint.max()].br_episodes.iloc[0])
    br = f"{int(first.br_episodes)}" + ("" if last_br == int(first.br_episodes) else f" ({last_br} at the last checkpoint)")
    lines = [f"Duality gap G (units of Tmax; best responses of {br} training games, "
             f"{int(first.eval_episodes)} evaluation games; G is a lower bound that grows with that budget) at each "
             "checkpoint, +- its standard error.  Training games at the checkpoints: "
             + "; ".join(f"{k}: {games[k]}" for k in ks) + " (alternating and MMD / PSRO where they differ).", "",
             "| scheme | seed | " + " | ".join(f"k = {k}" for k in ks) + " |", "|---|---|" + "---|" * len(ks)]
    for (scheme, seed), g in table.groupby(["scheme", "seed"], sort=False):
        lines.append(f"| {scheme} | {seed} | {_cells(g)} |")
    last = table[table.checkpoint == ks[-1]]
    lines += ["", "Final G per scheme (mean over seeds, lowest - highest seed):", ""]
    for scheme, g in last.groupby("scheme", sort=False):
        verdict = "reached" if s["goal_reached"][scheme] else "not reached"
        firm = "also" if s["goal_reached_beyond_noise"][scheme] else "not"
        lines.append(f"- {scheme}: {g.G.mean():.3f} ({g.G.min():.3f} - {g.G.max():.3f}); goal "
                     f"\"{s['goal']}\": **{verdict}**; {firm} with G + 2 standard errors <= {GOAL}")
    lines += ["", "G is a lower bound for best responses of this budget only: a goal reached here may be lost to "
              "stronger best responses, and a negative G means the best responses did not beat the pair's own "
              "policies within the noise of the evaluation games."]
    br = s["bracket"]
    lines += ["", f"Best scheme (lowest mean final G): **{best}**.  Bracket of the game value <T>/Tmax from its final "
              f"gaps: [{br['lower']:.3f}, {br['upper']:.3f}] (max over seeds of min_p V(p, E), min over seeds of "
              "max_e V(P, e))" + ("; the estimates cross, so the bracket is within noise" if br["lower"] > br["upper"]
                                  else "") + ".  Per seed: "
              + "; ".join(f"seed {r['seed']} [{r['lower']:.3f}, {r['upper']:.3f}]" for r in br["per_seed"]) + ".", ""]
    lines += _crossplay_lines(crossplay) + _census_lines(census, best)
    return lines


def _crossplay_lines(crossplay: pd.DataFrame) -> list[str]:
    m = crossplay.pivot(index="pursuer_scheme", columns="evader_scheme", values="mean_T_over_Tmax")
    e = crossplay.pivot(index="pursuer_scheme", columns="evader_scheme", values="sem")
    order = list(dict.fromkeys(crossplay.pursuer_scheme))
    lines = [f"Final cross-play <T>/Tmax ({int(crossplay.episodes.iloc[0])} games per pair; each side the uniform "
             "mixture of its scheme's final policies over seeds; rows pursuers, columns evaders):", "",
             "| pursuer \\ evader | " + " | ".join(order) + " |", "|---|" + "---|" * len(order)]
    for p in order:
        lines.append(f"| {p} | " + " | ".join(f"{m.loc[p, q]:.3f} +- {e.loc[p, q]:.3f}" for q in order) + " |")
    return lines + [""]


def _census_lines(census: pd.DataFrame, best: str) -> list[str]:
    lines = [f"Strategy census of {best}'s final pursuer against its final evader, per seed "
             f"({int(census.episodes.iloc[0])} games each): share of games by category, the share won in brackets.",
             ""]
    for role in ("pursuer", "evader"):
        cats = list(dict.fromkeys(census[census.role == role].category))
        lines += [f"| {role} | " + " | ".join(cats) + " |", "|---|" + "---|" * len(cats)]
        for seed, g in census[census.role == role].groupby("seed"):
            by = g.set_index("category")
            lines.append(f"| seed {seed} | " + " | ".join(f"{by.loc[c, 'share']:.2f} ({by.loc[c, 'won_share']:.2f})"
                                                          for c in cats) + " |")
        lines.append("")
    return lines


def readme_text(out: Path, command: str, sizes: Sizes, params: Params) -> str:
    """The README of a comparison folder, from its csv files."""
    table, crossplay, census = (pd.read_csv(out / f) for f in ("schemes.csv", "crossplay.csv", "census.csv"))
    return markdown_escape("\n".join([
        f"# Equal-budget comparison of the training schemes by their duality gap: {sizes.budget} games per run",
        "",
        "Generated by (do not edit: rerun it):", "", f"    {command}", "",
        f"Sizes: {sizes.text()}.  Parameter hash `{params.digest()}`.  Method: "
        "`hydrotheory/learning/comparison.py`; wall times in `manifest.json`.", "",
        "![G against training games, final cross-play](schemes.png)", "",
        *summary_lines(table, crossplay, census)]))


# -- the whole comparison ---------------------------------------------------------------------------
def _check_schemes(schemes) -> tuple:
    schemes = tuple(schemes)
    if not schemes or any(s not in SCHEMES for s in schemes) or len(set(schemes)) != len(schemes):
        raise HydrotheoryError(f"schemes must be distinct names from {SCHEMES}, got {schemes!r}")
    return schemes


def run_comparison(params: Params, sizes: Sizes, out, *, schemes=SCHEMES, workers: int = 1, log=print,
                   command: str = "", figure=None) -> dict:
    """Compute what is missing of the comparison into ``out`` (module docstring); returns its summary.

    ``figure(out, table, crossplay)``: draws the figure into ``out`` and returns the names of its files
    (the entry point passes :func:`hydrotheory.reproduce.schemes.save_schemes_figure`); ``command``: the
    command line stated in the README (none written without it).
    """
    if not isinstance(sizes, Sizes):
        raise HydrotheoryError(f"sizes must be a Sizes, got {type(sizes).__name__}")
    schemes = _check_schemes(schemes)
    out = Path(out)
    t0 = time.perf_counter()
    code = _code_digest()
    (out / "units").mkdir(parents=True, exist_ok=True)
    units, jobs = {}, []
    for u in _units(sizes, schemes):
        identity, path = _identity(u, params, sizes, code), out / "units" / f"{u.stem}.npz"
        have = _read_unit(path, identity)
        if have is None:
            _say_if_damaged(path, identity, log)
            jobs.append((u, params, sizes, identity, path, out / ".work"))
        else:
            units[u.stem] = have
    log(f"[schemes] {len(units)} units reused, {len(jobs)} to compute; {sizes.text()}")
    walls = _run_units(jobs, workers, log)
    shutil.rmtree(out / ".work", ignore_errors=True)
    for u in _units(sizes, schemes):
        if u.stem not in units:
            units[u.stem] = _read_unit(out / "units" / f"{u.stem}.npz", _identity(u, params, sizes, code))
            if units[u.stem] is None:
                raise HydrotheoryError(f"{out / 'units' / (u.stem + '.npz')}: unit unreadable after computing it")
    table = _gap_table(units, sizes, schemes)
    best = _best(table)
    finals = {(s, k): {r: _side(units[f"{s}-seed{k}"], r, f"{s}{k} {r}") for r in ("pursuer", "evader")}
              for s in schemes for k in range(sizes.seeds)}
    t1 = time.perf_counter()
    final = _final_arrays(params, sizes, schemes, finals, best, units, out, code, log)
    walls["crossplay+census"] = time.perf_counter() - t1
    return _write_outputs(out, params, sizes, schemes, table, final, best, command, figure,
                          {"units": walls, "total_s": time.perf_counter() - t0, "reused": sorted(
                              set(units) - {j[0].stem for j in jobs})})


def _say_if_damaged(path: Path, identity: str, log) -> None:
    """One line for a unit file that is there but damaged (not for one of another identity: stale)."""
    if path.exists() and _stale_why(_unit_identity(path), identity) in ("damaged", "unreadable identity"):
        log(f"[schemes] {path}: unit file damaged (unreadable or checksum differs); computing it again")


def _final_arrays(params, sizes, schemes, finals, best, units, out: Path, code: str, log) -> dict:
    identity = json.dumps({"format": UNIT_FORMAT, "unit": "crossplay", "schemes": list(schemes), "best": best,
                           "sizes": asdict(sizes), "params": params.digest(), "code": code,
                           "units": sorted(_digest(u) for u in units.values())}, sort_keys=True)
    path = out / "units" / "crossplay.npz"
    have = _read_unit(path, identity)
    if have is not None:
        return have
    _say_if_damaged(path, identity, log)
    arrays = {"identity": np.array(identity), **_final_games(params, sizes, schemes, finals, best)}
    _write_unit(path, arrays)
    return arrays


def _write_outputs(out, params, sizes, schemes, table, final, best, command, figure, walls) -> dict:
    crossplay = _crossplay_table(final, schemes, sizes.crossplay_episodes)
    census = _census_table(final, sizes.seeds)
    summary = {"sizes": asdict(sizes), "params_digest": params.digest(), "schemes": list(schemes),
               **summary_of(table, best)}
    for name, frame in (("schemes.csv", table), ("crossplay.csv", crossplay), ("census.csv", census)):
        atomic_write_text(out / name, frame.to_csv(index=False, float_format="%.17g"))
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    files = ["schemes.csv", "crossplay.csv", "census.csv", "summary.json"]
    if figure is not None:
        files += figure(out, table, crossplay)
    if command:
        atomic_write_text(out / "README.md", readme_text(out, command, sizes, params))
        files.append("README.md")
    records = {f: file_record(out / f) for f in files}
    stems = [u.stem for u in _units(sizes, schemes)] + ["crossplay"]
    records.update({f"units/{stem}.npz": file_record(out / "units" / f"{stem}.npz") for stem in stems})
    atomic_write_text(out / "manifest.json", json.dumps({"command": command, "git": runs._git_state(), "sizes": asdict(sizes),
                                                         "params": params.to_dict(), "wall_s": walls,
                                                         "files": records}, indent=2, default=float) + "\n")
    return summary


# -- command line ----------------------------------------------------------------------------------
def _parser(prog: str) -> argparse.ArgumentParser:
    ap = OneLineParser(prog=prog, description="Equal-budget comparison of alternating, PSRO and MMD by "
                                                        "the duality gap; resumable (finished units are reused).")
    ap.add_argument("--out", type=Path, required=True, help="output folder (created; finished units reused)")
    ap.add_argument("--size", choices=sorted(SIZES), default="small", help="named sizes (default small)")
    for f in fields(Sizes):
        ap.add_argument(f"--{f.name.replace('_', '-')}", type=int, default=None, help=f"override sizes.{f.name}")
    ap.add_argument("--schemes", default=",".join(SCHEMES))
    ap.add_argument("--workers", type=int, default=1, help="processes, one unit (scheme, seed) each")
    ap.add_argument("--set", dest="overrides", action="append", default=[], metavar="SECTION.FIELD=VALUE")
    ap.add_argument("--status", action="store_true", help="print where each unit stands in --out and exit")
    ap.add_argument("--force", action="store_true", help="replace a finished comparison of other sizes, parameters "
                                                           "or schemes in --out, once the new one is complete")
    return ap


def main(argv=None, *, figure=None, prog: str = "python -m hydrotheory.learning.comparison") -> int:
    """Command line of the comparison; ``figure``: as for :func:`run_comparison` (none: no figure).
    Usage mistakes, refusals, file-system faults and Ctrl-C each end in one line
    (:mod:`hydrotheory.core.entry`, as for the ``hydrotheory`` command)."""
    entry = argv is None
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        args = _parser(prog).parse_args(argv)
    except KeyboardInterrupt:
        return interrupted(prog, entry)
    quiet_resource_tracker()
    return guarded(prog, lambda: _main(args, argv, figure, prog), entry)


def _main(args, argv, figure, prog: str) -> int:
    changes = {f.name: getattr(args, f.name) for f in fields(Sizes) if getattr(args, f.name) is not None}
    sizes = replace(SIZES[args.size], **changes)
    params = Params().with_overrides(args.overrides) if args.overrides else Params()
    schemes = _check_schemes(s for s in args.schemes.split(",") if s)
    if isinstance(args.workers, bool) or args.workers < 1:
        raise HydrotheoryError(f"--workers must be an integer >= 1, got {args.workers}")
    check_output_dir(args.out, "--out", parents=True)
    if args.status:
        print("\n".join(_status_lines(progress_rows(params, sizes, args.out, schemes))))
        return 0
    with output_lock(args.out):
        differ = finished_difference(args.out, params, sizes, schemes)
        if differ and not args.force:
            raise HydrotheoryError(f"--out {str(args.out)!r} holds a finished comparison of other {differ}; choose "
                                   f"another --out, or replace it with --force (the old results stay until the new "
                                   "ones are complete)")
        out = staging_dir(args.out) if differ else args.out
        summary = run_comparison(params, sizes, out, schemes=schemes, workers=args.workers,
                                 command=" ".join([prog, *argv]), figure=figure)
        if differ:
            swap_dirs(out, args.out)
    print(f"best scheme {summary['best']}; goal reached: {summary['goal_reached']}; wrote {args.out}")
    return 0


def finished_difference(out, params: Params, sizes: Sizes, schemes) -> str | None:
    """What differs (sizes, parameters, schemes, named) between this comparison and the finished one
    stored in ``out`` (its ``manifest.json`` and ``summary.json``); None: nothing finished there,
    or the same.  The code is not compared: a comparison of older code is finished again in place."""
    try:
        manifest = json.loads((Path(out) / "manifest.json").read_text())
        stored_schemes = json.loads((Path(out) / "summary.json").read_text()).get("schemes")
    except (OSError, ValueError, AttributeError):
        return None
    if not isinstance(manifest, dict):
        return None
    theirs, ours = manifest.get("sizes") or {}, asdict(sizes)
    differ = [f"sizes.{k} ({theirs.get(k)!r} there, {ours[k]!r} here)" for k in ours if theirs.get(k) != ours[k]]
    try:
        same_params = Params.from_dict(manifest.get("params")).digest() == params.digest()
    except (HydrotheoryError, TypeError, AttributeError):
        same_params = False
    if not same_params:
        differ.append("parameters")
    if stored_schemes is not None and list(stored_schemes) != list(schemes):
        differ.append(f"schemes ({','.join(stored_schemes)} there, {','.join(schemes)} here)")
    return ", ".join(differ) or None


if __name__ == "__main__":
    sys.exit(main())
