"""Dotted overrides (``--set store.0.eta=0.5``, ``member.outboard.section.GJ``): one key of the
document changed, with the table it lives in created where needed.  An entry of an array of
tables with names (members, controls, thrusts) may be named instead of indexed; a name that
several entries share (both ailerons, the motors of one name) changes every one of them."""

from __future__ import annotations

import copy
import re

from flexwing.errors import InputError
from flexwing.io.schema import TABLES, did_you_mean
from flexwing.io.case_file.convert import WING
from flexwing.io.case_file.messages import _dotted


_ALTERNATIVES = {("wing", "reference_line"): ("wing", "span"), ("sections",): ("section",), ("section",): ("sections",)}


#: the keys of a [[member]] that the one member of a [wing] case does not have: why, and what instead
_NOT_WING = {"airfoil": ("its strips have the case's airfoil", "give aero.airfoil, or sections.<i>.airfoil"),
             "aero": ("a [wing] always carries strips", None),
             "name": ("it is `wing`", None)}


def _split_key(key: str) -> list:
    parts = []
    for piece in re.sub(r"\[(\d+)\]", r".\1", key).split("."):
        if not piece:
            raise InputError(key, "is not a dotted key", hint='e.g. "store.0.eta" or "section.GJ"')
        parts.append(int(piece) if piece.isdigit() else piece)
    return parts


def _assign(doc: dict, parts: list, value, key: str) -> None:
    """Set the value at ``parts`` (the split ``key``) of ``doc``.  An entry of an array of tables
    may be named by its ``name`` instead of its index (``control.aileron.cl_delta``): the key then
    sets every entry of that name (both ailerons, every motor of a name)."""
    if parts[0] == "member" and "wing" in doc and len(parts) > 2 and parts[1] in (WING, 0):
        # the one member of a [wing] case: member.wing.elements is wing.elements, member.wing.section.GJ section.GJ
        rest = parts[2:]
        if rest[0] in _NOT_WING:
            raise InputError(key, f"the member of a [wing] case has no key `{rest[0]}`: {_NOT_WING[rest[0]][0]}",
                             hint=_NOT_WING[rest[0]][1])
        parts = (["wing"] + rest) if rest[0] in ("elements", "reference_line", "span", "inertia") else rest
    elif parts[0] in ("wing", "section", "sections") and "member" in doc:
        raise InputError(key, "the case is a structure of [[member]] tables, not one [wing]",
                         hint=f"give member.NAME.{'.'.join(map(str, parts[1:] if parts[0] == 'wing' else parts))}")
    if parts[0] == "section" and "sections" in doc and len(parts) > 1:
        raise InputError(key, f"the case has {len(doc['sections'])} [[sections]] stations, not one [section]",
                         hint=f"give sections.<i>.{'.'.join(map(str, parts[1:]))}")
    if parts[:2] == ["wing", "span"] and "span" not in doc["wing"]:
        raise InputError(key, "the case's wing is not straight: it has a reference_line",
                         hint="override wing.reference_line instead")
    targets = _targets(doc, parts, key, parts)
    other = _ALTERNATIVES.get(tuple(parts))
    if other is not None:
        holder = doc[other[0]] if len(other) == 2 else doc
        holder.pop(other[-1], None)
    for n, target in enumerate(targets):
        _set(doc, target, value if n == 0 else copy.deepcopy(value), key, parts)


