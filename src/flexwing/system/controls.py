"""Control inputs in time: deflections of a case's controls added to their trimmed values.

- **step**: ``amplitude`` (deg) from ``start`` (s) on;
- **doublet**: ``+amplitude`` for half of ``duration`` from ``start``, then ``-amplitude`` for the
  other half, then back to zero (the classic manoeuvre that excites the short period and the
  phugoid without changing the trim);
- **table**: deflection (deg) against time (s) from a CSV file (two columns, a header line),
  linear between the rows, held at the ends.

On the command line: ``--control NAME=step:AMP[:START]``, ``NAME=doublet:AMP:DURATION[:START]``,
``NAME=table:FILE.csv``.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from flexwing.errors import InputError, finite_number

#: the largest control deflection (deg) of an input, either way
MAX_DEFLECTION_DEG = 45.0


@dataclass(frozen=True)
class StepInput:
    amplitude_deg: float
    start: float = 0.0

    def __post_init__(self):
        finite_number(self.amplitude_deg, "control.amplitude", "deg")
        finite_number(self.start, "control.start", "s")

    def deflection_deg(self, t: float) -> float:
        return self.amplitude_deg if t >= self.start else 0.0


@dataclass(frozen=True)
class DoubletInput:
    amplitude_deg: float
    duration: float
    start: float = 0.0

    def __post_init__(self):
        if not (self.duration > 0 and math.isfinite(self.duration)):
            raise InputError("control.duration", f"must be > 0, got {self.duration}", value=self.duration)
        finite_number(self.amplitude_deg, "control.amplitude", "deg")
        finite_number(self.start, "control.start", "s")

    def deflection_deg(self, t: float) -> float:
        s = t - self.start
        if s < 0 or s >= self.duration:
            return 0.0
        return self.amplitude_deg if s < 0.5 * self.duration else -self.amplitude_deg


@dataclass(frozen=True)
class TableInput:
    times: tuple[float, ...]
    deflections_deg: tuple[float, ...]

    def deflection_deg(self, t: float) -> float:
        return float(np.interp(t, self.times, self.deflections_deg))

    @staticmethod
    def from_csv(path) -> "TableInput":
        """The rows of a CSV file: a header line, then time (s) and deflection (deg) on each line,
        both finite, the deflection within +-45 deg, the times increasing; errors name the file,
        the line and the value."""
        p = Path(path)
        if not p.exists():
            raise InputError("--control", f"the table file {str(p)!r} does not exist", value=str(path),
                             hint="a CSV file: a header line, then time (s), deflection (deg) on each line")
        try:
            rows = list(csv.reader(p.read_text(encoding="utf-8").splitlines()))
        except OSError as exc:
            raise InputError("--control", f"cannot read {str(p)!r}: {exc.strerror or exc}", value=str(path)) from None
        except UnicodeDecodeError:
            raise InputError("--control", f"{str(p)!r} is not a text (CSV) file", value=str(path)) from None
        if rows and len(rows[0]) >= 2 and all(_is_number(c) for c in rows[0][:2]):
            raise InputError("--control", f"{p}, line 1: the first line must be a header (the names of "
                             f"the columns), but it holds numbers: {','.join(rows[0])!r}", value=",".join(rows[0]),
                             hint="add a header line, e.g. time_s,deflection_deg")
        data = []
        for k, row in enumerate(rows[1:], 2):
            cells = [c.strip() for c in row]
            while cells and not cells[-1]:
                cells.pop()
            if not cells:
                continue
            if len(cells) != 2:
                raise InputError("--control", f"{p}, line {k}: expected two numbers, time (s) and deflection (deg), "
                                 f"got {','.join(row)!r}", value=",".join(row))
            values = []
            for text, what in zip(cells, ("time (s)", "deflection (deg)")):
                try:
                    v = float(text)
                except ValueError:
                    raise InputError("--control", f"{p}, line {k}: the {what} {text!r} is not a number",
                                     value=",".join(row)) from None
                if not math.isfinite(v):
                    raise InputError("--control", f"{p}, line {k}: the {what} {text!r} is not a finite number",
                                     value=",".join(row))
                values.append(v)
            t, d = values
            if abs(d) > MAX_DEFLECTION_DEG:
                raise InputError("--control", f"{p}, line {k}: the deflection {d:g} deg at t = {t:g} s is outside "
                                 f"+-{MAX_DEFLECTION_DEG:g} deg", value=",".join(row))
            if data and t <= data[-1][0]:
                raise InputError("--control", f"{p}, line {k}: the times must increase, but t = {t:g} s follows "
                                 f"t = {data[-1][0]:g} s", value=",".join(row))
            data.append((t, d))
        if len(data) < 2:
            raise InputError("--control", f"{p}: needs at least two rows of time and deflection, found {len(data)}",
                             value=str(path))
        return TableInput(tuple(t for t, _ in data), tuple(d for _, d in data))


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def parse_control(text: str, key: str = "--control"):
    """``NAME=KIND:ARGS`` as (name, input).  Every error names ``key``, the item, the value and the
    rule: the amplitude (deg) finite and within +-45 deg, the start (s) finite and >= 0, a
    doublet's duration (s) finite and > 0, a table's file as :meth:`TableInput.from_csv` reads it."""
    forms = "NAME=step:AMP_DEG[:START_S], NAME=doublet:AMP_DEG:DURATION_S[:START_S] or NAME=table:FILE.csv"
    name, sep, spec = text.partition("=")
    if not sep or not name.strip():
        raise InputError(key, f"cannot read {text!r}: expected {forms}", value=text)
    kind, _, rest = spec.partition(":")
    args = rest.split(":") if rest else []

    def number(i: int, what: str, unit: str, rule: str, ok) -> float:
        try:
            v = float(args[i])
        except ValueError:
            raise InputError(key, f"{text!r}: the {what} {args[i].strip()!r} is not a number", value=text,
                             hint=f"the {what} ({unit}): {rule}") from None
        if not (math.isfinite(v) and ok(v)):
            raise InputError(key, f"{text!r}: the {what} must be {rule}, got {args[i].strip()}", value=text)
        return v

    amplitude = ("amplitude", "deg", f"a finite number within +-{MAX_DEFLECTION_DEG:g} deg",
                 lambda v: abs(v) <= MAX_DEFLECTION_DEG)
    start = ("start", "s", "a finite time >= 0 s", lambda v: v >= 0)
    if kind == "step" and 1 <= len(args) <= 2:
        return name.strip(), StepInput(*(number(i, *f) for i, f in enumerate((amplitude, start)[:len(args)])))
    if kind == "doublet" and 2 <= len(args) <= 3:
        duration = ("duration", "s", "a finite time > 0 s", lambda v: v > 0)
        fields = (amplitude, duration, start)[:len(args)]
        return name.strip(), DoubletInput(*(number(i, *f) for i, f in enumerate(fields)))
    if kind == "table" and rest:
        try:
            return name.strip(), TableInput.from_csv(rest)
        except InputError as exc:
            raise InputError(key, f"{text!r}: {exc.message}", value=text, hint=exc.hint) from None
    usage = {"step": "step:AMP_DEG[:START_S]", "doublet": "doublet:AMP_DEG:DURATION_S[:START_S]",
             "table": "table:FILE.csv"}
    if kind in usage:
        raise InputError(key, f"{text!r}: {kind} takes {usage[kind].partition(':')[2]}, got {rest!r}", value=text,
                         hint=f"write {name.strip()}={usage[kind]}")
    raise InputError(key, f"{text!r}: unknown control input {spec!r}", value=text,
                     hint=forms.replace("NAME=", "") + " (degrees, seconds)")


#: the control inputs in time (what :func:`parse_control` gives)
INPUTS = (StepInput, DoubletInput, TableInput)


def control_inputs(inputs, key: str = "--control") -> dict:
    """``{name: input}`` with every input one of :data:`INPUTS`; a text input (``"step:1"``,
    ``"doublet:3:0.2"``, ``"table:FILE.csv"``) is read by :func:`parse_control`.  Anything else is
    an InputError naming ``key``, the control and the value."""
    if inputs is None:
        return {}
    if not isinstance(inputs, dict):
        raise InputError(key, f"expected a dict of control name -> input, got {type(inputs).__name__} {inputs!r}",
                         value=inputs, hint='e.g. {"elevator": "doublet:3:0.2"} or {"elevator": StepInput(2.0)}')
    out = {}
    for name, u in inputs.items():
        if not isinstance(name, str):
            raise InputError(key, f"control names are text, got {type(name).__name__} {name!r}", value=name)
        if isinstance(u, str):
            u = parse_control(f"{name}={u}", key)[1]
        elif not isinstance(u, INPUTS):
            raise InputError(key, f"the input of {name!r} must be a StepInput, DoubletInput or TableInput, or its "
                             f"text, got {type(u).__name__} {u!r}", value=u,
                             hint="step:AMP_DEG[:START_S], doublet:AMP_DEG:DURATION_S[:START_S] or table:FILE.csv")
        out[name] = u
    return out


class ControlSchedule:
    """The controls' deflection increments (rad, in the order of ``names``) at a time; ``inputs``
    as :func:`control_inputs` takes them, errors naming ``key``."""

    def __init__(self, names, inputs: dict, key: str = "--control"):
        inputs = control_inputs(inputs, key)
        unknown = [n for n in inputs if n not in names]
        if unknown:
            raise InputError(key, f"{unknown[0]!r} is not a control of the case", value=unknown[0],
                             hint="controls: " + (", ".join(names) or "none (add [[control]] surfaces)"))
        for n, u in inputs.items():
            for v in (getattr(u, "amplitude_deg", 0.0), *getattr(u, "deflections_deg", ())):
                if not (math.isfinite(v) and abs(v) <= MAX_DEFLECTION_DEG):
                    raise InputError(key, f"deflection of {n!r} must be within +-{MAX_DEFLECTION_DEG:g} deg, "
                                     f"got {v:g}", value=v)
        self.names = tuple(names)
        self.inputs = dict(inputs)

    def __call__(self, t: float) -> np.ndarray:
        t = float(np.real(t))
        return np.deg2rad([self.inputs[n].deflection_deg(t) if n in self.inputs else 0.0 for n in self.names])

    def __repr__(self) -> str:
        return f"ControlSchedule({self.inputs!r})"
