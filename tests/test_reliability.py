"""Every command meets every kind of bad input or fault with one line on stderr, a non-zero exit
status, no traceback and nothing written.

The cases are the failure classes a demanding user found (bad values, unreadable or foreign
files, output locations that cannot be written, numbers that pass validation but overflow the
physics).  Under pytest every case runs through ``hydrotheory.cli.main`` in this process (a
fraction of a second each: the checks come before any computation, so nothing but the error
path runs), and the first case of each command also as a real ``python -m hydrotheory.cli``
process.  Running this file as a script runs every case as a real process and prints the table
of classes x commands with the count of tracebacks::

    .venv/bin/python tests/test_reliability.py
"""
from __future__ import annotations

import contextlib
import io
import os
import shutil
import subprocess
import sys
import tempfile
import traceback
from collections import defaultdict
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
CLI = [sys.executable, "-m", "hydrotheory.cli"]
QUICK = ("--set", "game.Tmax_over_T0=2")
HUGE = "1000000000000000"
BIG_INT = "99999999999999999999999"


@dataclass(frozen=True)
class Case:
    """One command line that must fail cleanly.  ``{s}`` is the shared inputs folder, ``{c}`` the
    case's own folder (what it may not change); ``setup`` names a preparation of ``{c}``."""

    command: str
    kind: str
    argv: tuple
    needle: str = ""          # a word the error line must hold
    setup: str = ""
    needs: str = ""           # "readonly": a folder this user cannot write; "proc": Linux /proc (a file
                              # whose reading fails with an I/O error)

    @property
    def name(self) -> str:
        return f"{self.command}:{self.kind}:{' '.join(self.argv)[:60]}"


SIM = ("--pursuer", "random", "--evader", "random", "--episodes", "3", "--workers", "1", *QUICK)
BASE = ("--np", "1,5", "--episodes", "2", "--workers", "1", *QUICK)
TRAIN = ("--runs", "1", "--phases", "1", "--episodes-per-phase", "2", "--workers", "1", *QUICK)
REPRO = ("--quick", "--no-studies", "--no-progress", "--workers", "1", *QUICK)
EXPL = ("--episodes", "2", "--eval-episodes", "2", "--last", "2")
P1 = "{s}/run/run0/policies/phase01_pursuer.npz"
E2 = "{s}/run/run0/policies/phase02_evader.npz"

