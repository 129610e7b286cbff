"""Every paper figure and table from one call: ``hydrotheory reproduce --out paper_figures``.

:func:`reproduce` runs, in order, the data steps of :mod:`hydrotheory.reproduce.steps`
(equation audit, pure-pursuit scan of Fig. 4, training runs of Fig. 2, the
switching episode of Fig. 3, the supplementary sweep studies, the reduced model,
the exploitability of run 1), each cached under ``data/`` by
:func:`hydrotheory.reproduce.cache.cached` with a key derived from the paper's
parameters, the sizes of the :class:`Plan`, the seeds and the code -- so a second
call reuses finished work and a changed parameter recomputes it, never mixing.
:mod:`hydrotheory.reproduce.render` draws every figure as PDF and PNG, each as soon as the
steps it reads are done (:class:`_Drawing`: while the training runs go on, the figures that do
not read them are drawn, and only those that do wait for the end),
writes Table I, the audit, ``README.md`` (the paper's numbers next to ours,
computed from the data) and ``MANIFEST.json`` (for each file: the command, the
parameter hash, seeds, the data it came from and the wall time).

A step whose building block is not installed is skipped with a printed
message and listed under ``"skipped"`` in the manifest; nothing is faked.

No finished set is replaced unasked: an ``--out`` whose ``MANIFEST.json`` records another plan or
other parameters is refused in one line naming what differs (:func:`finished_difference`), before
any step; ``replace_finished`` (the command's ``--force``) draws the new set as always, beside the old one,
which it replaces only once complete.

Cost (PAPER plan, 2 cores): the training runs dominate -- 3 x 6 x 5000
episodes, most of them in the evader phases lasting the full Tmax; the studies run at their
``_small`` sizes (their README section states each size and its measured task time).
"""
from __future__ import annotations

import json
import os
import re
import shutil
import threading
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

from hydrotheory.agents.policies import MAX_PERSISTENCY
from hydrotheory.core.errors import HydrotheoryError, ParameterError
from hydrotheory.reproduce import render as reproduce_render, steps as reproduce_steps
from hydrotheory.core.params import Params
from hydrotheory.learning.comparison import SIZES, Sizes
from tqdm.auto import tqdm
from hydrotheory import __version__
from hydrotheory.core.io import atomic_write_text, check_output_dir, differences, process_alive, swap_dirs
from hydrotheory.reproduce.steps import available
from hydrotheory.sweep.spec import load_spec

__all__ = ["Plan", "PAPER", "QUICK", "Context", "reproduce", "finished_difference"]

_MAX_EPISODES = 10**7       # games of one kind in a plan (the logs must fit in memory)


