"""The whole case file (:class:`CaseDocument`): which tables go together, the checks across
members, joints and clamps, and the list of every table (:data:`TABLES`)."""

from __future__ import annotations

from typing import Annotated, Optional

import numpy as np
from pydantic import Field, field_validator, model_validator

from flexwing.io.schema.aircraft import BodyTable, ControlTable, ThrustTable, check_aircraft
from flexwing.io.schema.common import NO_VALUE, Table, did_you_mean, key, problem
from flexwing.io.schema.structure import ClampTable, JointTable, MemberTable, parse_member_point
from flexwing.io.schema.tables import (AeroTable, DampingTable, FlightTable, LoadTable, SectionTable, SolverTable,
                                       StationTable, StoreTable, TipLossRowTable, WingTable, check_stations)


class CaseDocument(Table):
    """The whole case file: a ``[wing]`` (one wing clamped at its root) with ``[section]`` or
    ``[[sections]]``, or a structure of ``[[member]]`` tables with its ``[[joint]]`` and
    ``[[clamp]]`` tables."""

    title: str = key("a one-line description of the case", "")
    wing: Optional[WingTable] = key("reference line and mesh of one wing clamped at its root (or [[member]])", None)
    section: Optional[SectionTable] = key("uniform section of the [wing] (or [[sections]])", None)
    sections: Optional[Annotated[list[StationTable], Field(min_length=2)]] = key(
        "section stations along the [wing] (or [section])", None)
    member: list[MemberTable] = key("the members of a structure (instead of [wing])", [])
    joint: list[JointTable] = key("joints between members", [])
    clamp: list[ClampTable] = key("clamped points of members", [])
    body: Optional[BodyTable] = key("free flight: the structure is held by no clamp (with [[member]])", None)
    control: list[ControlTable] = key("control surfaces", [])
    thrust: list[ThrustTable] = key("thrust forces", [])
    store: list[StoreTable] = key("concentrated masses", [])
    load: list[LoadTable] = key("prescribed point loads", [])
    flight: FlightTable = Field(default_factory=FlightTable, description="free stream and gravity")
    damping: DampingTable = Field(default_factory=DampingTable, description="structural damping")
    aero: AeroTable = Field(default_factory=AeroTable, description="aerodynamics")
    solver: SolverTable = Field(default_factory=SolverTable, description="nonlinear solver options")

    _stations = field_validator("sections")(classmethod(lambda cls, v: check_stations(v)))

    @model_validator(mode="after")
    def _one_structure(self):
        if self.wing is None and not self.member:
            raise problem("is missing: give a [wing] table (one wing clamped at its root) or [[member]] tables",
                          at=("wing",))
        if self.wing is not None and self.member:
            raise problem("give [wing] (one wing clamped at its root) or [[member]] tables, not both",
                          at=("member",), value=NO_VALUE, hint="describe the wing as a [[member]] with a [[clamp]]")
        if self.wing is not None:
            if self.section is None and self.sections is None:
                raise problem("is missing: give a [section] table (uniform) or [[sections]] stations",
                              at=("section",))
            if self.section is not None and self.sections is not None:
                raise problem("give [section] or [[sections]], not both", at=("sections",), value=NO_VALUE,
                              hint="remove one of them")
            if self.body is not None:
                raise problem("a [wing] is clamped at its root: a free structure is made of [[member]] tables",
                              at=("body",), value=NO_VALUE, hint="describe the aircraft with [[member]] tables")
            for name in ("joint", "clamp"):
                if getattr(self, name):
                    raise problem(f"[[{name}]] goes with [[member]] tables: a [wing] is one member clamped at its "
                                  "root", at=(name,), value=NO_VALUE,
                                  hint="describe the structure with [[member]] tables")
            for name in ("store", "load"):
                for i, item in enumerate(getattr(self, name)):
                    if item.member is not None:
                        raise problem("a [wing] case has one member: leave `member` out", at=(name, i, "member"),
                                      value=item.member)
            check_aircraft(self, {"wing": 0}, _wing_point)
            return self
        for name in ("section", "sections"):
            if getattr(self, name) is not None:
                raise problem(f"[{name}] goes with [wing]; a member's section is [member.{name}]", at=(name,),
                              value=NO_VALUE, hint=f"move it under its [[member]] as [member.{name}]")
        _check_structure(self)
        return self


