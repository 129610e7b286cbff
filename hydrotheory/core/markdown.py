"""Markdown that renders as written: the one escape every generated README and the docs use.

``<T>/Tmax`` in Markdown is read as an HTML tag ``<T>`` and vanishes from the page (GitHub, the
docs); a backslash before the ``<`` keeps it.  Code spans are left alone (there a backslash would
show).
"""
from __future__ import annotations

import re

__all__ = ["markdown_escape"]

#: A ``<`` that Markdown would read as the start of an HTML tag.
_TAG_START = re.compile(r"(?<!\\)<(?=[A-Za-z/!?])")


def markdown_escape(text: str) -> str:
    """``text`` with every ``<`` that could open an HTML tag backslash-escaped outside code spans,
    so that ``<T>/Tmax`` shows as written on GitHub and in the docs (idempotent)."""
    parts = re.split(r"(`+[^`]*`+)", text)
    return "".join(part if part.startswith("`") else _TAG_START.sub(r"\\<", part) for part in parts)