CASES = [
    # -- simulate ------------------------------------------------------------------------------
    Case("simulate", "config", ("--config", "{s}/folder", *SIM, "--out", "{c}/o.csv"), "is a folder"),
    Case("simulate", "config", ("--config", "{s}/binary.toml", *SIM, "--out", "{c}/o.csv"), "UTF-8"),
    Case("simulate", "config", ("--config", "/proc/self/mem", *SIM, "--out", "{c}/o.csv"), "cannot be read",
         needs="proc"),
    Case("simulate", "number", (*SIM, "--seed", "-1", "--out", "{c}/o.csv"), "--seed"),
    Case("simulate", "number", (*SIM, "--workers", "-3", "--out", "{c}/o.csv"), "--workers"),
    Case("simulate", "number", ("--pursuer", "random", "--evader", "random", "--episodes", HUGE, *QUICK,
                                "--out", "{c}/o.csv"), "--episodes"),
    Case("simulate", "number", ("--pursuer", f"pure-pursuit:{BIG_INT}", "--evader", "random", "--episodes", "2",
                                "--out", "{c}/o.csv"), "N_p"),
    Case("simulate", "overflow", (*SIM, "--set", "pursuer.v=1e300", "--out", "{c}/o.csv"), "pursuer.v"),
    Case("simulate", "overflow", (*SIM, "--set", "game.R0=1e300", "--out", "{c}/o.csv"), "game.R0"),
    Case("simulate", "overflow", ("--pursuer", "random", "--evader", "random", "--init", "1e300,0,0,-1e300,0,0",
                                  *QUICK, "--trajectory", "{c}/t.csv"), "positions"),
    Case("simulate", "policy file", ("--pursuer", "{s}/array.npz", "--evader", "random", "--episodes", "2",
                                     "--out", "{c}/o.csv"), "array.npz"),
    Case("simulate", "policy file", ("--pursuer", "{s}/huge_xi.npz", "--evader", "random", "--episodes", "2",
                                     "--out", "{c}/o.csv"), "huge_xi.npz"),
    Case("simulate", "policy file", ("--pursuer", "{s}/folder.npz", "--evader", "random", "--episodes", "2",
                                     "--out", "{c}/o.csv"), "folder"),
    Case("simulate", "role", ("--pursuer", E2, "--evader", "random", "--episodes", "2", *QUICK,
                              "--out", "{c}/o.csv"), "--allow-role-swap"),
    Case("simulate", "output", (*SIM, "--out", "{s}/binary.toml/no/o.csv"), "not a writable folder"),
    Case("simulate", "output", (*SIM, "--out", "{c}/dir"), "is a folder", setup="dir"),
    Case("simulate", "output", (*SIM, "--out", "{s}/readonly/o.csv"), "not writable", needs="readonly"),
    Case("simulate", "output", ("--pursuer", "random", "--evader", "random", "--init", "0,0,0,1,0,0", *QUICK,
                                "--trajectory", "{c}/dir"), "is a folder", setup="dir"),
    # -- baseline ------------------------------------------------------------------------------
    Case("baseline", "config", ("--config", "{s}/folder", *BASE, "--out", "{c}/scan"), "is a folder"),
    Case("baseline", "number", (*BASE, "--seed", "-1", "--out", "{c}/scan"), "--seed"),
    Case("baseline", "number", ("--np", BIG_INT, "--episodes", "2", "--out", "{c}/scan"), "N_p"),
    Case("baseline", "number", ("--np", "5", "--episodes", HUGE, "--out", "{c}/scan"), "--episodes"),
    Case("baseline", "number", (*BASE, "--workers", "-3", "--out", "{c}/scan"), "--workers"),
    Case("baseline", "overflow", (*BASE, "--set", "evader.v=1e300", "--out", "{c}/scan"), "evader.v"),
    Case("baseline", "role", (*BASE, "--learned", E2, "--out", "{c}/scan"), "--allow-role-swap"),
    Case("baseline", "policy file", (*BASE, "--learned", "{s}/array.npz", "--out", "{c}/scan"), "array.npz"),
    Case("baseline", "output", (*BASE, "--out", "{c}/file"), "not a folder", setup="file"),
    Case("baseline", "output", (*BASE, "--out", "{s}/readonly/scan"), "writable", needs="readonly"),
    # -- train ---------------------------------------------------------------------------------
    Case("train", "config", ("--config", "{s}/binary.toml", *TRAIN, "--out", "{c}/t"), "UTF-8"),
    Case("train", "number", (*TRAIN, "--seed", "-1", "--out", "{c}/t"), "--seed"),
    Case("train", "number", ("--runs", "1", "--phases", "1", "--episodes-per-phase", HUGE, "--out", "{c}/t"),
         "--episodes-per-phase"),
    Case("train", "number", (*TRAIN, "--workers", "-3", "--out", "{c}/t"), "--workers"),
    Case("train", "overflow", (*TRAIN, "--set", "game.R0=1e300", "--out", "{c}/t"), "game.R0"),
    Case("train", "manifest", ("--out", "{c}/run", "--resume"), "'plan'", setup="run_without_plan"),
    Case("train", "manifest", ("--out", "{c}/run", "--resume", "--phases", "1"), "phases", setup="run"),
    Case("train", "manifest", ("--out", "{c}/run", "--resume"), "checkpoint", setup="run_npy_checkpoint"),
    Case("train", "output", (*TRAIN, "--out", "{s}/binary.toml/no/t"), "not a writable folder"),
    Case("train", "output", (*TRAIN, "--out", "{c}/file"), "not a folder", setup="file"),
    Case("train", "output", (*TRAIN, "--out", "{s}/readonly/t"), "writable", needs="readonly"),
    # -- reproduce -----------------------------------------------------------------------------
    Case("reproduce", "config", ("--config", "{s}/folder", *REPRO, "--out", "{c}/o", "--data", "{c}/d"),
         "is a folder"),
    Case("reproduce", "number", (*REPRO, "--seed", "-1", "--out", "{c}/o", "--data", "{c}/d"), "--seed"),
    Case("reproduce", "number", (*REPRO, "--episodes-per-phase", HUGE, "--out", "{c}/o", "--data", "{c}/d"),
         "--episodes-per-phase"),
    Case("reproduce", "output", (*REPRO, "--out", "{s}/readonly/o", "--data", "{c}/d"), "writable",
         needs="readonly"),
    Case("reproduce", "output", (*REPRO, "--out", "{c}/o", "--data", "{s}/readonly/d"), "writable",
         needs="readonly"),
    Case("reproduce", "output", (*REPRO, "--out", "{c}/file", "--data", "{c}/d"), "not a folder", setup="file"),
    # -- sweep ---------------------------------------------------------------------------------
    Case("sweep", "spec file", ("{s}/folder", "--out", "{c}/o"), "is a folder"),
    Case("sweep", "spec file", ("{s}/binary.toml", "--out", "{c}/o"), "UTF-8"),
    Case("sweep", "spec file", ("{s}/tasks_list.toml", "--out", "{c}/o"), "tasks"),
    Case("sweep", "number", ("{s}/tiny.toml", "--out", "{c}/o", "--workers", "-3"), "--workers"),
    Case("sweep", "output", ("{s}/tiny.toml", "--out", "{c}/file"), "not a folder", setup="file"),
    Case("sweep", "output", ("{s}/tiny.toml", "--out", "{s}/readonly/o"), "writable", needs="readonly"),
    # -- exploit -------------------------------------------------------------------------------
    Case("exploit", "config", ("pure-pursuit:5", "--config", "{s}/binary.toml", *EXPL), "UTF-8"),
    Case("exploit", "number", (P1, *EXPL, "--seed", "-1"), "--seed"),
    Case("exploit", "number", (P1, "--episodes", HUGE), "--episodes"),
    Case("exploit", "number", (P1, *EXPL, "--workers", "-3"), "--workers"),
    Case("exploit", "policy file", ("{s}/array.npz", *EXPL), "array.npz"),
    Case("exploit", "policy file", ("{s}/huge_xi.npz", *EXPL), "huge_xi.npz"),
    Case("exploit", "role", ("pure-pursuit:5", *EXPL, "--opponent", P1), "--allow-role-swap"),
    Case("exploit", "manifest", (P1, *EXPL, "--run-dir", "{c}/run/run0"), "'plan'", setup="run_without_plan"),
    Case("exploit", "output", (P1, *EXPL, "--json", "{c}/dir"), "is a folder", setup="dir"),
    Case("exploit", "output", (P1, *EXPL, "--json", "{s}/binary.toml/no/x.json"), "not a writable folder"),
    Case("exploit", "output", (P1, *EXPL, "--json", "{s}/readonly/x.json"), "writable", needs="readonly"),
    # -- verify --------------------------------------------------------------------------------
    Case("verify", "output", ("--equation", "(4)", "--json", "{c}/dir"), "is a folder", setup="dir"),
    Case("verify", "output", ("--equation", "(4)", "--markdown", "{s}/readonly/a.md"), "writable",
         needs="readonly"),
    Case("verify", "number", ("--equation", "(Z9)",), "no equation"),
]

