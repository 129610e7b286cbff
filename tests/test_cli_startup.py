"""``hydrotheory --help``, every ``COMMAND --help`` and a refused option start fast: they import
the command's light parser module, never numba, sympy, scipy, matplotlib, pandas or Dask.

Each case runs in a fresh interpreter, so that nothing an earlier test imported hides an import.
The help text is compared with the option strings of the real parser built here, so that a
parser that lost an option (or a help that no longer shows it) fails.
"""
from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys

import pytest

from hydrotheory import cli

HEAVY = ("numba", "sympy", "scipy", "matplotlib", "pandas", "dask")

_PROBE = """
import contextlib, io, json, sys, time
from hydrotheory.cli import main
argv = json.loads(sys.argv[1])
out, err = io.StringIO(), io.StringIO()
t0 = time.perf_counter()
with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
    try:
        status = main(argv)
    except SystemExit as exc:
        status = exc.code
seconds = time.perf_counter() - t0
print(json.dumps({"status": status, "out": out.getvalue(), "err": err.getvalue(), "seconds": seconds,
                  "heavy": [m for m in json.loads(sys.argv[2]) if m in sys.modules]}))
"""


def _probe(argv: list[str]) -> dict:
    """``cli.main(argv)`` in a fresh interpreter: exit status, stdout, stderr, and the heavy modules
    it left in ``sys.modules``."""
    done = subprocess.run([sys.executable, "-c", _PROBE, json.dumps(argv), json.dumps(HEAVY)],
                          capture_output=True, text=True, timeout=60, check=True)
    return json.loads(done.stdout)


def _subparsers(parser: argparse.ArgumentParser) -> dict:
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return action.choices


def _option_strings(parser: argparse.ArgumentParser) -> set:
    """The options a user is shown (a refused old spelling is hidden)."""
    return {s for a in parser._actions if a.help != argparse.SUPPRESS for s in a.option_strings}


def test_top_level_help_imports_nothing_heavy():
    res = _probe(["--help"])
    assert res["status"] == 0 and not res["heavy"], res["heavy"]
    commands = _subparsers(cli.build_parser())
    assert set(commands) == set(cli.COMMANDS)
    assert all(name in res["out"] for name in cli.COMMANDS)


@pytest.mark.parametrize("command", cli.COMMANDS)
def test_command_help_imports_nothing_heavy_and_lists_every_option(command):
    res = _probe([command, "--help"])
    assert res["status"] == 0 and not res["heavy"], res["heavy"]
    parser = _subparsers(cli.build_parser([command]))[command]
    options = _option_strings(parser)
    assert options and "--help" in options
    assert res["out"].startswith(f"usage: hydrotheory {command}")
    missing = sorted(o for o in options if not re.search(rf"(?<![\w-]){re.escape(o)}(?![\w-])", res["out"]))
    assert not missing, f"{command} --help does not show {missing}"


@pytest.mark.parametrize("argv, needle", [
    (["simulate", "--pursuer", "random", "--evader", "random", "--episodes", "0"], "--episodes"),
    (["simulate", "--pursuer", "random", "--evader", "random"], "exactly one of --init"),
    (["simulate", "--pursuer", "random"], "--evader"),                        # argparse's own error
    (["train", "--out", "x", "--runs", "0"], "--runs"),
    (["movie", "a.csv", "--out", "a.gif", "--frame", "sideways"], "--frame"),
    (["tournament", "--run-dirs", "r", "--episodes", "0", "--out", "o"], "--episodes"),
    (["tournament", "--runs", "r", "--episodes", "2", "--out", "o"], "--run-dirs"),         # the old spelling
    (["sweep", "spec.toml", "--out", "o", "--scheduler", "nowhere"], "--scheduler"),
    (["exploit", "random", "--eval-episodes", "1"], "--eval-episodes"),
    (["baseline", "--out", "o", "--seed", "-1"], "--seed"),
])
def test_a_refused_option_fails_fast_with_one_line(argv, needle):
    res = _probe(argv)
    assert res["status"] == 2 and not res["heavy"], res["heavy"]
    lines = res["err"].strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"hydrotheory {argv[0]}: error: ") and needle in lines[0]


def test_a_real_run_still_plays_and_writes_its_table(tmp_path, capsys):
    """The work module is imported and run as before (here, in this process: a fresh one would
    compile or load the kernels first)."""
    out = tmp_path / "games.csv"
    assert cli.main(["simulate", "--pursuer", "random", "--evader", "random", "--episodes", "2", "--workers", "1",
                     "--set", "game.Tmax_over_T0=2", "--out", str(out)]) == 0
    assert "2 games: mean T/Tmax" in capsys.readouterr().out
    assert "hydrotheory.commands.simulate" in sys.modules
    lines = out.read_text().splitlines()
    assert lines[0].startswith("episode,seed,T,T_over_Tmax,captured,labels") and len(lines) == 3


def test_help_and_version_answer_within_half_a_second_as_whole_processes():
    """The command as a user runs it (interpreter start, entry point, help), best of three."""
    import os
    import time

    exe = os.path.join(os.path.dirname(sys.executable), "hydrotheory")
    for argv in (["--help"], ["--version"]):
        best = float("inf")
        for _ in range(3):
            t0 = time.perf_counter()
            done = subprocess.run([exe, *argv], capture_output=True, text=True, timeout=60)
            best = min(best, time.perf_counter() - t0)
            assert done.returncode == 0 and done.stdout.startswith(("usage: hydrotheory", "hydrotheory "))
        assert best <= 0.5, f"hydrotheory {argv[0]} took {best:.2f} s"
