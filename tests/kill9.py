"""Kill a command with SIGKILL at a chosen checkpoint of its run (for the resume tests)."""
import os
import signal
import subprocess
import time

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
