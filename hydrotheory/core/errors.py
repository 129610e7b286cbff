"""Errors that the command line reports as one line on stderr."""


class HydrotheoryError(Exception):
    """Base class of the errors a user can cause (bad input, bad files)."""


class ParameterError(HydrotheoryError, ValueError):
    """A parameter value outside its allowed range; the message names the field."""


class PolicyFileError(HydrotheoryError, ValueError):
    """A policy or checkpoint file that is unreadable, foreign or carries pickles."""
