"""A bounded fuzz of the command line: hypothesis draws options of every subcommand of
:data:`hydrotheory.cli.COMMANDS` -- numbers at and beyond their bounds, NaN, inf, huge, negative,
wrong types, unknown names, paths that are a file, a folder, missing or read-only, and ``--set``
with team sizes, walls and arenas -- and runs ``hydrotheory.cli.main(argv)`` in this process.

The rule: exit 0, or a non-zero exit with exactly one stderr line starting ``hydrotheory`` and
no traceback, with nothing written in the output folder or the inputs.

Each draw changes one option of a small valid command line (its games a fraction of a second),
so that what passes the checks runs quickly; for ``reproduce``, whose valid run is the whole
quick pipeline, the pipeline's steps are replaced by a stop (:class:`WouldRun`) that counts as
success: its options, parameters and folders are checked as usual, and nothing is written.  Options are read from the parsers
themselves, so a new option is fuzzed without editing this file.  Run as a script, it prints the
matrix command x fault class (draws / failures)::

    .venv/bin/python tests/test_cli_fuzz.py
"""
from __future__ import annotations

import argparse
import contextlib
import io
import shutil
import sys
import tempfile
import time
import traceback
from collections import defaultdict
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hydrotheory.cli import COMMANDS, build_parser, main
from hydrotheory.reproduce import pipeline

sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_reliability import TINY_SPEC, _readonly_folder, _stored_run, snapshot  # noqa: E402

Q = ("--set", "game.Tmax_over_T0=0.5", "--set", "pursuer.D=0.05", "--set", "evader.D=-0.02")
BASES = {  # one cheap valid command line each; {s}: shared inputs, {o}: the draw's output folder
    "simulate": ("--pursuer", "random", "--evader", "straight", "--episodes", "2", "--workers", "1", *Q,
                 "--out", "{o}/o.csv"),
    "verify": ("--equation", "(4)", "--json", "{o}/v.json"),
    "baseline": ("--np", "1,5", "--episodes", "2", "--workers", "1", *Q, "--out", "{o}/scan"),
    "train": ("--runs", "1", "--phases", "1", "--episodes-per-phase", "2", "--workers", "1", *Q, "--out", "{o}/t"),
    "reproduce": ("--quick", "--no-studies", "--no-progress", "--workers", "1", *Q, "--out", "{o}/r",
                  "--data", "{o}/d"),
    "sweep": ("{s}/tiny.toml", "--out", "{o}/sw", "--dry-run"),
    "exploit": ("pure-pursuit:5", "--episodes", "2", "--eval-episodes", "2", "--last", "2", "--workers", "1", *Q,
                "--json", "{o}/x.json"),
    "tournament": ("--run-dirs", "{s}/run", "--episodes", "2", "--workers", "1", "--baselines", "straight",
                   "--out", "{o}/tour"),
    "gap": ("straight", "random", "--episodes", "2", "--eval-episodes", "2", *Q, "--json", "{o}/g.json"),
    "movie": ("{s}/traj.csv", "--frames", "2", "--out", "{o}/m.gif"),
}
#: Draws per command (the whole file stays under a minute once the kernels are compiled).
EXAMPLES = {"simulate": 40, "verify": 8, "baseline": 20, "train": 20, "reproduce": 20, "sweep": 20, "exploit": 20,
            "tournament": 20, "gap": 20, "movie": 8}

BEYOND = ["nan", "inf", "-inf", "-1", "-7", "1e400", "99999999999999999999999", "9223372036854775808", "abc",
          "1.5e", "", "0x10", "1,2"]
AT = ["0", "1", "2"]                       # at the lower bounds: cheap whether accepted or not
NAMES = ["bogus", "pure-pursuit:0", "pure-pursuit:-3", "actions:z", "actions:", "random,straight", "ROLE:bogus",
         "pursuer:bogus", "-", "é", "x" * 300]
PATHS = ["{s}/note.txt", "{s}/folder", "{o}/no/such/x", "{ro}/x", "{s}/binary.toml", "{s}/array.npz", "/dev/null"]
SETS = ["game.n_pursuers=3", "game.n_evaders=2", "game.n_pursuers=2", "game.wall=plane", "arena.radius=3",
        "arena.radius=1.2", "game.n_pursuers=0", "game.n_evaders=17", "game.wall=bogus", "arena.radius=nan",
        "arena.radius=-1", "game.bogus=1", "bogus.v=1", "noequals", "game.Rc_over_R0=2", "game.Rc_over_R0=0.9",
        "pursuer.v=inf", "evader.D=nan", "game.tau_over_T0=0", "features.set=bogus", "features.set=extended"]
