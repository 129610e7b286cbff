r"""Cross-play tournament of a population: every pursuer against every evader.

The paper follows one lineage of policies through alternating phases (Sec. III.B, Fig. 2a);
which strategy beats which only shows when every policy meets every opponent.  A *population*
holds pursuers and evaders (:class:`Member`): the learner of every phase of every run, the
baselines (:data:`BASELINES`: uniform random, straight, always turning, randomized pure pursuit
of Sec. IV.A.1, the cue-only gamma controller of :mod:`hydrotheory.analysis.cue_control`, the
full-information mirroring and tailgating controllers of Appendix C) and targeted best responses.

Every pair plays the same ``episodes`` games, episode k drawing from ``episode_rng(seed, k)``
exactly as :func:`hydrotheory.sim.game.play_episodes` (so an entry equals
``hydrotheory simulate --episodes N --seed S`` for that pair, and all pairs share their starting
configurations: common random numbers).  Each game is labelled with the strategies of
:mod:`hydrotheory.analysis.strategies`; :func:`play_labelled` is the one place that does it.

The cross-play table (:data:`CROSSPLAY_COLUMNS` plus one share per label of :data:`LABELS`)
defines the meta-game of :mod:`hydrotheory.analysis.metagame`: A[i, j] = <T>/Tmax of pursuer i
against evader j, the pursuer minimising.

Per-pair results are stored as ``pairs/<hash>.npz`` with their identity (both policies' arrays,
parameters, seed, a hash of the sources that decide games and labels); a rerun reuses a stored
pair whose identity matches and plays only the episodes it lacks.
"""
from __future__ import annotations

import hashlib
import itertools
import sys
import json
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pandas as pd
from tqdm.auto import tqdm

from hydrotheory.agents.policies import Policy, parse_policy
from hydrotheory.analysis.census import census_table
from hydrotheory.analysis.defaults import BASELINES, ROLES
from hydrotheory.analysis.cue_control import cue_policy
from hydrotheory.analysis.metagame import MetaGameSolution, solve_zero_sum
from hydrotheory.core.batch import thread_map
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.io import atomic_write_text, differences, read_sealed_npz, sealed_savez
from hydrotheory.core.jit import source_hash
from hydrotheory.core.seeding import keyed_seed
from hydrotheory.core.stats import game_summary
from hydrotheory.sim import kinematic
from hydrotheory.sim.game import play_episode
from hydrotheory.sim.recognisers import LABELS

__all__ = ["ROLES", "BASELINES", "LABELS", "CROSSPLAY_COLUMNS", "Member", "Population", "PairGames",
           "baseline_members", "phase_member", "response_member", "targeted_best_responses", "policy_digest",
           "code_digest", "play_labelled", "play_tournament", "crossplay_frame", "crossplay_matrix",
           "metagame_of", "metagame_json", "metagame_table", "PLAN_FILE", "tournament_plan", "plan_difference",
           "run_tournament"]

_PURSUER_ONLY = ("pure-pursuit:", "cue", "mirroring", "tailgating")
CROSSPLAY_COLUMNS = ("pursuer", "evader", "episodes", "mean_T_over_Tmax", "sem", "capture_fraction")
PAIR_FORMAT = "hydrotheory-crossplay-pair-v1"


# -- the population ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Member:
    """A policy of the population: its readable name, role, and the opponent it was trained against."""

    name: str                   # e.g. "run2/phase03", "pure-pursuit:400", "br:mirroring"
    role: str                   # "pursuer" or "evader"
    policy: Policy
    opponent: str | None = None  # name of the frozen opponent it learned against (None: not learned)
    group: str = "baseline"     # run name, "best response" or "baseline" (for census tables)


@dataclass(frozen=True)
class Population:
    pursuers: tuple = ()
    evaders: tuple = ()

    def add(self, *members: Member) -> "Population":
        """A population with ``members`` appended to their sides; names stay unique per side."""
        sides = {"pursuer": list(self.pursuers), "evader": list(self.evaders)}
        for m in members:
            if m.role not in sides:
                raise HydrotheoryError(f"{m.name}: role must be 'pursuer' or 'evader', got {m.role!r}")
            if any(o.name == m.name for o in sides[m.role]):
                raise HydrotheoryError(f"two {m.role}s are named {m.name!r}")
            sides[m.role].append(m)
        return Population(tuple(sides["pursuer"]), tuple(sides["evader"]))

    def member(self, role: str, name: str) -> Member:
        for m in self.side(role):
            if m.name == name:
                return m
        raise HydrotheoryError(f"no {role} named {name!r} in the population "
                               f"({', '.join(m.name for m in self.side(role))})")

    def side(self, role: str) -> tuple:
        return self.pursuers if role == "pursuer" else self.evaders


