"""``hydrotheory verify``: check every equation of the paper against the symbolic derivations.

Prints a table (equation, status, statement, corrected form); ``--json FILE``
writes the same as a list of ``{equation, status, statement, corrected}`` and
``--markdown FILE`` a Markdown table.  Output locations are checked before the
audit runs; files are written atomically.

Without ``--equation`` a second table follows: the checks of the derivations beyond the paper
(plane wall, circular arena, Jeffery's rotation; :mod:`hydrotheory.symbolic.derivations`), each
``holds`` or ``fails``; a failing one makes the exit status 1.
"""
import json
import sys

from hydrotheory.commands.parsers import verify as verify_options
from hydrotheory.core.io import atomic_write_text, check_output_file
from hydrotheory.symbolic.audit import as_records, render_markdown, render_table, run_audit
from hydrotheory.symbolic.derivations import FAILS, render_derivations, run_derivation_checks

__all__ = ["register", "run"]


def register(subparsers):
    """Add the ``verify`` subcommand, bound to :func:`run` (for a parser built elsewhere; the
    ``hydrotheory`` command registers :mod:`hydrotheory.commands.parsers.verify` alone)."""
    verify_options.register(subparsers).set_defaults(func=run)


def run(args):
    """Run the audit; returns 0, 2 if ``--equation`` matched nothing, 1 if a derivation check fails."""
    for option in ("json", "markdown"):
        if getattr(args, option, None):
            check_output_file(getattr(args, option), f"--{option}", parents=True)
    entries = run_audit(getattr(args, "equation", None))
    if not entries:
        print("hydrotheory verify: error: no equation matches", file=sys.stderr)
        return 2
    print(render_table(entries))
    if getattr(args, "json", None):
        atomic_write_text(args.json, json.dumps(as_records(entries), indent=2, ensure_ascii=False) + "\n")
    if getattr(args, "markdown", None):
        atomic_write_text(args.markdown, render_markdown(entries))
    if getattr(args, "equation", None):
        return 0
    checks = run_derivation_checks()
    print("\nDerivation checks (beyond the paper)\n" + render_derivations(checks))
    return 1 if any(c.status == FAILS for c in checks) else 0
