"""Every cached file repairs itself: each kind is damaged in turn and the work is asked for again.

Faults: ``truncate`` (the first half of the file kept), ``flip`` (one byte in the middle inverted)
and ``delete``.  For every file a command reuses (tournament pairs and outputs, sweep task records,
comparison units and gap records, training checkpoints, logs and policies of the three schemes,
stored best responses and their games, the reproduce cache) the rule is: the rerun exits 0, names
a damaged (not a deleted) file in one line, and ends with the bytes of an undamaged run; a command
that reads a run it does not own (``exploit``) refuses in one line naming the repair instead.
Run with ``-s`` for the matrix (command x fault: cases / failures).
"""
from __future__ import annotations

import argparse
import collections
import contextlib
import io
import json
import shutil
from pathlib import Path

import pytest

from hydrotheory import cli
from hydrotheory.commands.parsers import tournament as tournament_options
from hydrotheory.core.params import Params
from hydrotheory.learning import comparison
from hydrotheory.learning.population import ResponseStore, kept_best_responses
from hydrotheory.analysis import tournament as tour
from hydrotheory.reproduce import cache

pytestmark = pytest.mark.slow

FAULTS = ("truncate", "flip", "delete")
SETS = ["game.Tmax_over_T0=0.5", "pursuer.D=0.05", "evader.D=-0.02"]
SET = [a for s in SETS for a in ("--set", s)]
RUN_DIRS = next(o for a in tournament_options.register(argparse.ArgumentParser().add_subparsers())._actions
                for o in a.option_strings if o in ("--run-dirs", "--runs"))
MATRIX: dict = collections.defaultdict(lambda: [0, 0])