def _baseline_policy(params, name: str) -> Policy:
    if name == "cue":
        return cue_policy(params)
    if name in ("mirroring", "tailgating"):
        return kinematic.controller(name)
    if name.endswith(".npz") or not name:
        raise HydrotheoryError(f"unknown baseline {name!r}; use {', '.join(BASELINES)} (or actions:SEQ, "
                               "pure-pursuit:N_P)")
    try:
        return parse_policy(name)
    except HydrotheoryError:
        raise HydrotheoryError(f"unknown baseline {name!r}; use {', '.join(BASELINES)} (or actions:SEQ, "
                               "pure-pursuit:N_P)") from None


def baseline_members(params, names=BASELINES) -> list[Member]:
    """The baselines ``names`` as members; those that ignore the opponent play both roles."""
    out = []
    for name in names:
        policy = replace(_baseline_policy(params, name), name=name)
        roles = ROLES[:1] if name.startswith(_PURSUER_ONLY) else ROLES
        out += [Member(name, role, policy) for role in roles]
    return out


def phase_member(run_name: str, phase: int, role: str, policy: Policy) -> Member:
    """The learner of ``phase`` of a run (Sec. III.B: it learned against the other role of phase - 1).

    Phase 1's frozen opponent is the uniform policy xi = 0, which turns the same random number
    into the same action as the ``random`` baseline (up to round-off at the thresholds 1/3, 2/3).
    """
    opponent = f"{run_name}/phase{phase - 1:02d}" if phase > 1 else "random"
    name = f"{run_name}/phase{phase:02d}"
    return Member(name, role, replace(policy, name=name), opponent, run_name)


def response_member(target: Member, policy: Policy) -> Member:
    """A best response to ``target`` (of the other role), named ``br:<target>``."""
    name = f"br:{target.name}"
    return Member(name, _other(target.role), replace(policy, name=name), target.name, "best response")


def _other(role: str) -> str:
    return ROLES[1 - ROLES.index(role)]


def targeted_best_responses(params, population: Population, targets, episodes: int, seed: int, train,
                            progress: bool = False, workers: int = 1) -> Population:
    """Train a fresh learner against each frozen target and add it to the population.

    ``targets``: (role, name) of members to respond to.  ``train(params, policy, role, episodes,
    seed)`` returns the trained Policy of the other role (e.g. a wrapper of
    :func:`hydrotheory.learning.exploitability.best_response`).  Each response's seed is keyed on the
    target's arrays, so adding targets changes no other response, and ``workers`` threads
    (:func:`hydrotheory.core.batch.thread_map`) train them side by side with the same results.
    """
    def respond(pair):
        role, name = pair
        target = population.member(role, name)
        s = keyed_seed(seed, policy_digest(target.policy).encode())
        member = response_member(target, train(params, target.policy, role, episodes, s))
        if progress:
            print(f"trained br:{name} ({_other(role)}, {episodes} games)")
        return member

    return population.add(*thread_map(respond, targets, workers))


def policy_digest(policy: Policy) -> str:
    """SHA-256 over what the compiled loop plays (kind, schedule, law, xi, Gammas), not the name."""
    h = hashlib.sha256(f"{int(policy.kind)}|{int(policy.law)}|".encode())
    for a in (policy.schedule(), np.asarray(policy.xi, dtype=np.float64),
              np.asarray(policy.Gammas, dtype=np.float64)):
        h.update(f"{a.shape}|".encode())
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()[:32]


# -- playing and labelling one pair -----------------------------------------------------------
@dataclass(frozen=True)
class PairGames:
    """Games of one pair: durations T (decisions), captures, and a bit mask of :data:`LABELS` per game."""

    T: np.ndarray
    captured: np.ndarray
    labels: np.ndarray          # uint8; bit b set = the game carries LABELS[b]

    def head(self, n: int) -> "PairGames":
        return PairGames(self.T[:n], self.captured[:n], self.labels[:n])

    def join(self, more: "PairGames") -> "PairGames":
        return PairGames(np.r_[self.T, more.T], np.r_[self.captured, more.captured],
                         np.r_[self.labels, more.labels])

    def has(self, label: str) -> np.ndarray:
        """Per game: whether it carries ``label``."""
        return (self.labels >> LABELS.index(label)) & 1 == 1


