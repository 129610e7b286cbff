"""The ``hydrotheory`` command: one subcommand per module in ``hydrotheory.commands``.

Each command module defines ``register(subparsers)``, which adds its parser and
sets ``func``; heavy imports stay inside the command's ``run`` so that
``hydrotheory --help`` is instant.  Errors a user can cause
(:class:`hydrotheory.core.errors.HydrotheoryError`) are printed as one line on
stderr with exit status 2, and no output file is written.
"""
from __future__ import annotations

import argparse
import importlib
import sys

from hydrotheory.core.errors import HydrotheoryError

COMMANDS = ("simulate", "verify", "baseline", "train", "reproduce", "sweep", "exploit", "tournament", "gap", "movie")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="hydrotheory",
        description="Pursuit and evasion of microswimmers at low Reynolds number (Borra et al. 2022).")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMANDS:
        try:
            module = importlib.import_module(f"hydrotheory.commands.{name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"hydrotheory.commands.{name}":
                continue  # command not built yet
            raise
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except HydrotheoryError as exc:
        print(f"hydrotheory {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"hydrotheory {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
