"""No finished work replaced unasked, for ``tournament``, ``train`` and ``reproduce``.

An ``--out`` holding the finished work of another plan, scheme or parameters is refused in one line
naming what differs and ``--force``, touching nothing; ``--force`` computes the new work beside the
old (a staging folder, or reproduce's render folder) and swaps it in only when complete, so an
interrupted ``--force`` leaves the old results byte for byte; the same plan still resumes.
"""
from __future__ import annotations

import argparse
import json
import subprocess
from dataclasses import asdict

import pytest

from conftest import run_cli
from hydrotheory.analysis import tournament as tour
from hydrotheory.learning.schemes import alternating
from hydrotheory.commands.parsers import tournament as tournament_options
from hydrotheory.core.params import Params
from hydrotheory.learning.phases import train_run
from hydrotheory.reproduce.pipeline import QUICK, finished_difference, plan_with

SET = ["--set", "game.Tmax_over_T0=0.5", "--set", "pursuer.D=0.05", "--set", "evader.D=-0.02"]
#: The tournament's option of run folders (its name changed from --runs, a count in train).
RUN_DIRS = next(o for a in tournament_options.register(argparse.ArgumentParser().add_subparsers())._actions
                for o in a.option_strings if o in ("--run-dirs", "--runs"))
TRAIN = ["train", "--runs", "1", "--phases", "2", "--episodes-per-phase", "3", "--workers", "1", *SET]



def _tree(folder):
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def _refused(rc, err, *words):
    lines = err.strip().splitlines()
    assert rc == 2 and len(lines) == 1 and "--force" in lines[0], err
    assert all(w in lines[0] for w in words), err


def _copy(src, dst):
    subprocess.run(["cp", "-a", str(src), str(dst)], check=True)
    return dst


# -- tournament -----------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def tournament(tmp_path_factory):
    base = tmp_path_factory.mktemp("tour")
    params = Params().with_overrides([s for s in SET if s != "--set"])
    train_run(params, base / "run0", run=0, seed=3, phases=2, episodes_per_phase=6, progress=False,
              checkpoint_every=6)
    args = ["tournament", RUN_DIRS, str(base / "run0"), "--seed", "1", "--workers", "1", "--baselines", "straight",
            *SET]
    for name, episodes in (("old", "2"), ("fresh", "3")):
        rc, err = run_cli(*args, "--episodes", episodes, "--out", str(base / name))
        assert rc == 0, err
    return base, args


@pytest.mark.parametrize("change, words", [
    (["--episodes", "3"], ["episodes (2 there, 3 here)"]),
    (["--episodes", "2", "--seed", "2"], ["seed (1 there, 2 here)"]),
    (["--episodes", "2", "--baselines", "straight", "mirroring"], ["baselines"]),
    (["--episodes", "2", "--set", "evader.v=0.09"], ["parameters"]),
])
def test_a_finished_tournament_of_another_plan_is_refused(tournament, tmp_path, change, words):
    base, args = tournament
    out = _copy(base / "old", tmp_path / "out")
    before = _tree(out)
    rc, err = run_cli(*args, *change, "--out", str(out))
    if "evader.v=0.09" in change:         # the runs' own parameters refuse first, in one line
        assert rc == 2 and len(err.strip().splitlines()) == 1, err
    else:
        _refused(rc, err, "finished tournament of another plan", *words)
    assert _tree(out) == before and sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_a_tournament_finished_before_plans_were_kept_is_compared_by_its_games(tournament, tmp_path):
    base, args = tournament
    out = _copy(base / "old", tmp_path / "out")
    (out / "plan.json").unlink()
    _refused(*run_cli(*args, "--episodes", "3", "--out", str(out)), "episodes (2 there, 3 here)")
    rc, err = run_cli(*args, "--episodes", "2", "--out", str(out))            # the same plan: finished again
    assert rc == 0, err
    assert (out / "crossplay.csv").read_bytes() == (base / "old" / "crossplay.csv").read_bytes()


def test_force_replaces_a_tournament_only_when_complete(tournament, tmp_path, monkeypatch):
    base, args = tournament
    out = _copy(base / "old", tmp_path / "out")
    before = _tree(out)
    real = tour.census_table

    def interrupted(*a, **k):        # crossplay.csv and metagame.json of the new plan are written by now
        assert _tree(out) == before
        raise KeyboardInterrupt

    monkeypatch.setattr(tour, "census_table", interrupted)
    rc, err = run_cli(*args, "--episodes", "3", "--out", str(out), "--force")
    assert rc == 130, err
    assert _tree(out) == before
    monkeypatch.setattr(tour, "census_table", real)
    rc, err = run_cli(*args, "--episodes", "3", "--out", str(out), "--force")
    assert rc == 0, err
    for name in ("crossplay.csv", "metagame.json", "census.csv", "plan.json"):
        assert (out / name).read_bytes() == (base / "fresh" / name).read_bytes(), name
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]
    rc, err = run_cli(*args, "--episodes", "3", "--out", str(out))             # now the same plan: reused
    assert rc == 0 and "--force" not in err, err