def play_labelled(params, pursuer: Policy, evader: Policy, first: int, n: int, seed: int) -> PairGames:
    """Episodes first .. first + n - 1 of the pair, each labelled as it is played
    (:mod:`hydrotheory.sim.recognisers`); T equals that of :func:`play_episodes`."""
    T = np.empty(n, dtype=np.int64)
    cap = np.empty(n, dtype=bool)
    labels = np.empty(n, dtype=np.uint8)
    for i, k in enumerate(range(first, first + n)):
        res = play_episode(params, pursuer, evader, seed=seed, episode=k, labels=True)
        T[i], cap[i], labels[i] = res.T, res.captured, res.labels
    return PairGames(T, cap, labels)


# -- stored pairs -----------------------------------------------------------------------------
@dataclass(frozen=True)
class _Job:
    pursuer: Member
    evader: Member
    identity: str               # JSON of what the result depends on
    path: Path | None           # where it is stored (None: not stored)
    have: PairGames | None      # stored episodes that can be reused


def _identity(params, seed: int, code: str, p: Member, e: Member) -> str:
    return json.dumps({"format": PAIR_FORMAT, "pursuer": p.name, "pursuer_policy": policy_digest(p.policy),
                       "evader": e.name, "evader_policy": policy_digest(e.policy), "params": params.digest(),
                       "seed": int(seed), "code": code}, sort_keys=True)