TASKS_LIST_SPEC = 'name = "bad"\ntasks = [[1]]\n'
TINY_SPEC = ('name = "tiny"\nroot_seed = 1\nreplicates = 1\ntasks = ["pure_pursuit_phase"]\n'
             '[base]\ngame = { Tmax_over_T0 = 2.0 }\n[args.pure_pursuit_phase]\nepisodes = 2\nN_p = 5\n')


# -- the shared inputs ------------------------------------------------------------------------------
def _readonly_folder(base: Path):
    """A folder this process cannot write: chmod for a normal user; for root (who writes anywhere)
    a read-only tmpfs where mounting is allowed; else None (those cases are skipped)."""
    ro = base / "readonly"
    ro.mkdir()
    if os.geteuid() != 0:
        ro.chmod(0o555)
        return ro, None
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=64k", "tmpfs", str(ro)], capture_output=True)
    return (ro, ro) if done.returncode == 0 else (None, None)


def _stored_run(dest: Path) -> None:
    """A finished two-phase run as the run files store it, without the training (every case that
    uses it fails before any): manifest, phase-end policies with their roles, log, checkpoint."""
    from hydrotheory.core.params import Params
    from hydrotheory.learning import runs

    params = Params().with_overrides(["game.Tmax_over_T0=2"])
    plan = runs.RunPlan(run=0, seed=3, phases=2, episodes_per_phase=6, checkpoint_every=3, trajectory_every=3,
                        trajectory_last=1)
    d = runs.run_dir(dest, 0)
    rng = np.random.default_rng(0)
    states = {r: {"xi": rng.normal(size=(3, 13)), "v": np.zeros(13), "w": np.zeros((3, 13))} for r in runs.ROLES}
    manifest = runs.new_manifest(params, plan)
    for phase in (1, 2):
        manifest["files"].update(runs.write_phase_policies(d, phase, states, np.ones(13), plan,
                                                           params.features.set))
    T, cap = np.full(12, params.max_decisions), np.zeros(12, bool)
    ckpt = runs.Checkpoint(12, states, T, cap)
    manifest["files"]["episodes.parquet"] = runs.write_episode_log(d, runs.episode_table(0, 6, ckpt, params.max_decisions))
    runs.write_checkpoint(d, ckpt, params, plan)
    manifest["finished"] = runs._now()
    runs.write_manifest(d, manifest)


