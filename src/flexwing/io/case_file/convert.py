"""The validated document to the :mod:`flexwing.model` dataclasses and back (a ``[wing]`` file
becomes one member ``wing`` clamped at its root; such a case is written back as ``[wing]``)."""

from __future__ import annotations

from dataclasses import fields

from pydantic import BaseModel

from flexwing.io.schema import (TABLES, CaseDocument, parse_member_point)
from flexwing.model import (Aero, Case, Clamp, Damping, Flight, Joint, JointKind, Member, MemberPoint, PointLoad,
                            Section, Solver, Store)


_AERO_CONSTANTS = ("A1", "A2", "b1", "b2", "tau_p", "tau_f", "pitch_rate_moment")


def _tupled(x):
    return tuple(_tupled(v) for v in x) if isinstance(x, list) else x


def _plain(x):
    """Lists for tuples, Python scalars for numpy scalars and arrays."""
    if hasattr(x, "tolist") and not isinstance(x, (str, bytes)):
        x = x.tolist()
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, dict):
        return {k: _plain(v) for k, v in x.items()}
    return x


def _make(cls, table: BaseModel, **overrides):
    values = {f.name: _tupled(getattr(table, f.name)) for f in fields(cls) if f.name in type(table).model_fields}
    return cls(**(values | overrides))


def _sections(table) -> tuple[Section, ...]:
    return (_make(Section, table.section),) if table.section is not None else tuple(
        _make(Section, st) for st in table.sections)


def _member_point(text: str) -> MemberPoint:
    return MemberPoint(*parse_member_point(text))


#: the name of the one member of a ``[wing]`` case
WING = "wing"


def _to_case(doc: CaseDocument, source: str) -> Case:
    if doc.wing is not None:
        w = doc.wing
        line = ((0.0, 0.0, 0.0), (0.0, w.span, 0.0)) if w.span is not None else _tupled(w.reference_line)
        members = (Member(WING, reference_line=line, elements=w.elements, sections=_sections(doc),
                          inertia=w.inertia),)
        joints, clamps = (), (Clamp(MemberPoint(WING, 0.0)),)
    else:
        members = tuple(Member(m.name, reference_line=_tupled(m.reference_line), elements=m.elements,
                               sections=_sections(m), aero=m.aero, airfoil=m.airfoil, inertia=m.inertia)
                        for m in doc.member)
        joints = tuple(Joint(_member_point(j.at[0]), _member_point(j.at[1]), kind=JointKind(j.kind),
                             axis=tuple(j.axis), stiffness=j.stiffness, damping=j.damping) for j in doc.joint)
        clamps = tuple(Clamp(_member_point(c.at)) for c in doc.clamp)
    a = doc.aero
    constants = tuple(sorted((n, getattr(a, n)) for n in _AERO_CONSTANTS if getattr(a, n) is not None))
    return Case(
        members=members, joints=joints, clamps=clamps,
        title=doc.title,
        stores=tuple(_make(Store, s) for s in doc.store),
        loads=tuple(_make(PointLoad, ld) for ld in doc.load),
        flight=_make(Flight, doc.flight),
        damping=_make(Damping, doc.damping),
        aero=Aero(airfoil=a.airfoil, model=a.model, constants=constants, apparent_mass=a.apparent_mass,
                  induced=a.induced, mirror=a.mirror, tip_loss=a.tip_loss, tip_loss_tau=a.tip_loss_tau,
                  tip_loss_table=tuple((r.eta, r.factor) for r in a.tip_loss_table)),
        solver=_make(Solver, doc.solver),
        source=source,
        **_aircraft(doc),
    )


def _aircraft(doc: CaseDocument) -> dict:
    """The [body], [[control]] and [[thrust]] tables as the model's dataclasses."""
    from flexwing.model import Body, Control, Thrust

    out = {}
    if doc.body is not None:
        ref = doc.body.reference
        out["body"] = Body(reference=None if ref is None else _member_point(ref), trim_control=doc.body.trim_control)
    if doc.control:
        out["controls"] = tuple(Control(c.name, c.member, eta=tuple(c.eta), hinge=c.hinge, cl_delta=c.cl_delta,
                                        cm_delta=c.cm_delta, cd_delta=c.cd_delta, gain=c.gain,
                                        deflection_deg=c.deflection_deg) for c in doc.control)
    if doc.thrust:
        out["thrusts"] = tuple(Thrust(t.name, _member_point(t.at), direction=tuple(t.direction), follower=t.follower,
                                      magnitude=t.magnitude) for t in doc.thrust)
    return out


def _table(obj, model: type[BaseModel]) -> dict:
    """A dataclass as the keys of its table, in the order of the schema, without unset options."""
    values = {f.name: getattr(obj, f.name) for f in fields(obj)}
    return {k: _plain(values[k]) for k in model.model_fields if values.get(k) is not None}