CLASSES = ("valid", "number", "name", "path", "set")
MATRIX: dict = defaultdict(lambda: [0, 0])
SECONDS: dict = defaultdict(float)
SLOW: list = []
SLOW_DRAW_S = 5.0
FAILURES: list = []


def _options(command: str) -> list:
    """(option string or positional index, kind) of every option of ``command``, from its parser."""
    p = build_parser([command])
    sub = next(a for a in p._actions if isinstance(a, argparse._SubParsersAction)).choices[command]
    out, positional = [], 0
    for a in sub._actions:
        if a.dest == "help" or a.nargs == 0 or a.dest == "overrides":
            continue
        name = a.option_strings[0] if a.option_strings else positional
        positional += not a.option_strings
        meta = str(a.metavar or a.dest).upper()
        kind = "number" if a.type in (int, float) else \
            "path" if any(w in meta for w in ("FILE", "DIR", "OUT", "SPEC", "SOURCE", "RUN", "POLICY", "CONFIG")) \
            else "name"
        out.append((name, kind))
    return out


def _with(base: tuple, name, value: str) -> list:
    """``base`` with option ``name`` (or positional index) set to ``value``."""
    argv = list(base)
    if isinstance(name, int):                       # the n-th positional of the base
        slots = [i for i, a in enumerate(argv) if not a.startswith("-") and (i == 0 or not argv[i - 1].startswith("-")
                 or argv[i - 1] in ("--dry-run", "--quick", "--no-studies", "--no-progress"))]
        argv[slots[name]] = value
        return argv
    if name in argv:
        i = argv.index(name)
        if i + 1 < len(argv) and not argv[i + 1].startswith("--"):
            argv[i + 1] = value
            return argv
    return argv + [name, value]


@st.composite
def draws(draw, command: str):
    """(fault class, argv) for ``command``: the base, changed in one option by a value of the class."""
    base = BASES[command]
    has_set = command not in ("sweep", "verify")           # every other command takes --config / --set
    classes = [c for c in CLASSES if not (c == "set" and not has_set)]
    cls = draw(st.sampled_from(classes))
    if cls == "valid":
        extra = draw(st.sampled_from([[], ["--seed", "3"], ["--seed", "9223372036854775807"]]))
        argv = list(base) + (extra if "--seed" in [o for o, _ in _options(command)] else [])
    elif cls == "set":
        argv = list(base) + [a for s in draw(st.lists(st.sampled_from(SETS), min_size=1, max_size=3))
                             for a in ("--set", s)]
    else:
        pool = [o for o in _options(command) if o[1] == cls] or _options(command)
        name, _ = draw(st.sampled_from(pool))
        values = {"number": BEYOND + AT, "name": NAMES + BEYOND[:3],
                  "path": PATHS}[cls]
        argv = _with(base, name, draw(st.sampled_from(values)))
    return cls, [command, *argv]


class WouldRun(Exception):
    """Raised where ``reproduce`` would start its steps: everything before them passed."""


def _stop(*args, **kwargs):
    raise WouldRun


def _run(argv: list) -> tuple[int, str]:
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            rc = main(argv)
        except WouldRun:
            rc = 0
        except SystemExit as exc:            # argparse's own exit, as the program would end
            rc = exc.code if isinstance(exc.code, int) else 1
        except BaseException:                # noqa: BLE001 - what the user would see
            return 1, err.getvalue() + traceback.format_exc()
    return rc, err.getvalue()


def _problems(rc: int, err: str, unchanged: bool) -> list:
    if rc == 0:
        return []
    lines = [ln for ln in err.splitlines() if ln.strip()]
    out = [] if len(lines) == 1 else [f"{len(lines)} stderr lines"]
    if "Traceback" in err:
        out.append("traceback")
    if lines and not lines[-1].startswith("hydrotheory"):
        out.append("line does not start with 'hydrotheory'")
    if not unchanged:
        out.append("something was written")
    return out