def damage(path: Path, fault: str) -> None:
    data = path.read_bytes()
    if fault == "truncate":
        path.write_bytes(data[: len(data) // 2])
    elif fault == "flip":
        i = len(data) // 2
        path.write_bytes(data[:i] + bytes([data[i] ^ 0xFF]) + data[i + 1:])
    else:
        path.unlink()


def _quiet(fn, *a, **k):
    """(what ``fn`` returns, stderr); stdout is kept in ``_quiet.stdout`` (some notes go there)."""
    err, std = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(std):
        out = fn(*a, **k)
    _quiet.stdout = std.getvalue()
    return out, err.getvalue()


def _refused_naming(rc: int, err: str, repair: str) -> bool:
    """Whether the rerun refused in one line naming ``repair``."""
    lines = err.strip().splitlines()
    return rc == 2 and len(lines) == 1 and repair in lines[0] and "Traceback" not in err


def _tree(folder: Path, skip=()) -> dict:
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file() and not any(s in p.relative_to(folder).as_posix() for s in skip)}


@contextlib.contextmanager
def case(command: str, fault: str):
    """Count one case of the matrix; a failed assertion inside counts as its failure."""
    cell = MATRIX[(command, fault)]
    cell[0] += 1
    try:
        yield
    except BaseException:
        cell[1] += 1
        raise


def _check_repair(err: str, fault: str, rel: str) -> None:
    """A damaged file is named in a line of stderr; no traceback whatever the fault."""
    assert "Traceback" not in err, err
    if fault != "delete":
        said = err + getattr(_quiet, "stdout", "")
        assert any(Path(rel).name in line for line in said.splitlines()), said


def _fresh_copy(src: Path, dst: Path) -> Path:
    shutil.copytree(src, dst, symlinks=True)
    return dst


# -- the sweep ------------------------------------------------------------------------------------
SPEC = ('name = "alpha"\nroot_seed = 1\nreplicates = 2\ntasks = ["pure_pursuit_phase"]\n'
        '[base]\ngame = { Tmax_over_T0 = 1.0 }\n[args.pure_pursuit_phase]\nepisodes = 2\nN_p = 5\n')


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    base = tmp_path_factory.mktemp("sweep")
    (base / "spec.toml").write_text(SPEC)
    rc, err = _quiet(cli.main, ["sweep", str(base / "spec.toml"), "--out", str(base / "ref"), "--workers", "1"])
    assert rc == 0, err
    return base


def _results(folder: Path) -> dict:
    recs = {p.name: json.loads(p.read_text()) for p in (folder / "tasks").glob("*.json")}
    return {k: (r["result"], r["seed"], r["params"]) for k, r in recs.items()}


@pytest.mark.parametrize("fault", FAULTS)
@pytest.mark.parametrize("what", ["record", "spec.toml", "results.parquet"])
def test_sweep_repairs(sweep, tmp_path, fault, what):
    with case("sweep", fault):
        out = _fresh_copy(sweep / "ref", tmp_path / "out")
        rel = next(p.relative_to(out).as_posix() for p in sorted((out / "tasks").glob("*.json"))) \
            if what == "record" else what
        damage(out / rel, fault)
        argv = ["sweep", str(sweep / "spec.toml"), "--out", str(out), "--workers", "1"]
        rc, err = _quiet(cli.main, argv)
        if what == "spec.toml" and fault != "delete":     # the folder no longer says whose sweep it is
            assert _refused_naming(rc, err, "--force"), err
            rc, err = _quiet(cli.main, [*argv, "--force"])
        assert rc == 0, err
        if what == "record":
            _check_repair(err, fault, rel)
        assert (out / "results.parquet").read_bytes() == (sweep / "ref" / "results.parquet").read_bytes()
        assert _results(out) == _results(sweep / "ref")


# -- the tournament -------------------------------------------------------------------------------
_TRAIN = ["train", "--runs", "1", "--phases", "2", "--episodes-per-phase", "4", "--workers", "1", *SET]
TRAIN_ARGS = {"alternating": [*_TRAIN, "--scheme", "alternating"], "mmd": [*_TRAIN, "--scheme", "mmd"],
              "psro": [*_TRAIN, "--scheme", "psro", "--psro-iterations", "2", "--psro-episodes", "2",
                       "--psro-eval-episodes", "2"]}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Finished tiny runs of the three schemes, and a tournament of the alternating one."""
    base = tmp_path_factory.mktemp("runs")
    for scheme, argv in TRAIN_ARGS.items():
        rc, err = _quiet(cli.main, [*argv, "--out", str(base / scheme)])
        assert rc == 0, err
    rc, err = _quiet(cli.main, _tournament_args(base, base / "tour"))
    assert rc == 0, err
    return base


def _tournament_args(base: Path, out: Path) -> list:
    return ["tournament", RUN_DIRS, str(base / "alternating"), "--episodes", "2", "--seed", "1", "--workers", "1",
            "--baselines", "straight", "--out", str(out), *SET]


@pytest.mark.parametrize("fault", FAULTS)
@pytest.mark.parametrize("what", ["pair", "crossplay.csv", "metagame.json", "census.csv", "plan.json"])
def test_tournament_repairs(runs, tmp_path, fault, what):
    with case("tournament", fault):
        out = _fresh_copy(runs / "tour", tmp_path / "out")
        rel = next(p.relative_to(out).as_posix() for p in sorted((out / "pairs").glob("*.npz"))) \
            if what == "pair" else what
        damage(out / rel, fault)
        rc, err = _quiet(cli.main, _tournament_args(runs, out))
        assert rc == 0, err
        if what == "pair":
            _check_repair(err, fault, rel)
        assert _tree(out) == _tree(runs / "tour")


# -- training runs of the three schemes (train --resume repairs them) -----------------------------------
TRAIN_FILES = {"alternating": ["run0/checkpoint.npz", "run0/episodes.parquet", "run0/policies/phase01_pursuer.npz",
                               "run0/manifest.json"],
               "mmd": ["run0/checkpoint.npz", "run0/episodes.parquet", "run0/policies/pursuer.npz"],
               "psro": ["run0/checkpoint.npz", "run0/pursuers.json"]}
#: Records of time and of the resumptions themselves, not results.
VOLATILE = ("manifest.json", "run.lock", "history.json")


def _results_tree(folder: Path) -> dict:
    return _tree(folder, skip=VOLATILE)


@pytest.mark.parametrize("fault", FAULTS)
@pytest.mark.parametrize("scheme, rel", [(s, f) for s, files in TRAIN_FILES.items() for f in files])
def test_train_resume_repairs(runs, tmp_path, fault, scheme, rel):
    with case(f"train {scheme}", fault):
        out = _fresh_copy(runs / scheme, tmp_path / "out")
        damage(out / rel, fault)
        rc, err = _quiet(cli.main, ["train", "--out", str(out), "--resume", "--workers", "1"])
        if rel.endswith("manifest.json"):          # the run's plan is gone: refused, naming the repair
            assert _refused_naming(rc, err, "--force"), err
            rc, err = _quiet(cli.main, [*TRAIN_ARGS[scheme], "--out", str(out), "--force"])
        assert rc == 0, err
        assert "Traceback" not in err, err
        assert _results_tree(out) == _results_tree(runs / scheme)


@pytest.mark.parametrize("fault", FAULTS)
@pytest.mark.parametrize("rel", ["run0/episodes.parquet", "run0/manifest.json"])
def test_exploit_refuses_a_damaged_run_naming_the_repair(runs, tmp_path, fault, rel):
    with case("exploit", fault):
        out = _fresh_copy(runs / "alternating", tmp_path / "out")
        damage(out / rel, fault)
        before = _tree(out)
        rc, err = _quiet(cli.main, ["exploit", str(out / "run0/policies/phase01_pursuer.npz"), "--episodes", "2",
                                    "--eval-episodes", "2"])
        lines = err.strip().splitlines()
        assert rc != 0 and len(lines) == 1 and lines[0].startswith("hydrotheory exploit: error:"), err
        assert "--resume" in lines[0] or "--force" in lines[0], err          # the repair, named
        assert _tree(out) == before


# -- the scheme comparison ------------------------------------------------------------------------
TINY = ["--size", "smoke", "--budget", "12", "--checkpoints", "2", "--br-episodes", "2", "--eval-episodes", "2",
        "--seeds", "1", "--psro-iterations", "2", "--psro-eval-episodes", "2", "--crossplay-episodes", "3",
        "--schemes", "alternating", *SET]


@pytest.fixture(scope="module")
def compared(tmp_path_factory):
    out = tmp_path_factory.mktemp("cmp") / "ref"
    rc, err = _quiet(comparison.main, ["--out", str(out), *TINY])
    assert rc == 0, err
    return out


@pytest.mark.parametrize("fault", FAULTS)
@pytest.mark.parametrize("rel", ["units/alternating-seed0.npz", "units/uniform.npz", "units/crossplay.npz",
                                 "summary.json", "manifest.json", "schemes.csv"])
def test_comparison_repairs(compared, tmp_path, fault, rel):
    with case("comparison", fault):
        out = _fresh_copy(compared, tmp_path / "out")
        damage(out / rel, fault)
        rc, err = _quiet(comparison.main, ["--out", str(out), *TINY])
        assert rc == 0, err
        if rel.startswith("units/"):
            _check_repair(err, fault, rel)
        for name in ("schemes.csv", "crossplay.csv", "census.csv", "summary.json", *comparison_units(compared)):
            assert (out / name).read_bytes() == (compared / name).read_bytes(), name


def comparison_units(folder: Path) -> list:
    return [p.relative_to(folder).as_posix() for p in sorted((folder / "units").glob("*.npz"))]


@pytest.mark.parametrize("fault", FAULTS)
def test_a_measured_gap_record_repairs(tmp_path, fault):
    """The gap records a unit in progress keeps (``.work/<unit>/gap<k>.json``) are measured again."""
    with case("comparison gap record", fault):
        params = Params().with_overrides(SETS)
        sizes = comparison.Sizes(budget=12, checkpoints=1, br_episodes=2, eval_episodes=2, seeds=1,
                                 psro_iterations=1, psro_eval_episodes=2, crossplay_episodes=2)
        u = comparison._uniform(params)
        first, _ = _quiet(comparison._gap, params, sizes, 1, (u, u), tmp_path)
        record = tmp_path / "gap1.json"
        before = record.read_bytes()
        damage(record, fault)
        again, err = _quiet(comparison._gap, params, sizes, 1, (u, u), tmp_path)
        assert again == first and record.read_bytes() == before
        _check_repair(err, fault, "gap1.json")


# -- stored best responses ------------------------------------------------------------------------
@pytest.fixture(scope="module")
def responses(tmp_path_factory, runs):
    base = tmp_path_factory.mktemp("br")
    params = Params().with_overrides(SETS)
    population = tour.Population().add(*tour.baseline_members(params, ["straight", "mirroring"]))
    _quiet(kept_best_responses, params, population, [("evader", "straight")], 3, 1, ResponseStore(base / "ref", 2))
    return base, params, population


@pytest.mark.parametrize("fault", FAULTS)
@pytest.mark.parametrize("which", ["policy", "games"])
def test_stored_best_responses_repair(responses, tmp_path, fault, which):
    with case("best responses", fault):
        base, params, population = responses
        out = _fresh_copy(base / "ref", tmp_path / "out")
        rel = next(p.name for p in sorted(out.glob("*.npz")) if p.name.endswith("_games.npz") == (which == "games"))
        damage(out / rel, fault)
        _, err = _quiet(kept_best_responses, params, population, [("evader", "straight")], 3, 1,
                        ResponseStore(out, 2))
        _check_repair(err, fault, rel)
        assert _tree(out) == _tree(base / "ref")


# -- the reproduce cache --------------------------------------------------------------------------
def _work(folder: Path, resume: bool) -> None:
    """A small deterministic piece of work: an array file and a table."""
    import numpy as np

    from hydrotheory.core.io import atomic_savez, atomic_write_text
    atomic_savez(folder / "a.npz", x=np.arange(50.0) ** 0.5)
    atomic_write_text(folder / "table.csv", "".join(f"{k},{k * k}\n" for k in range(40)))


@pytest.mark.parametrize("fault", FAULTS)
@pytest.mark.parametrize("rel", ["a.npz", "table.csv", "work.json"])
def test_the_reproduce_cache_repairs(tmp_path, fault, rel):
    with case("reproduce cache", fault):
        said = []
        spec = {"what": "squares", "n": 40}
        first = cache.cached(tmp_path, "squares", spec, _work, log=said.append)
        ref = _tree(first.path, skip=("work.json",))
        damage(first.path / rel, fault)
        said.clear()
        again = cache.cached(tmp_path, "squares", spec, _work, log=said.append)
        assert not again.reused and again.path == first.path
        assert _tree(again.path, skip=("work.json",)) == ref
        if fault != "delete" or rel != "work.json":
            assert any(rel in line for line in said), said
        assert cache.cached(tmp_path, "squares", spec, _work, log=said.append).reused


def test_zz_print_the_matrix():
    """The matrix of the cases run in this process (command x fault: cases / failures)."""
    commands = sorted({c for c, _ in MATRIX})
    print("\ncorruption matrix (cases / failures)")
    print(f"{'command':<24}" + "".join(f"{f:>12}" for f in FAULTS))
    for c in commands:
        print(f"{c:<24}" + "".join(f"{'%d / %d' % tuple(MATRIX[(c, f)]):>12}" for f in FAULTS))
