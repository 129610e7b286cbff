"""Integrity of what is on disk: damaged or missing files of a training run and of a cached step are
found by their checksums, said in one line, and rebuilt or recomputed -- never served, and never
by deleting a finished file before its replacement exists.

The reference for every repair is an undamaged copy: a repaired run must be byte-identical to it.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from hydrotheory.cli import main
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.io import file_record
from hydrotheory.core.params import Params
from hydrotheory.learning import runs
from hydrotheory.learning.phases import train_run, train_runs
from hydrotheory.reproduce.cache import cached

#: Whole pipelines, real processes and interruptions: the slow tier (make test-all).
pytestmark = pytest.mark.slow

SHORT = Params().with_overrides(["game.Tmax_over_T0=2"])
PLAN = dict(seed=4, phases=2, episodes_per_phase=12, checkpoint_every=4, trajectory_every=4, trajectory_last=2,
            progress=False)
CLI_PLAN = ["--seed", "4", "--phases", "2", "--episodes-per-phase", "12", "--checkpoint-every", "4",
            "--trajectory-every", "4", "--trajectory-last", "2", "--set", "game.Tmax_over_T0=2"]


def files(d: Path) -> dict:
    """Every file of a run but its manifest (times) and lock, by relative path."""
    return {p.relative_to(d).as_posix(): p.read_bytes() for p in sorted(d.rglob("*"))
            if p.is_file() and p.name not in ("manifest.json", "run.lock")}


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """One undamaged two-phase run (phase 1 pursuer, phase 2 evader, 12 episodes each)."""
    out = tmp_path_factory.mktemp("reference")
    train_runs(SHORT, out, runs_=1, workers=1, **PLAN)
    return out


def _copy(reference, tmp_path) -> Path:
    shutil.copytree(reference, tmp_path / "out")
    return tmp_path / "out" / "run0"


def _truncate(path: Path) -> None:
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 3])


DAMAGE = {
    "checkpoint missing": (lambda d: (d / "checkpoint.npz").unlink(), "checkpoint.npz missing"),
    "checkpoint truncated": (lambda d: _truncate(d / "checkpoint.npz"), "checkpoint.npz damaged"),
    "episode log truncated": (lambda d: _truncate(d / "episodes.parquet"), "episodes.parquet damaged"),
    "episode log missing": (lambda d: (d / "episodes.parquet").unlink(), "episodes.parquet missing"),
    "phase-1 policy missing": (lambda d: (d / "policies/phase01_pursuer.npz").unlink(),
                               "policies/phase01_pursuer.npz missing"),
    "phase-2 trajectory truncated": (lambda d: _truncate(d / "trajectories/phase02_00004.npz"),
                                     "trajectories/phase02_00004.npz size"),
    "one byte of a policy flipped": (lambda d: _flip(d / "policies/phase02_evader.npz"),
                                     "policies/phase02_evader.npz SHA-256 differs"),
    "checkpoint and last policies missing": (lambda d: [(d / n).unlink() for n in
                                                        ("checkpoint.npz", "policies/phase02_evader.npz")],
                                             "rebuilt from the end of phase 1"),
}


def _flip(path: Path) -> None:
    raw = bytearray(path.read_bytes())
    raw[len(raw) // 2] ^= 0x01
    path.write_bytes(bytes(raw))


@pytest.mark.parametrize("damage", sorted(DAMAGE))
def test_resume_rebuilds_a_damaged_run_byte_identical(reference, tmp_path, capsys, damage):
    d = _copy(reference, tmp_path)
    spoil, said = DAMAGE[damage]
    spoil(d)
    train_run(SHORT, d, resume=True, **PLAN)
    assert said in capsys.readouterr().out
    assert files(d) == files(reference / "run0")
    table = runs.read_manifest(d)["files"]
    assert {rel: file_record(d / rel) for rel in table} == table     # the manifest tells the truth again


def test_a_repair_deletes_no_finished_file(reference, tmp_path, monkeypatch):
    """A policy and a trajectory rebuilt by replay, the checkpoint from the phase end: meanwhile no file
    of the run is removed (a kill at any moment leaves every finished file in place)."""
    d = _copy(reference, tmp_path)
    (d / "checkpoint.npz").unlink()
    _truncate(d / "trajectories/phase01_00008.npz")
    (d / "policies/phase01_evader.npz").unlink()
    removed = []
    real_unlink, real_rmtree = os.unlink, shutil.rmtree

    def unlink(path, *a, **k):
        if "dir_fd" not in k:                   # rmtree's own calls, inside the folder it removes
            removed.append(Path(path))
        return real_unlink(path, *a, **k)

    monkeypatch.setattr(os, "unlink", unlink)
    monkeypatch.setattr(os, "remove", unlink)
    monkeypatch.setattr(shutil, "rmtree", lambda p, *a, **k: (removed.append(Path(p)), real_rmtree(p, *a, **k)))
    train_run(SHORT, d, resume=True, **PLAN)
    outside_scratch = [p for p in removed if ".rebuild" not in p.parts and not p.name.endswith(".tmp")]
    assert outside_scratch == []
    assert files(d) == files(reference / "run0")


def test_cli_resume_repairs_and_says_so_in_one_line_each(reference, tmp_path):
    d = _copy(reference, tmp_path)
    (d / "checkpoint.npz").unlink()
    (d / "trajectories/phase02_00011.npz").unlink()
    done = subprocess.run([sys.executable, "-m", "hydrotheory.cli", "train", "--out", str(d.parent), "--resume",
                           "--workers", "1"], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    notes = [ln for ln in done.stdout.splitlines() if str(d) in ln]
    assert len(notes) == 2 and "checkpoint.npz missing" in notes[0] + notes[1]
    assert any("trajectories/phase02_00011.npz missing" in n for n in notes)
    assert "Traceback" not in done.stderr
    assert files(d) == files(reference / "run0")


def test_a_foreign_file_in_a_run_is_left_alone(reference, tmp_path):
    d = _copy(reference, tmp_path)
    np.savez(d / "policies" / "backup.npz", x=np.zeros(2))
    (d / "trajectories" / "notes.npz").write_bytes(b"mine")
    train_run(SHORT, d, resume=True, **PLAN)
    data = runs.load_run(d)
    assert sorted(data.policies) == [(1, "evader"), (1, "pursuer"), (2, "evader"), (2, "pursuer")]
    assert (d / "trajectories" / "notes.npz").read_bytes() == b"mine" and (d / "policies" / "backup.npz").exists()


def test_a_foreign_checkpoint_is_still_refused_and_nothing_touched(reference, tmp_path):
    d = _copy(reference, tmp_path)
    shutil.copy(d / "policies" / "phase01_pursuer.npz", d / "checkpoint.npz")
    before = files(d)
    with pytest.raises(HydrotheoryError, match="not a hydrotheory checkpoint"):
        train_run(SHORT, d, resume=True, **PLAN)
    assert files(d) == before


def test_changed_plan_on_a_finished_run_names_the_field(reference, tmp_path, capsys):
    d = _copy(reference, tmp_path)
    before = files(d)
    assert main(["train", "--out", str(d.parent), "--resume", "--phases", "1"]) == 2
    err = capsys.readouterr().err
    assert "phases = 1" in err and "phases = 2" in err and len(err.strip().splitlines()) == 1
    assert main(["train", "--out", str(d.parent), "--resume", "--set", "game.D_r=0.5"]) == 2
    assert "game.D_r" in capsys.readouterr().err
    assert files(d) == before and runs.read_manifest(d)["plan"]["phases"] == 2


def test_an_equal_value_written_otherwise_resumes(reference, tmp_path, capsys):
    """substeps = 4.0 is the stored 4: not a different parameter."""
    d = _copy(reference, tmp_path)
    assert main(["train", "--out", str(d.parent), "--resume", "--workers", "1", "--set", "game.substeps=4.0",
                 "--set", "game.Tmax_over_T0=2"]) == 0
    assert files(d) == files(reference / "run0")


@pytest.mark.parametrize("resume", [True, False])
def test_a_run_killed_in_its_first_second_can_be_resumed_or_restarted(reference, tmp_path, resume):
    out = tmp_path / "out"
    (out / "run0").mkdir(parents=True)
    (out / "run0" / "run.lock").write_text("")                # all a kill right after the start leaves
    (out / "run0" / f".episodes.parquet.{2**22 + 7}.abcdefgh.tmp").write_bytes(b"half")
    argv = ["train", "--out", str(out), "--runs", "1", "--workers", "1", *CLI_PLAN] + (["--resume"] if resume else [])
    assert main(argv) == 0
    assert files(out / "run0") == files(reference / "run0")


# -- sweeps --------------------------------------------------------------------------------------
TINY_SWEEP = """
name = "tiny"
root_seed = 3
replicates = 2
tasks = ["pure_pursuit_phase"]
[base]
game = { Tmax_over_T0 = 1.0 }
[args.pure_pursuit_phase]
episodes = 3
N_p = 5
"""


def test_a_sweep_recomputes_task_records_that_are_not_records(tmp_path):
    pytest.importorskip("distributed")
    from hydrotheory.sweep.dask_sweep import run_sweep
    from hydrotheory.sweep.spec import parse_spec

    spec = parse_spec(TINY_SWEEP)
    first = run_sweep(spec, tmp_path / "out", workers=1, progress=False)
    records = sorted((tmp_path / "out" / "tasks").glob("*.json"))
    good = [r.read_bytes() for r in records]
    records[0].write_text("[1, 2]\n")                          # valid JSON, not an object
    records[1].write_text('{"format": "hydrotheory-sweep-task-v1", "key"')   # truncated
    again = run_sweep(spec, tmp_path / "out", workers=1, progress=False)
    assert again.equals(first)
    assert [json.loads(r.read_text())["result"] for r in records] == [json.loads(g)["result"] for g in good]


# -- cached steps ------------------------------------------------------------------------------------
def _step(calls):
    def compute(path, resume):
        calls.append(resume)
        (path / "table.csv").write_text("N_p,mean\n1,0.9\n400,0.4\n")
        (path / "sub").mkdir(exist_ok=True)
        (path / "sub" / "more.txt").write_text("x" * 100)
    return compute


@pytest.mark.parametrize("damage", ["truncated", "missing", "edited", "no checksums"])
def test_a_damaged_cached_step_is_recomputed_not_served(tmp_path, damage):
    calls, said = [], []
    first = cached(tmp_path, "scan", {"n": 1}, _step(calls), log=said.append)
    target = first.path / "table.csv"
    if damage == "truncated":
        target.write_text("N_p,mean\n1,0.9\n")
    elif damage == "missing":
        (first.path / "sub" / "more.txt").unlink()
    elif damage == "edited":
        target.write_text(target.read_text().replace("0.4", "0.5"))
    else:                                                    # a marker from before checksums were kept
        marker = json.loads((first.path / "work.json").read_text())
        del marker["files"]
        (first.path / "work.json").write_text(json.dumps(marker))
    again = cached(tmp_path, "scan", {"n": 1}, _step(calls), log=said.append)
    assert not again.reused and len(calls) == 2 and "recomputing" in said[-2]
    assert target.read_text() == "N_p,mean\n1,0.9\n400,0.4\n" and (first.path / "sub" / "more.txt").exists()
    assert cached(tmp_path, "scan", {"n": 1}, _step(calls), log=said.append).reused


def test_a_failed_recompute_leaves_the_old_folder_whole(tmp_path):
    first = cached(tmp_path, "scan", {"n": 1}, _step([]), log=lambda m: None)
    (first.path / "table.csv").write_text("damaged")
    before = {p.name for p in first.path.rglob("*")}

    def broken(path, resume):
        (path / "table.csv").write_text("half")
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        cached(tmp_path, "scan", {"n": 1}, broken, log=lambda m: None)
    assert {p.name for p in first.path.rglob("*")} == before and (first.path / "table.csv").read_text() == "damaged"
    assert [p.name for p in tmp_path.iterdir()] == [first.path.name]          # no temporary folder left


# -- the pipeline: a cached step and a cached run, damaged between two reproduce calls -----------------
TINY_PLAN = dict(scan_np=(1, 400), scan_episodes=6, runs=2, phases=2, episodes_per_phase=8, switch_search=2,
                 first_passage=4, exploit_episodes=3, exploit_eval=3, audit_equations=("(4)",), studies=(),
                 tournament_episodes=2, tournament_br_episodes=3, tournament_targets=())


@pytest.fixture(scope="module")
def reproduced(tmp_path_factory):
    from hydrotheory.reproduce.pipeline import Plan, reproduce

    tmp = tmp_path_factory.mktemp("pipeline")
    plan = Plan(**TINY_PLAN)
    ctx = reproduce(tmp / "out", SHORT, plan, data_dir=tmp / "data", workers=1, progress=False, log=lambda m: None)
    return tmp, plan, ctx


def _interrupted_render(tmp, plan, monkeypatch) -> None:
    """A second call stopped half-way through drawing: the old output folder must stay as it was."""
    from hydrotheory.reproduce import render
    from hydrotheory.reproduce.pipeline import reproduce

    out = tmp / "out"
    before = {p.name: p.stat().st_mtime_ns for p in out.iterdir()}

    def interrupted(ctx):
        raise KeyboardInterrupt

    monkeypatch.setattr(render, "RENDERERS", render.RENDERERS[:4] + [("boom", interrupted)])
    with pytest.raises(KeyboardInterrupt):
        reproduce(out, SHORT, plan, data_dir=tmp / "data", workers=1, progress=False, log=lambda m: None)
    monkeypatch.undo()
    assert {p.name: p.stat().st_mtime_ns for p in out.iterdir()} == before
    assert not [p for p in tmp.iterdir() if p.name.startswith(".out.render-")]


def test_interrupted_render_then_damaged_cache(reproduced, monkeypatch):
    """An interrupted render leaves the old set; then a truncated scan is recomputed and a damaged run
    repaired (byte-identical), the figures redrawn as a whole, the user's own file kept."""
    from hydrotheory.reproduce.pipeline import reproduce

    tmp, plan, first = reproduced
    out = tmp / "out"
    (out / "my_notes.txt").write_text("kept")                  # the user's own file
    (out / f".fig1_model.png.{2**22 + 9}.abcdefgh.tmp").write_bytes(b"stale")   # a killed writer's leftover
    (tmp / f".out.render-{2**22 + 9}").mkdir()                 # and a killed render's folder
    _interrupted_render(tmp, plan, monkeypatch)
    scan = first.work["scan"].path / "pure_pursuit_scan.csv"
    good_scan, readme = scan.read_bytes(), (out / "README.md").read_text()
    run0 = first.work["training"].path / "run0"
    good_run = files(run0)
    scan.write_bytes(good_scan[: len(good_scan) // 2])
    _truncate(run0 / "episodes.parquet")
    (run0 / "policies" / "phase01_pursuer.npz").unlink()
    said = []
    again = reproduce(out, SHORT, plan, data_dir=tmp / "data", workers=1, progress=False, log=said.append)
    assert not again.work["scan"].reused and not again.work["training"].reused
    assert any("[scan]" in m and "pure_pursuit_scan.csv" in m and "recomputing" in m for m in said)
    assert any("[training]" in m and "recomputing" in m for m in said)
    assert scan.read_bytes() == good_scan and files(run0) == good_run
    assert (out / "README.md").read_text().split("## Figures")[0] == readme.split("## Figures")[0]
    assert all(w.reused for k, w in again.work.items() if k not in ("scan", "training"))
    on_disk = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()}
    assert on_disk == set(again.files) | {"MANIFEST.json", "my_notes.txt"}
    assert (out / "my_notes.txt").read_text() == "kept"
    assert set(json.loads((out / "MANIFEST.json").read_text())["files"]) == set(again.files)