def make_shared(base: Path):
    """Every input file the cases read; returns (folder, mount point to undo or None, read-only ok)."""
    from hydrotheory.agents.policies import save_policy

    s = base / "shared"
    s.mkdir()
    (s / "folder").mkdir()
    (s / "folder.npz").mkdir()
    (s / "binary.toml").write_bytes(bytes(range(128, 256)) * 4)
    (s / "tasks_list.toml").write_text(TASKS_LIST_SPEC)
    (s / "tiny.toml").write_text(TINY_SPEC)
    with open(s / "array.npz", "wb") as fh:
        np.save(fh, np.zeros((3, 13)))                      # a bare .npy under a .npz name
    save_policy(s / "huge_xi.npz", np.full((3, 13), 1e308))
    _stored_run(s / "run")
    ro, mount = _readonly_folder(s)
    return s, mount, ro is not None


def prepare(case: Case, c: Path, s: Path) -> None:
    """The case's own folder, in the state the case needs."""
    c.mkdir(parents=True)
    if case.setup == "dir":
        (c / "dir").mkdir()
    elif case.setup == "file":
        (c / "file").write_text("mine\n")
    elif case.setup.startswith("run"):
        shutil.copytree(s / "run", c / "run")
        run0 = c / "run" / "run0"
        if case.setup == "run_without_plan":
            import json

            m = json.loads((run0 / "manifest.json").read_text())
            del m["plan"]
            (run0 / "manifest.json").write_text(json.dumps(m))
        elif case.setup == "run_npy_checkpoint":
            with open(run0 / "checkpoint.npz", "wb") as fh:
                np.save(fh, np.zeros(3))


def snapshot(folder: Path) -> dict:
    return {str(p.relative_to(folder)): (p.stat().st_size, p.stat().st_mtime_ns, p.is_dir())
            for p in sorted(folder.rglob("*"))}


