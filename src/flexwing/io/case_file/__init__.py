"""Case files (TOML): load and validate them into a :class:`~flexwing.model.Case`, write them back.

``load_case(path)`` / ``loads_case(text)`` parse the file, validate it against
:mod:`flexwing.io.schema` and convert it to the frozen dataclasses of :mod:`flexwing.model`.
Every problem found becomes ONE :class:`CaseError` (an :class:`~flexwing.errors.InputError`,
exit code 2) whose message lists each offending key with its value, what is allowed and, where
it helps, a likely fix; the first problem in file order comes first.  Values that are valid but
probably a mistake give a :class:`CaseWarning`.

``case_to_toml(case)`` writes a case back (``loads_case(case_to_toml(c))`` gives ``c`` again,
except ``source``); ``set_case_value(case, "store.0.eta", 0.5)`` changes one key and validates
the result the same way (parameter sweeps).

A file once validated is remembered (:mod:`flexwing.io.case_file.cache`): the same text, read
again from the same folder by the same code, gives the same case and the same warnings without
the schema being built again (the schema and pydantic are imported only to validate).
"""

from __future__ import annotations

import math
import sys
import tomllib
import warnings
from dataclasses import replace
from pathlib import Path
from typing import Any

from flexwing.errors import InputError
from flexwing.model import Case

from flexwing.io.case_file import cache
from flexwing.io.case_file.toml_writer import _show, document_to_toml, toml_value  # noqa: F401  (toml_value: the reference)

# The schema (pydantic) and the modules built on it are imported where a case is validated or
# written: a case read again from the cache needs none of them.
_LAZY = {"case_to_document": "flexwing.io.case_file.convert", "Problem": "flexwing.io.case_file.messages"}


def __getattr__(name: str):
    """The names this package gives from its modules on the schema, imported when first asked for."""
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

__all__ = ["CaseError", "CaseWarning", "case_to_toml", "load_case", "loads_case", "set_case_value", "set_case_values",
           "shipped_cases"]


class CaseWarning(UserWarning):
    """A value that is valid but probably not what was meant; ``key`` is its dotted key."""

    def __init__(self, message: str, key: str | None = None):
        super().__init__(message)
        self.key = key


class CaseError(InputError):
    """All problems of one case file in one error; ``problems`` lists them, first in file order first."""

    def __init__(self, problems: list, *, name: str):
        from flexwing.io.case_file.messages import _format
        from flexwing.io.schema import NO_VALUE

        self.problems = tuple(problems)
        self.name = name
        first = self.problems[0]
        super().__init__(first.key, first.message, value=None if first.value is NO_VALUE else first.value,
                         hint=first.hint)
        self.args = (_format(self.problems, name),)


# ---- public API --------------------------------------------------------------------------------


def shipped_cases() -> dict[str, Path]:
    """The example cases shipped with flexwing, by name (file name without ``.toml``)."""
    folder = Path(__file__).resolve().parents[2] / "data" / "cases"
    return {p.stem: p for p in sorted(folder.glob("*.toml"))}


def load_case(path: str | Path) -> Case:
    """Read and validate a case file.  ``path`` may also be the name of a shipped case
    (``"tang_dowell_store"``, see :func:`shipped_cases`) when no such file exists."""
    import os

    if isinstance(path, Case):
        raise InputError("path", "is already a Case: give it to the analysis as it is", value=repr(path)[:80])
    if not isinstance(path, (str, os.PathLike)):
        raise InputError("path", f"must be the name of a case file or of a shipped case, got {type(path).__name__}",
                         value=repr(path)[:80], hint="shipped cases: " + ", ".join(shipped_cases()))
    if not str(path).strip():
        raise InputError("CASE", "an empty case name", value=str(path),
                         hint="a case file, or a shipped case: " + ", ".join(shipped_cases()))
    p = Path(path)
    if not p.exists() and p.name == str(path) and p.stem in shipped_cases():
        p = shipped_cases()[p.stem]
    if p.is_dir():
        raise InputError(str(path), "is a folder, not a case file", value=str(path),
                         hint="give a case file (TOML), or a shipped case: " + ", ".join(shipped_cases()))
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(str(path), "no such case file",
                         hint="shipped cases: " + ", ".join(shipped_cases())) from None
    except UnicodeDecodeError as exc:
        raise InputError(str(path), f"is not a UTF-8 text file ({exc.reason} at byte {exc.start})") from None
    except OSError as exc:
        raise InputError(str(path), f"cannot be read: {exc.strerror or exc}") from None
    return _load_text(text, name=str(path), base_dir=p.resolve().parent)