def _check_structure(doc: "CaseDocument") -> None:
    """Names unique, every reference to a member valid, joined points coincident, every member
    held by a clamp through the joints."""
    names = {}
    for i, m in enumerate(doc.member):
        if m.name in names:
            raise problem(f"is also the name of member[{names[m.name]}]", at=("member", i, "name"), value=m.name,
                          hint="member names are unique")
        names[m.name] = i

    def where(point, at):
        name, eta = parse_member_point(point)
        if name not in names:
            raise problem("names no member", at=at, value=point,
                          hint=did_you_mean(name, names) or "members: " + ", ".join(names))
        return name, eta

    def position(name, eta):
        pts = np.asarray(doc.member[names[name]].reference_line, float)
        seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        cum = np.concatenate(([0.0], np.cumsum(seg))) / seg.sum()
        return np.array([np.interp(eta, cum, pts[:, k]) for k in range(3)])

    size = max(float(np.ptp(np.asarray(m.reference_line, float), axis=0).max()) for m in doc.member) or 1.0
    links = {n: set() for n in names}
    tied = {}  # the two points of each joint, either way round -> the joint's index
    for i, j in enumerate(doc.joint):
        (na, ea), (nb, eb) = (where(p, ("joint", i, "at", k)) for k, p in enumerate(j.at))
        pair = frozenset(((na, ea), (nb, eb)))
        if pair in tied:
            raise problem(f"ties the same two points as joint[{tied[pair]}]: one joint given twice",
                          at=("joint", i, "at"), value=j.at, hint=f"remove joint[{i}] or joint[{tied[pair]}]")
        tied[pair] = i
        gap = float(np.linalg.norm(position(na, ea) - position(nb, eb)))
        if gap > 1e-6 * size:
            raise problem(f"the two points are {gap:.4g} m apart: a joint ties coincident points", at=("joint", i, "at"),
                          value=j.at, hint="move a member's reference line, or the etas, so that they meet")
        links[na].add(nb)
        links[nb].add(na)
    check_aircraft(doc, names, where)
    if not doc.clamp and doc.body is None:
        raise problem("is missing: a structure of members needs at least one [[clamp]], or a [body] table to fly "
                      "free", at=("clamp",), hint='e.g. [[clamp]] at = "' + doc.member[0].name + ':0.0"')
    held = set()
    for i, c in enumerate(doc.clamp):
        held.add(where(c.at, ("clamp", i, "at"))[0])
    if doc.body is not None:  # a free structure is one body: every member tied to the reference's
        ref = doc.body.reference or f"{doc.member[0].name}:0.0"
        held.add(where(ref, ("body", "reference"))[0])
    for name in ("store", "load"):
        for i, item in enumerate(getattr(doc, name)):
            if item.member is not None and item.member not in names:
                raise problem("names no member", at=(name, i, "member"), value=item.member,
                              hint=did_you_mean(item.member, names) or "members: " + ", ".join(names))
    todo = list(held)
    while todo:
        for other in links[todo.pop()]:
            if other not in held:
                held.add(other)
                todo.append(other)
    loose = [n for n in names if n not in held]
    if loose:
        what = "is not tied to the rest of the aircraft" if doc.body is not None else \
            "is held by no clamp, directly or through joints"
        raise problem(f"member {loose[0]!r} {what}", at=("member", names[loose[0]]),
                      value=NO_VALUE, hint="add a [[joint]] that ties it to the rest"
                      + ("" if doc.body is not None else ", or a [[clamp]]"))


def _wing_point(point, at):
    name, eta = parse_member_point(point)
    if name != "wing":
        raise problem("names no member: the member of a [wing] case is `wing`", at=at, value=point,
                      hint=f'"wing:{eta!r}"')
    return name, eta


#: every table of the file: its dotted name, how it is written, and its model
TABLES = {
    "": ("top level", CaseDocument),
    "wing": ("[wing]", WingTable),
    "section": ("[section]", SectionTable),
    "sections": ("[[sections]]", StationTable),
    "member": ("[[member]]", MemberTable),
    "member.section": ("[member.section]", SectionTable),
    "member.sections": ("[[member.sections]]", StationTable),
    "joint": ("[[joint]]", JointTable),
    "clamp": ("[[clamp]]", ClampTable),
    "body": ("[body]", BodyTable),
    "control": ("[[control]]", ControlTable),
    "thrust": ("[[thrust]]", ThrustTable),
    "store": ("[[store]]", StoreTable),
    "load": ("[[load]]", LoadTable),
    "flight": ("[flight]", FlightTable),
    "damping": ("[damping]", DampingTable),
    "aero": ("[aero]", AeroTable),
    "aero.tip_loss_table": ("[[aero.tip_loss_table]]", TipLossRowTable),
    "solver": ("[solver]", SolverTable),
}