@dataclass
class Outcome:
    case: Case
    rc: int
    stderr: str
    unchanged: bool
    lines: list = field(default_factory=list)

    @property
    def tracebacks(self) -> int:
        return self.stderr.count("Traceback")

    def problems(self) -> list:
        out = []
        if self.rc == 0:
            out.append("exit status 0")
        if len(self.lines) != 1:
            out.append(f"{len(self.lines)} lines on stderr")
        if self.tracebacks:
            out.append("traceback")
        if self.case.needle and not any(self.case.needle in ln for ln in self.lines):
            out.append(f"no {self.case.needle!r} in the message")
        if not self.unchanged:
            out.append("something was written")
        return out


def _in_process(argv: list) -> tuple[int, str]:
    """``hydrotheory.cli.main(argv)`` here, with its stderr; an exception escaping it is a traceback."""
    from hydrotheory.cli import main

    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            rc = main(argv)
        except BaseException:                  # noqa: BLE001 - what the user would see
            return 1, err.getvalue() + traceback.format_exc()
    return rc, err.getvalue()


def _real(argv: list) -> tuple[int, str]:
    done = subprocess.run([*CLI, *argv], capture_output=True, text=True, timeout=300, cwd=ROOT)
    return done.returncode, done.stderr


def run_case(case: Case, s: Path, base: Path, tag: str, real: bool) -> Outcome:
    c = base / f"case-{tag}"
    prepare(case, c, s)
    shared_before = snapshot(s)
    before = snapshot(c)
    argv = [case.command, *(a.replace("{s}", str(s)).replace("{c}", str(c)) for a in case.argv)]
    rc, stderr = _real(argv) if real else _in_process(argv)
    lines = [ln for ln in stderr.splitlines() if ln.strip()]
    unchanged = snapshot(c) == before and snapshot(s) == shared_before
    return Outcome(case, rc, stderr, unchanged, lines)


def _possible(case: Case, readonly_ok: bool) -> bool:
    return {"readonly": readonly_ok, "proc": Path("/proc/self/mem").exists(), "": True}[case.needs]


def run_all(cases, base: Path, s: Path, readonly_ok: bool, real: bool, threads: int = 3) -> list:
    todo = [(f"{'real' if real else 'here'}{i:03d}", c) for i, c in enumerate(cases) if _possible(c, readonly_ok)]
    if not real:
        return [run_case(c, s, base, tag, False) for tag, c in todo]
    with ThreadPoolExecutor(threads) as pool:
        return list(pool.map(lambda tc: run_case(tc[1], s, base, tc[0], True), todo))


def first_of_each_command(cases) -> list:
    seen, out = set(), []
    for c in cases:
        if c.command not in seen:
            seen.add(c.command)
            out.append(c)
    return out


@contextlib.contextmanager
def workspace():
    base = Path(tempfile.mkdtemp(prefix="reliability-"))
    s, mount, readonly_ok = make_shared(base)
    try:
        yield base, s, readonly_ok
    finally:
        if mount is not None:
            subprocess.run(["umount", "-l", str(mount)], capture_output=True)
        with contextlib.suppress(OSError):
            (s / "readonly").chmod(0o755)
        shutil.rmtree(base, ignore_errors=True)


# -- pytest ---------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def shared():
    with workspace() as ws:
        yield ws


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_one_line_no_traceback_nothing_written(shared, case):
    base, s, readonly_ok = shared
    if not _possible(case, readonly_ok):
        pytest.skip(f"needs {case.needs}, which this machine lacks")
    outcome = run_case(case, s, base, f"here{CASES.index(case):03d}", real=False)
    assert not outcome.problems(), f"{outcome.problems()}\n{outcome.stderr}"


@pytest.mark.slow
def test_the_same_in_real_processes(shared):
    """One case per command as ``python -m hydrotheory.cli``: interpreter start and exit add nothing."""
    base, s, readonly_ok = shared
    results = run_all(first_of_each_command(CASES), base, s, readonly_ok, real=True)
    bad = [f"{o.case.name}: {o.problems()}\n{o.stderr}" for o in results if o.problems()]
    assert len(results) == 7 and not bad, "\n".join(bad)


