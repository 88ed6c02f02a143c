"""The tables of a structure of members: ``[[member]]``, ``[[joint]]`` and ``[[clamp]]``, and
the ``"member:eta"`` points that tie them."""

from __future__ import annotations

import math
from typing import Annotated, Literal, Optional

from pydantic import Field, ValidationInfo, field_validator, model_validator

from flexwing.io.schema.common import (INERTIA_DESCRIPTION, INERTIA_MODELS, NO_VALUE, InertiaKind, Table, Vec3,
                                       _member_name, check_inertia, check_line, key, problem)
from flexwing.io.schema.tables import (SectionTable, StationTable, check_polar_file, check_stations,
                                       resolve_airfoil)


class MemberTable(Table):
    """``[[member]]``: one beam of a structure made of members (wing, tail, boom, pod, hinged tip)."""

    name: str = key("the member's name, used by joints, clamps, stores, loads and overrides "
                    "(member.NAME.section.GJ)", allowed_text="letters, digits, _ and -; unique")
    reference_line: Annotated[list[Vec3], Field(min_length=2)] = key(
        "keypoints [x, y, z] of the member's elastic axis in global axes, joined by straight segments; its "
        "first keypoint is eta = 0", unit="m", allowed_text="at least 2 points, no zero-length segment")
    elements: int = key("number of beam elements along the member", ge=1)
    aero: bool = key("true: the member carries aerodynamic strips; false: structure only (a boom, a pod)", True)
    airfoil: Optional[str] = key("airfoil of the member's strips: built-in name or polar file", None,
                                 default_text="[aero] airfoil", allowed_text="a built-in name or an existing file")
    inertia: InertiaKind = key(
        INERTIA_DESCRIPTION, "lumped", allowed_text=" | ".join(INERTIA_MODELS))
    section: Optional[SectionTable] = key("uniform section of the member (or [[member.sections]])", None)
    sections: Optional[Annotated[list[StationTable], Field(min_length=2)]] = key(
        "section stations along the member (or [member.section])", None)

    _name = field_validator("name")(classmethod(lambda cls, v: _member_name(v)))
    _line = field_validator("reference_line")(classmethod(lambda cls, v: check_line(v)))
    _stations = field_validator("sections")(classmethod(lambda cls, v: check_stations(v)))
    _inertia = field_validator("inertia", mode="before")(classmethod(lambda cls, v: check_inertia(v)))

    @field_validator("airfoil")
    @classmethod
    def _member_airfoil(cls, value, info: ValidationInfo):
        return None if value is None else check_polar_file(value, resolve_airfoil(value, info))

    @model_validator(mode="after")
    def _one_of_section_or_sections(self):
        if self.section is None and self.sections is None:
            raise problem("is missing: give a [member.section] table (uniform) or [[member.sections]] stations",
                          at=("section",))
        if self.section is not None and self.sections is not None:
            raise problem("give [member.section] or [[member.sections]], not both", at=("sections",),
                          value=NO_VALUE, hint="remove one of them")
        return self


def parse_member_point(text: str) -> tuple[str, float]:
    """``"member:eta"`` -> (member, eta); raises ValueError with what is wrong."""
    name, sep, eta = str(text).rpartition(":")
    if not sep or not name:
        raise ValueError('write "member:eta", e.g. "wing:1.0"')
    try:
        value = float(eta)
    except ValueError:
        raise ValueError(f"eta {eta!r} is not a number") from None
    if not (math.isfinite(value) and 0.0 <= value <= 1.0):
        raise ValueError(f"eta must be in [0, 1], got {eta}")
    return name, value


def _point(value):
    try:
        parse_member_point(value)
    except ValueError as exc:
        raise problem(f"is not a member point: {exc}", value=value, hint='"member:eta", eta in [0, 1]') from None
    return value


MemberPointText = Annotated[str, Field(description="member:eta")]


class JointTable(Table):
    """``[[joint]]``: ties a point of one member to a point of another (the points must coincide)."""

    at: Annotated[list[MemberPointText], Field(min_length=2, max_length=2)] = key(
        'the two points it ties, "member:eta" each', allowed_text='two "member:eta" points of different members')
    kind: Literal["rigid", "hinge"] = key("rigid: the points move as one; hinge: the rotation about `axis` is "
                                          "free (with its spring and dashpot)", "rigid",
                                          allowed_text="rigid | hinge")
    axis: Vec3 = key("hinge axis in global axes, undeformed (it turns with the first point's section)",
                     [1.0, 0.0, 0.0], allowed_text="not zero")
    stiffness: float = key("rotational spring of the hinge about its axis", 0.0, unit="N m/rad", ge=0)
    damping: float = key("rotational dashpot of the hinge about its axis", 0.0, unit="N m s/rad", ge=0)

    @field_validator("at")
    @classmethod
    def _points(cls, points):
        for i, p in enumerate(points):
            try:
                parse_member_point(p)
            except ValueError as exc:
                raise problem(f"is not a member point: {exc}", at=(i,), value=p,
                              hint='"member:eta", eta in [0, 1]') from None
        if parse_member_point(points[0])[0] == parse_member_point(points[1])[0]:
            raise problem("ties a member to itself", value=points, hint="a joint ties two different members")
        return points

    @field_validator("axis")
    @classmethod
    def _axis(cls, axis):
        if math.hypot(*axis) == 0.0:
            raise problem("is zero", value=axis, hint="give the direction of the hinge axis, e.g. [1, 0, 0]")
        return axis


class ClampTable(Table):
    """``[[clamp]]``: a point of a member fixed in space (position and rotation)."""

    at: str = key('the clamped point, "member:eta"', allowed_text='"member:eta", eta in [0, 1]')

    _at = field_validator("at")(classmethod(lambda cls, v: _point(v)))


