"""The one emitter of compiled kernels generated from derivations.

A generated kernel module (today :mod:`hydrotheory.physics.wall_images` and
:mod:`hydrotheory.physics.arena_images`) is a docstring, an import of the math it needs, one
``@jit`` function whose body is the common subexpressions (``sympy.cse``) of the derived
expressions, and the return of the reduced expressions.  Each derivation describes its kernel in
a :class:`KernelSpec`; :func:`kernel_source` writes it, and the tests compare the file on disk with
what the derivation generates.  One emitter, so that a new generated kernel (a flow model's
images) is a spec, not a copy of the writer.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

__all__ = ["KernelSpec", "kernel_source"]


@dataclass(frozen=True)
class KernelSpec:
    """A generated kernel: the module's ``doc`` (its docstring's text), the ``imports`` line of the
    math it uses, the function's ``name``, ``signature`` (its parameters as written) and ``summary``
    (its docstring), the derived ``exprs``; ``preamble`` lines before the subexpressions,
    ``outputs`` names bound to the reduced expressions (then ``returns`` is the return line) or,
    without them, a tuple of the reduced expressions returned."""

    doc: str
    imports: str
    name: str
    signature: str
    summary: str
    exprs: list
    preamble: tuple = ()
    outputs: tuple = ()
    returns: str = ""


def _code(expr) -> str:
    return sp.pycode(expr, fully_qualified_modules=False)


def kernel_source(spec: KernelSpec) -> str:
    """The source of the module of ``spec``."""
    reps, reduced = sp.cse(spec.exprs, symbols=sp.numbered_symbols("t"))
    body = list(spec.preamble) + [f"    {sym} = {_code(val)}" for sym, val in reps]
    if spec.outputs:
        body += [f"    {name} = {_code(e)}" for name, e in zip(spec.outputs, reduced)]
        body.append(spec.returns)
    else:
        body.append("    return (" + ", ".join(_code(e) for e in reduced) + ")")
    return (f'"""{spec.doc}"""\n{spec.imports}\n\nfrom hydrotheory.core.jit import jit\n\n__all__ = ["{spec.name}"]\n\n\n'
            f'@jit\ndef {spec.name}({spec.signature}):\n    """{spec.summary}"""\n' + "\n".join(body) + "\n")
