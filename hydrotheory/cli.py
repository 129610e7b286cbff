"""The ``hydrotheory`` command: one subcommand per module in ``hydrotheory.commands``.

Each command is two modules of one name.  ``hydrotheory.commands.parsers.NAME`` holds its options
(``register(subparsers)``) and the checks that need only their values (``check(args)``), and
imports nothing but the standard library and plain constants; ``hydrotheory.commands.NAME``
holds the work (``run(args)``) and imports the compiled kernels, sympy, pandas, matplotlib or
Dask, seconds of imports and compilation-cache loading.  The split is so that ``--help``, every
``COMMAND --help`` and a refused option answer at once: the work module is imported, by name, only
after the options have parsed and passed their checks.  ``tests/test_cli_startup.py`` holds help
free of those imports.

One error path: whatever a user or the machine can cause -- a bad value, a
damaged or foreign file, a folder that cannot be written, a full disk -- ends
as one line ``hydrotheory COMMAND: error: ...`` on stderr and a non-zero exit
status (2 for input, 1 for the file system), with no traceback.  Commands check
their inputs and output locations before any computation, so a refused command
writes nothing.  Ctrl-C stops the command and its workers, prints one line and
exits with 130.
"""
from __future__ import annotations

import argparse
import importlib
import os
import signal
import sys

from hydrotheory.core.errors import HydrotheoryError, StorageError

_TRACKER_NOTE = "ignore:resource_tracker:UserWarning"

COMMANDS = ("simulate", "verify", "baseline", "train", "reproduce", "sweep", "exploit", "tournament", "gap", "movie")


def _options(name: str):
    """The light module of a command: its parser and first checks."""
    return importlib.import_module(f"hydrotheory.commands.parsers.{name}")


class _Parser(argparse.ArgumentParser):
    """Usage mistakes, too, are one line (with where to look), not argparse's usage block."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    """The parser (light: no command's work is imported); with ``argv`` naming a command, only that
    command is registered."""
    parser = _Parser(
        prog="hydrotheory",
        description="Pursuit and evasion of microswimmers at low Reynolds number (Borra et al. 2022).")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    wanted = [argv[0]] if argv and argv[0] in COMMANDS else COMMANDS
    for name in wanted:
        _options(name).register(sub)
    return parser


def _fail(command: str, message: str, status: int) -> int:
    print(f"hydrotheory {command}: error: {message}", file=sys.stderr, flush=True)
    return status


def _interrupted(command: str, entry: bool) -> int:
    """One line for Ctrl-C.  The command has stopped its workers; as the program's entry point, leave
    at once, so that no clean-up hook of a library (a half-started cluster, a pool) can print more."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)   # a second Ctrl-C must not interrupt the clean-up
    print(f"hydrotheory {command}: interrupted", file=sys.stderr, flush=True)
    if entry:
        sys.stdout.flush()
        os._exit(130)
    return 130


def _quiet_resource_tracker() -> None:
    """Workers stopped on Ctrl-C leave semaphores that multiprocessing's resource tracker (a helper
    process taking its warning filters from ours) reports at exit: noise after a deliberate stop."""
    if _TRACKER_NOTE not in sys.warnoptions:
        sys.warnoptions.append(_TRACKER_NOTE)


def main(argv: list[str] | None = None) -> int:
    """Run the command line ``argv`` (default: the process's own, as the program's entry point)."""
    entry = argv is None
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        args = build_parser(argv).parse_args(argv)
    except KeyboardInterrupt:
        return _interrupted(argv[0] if argv and argv[0] in COMMANDS else "?", entry)
    _quiet_resource_tracker()
    return _run(args, entry)


def _run(args, entry: bool) -> int:
    """The command's checks, then its work (imported only now: Ctrl-C may come during the import
    too), every failure it can meet mapped to one line and an exit status."""
    try:
        _options(args.command).check(args)
        work = importlib.import_module(f"hydrotheory.commands.{args.command}")
        return int(work.run(args) or 0)
    except StorageError as exc:
        return _fail(args.command, str(exc), 1)
    except HydrotheoryError as exc:
        return _fail(args.command, str(exc), 2)
    except KeyboardInterrupt:
        return _interrupted(args.command, entry)
    except OSError as exc:  # a file-system fault no command foresaw: still one line naming the file
        where = f"{exc.filename}: " if exc.filename else ""
        return _fail(args.command, f"{where}{exc.strerror or exc}", 1)
    except UnicodeDecodeError as exc:
        return _fail(args.command, f"cannot decode a file as UTF-8 text ({exc.reason} at byte {exc.start})", 2)
    except MemoryError as exc:  # a size no check bounded: say so rather than dump the allocation
        return _fail(args.command, f"not enough memory for this request ({exc or 'MemoryError'})", 1)


if __name__ == "__main__":
    sys.exit(main())