def test_every_command_meets_every_class_it_has():
    """The table is complete: each command has a config (or spec), number and output case."""
    kinds = defaultdict(set)
    for c in CASES:
        kinds[c.command].add(c.kind)
    for command in ("simulate", "baseline", "train", "reproduce", "exploit"):
        assert {"config", "number", "output"} <= kinds[command], command
    assert {"spec file", "number", "output"} <= kinds["sweep"]
    assert {"role"} <= kinds["simulate"] & kinds["baseline"] & kinds["exploit"]


def table(outcomes: list) -> str:
    """Classes x commands: failing cleanly / cases, and tracebacks."""
    commands = sorted({o.case.command for o in outcomes})
    cells = defaultdict(lambda: [0, 0, 0])
    for o in outcomes:
        cell = cells[(o.case.kind, o.case.command)]
        cell[0] += not o.problems()
        cell[1] += 1
        cell[2] += o.tracebacks
    kinds = sorted({o.case.kind for o in outcomes})
    rows = ["| class | " + " | ".join(commands) + " |", "|---|" + "---|" * len(commands)]
    for k in kinds:
        rows.append(f"| {k} | " + " | ".join(
            f"{cells[(k, c)][0]}/{cells[(k, c)][1]} ok, {cells[(k, c)][2]} tb" if (k, c) in cells else "-"
            for c in commands) + " |")
    total_tb = sum(o.tracebacks for o in outcomes)
    bad = [f"  {o.case.name}: {o.problems()} {o.lines[:2]}" for o in outcomes if o.problems()]
    return "\n".join(rows + [f"{len(outcomes)} cases, {len(bad)} failing, {total_tb} tracebacks", *bad])


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    with workspace() as (base, s, readonly_ok):
        print(table(run_all(CASES, base, s, readonly_ok, real=True)))


# -- what passes the checks must work -------------------------------------------------------------
CORNERS = [  # the edges of the allowed ranges, with few decisions per game
    ["pursuer.v=1000", "evader.v=1e-6", "game.R0=1e6", "game.Tmax_over_T0=1e6", "game.tau_over_T0=2e5"],
    ["pursuer.v=0", "evader.v=1000", "game.R0=1e-6", "game.Rc_over_R0=1e-6", "pursuer.D=10", "evader.D=-10",
     "game.Tmax_over_T0=0.05"],
    ["pursuer.varpi=1e4", "evader.varpi=1e4", "game.D_r=1e6", "game.Tmax_over_T0=0.05"],
    ["pursuer.v=1e-6", "evader.v=0", "game.Rc_over_R0=0.999", "game.R0=1e6", "game.Tmax_over_T0=1e6",
     "game.tau_over_T0=2e5"],
]


@pytest.mark.parametrize("corner", CORNERS, ids=[c[0] for c in CORNERS])
def test_parameters_at_the_edges_of_their_ranges_give_finite_games(corner):
    from hydrotheory.agents.policies import pure_pursuit_policy, random_policy
    from hydrotheory.core.params import Params
    from hydrotheory.sim.game import play_episode

    params = Params().with_overrides(corner)
    res = play_episode(params, pure_pursuit_policy(2), random_policy(), seed=1, trajectory=True)
    assert np.all(np.isfinite(res.trajectory[:, :10])) and np.all(np.isfinite(res.final_state))


def test_a_policy_in_the_other_seat_on_purpose_plays(shared):
    from hydrotheory.cli import main

    base, s, _ = shared
    out = base / "swap.csv"
    argv = ["simulate", "--pursuer", E2.format(s=s), "--evader", "random", "--episodes", "2", "--workers", "1",
            *QUICK, "--allow-role-swap", "--out", str(out)]
    assert main(argv) == 0 and out.exists()
