"""The parts every table of the schema is made of: :func:`key`, :func:`problem`, the strict
:class:`Table` base, vector and range types, member names, and the helpers that read a field's
declared constraints (the reference and the messages use them)."""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal, Union, get_args, get_origin

import annotated_types as at

from pydantic import BaseModel, ConfigDict, Field
from pydantic_core import PydanticCustomError


#: airfoils known by name (``[aero] airfoil``); anything else must be a polar file
BUILTIN_AIRFOILS = ("naca0012", "naca0012_re5e6", "naca0018", "naca6315", "flat_plate")
#: aerodynamic models (``[aero] model``)
AERO_MODELS = ("riso", "wagner", "quasi-steady", "steady")
#: how a member's elements carry their inertia (``[wing] inertia``, ``[[member]] inertia``)
INERTIA_MODELS = ("lumped", "lumped-corrected", "consistent", "cubic")
#: the type of an ``inertia`` key: one of :data:`INERTIA_MODELS`
InertiaKind = Literal[INERTIA_MODELS]
INERTIA_DESCRIPTION = (
    "inertia of the beam elements: lumped (each half element a rigid body at its node), lumped-corrected (the same "
    "bodies with the end correction of the trapezoidal rule: their centre of mass a sixth of the element from the "
    "node; bending frequencies converge as h^4 instead of h^2, at the same cost), consistent (the velocity "
    "of the centre-of-mass line interpolated linearly between the nodes) or cubic (the reference line by cubic "
    "Hermite polynomials of its nodal positions and tangents, the offset linearly); the section rotary inertia "
    "about the centre of mass stays at the nodes; see docs/theory.md for accuracy and cost")


def check_inertia(value):
    """``inertia``: one of :data:`INERTIA_MODELS`."""
    if isinstance(value, str) and value not in INERTIA_MODELS:
        raise problem("must be one of " + ", ".join(INERTIA_MODELS), value=value,
                      hint=did_you_mean(value, INERTIA_MODELS) or " | ".join(INERTIA_MODELS))
    return value


#: Jones' approximation of the Wagner function, the default indicial constants
WAGNER_A1, WAGNER_A2 = 0.165, 0.335


NO_VALUE = object()  # a problem that has no offending value (a missing key)


def problem(message: str, *, at: tuple = (), value: Any = NO_VALUE, hint: str | None = None) -> PydanticCustomError:
    """An error for a validator to raise.  ``at`` continues the location below the
    validated key (``at=(2, "eta")`` on ``sections`` means ``sections[2].eta``)."""
    return PydanticCustomError("case", "{message}", {"message": message, "at": tuple(at), "value": value, "hint": hint})


def key(description: str, default: Any = ..., *, unit: str = "", default_text: str | None = None,
        allowed_text: str | None = None, **constraints) -> Any:
    """A case-file key: pydantic ``Field`` with the unit and notes the reference shows."""
    extra = {"unit": unit}
    if default_text is not None:
        extra["default_text"] = default_text
    if allowed_text is not None:
        extra["allowed_text"] = allowed_text
    return Field(default, description=description, json_schema_extra=extra, **constraints)


class Table(BaseModel):
    """A table of the case file: unknown keys, wrong types and non-finite numbers are errors."""

    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, frozen=True)


Vec2 = Annotated[list[float], Field(min_length=2, max_length=2)]
Vec3 = Annotated[list[float], Field(min_length=3, max_length=3)]
Fraction = Annotated[float, Field(ge=0, le=1)]
NonNegative = Annotated[float, Field(ge=0)]
Row6 = Annotated[list[float], Field(min_length=6, max_length=6)]


MEMBER_NAME = r"[A-Za-z_][A-Za-z0-9_-]*"


def _member_name(value):
    import re

    if not re.fullmatch(MEMBER_NAME, value):
        raise problem("is not a member name: letters, digits, _ and -, starting with a letter or _", value=value)
    return value


def check_line(points):
    """A reference line: no two consecutive keypoints at the same place."""
    if points is None:
        return points
    size = max(abs(x) for p in points for x in p) or 1.0  # scaled, so that no length overflows
    lengths = [math.dist([x / size for x in a], [x / size for x in b]) for a, b in zip(points[:-1], points[1:])]
    longest = max(lengths)
    for i, length in enumerate(lengths):
        if length <= 1e-9 * longest or length == 0.0:
            raise problem(f"keypoints {i} and {i + 1} coincide (segment of zero length)", at=(i + 1,),
                          value=points[i + 1], hint="remove the repeated point")
    return points


def unwrap(ann):
    """(bare type, constraint metadata) of an annotation: strips Optional and Annotated."""
    meta = []
    while True:
        origin = get_origin(ann)
        if origin is Annotated:
            ann, *extra = get_args(ann)
            for m in extra:
                meta.extend(getattr(m, "metadata", [m]))
        elif origin is Union:
            ann = next(a for a in get_args(ann) if a is not type(None))
        else:
            return ann, meta


def range_text(meta) -> str:
    """The range the annotated-types constraints in ``meta`` allow: "> 0", "in [0, 1)"."""
    lo = hi = None
    for m in meta:
        if isinstance(m, at.Gt):
            lo = ("(", m.gt)
        elif isinstance(m, at.Ge):
            lo = ("[", m.ge)
        elif isinstance(m, at.Lt):
            hi = (")", m.lt)
        elif isinstance(m, at.Le):
            hi = ("]", m.le)
    if lo and hi:
        return f"in {lo[0]}{lo[1]:g}, {hi[1]:g}{hi[0]}"
    if lo:
        return f"{'>' if lo[0] == '(' else '>='} {lo[1]:g}"
    if hi:
        return f"{'<' if hi[0] == ')' else '<='} {hi[1]:g}"
    return ""


def lengths(meta) -> tuple[int | None, int | None]:
    """(min_length, max_length) of the constraints in ``meta``."""
    lo = next((m.min_length for m in meta if isinstance(m, at.MinLen)), None)
    hi = next((m.max_length for m in meta if isinstance(m, at.MaxLen)), None)
    return lo, hi


def did_you_mean(word: str, choices) -> str | None:
    """``"did you mean `x`?"`` for the closest of ``choices`` (case-insensitive), or None."""
    import difflib

    if not isinstance(word, str):
        return None
    lowered = {c.lower(): c for c in choices}
    close = difflib.get_close_matches(word.lower(), list(lowered), n=1, cutoff=0.6)
    return f"did you mean `{lowered[close[0]]}`?" if close else None


