"""Ctrl-C of the module entry points while their workers compute: exit 130, one line, nothing left.

``python -m hydrotheory.reproduce.studies`` (a Dask cluster of worker processes) and
``python -m hydrotheory.reproduce.schemes`` (a process pool) are started in a session of their own,
and once their worker processes are up and computing, the whole process group gets SIGINT, as from
a terminal's Ctrl-C.  The rule: exit status 130, stderr exactly ``PROG: interrupted`` (so no
traceback and no resource tracker's leaked-semaphore warning, which would print after it), and no
process of the group still alive afterwards.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
CASES = {
    "python -m hydrotheory.reproduce.studies": ["-m", "hydrotheory.reproduce.studies", "noise", "--workers", "2",
                                                "--no-progress", "--out"],
    "python -m hydrotheory.reproduce.schemes": ["-m", "hydrotheory.reproduce.schemes", "--size", "small", "--workers", "2",
                                              "--set", "game.Tmax_over_T0=2", "--out"],
}


def _group(pgid: int) -> list[psutil.Process]:
    """The live processes of process group ``pgid`` (zombies are dead)."""
    found = []
    for p in psutil.process_iter(["pid"]):
        try:
            if os.getpgid(p.pid) == pgid and p.status() != psutil.STATUS_ZOMBIE:
                found.append(p)
        except (ProcessLookupError, psutil.NoSuchProcess, PermissionError):
            pass
    return found


def _wait_for_workers(proc: subprocess.Popen, n: int, deadline_s: float) -> list[psutil.Process]:
    """The descendants of ``proc`` once at least ``n`` of them run (or what there is at the deadline)."""
    parent, t0 = psutil.Process(proc.pid), time.monotonic()
    kids = []
    while time.monotonic() - t0 < deadline_s and proc.poll() is None:
        kids = [k for k in parent.children(recursive=True) if k.is_running()]
        if len(kids) >= n:
            return kids
        time.sleep(0.2)
    return kids


@pytest.mark.parametrize("prog", sorted(CASES))
def test_ctrl_c_during_work_leaves_one_line_and_no_process(tmp_path, prog):
    cmd = [sys.executable, *CASES[prog], str(tmp_path / "out")]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            start_new_session=True, env={**os.environ, "PYTHONPATH": str(ROOT)})
    try:
        kids = _wait_for_workers(proc, 2, deadline_s=120)
        assert proc.poll() is None, f"{prog} ended before the interrupt: {proc.stderr.read()}"
        assert len(kids) >= 2, f"{prog} started no worker processes in time"
        time.sleep(3.0)                              # the workers compute
        assert proc.poll() is None, f"{prog} ended before the interrupt"
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=120)       # the pipe closes when every holder is gone
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(10)
    assert proc.returncode == 130, err
    assert err.strip().splitlines() == [f"{prog}: interrupted"], err
    t0 = time.monotonic()
    while _group(proc.pid) and time.monotonic() - t0 < 10:
        time.sleep(0.2)
    left = _group(proc.pid)
    assert not left, f"{prog} left {[(p.pid, p.name()) for p in left]}"
    assert not [k for k in kids if k.is_running() and k.status() != psutil.STATUS_ZOMBIE]
