"""A document written back as TOML text: tables in schema order, arrays of tables, inline
vectors, full-precision floats."""

from __future__ import annotations

import datetime
import numbers
import re


_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")


def _key(k: str) -> str:
    return k if _BARE_KEY.fullmatch(k) else _string(k)


def _string(s: str) -> str:
    out = []
    for ch in s:
        if ch in '"\\':
            out.append("\\" + ch)
        elif ch == "\n":
            out.append("\\n")
        elif ch != "\t" and (ord(ch) < 0x20 or ord(ch) == 0x7F):
            out.append(f"\\u{ord(ch):04x}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def toml_value(v, *, inline: bool = False) -> str:
    """A Python value written as TOML (``inline``: arrays on one line)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, numbers.Integral):
        return str(int(v))
    if isinstance(v, numbers.Real):
        return repr(float(v))
    if isinstance(v, str):
        return _string(v)
    if isinstance(v, (datetime.date, datetime.time)):  # TOML's dates and times (a datetime is a date)
        return v.isoformat()
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_key(k)} = {toml_value(x, inline=True)}" for k, x in v.items() if x is not None) + "}"
    if isinstance(v, (list, tuple)):
        if not inline and v and all(isinstance(x, (list, tuple)) for x in v):  # matrix, points: a row a line
            return "[\n" + "".join(f"    {toml_value(x, inline=True)},\n" for x in v) + "]"
        return "[" + ", ".join(toml_value(x, inline=True) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def _is_table_array(v) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(x, dict) for x in v)


def document_to_toml(doc: dict) -> str:
    """TOML for a document of scalars, tables and arrays of tables; the tables and arrays of tables
    inside an entry of an array of tables are written as its sub-tables (``[member.section]``,
    ``[[member.sections]]``), deeper ones inline."""

    def scalars(table):
        return [f"{_key(k)} = {toml_value(v)}" for k, v in table.items()
                if v is not None and not isinstance(v, dict) and not _is_table_array(v)]

    out = scalars(doc)
    for k, v in doc.items():
        if isinstance(v, dict):
            out += ["", f"[{_key(k)}]"] + [f"{_key(kk)} = {toml_value(vv)}" for kk, vv in v.items() if vv is not None]
        elif _is_table_array(v):
            for entry in v:
                out += ["", f"[[{_key(k)}]]"] + scalars(entry)
                for kk, vv in entry.items():
                    for sub in ([vv] if isinstance(vv, dict) else vv if _is_table_array(vv) else []):
                        head = f"[{_key(k)}.{_key(kk)}]" if isinstance(vv, dict) else f"[[{_key(k)}.{_key(kk)}]]"
                        out += ["", head] + [f"{_key(x)} = {toml_value(y)}" for x, y in sub.items() if y is not None]
    return "\n".join(out).lstrip("\n") + "\n"


def _show(value, limit: int = 40) -> str:
    """A value as written in TOML, shortened to about ``limit`` characters."""
    try:
        text = toml_value(value[:8], inline=True)[:-1] + ", ...]" if isinstance(value, list) and len(value) > 8 \
            else toml_value(value, inline=True)
    except (TypeError, RecursionError):
        text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."
