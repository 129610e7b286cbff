"""``hydrotheory verify``: its options (the checks are of output files: the command makes them)."""
from __future__ import annotations

def register(subparsers):
    """Add the ``verify`` subcommand."""
    p = subparsers.add_parser(
        "verify", help="audit the paper's equations against the sympy derivations",
        description="``hydrotheory verify``: check every equation of the paper against the symbolic derivations.")
    p.add_argument("--json", metavar="FILE", help="write the audit as a JSON list")
    p.add_argument("--markdown", metavar="FILE", help="write the audit as a Markdown table")
    p.add_argument("--equation", action="append", metavar="EQ",
                   help="only this equation label, e.g. '(A1)' (repeatable)")
    return p


def check(args) -> None:
    """Nothing to check before the command: its only inputs are output files and equation labels."""
