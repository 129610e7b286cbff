"""Ctrl-C: a real SIGINT to the whole process group (what the terminal sends) during training, a
sweep and a render stops every worker within seconds, with one line, exit status 130 and no
traceback from any process; what was finished stays (runs resume, the old figures stay)."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from kill9 import group_members

#: Whole pipelines, real processes and interruptions: the slow tier (make test-all).
pytestmark = pytest.mark.slow


ROOT = Path(__file__).resolve().parents[1]
CLI = [sys.executable, "-m", "hydrotheory.cli"]
#: Exit within this many seconds of the Ctrl-C (two busy cores shared with other work).
PROMPT_S = 5.0


def start(argv) -> subprocess.Popen:
    """The command in its own process group, its stderr gathered as it comes (``proc.err``)."""
    proc = subprocess.Popen([*CLI, *argv], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            start_new_session=True, cwd=ROOT)
    proc.err = []
    proc.reader = threading.Thread(target=lambda: proc.err.extend(iter(lambda: proc.stderr.read(1), "")),
                                   daemon=True)
    proc.reader.start()
    return proc


def stderr_so_far(proc) -> str:
    return "".join(proc.err)


def wait_for(condition, proc, timeout=240.0) -> None:
    deadline = time.time() + timeout
    while not condition():
        if proc.poll() is not None:
            proc.reader.join(5)
            raise AssertionError(f"finished before the interrupt: {stderr_so_far(proc)}")
        if time.time() > deadline:
            os.killpg(proc.pid, signal.SIGKILL)
            raise AssertionError("never reached the moment to interrupt")
        time.sleep(0.02)


def interrupt(proc) -> tuple[int, list, str, float]:
    """SIGINT to the group; (status, message lines, stderr, seconds to exit); no process may be left."""
    t0 = time.time()
    os.killpg(proc.pid, signal.SIGINT)
    try:
        proc.wait(timeout=60)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        raise AssertionError("still running a minute after Ctrl-C")
    seconds = time.time() - t0
    proc.reader.join(10)
    err = stderr_so_far(proc)
    deadline = time.time() + PROMPT_S
    while group_members(proc.pid) and time.time() < deadline:
        time.sleep(0.05)
    left = group_members(proc.pid)
    if left:
        os.killpg(proc.pid, signal.SIGKILL)
    assert not left, f"workers left running: {left}"
    return proc.returncode, messages(err), err, seconds


def messages(stderr: str) -> list:
    """Lines of stderr that are not progress-bar redraws."""
    out = []
    for line in stderr.replace("\r", "\n").splitlines():
        line = line.replace("\x1b[A", "").strip()
        if line and not ("%|" in line or "/s]" in line or "it/s" in line):
            out.append(line)
    return out


def assert_clean(rc, lines, err, seconds, command) -> None:
    assert rc == 130, err
    assert lines == [f"hydrotheory {command}: interrupted"], err
    assert "Traceback" not in err and "Error" not in err, err
    assert seconds < PROMPT_S, f"took {seconds:.1f} s to stop"


def _checkpointed(path: Path) -> bool:
    import numpy as np

    try:
        with np.load(path) as z:
            return int(z["done"]) > 0
    except Exception:                                       # not written yet, or being replaced
        return False


def test_ctrl_c_during_parallel_training(tmp_path):
    out = tmp_path / "out"
    plan = ["--runs", "2", "--workers", "2", "--phases", "2", "--episodes-per-phase", "30", "--checkpoint-every",
            "5", "--set", "game.Tmax_over_T0=3"]
    proc = start(["train", "--out", str(out), *plan])
    wait_for(lambda: _checkpointed(out / "run0" / "checkpoint.npz"), proc)
    rc, lines, err, seconds = interrupt(proc)
    assert_clean(rc, lines, err, seconds, "train")
    print(f"train stopped {seconds:.2f} s after Ctrl-C")
    done = subprocess.run([*CLI, "train", "--out", str(out), "--resume", "--workers", "2"], capture_output=True,
                          text=True, timeout=600, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    manifest = json.loads((out / "run1" / "manifest.json").read_text())
    assert manifest["finished"] is not None and manifest["plan"]["phases"] == 2


SLOW_SPEC = """
name = "slow"
root_seed = 1
replicates = 4
tasks = ["pure_pursuit_phase"]
[grid]
"game.D_r" = [0.0, 0.1]
[args.pure_pursuit_phase]
episodes = 5000
N_p = 40
"""


def test_ctrl_c_during_a_sweep(tmp_path):
    spec = tmp_path / "slow.toml"
    spec.write_text(SLOW_SPEC)
    out = tmp_path / "out"
    proc = start(["sweep", str(spec), "--out", str(out), "--workers", "2"])
    wait_for(lambda: (out / "spec.toml").exists(), proc)     # written once the cluster is up
    time.sleep(1.0)                                           # the workers are inside their tasks
    rc, lines, err, seconds = interrupt(proc)
    assert_clean(rc, lines, err, seconds, "sweep")
    print(f"sweep stopped {seconds:.2f} s after Ctrl-C")


def test_ctrl_c_while_the_cluster_starts(tmp_path):
    """Early, before any task: still one line (the workers being started ignore it)."""
    spec = tmp_path / "slow.toml"
    spec.write_text(SLOW_SPEC)
    proc = start(["sweep", str(spec), "--out", str(tmp_path / "out"), "--workers", "2"])
    time.sleep(3.0)
    rc, lines, err, seconds = interrupt(proc)
    assert_clean(rc, lines, err, seconds, "sweep")


REPRODUCE = ["--quick", "--episodes-per-phase", "3", "--scan-episodes", "3", "--no-studies", "--no-progress",
             "--workers", "1", "--set", "game.Tmax_over_T0=2"]


def _plan_and_params():
    """The plan and parameters of the command line below, as the library builds them."""
    from hydrotheory.core.params import Params
    from hydrotheory.reproduce.pipeline import QUICK, plan_with

    return (plan_with(QUICK, episodes_per_phase=3, scan_episodes=3, studies=()),
            Params().with_overrides(["game.Tmax_over_T0=2"]))


def _old_output(out: Path) -> dict:
    """A previous set of figures of the same plan, as an older call left it (its MANIFEST lists its
    files; a set of another plan would be refused without --force)."""
    from dataclasses import asdict

    plan, params = _plan_and_params()
    out.mkdir()
    (out / "fig1_model.png").write_bytes(b"old figure")
    (out / "README.md").write_text("old readme\n")
    (out / "MANIFEST.json").write_text(json.dumps({"param_hash": params.digest(), "params": params.to_dict(),
                                                   "plan": asdict(plan),
                                                   "files": {"fig1_model.png": {}, "README.md": {}}}))
    return {p.name: (p.stat().st_mtime_ns, p.read_bytes()) for p in out.iterdir()}


def _cached_data(data: Path) -> None:
    """Every data step of the plan the command line below asks for, computed here, so that the
    command reuses it and goes straight to drawing (the audit shortened: its files suffice)."""
    from hydrotheory.reproduce.cache import cached
    from hydrotheory.reproduce.pipeline import Context
    from hydrotheory.reproduce.steps import STEPS, audit_spec

    plan, params = _plan_and_params()

    def small_audit(path, resume):
        (path / "equation_audit.md").write_text("| (4) | holds |\n")
        (path / "audit.json").write_text(json.dumps([{"equation": "(4)", "status": "holds"}]))

    cached(data, "audit", audit_spec(plan), small_audit, log=lambda m: None)
    ctx = Context(params, plan, data, data / "unused", "test",
                  progress=False, log=lambda m: None)
    for _, step in STEPS:
        step(ctx)


def test_ctrl_c_during_a_render_leaves_the_old_set(tmp_path):
    data, out = tmp_path / "data", tmp_path / "o"
    _cached_data(data)
    old = _old_output(out)
    proc = start(["reproduce", *REPRODUCE, "--out", str(out), "--data", str(data)])
    rendering = lambda: any(p.name.startswith(".o.render-") and any(p.iterdir())   # noqa: E731
                            for p in tmp_path.iterdir() if p.is_dir())
    wait_for(rendering, proc)
    rc, lines, err, seconds = interrupt(proc)
    assert_clean(rc, lines, err, seconds, "reproduce")
    print(f"reproduce (rendering) stopped {seconds:.2f} s after Ctrl-C")
    assert {p.name: (p.stat().st_mtime_ns, p.read_bytes()) for p in out.iterdir()} == old
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".o.")]


def test_ctrl_c_during_games_over_a_worker_pool(tmp_path):
    proc = start(["simulate", "--pursuer", "random", "--evader", "random", "--episodes", "2000000", "--workers",
                  "2", "--out", str(tmp_path / "o.csv")])
    wait_for(lambda: "ep/s" in stderr_so_far(proc), proc)    # the games are under way
    time.sleep(0.5)
    rc, lines, err, seconds = interrupt(proc)
    assert_clean(rc, lines, err, seconds, "simulate")
    assert not (tmp_path / "o.csv").exists()


def test_ctrl_c_while_the_runs_train_beside_the_other_steps(tmp_path):
    """With two workers the training runs go on in a thread beside the audit and the scan: Ctrl-C
    stops both in one line, no worker is left, and a rerun resumes the runs and finishes."""
    data, out = tmp_path / "data", tmp_path / "o"
    argv = ["reproduce", "--quick", "--episodes-per-phase", "40", "--scan-episodes", "3", "--no-studies",
            "--no-progress", "--workers", "2", "--set", "game.Tmax_over_T0=4", "--out", str(out), "--data", str(data)]
    proc = start(argv)
    wait_for(lambda: any(_checkpointed(p) for p in data.glob("training-*/run*/checkpoint.npz")), proc)
    rc, lines, err, seconds = interrupt(proc)
    assert_clean(rc, lines, err, seconds, "reproduce")
    print(f"reproduce (training beside the audit) stopped {seconds:.2f} s after Ctrl-C")
    assert not out.exists()
    done = subprocess.run([*CLI, *argv], capture_output=True, text=True, timeout=900, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    assert "[training] resuming" in done.stdout + done.stderr
    assert (out / "MANIFEST.json").exists()
