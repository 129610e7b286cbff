"""Kill a command with SIGKILL at a chosen checkpoint of its run (for the resume tests), and the
processes of a command's group still alive after it (for the interruption tests)."""
import os
import signal
import subprocess
import time
from pathlib import Path

import numpy as np


def kill_after_checkpoint(cmd, ckpt, ready, deadline_s=180):
    """Start ``cmd`` in its own session and SIGKILL it once ``ready(checkpoint arrays)``; returns
    whether it was killed (False: it finished first)."""
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline, killed = time.time() + deadline_s, False
    try:
        while time.time() < deadline and proc.poll() is None:
            try:
                with np.load(ckpt) as z:
                    hit = ready(z)
            except Exception:                               # not there yet, or being replaced
                hit = False
            if hit:
                os.killpg(proc.pid, signal.SIGKILL)
                killed = True
                break
            time.sleep(0.005)
    finally:
        if proc.poll() is None and not killed:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    return killed


def group_members(pgid: int) -> list[int]:
    """Processes still in process group ``pgid`` (a command's workers, if any were left behind);
    zombies are not counted (they run and write nothing)."""
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == pgid and fields[0] != "Z":
            out.append(int(stat.parent.name))
    return out
