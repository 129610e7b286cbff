"""The file system: a full disk ends a command with one line and leaves a resumable run; files get
the permissions the umask asks for (0644 under umask 022), as collaborators expect.

A full disk is a real one: a small tmpfs, mounted where the test may mount (root); elsewhere those
tests are skipped.
"""
from __future__ import annotations

import contextlib
import os
import shutil
import stat
import subprocess
import sys
from pathlib import Path

import pytest

#: Whole pipelines, real processes and interruptions: the slow tier (make test-all).
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
CLI = [sys.executable, "-m", "hydrotheory.cli"]
TRAIN = ["--runs", "1", "--workers", "1", "--seed", "2", "--phases", "2", "--episodes-per-phase", "20",
         "--checkpoint-every", "5", "--trajectory-every", "5", "--trajectory-last", "2",
         "--set", "game.Tmax_over_T0=3"]


def cli(argv, umask=None, **kw):
    return subprocess.run([*CLI, *argv], capture_output=True, text=True, timeout=600, cwd=ROOT,
                          preexec_fn=(lambda: os.umask(umask)) if umask is not None else None, **kw)


@contextlib.contextmanager
def small_disk(path: Path, size: str):
    """A tmpfs of ``size`` at ``path`` (skips the test where mounting is not allowed)."""
    path.mkdir()
    if os.geteuid() != 0:
        pytest.skip("mounting a small file system needs root")
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(path)], capture_output=True)
    if done.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {done.stderr.decode().strip()}")
    try:
        yield lambda new: subprocess.run(["mount", "-o", f"remount,size={new}", str(path)], check=True)
    finally:
        subprocess.run(["umount", "-l", str(path)], capture_output=True)


def lines(stderr: str) -> list:
    return [ln for ln in stderr.replace("\r", "\n").splitlines()
            if ln.strip() and "%|" not in ln and "ep/s" not in ln]


def files(d: Path) -> dict:
    return {p.relative_to(d).as_posix(): p.read_bytes() for p in sorted(d.rglob("*"))
            if p.is_file() and p.name not in ("manifest.json", "run.lock")}


def test_a_full_disk_during_training_is_one_line_and_the_run_resumes_identical(tmp_path):
    ref = tmp_path / "ref"
    assert cli(["train", "--out", str(ref), *TRAIN]).returncode == 0
    with small_disk(tmp_path / "disk", "120k") as grow:
        out = tmp_path / "disk" / "out"
        full = cli(["train", "--out", str(out), *TRAIN])
        assert full.returncode == 1, full.stderr
        [line] = lines(full.stderr)
        assert "No space left on device" in line and "--resume" in line and "Traceback" not in full.stderr
        assert not list(out.rglob("*.tmp"))                  # no half file left behind
        grow("8m")
        done = cli(["train", "--out", str(out), "--resume"])
        assert done.returncode == 0, done.stderr
        assert files(out / "run0") == files(ref / "run0")


def test_a_full_disk_under_simulate_writes_no_half_file(tmp_path):
    with small_disk(tmp_path / "disk", "16k"):
        out = tmp_path / "disk" / "games.csv"
        done = cli(["simulate", "--pursuer", "straight", "--evader", "straight", "--episodes", "3000",
                    "--workers", "1", "--set", "game.Tmax_over_T0=0.5", "--out", str(out)])
        assert done.returncode == 1
        [line] = lines(done.stderr)
        assert str(out) in line and "No space left on device" in line
        assert list((tmp_path / "disk").iterdir()) == []


@pytest.mark.parametrize("umask, mode", [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_files_follow_the_umask(tmp_path, umask, mode):
    csv = tmp_path / "games.csv"
    assert cli(["simulate", "--pursuer", "random", "--evader", "random", "--episodes", "2", "--workers", "1",
                "--set", "game.Tmax_over_T0=0.5", "--out", str(csv)], umask=umask).returncode == 0
    assert stat.S_IMODE(csv.stat().st_mode) == mode


def test_a_training_run_is_readable_by_collaborators(tmp_path):
    out = tmp_path / "out"
    done = cli(["train", "--out", str(out), *TRAIN[:-2], "--phases", "1", "--episodes-per-phase", "3",
                "--set", "game.Tmax_over_T0=0.5"], umask=0o022)
    assert done.returncode == 0, done.stderr
    modes = {p.relative_to(out).as_posix(): stat.S_IMODE(p.stat().st_mode) for p in out.rglob("*") if p.is_file()}
    assert modes and set(modes.values()) == {0o644}, modes
    shutil.rmtree(out)
