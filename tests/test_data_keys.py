"""The data cache keys of ``hydrotheory reproduce`` hold the code that computes the data, not the figures.

Each step's spec fingerprints the source of the modules that produce its data
(:func:`hydrotheory.reproduce.cache.code_fingerprint`).  A figure module only draws, so editing
one (a restyle) must leave every key as it is -- the figure is redrawn, the Monte Carlo and the
training are reused -- while editing a producer must change the keys of the steps it computes.
The edit is simulated by reading one source file with a comment appended.
"""
from __future__ import annotations

from pathlib import Path

import pytest

import hydrotheory
from hydrotheory.core.params import Params
from hydrotheory.reproduce import steps
from hydrotheory.reproduce.cache import Cached, normalise, work_key
from hydrotheory.reproduce.pipeline import QUICK, Context

PACKAGE = Path(hydrotheory.__file__).parent
FIGURES = sorted((PACKAGE / "figures").glob("*.py"))


def data_keys(tmp_path) -> dict:
    """``{step: key}`` of every data step of the quick plan, nothing computed."""
    keys = {}

    def record(data_dir, name, spec, compute, **kw):
        keys[name] = work_key(spec)
        return Cached(Path(data_dir) / name, True, 0.0, normalise(spec))

    mp = pytest.MonkeyPatch()
    mp.setattr(steps, "cached", record)
    mp.setattr(steps.reproduce_runs, "check_runs", lambda ctx, path: None)
    try:
        ctx = Context(Params(), QUICK, tmp_path / "data", tmp_path / "out", "test", progress=False,
                      log=lambda *a: None)
        for _, step in steps.STEPS:
            step(ctx)
    finally:
        mp.undo()
    return keys


def edited(monkeypatch, target: Path) -> None:
    """Every read of ``target``'s bytes sees it with one more comment line (an edit of that module)."""
    read = Path.read_bytes

    def read_bytes(self):
        data = read(self)
        return data + b"\n# edited\n" if self.resolve() == target.resolve() else data

    monkeypatch.setattr(Path, "read_bytes", read_bytes)


@pytest.fixture(scope="module")
def keys(tmp_path_factory):
    return data_keys(tmp_path_factory.mktemp("keys"))


def test_every_data_step_has_a_key(keys):
    assert set(keys) == {name for name, _ in steps.STEPS}


@pytest.mark.parametrize("figure", FIGURES, ids=lambda p: p.name)
def test_restyling_a_figure_keeps_every_data_key(keys, figure, monkeypatch, tmp_path):
    edited(monkeypatch, figure)
    assert data_keys(tmp_path) == keys


@pytest.mark.parametrize("producer, step", [("analysis/reduced_model.py", "reduced"),
                                            ("analysis/model_games.py", "arena_game"),
                                            ("analysis/strategies.py", "switching"),
                                            ("analysis/switching.py", "switching"),
                                            ("analysis/baseline.py", "scan")])
def test_editing_a_producer_changes_its_key(keys, producer, step, monkeypatch, tmp_path):
    edited(monkeypatch, PACKAGE / producer)
    changed = data_keys(tmp_path)
    assert changed[step] != keys[step]
    assert changed["audit"] == keys["audit"]          # the symbolic audit does not run that code
