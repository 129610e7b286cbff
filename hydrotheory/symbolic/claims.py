r"""A paper equation as printed, and the check that gives it a status.

A :class:`Claim` holds two builders returning expressions *in the same
variables*: ``printed`` encodes what the paper prints and ``derived`` what the
derivations of this package give.  :func:`judge` decides the status:

``holds``
    ``printed == derived`` (modulo ``period`` for angles);
``convention``
    not equal, but equal to one of the ``alternatives`` -- the derivation redone
    with another, equally valid, definition (e.g. an angle measured from the
    opposite direction);
``erratum``
    neither.  The claim's ``fixed`` builder (the corrected equation, encoded like
    ``printed``) must then pass the same check; its text is ``corrected``.

Nothing is typed as a status: perturb ``printed`` and the status follows.
"""
from dataclasses import dataclass, field
from typing import Any, Callable, Optional

import sympy as sp

from hydrotheory.symbolic.identities import check_equal

__all__ = ["Claim", "AuditEntry", "judge", "HOLDS", "ERRATUM", "CONVENTION"]

HOLDS, ERRATUM, CONVENTION = "holds", "erratum", "convention"


@dataclass(frozen=True)
class Claim:
    """One numbered equation (or in-text formula) of the paper, encoded as printed."""

    equation: str                      # "(A1)", "(4)", "Sec. III.A text", ...
    statement: str                     # what it states, as printed (plain text)
    printed: Callable[[], Any]         # builder: the printed expression(s)
    derived: Callable[[], Any]         # builder: the derived expression(s)
    fixed: Optional[Callable[[], Any]] = None   # builder: corrected expression(s)
    corrected: Optional[str] = None    # text of the corrected form (erratum) or the
                                       # form under the paper's own definitions (convention)
    alternatives: tuple = ()           # ((description, builder), ...) other conventions
    period: Any = None                 # e.g. 2*pi for angle identities
    note: str = ""                     # how the check is done


@dataclass(frozen=True)
class AuditEntry:
    """The verdict on a claim."""

    equation: str
    statement: str
    status: str
    corrected: Optional[str]
    method: str = ""
    note: str = ""
    extra: dict = field(default_factory=dict)

    def as_dict(self):
        """The JSON record: ``equation, status, statement, corrected``."""
        return {"equation": self.equation, "status": self.status,
                "statement": self.statement, "corrected": self.corrected}


def _auto_corrected(claim):
    derived = claim.derived()
    return "derived: " + sp.sstr(derived if not isinstance(derived, list) else tuple(derived))


def judge(claim):
    """Check a :class:`Claim` and return its :class:`AuditEntry`."""
    printed, derived = claim.printed(), claim.derived()
    verdict = check_equal(printed, derived, claim.period)
    if verdict:
        return AuditEntry(claim.equation, claim.statement, HOLDS, None, verdict.method, claim.note)
    for description, builder in claim.alternatives:
        alt = check_equal(printed, builder(), claim.period)
        if alt:
            return AuditEntry(claim.equation, claim.statement, CONVENTION,
                              claim.corrected or _auto_corrected(claim), alt.method,
                              f"{claim.note} Holds if {description}.".strip())
    corrected, fixed_ok = claim.corrected, None
    if claim.fixed is not None:
        fixed_ok = bool(check_equal(claim.fixed(), derived, claim.period))
    if corrected is None or fixed_ok is False:
        corrected = _auto_corrected(claim)
    failing = _failing_components(printed, derived, claim.period)
    return AuditEntry(claim.equation, claim.statement, ERRATUM, corrected, verdict.method,
                      claim.note, {"fixed_verified": fixed_ok, "failing_components": failing})


def _failing_components(printed, derived, period):
    """0-based indices of the components of a multi-part claim that do not hold."""
    p, d = _as_list(printed), _as_list(derived)
    if len(p) != len(d):
        return None
    return [i for i, (a, b) in enumerate(zip(p, d)) if not check_equal(a, b, period)]


def _as_list(x):
    return list(sp.flatten(list(x))) if isinstance(x, (list, tuple, sp.MatrixBase)) else [x]
