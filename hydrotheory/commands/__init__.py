"""Subcommands of the ``hydrotheory`` command line (see :mod:`hydrotheory.cli`)."""