def _to_stderr(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def _read_pair(path: Path, identity: str, on_note=_to_stderr) -> PairGames | None:
    """A stored pair if it exists, is intact and its identity matches (else None: it is played
    again); a damaged file is announced through ``on_note`` (one line), a foreign one is not."""
    arrays, problem = read_sealed_npz(path, unsealed_ok=True)    # pairs written before the seal: zip CRC
    games = None
    if arrays is not None:
        try:
            if str(arrays["identity"]) != identity:
                return None
            games = PairGames(np.array(arrays["T"]), np.array(arrays["captured"]), np.array(arrays["labels"]))
        except KeyError as exc:
            problem = f"no {exc} array"
        else:
            n = len(games.T)
            if not (games.T.ndim == 1 and len(games.captured) == n == len(games.labels)):
                games, problem = None, "arrays of unequal lengths"
    if problem is not None and problem != "missing" and on_note is not None:
        on_note(f"{path}: stored pair is {problem}; playing it again")
    return games


def _write_pair(path: Path, identity: str, games: PairGames) -> None:
    sealed_savez(path, identity=np.array(identity), T=games.T, captured=games.captured, labels=games.labels)


#: What a pair's games and labels depend on: the layers below analysis and these modules.
_GAME_CODE = ("core", "physics", "agents", "sim")
_LABEL_CODE = ("cue_control.py", "tournament.py")


def code_digest() -> str:
    """Hash of the sources that decide a pair's games and labels (edits elsewhere keep stored pairs)."""
    package = Path(__file__).resolve().parents[1]
    here = Path(__file__).resolve().parent
    parts = [source_hash(package / sub) for sub in _GAME_CODE]
    parts += [hashlib.sha256((here / name).read_bytes()).hexdigest()[:16] for name in _LABEL_CODE]
    return hashlib.sha256("|".join(parts).encode()).hexdigest()[:16]


def _jobs(population: Population, params, seed: int, store: Path | None, on_note=_to_stderr) -> list[_Job]:
    code = code_digest()
    jobs = []
    for p in population.pursuers:
        for e in population.evaders:
            ident = _identity(params, seed, code, p, e)
            path = None if store is None else store / f"{hashlib.sha256(ident.encode()).hexdigest()[:24]}.npz"
            jobs.append(_Job(p, e, ident, path, None if path is None else _read_pair(path, ident, on_note)))
    return jobs


def _play_job(args) -> PairGames:
    params, pursuer, evader, first, n, seed = args
    return play_labelled(params, pursuer, evader, first, n, seed)


def _check_size(episodes, seed) -> None:
    if isinstance(episodes, bool) or not isinstance(episodes, (int, np.integer)) or episodes < 1:
        raise HydrotheoryError(f"episodes must be an integer >= 1, got {episodes!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**63:
        raise HydrotheoryError(f"seed must be an integer in [0, 2^63), got {seed!r}")


def _check_population(population: Population) -> None:
    if not population.pursuers or not population.evaders:
        raise HydrotheoryError("a tournament needs at least one pursuer and one evader")


def play_tournament(population: Population, params, episodes: int, seed: int, *, workers: int = 1,
                    store=None, progress: bool = False, on_note=_to_stderr) -> dict:
    """Games of every (pursuer, evader) pair: ``{(pursuer name, evader name): PairGames}``.

    With ``store`` (a folder), finished pairs are written there and reused on a rerun; a damaged
    stored pair (its checksum or zip archive) is played again, with one line to ``on_note``.
    Results do not depend on ``workers``.
    """
    _check_size(episodes, seed)
    _check_population(population)
    store = None if store is None else Path(store)
    jobs = _jobs(population, params, seed, store, on_note)
    results, todo = {}, []
    for job in jobs:
        have = job.have
        if have is not None and len(have.T) >= episodes:
            results[(job.pursuer.name, job.evader.name)] = have.head(episodes)
        else:
            todo.append(job)
    bar = tqdm(total=len(jobs), initial=len(jobs) - len(todo), unit="pair", desc="cross-play",
               disable=not progress)
    tasks = [(params, j.pursuer.policy, j.evader.policy, _done(j), episodes - _done(j), seed) for j in todo]
    parallel = workers > 1 and len(todo) > 1
    # With a pool, this process plays the first pair alone before the workers start: it compiles
    # (or loads) the kernels once and fills the on-disk cache, so they never compile in parallel.
    head = [_play_job(tasks[0])] if parallel else []
    pool = ProcessPoolExecutor(max_workers=min(workers, len(todo) - 1)) if parallel else None
    try:
        rest = pool.map(_play_job, tasks[1:]) if pool else map(_play_job, tasks)
        for job, games in zip(todo, itertools.chain(head, rest)):
            games = games if job.have is None else job.have.join(games)
            if job.path is not None:
                _write_pair(job.path, job.identity, games)
            results[(job.pursuer.name, job.evader.name)] = games
            bar.update(1)
    finally:
        if pool is not None:
            pool.shutdown()
        bar.close()
    return results


def _done(job: _Job) -> int:
    return 0 if job.have is None else len(job.have.T)


# -- cross-play table and meta-game -----------------------------------------------------------
def crossplay_frame(population: Population, results: dict, params) -> pd.DataFrame:
    """One row per pair (pursuers outer, evaders inner): :data:`CROSSPLAY_COLUMNS` + label shares."""
    rows = []
    for p in population.pursuers:
        for e in population.evaders:
            g = results[(p.name, e.name)]
            row = {"pursuer": p.name, "evader": e.name, **game_summary(g.T, g.captured, params.max_decisions)}
            row.update({label: float(g.has(label).mean()) for label in LABELS})
            rows.append(row)
    return pd.DataFrame(rows, columns=list(CROSSPLAY_COLUMNS) + list(LABELS))


def crossplay_matrix(frame: pd.DataFrame) -> pd.DataFrame:
    """<T>/Tmax as a pursuers x evaders matrix, in the frame's order."""
    order_p = list(dict.fromkeys(frame["pursuer"]))
    order_e = list(dict.fromkeys(frame["evader"]))
    return frame.pivot(index="pursuer", columns="evader", values="mean_T_over_Tmax").loc[order_p, order_e]


def metagame_of(frame: pd.DataFrame) -> tuple[MetaGameSolution, pd.DataFrame]:
    """The meta-game on the cross-play means (pursuer = row player, minimising <T>/Tmax)."""
    matrix = crossplay_matrix(frame)
    return solve_zero_sum(matrix.to_numpy()), matrix


def metagame_json(solution: MetaGameSolution, matrix: pd.DataFrame, **extra) -> dict:
    """``value``, both Nash mixtures and both regrets keyed by policy name (plus ``extra``)."""
    ps, es = list(matrix.index), list(matrix.columns)
    return {"value": solution.value,
            "pursuer_mixture": dict(zip(ps, solution.row_mixture.tolist())),
            "evader_mixture": dict(zip(es, solution.col_mixture.tolist())),
            "pursuer_regret": dict(zip(ps, solution.row_regret.tolist())),
            "evader_regret": dict(zip(es, solution.col_regret.tolist())), **extra}


def metagame_table(solution: MetaGameSolution, matrix: pd.DataFrame) -> str:
    """The meta-game as text: value, then per side each policy's Nash weight and regret."""
    lines = [f"meta-game value <T>/Tmax = {solution.value:.4f} (pursuer minimises, evader maximises)"]
    width = max(len(str(n)) for n in list(matrix.index) + list(matrix.columns))
    for side, names, mix, regret in (("pursuer", matrix.index, solution.row_mixture, solution.row_regret),
                                     ("evader", matrix.columns, solution.col_mixture, solution.col_regret)):
        lines.append(f"  {side:<{width}}  Nash weight  regret")
        for i in np.argsort(regret, kind="stable"):
            lines.append(f"  {names[i]:<{width}}  {mix[i]:11.4f}  {regret[i]:6.4f}")
    return "\n".join(lines)


# -- the plan of a finished tournament ---------------------------------------------------------
PLAN_FILE = "plan.json"


def tournament_plan(learners, params, baselines, targets, br_episodes: int, episodes: int, seed: int) -> dict:
    """What makes a tournament the same one again, known before any game or training: the games per
    pair, the seed, the parameters' digest, every phase learner by name and policy digest, the
    baselines and the targeted best responses (with their training games)."""
    return {"episodes": int(episodes), "seed": int(seed), "params": params.digest(),
            "learners": {f"{m.role}:{m.name}": policy_digest(m.policy) for m in learners},
            "baselines": list(baselines), "best_responses": [f"{r}:{n}" for r, n in targets],
            "br_episodes": int(br_episodes) if targets else None}


def plan_difference(out, plan: dict) -> str | None:
    """What differs between ``plan`` and the finished tournament in ``out`` (its ``metagame.json``
    and ``plan.json``), in words; None: no finished tournament there (an unreadable metagame.json
    included), or the same plan.  A folder finished before plans were kept (or whose plan.json is
    damaged) is compared by its games per pair, seed and parameters."""
    out = Path(out)
    try:
        meta = json.loads((out / "metagame.json").read_text())
    except (OSError, ValueError):      # missing, or damaged: an output that this call writes again
        return None
    try:
        stored = json.loads((out / PLAN_FILE).read_text())
    except (OSError, ValueError):
        stored = None
    if not isinstance(stored, dict):
        stored = {"episodes": meta.get("episodes"), "seed": meta.get("seed"), "params": meta.get("params_digest")}
    words = []
    for key in ("episodes", "seed", "baselines", "best_responses", "br_episodes"):
        if key in stored:
            words += differences({key: stored[key]}, {key: plan[key]})
    if stored.get("params") != plan["params"]:
        words.append("parameters")
    theirs, ours = stored.get("learners"), plan["learners"]
    if isinstance(theirs, dict) and theirs != ours:
        changed = sorted(k for k in theirs.keys() | ours.keys() if theirs.get(k) != ours.get(k))
        words.append("learners " + ", ".join(changed[:4]) + (f" and {len(changed) - 4} more" if len(changed) > 4 else ""))
    return ", ".join(words) or None


def run_tournament(population: Population, params, episodes: int, seed: int, out, workers: int = 1,
                   progress: bool = False, on_note=_to_stderr, plan: dict | None = None) -> pd.DataFrame:
    """Play the tournament, write ``out/crossplay.csv``, ``out/metagame.json``, ``out/census.csv``
    (:func:`hydrotheory.analysis.census.census_table`) and ``out/pairs/``; with ``plan``
    (:func:`tournament_plan`) also ``out/plan.json``, first, which a later call compares with its own.

    Returns the cross-play frame; nothing is written if the input is refused.
    """
    _check_size(episodes, seed)
    _check_population(population)
    out = Path(out)
    if plan is not None:
        out.mkdir(parents=True, exist_ok=True)
        atomic_write_text(out / PLAN_FILE, json.dumps(plan, indent=1) + "\n")
    results = play_tournament(population, params, episodes, seed, workers=workers, store=out / "pairs",
                              progress=progress, on_note=on_note)
    frame = crossplay_frame(population, results, params)
    solution, matrix = metagame_of(frame)
    atomic_write_text(out / "crossplay.csv", frame.to_csv(index=False, float_format="%.17g"))
    info = metagame_json(solution, matrix, episodes=int(episodes), seed=int(seed), params_digest=params.digest())
    atomic_write_text(out / "metagame.json", json.dumps(info, indent=1) + "\n")
    census = census_table(population, results)
    atomic_write_text(out / "census.csv", census.to_csv(index=False, float_format="%.17g"))
    return frame