@dataclass(frozen=True)
class Plan:
    """Sizes and seeds of the reproduction (the paper's values by default).

    scan_np / scan_episodes: persistencies and games per point of Fig. 4 (Sec. IV.A.1);
    runs / phases / episodes_per_phase: the training of Fig. 2a (Sec. III.B, M = 5000);
    switch_search: fresh games of a phase-1 pursuer searched for Fig. 3 when no
    stored trajectory switches; studies: sweep specs (packaged names or TOML paths)
    of the supplementary figures, ``()`` for none; arena_game_radius / arena_game_episodes: the
    arena (in R0) and training games of the learned pursuer drawn in the arena figure; first_passage: games per survival
    curve of the reduced-model figure; exploit_episodes / exploit_eval: best-response
    training and evaluation games per policy of run 0 (exploitability figure);
    audit_equations: the equations audited (``()``: all of them); tournament_episodes: games per
    pair of the cross-play tournament of every phase learner and baseline (census, meta-game);
    tournament_targets: ``(role, member)`` pairs that get a targeted best response of
    tournament_br_episodes training games each, saved with tournament_br_games recorded games
    against its target (a source of the Fig. 2 gallery); schemes: the sizes of the equal-budget
    comparison of the training schemes by their duality gap (:mod:`hydrotheory.learning.comparison`;
    None: not run; :data:`PAPER` runs its ``small`` size, :data:`QUICK` its ``smoke`` size);
    seed: root seed of every step.
    """

    seed: int = 0
    scan_np: tuple = (1, 5, 20, 50, 100, 200, 400, 800, 1600, 5000)
    scan_episodes: int = 2000
    runs: int = 3
    phases: int = 6
    episodes_per_phase: int = 5000
    switch_search: int = 400
    studies: tuple = ("noise_small", "speed_ratio_small", "dipole_small", "collective_small", "group_escape_small",
                      "arena_small", "ablation_small")
    arena_game_radius: float = 3.0
    arena_game_episodes: int = 150
    first_passage: int = 300
    exploit_episodes: int = 500
    exploit_eval: int = 300
    audit_equations: tuple = ()
    tournament_episodes: int = 12
    tournament_targets: tuple = (("pursuer", "tailgating"), ("pursuer", "mirroring"), ("evader", "actions:+"),
                                 ("pursuer", "pure-pursuit:400"), ("evader", "straight"))
    tournament_br_episodes: int = 400
    tournament_br_games: int = 12
    schemes: Sizes | None = None

    def validate(self) -> "Plan":
        for name in ("scan_episodes", "runs", "phases", "episodes_per_phase", "switch_search", "first_passage",
                     "exploit_episodes", "exploit_eval", "tournament_episodes", "tournament_br_episodes",
                     "tournament_br_games", "arena_game_episodes"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= _MAX_EPISODES:
                raise HydrotheoryError(f"plan.{name} must be an integer in [1, {_MAX_EPISODES}], got {value!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise HydrotheoryError(f"plan.seed must be an integer >= 0, got {self.seed!r}")
        self._check_arena_radius()
        if isinstance(self.audit_equations, str) or not all(isinstance(e, str) for e in self.audit_equations):
            raise HydrotheoryError(f"plan.audit_equations must be a tuple of labels like '(A5)', "
                                   f"got {self.audit_equations!r}")
        if isinstance(self.tournament_targets, str) or not all(
                isinstance(t, (tuple, list)) and len(t) == 2 and t[0] in ("pursuer", "evader") and isinstance(t[1], str)
                for t in self.tournament_targets):
            raise HydrotheoryError(f"plan.tournament_targets must be (role, member) pairs with role pursuer or "
                                   f"evader, got {self.tournament_targets!r}")
        for _, name in self.tournament_targets:     # a phase learner named as a target must be trained
            m = re.fullmatch(r"run(\d+)/phase(\d+)", name)
            if m and not (int(m[1]) < self.runs and 1 <= int(m[2]) <= self.phases):
                raise HydrotheoryError(f"plan.tournament_targets: {name} is not a phase learner of this plan "
                                       f"(runs run0..run{self.runs - 1}, phases 1..{self.phases})")
        if isinstance(self.studies, str) or not all(isinstance(s, str) and s for s in self.studies):
            raise HydrotheoryError(f"plan.studies must be a tuple of study names or TOML paths, got {self.studies!r}")
        if not self.scan_np or any(isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= MAX_PERSISTENCY
                                   for n in self.scan_np):
            raise HydrotheoryError(f"plan.scan_np must be integers in [1, {MAX_PERSISTENCY}], got {self.scan_np!r}")
        if self.phases * self.episodes_per_phase > _MAX_EPISODES or self.seed > 2**63 - 1:
            raise HydrotheoryError(f"plan: at most {_MAX_EPISODES} episodes per run (phases x episodes_per_phase) "
                                   f"and seed < 2^63, got {self.phases} x {self.episodes_per_phase}, "
                                   f"seed {self.seed}")
        return self

    def _check_arena_radius(self) -> None:
        r = self.arena_game_radius
        if isinstance(r, bool) or not isinstance(r, (int, float)) or not r > 0:
            raise HydrotheoryError(f"plan.arena_game_radius must be a number > 0 (units of R0), got {r!r}")
        try:
            Params().with_overrides([f"arena.radius={float(r)!r}"])
        except ParameterError as exc:
            raise HydrotheoryError(f"plan.arena_game_radius: {exc}") from None


#: The paper-sized plan: besides the baselines, every run's phase-1 pursuer and phase-2 evader get
#: a targeted best response (where the paper's missing strategies would be learned, if anywhere).
PAPER = Plan(schemes=SIZES["small"],
             tournament_targets=Plan.tournament_targets + tuple(
                 pair for r in range(3) for pair in (("pursuer", f"run{r}/phase01"), ("evader", f"run{r}/phase02"))))
#: A few minutes on two cores; every figure still drawn, from less data.
QUICK = Plan(scan_np=(1, 20, 100, 400, 1600, 5000), scan_episodes=200, episodes_per_phase=300,
             switch_search=100, first_passage=100, exploit_episodes=200, exploit_eval=100,
             tournament_episodes=4, tournament_br_episodes=100, schemes=SIZES["smoke"])


@dataclass
class Context:
    """What the steps share: parameters, plan, folders, and the manifest being built."""

    params: object
    plan: Plan
    data_dir: Path
    out_dir: Path
    command: str
    force: bool = False
    workers: int = 1
    progress: bool = True
    log: object = print
    work: dict = field(default_factory=dict)       # step name -> Cached
    skipped: dict = field(default_factory=dict)    # step or file -> reason
    files: dict = field(default_factory=dict)      # file name -> manifest entry
    final_dir: Path | None = None                  # the output folder the rendered files will replace
    stop: object = None                            # threading.Event: stop the training run in a thread

    def skip(self, what: str, reason: str) -> None:
        self.skipped[what] = reason
        self.log(f"[{what}] skipped: {reason}")

    def record(self, paths, sources, seeds, wall_s, note="") -> None:
        for p in paths:
            p = Path(p)
            name = p.relative_to(self.out_dir).as_posix() if p.is_relative_to(self.out_dir) else p.name
            self.files[name] = {
                "command": self.command, "param_hash": self.params.digest(), "seeds": seeds,
                "data": [str(self.work[s].path) for s in sources if s in self.work],
                "data_reused": {s: self.work[s].reused for s in sources if s in self.work},
                "data_wall_s": {s: round(self.work[s].wall_s, 3) for s in sources if s in self.work},
                "wall_s": round(wall_s, 3), **({"note": note} if note else {})}


def _check_folders(out_dir: Path, data_dir: Path) -> None:
    """Both folders writable or creatable; ``--out`` replaceable as a whole (it is swapped at the end)."""
    check_output_dir(out_dir, "--out")
    check_output_dir(data_dir, "--data", parents=True)
    out, data, cwd = out_dir.resolve(), data_dir.resolve(), Path.cwd().resolve()
    if out == cwd or out in cwd.parents:
        raise HydrotheoryError(f"--out {str(out_dir)!r} holds the current folder; the output folder is "
                               "replaced as a whole, so give a folder of its own")
    if data == out or out in data.parents:
        raise HydrotheoryError(f"--data {str(data_dir)!r} is inside --out {str(out_dir)!r}; the output folder "
                               "is replaced as a whole, so keep the data elsewhere")


def finished_difference(out_dir, params, plan: Plan) -> str | None:
    """What differs between ``plan`` and ``params`` and the finished set in ``out_dir`` (its
    ``MANIFEST.json``), in words; None: nothing finished there, or the same.  Fields the stored plan
    lacks (added to :class:`Plan` since) are not counted; neither are the code and the command."""
    try:
        doc = json.loads((Path(out_dir) / "MANIFEST.json").read_text())
    except FileNotFoundError:
        return None
    except (OSError, ValueError):
        return "a MANIFEST.json that cannot be read"
    if not isinstance(doc, dict) or not isinstance(doc.get("plan"), dict):
        return "a MANIFEST.json without a plan"
    ours = json.loads(json.dumps(asdict(plan)))
    words = differences(doc["plan"], {k: v for k, v in ours.items() if k in doc["plan"]})
    if doc.get("param_hash") != params.digest():
        stored = doc.get("params") if isinstance(doc.get("params"), dict) else {}
        words += differences(stored, params.to_dict())[:4] or ["parameters"]
    return ", ".join(words) or None


def reproduce(out_dir, params=None, plan: Plan = PAPER, data_dir="data", force=False, workers=1,
              progress=True, command="hydrotheory reproduce", log=None, replace_finished: bool = False) -> Context:
    """Compute what is missing, render everything into ``out_dir``; returns the context.

    The figures are drawn into a temporary folder beside ``out_dir``, which then
    replaces it in one step (files of the user's own in the old folder are kept):
    an interrupted call leaves the old set of files or the new one, never a mix.
    A finished set of another plan or other parameters in ``out_dir`` is refused unless
    ``replace_finished``.
    """
    params = Params() if params is None else params
    plan = plan.validate()
    if log is None:  # keep messages from tearing the progress bars
        log = tqdm.write
    out_dir, data_dir = Path(out_dir), Path(data_dir)
    _check_folders(out_dir, data_dir)
    _check_studies(plan)
    differ = finished_difference(out_dir, params, plan)
    if differ and not replace_finished:
        raise HydrotheoryError(f"--out {str(out_dir)!r} holds the finished figures of another plan ({differ}); "
                               "choose another --out, or replace them with --force (which also recomputes the "
                               "data; the old files stay until the new set is complete)")
    final = out_dir.resolve()
    render_dir = _render_dir(final)
    ctx = Context(params, plan, data_dir, render_dir, command, force, max(1, int(workers)), progress, log,
                  final_dir=final)
    t0 = time.perf_counter()
    bar = _bar(len(reproduce_steps.STEPS) + len(reproduce_render.RENDERERS), progress)
    try:
        render_dir.mkdir()
        drawing = _Drawing(ctx, reproduce_render.RENDERERS, reproduce_render.READS, bar)
        _run_steps(ctx, reproduce_steps.STEPS, bar, drawing.ready)
        drawing.rest()
        _write_manifest(ctx, time.perf_counter() - t0)
        _keep_users_files(final, render_dir)
        swap_dirs(render_dir, final)
    except BaseException:
        shutil.rmtree(render_dir, ignore_errors=True)
        raise
    finally:
        bar.close()
    ctx.out_dir = out_dir
    log(f"reproduce: {len(ctx.files)} files in {out_dir} in {time.perf_counter() - t0:.1f} s "
        f"(drawing after the last step: {drawing.rest_s:.1f} s)"
        + (f"; skipped: {', '.join(sorted(ctx.skipped))}" if ctx.skipped else ""))
    return ctx


#: The step whose pool of processes (one per run) is run in a thread beside the others.
_BESIDE = "training"


def _run_steps(ctx: Context, steps, bar, done=lambda finished: None) -> None:
    """Each step in order, calling ``done`` with the names of the steps finished so far after each one.
    With several cores and runs, the training runs go on in a thread (:class:`_Beside`) while the
    steps that do not read them (:data:`~hydrotheory.reproduce.steps.NEEDS`) run here, quietly (no
    progress bars under the runs'); a step that reads them waits for them.  The cores are then busy
    through the steps that alone would leave one idle (the audit, the tails of the studies' and the
    scan's batches), and no result depends on the overlap (each step draws from its own seeds)."""
    beside, finished = None, set()

    def finish_beside():
        beside.finish()
        bar.update(1)
        finished.add(beside.name)
        done(finished)

    try:
        for name, step in steps:
            if beside is not None and beside.name in reproduce_steps.NEEDS.get(name, ()):
                finish_beside()
                beside = None
            bar.set_description(name)
            if name == _BESIDE and ctx.workers > 1 and ctx.plan.runs > 1:
                beside = _Beside(name, step, ctx)
                continue
            step(ctx if beside is None else replace(ctx, progress=False))
            bar.update(1)
            finished.add(name)
            done(finished)
            if beside is not None:
                beside.check()
        if beside is not None:
            finish_beside()
    except BaseException:
        if beside is not None:
            beside.stop()
        raise


class _Drawing:
    """The renderers, each drawn as soon as the data steps it reads (``reads``:
    :data:`~hydrotheory.reproduce.render.READS`) are done -- while the training runs may still go on
    beside -- and the rest, in their order, by :meth:`rest` after the last step.  A figure's bytes do
    not depend on when it is drawn (each is drawn from its cached data into a figure of its own, in
    the main thread); only the ones that read the training wait for it."""

    def __init__(self, ctx: Context, renderers, reads: dict, bar):
        self.ctx, self.todo, self.reads, self.bar = ctx, list(renderers), reads, bar
        self.rest_s, self._last_step = 0.0, None

    def ready(self, finished: set) -> None:
        """Draw every renderer whose data steps are all in ``finished``."""
        self._last_step = time.perf_counter()
        for name, render in list(self.todo):
            if name in self.reads and set(self.reads[name]) <= finished:
                self._draw(name, render)

    def rest(self) -> None:
        """Draw what is left, in order (the README last); ``rest_s``: the drawing since the last step ended."""
        t0 = time.perf_counter() if self._last_step is None else self._last_step
        for name, render in list(self.todo):
            self._draw(name, render)
        self.rest_s = time.perf_counter() - t0

    def _draw(self, name, render) -> None:
        self.todo.remove((name, render))
        self.bar.set_description(name)
        render(self.ctx)
        self.bar.update(1)


class _Beside:
    """One step run in a thread of its own (the training runs); :meth:`stop` ends it as Ctrl-C would."""

    def __init__(self, name: str, step, ctx: Context):
        self.name, self.error, self.event = name, None, threading.Event()
        self.thread = threading.Thread(target=self._run, args=(step, replace(ctx, stop=self.event)),
                                       name=f"reproduce {name}", daemon=True)
        self.thread.start()

    def _run(self, step, ctx: Context) -> None:
        try:
            step(ctx)
        except BaseException as exc:      # raised in the main thread by check() or finish()
            self.error = exc

    def check(self) -> None:
        """Raise the step's error now if it has failed (the other steps need not go on)."""
        if self.error is not None:
            self.finish()

    def finish(self) -> None:
        while self.thread.is_alive():     # in short waits, so that Ctrl-C reaches this thread
            self.thread.join(0.2)
        if self.error is not None:
            raise self.error

    def stop(self) -> None:
        self.event.set()
        while self.thread.is_alive():
            self.thread.join(0.2)


_RENDER_DIR = re.compile(r"^\.(.+)\.render-(\d+)$")


def _render_dir(final: Path) -> Path:
    """A fresh temporary folder beside ``final``; those of killed earlier calls are removed."""
    if final.parent.is_dir():
        for p in final.parent.iterdir():
            m = _RENDER_DIR.match(p.name)
            if m and m.group(1) == final.name and p.is_dir() and not process_alive(int(m.group(2))):
                shutil.rmtree(p, ignore_errors=True)
    return final.with_name(f".{final.name}.render-{os.getpid()}")


def _previous_outputs(final: Path) -> set:
    """Names the previous call wrote (from its MANIFEST); unreadable: every name this pipeline writes."""
    try:
        doc = json.loads((final / "MANIFEST.json").read_text())
        return set(doc["files"]) | {"MANIFEST.json"}
    except FileNotFoundError:
        return set()
    except (OSError, ValueError, KeyError, TypeError):
        stems = [g[0] for g in reproduce_render.GALLERY]
        return {"MANIFEST.json", "README.md", "table1.md", "table1.tex", "equation_audit.md",
                *(f"{s}.{ext}" for s in stems for ext in ("pdf", "png"))}


def _keep_users_files(final: Path, render_dir: Path) -> None:
    """Carry over what the user put in the old output folder (hard links where possible)."""
    if not final.is_dir():
        return
    ours = _previous_outputs(final)
    for entry in final.iterdir():
        if entry.name in ours or entry.name.startswith(".") or (render_dir / entry.name).exists():
            continue
        if entry.is_dir() and not entry.is_symlink():
            shutil.copytree(entry, render_dir / entry.name, copy_function=_link_or_copy, symlinks=True)
        else:
            _link_or_copy(entry, render_dir / entry.name)


def _link_or_copy(src, dst) -> None:
    try:
        os.link(src, dst, follow_symlinks=False)
    except OSError:
        shutil.copy2(src, dst, follow_symlinks=False)


def _check_studies(plan: Plan) -> None:
    """Load every study spec now, so a bad name fails before any file is written."""
    if plan.studies:

        if available("hydrotheory.sweep.spec"):

            for s in plan.studies:
                load_spec(s)


def _bar(total, progress):

    return tqdm(total=total, unit="step", desc="reproduce", disable=not progress, leave=False)


def _write_manifest(ctx: Context, wall_s: float) -> None:

    doc = {"command": ctx.command, "version": __version__, "param_hash": ctx.params.digest(),
           "params": ctx.params.to_dict(), "plan": asdict(ctx.plan), "total_wall_s": round(wall_s, 3),
           "work": {k: {"path": str(c.path), "reused": c.reused, "wall_s": round(c.wall_s, 3)}
                    for k, c in sorted(ctx.work.items())},
           "skipped": dict(sorted(ctx.skipped.items())), "files": dict(sorted(ctx.files.items()))}
    atomic_write_text(ctx.out_dir / "MANIFEST.json", json.dumps(doc, indent=2, sort_keys=False) + "\n")


def plan_with(plan: Plan, **changes) -> Plan:
    """``plan`` with some fields changed (validated)."""
    return replace(plan, **changes).validate()
