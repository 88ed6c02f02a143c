"""Validation errors turned into problems a user can act on: the dotted key, its line in the
file, the value, what is allowed and, where it helps, a likely fix (a misspelt key, a key of
another table, a number written as a string)."""

from __future__ import annotations

import datetime
import re
from dataclasses import dataclass
from typing import Any, Literal, get_args, get_origin

from pydantic import BaseModel

from flexwing.io.schema import (NO_VALUE, TABLES, CaseDocument, did_you_mean, lengths, range_text,
                                unwrap)
from flexwing.io.case_file.toml_writer import _is_table_array, _show


MAX_SHOWN = 12  # problems listed in one message (the rest are counted)


@dataclass(frozen=True)
class Problem:
    key: str  # dotted key, list indices in brackets: "store[1].eta"
    message: str  # what is wrong and what is allowed
    value: Any = NO_VALUE
    hint: str | None = None
    line: int | None = None

    def __str__(self) -> str:
        shown = self.value is not NO_VALUE and not isinstance(self.value, dict) and not _is_table_array(self.value)
        text = f"{self.key} = {_show(self.value)}" if shown else self.key
        text += f": {self.message}"
        return text + (f" ({self.hint})" if self.hint else "")


def _format(problems: tuple[Problem, ...], name: str) -> str:
    def where(p):
        return f"line {p.line}: " if p.line else ""

    if len(problems) == 1:
        p = problems[0]
        return f"{name}, {where(p)}{p}" if p.line else f"{name}: {p}"
    lines = [f"{name}: {len(problems)} problems"]
    lines += [f"  {where(p)}{p}" for p in problems[:MAX_SHOWN]]
    if len(problems) > MAX_SHOWN:
        lines.append(f"  ... and {len(problems) - MAX_SHOWN} more")
    return "\n".join(lines)


def _merge_misspelt(problems: list[Problem]) -> list[Problem]:
    """Drop "is missing" for a key whose misspelling is reported as unknown ("did you mean")."""
    meant = {p.key.rsplit(".", 1)[0] + "." + p.hint.split("`")[1] for p in problems
             if p.message == "unknown key" and p.hint and p.hint.startswith("did you mean")}
    return [p for p in problems if not (p.message.startswith("is missing") and p.key in meant)]


_SYNTAX_AT = re.compile(r"\s*\(at line (\d+), column (\d+)\)\s*$")
_HEADER = re.compile(r"^\s*(\[\[?)\s*([^\[\]]+?)\s*\]\]?\s*(#.*)?$")
_ASSIGN = re.compile(r"""^\s*([A-Za-z0-9_-]+|"[^"]*"|'[^']*')\s*=\s*(.*)$""")


def _syntax_problem(message: str, text: str) -> Problem:
    m = _SYNTAX_AT.search(message)
    reason = _SYNTAX_AT.sub("", message)
    if not m:
        return Problem("<file>", f"is not valid TOML: {reason}")
    n = int(m.group(1))
    source_lines = text.splitlines()
    line = source_lines[n - 1] if 0 < n <= len(source_lines) else ""
    table, hint = "", None
    for previous in source_lines[: n - 1]:
        h = _HEADER.match(previous)
        if h:
            table = h.group(2).strip()
    a = _ASSIGN.match(line)
    if a:
        key = (f"{table}." if table else "") + a.group(1).strip("\"'")
        written = a.group(2).split("#")[0].strip()
        if written in ("True", "False"):
            hint = f"booleans are lower case: {written.lower()}"
        elif re.fullmatch(r"[A-Za-z_][\w./\\-]*", written) and written not in ("true", "false", "inf", "nan"):
            hint = f'strings need quotes: "{written}"'
        elif re.fullmatch(r"-?\d+,\d+", written):
            hint = f"the decimal separator is a point: {written.replace(',', '.')}"
    else:
        h = _HEADER.match(line)
        bracket = line.strip().lstrip("[").rstrip("]").strip() if line.lstrip().startswith("[") else ""
        key = h.group(2).strip() if h else (bracket or table or "<file>")  # the line number is given already
    if "overwrite" in reason or "twice" in reason:
        reason, hint = "is given twice", "remove one of them"
    return Problem(key, f"invalid TOML: {reason}: `{line.strip()[:60]}`", hint=hint, line=n)


