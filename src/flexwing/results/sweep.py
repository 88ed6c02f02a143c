"""The gathered outputs of a parameter sweep (:func:`flexwing.studies.sweep.sweep`) and its CSV
table."""

from __future__ import annotations

import builtins
import csv
import io
import json
from dataclasses import dataclass
from typing import Any, Optional

import numpy as np

from flexwing.errors import InputError

__all__ = ["Output", "SweepResult", "sweep_csv"]


@dataclass(frozen=True)
class Output:
    """One output of an analysis: scalar (``columns`` of length 1) or a vector along ``axis``."""

    name: str
    columns: tuple[str, ...]  # table columns, one per component
    kind: str = "float"  # float | int | str
    axis: Optional[str] = None  # name of the trailing dimension of a vector output

    @property
    def fill(self):
        return {"float": np.nan, "int": -1, "str": ""}[self.kind]

    @property
    def dtype(self):
        return {"float": float, "int": int, "str": object}[self.kind]


@dataclass(frozen=True, eq=False)
class SweepResult:
    """Outputs over the grid: ``outputs[name]`` has shape ``shape`` (+ a trailing axis for vector
    outputs, e.g. ``mode``); ``failed`` marks points whose analysis did not converge (outputs NaN,
    "" or -1 there), ``reused`` points taken from an earlier run (``resume``)."""

    analysis: dict  # name and options
    keys: tuple[str, ...]
    dims: tuple[str, ...]
    coords: dict[str, np.ndarray]  # key -> values along its dimension (along "point" if zipped)
    outputs: dict[str, np.ndarray]
    output_specs: tuple[Output, ...]
    failed: np.ndarray
    messages: np.ndarray  # (shape) object array of str
    done: np.ndarray  # False only in a partial result (an interrupted sweep)
    reused: np.ndarray
    seconds: np.ndarray  # wall time of each point's analysis where it ran
    title: str = ""

    @property
    def shape(self) -> tuple[int, ...]:
        return self.failed.shape

    @property
    def size(self) -> int:
        return self.failed.size

    @property
    def columns(self) -> list[str]:
        return [c for o in self.output_specs for c in o.columns]

    def point_values(self, flat: int) -> dict[str, Any]:
        """The varied values at the point of flat index ``flat``."""
        idx = [flat] * len(self.keys) if self.dims == ("point",) else np.unravel_index(flat, self.shape)
        return {k: _item(self.coords[k][i]) for k, i in builtins.zip(self.keys, idx)}

    def unchanged_keys(self) -> list[tuple[str, ...]]:
        """The varied keys (zipped keys together) along whose values no output changes, at any
        point that converged on both sides of a step, bit for bit: an analysis that does not read
        a key (a ``title``, the aerodynamics of an in vacuo ``modes`` sweep) gives such an axis.
        An axis with fewer than two values, or without two neighbouring converged points, is not
        counted."""
        groups = [tuple(self.keys)] if self.dims == ("point",) else [(k,) for k in self.keys]
        out = []
        ok = ~self.failed & self.done
        for axis, keys in enumerate(groups):
            n = self.shape[axis]
            if n < 2:
                continue
            a = [slice(None)] * len(self.shape)
            b = list(a)
            a[axis], b[axis] = slice(0, n - 1), slice(1, n)
            both = ok[tuple(a)] & ok[tuple(b)]
            if not both.any():
                continue
            same = True
            for name, v in self.outputs.items():
                va, vb = v[tuple(a)][both], v[tuple(b)][both]
                if va.dtype == object:
                    eq = np.array([x == y for x, y in builtins.zip(va.ravel(), vb.ravel())])
                else:
                    eq = (va == vb) | (np.isnan(va) & np.isnan(vb)) if va.dtype.kind == "f" else va == vb
                if not np.all(eq):
                    same = False
                    break
            if same:
                out.append(keys)
        return out

    def frequency_of(self, kind: str, order: int = 1) -> np.ndarray:
        """Modes sweeps: the frequency (Hz) of the ``order``-th mode of ``kind`` at every point
        (NaN where it is not among the computed modes)."""
        if "kind" not in self.outputs:
            raise InputError("kind", f"a {self.analysis['name']} sweep has no modes")
        hit = (self.outputs["kind"] == kind) & (self.outputs["order"] == order)
        f = np.where(hit, self.outputs["frequency_hz"], np.nan)
        return np.where(hit.any(axis=-1), np.nanmax(np.where(hit, f, -np.inf), axis=-1), np.nan)

    def rows(self) -> list[list]:
        """One row per finished point: varied values, then the output columns, failed, message."""
        out = []
        for flat in range(self.size):
            idx = np.unravel_index(flat, self.shape)
            if not self.done[idx]:
                continue
            cells = list(self.point_values(flat).values())
            for o in self.output_specs:
                v = self.outputs[o.name][idx]
                cells.extend(_item(x) for x in (v if o.axis else [v]))
            out.append(cells + [bool(self.failed[idx]), str(self.messages[idx])])
        return out

    @property
    def headers(self) -> list[str]:
        return list(self.keys) + self.columns + ["failed", "message"]

    def to_dataframe(self):
        """A pandas DataFrame, one row per point, indexed by the varied keys (needs pandas)."""
        import pandas as pd

        return pd.DataFrame(self.rows(), columns=self.headers).set_index(list(self.keys))

    def to_xarray(self):
        """An xarray Dataset over the grid dimensions (needs xarray, the ``results`` extra)."""
        import xarray as xr

        dims = list(self.dims)
        coords = {k: (self.dims[0] if self.dims == ("point",) else k, v) for k, v in self.coords.items()}
        data = {}
        for o in self.output_specs:
            arr = self.outputs[o.name]
            data[o.name] = (dims + [o.axis] if o.axis else dims, arr.astype(str) if o.kind == "str" else arr)
        data["failed"] = (dims, self.failed)
        data["message"] = (dims, self.messages.astype(str))
        return xr.Dataset(data, coords=coords, attrs={"analysis": json.dumps(self.analysis), "title": self.title})

    def to_document(self) -> dict:
        """A JSON-ready document (the ``--json`` output and ``sweep.json``); NaN becomes null."""
        heads = self.headers
        points = []
        for flat, row in builtins.zip((f for f in range(self.size) if self.done.flat[f]), self.rows()):
            rec = dict(builtins.zip(heads, (None if isinstance(c, float) and not np.isfinite(c) else c for c in row)))
            points.append({"index": flat, **rec})
        return {"title": self.title, "analysis": self.analysis, "dims": list(self.dims), "shape": list(self.shape),
                "vary": {k: _jsonable_list(v) for k, v in self.coords.items()}, "columns": heads,
                "points": points, "total": self.size, "done": int(self.done.sum()),
                "failed": int(self.failed.sum()), "reused": int(self.reused.sum())}


def _item(x):
    return x.item() if isinstance(x, np.generic) else x


def _jsonable_list(a) -> list:
    values = map(_item, np.asarray(a, object).tolist())
    return [None if isinstance(x, float) and not np.isfinite(x) else x for x in values]


def sweep_csv(result: SweepResult) -> str:
    """The result as CSV text: one row per finished point (header: keys, output columns, failed,
    message).  Floats are written in full precision (``repr``); a missing value is empty."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(result.headers)
    for row in result.rows():
        w.writerow(["" if isinstance(c, float) and not np.isfinite(c) else repr(c) if isinstance(c, float) else c
                    for c in row])
    return buf.getvalue()
