"""Finished work on disk, keyed by what determines it.

A piece of work (an audit, a scan, a set of training runs) is described by a
JSON-able ``spec``: the parameters, sizes, seeds and a fingerprint of the code
that computes it.  It lives in ``DATA/<name>-<key>/`` with ``key`` a hash of
the spec; its ``work.json`` -- written atomically, last -- records the spec,
the wall time and when it finished.

* ``work.json`` present and its spec equal to the requested one: reused.
* ``work.json`` present with another spec (a collision or an edited file):
  the folder is wiped and the work recomputed -- results are never mixed.
* folder present without ``work.json`` (interrupted): resumed if the work is
  resumable, else wiped and recomputed.
"""
from __future__ import annotations

import hashlib
import importlib
import json
import shutil
import time
from dataclasses import dataclass
from pathlib import Path

from hydrotheory.core.io import atomic_write_text

__all__ = ["Cached", "work_key", "normalise", "code_fingerprint", "cached"]

MARKER = "work.json"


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


def _read_marker(path: Path):
    try:
        return json.loads((path / MARKER).read_text())
    except (FileNotFoundError, json.JSONDecodeError):
        return None


def cached(data_dir, name: str, spec: dict, compute, *, force=False, resumable=False, log=print) -> Cached:
    """Reuse or run ``compute(folder, resume: bool)`` for the work ``(name, spec)``."""
    spec = normalise(spec)
    path = Path(data_dir) / f"{name}-{work_key(spec)}"
    marker = _read_marker(path) if path.exists() else None
    if marker is not None and not force:
        if marker.get("spec") == spec:
            log(f"[{name}] reusing {path} (computed in {marker.get('wall_s', 0):.1f} s)")
            return Cached(path, True, float(marker.get("wall_s", 0.0)), spec)
        log(f"[{name}] {path} holds other parameters; recomputing")
    resume = resumable and path.exists() and marker is None and not force
    if path.exists() and not resume:
        shutil.rmtree(path)
    path.mkdir(parents=True, exist_ok=True)
    log(f"[{name}] {'resuming' if resume else 'computing'} into {path}")
    t0 = time.perf_counter()
    compute(path, resume)
    wall = time.perf_counter() - t0
    record = {"name": name, "spec": spec, "wall_s": wall,
              "finished": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
    atomic_write_text(path / MARKER, json.dumps(record, indent=2, sort_keys=True) + "\n")
    return Cached(path, False, wall, spec)
