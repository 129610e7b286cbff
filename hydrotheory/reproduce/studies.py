"""The sweep studies beyond the paper: their figures, the learned arena game, and the full-size runs.

A study is a sweep spec (:mod:`hydrotheory.sweep.spec`, packaged in ``hydrotheory/studies/``);
its **kind** is its name less ``_small`` and says what draws it:

==============================  ==============================================================
kind                            figure
==============================  ==============================================================
noise, speed_ratio, dipole      :func:`hydrotheory.figures.supplementary.supplementary_figure`
collective, group_escape        :func:`hydrotheory.figures.collective.collective_figure`
arena                           :func:`hydrotheory.figures.arena.arena_figure`, whose panel (c)
                                is a game of a pursuer trained in the arena
                                (:func:`learned_arena_game`)
ablation                        :func:`hydrotheory.figures.ablation.ablation_figure` (the
                                feature ablation of Appendix B; its README gives a verdict on
                                each of the paper's three claims, computed from the results)
==============================  ==============================================================

``make figures`` runs the ``_small`` specs (:mod:`hydrotheory.reproduce.steps`).  The full size
of a study is one command, whose outputs are committed under ``paper_figures/studies/<name>/``::

    python -m hydrotheory.reproduce.studies collective --out paper_figures/studies/collective

It runs the sweep resumably (one worker unless ``--workers``), then writes beside the sweep's
own files (``spec.toml``, ``tasks/*.json``, ``results.parquet``): ``results.csv``,
``<name>.png``, ``README.md`` (the tables of :mod:`hydrotheory.reproduce.study_tables`) and
``manifest.json`` (git commit, wall time, summed task time).  The arena study also trains the
pursuer of panel (c) (``arena_game.json`` and ``arena_game.npz``).

A folder holding the study of another spec is refused in one line (:mod:`hydrotheory.sweep.guard`);
``--force`` computes the new study in a staging folder beside it and swaps it in once complete.
Usage mistakes, refusals, Ctrl-C (exit 130) and a second process writing into the same ``--out``
each end in one line (:mod:`hydrotheory.core.entry`, as for the ``hydrotheory`` command).
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

from hydrotheory.core.entry import (OneLineParser, guarded, interrupted, output_lock, quiet_interrupts_while_importing,
                                    quiet_resource_tracker)

PROG = "python -m hydrotheory.reproduce.studies"
if __name__ == "__main__":       # Ctrl-C during the imports below: one line, exit 130
    quiet_interrupts_while_importing(PROG)

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np
import pandas as pd

from hydrotheory.agents.policies import random_policy
from hydrotheory.analysis.model_games import arena_flow, arena_game
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.io import atomic_savez, atomic_write_text
from hydrotheory.core.markdown import markdown_escape
from hydrotheory.core.params import Params
from hydrotheory.core.seeding import child_seed
from hydrotheory.figures import style
from hydrotheory.figures.ablation import ablation_figure
from hydrotheory.figures.arena import arena_figure
from hydrotheory.figures.collective import collective_figure
from hydrotheory.figures.supplementary import STUDIES, supplementary_figure
from hydrotheory.learning.training import train_learner
from hydrotheory.reproduce.study_tables import TEAM_AXES, spec_size, study_tables
from hydrotheory.sweep.dask_sweep import check_out, run_sweep
from hydrotheory.sweep.guard import check_not_foreign, replace_when_complete, spec_difference
from hydrotheory.sweep.spec import load_spec

__all__ = ["study_kind", "ArenaGame", "learned_arena_game", "save_arena_game", "load_arena_game", "arena_game_label",
           "figure_groups", "study_figure", "full_size_command", "task_seconds", "run_full_study", "study_readme",
           "spec_title",
           "main", "FULL_ARENA_GAME", "KINDS"]

KINDS = (*STUDIES, *TEAM_AXES, "arena", "ablation")


@dataclass(frozen=True)
class ArenaGame:
    """Panel (c) of the arena figure: a phase-1 pursuer trained in an arena of ``radius``
    (``episodes`` games against the random evader, the spec's [base] otherwise), then the first of
    ``candidates`` games that ends in a capture after ``min_fraction`` Tmax (a game long enough to
    meet the rim)."""

    radius: float = 2.0
    episodes: int = 200
    candidates: int = 20
    min_fraction: float = 0.3


#: The drawn game of the full-size arena study.
FULL_ARENA_GAME = ArenaGame(radius=2.0, episodes=400)


def study_kind(name: str) -> str:
    """The kind of a study from its spec name; a name of no known kind is refused."""
    kind = name.removesuffix("_small")
    if kind not in KINDS:
        raise ValueError(f"study {name!r} is of no known kind; allowed: {', '.join(KINDS)} (optionally _small)")
    return kind


def full_size_command(kind: str) -> str:
    return f"python -m hydrotheory.reproduce.studies {kind} --out paper_figures/studies/{kind}"


# -- panel (c): a learned game in the arena ------------------------------------------------------
def learned_arena_game(base: Params, game: ArenaGame, seed: int) -> dict:
    """Train a phase-1 pursuer in the arena (stream ``seed``, key (0,)), then search its games
    against the random evader (seed ``child_seed(seed, 1)``) with :func:`arena_game`.

    Returns ``{"xi", "trajectory", "info"}``: the actor on raw features, the drawn game and a
    JSON-able description (episode, T/Tmax, the last training games' <T>/Tmax)."""
    params = base.with_overrides([f"arena.radius={game.radius!r}"])
    learned = train_learner(params, "pursuer", random_policy(), game.episodes, seed=seed, key=(0,))
    k, res = arena_game(params, learned.policy, seed=child_seed(seed, 1), candidates=game.candidates,
                        min_fraction=game.min_fraction)
    tail = np.asarray(learned.T[-min(100, game.episodes):], dtype=float) / params.max_decisions
    info = {"radius": game.radius, "train_episodes": game.episodes, "candidates": game.candidates,
            "min_fraction": game.min_fraction, "seed": seed, "episode": int(k),
            "T_over_Tmax": float(res.T_over_Tmax), "captured": bool(res.captured),
            "train_last_T_over_Tmax": float(tail.mean()), "params": params.to_dict()}
    return {"xi": learned.xi, "trajectory": res.trajectory, "info": info}


def save_arena_game(folder, game: dict) -> None:
    folder = Path(folder)
    atomic_savez(folder / "arena_game.npz", xi=game["xi"], trajectory=np.asarray(game["trajectory"], dtype=float))
    atomic_write_text(folder / "arena_game.json", json.dumps(game["info"], indent=2) + "\n")


def load_arena_game(folder) -> dict:
    folder = Path(folder)
    with np.load(folder / "arena_game.npz", allow_pickle=False) as z:
        arrays = {"xi": z["xi"], "trajectory": z["trajectory"]}
    return {**arrays, "info": json.loads((folder / "arena_game.json").read_text())}


def arena_game_label(info: dict) -> str:
    return (f"pursuer trained {info['train_episodes']} games here, vs random\n"
            f"game {info['episode']}: T/Tmax = {info['T_over_Tmax']:.2f}")


# -- figures -----------------------------------------------------------------------------------
def figure_groups(names) -> list[tuple[str, list[str]]]:
    """``(figure stem, spec names)`` per figure, stem ``supplementary_<name>``: a group-escape study
    joins the figure of the collective one (and the reverse), one of each kind per figure."""
    groups, team = [], None
    for name in names:
        kind = name.removesuffix("_small")
        if kind in TEAM_AXES and team is not None and kind not in {n.removesuffix("_small") for n in team}:
            team.append(name)
            continue
        groups.append((f"supplementary_{name}", [name]))
        if kind in TEAM_AXES and team is None:
            team = groups[-1][1]
    return groups


def study_figure(tables: dict, game: dict | None = None):
    """The figure of one or two studies of a kind: ``tables`` maps spec names to results tables
    (a collective and a group-escape study share one figure); ``game`` is the arena's panel (c)."""
    kinds = {name: study_kind(name) for name in tables}
    if set(kinds.values()) <= set(TEAM_AXES) and len(set(kinds.values())) == len(kinds):
        by = {kind: tables[name] for name, kind in kinds.items()}
        return collective_figure(by.get("collective"), by.get("group_escape"))
    if len(tables) != 1:
        raise ValueError(f"one figure draws one study, or a collective and a group-escape one; got {sorted(tables)}")
    (name, table), = tables.items()
    if kinds[name] == "ablation":
        return ablation_figure(table)
    if kinds[name] == "arena":
        if game is None:
            raise ValueError("the arena figure needs its learned game (panel c)")
        params = Params.from_dict(game["info"]["params"])
        return arena_figure(table, params, arena_flow(params), game["trajectory"], arena_game_label(game["info"]))
    return supplementary_figure(name, table)


# -- the full-size run ---------------------------------------------------------------------------
def _git(*args) -> str:
    root = Path(__file__).resolve().parents[2]
    return subprocess.run(["git", *args], cwd=root, capture_output=True, text=True, timeout=10,
                          check=True).stdout.strip()


def _git_commit() -> dict:
    """The checkout's commit, and whether tracked files differ from it (None outside git)."""
    try:
        return {"commit": _git("rev-parse", "HEAD"), "dirty": _git("status", "--porcelain", "--untracked-files=no") != ""}
    except (OSError, subprocess.SubprocessError):
        return {"commit": None, "dirty": None}


class CpuMeter:
    """CPU seconds of this process and of its descendants (the sweep's worker processes), sampled
    from ``/proc`` every ``every`` seconds while in use; ``seconds`` is None where there is no ``/proc``."""

    def __init__(self, every: float = 1.0):
        self.every, self.seconds, self._seen = every, None, {}
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._sample_until_stopped, daemon=True)

    def __enter__(self):
        self._start = time.process_time()
        if Path("/proc/self/stat").exists():
            self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join()
            self.seconds = time.process_time() - self._start + sum(self._seen.values())
        return False

    def _sample_until_stopped(self):
        while True:
            self._seen.update(_descendant_cpu(os.getpid()))
            if self._stop.wait(self.every):
                return


def _descendant_cpu(root: int) -> dict:
    """{pid: user + system CPU seconds} of every descendant of ``root`` (Linux ``/proc``)."""
    parent, cpu = {}, {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue                      # a process that ended while being read
        pid = int(stat.parent.name)
        parent[pid] = int(fields[1])
        cpu[pid] = (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    out = {}
    for pid in cpu:
        p = parent.get(pid)
        while p is not None and p != root and p in parent:
            p = parent[p]
        if p == root and pid != root:
            out[pid] = cpu[pid]
    return out


def task_seconds(out_dir) -> float:
    """Summed run time of the sweep's finished tasks (each on one single-threaded worker)."""
    return float(sum(json.loads(p.read_text()).get("elapsed_s", 0.0) for p in Path(out_dir).glob("tasks/*.json")))


def run_full_study(name: str, out_dir, workers: int = 1, progress: bool = True,
                   game: ArenaGame = FULL_ARENA_GAME, force: bool = False) -> dict:
    """Run (or finish) study ``name`` into ``out_dir`` with its figure, tables and manifest.

    A folder holding the study of another spec is refused, or with ``force`` replaced once the new
    study is complete (computed in :func:`hydrotheory.sweep.guard.staging_folder` until then)."""
    spec = load_spec(name)
    kind = study_kind(spec.name)
    out_dir = Path(out_dir)
    check_out(out_dir)
    if force and spec_difference(out_dir, spec) is not None:
        return replace_when_complete(out_dir, spec, lambda stage: run_full_study(name, stage, workers, progress, game))
    check_not_foreign(out_dir, spec, f"choose another --out, or replace it with {PROG} {kind} --out DIR --force "
                                     "(the old results stay until the new ones are complete)")
    t0, git = time.perf_counter(), _git_commit()
    with CpuMeter() as cpu:
        table = run_sweep(spec, out_dir, workers=workers, progress=progress)
        drawn = _arena_game_of(spec, out_dir, game) if kind == "arena" else None
    atomic_write_text(out_dir / "results.csv", table.to_csv(index=False, float_format="%.10g"))
    fig = study_figure({spec.name: table}, drawn)
    style.save(fig, out_dir / spec.name)
    plt.close(fig)
    manifest = {"study": spec.name, "command": full_size_command(kind), "size": spec_size(spec),
                "tasks": len(table), "workers": workers, "wall_s": round(time.perf_counter() - t0, 1),
                "task_seconds": round(task_seconds(out_dir), 1),
                "cpu_s": None if cpu.seconds is None else round(cpu.seconds, 1), "git": git,
                **({"arena_game": drawn["info"]} if drawn else {})}
    atomic_write_text(out_dir / "manifest.json", json.dumps(manifest, indent=2) + "\n")
    atomic_write_text(out_dir / "README.md", markdown_escape(study_readme(spec, table, manifest)))
    return manifest


def _arena_game_of(spec, out_dir: Path, game: ArenaGame) -> dict:
    """The drawn game of a full-size arena study: the stored one if it was made alike, else trained now."""
    seed = child_seed(spec.root_seed, 7)
    try:
        stored = load_arena_game(out_dir)
        info = stored["info"]
        made = (info["radius"], info["train_episodes"], info.get("candidates"), info.get("min_fraction"), info["seed"])
        if made == (game.radius, game.episodes, game.candidates, game.min_fraction, seed) and \
                info["params"] == spec.base.with_overrides([f"arena.radius={game.radius!r}"]).to_dict():
            return stored
    except (OSError, KeyError, ValueError):
        pass
    t0 = time.perf_counter()
    drawn = learned_arena_game(spec.base, game, seed)
    drawn["info"]["wall_s"] = round(time.perf_counter() - t0, 1)
    save_arena_game(out_dir, drawn)
    return drawn


def study_readme(spec, table: pd.DataFrame, manifest: dict) -> str:
    kind = study_kind(spec.name)
    workers = f"{manifest['workers']} worker{'s' if manifest['workers'] != 1 else ''}"
    lines = [f"# Study `{spec.name}`", "", f"Generated by `{manifest['command']}` (do not edit: rerun it). "
             f"{spec_title(spec)}", "",
             f"Size: {manifest['size']}; {manifest['tasks']} tasks. Wall time {manifest['wall_s']:.0f} s with "
             f"{workers} (this call), {_cpu_text(manifest)}; the tasks' summed run time "
             f"{manifest['task_seconds']:.0f} s (each task's own wall time, also where an earlier call ran it). "
             f"Commit `{manifest['git']['commit']}`{' (with local changes)' if manifest['git']['dirty'] else ''}.",
             "", f"![{spec.name}]({spec.name}.png)", "", *study_tables(kind, table)]
    if "arena_game" in manifest:
        info = manifest["arena_game"]
        lines += [f"Panel (c): {_one_line(arena_game_label(info))}; the learner's last training games "
                  f"<T>/Tmax = {info['train_last_T_over_Tmax']:.3f}.", ""]
    lines += ["Files: `results.csv` (one row per task), `tasks/*.json` (each task's record), `spec.toml`, "
              "`manifest.json`.", ""]
    return "\n".join(lines)


def _cpu_text(manifest: dict) -> str:
    cpu = manifest.get("cpu_s")
    return "CPU time not measured" if cpu is None else f"{cpu / 60:.1f} CPU-minutes (this call, workers included)"


def spec_title(spec) -> str:
    """The first comment line of a spec (what it studies), as a sentence; empty if none."""
    first = spec.source.lstrip().splitlines()[0] if spec.source.strip() else ""
    return f"{first.lstrip('# ').rstrip('.')}." if first.startswith("#") else ""


def _one_line(text: str) -> str:
    return text.replace("\n", "; ")


def _parser() -> OneLineParser:
    parser = OneLineParser(prog=PROG, description="Run a packaged study at full size with its figure and tables.")
    parser.add_argument("study", help="packaged study: " + ", ".join(KINDS))
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder (reused on rerun)")
    parser.add_argument("--workers", type=int, default=1, help="worker processes (default 1)")
    parser.add_argument("--force", action="store_true",
                        help="replace a folder holding the study of another spec, once the new one is complete")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    return parser


def main(argv=None) -> int:
    """Command line of a full-size study; usage mistakes, refusals, file-system faults, Ctrl-C and a
    second writer of the same ``--out`` each end in one line (:mod:`hydrotheory.core.entry`)."""
    entry = argv is None
    try:
        args = _parser().parse_args(sys.argv[1:] if argv is None else list(argv))
    except KeyboardInterrupt:
        return interrupted(PROG, entry)
    quiet_resource_tracker()
    return guarded(PROG, lambda: _main(args), entry)


def _main(args) -> int:
    if args.study not in KINDS:
        raise HydrotheoryError(f"unknown study {args.study!r}; allowed: {', '.join(KINDS)}")
    if args.workers < 1:
        raise HydrotheoryError(f"--workers must be >= 1, got {args.workers}")
    with output_lock(args.out):
        manifest = run_full_study(args.study, args.out, args.workers, not args.no_progress, force=args.force)
    print(f"{manifest['study']}: {manifest['tasks']} tasks in {manifest['wall_s']:.0f} s -> {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
