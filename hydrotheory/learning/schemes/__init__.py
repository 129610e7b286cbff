"""The learning schemes, by name: one module each behind one interface, listed in :data:`SCHEMES`.

As in OpenSpiel, where a game or a PSRO meta-solver is a module and an entry in a dict, a scheme is
a module holding one :class:`~hydrotheory.learning.schemes.protocol.Scheme` record (``SCHEME``) and
its entry here; ``hydrotheory train``, the equal-budget comparison and the pipeline look it up by
name (:func:`scheme_named`) and never branch on which one it is.  Which scheme wrote a run folder is
what its manifest records (:func:`hydrotheory.learning.runs.recorded_scheme`), never found by
trying each reader.

The entries name the module, as Gymnasium's registry names an environment's entry point
(``"module:attr"`` strings loaded on ``make``): the command line lists the schemes in ``--help``
and refuses an unknown one without importing the compiled learning code, which is loaded when a
scheme is first looked up.

Adding a scheme: a module with its ``SCHEME`` record (options, train, stored, snapshots) and a line
in :data:`SCHEMES`, plus its test (``tests/test_scheme_registry.py`` registers a dummy one).
"""
from __future__ import annotations

import importlib

from hydrotheory.core.errors import HydrotheoryError

__all__ = ["SCHEMES", "scheme_named"]

#: Every learning scheme: its name (``--scheme``, the manifests' ``"scheme"``) -> the module holding
#: its ``SCHEME`` record, in the order the command line and the comparison list them.
SCHEMES: dict[str, str] = {
    "alternating": "hydrotheory.learning.schemes.alternating",
    "psro": "hydrotheory.learning.schemes.psro",
    "mmd": "hydrotheory.learning.schemes.mmd",
}


def scheme_named(name: str):
    """The :class:`~hydrotheory.learning.schemes.protocol.Scheme` of that name, refused in one line
    naming the known ones."""
    if not isinstance(name, str) or name not in SCHEMES:
        raise HydrotheoryError(f"unknown learning scheme {name!r}; known: {', '.join(SCHEMES)}")
    scheme = importlib.import_module(SCHEMES[name]).SCHEME
    if scheme.name != name:
        raise HydrotheoryError(f"{SCHEMES[name]}: its SCHEME is named {scheme.name!r}, registered as {name!r}")
    return scheme