@pytest.fixture(scope="module")
def shared():
    base = Path(tempfile.mkdtemp(prefix="fuzz-"))
    s = base / "shared"
    s.mkdir()
    (s / "folder").mkdir()
    (s / "note.txt").write_text("mine\n")
    (s / "binary.toml").write_bytes(bytes(range(128, 256)) * 4)
    (s / "tiny.toml").write_text(TINY_SPEC)
    (s / "array.npz").write_bytes(b"\x93NUMPY not an archive")
    _stored_run(s / "run")
    rc, err = _run(["simulate", "--pursuer", "random", "--evader", "straight", "--init", "0,0,0,1,0,0", *Q,
                    "--trajectory", str(s / "traj.csv")])
    assert rc == 0, err
    ro, mount = _readonly_folder(base)
    yield base, s, ro
    if mount is not None:
        import subprocess

        subprocess.run(["umount", "-l", str(mount)], capture_output=True)
    shutil.rmtree(base, ignore_errors=True)


def check_draw(shared, cls: str, argv: list) -> None:
    base, s, ro = shared
    o = Path(tempfile.mkdtemp(dir=base, prefix="out-"))
    if ro is None and any("{ro}" in a for a in argv):
        return
    argv = [a.replace("{s}", str(s)).replace("{o}", str(o)).replace("{ro}", str(ro)) for a in argv]
    before_s, before_o = snapshot(s), snapshot(o)
    t0 = time.perf_counter()
    real_steps = pipeline._run_steps
    pipeline._run_steps = _stop
    try:
        with contextlib.chdir(o):                 # a relative path drawn lands in the draw's own folder
            rc, err = _run(argv)
    finally:
        pipeline._run_steps = real_steps
    SECONDS[argv[0]] += time.perf_counter() - t0
    if time.perf_counter() - t0 > SLOW_DRAW_S:
        SLOW.append(f"{time.perf_counter() - t0:.1f} s: {' '.join(argv)}")
    problems = _problems(rc, err, snapshot(s) == before_s and snapshot(o) == before_o)
    cell = MATRIX[(argv[0], cls)]
    cell[0] += 1
    cell[1] += bool(problems)
    if problems:
        FAILURES.append(f"{' '.join(argv)}: {problems} {err.strip().splitlines()[-3:]}")
    assert not problems, f"{' '.join(argv)}\n{problems}\n{err[-2000:]}"


@pytest.mark.parametrize("command", COMMANDS)
def test_every_option_fails_cleanly_or_works(shared, command):
    assert command in BASES, f"no cheap command line for {command}: add one to BASES"

    @settings(max_examples=EXAMPLES.get(command, 5), deadline=None, database=None,
              suppress_health_check=list(HealthCheck))
    @given(draws(command))
    def one(draw):
        check_draw(shared, *draw)

    one()


def matrix_text() -> str:
    classes = list(CLASSES)
    rows = ["| command | " + " | ".join(classes) + " |", "|---|" + "---|" * len(classes)]
    for c in COMMANDS:
        rows.append(f"| {c} | " + " | ".join(
            f"{MATRIX[(c, k)][0]} / {MATRIX[(c, k)][1]}" if (c, k) in MATRIX else "-" for k in classes) + " |")
    secs = ", ".join(f"{c} {SECONDS[c]:.1f} s" for c in COMMANDS if c in SECONDS)
    return "\n".join(rows + ["(draws / failures)", f"time per command: {secs}", *SLOW, *FAILURES])


def test_the_rule_catches_a_traceback_a_second_line_and_a_write():
    assert _problems(0, "progress bars\nmore", False) == []
    assert _problems(2, "hydrotheory x: error: bad", True) == []
    assert "traceback" in _problems(1, "Traceback (most recent call last):\n  File ...\nValueError: x", True)
    assert _problems(2, "usage: hydrotheory x\nhydrotheory x: error: bad", True) == ["2 stderr lines"]
    assert _problems(2, "error: bad", True) == ["line does not start with 'hydrotheory'"]
    assert _problems(2, "hydrotheory x: error: bad", False) == ["something was written"]


def test_zz_matrix(capsys):
    """Prints the matrix of the draws this process made (seen with ``-s``; under ``-n`` each worker
    holds only its own commands, so nothing is asserted here)."""
    with capsys.disabled():
        print("\n" + matrix_text())


if __name__ == "__main__":
    sys.exit(pytest.main([__file__, "-q", "-s"]))
