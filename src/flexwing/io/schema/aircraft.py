"""The tables of a whole aircraft: ``[body]`` (free flight), ``[[control]]`` surfaces and
``[[thrust]]`` forces."""

from __future__ import annotations

import math
from typing import Annotated, Optional

from pydantic import Field, field_validator

from flexwing.io.schema.common import NO_VALUE, Table, Vec3, _member_name, key, problem
from flexwing.io.schema.structure import _point

Fraction = Annotated[float, Field(ge=0, le=1)]


class BodyTable(Table):
    """``[body]``: the structure flies free (no ``[[clamp]]``): its six rigid-body motions are
    unknowns, and gravity, aerodynamics and thrust act on it; an empty table is enough."""

    reference: Optional[str] = key('the point whose attitude is the aircraft\'s, "member:eta": the structure '
                                   "is pitched by flight.root_aoa_deg about it, and trim holds its position and "
                                   "heading", None, default_text="the first member's first point",
                                   allowed_text='"member:eta", eta in [0, 1]')
    trim_control: Optional[str] = key("the control that trim deflects to balance lift and pitching moment",
                                      None, default_text='"elevator" if there is one',
                                      allowed_text="the name of a [[control]]")

    @field_validator("reference")
    @classmethod
    def _reference(cls, v):
        return v if v is None else _point(v)


class ControlTable(Table):
    """``[[control]]``: a trailing-edge control surface on a span range of a member; surfaces with
    the same name deflect together, each by its gain times the control's deflection."""

    name: str = key("the control's name (surfaces of one control share it: elevator halves, ailerons)",
                    allowed_text="letters, digits, _ and -")
    member: str = key("the member that carries it", allowed_text="the name of a [[member]] with aero = true")
    eta: Annotated[list[Fraction], Field(min_length=2, max_length=2)] = key(
        "span fractions of its inner and outer ends along the member", [0.0, 1.0], unit="span fraction",
        allowed_text="[start, end], 0 <= start < end <= 1")
    hinge: float = key("hinge line, chord fraction from the leading edge", 0.75, unit="chord fraction", gt=0, lt=1)
    cl_delta: Optional[float] = key("lift increment per radian of deflection (trailing edge down positive)",
                                    None, unit="1/rad", default_text="thin-airfoil theory")
    cm_delta: Optional[float] = key("pitching-moment increment about the aerodynamic centre per radian "
                                    "(nose-up positive; negative for a trailing-edge-down flap)", None,
                                    unit="1/rad", default_text="thin-airfoil theory")
    cd_delta: float = key("drag increment per radian of |deflection|", 0.0, unit="1/rad", ge=0)
    gain: float = key("this surface's deflection per unit deflection of the control (-1: the left aileron)",
                      1.0, allowed_text="not zero")
    deflection_deg: float = key("the control's deflection when trim or a time input does not set it", 0.0,
                                unit="deg", ge=-45, le=45)

    _name = field_validator("name", "member")(classmethod(lambda cls, v: _member_name(v)))

    @field_validator("eta")
    @classmethod
    def _range(cls, eta):
        if not eta[0] < eta[1]:
            raise problem("must run outboard: start < end", value=eta, hint="e.g. [0.75, 1.0]")
        return eta

    @field_validator("gain")
    @classmethod
    def _gain(cls, g):
        if g == 0.0:
            raise problem("is zero: the surface would never move", value=g, hint="1 or -1 for a linked pair")
        return g


class ThrustTable(Table):
    """``[[thrust]]``: a point force (a propeller, a motor); thrusts with the same name share one
    magnitude."""

    name: str = key("the thrust's name (motors of one name are trimmed together)", "thrust",
                    allowed_text="letters, digits, _ and -")
    at: str = key('where it acts, "member:eta"', allowed_text='"member:eta", eta in [0, 1]')
    direction: Vec3 = key("its direction in global axes of the undeformed structure", [-1.0, 0.0, 0.0],
                          default_text="[-1, 0, 0]: forward", allowed_text="not zero")
    follower: bool = key("true: it turns with the section it acts on; false: fixed direction", True)
    magnitude: Optional[float] = key("thrust (N); omit it to let trim find it (thrust = drag); with every "
                                     "magnitude given, trim finds the flight path angle of a climb or glide",
                                     None, unit="N", default_text="trimmed", ge=0)

    _name = field_validator("name")(classmethod(lambda cls, v: _member_name(v)))
    _at = field_validator("at")(classmethod(lambda cls, v: _point(v)))

    @field_validator("direction")
    @classmethod
    def _direction(cls, d):
        if math.hypot(*d) == 0.0:
            raise problem("is zero", value=d, hint="e.g. [-1, 0, 0], forward")
        return d


def check_aircraft(doc, names: dict[str, int], where) -> None:
    """Cross-table checks of ``[body]``, ``[[control]]`` and ``[[thrust]]`` (``names``: member name
    -> index; ``where(point, at)`` resolves a "member:eta" point or raises)."""
    from flexwing.io.schema.common import did_you_mean

    if doc.body is not None:
        if doc.clamp:
            raise problem("[body] makes the structure free: it has no [[clamp]]", at=("clamp",), value=NO_VALUE,
                          hint="remove the [[clamp]] tables, or the [body] table for a clamped structure")
        if doc.body.reference is not None:
            where(doc.body.reference, ("body", "reference"))
    for i, c in enumerate(doc.control):
        if c.member not in names:
            if doc.wing is not None:
                raise problem("names no member: the member of a [wing] case is `wing`", at=("control", i, "member"),
                              value=c.member, hint='member = "wing"')
            raise problem("names no member", at=("control", i, "member"), value=c.member,
                          hint=did_you_mean(c.member, names) or "members: " + ", ".join(names))
        if doc.wing is None and not doc.member[names[c.member]].aero:  # a [wing] always carries strips
            raise problem("is a member without strips (aero = false): a control surface needs them",
                          at=("control", i, "member"), value=c.member)
    controls = list(dict.fromkeys(c.name for c in doc.control))
    for i, t in enumerate(doc.thrust):
        where(t.at, ("thrust", i, "at"))
        if t.name in controls:
            raise problem("is also the name of a control", at=("thrust", i, "name"), value=t.name,
                          hint="controls and thrusts need different names")
    by_name: dict[str, list] = {}
    for i, t in enumerate(doc.thrust):
        by_name.setdefault(t.name, []).append((i, t))
    for name, items in by_name.items():
        given = {t.magnitude is None for _, t in items}
        if len(given) > 1:
            i = next(i for i, t in items if t.magnitude is not None)
            raise problem("thrusts of one name share one magnitude: give it on all of them or on none",
                          at=("thrust", i, "magnitude"), value=items[0][1].magnitude)
    tc = doc.body.trim_control if doc.body is not None else None
    if tc is not None and tc not in controls:
        raise problem("names no control", at=("body", "trim_control"), value=tc,
                      hint=did_you_mean(tc, controls) or ("controls: " + ", ".join(controls) if controls
                                                          else "add a [[control]] surface"))