def _key_lines(text: str) -> dict[str, int]:
    """First line of every table header and key assignment, by dotted key (``store[1].eta``)."""
    lines: dict[str, int] = {}
    table, latest = "", {}  # latest: the index of the last entry of each array of tables so far
    for n, raw in enumerate(text.splitlines(), 1):
        h = _HEADER.match(raw)
        if h:
            segments = [seg.strip() for seg in h.group(2).split(".")]
            name = ""  # "member.sections" in the second [[member]]: member[1].sections[i]
            for k, seg in enumerate(segments):
                name = f"{name}.{seg}" if name else seg
                if k == len(segments) - 1 and h.group(1) == "[[":
                    latest[name] = latest.get(name, -1) + 1
                if name in latest:
                    name = f"{name}[{latest[name]}]"
            table = name
            lines.setdefault(table, n)
            continue
        a = _ASSIGN.match(raw)
        if a:
            k = a.group(1).strip("\"'")
            lines.setdefault(f"{table}.{k}" if table else k, n)
    return lines


def _line_of(key: str, lines: dict[str, int]) -> int | None:
    while key:
        for candidate in (key, key + "[0]"):  # "[[section]]" written where [section] belongs
            if candidate in lines:
                return lines[candidate]
        shorter = re.sub(r"(\.[^.\[\]]*|\[\d+\])$", "", key)
        if shorter == key:
            return None
        key = shorter
    return None


# ---- validation errors -> problems ----------------------------------------------------------


def _dotted(loc) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


@dataclass
class _Where:
    """What the schema says about a location: the table that owns the key and the key's type."""

    owner: type[BaseModel] | None
    name: str | None
    field: Any = None  # pydantic FieldInfo
    bare: Any = None  # type at the location
    meta: list | None = None  # constraints at the location

    @property
    def unit(self) -> str:
        extra = (self.field.json_schema_extra or {}) if self.field is not None else {}
        return extra.get("unit", "")


def _resolve(loc) -> _Where:
    where = _Where(owner=None, name=None, bare=CaseDocument, meta=[])
    for part in loc:
        bare = where.bare
        if isinstance(part, str):
            if not (isinstance(bare, type) and issubclass(bare, BaseModel)):
                return _Where(owner=None, name=part)
            field = bare.model_fields.get(part)
            if field is None:
                return _Where(owner=bare, name=part)
            inner, meta = unwrap(field.annotation)
            where = _Where(owner=bare, name=part, field=field, bare=inner, meta=list(field.metadata) + meta)
        else:
            args = get_args(bare)
            inner, meta = unwrap(args[0]) if get_origin(bare) is list and args else (None, [])
            where = _Where(owner=where.owner, name=where.name, field=where.field, bare=inner, meta=meta)
    return where


def _expected(bare) -> str:
    if isinstance(bare, type) and issubclass(bare, BaseModel):
        return "a table"
    if get_origin(bare) is list:
        item, _ = unwrap(get_args(bare)[0])
        return "an array of tables" if isinstance(item, type) and issubclass(item, BaseModel) else "an array"
    if get_origin(bare) is Literal:
        return "one of " + ", ".join(f'"{a}"' for a in get_args(bare))
    return {float: "a number", int: "an integer", str: "a string in quotes", bool: "true or false"}.get(bare, "a value")


def _kind(value) -> str:
    for t, word in ((bool, "a boolean"), (int, "an integer"), (float, "a number"), (str, "a string"),
                    (list, "an array"), (dict, "a table"), (datetime.datetime, "a date-time"),
                    (datetime.date, "a date"), (datetime.time, "a time")):
        if isinstance(value, t):
            return word
    return type(value).__name__


def _in_other_tables(name: str, owner) -> list[str]:
    return [written for dotted, (written, model) in TABLES.items()
            if model is not owner and name in model.model_fields and not (dotted == "" and name in TABLES)]


