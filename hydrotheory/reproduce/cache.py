"""Finished work on disk, keyed by what determines it, checked before it is reused.

A piece of work (an audit, a scan, a set of training runs) is described by a
JSON-able ``spec``: the parameters, sizes, seeds and a fingerprint of the code
that computes it.  It lives in ``DATA/<name>-<key>/`` with ``key`` a hash of
the spec; its ``work.json`` -- written atomically, last -- records the spec,
the wall time, when it finished and the size and SHA-256 of every file.

* ``work.json`` present, its spec equal to the requested one and every file
  intact: reused.
* a file damaged or missing (or an entry from before checksums were recorded):
  said in one line and recomputed -- resumable work resumes (training repairs
  its runs), other work is computed afresh.
* ``work.json`` with another spec (a collision or an edited file): recomputed.
* ``work.json`` unreadable (truncated, not JSON): said in one line, then as without it.
* folder without ``work.json`` (interrupted): resumed if the work is
  resumable, else computed afresh.

Work that is not resumable (or is recomputed from scratch) is computed in a
temporary folder beside its final one and swapped in when complete, so the old
folder stays whole until then; resumable work is computed in its own folder, so
that an interruption can be resumed.  Temporary folders and files of killed
processes are removed on the next call.
"""
from __future__ import annotations

import contextlib
import hashlib
import importlib
import json
import os
import re
import shutil
import time
from dataclasses import dataclass
from pathlib import Path

from hydrotheory.core.io import (atomic_write_text, file_record, process_alive, record_problem, remove_stale_temps,
                                 swap_dirs)

__all__ = ["Cached", "work_key", "normalise", "code_fingerprint", "cached", "folder_records", "damage"]

MARKER = "work.json"
_TMP_DIR = re.compile(r"^\.(.+)\.tmp-(\d+)$")


@dataclass(frozen=True)
class Cached:
    path: Path          # the work's folder
    reused: bool        # True if nothing was computed now
    wall_s: float       # wall time of the computation (when it was done)
    spec: dict


def normalise(spec) -> dict:
    """The spec as it reads back from JSON (tuples become lists, keys sorted)."""
    return json.loads(json.dumps(spec, sort_keys=True))


def work_key(spec) -> str:
    return hashlib.sha256(json.dumps(normalise(spec), sort_keys=True).encode()).hexdigest()[:16]


def code_fingerprint(*modules: str) -> str:
    """Hash of the source files of the named modules (packages: every .py inside)."""
    h = hashlib.sha256()
    for name in sorted(modules):
        mod = importlib.import_module(name)
        path = Path(mod.__file__)
        files = sorted(path.parent.rglob("*.py")) if path.name == "__init__.py" else [path]
        for f in files:
            h.update(f.name.encode())
            h.update(f.read_bytes())
    return h.hexdigest()[:16]


# -- the files of a piece of work -----------------------------------------------------------------
def _ours(rel: Path) -> bool:
    """Files that make up the work: not the marker, not hidden (temporaries, scratch), not locks."""
    return rel.name not in (MARKER, "run.lock") and not any(part.startswith(".") for part in rel.parts)


def folder_records(path: Path) -> dict:
    """``{relative path: {size, sha256}}`` of every file of the work in ``path``."""
    return {p.relative_to(path).as_posix(): file_record(p) for p in sorted(path.rglob("*"))
            if p.is_file() and _ours(p.relative_to(path))}


def damage(path: Path, marker: dict) -> dict:
    """``{relative path: problem}`` of the files that differ from the marker's records."""
    files = marker.get("files")
    if not isinstance(files, dict):
        return {MARKER: "records no checksums (written by an older version)"}
    return {rel: problem for rel, rec in sorted(files.items()) if (problem := record_problem(path / rel, rec))}


def _read_marker(path: Path):
    try:
        marker = json.loads((path / MARKER).read_text())
    except (OSError, json.JSONDecodeError, UnicodeDecodeError):
        return None
    return marker if isinstance(marker, dict) else None


def _clean_leftovers(data_dir: Path, path: Path) -> None:
    """Temporary folders of killed computations of this work, and temporary files inside it."""
    if data_dir.is_dir():
        for p in data_dir.iterdir():
            m = _TMP_DIR.match(p.name)
            if m and m.group(1) == path.name and p.is_dir() and not process_alive(int(m.group(2))):
                shutil.rmtree(p, ignore_errors=True)
    remove_stale_temps(path, recursive=True)


def _say_damage(log, name: str, path: Path, problems: dict) -> None:
    rel, problem = next(iter(problems.items()))
    more = f" (and {len(problems) - 1} more file(s))" if len(problems) > 1 else ""
    log(f"[{name}] {path / rel}: {problem}{more}; recomputing")


# -- reuse or compute -----------------------------------------------------------------------------
def cached(data_dir, name: str, spec: dict, compute, *, force=False, resumable=False, log=print) -> Cached:
    """Reuse or run ``compute(folder, resume: bool)`` for the work ``(name, spec)``."""
    spec = normalise(spec)
    data_dir = Path(data_dir)
    path = data_dir / f"{name}-{work_key(spec)}"
    _clean_leftovers(data_dir, path)
    marker = _read_marker(path) if path.exists() else None
    if marker is None and (path / MARKER).exists():
        log(f"[{name}] {path / MARKER}: unreadable (damaged); recomputing")
    damaged = {}
    if marker is not None and not force:
        if marker.get("spec") == spec:
            damaged = damage(path, marker)
            if not damaged:
                log(f"[{name}] reusing {path} (computed in {marker.get('wall_s', 0):.1f} s)")
                return Cached(path, True, float(marker.get("wall_s", 0.0)), spec)
            _say_damage(log, name, path, damaged)
        else:
            log(f"[{name}] {path} holds other parameters; recomputing")
    same_work = marker is None or marker.get("spec") == spec
    work = (name, spec, compute, log)
    if resumable and not force and same_work:
        wall = _in_place(path, damaged, work)    # an interruption stays resumable
    else:
        wall = _compute_aside(path, work)
    return Cached(path, False, wall, spec)


def _in_place(path: Path, damaged: dict, work) -> float:
    """Resumable work in its own folder: drop the damaged files (they are not finished work) and continue."""
    name, spec, compute, log = work
    resume = path.is_dir()
    for rel in damaged:
        with contextlib.suppress(FileNotFoundError, IsADirectoryError):
            (path / rel).unlink()
    with contextlib.suppress(FileNotFoundError):
        (path / MARKER).unlink()     # work in progress until the marker is written again
    path.mkdir(parents=True, exist_ok=True)
    log(f"[{name}] {'resuming' if resume else 'computing'} into {path}")
    t0 = time.perf_counter()
    compute(path, resume)
    wall = time.perf_counter() - t0
    _write_marker(path, name, spec, wall)
    return wall


def _compute_aside(path: Path, work) -> float:
    """Compute into a temporary folder beside ``path``, then swap it in, marker included (the old
    folder stays whole until then)."""
    name, spec, compute, log = work
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    log(f"[{name}] computing into {path}")
    try:
        t0 = time.perf_counter()
        compute(tmp, False)
        wall = time.perf_counter() - t0
        _write_marker(tmp, name, spec, wall)
        swap_dirs(tmp, path)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return wall


def _write_marker(path: Path, name: str, spec: dict, wall: float) -> None:
    record = {"name": name, "spec": spec, "wall_s": wall, "finished": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
              "files": folder_records(path)}
    atomic_write_text(path / MARKER, json.dumps(record, indent=2, sort_keys=True) + "\n")