def _written_as_wing(case: Case) -> bool:
    """Whether the case is what a ``[wing]`` table describes (and is written so): one member
    ``wing`` clamped at its root, with strips of the case's airfoil; a ``[wing]`` may carry
    ``[[control]]`` surfaces and ``[[thrust]]`` forces (:attr:`Case.is_single_wing` says no to them)."""
    m = case.members[0]
    one_clamped = (len(case.members) == 1 and not case.joints and len(case.clamps) == 1 and case.body is None
                   and case.clamps[0].at == MemberPoint(m.name, 0.0))
    return one_clamped and m.name == WING and m.aero and m.airfoil is None


def _section_keys(holder: dict, sections, prefix: str = "") -> None:
    if len(sections) == 1:
        holder["section"] = _table(sections[0], TABLES[prefix + "section"][1])
    else:
        holder["sections"] = [_table(st, TABLES[prefix + "sections"][1]) for st in sections]


def _three_dimensional(aero: Aero) -> dict:
    """The ``[aero]`` keys of the strips' three-dimensional corrections that differ from the defaults."""
    out: dict = {}
    if aero.induced != "none":
        out["induced"] = aero.induced
    if not aero.mirror:
        out["mirror"] = False
    if aero.tip_loss != "none":
        out["tip_loss"] = aero.tip_loss
    if aero.tip_loss_tau is not None:
        out["tip_loss_tau"] = float(aero.tip_loss_tau)
    if aero.tip_loss_table:
        out["tip_loss_table"] = [{"eta": float(e), "factor": float(f)} for e, f in aero.tip_loss_table]
    return out


def case_to_document(case: Case) -> dict:
    """The case as the nested dict of its TOML file (the inverse of validation)."""
    doc: dict = {"title": case.title}
    if _written_as_wing(case):
        wing = case.members[0]
        line = [list(p) for p in wing.reference_line]
        straight = len(line) == 2 and line[0] == [0, 0, 0] and line[1][0] == 0 and line[1][2] == 0 and line[1][1] > 0
        doc["wing"] = ({"span": line[1][1]} if straight else {"reference_line": line}) | {"elements": wing.elements}
        if wing.inertia != "lumped":
            doc["wing"]["inertia"] = wing.inertia
        _section_keys(doc, wing.sections)
    else:
        doc["member"] = []
        for m in case.members:
            entry = {"name": m.name, "reference_line": [list(p) for p in m.reference_line], "elements": m.elements,
                     "aero": m.aero}
            if m.airfoil is not None:
                entry["airfoil"] = m.airfoil
            if m.inertia != "lumped":
                entry["inertia"] = m.inertia
            _section_keys(entry, m.sections, "member.")
            doc["member"].append(entry)
        if case.joints:
            doc["joint"] = [{"at": [str(j.a), str(j.b)], "kind": j.kind.value, "axis": list(j.axis),
                             "stiffness": j.stiffness, "damping": j.damping} for j in case.joints]
        if case.clamps:
            doc["clamp"] = [{"at": str(c.at)} for c in case.clamps]
    if case.body is not None:
        doc["body"] = {k: v for k, v in (("reference", None if case.body.reference is None else str(case.body.reference)),
                                         ("trim_control", case.body.trim_control)) if v is not None}
    if case.controls:
        doc["control"] = [{k: v for k, v in (("name", c.name), ("member", c.member), ("eta", list(c.eta)),
                                             ("hinge", c.hinge), ("cl_delta", c.cl_delta), ("cm_delta", c.cm_delta),
                                             ("cd_delta", c.cd_delta), ("gain", c.gain),
                                             ("deflection_deg", c.deflection_deg)) if v is not None}
                          for c in case.controls]
    if case.thrusts:
        doc["thrust"] = [{k: v for k, v in (("name", t.name), ("at", str(t.at)), ("direction", list(t.direction)),
                                            ("follower", t.follower), ("magnitude", t.magnitude)) if v is not None}
                         for t in case.thrusts]
    for name, items in (("store", case.stores), ("load", case.loads)):
        if items:
            doc[name] = [_table(x, TABLES[name][1]) for x in items]
    for store in doc.get("store", []):  # the keys of full inertia only where they say something
        if not any(store.get("inertia_products", ())):
            store.pop("inertia_products", None)
        if "offset_xyz" in store:
            store.pop("offset", None)
    for name in ("flight", "damping"):
        doc[name] = _table(getattr(case, name), TABLES[name][1])
    if list(doc["flight"].get("gravity_direction", ())) == [0.0, 0.0, -1.0]:
        doc["flight"].pop("gravity_direction")
    if doc["flight"].get("path_angle_deg") == 0.0:
        doc["flight"].pop("path_angle_deg")
    doc["aero"] = {"airfoil": case.aero.airfoil, "model": case.aero.model} | dict(case.aero.constants)
    if case.aero.apparent_mass:
        doc["aero"]["apparent_mass"] = True
    doc["aero"] |= _three_dimensional(case.aero)
    doc["solver"] = _table(case.solver, TABLES["solver"][1])
    return doc


