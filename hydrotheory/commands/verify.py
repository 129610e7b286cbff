"""``hydrotheory verify``: check every equation of the paper against the symbolic derivations.

Prints a table (equation, status, statement, corrected form); ``--json FILE``
writes the same as a list of ``{equation, status, statement, corrected}`` and
``--markdown FILE`` a Markdown table.  Files are written atomically.
"""
import json
import os
import sys
import tempfile
from hydrotheory.symbolic.audit import as_records, render_markdown, render_table, run_audit

__all__ = ["register", "run"]


def register(subparsers):
    """Add the ``verify`` subcommand."""
    p = subparsers.add_parser(
        "verify", help="audit the paper's equations against the sympy derivations",
        description=__doc__.splitlines()[0])
    p.add_argument("--json", metavar="FILE", help="write the audit as a JSON list")
    p.add_argument("--markdown", metavar="FILE", help="write the audit as a Markdown table")
    p.add_argument("--equation", action="append", metavar="EQ",
                   help="only this equation label, e.g. '(A1)' (repeatable)")
    p.set_defaults(func=run)


def _write_atomic(path, text):
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=".tmp-", suffix=os.path.basename(path))
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def run(args):
    """Run the audit; returns 0, or 2 if ``--equation`` matched nothing."""

    entries = run_audit(getattr(args, "equation", None))
    if not entries:
        print("hydrotheory verify: error: no equation matches", file=sys.stderr)
        return 2
    print(render_table(entries))
    if getattr(args, "json", None):
        _write_atomic(args.json, json.dumps(as_records(entries), indent=2, ensure_ascii=False) + "\n")
    if getattr(args, "markdown", None):
        _write_atomic(args.markdown, render_markdown(entries))
    return 0