def _targets(doc: dict, parts: list, key: str, shown: list) -> list[list]:
    """The paths the key sets: ``parts`` with each entry named by its name replaced by its index,
    one path for every entry of that name (checked against ``doc``, which is not changed;
    ``shown``: the parts as the user gave them, for the messages)."""
    node = doc
    for depth, part in enumerate(parts):
        where = _dotted(shown[:depth]) or "the case"
        if isinstance(node, list):
            if isinstance(part, str) and part.startswith("-") and part[1:].isdigit():
                raise InputError(key, f"{where} has no entry {part}: entries count from 0", value=part,
                                 hint=f"0 to {len(node) - 1}" if node else f"{where} is empty")
            if isinstance(part, str) and node and all(isinstance(x, dict) and "name" in x for x in node):
                found = [i for i, x in enumerate(node) if x["name"] == part]
                if not found:
                    names = list(dict.fromkeys(x["name"] for x in node))
                    raise InputError(key, f"{where} has no entry named {part!r}",
                                     hint=did_you_mean(part, names) or "names: " + ", ".join(names))
                return [path for i in found for path in _targets(doc, parts[:depth] + [i] + parts[depth + 1:], key,
                                                                  shown)]
            if not isinstance(part, int):
                unnamed = " of tables without names" if node and all(isinstance(x, dict) for x in node) else ""
                example = ".".join(map(str, shown[:depth] + [0] + shown[depth + 1:]))
                raise InputError(key, f"{where} is a list{unnamed}: give an index", hint=f"e.g. {example}")
            if not 0 <= part < len(node):
                raise InputError(key, f"{where} has {len(node)} entries" + (f" (0 to {len(node) - 1})" if node else ""))
            node = node[part]
        elif isinstance(node, dict):
            if isinstance(part, int):
                raise InputError(key, f"{where} is a table, not a list")
            if depth + 1 < len(parts) and part not in node and (
                    isinstance(parts[depth + 1], int) or _array_of_tables(parts[:depth + 1])):
                _no_list(doc, node, parts, shown, depth, key)
            node = node.get(part, {})  # a missing table is created (an unknown key is reported by validation)
        else:
            raise InputError(key, f"{where} is a value, not a table")
    return [parts]


def _array_of_tables(parts: list) -> bool:
    """Whether the key ``parts`` is an array of tables (``store``, ``member.sections``)."""
    return TABLES.get(".".join(p for p in parts if isinstance(p, str)), ("",))[0].startswith("[[")


def _no_list(doc: dict, node: dict, parts: list, shown: list, depth: int, key: str) -> None:
    """Raise for ``parts[depth]``, followed by an index, missing from ``node``: a uniform section
    where stations are named, or an array of tables the case does not have."""
    part = parts[depth]
    rest = ".".join(map(str, shown[depth + 2:] if isinstance(parts[depth + 1], int) else shown[depth + 1:]))
    where = _dotted(shown[:depth])
    prefix = where + "." if where else ""
    table = ".".join(p for p in parts[:depth + 1] if isinstance(p, str))
    written = TABLES.get(table, ("",))[0]
    if part == "sections" and "section" in node:
        one = TABLES.get(table[:-1], ("[section]",))[0]
        raise InputError(key, f"{where or 'the case'} has one {one} (a uniform section), not {written} stations",
                         hint=f"give {prefix}section.{rest}" if rest else
                         f"give all the stations: {prefix}sections = [{{eta = 0.0, ...}}, {{eta = 1.0, ...}}]")
    if table == "member" and "wing" in doc:
        raise InputError(key, "the case is one [wing] (the member `wing`), not [[member]] tables",
                         hint=f"give member.wing.{rest}" if rest else None)
    if written.startswith("[["):
        raise InputError(key, f"{where or 'the case'} has no {written} entries",
                         hint=f"add a {written} table to the case file")
    raise InputError(key, f"{where or 'the case'} has no list `{part}`")


def _set(doc: dict, parts: list, value, key: str, shown: list) -> None:
    """Set the value at ``parts`` (indices only, checked by :func:`_targets`), creating the tables
    on the way."""
    node = doc
    for depth, part in enumerate(parts):
        where, last = _dotted(shown[:depth]) or "the case", depth == len(parts) - 1
        if isinstance(node, dict) and not last:
            if part == "section" and depth + 1 < len(parts) and "sections" in node and depth > 0:
                raise InputError(key, f"{where} has [[sections]] stations, not one section",
                                 hint=f"give {where}.sections.<i>.{'.'.join(map(str, shown[depth + 1:]))}")
            node.setdefault(part, {})
        elif isinstance(node, dict) and depth > 0 and part in ("section", "sections"):
            node.pop("sections" if part == "section" else "section", None)
        elif not isinstance(node, (dict, list)):
            raise InputError(key, f"{where} is a value, not a table")
        if last:
            node[part] = value
        else:
            node = node[part]
