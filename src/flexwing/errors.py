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


def is_number(value) -> bool:
    """A real number: an int, a float or a numpy scalar of them, not a bool, text or None."""
    import numbers

    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def finite_number(value, key: str, unit: str = "") -> float:
    """``value`` as a float if it is a finite real number (:func:`is_number`), else an
    :class:`InputError` naming ``key`` (``unit`` in the message)."""
    import math

    if not (is_number(value) and math.isfinite(value)):
        raise InputError(key, f"must be a finite number{f' ({unit})' if unit else ''}, got {value!r}", value=value)
    return float(value)


def whole_number(value, key: str, low: int = 1) -> int:
    """``value`` as an int >= ``low`` (a whole number: an int, not a bool or a float), else an
    :class:`InputError` naming ``key`` (the check of a count given as an argument)."""
    import numbers

    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < low:
        raise InputError(key, f"must be a whole number >= {low}", value=value)
    return int(value)