def _unknown_key(where: _Where, value) -> tuple[str, str | None]:
    name, owner = where.name, where.owner
    is_table = isinstance(value, dict) or _is_table_array(value)
    message = "unknown table" if owner is CaseDocument and is_table else "unknown key"
    if owner is None:
        return message, None
    if name == "eta" and owner is TABLES["section"][1]:
        return message, "a [section] is uniform; stations along the span with eta are [[sections]]"
    hint = did_you_mean(name, owner.model_fields)
    if hint is None:
        elsewhere = _in_other_tables(name, owner)
        if elsewhere == ["top level"]:
            hint = f"`{name}` goes at the top of the file, before the first [table]"
        elif elsewhere:
            hint = f"`{name}` belongs in {' or '.join(elsewhere)}"
    return message, hint


def _type_hint(where: _Where, value, expected: str) -> str | None:
    if isinstance(value, str):
        stripped = value.strip()
        if expected in ("a number", "an integer") and re.fullmatch(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?", stripped):
            return f"remove the quotes: {stripped}"
        if expected == "true or false" and stripped.lower() in ("true", "false"):
            return f"remove the quotes: {stripped.lower()}"
    if expected == "an integer" and isinstance(value, float) and value.is_integer() and abs(value) < 1e15:
        return f"write {int(value)}"
    if isinstance(value, bool) and expected in ("a number", "an integer"):
        return "a boolean is not a number"
    if isinstance(value, (datetime.date, datetime.time)) and expected == "a string in quotes":
        return f'TOML reads {_show(value)} as {_kind(value)}: write it in quotes, "{_show(value)}"'
    written = TABLES.get(where.name, ("",))[0] if where.owner is CaseDocument else ""
    if expected == "an array of tables" and isinstance(value, dict):
        return f"write {written} (double brackets), once per entry"
    if expected == "a table" and isinstance(value, list):
        if where.name == "section":
            return "a uniform section is one [section] table; stations along the span are [[sections]]"
        return f"write {written or 'a table'} (single brackets)"
    return None


def _problem(err: dict, lines: dict[str, int]) -> Problem:
    loc, kind, ctx = tuple(err["loc"]), err["type"], err.get("ctx") or {}
    value, hint = err.get("input", NO_VALUE), None
    if kind == "case":
        loc += tuple(ctx.get("at", ()))
        message, value, hint = ctx["message"], ctx.get("value", NO_VALUE), ctx.get("hint")
        return Problem(_dotted(loc), message, value, hint, _line_of(_dotted(loc), lines))
    where = _resolve(loc)
    unit = f" ({where.unit})" if where.unit and where.unit != "-" else ""
    if kind == "missing":
        value = NO_VALUE
        if isinstance(where.bare, type) and issubclass(where.bare, BaseModel):
            message = f"is missing: the {TABLES.get(where.name, (where.name,))[0]} table is required"
        else:
            what = where.field.description if where.field is not None and where.field.description else "a value"
            message = f"is missing: required, {what}{unit}"
    elif kind == "extra_forbidden":
        message, hint = _unknown_key(where, value)
    elif kind.endswith("_type") or kind == "literal_error":
        expected = _expected(where.bare)
        message = f"expected {expected}{unit}, got {_kind(value)}"
        hint = _type_hint(where, value, expected)
    elif kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        message = f"must be {range_text(where.meta) or err['msg']}{unit}"
    elif kind == "finite_number":
        message = f"must be a finite number{unit}"
    elif kind in ("too_short", "too_long"):
        lo, hi = lengths(where.meta)
        n = len(value) if isinstance(value, (list, dict, str)) else "?"
        if lo == hi:
            message = f"expected {lo} values, got {n}"
        else:
            message = (f"needs at least {lo} entries, got {n}" if kind == "too_short"
                       else f"allows at most {hi} entries, got {n}")
        if where.name == "sections" and kind == "too_short":
            hint = "stations run from eta = 0 to eta = 1; a uniform section is one [section] table"
    else:
        message = err["msg"]
    return Problem(_dotted(loc), message, value, hint, _line_of(_dotted(loc), lines))


