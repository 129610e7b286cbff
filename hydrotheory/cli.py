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
exits with 130.  One writer per output location: while a command writes into its ``--out``, a
second command given the same ``--out`` is refused in one line (:func:`hydrotheory.core.entry.output_lock`).

Every option's help states its default (:class:`DefaultsFormatter` adds ``(default: X)`` where the
text does not already say it), and an option name means one thing in every command
(``tests/test_cli_options.py``).
"""
from __future__ import annotations

import argparse
import contextlib
import importlib
import sys

from hydrotheory import __version__
from hydrotheory.core.entry import OneLineParser, guarded, interrupted, output_lock, quiet_resource_tracker

COMMANDS = ("simulate", "verify", "baseline", "train", "reproduce", "sweep", "exploit", "tournament", "gap", "movie")


def _options(name: str):
    """The light module of a command: its parser and first checks."""
    return importlib.import_module(f"hydrotheory.commands.parsers.{name}")


class DefaultsFormatter(argparse.HelpFormatter):
    """Help lines that end with ``(default: X)`` unless they already name their default; options
    whose default is nothing (None, False, an empty list) are left as written."""

    def _get_help_string(self, action):
        text = action.help or ""
        default = action.default
        if ("default" in text or default in (None, False, argparse.SUPPRESS) or default == []
                or action.option_strings == [] and action.nargs is None):
            return text
        shown = " ".join(map(str, default)) if isinstance(default, (list, tuple)) else default
        return f"{text} (default: {shown})".lstrip()


class _Parser(OneLineParser):
    """Usage mistakes are one line (hydrotheory.core.entry); help shows the defaults."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", DefaultsFormatter)
        super().__init__(*args, **kwargs)


def build_parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    """The parser (light: no command's work is imported); with ``argv`` naming a command, only that
    command is registered."""
    parser = _Parser(
        prog="hydrotheory",
        description="Pursuit and evasion of microswimmers at low Reynolds number (Borra et al. 2022).")
    parser.add_argument("--version", action="version", version=f"hydrotheory {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    wanted = [argv[0]] if argv and argv[0] in COMMANDS else COMMANDS
    for name in wanted:
        _options(name).register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the command line ``argv`` (default: the process's own, as the program's entry point)."""
    entry = argv is None
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        args = build_parser(argv).parse_args(argv)
    except KeyboardInterrupt:
        return interrupted(f"hydrotheory {argv[0] if argv and argv[0] in COMMANDS else '?'}", entry)
    quiet_resource_tracker()
    return _run(args, entry)


def _run(args, entry: bool) -> int:
    """The command's checks, then its work (imported only now: Ctrl-C may come during the import
    too), every failure it can meet mapped to one line and an exit status
    (:func:`hydrotheory.core.entry.guarded`)."""

    def work():
        _options(args.command).check(args)
        out = getattr(args, "out", None)
        with output_lock(out) if out else contextlib.nullcontext():
            return importlib.import_module(f"hydrotheory.commands.{args.command}").run(args)

    return guarded(f"hydrotheory {args.command}", work, entry)


if __name__ == "__main__":
    sys.exit(main())