def loads_case(text: str, name: str = "<string>") -> Case:
    """Validate case-file text (a str, or UTF-8 bytes); ``name`` is used in messages.  A relative
    airfoil path is taken relative to the current folder."""
    if isinstance(text, (bytes, bytearray)):
        try:
            text = bytes(text).decode("utf-8")
        except UnicodeDecodeError as exc:
            raise InputError(name, f"is not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    if not isinstance(text, str):
        raise InputError("text", f"must be the text of a case file, got {type(text).__name__}", value=repr(text)[:80])
    return _load_text(text, name=name, base_dir=Path.cwd())


def case_to_toml(case: Case) -> str:
    """The case file of ``case`` (all keys written, defaults included)."""
    from flexwing.io.case_file.convert import case_to_document

    return document_to_toml(case_to_document(case))


def set_case_value(case: Case, key: str, value: Any) -> Case:
    """``case`` with the value at dotted ``key`` replaced (``"store.0.eta"``, ``"store[0].eta"``,
    ``"section.GJ"``, ``"flight.root_aoa_deg"``, ``"wing.elements"``; the members of a structure by
    name: ``"member.outboard.section.GJ"``, ``"member.outboard.elements"``), validated like a file.
    An entry named by its name sets every entry of that name: ``"control.aileron.cl_delta"`` both
    ailerons, ``"thrust.motors.magnitude"`` every motor called ``motors`` (by index, one entry:
    ``"control.1.cl_delta"``)."""
    from flexwing.io.case_file.convert import _plain, case_to_document
    from flexwing.io.case_file.overrides import _assign, _split_key

    doc = case_to_document(case)
    parts = _split_key(key)
    value = _plain(value)
    name = f"override {key} = {_show(value)}"
    _assign(doc, parts, value, key)
    new = _validate(doc, name=name, base_dir=Path.cwd(), source="", lines={})
    kept = [ln for ln in case.source.splitlines() if ln.startswith("# override: ")]
    header = "\n".join(kept + [f"# override: {key} = {_show(value, limit=200)}"])
    return replace(new, source=f"{header}\n{case_to_toml(new)}")


def set_case_values(case: Case, items) -> Case:
    """``case`` with several dotted keys replaced, in order, and validated once at the end: keys that
    go together (``aero.tip_loss`` and ``aero.tip_loss_tau``) can be changed together.  ``items``:
    (key, value) pairs, or a mapping of keys to values; one pair is :func:`set_case_value`."""
    from collections.abc import Mapping

    if isinstance(items, Mapping):  # {key: value}: its pairs, in order
        items = list(items.items())
    try:
        items = [(k, v) for k, v in items]
    except (TypeError, ValueError):
        raise InputError("items", "must be (key, value) pairs or a mapping of keys to values",
                         value=repr(items)[:80]) from None
    if len(items) <= 1:
        return set_case_value(case, *items[0]) if items else case
    from flexwing.io.case_file.convert import _plain, case_to_document
    from flexwing.io.case_file.overrides import _assign, _split_key

    doc = case_to_document(case)
    shown = []
    for key, value in items:
        value = _plain(value)
        _assign(doc, _split_key(key), value, key)
        shown.append((key, value))
    name = "override " + ", ".join(f"{k} = {_show(v)}" for k, v in shown)
    new = _validate(doc, name=name, base_dir=Path.cwd(), source="", lines={})
    kept = [ln for ln in case.source.splitlines() if ln.startswith("# override: ")]
    header = "\n".join(kept + [f"# override: {k} = {_show(v, limit=200)}" for k, v in shown])
    return replace(new, source=f"{header}\n{case_to_toml(new)}")


# ---- parsing and validation --------------------------------------------------------------------


def _load_text(text: str, *, name: str, base_dir: Path) -> Case:
    got = cache.lookup(text, name, base_dir)
    if got is not None:
        case, warned = got
        _warn(warned)
        return case
    from flexwing.io.case_file.messages import _key_lines, _syntax_problem

    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError([_syntax_problem(str(exc), text)], name=name) from None
    case, warned = _checked(raw, name=name, base_dir=base_dir, source=text, lines=_key_lines(text))
    _warn(warned)
    cache.store(text, name, base_dir, case, warned)
    return case


def _validate(raw: dict, *, name: str, base_dir: Path, source: str, lines: dict[str, int]) -> Case:
    case, warned = _checked(raw, name=name, base_dir=base_dir, source=source, lines=lines)
    _warn(warned)
    return case


def _checked(raw: dict, *, name: str, base_dir: Path, source: str, lines: dict[str, int]):
    """(the case, its warnings as (key, message) pairs) of a parsed case file, or the CaseError."""
    from pydantic import ValidationError

    from flexwing.io.case_file.convert import _to_case
    from flexwing.io.case_file.messages import _line_of, _merge_misspelt, _problem
    from flexwing.io.schema import CaseDocument, suspicious_values

    try:
        doc = CaseDocument.model_validate(raw, context={"base_dir": str(base_dir)})
    except ValidationError as exc:
        problems = _merge_misspelt([_problem(err, lines) for err in exc.errors()])
        problems.sort(key=lambda p: p.line if p.line is not None else math.inf)
        raise CaseError(problems, name=name) from None
    warned = []
    for key, message in suspicious_values(doc):
        line = _line_of(key, lines)
        where = f"{name}, line {line}" if line else name
        warned.append((key, f"{where}: {key}: {message}"))
    return _to_case(doc, source), warned


def _warn(warned) -> None:
    level = _stacklevel()
    for key, message in warned:
        warnings.warn(CaseWarning(message, key), stacklevel=level)


def _stacklevel() -> int:
    """The ``warnings.warn`` stack level, seen from the caller of this function, of the first
    frame outside this module."""
    frame, level = sys._getframe(1), 1
    while frame is not None and frame.f_globals.get("__name__") == __name__:
        frame, level = frame.f_back, level + 1
    return level