# -- train ----------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    base = tmp_path_factory.mktemp("train")
    for name, seed in (("old", "0"), ("fresh", "4")):
        rc, err = run_cli(*TRAIN, "--seed", seed, "--out", str(base / name))
        assert rc == 0, err
    return base


def _policies(folder):
    return {k: v for k, v in _tree(folder).items() if "/policies/" in k}


@pytest.mark.parametrize("change, words", [
    (["--seed", "4"], ["another plan", "seed (0 there, 4 here)"]),
    (["--seed", "0", "--set", "evader.v=0.09"], ["evader.v (0.1 there, 0.09 here)"]),
    (["--seed", "0", "--episodes-per-phase", "5"], ["episodes_per_phase (3 there, 5 here)"]),
    (["--seed", "0", "--scheme", "mmd"], ["scheme ('alternating' there, 'mmd' here)"]),
    (["--seed", "4", "--resume"], ["cannot resume with seed = 4"]),
    (["--seed", "0", "--resume", "--set", "evader.v=0.09"], ["cannot resume with other parameters"]),
])
def test_runs_of_another_plan_are_refused_naming_what_differs(trained, tmp_path, change, words):
    out = _copy(trained / "old", tmp_path / "out")
    before = _tree(out)
    _refused(*run_cli(*TRAIN, *change, "--out", str(out)), *words)
    assert _tree(out) == before and sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_runs_of_the_same_plan_ask_for_resume_and_resume(trained, tmp_path):
    out = _copy(trained / "old", tmp_path / "out")
    rc, err = run_cli(*TRAIN, "--seed", "0", "--out", str(out))
    assert rc == 2 and "pass --resume" in err and "this plan" in err, err
    rc, err = run_cli(*TRAIN, "--out", str(out), "--resume")
    assert rc == 0, err
    assert _policies(out) == _policies(trained / "old")


def test_force_replaces_the_runs_only_when_complete(trained, tmp_path, monkeypatch):
    out = _copy(trained / "old", tmp_path / "out")
    before = _tree(out)
    real = alternating.train_runs

    def killed(*a, **k):              # the new runs trained, then Ctrl-C before the swap
        real(*a, **k)
        assert _tree(out) == before
        raise KeyboardInterrupt

    monkeypatch.setattr(alternating, "train_runs", killed)
    rc, err = run_cli(*TRAIN, "--seed", "4", "--out", str(out), "--force")
    assert rc == 130, err
    assert _tree(out) == before
    monkeypatch.setattr(alternating, "train_runs", real)
    rc, err = run_cli(*TRAIN, "--seed", "4", "--out", str(out), "--force")      # continues in the staging folder
    assert rc == 0, err
    assert _policies(out) == _policies(trained / "fresh")
    assert json.loads((out / "run0" / "manifest.json").read_text())["plan"]["seed"] == 4
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_force_replaces_runs_of_another_scheme(trained, tmp_path):
    out = _copy(trained / "old", tmp_path / "out")
    rc, err = run_cli(*TRAIN, "--scheme", "mmd", "--out", str(out), "--force")
    assert rc == 0, err
    assert json.loads((out / "run0" / "manifest.json").read_text())["scheme"] == "mmd"


# -- reproduce ------------------------------------------------------------------------------------
def _finished(out, plan, params):
    """The manifest a finished reproduction leaves (what the refusal reads)."""
    out.mkdir()
    doc = {"param_hash": params.digest(), "params": params.to_dict(), "plan": asdict(plan), "files": {}}
    (out / "MANIFEST.json").write_text(json.dumps(doc))


REPRO = ["reproduce", "--quick", "--no-studies", "--no-progress", "--workers", "1"]


@pytest.mark.parametrize("plan, params, words", [
    (plan_with(QUICK, studies=(), seed=1), Params(), ["seed (1 there, 0 here)"]),
    (plan_with(QUICK, studies=(), scan_episodes=7), Params(), ["scan_episodes (7 there, 200 here)"]),
    (plan_with(QUICK, studies=()), Params().with_overrides(["evader.v=0.09"]), ["evader.v (0.09 there, 0.1 here)"]),
    (QUICK, Params(), ["studies"]),
])
def test_finished_figures_of_another_plan_are_refused_before_any_step(tmp_path, plan, params, words):
    out, data = tmp_path / "out", tmp_path / "data"
    _finished(out, plan, params)
    before = _tree(out)
    _refused(*run_cli(*REPRO, "--out", str(out), "--data", str(data)), "another plan", *words)
    assert _tree(out) == before and sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_the_same_plan_and_a_plan_with_fields_added_since_are_not_refused(tmp_path):
    plan = plan_with(QUICK, studies=())
    _finished(tmp_path / "a", plan, Params())
    assert finished_difference(tmp_path / "a", Params(), plan) is None
    doc = json.loads((tmp_path / "a" / "MANIFEST.json").read_text())
    del doc["plan"]["schemes"]                  # written before the plan had this field
    (tmp_path / "a" / "MANIFEST.json").write_text(json.dumps(doc))
    assert finished_difference(tmp_path / "a", Params(), plan) is None
    assert finished_difference(tmp_path / "nothing", Params(), plan) is None
