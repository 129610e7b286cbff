"""One behaviour at every entry point: ``python -m hydrotheory.reproduce.schemes`` meets bad
options, an unusable --out, a second run and Ctrl-C as the ``hydrotheory`` command does
(:mod:`hydrotheory.core.entry`): one line, no traceback; ``train --scheme psro`` answers Ctrl-C
with exit 130 and one line."""
from __future__ import annotations

import contextlib
import io
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from hydrotheory.reproduce import schemes

PROG = "python -m hydrotheory.reproduce.schemes"
TINY = ["--budget", "12", "--checkpoints", "1", "--br-episodes", "2", "--eval-episodes", "2", "--seeds", "1",
        "--psro-iterations", "1", "--psro-eval-episodes", "2", "--crossplay-episodes", "2",
        "--schemes", "alternating,psro", "--set", "game.Tmax_over_T0=2", "--set", "pursuer.D=0.05",
        "--set", "evader.D=-0.02"]
ROOT = Path(__file__).resolve().parents[1]


def _main(argv):
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            rc = schemes.main(argv)
        except SystemExit as exc:          # argparse's exit, as the program would end
            rc = exc.code
    return rc, err.getvalue()


@pytest.mark.parametrize("argv, word", [
    (["--bogus", "--out", "{t}/o"], "unrecognized arguments: --bogus"),
    (["--out", "{t}/o", "--size", "huge"], "invalid choice"),
    (["--out", "{t}/o", "--budget", "many"], "invalid int value"),
    (["--out", "{t}/o", "--workers", "0", *TINY], "--workers"),
    (["--out", "{t}/file", *TINY], "not a folder"),
    (["--out", "{t}/o", *TINY, "--schemes", "simulated-annealing"], "simulated-annealing"),
])
def test_a_bad_option_or_output_is_one_line(tmp_path, argv, word):
    (tmp_path / "file").write_text("mine\n")
    rc, err = _main([a.replace("{t}", str(tmp_path)) for a in argv])
    lines = err.strip().splitlines()
    assert rc in (1, 2) and len(lines) == 1 and lines[0].startswith(f"{PROG}: error:") and word in lines[0], err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


def test_a_second_run_into_the_same_out_reuses_it(tmp_path):
    out = tmp_path / "o"
    assert _main(["--out", str(out), *TINY])[0] == 0
    before = {p.name: p.read_bytes() for p in (out / "units").iterdir()}
    rc, err = _main(["--out", str(out), *TINY])
    assert rc == 0 and "Traceback" not in err, err
    assert {p.name: p.read_bytes() for p in (out / "units").iterdir()} == before


def _interrupt(cmd, delay: float) -> tuple[int, str]:
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT,
                         start_new_session=True)
    time.sleep(delay)
    os.killpg(p.pid, signal.SIGINT)           # as a terminal's Ctrl-C: the whole process group
    _, err = p.communicate(timeout=120)
    return p.returncode, err


@pytest.mark.slow
@pytest.mark.parametrize("delay", [0.3, 2.0, 8.0])     # during the imports, the start, the work
def test_ctrl_c_of_the_schemes_module_is_one_line(tmp_path, delay):
    rc, err = _interrupt([sys.executable, "-m", "hydrotheory.reproduce.schemes", "--out", str(tmp_path / "o"),
                          "--size", "small", "--workers", "2"], delay)
    assert rc == 130 and err.strip().splitlines() == [f"{PROG}: interrupted"], err


@pytest.mark.slow
@pytest.mark.parametrize("delay", [0.3, 3.0, 12.0])
def test_ctrl_c_of_psro_training_is_exit_130_and_one_line(tmp_path, delay):
    rc, err = _interrupt([sys.executable, "-m", "hydrotheory.cli", "train", "--scheme", "psro", "--out",
                          str(tmp_path / "r"), "--runs", "1", "--psro-iterations", "3", "--psro-episodes", "5000",
                          "--psro-eval-episodes", "500"], delay)
    assert rc == 130 and err.strip().splitlines() == ["hydrotheory train: interrupted"], err
