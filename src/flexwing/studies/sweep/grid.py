"""The sweep's grid (a full product of the varied values, or the values side by side) and
one point's evaluation."""

from __future__ import annotations

import builtins
import itertools
import math
import time
from dataclasses import asdict, dataclass
from typing import Iterable, Mapping

import numpy as np

from flexwing.errors import ConvergenceError, InputError
from flexwing.model import Case

__all__ = ["Grid", "PointRecord", "evaluate_point", "point_case"]


def _plain(v):
    """A grid value as a plain Python value (numpy scalars unwrapped)."""
    return v.item() if isinstance(v, np.generic) else v


def _settable(v):
    """The value given to the case: an integral number as ``int``, so that integer keys such as
    ``wing.elements`` take ``8.0`` (float keys turn it back into the same float)."""
    if isinstance(v, float) and v.is_integer() and abs(v) < 2**53:
        return int(v)
    return v


@dataclass(frozen=True)
class Grid:
    """The sweep's points: the full product of the varied values (first key slowest), or, with
    ``zip``, the values taken side by side along one dimension ``point``."""

    keys: tuple[str, ...]
    values: tuple[tuple, ...]  # one tuple per key
    zip: bool = False

    @classmethod
    def of(cls, vary: Mapping[str, Iterable], zip: bool = False) -> "Grid":
        if not vary:
            raise InputError("--vary", "nothing to vary", hint="give KEY=SPEC, e.g. --vary store.0.eta=0.5:1:6")
        values = []
        for key, vals in vary.items():
            vals = tuple(_plain(v) for v in (np.atleast_1d(vals) if not isinstance(vals, (list, tuple)) else vals))
            if not vals:
                raise InputError(key, "no values to sweep")
            values.append(vals)
        if zip and len({len(v) for v in values}) > 1:
            raise InputError("--zip", "the varied keys need the same number of values to be paired: "
                             + ", ".join(f"{k} has {len(v)}" for k, v in builtins.zip(vary, values)))
        return cls(tuple(vary), tuple(values), zip)

    @property
    def dims(self) -> tuple[str, ...]:
        return ("point",) if self.zip else self.keys

    @property
    def shape(self) -> tuple[int, ...]:
        return (len(self.values[0]),) if self.zip else tuple(len(v) for v in self.values)

    @property
    def size(self) -> int:
        return int(np.prod(self.shape))

    def points(self) -> list[tuple]:
        """The values of every point, in flat (C) order."""
        if self.zip:
            return list(builtins.zip(*self.values))
        return list(itertools.product(*self.values))

    def coords(self) -> dict[str, np.ndarray]:
        return {k: _array(v) for k, v in builtins.zip(self.keys, self.values)}


def _array(vals) -> np.ndarray:
    if all(isinstance(v, int) and not isinstance(v, bool) for v in vals):
        return np.array(vals, int)
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in vals):
        return np.array(vals, float)
    return np.array(vals, object)


def point_case(case: Case, keys, values) -> Case:
    """``case`` with the point's values set (in the order of ``keys``), validated."""
    from flexwing.io.case_file import set_case_value

    for k, v in builtins.zip(keys, values):
        case = set_case_value(case, k, _settable(v))
    return case


# ---- one point ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class PointRecord:
    """What one grid point produced.  ``seconds`` is the analysis's wall time where it ran: kept in
    memory (the result's ``seconds``), not in the point's file, whose bytes depend only on the case
    (NaN for a point read back from a folder)."""

    index: int
    values: dict  # output name -> value (list for vector outputs); empty if failed
    failed: bool = False
    message: str = ""
    seconds: float = 0.0

    def to_json(self) -> dict:
        doc = asdict(self)
        del doc["seconds"]
        return doc

    @classmethod
    def from_json(cls, doc: dict) -> "PointRecord":
        # folders written before the timing left the point files still carry it: not read either
        return cls(int(doc["index"]), dict(doc["values"]), bool(doc["failed"]), str(doc["message"]), math.nan)


def evaluate_point(index: int, case: Case, analysis) -> PointRecord:
    """Run ``analysis`` on ``case`` (the task every backend runs); non-convergence is data."""
    t0 = time.perf_counter()
    try:
        values, message = analysis(case)
    except ConvergenceError as exc:
        return PointRecord(index, {}, True, str(exc), time.perf_counter() - t0)
    return PointRecord(index, values, False, message, time.perf_counter() - t0)
