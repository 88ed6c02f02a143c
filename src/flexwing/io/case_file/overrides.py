"""Dotted overrides (``--set store.0.eta=0.5``, ``member.outboard.section.GJ``): one key of the
document changed, with the table it lives in created where needed."""

from __future__ import annotations

import re

from flexwing.errors import InputError
from flexwing.io.schema import did_you_mean
from flexwing.io.case_file.convert import WING
from flexwing.io.case_file.messages import _dotted


_ALTERNATIVES = {("wing", "reference_line"): ("wing", "span"), ("sections",): ("section",), ("section",): ("sections",)}


def _split_key(key: str) -> list:
    parts = []
    for piece in re.sub(r"\[(\d+)\]", r".\1", key).split("."):
        if not piece:
            raise InputError(key, "is not a dotted key", hint='e.g. "store.0.eta" or "section.GJ"')
        parts.append(int(piece) if piece.isdigit() else piece)
    return parts


def _assign(doc: dict, parts: list, value, key: str) -> None:
    if parts[0] == "member" and "wing" in doc and len(parts) > 2 and parts[1] in (WING, 0):
        # the one member of a [wing] case: member.wing.elements is wing.elements, member.wing.section.GJ section.GJ
        rest = parts[2:]
        parts = (["wing"] + rest) if rest[0] in ("elements", "reference_line") else rest
    elif parts[0] in ("wing", "section", "sections") and "member" in doc:
        raise InputError(key, "the case is a structure of [[member]] tables, not one [wing]",
                         hint=f"give member.NAME.{'.'.join(map(str, parts[1:] if parts[0] == 'wing' else parts))}")
    if parts[0] == "section" and "sections" in doc and len(parts) > 1:
        raise InputError(key, f"the case has {len(doc['sections'])} [[sections]] stations, not one [section]",
                         hint=f"give sections.<i>.{'.'.join(map(str, parts[1:]))}")
    if parts[:2] == ["wing", "span"] and "span" not in doc["wing"]:
        raise InputError(key, "the case's wing is not straight: it has a reference_line",
                         hint="override wing.reference_line instead")
    other = _ALTERNATIVES.get(tuple(parts))
    if other is not None:
        holder = doc[other[0]] if len(other) == 2 else doc
        holder.pop(other[-1], None)
    node = doc
    for depth, part in enumerate(parts):
        where, last = _dotted(parts[:depth]) or "the case", depth == len(parts) - 1
        if isinstance(node, list):
            if isinstance(part, str) and all(isinstance(x, dict) and "name" in x for x in node):
                found = [i for i, x in enumerate(node) if x["name"] == part]
                if not found:
                    names = [x["name"] for x in node]
                    raise InputError(key, f"{where} has no entry named {part!r}",
                                     hint=did_you_mean(part, names) or "names: " + ", ".join(names))
                part = found[0]
            elif isinstance(part, str) and part.startswith("-") and part[1:].isdigit():
                raise InputError(key, f"{where} has no entry {part}: entries count from 0", value=part,
                                 hint=f"0 to {len(node) - 1}" if node else f"{where} is empty")
            elif not isinstance(part, int):
                raise InputError(key, f"{where} is a list: give an index", hint=f"e.g. {where}.0.{part}")
            if not 0 <= part < len(node):
                raise InputError(key, f"{where} has {len(node)} entries" + (f" (0 to {len(node) - 1})" if node else ""))
        elif isinstance(node, dict):
            if isinstance(part, int):
                raise InputError(key, f"{where} is a table, not a list")
            if not last:
                if part in ("section", "sections") and depth + 1 < len(parts):
                    other_name = "sections" if part == "section" else "section"
                    if part == "section" and other_name in node and depth > 0:
                        raise InputError(key, f"{where} has [[sections]] stations, not one section",
                                         hint=f"give {where}.sections.<i>.{'.'.join(map(str, parts[depth + 1:]))}")
                node.setdefault(part, {})
            elif depth > 0 and part in ("section", "sections"):
                node.pop("sections" if part == "section" else "section", None)
        else:
            raise InputError(key, f"{where} is a value, not a table")
        if last:
            node[part] = value
        else:
            node = node[part]


