"""The project's error types: what the command line turns into one line and an exit status."""

from __future__ import annotations

__all__ = ["HorizonError", "RunFailedError", "UserInputError"]


class HorizonError(Exception):
    """Base class. ``exit_status`` is what ``horizon`` exits with."""

    exit_status = 1


class UserInputError(HorizonError, ValueError):
    """Bad input from the user: a file, a field or a value (exit status 2)."""

    exit_status = 2


class RunFailedError(HorizonError, RuntimeError):
    """A run that started but failed: divergence, a failed trim, an I/O error (exit status 1)."""

    exit_status = 1
