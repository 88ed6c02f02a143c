"""Exceptions that carry a message for the user.

``InputError`` is raised for invalid input (exit code 2 on the command line);
``ConvergenceError`` when a solver stops short of a solution (exit code 3) and
carries where it got to.  Solvers normally report non-convergence as data on
their result; the command line turns that into ``ConvergenceError``.
"""

from __future__ import annotations


class FlexwingError(Exception):
    """Base class of the errors flexwing reports to a user."""

    exit_code = 1


class InputError(FlexwingError, ValueError):
    """Invalid input: names the key (or file and line), the value and what is allowed."""

    exit_code = 2

    def __init__(self, key: str, message: str, *, value=None, hint: str | None = None):
        self.key = key
        self.message = message
        self.value = value
        self.hint = hint
        text = f"{key}: {message}"
        if hint:
            text += f" ({hint})"
        super().__init__(text)


class ConvergenceError(FlexwingError, RuntimeError):
    """A solver did not converge; the message says how far it got and the likely cause."""

    exit_code = 3

    def __init__(self, message: str, *, result=None):
        self.result = result
        super().__init__(message)


def whole_number(value, key: str, low: int = 1) -> int:
    """``value`` as an int >= ``low`` (a whole number: an int, not a bool or a float), else an
    :class:`InputError` naming ``key`` (the check of a count given as an argument)."""
    import numbers

    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < low:
        raise InputError(key, f"must be a whole number >= {low}", value=value)
    return int(value)
