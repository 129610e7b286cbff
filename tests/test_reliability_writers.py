"""One writer per output folder, finished comparisons kept, and no non-finite game reported.

* While one process holds an ``--out`` (:func:`hydrotheory.core.entry.output_lock`), a second one
  given the same folder -- by another spelling of its path too -- is refused in one line naming the
  holder's pid, and writes nothing; the lock dies with its holder, ``kill -9`` included.
* The scheme comparison refuses a folder holding a finished comparison of other sizes, parameters
  or schemes, naming what differs; ``--force`` computes the new one beside it and the old files
  stay readable, byte for byte, until the new set is complete (an interrupted ``--force`` leaves
  them); the replaced folder equals a fresh run of the new comparison.
* ``play_episodes`` refuses a batch in which a game ends in a non-finite state, on the lockstep
  path and on the per-game path (``HYDROTHEORY_LOCKSTEP=0``), pairs and teams.
"""
from __future__ import annotations

import contextlib
import io
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from hydrotheory import cli
from hydrotheory.agents.policies import random_policy
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.io import process_alive, remove_stale_temps
from hydrotheory.core.params import Params
from hydrotheory.learning import comparison
from hydrotheory.reproduce import studies
from hydrotheory.sim.game import play_episodes

ROOT = Path(__file__).resolve().parents[1]
SPEC = ('name = "alpha"\nroot_seed = 1\nreplicates = 1\ntasks = ["pure_pursuit_phase"]\n'
        '[base]\ngame = { Tmax_over_T0 = 2.0 }\n[args.pure_pursuit_phase]\nepisodes = 2\nN_p = 5\n')
HOLD = ("import sys, time\nfrom hydrotheory.core.entry import output_lock\n"
        "with output_lock(sys.argv[1]):\n    print('held', flush=True)\n    time.sleep(120)\n")
TINY = ["--size", "smoke", "--budget", "12", "--checkpoints", "2", "--br-episodes", "2", "--eval-episodes", "2",
        "--seeds", "1", "--psro-iterations", "2", "--psro-eval-episodes", "2", "--crossplay-episodes", "3",
        "--schemes", "alternating", "--set", "game.Tmax_over_T0=2", "--set", "pursuer.D=0.05"]
RESULTS = ("schemes.csv", "crossplay.csv", "census.csv", "summary.json")


def _quiet(fn, *argv):
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        rc = fn(list(argv))
    return rc, err.getvalue()


