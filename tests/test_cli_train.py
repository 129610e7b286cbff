"""``hydrotheory train``: refusals write nothing, kill -9 + --resume is byte-identical, policies feed simulate."""
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest

from hydrotheory.cli import main
from kill9 import group_members

QUICK = ["--set", "game.Tmax_over_T0=4"]                    # 400 decisions per game
SMALL = ["--phases", "2", "--episodes-per-phase", "150", "--checkpoint-every", "15", "--trajectory-every", "50",
         "--trajectory-last", "3", *QUICK]


def _files(out):
    return {str(p.relative_to(out)): p.read_bytes() for p in sorted(out.rglob("*"))
            if p.is_file() and p.name not in ("manifest.json", "run.lock")}


def _wait_for_group(pgid: int, timeout: float = 30.0) -> None:
    """Until no process of group ``pgid`` is left: the parent's exit does not mean its killed workers
    are gone (one still inside a write finishes it, leaving its temporary behind a later check)."""
    deadline = time.time() + timeout
    while time.time() < deadline:
        if not group_members(pgid):
            return
        time.sleep(0.02)
    raise AssertionError(f"processes of group {pgid} still alive {timeout} s after SIGKILL")


def _done(ckpt):
    try:
        with np.load(ckpt) as z:
            return int(z["done"])
    except Exception:                                       # not there yet, or being replaced
        return -1


@pytest.mark.parametrize("args", [
    ["--runs", "0"], ["--runs", "-2"], ["--phases", "0"], ["--episodes-per-phase", "0"], ["--seed", "-1"],
    ["--checkpoint-every", "0"], ["--workers", "0"], ["--set", "learner.gamma=1.0"], ["--set", "learner.nope=1"],
])
def test_bad_input_is_refused_before_anything_is_written(tmp_path, capsys, args):
    out = tmp_path / "out"
    assert main(["train", "--out", str(out), *args]) == 2
    assert "error" in capsys.readouterr().err
    assert not out.exists()


def test_existing_folder_without_resume_and_missing_folders_are_refused(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    assert main(["train", "--out", str(out), "--runs", "1", *SMALL]) == 2
    assert "--resume" in capsys.readouterr().err
    assert [p.name for p in out.iterdir()] == ["notes.txt"]
    assert main(["train", "--out", str(tmp_path / "none"), "--resume"]) == 2
    assert "nothing to resume" in capsys.readouterr().err
    # missing parents are created, but not under a file
    assert main(["train", "--out", str(out / "notes.txt" / "b"), "--runs", "1", *SMALL]) == 2
    assert "cannot be created" in capsys.readouterr().err
    assert [p.name for p in out.iterdir()] == ["notes.txt"] and (out / "notes.txt").read_text() == "mine"


@pytest.mark.slow
def test_kill_9_mid_phase_then_resume_gives_identical_files(tmp_path):
    ref, hit = tmp_path / "ref", tmp_path / "hit"
    common = ["--runs", "2", "--seed", "3", *SMALL]
    assert main(["train", "--out", str(ref), "--workers", "1", *common]) == 0

    cmd = [sys.executable, "-m", "hydrotheory.cli", "train", "--out", str(hit), "--workers", "2", *common]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    ckpt, deadline, killed_at = hit / "run0" / "checkpoint.npz", time.time() + 120, None
    try:
        while time.time() < deadline and proc.poll() is None:
            done = _done(ckpt)
            if done > 150 and done % 150 != 0:              # inside phase 2, between checkpoints
                time.sleep(0.05)
                os.killpg(proc.pid, signal.SIGKILL)
                killed_at = done
                break
            time.sleep(0.01)
    finally:
        if proc.poll() is None and killed_at is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        _wait_for_group(proc.pid)
    assert killed_at is not None, "the run finished or never checkpointed before it could be killed"
    assert _done(ckpt) < 300                                # it really was interrupted
    assert main(["train", "--out", str(hit), "--resume", "--workers", "2"]) == 0   # plan and params from disk
    a, b = _files(ref), _files(hit)
    assert sorted(a) == sorted(b)
    for name in a:
        assert a[name] == b[name], name


def test_trained_policies_load_into_simulate(tmp_path, capsys):
    from hydrotheory.sim.game import play_episodes
    from hydrotheory.core.params import Params
    from hydrotheory.agents.policies import load_policy

    out = tmp_path / "out"
    assert main(["train", "--out", str(out), "--runs", "1", "--seed", "1", "--workers", "1", *SMALL]) == 0
    table = capsys.readouterr().out
    assert "mean T/Tmax over the last 150 episodes" in table and "evader" in table
    ep = pd.read_parquet(out / "run0" / "episodes.parquet")
    last = ep[ep.phase == 2].T_over_Tmax.mean()
    assert f"{last:.3f}" in table
    pol_p, pol_e = out / "run0/policies/phase01_pursuer.npz", out / "run0/policies/phase02_evader.npz"
    csv = tmp_path / "games.csv"
    assert main(["simulate", "--pursuer", str(pol_p), "--evader", str(pol_e), "--episodes", "20", "--seed", "8",
                 "--workers", "1", "--out", str(csv), *QUICK]) == 0
    params = Params().with_overrides(["game.Tmax_over_T0=4"])
    T, _ = play_episodes(params, load_policy(pol_p), load_policy(pol_e), 20, seed=8)
    assert np.array_equal(pd.read_csv(csv)["T"].to_numpy(), T)
    assert np.any(load_policy(pol_e).xi != 0) and np.any(load_policy(pol_p).xi != 0)


def _alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().split(")")[-1].split()[0] != "Z"
    except FileNotFoundError:
        return False


@pytest.mark.slow
def test_workers_stop_when_the_parent_is_killed(tmp_path):
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "hydrotheory.cli", "train", "--out", str(out), "--runs", "2", "--workers", "2",
           "--phases", "2", "--episodes-per-phase", "3000", *QUICK]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.time() + 120
        while time.time() < deadline and _done(out / "run1" / "checkpoint.npz") < 0:
            time.sleep(0.05)
        with open(f"/proc/{proc.pid}/task/{proc.pid}/children") as fh:
            children = [int(c) for c in fh.read().split()]
        assert len(children) >= 2
        proc.kill()                                         # SIGKILL to the parent only
        proc.wait()
        deadline = time.time() + 30
        while time.time() < deadline and any(_alive(c) for c in children):
            time.sleep(0.1)
        assert not any(_alive(c) for c in children)
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)             # whatever is left of the group
        except ProcessLookupError:
            pass


def test_resume_refuses_a_different_plan_and_keeps_the_files(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["train", "--out", str(out), "--runs", "1", "--seed", "2", "--workers", "1", "--phases", "1",
                 "--episodes-per-phase", "20", "--checkpoint-every", "10", *QUICK]) == 0
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    for extra in (["--seed", "3"], ["--episodes-per-phase", "30"], ["--trajectory-every", "7"],
                  ["--set", "game.Tmax_over_T0=5"]):
        assert main(["train", "--out", str(out), "--resume", "--workers", "1", *extra]) == 2
        assert "cannot resume" in capsys.readouterr().err
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before
