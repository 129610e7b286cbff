"""No finished work replaced: an output folder holding the sweep of another spec is refused.

A sweep folder keeps the spec it was run with (``spec.toml``).  Running a different spec into it
would mix two sweeps' task records and overwrite ``spec.toml`` and ``results.parquet``; so the
spec is compared (as TOML data: comments and layout do not count) before anything runs, and a
foreign folder is refused in one line naming what differs.  ``force`` replaces it instead: the
new sweep runs in a staging folder next to it (:func:`staging_folder`, resumable like any sweep)
and takes the old one's place only when complete, so the old results stay until then.
"""
from __future__ import annotations

import tomllib
from pathlib import Path

from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.io import swap_dirs

__all__ = ["spec_difference", "check_not_foreign", "staging_folder", "replace_when_complete"]

FORCE_HINT = ("choose another --out, or replace it with hydrotheory sweep SPEC --out DIR --force (the old results "
              "stay until the new ones are complete)")


def spec_difference(out_dir, spec) -> str | None:
    """What differs between ``spec`` (a :class:`~hydrotheory.sweep.spec.SweepSpec`) and the spec
    stored in ``out_dir`` (None: nothing stored, or the same spec)."""
    path = Path(out_dir) / "spec.toml"
    if not path.is_file() or not spec.source:
        return None
    try:
        old = tomllib.loads(path.read_text())
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        return f"its spec.toml cannot be read as TOML ({type(exc).__name__})"
    new = tomllib.loads(spec.source)
    if old == new:
        return None
    keys = sorted(k for k in old.keys() | new.keys() if old.get(k) != new.get(k))
    named = [f"{k} {old.get(k)!r} there, {new.get(k)!r} here" if k == "name" else k for k in keys]
    return f"spec {old.get('name')!r} is stored there; it differs in " + ", ".join(named)


def check_not_foreign(out_dir, spec, hint: str = FORCE_HINT) -> None:
    """Refuse ``out_dir`` if it holds the sweep of another spec, in one line naming the difference,
    how many task records it holds, and ``hint`` (how to proceed)."""
    diff = spec_difference(out_dir, spec)
    if diff is not None:
        done = len(list((Path(out_dir) / "tasks").glob("*.json")))
        raise HydrotheoryError(f"--out {str(out_dir)!r} holds the sweep of another spec ({diff}; "
                               f"{done} finished task{'s' if done != 1 else ''}); {hint}")


def staging_folder(out_dir) -> Path:
    """Where a forced replacement of ``out_dir`` runs until it is complete."""
    out_dir = Path(out_dir)
    return out_dir.with_name(f".{out_dir.name}.replacing")


def replace_when_complete(out_dir, spec, compute):
    """``compute(folder)`` into the staging folder of ``out_dir``, which then takes ``out_dir``'s place;
    returns what ``compute`` returned.  A staging folder left by a forced run of yet another spec is
    refused (it is somebody's unfinished work)."""
    stage = staging_folder(out_dir)
    check_not_foreign(stage, spec, f"remove {str(stage)!r}, the staging folder of an earlier --force")
    result = compute(stage)
    swap_dirs(stage, Path(out_dir))
    return result