def _tree(folder: Path) -> dict:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@contextlib.contextmanager
def _holder(path: str, cwd: Path):
    """Another process holding the writer's lock of ``path`` (spelled as given, from ``cwd``)."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen([sys.executable, "-c", HOLD, path], cwd=cwd, env=env, stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "held"
        yield proc
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.wait(10)


def test_a_second_writer_is_refused_naming_the_holder_and_the_lock_dies_with_it(tmp_path):
    spec, out = tmp_path / "A.toml", tmp_path / "out"
    spec.write_text(SPEC)
    with _holder("./out/../out", tmp_path) as proc:        # another spelling of the same folder
        for fn, argv in ((cli.main, ["sweep", str(spec), "--out", str(out), "--workers", "1"]),
                         (studies.main, ["arena", "--out", str(out), "--no-progress"]),
                         (comparison.main, ["--out", str(out), *TINY])):
            rc, err = _quiet(fn, *argv)
            lines = err.strip().splitlines()
            assert rc == 2 and len(lines) == 1, err
            assert f"pid {proc.pid}" in lines[0] and "another process" in lines[0] and str(out) in lines[0], err
            assert not out.exists()
        os.kill(proc.pid, signal.SIGKILL)               # no clean-up of its own: the system frees the lock
        proc.wait(10)
    rc, err = _quiet(cli.main, "sweep", str(spec), "--out", str(out), "--workers", "1")
    assert rc == 0, err
    assert (out / "results.parquet").is_file()


def test_another_folder_is_not_locked_by_the_holder(tmp_path):
    spec = tmp_path / "A.toml"
    spec.write_text(SPEC)
    with _holder(str(tmp_path / "one"), tmp_path):
        rc, err = _quiet(cli.main, "sweep", str(spec), "--out", str(tmp_path / "two"), "--workers", "1")
    assert rc == 0, err


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """A finished tiny comparison, gap seed 7, and a fresh one of gap seed 8 to compare with."""
    base = tmp_path_factory.mktemp("cmp")
    for name, seed in (("old", "7"), ("fresh", "8")):
        rc, err = _quiet(comparison.main, "--out", str(base / name), *TINY, "--gap-seed", seed)
        assert rc == 0, err
    return base


def _copy(src: Path, dst: Path) -> Path:
    subprocess.run(["cp", "-a", str(src), str(dst)], check=True)
    return dst


@pytest.mark.parametrize("change, words", [
    (["--gap-seed", "8"], ["sizes.gap_seed (7 there, 8 here)"]),
    (["--gap-seed", "7", "--set", "evader.v=0.09"], ["parameters"]),
    (["--gap-seed", "7", "--eval-episodes", "3"], ["sizes.eval_episodes (2 there, 3 here)"]),
])
def test_a_finished_comparison_of_another_kind_is_refused_naming_what_differs(finished, tmp_path, change, words):
    out = _copy(finished / "old", tmp_path / "out")
    before = _tree(out)
    rc, err = _quiet(comparison.main, "--out", str(out), *TINY, *change)
    lines = err.strip().splitlines()
    assert rc == 2 and len(lines) == 1 and "--force" in lines[0], err
    assert all(w in lines[0] for w in words), err
    assert _tree(out) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_force_keeps_the_old_results_until_the_new_are_complete(finished, tmp_path, monkeypatch):
    out = _copy(finished / "old", tmp_path / "out")
    before = _tree(out)
    seen = []
    real = comparison.atomic_write_text

    def watch(path, text, *a, **k):
        # every write of the forced run goes elsewhere, and the old set is intact meanwhile
        assert Path(path).resolve().parent != out.resolve() and _tree(out) == before
        seen.append(Path(path).name)
        if Path(path).name == "summary.json" and interrupt:
            raise KeyboardInterrupt
        return real(path, text, *a, **k)

    monkeypatch.setattr(comparison, "atomic_write_text", watch)
    interrupt = True
    rc, err = _quiet(comparison.main, "--out", str(out), *TINY, "--gap-seed", "8", "--force")
    assert rc == 130 and "summary.json" in seen, err
    assert _tree(out) == before                                   # the interrupted --force left them
    interrupt, seen[:] = False, []
    rc, err = _quiet(comparison.main, "--out", str(out), *TINY, "--gap-seed", "8", "--force")
    assert rc == 0 and "summary.json" in seen, err
    for name in RESULTS:
        assert (out / name).read_bytes() == (finished / "fresh" / name).read_bytes(), name
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no staging folder left
    monkeypatch.setattr(comparison, "atomic_write_text", real)
    rc, err = _quiet(comparison.main, "--out", str(out), *TINY, "--gap-seed", "8")   # now the same: reused
    assert rc == 0, err


# -- non-finite ends ------------------------------------------------------------------------------
def _poisoned(*overrides) -> Params:
    """Parameters with a NaN dipole that no validation would let in (the end check is the last guard)."""
    p = Params().with_overrides(["game.Tmax_over_T0=0.3", *overrides])
    object.__setattr__(p.evader, "D", float("nan"))
    return p


@pytest.mark.parametrize("lockstep_env", ["1", "0"])
@pytest.mark.parametrize("teams", [[], ["game.n_pursuers=2"]])
def test_play_episodes_refuses_a_non_finite_end(monkeypatch, lockstep_env, teams):
    monkeypatch.setenv("HYDROTHEORY_LOCKSTEP", lockstep_env)
    pol = random_policy()
    with pytest.raises(HydrotheoryError) as exc:
        play_episodes(_poisoned(*teams), pol, pol, 3, seed=1, first=4)
    msg = str(exc.value)
    assert "\n" not in msg and msg.startswith("game 4 (seed 1) produced a non-finite state of ")
    assert ("p0" if teams else "pursuer") in msg and "decision" in msg
    # the same games with a finite dipole end finite and are reported
    T, cap = play_episodes(Params().with_overrides(["game.Tmax_over_T0=0.3", *teams]), pol, pol, 3, seed=1, first=4)
    assert len(T) == 3 and np.all(T >= 0)


def test_an_interrupt_in_process_leaves_the_callers_sigint_handling():
    """Ctrl-C of a command called in-process (a test, a notebook) is one line and 130, and leaves
    SIGINT as it was: ignored, it would be inherited by every process the caller starts later."""
    from hydrotheory.core.entry import guarded

    def work():
        raise KeyboardInterrupt

    before = signal.getsignal(signal.SIGINT)
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        assert guarded("prog", work, False) == 130
    assert err.getvalue() == "prog: interrupted\n"
    assert signal.getsignal(signal.SIGINT) is before


def test_the_temporaries_of_a_zombie_writer_are_stale(tmp_path):
    """A killed worker nobody reaps (a container's init that does not) stays a zombie: kill(pid, 0)
    still answers, but it writes nothing, so a resume must remove what it left half written."""
    pid = os.fork()
    if pid == 0:
        os._exit(0)
    try:
        deadline = time.time() + 10
        while time.time() < deadline:                       # until the child has exited (a zombie, unreaped)
            with open(f"/proc/{pid}/stat") as fh:
                if fh.read().rsplit(")", 1)[1].split()[0] == "Z":
                    break
            time.sleep(0.01)
        live = tmp_path / f".checkpoint.npz.{os.getpid()}.abcdefgh.tmp"
        dead = tmp_path / f".checkpoint.npz.{pid}.r1qgi6fw.tmp"
        live.write_bytes(b"x")
        dead.write_bytes(b"x")
        assert not process_alive(pid) and process_alive(os.getpid())
        assert remove_stale_temps(tmp_path) == 1
        assert live.exists() and not dead.exists()
    finally:
        os.waitpid(pid, 0)
    assert not process_alive(pid)
