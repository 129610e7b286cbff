"""Errors that the command line reports as one line on stderr."""


class HydrotheoryError(Exception):
    """Base class of the errors a user can cause (bad input, bad files)."""

    def __str__(self) -> str:
        # the message alone, also when extra arguments ride along (and through pickling)
        return str(self.args[0]) if self.args else ""


class ParameterError(HydrotheoryError, ValueError):
    """A parameter value outside its allowed range; the message names the field."""


class PolicyFileError(HydrotheoryError, ValueError):
    """A policy or checkpoint file that is unreadable, foreign or carries pickles."""


class StorageError(HydrotheoryError):
    """A file that could not be written (disk full, read-only folder); the message names it.

    ``errno`` is the operating system's code (``errno.ENOSPC`` for a full disk).
    """

    def __init__(self, message: str, errno: int | None = None):
        super().__init__(message, errno)

    @property
    def errno(self) -> int | None:
        return self.args[1] if len(self.args) > 1 else None


class ForeignWorkError(HydrotheoryError):
    """An output location holding (finished) work of another plan, spec, scheme or parameters,
    which a command will not continue or replace unasked; the message names what differs."""
