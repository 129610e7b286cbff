"""The argument parser of each command, and the checks that need only the argument values.

A module here imports the standard library, :mod:`hydrotheory.core.errors` and plain constant
modules alone (never numpy, numba or the physics), so that ``hydrotheory --help``, every
``hydrotheory COMMAND --help`` and a refused argument answer at once; the command's work lives
in :mod:`hydrotheory.commands` under the same name and is imported only to run it.  Each
module defines ``register(subparsers) -> parser`` and ``check(args)``.
"""
