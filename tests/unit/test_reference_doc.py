"""docs/case-file.md is generated from the schema, is current, and documents exactly the keys the
loader accepts, with the defaults the model uses."""

from __future__ import annotations

import copy
import dataclasses
import re
from pathlib import Path

import pytest

from flexwing import model
from flexwing.io.case_file import CaseError, case_to_document, load_case, loads_case, document_to_toml
from flexwing.io.reference_doc import reference
from flexwing.io.schema import TABLES

DOC = Path(__file__).resolve().parents[2] / "docs" / "case-file.md"
ROW = re.compile(r"^\| `([^`]+)` \|", re.M)


def documented_keys() -> list[str]:
    return ROW.findall(DOC.read_text(encoding="utf-8"))


def test_committed_reference_is_current():
    assert DOC.read_text(encoding="utf-8") == reference(), (
        "docs/case-file.md is out of date: run `python -m flexwing.io.reference_doc > docs/case-file.md`")


def _written(table: str) -> str:
    """A table's dotted name with ``[]`` after every array of tables on the way (``member[].sections[]``)."""
    parts, prefix = [], ""
    for part in table.split("."):
        prefix = f"{prefix}.{part}" if prefix else part
        parts.append(part + "[]" if TABLES[prefix][0].startswith("[[") else part)
    return ".".join(parts)


def test_every_key_is_documented_once():
    keys = documented_keys()
    assert len(keys) == len(set(keys))
    accepted = set()
    for table, (written, schema) in TABLES.items():
        for name in schema.model_fields:
            if (f"{table}.{name}" if table else name) in TABLES:
                continue  # a table of its own
            accepted.add(f"{_written(table)}.{name}" if table else name)
    assert set(keys) == accepted


STRUCTURE = ("member", "joint", "clamp")


def _base(table: str = "") -> dict:
    doc = case_to_document(load_case("tang_dowell_store"))
    doc["load"] = [{"eta": 1.0}]
    if table.split(".")[0] in STRUCTURE:  # a structure of two members: the wing cut at mid-span
        wing, section = doc.pop("wing"), doc.pop("section")
        doc["member"] = [{"name": "inboard", "reference_line": [[0, 0, 0], [0, wing["span"] / 2, 0]], "elements": 4,
                          "section": dict(section)},
                         {"name": "outboard", "reference_line": [[0, wing["span"] / 2, 0], [0, wing["span"], 0]],
                          "elements": 4, "section": dict(section)}]
        doc["joint"] = [{"at": ["inboard:1.0", "outboard:0.0"]}]
        doc["clamp"] = [{"at": "inboard:0.0"}]
        doc["store"][0]["member"] = doc["load"][0]["member"] = "outboard"
    if table in ("control", "thrust"):  # a flap on the wing, a thrust at its root
        doc["control"] = [{"name": "flap", "member": "wing"}]
        doc["thrust"] = [{"name": "motor", "at": "wing:0.0"}]
    return doc


@pytest.mark.parametrize("key", documented_keys())
def test_loader_accepts_every_documented_key(key):
    """Set each documented key to an impossible value: the loader must complain about the value,
    never call the key unknown."""
    table, _, name = key.rpartition(".")
    table = table.replace("[]", "")
    doc = _base(table)
    if table == "member.sections":
        member = doc["member"][0]
        station = member.pop("section")
        member["sections"] = [{"eta": 0.0} | station, {"eta": 1.0} | station]
        target = member["sections"][0]
    elif table == "member.section":
        target = doc["member"][0]["section"]
    elif table in STRUCTURE:
        target = doc[table][0]
    elif table == "sections":
        station = doc.pop("section")
        doc["sections"] = [{"eta": 0.0} | station, {"eta": 1.0} | station]
        target = doc["sections"][0]
    elif table in ("store", "load", "control", "thrust"):
        target = doc[table][0]
    elif table == "aero.tip_loss_table":
        doc["aero"]["tip_loss_table"] = [{"eta": 0.0, "factor": 1.0}, {"eta": 1.0, "factor": 0.0}]
        target = doc["aero"]["tip_loss_table"][0]
    else:
        target = doc.setdefault(table, {}) if table else doc
    target[name] = {"not": "a value"}
    with pytest.raises(CaseError) as info:
        loads_case(document_to_toml(doc))
    problems = [p for p in info.value.problems if p.key.replace("[0]", "[]") == key]
    assert problems, str(info.value)
    assert all("unknown" not in p.message for p in problems)


@pytest.mark.parametrize("table", [t for t in TABLES if t])
def test_loader_rejects_an_undocumented_key(table):
    doc = copy.deepcopy(_base(table))
    target = doc[table][0] if isinstance(doc.get(table), list) else doc.setdefault(table, {})
    if table == "member.section":
        target = doc["member"][0]["section"]
    elif table == "member.sections":
        member = doc["member"][1]
        station = member.pop("section")
        member["sections"] = [{"eta": 0.0} | station, {"eta": 1.0} | station]
        target = member["sections"][1]
    if table == "aero.tip_loss_table":
        doc.pop(table, None)
        doc["aero"]["tip_loss_table"] = [{"eta": 0.0, "factor": 1.0}, {"eta": 1.0, "factor": 0.0}]
        target = doc["aero"]["tip_loss_table"][1]
    if table == "sections":
        doc.pop("section")
        doc["sections"] = [{"eta": 0.0, "chord": 1, "GJ": 1, "EI_flap": 1, "EI_lag": 1, "mass": 1,
                            "inertia_twist": 1}, {"eta": 1.0, "chord": 1, "GJ": 1, "EI_flap": 1, "EI_lag": 1,
                                                  "mass": 1, "inertia_twist": 1}]
        target = doc["sections"][1]
    target["not_documented"] = 1.0
    with pytest.raises(CaseError) as info:
        loads_case(document_to_toml(doc))
    assert any(p.message == "unknown key" and p.key.endswith(".not_documented") for p in info.value.problems)


_MODEL_OF = {"flight": model.Flight, "damping": model.Damping, "solver": model.Solver, "store": model.Store,
             "load": model.PointLoad, "section": model.Section, "sections": model.Section}


@pytest.mark.parametrize("table", sorted(_MODEL_OF))
def test_schema_defaults_are_the_model_defaults(table):
    schema = TABLES[table][1]
    for f in dataclasses.fields(_MODEL_OF[table]):
        if f.name not in schema.model_fields or f.default is dataclasses.MISSING:
            continue
        field = schema.model_fields[f.name]
        if field.is_required():
            continue
        default = field.default
        default = tuple(default) if isinstance(default, list) else default
        assert default == f.default, (table, f.name)


def test_aero_defaults_are_the_model_defaults():
    schema = TABLES["aero"][1].model_fields
    assert (schema["airfoil"].default, schema["model"].default) == (model.Aero().airfoil, model.Aero().model)
    for name in ("induced", "mirror", "tip_loss", "tip_loss_tau"):
        assert schema[name].default == getattr(model.Aero(), name), name
