"""Result files: every analysis result as a self-describing netCDF file, plus CSV and JSON.

``write_result(folder, name, doc, result=..., case=...)`` writes, atomically (temporary file,
then ``os.replace``):

- ``NAME.nc``        the result as an xarray Dataset (netCDF 3, written with the ``scipy``
                     engine, so it needs no HDF5 library): every variable has ``units`` and
                     ``long_name`` attributes; the global attributes hold the flexwing version,
                     the kind of result, the kernels that computed it (``kernels``: ``numba
                     X.Y.Z`` for the compiled code, ``numpy`` for the reference, see
                     :mod:`flexwing.compiled`; the two agree to round-off) and the case file's
                     text (``case_toml``, as written by the user, and ``case_toml_resolved``,
                     every key explicit), so a result can be re-plotted and traced back.  Open it with ``xarray.open_dataset("NAME.nc")``.
- ``NAME.csv``       the result's main table (``pandas.read_csv("NAME.csv")``); a static result
                     with aerodynamic strips also writes ``NAME_strips.csv``; a time history
                     or a section run writes its channels (:mod:`flexwing.io.channels`: the
                     units in the second header line).
- ``NAME.json``      the document printed by ``--json``.
- ``NAME.case.toml`` the case file, ready to run again (from any folder: a case that names a polar
                     file by a path relative to its own folder is written with every key, its
                     polar files by their absolute paths).

Nothing in the files depends on when or where they were written: two identical runs (with the
same kernels) give byte-identical files.  ``read_result(path)`` rebuilds the result object (the same numbers) from
``NAME.nc``: :class:`~flexwing.results.StaticResult`, a list of them (a path over speeds),
:class:`~flexwing.results.ModalResult`, :class:`~flexwing.analysis.flutter.FlutterResult`,
:class:`~flexwing.results.history.TimeHistory`, :class:`~flexwing.results.limit_cycle.BifurcationResult`,
:class:`~flexwing.results.limit_cycle_branch.LimitCycleBranch` (a branch by continuation),
:class:`~flexwing.analysis.gust_response.GustResponse` and ``TunedGust``,
:class:`~flexwing.studies.sweep.SweepResult`, :class:`~flexwing.analysis.section.SectionResult`,
:class:`~flexwing.aero.polar.Polar`, the document of a store sweep or of flutter versus U0, or,
for any other kind (a dataclass: its arrays and scalars), the Dataset itself.

The package holds one codec per result kind (``trim``, ``static``, ``modes``, ``flutter``,
``history``, ``gust``, ``sweep``, ``lco``, ``lco_branch``, ``aero``, ``generic``): a module that turns the result into a Dataset, the Dataset back into the
result, and the Dataset into its CSV tables; :data:`CODECS` lists them in the order they are
tried.

Complex eigenvalues are stored as real and imaginary parts (netCDF 3 has no complex type);
``None`` is stored as NaN (numbers) or an empty string; rotations as unit quaternions (scalar
first) of each node relative to the reference configuration.
"""

from __future__ import annotations

import json
import struct
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Optional

from flexwing.errors import InputError
from flexwing.io.jsontypes import plain
from flexwing.io.results import aero, flutter, generic, gust, history, lco, lco_branch, modes, static, sweep, trim
from flexwing.io.results.common import (
    ENGINE, FORMAT_VERSION, _GLOBAL_AXES, _atomic, _case_from, _case_text, _csv_text, _xr, beam_from_dataset,
    case_file_text,
)

__all__ = ["CODECS", "FORMAT_VERSION", "Codec", "beam_from_dataset", "case_from_dataset", "dataset_to_result",
           "load_dataset", "read_result", "result_file", "result_to_dataset", "write_result"]


@dataclass(frozen=True)
class Codec:
    """How one kind of result is stored: ``matches(result, doc)`` says whether it is this kind,
    ``to_dataset(result, case, doc)`` builds the Dataset, ``from_dataset(ds, case, beam)`` rebuilds
    the result (None: the Dataset is the result) and ``tables(ds)`` gives the CSV tables
    (suffix -> rows, or the CSV text itself; None: no table)."""

    kind: str
    matches: Callable
    to_dataset: Callable
    from_dataset: Optional[Callable] = None
    tables: Optional[Callable] = None


#: every kind of result file, in the order a result is matched against them (the first match wins)
CODECS = (
    Codec("trim", trim.is_trim, trim.trim_dataset, trim.trim_from, trim.trim_tables),
    Codec("trim_path", trim.is_trim_path, trim.trim_path_dataset, trim.trim_path_from, trim.trim_path_tables),
    Codec("static", static.is_static, static.static_dataset, static.static_from, static.static_tables),
    Codec("static_path", static.is_path, static.path_dataset, static.path_from, static.path_tables),
    Codec("modes", modes.is_modes, modes.modes_dataset, modes.modes_from, modes.modes_tables),
    Codec("flutter", flutter.is_flutter, flutter.flutter_dataset, flutter.flutter_from, flutter.flutter_tables),
    Codec("store_sweep", modes.is_store_sweep, modes.store_sweep_dataset, modes.store_sweep_from,
          modes.store_sweep_tables),
    Codec("time_history", history.is_history, history.history_dataset, history.history_from, history.history_tables),
    Codec("flutter_u0", flutter.is_flutter_u0, flutter.flutter_u0_dataset, flutter.flutter_u0_from,
          flutter.flutter_u0_tables),
    Codec("gust_response", gust.is_gust_response, gust.gust_dataset, gust.gust_from, gust.gust_tables),
    Codec("tuned_gust", gust.is_tuned_gust, gust.tuned_dataset, gust.tuned_from, gust.tuned_tables),
    Codec("sweep", sweep.is_sweep, sweep.sweep_dataset, sweep.sweep_from, sweep.sweep_tables),
    Codec("bifurcation", lco.is_bifurcation, lco.bifurcation_dataset, lco.bifurcation_from, lco.bifurcation_tables),
    Codec("lco_branch", lco_branch.is_lco_branch, lco_branch.lco_branch_dataset, lco_branch.lco_branch_from,
          lco_branch.lco_branch_tables),
    Codec("section", aero.is_section, aero.section_dataset, aero.section_from, aero.section_tables),
    Codec("polar", aero.is_polar, aero.polar_dataset, aero.polar_from, aero.polar_tables),
    Codec("generic", generic.is_generic, generic.generic_dataset),
)
_BY_KIND = {c.kind: c for c in CODECS}


def codec_of(result, doc=None) -> Optional[Codec]:
    """The codec that stores ``result`` (with its document ``doc``), or None."""
    return next((c for c in CODECS if c.matches(result, doc)), None)


# ==== public API ====================================================================================


def write_result(out_dir, name: str, doc=None, *, result=None, case=None, attrs=None,
                 on_file: Optional[Callable[[str, Path], None]] = None) -> dict[str, Path]:
    """Write the result files ``NAME.nc``, ``NAME.csv``, ``NAME.json`` and ``NAME.case.toml``.

    ``doc`` is the JSON document of the command (``--json``); ``result`` the result object
    (a store sweep has none: its ``doc`` is enough); ``case`` the analysed case (taken from the
    result when it has one); ``attrs`` global attributes added to ``NAME.nc`` (e.g. ``unfinished``).
    Each file goes to a temporary name in ``out_dir`` and is renamed into place once complete,
    so an interrupt leaves either the whole file or none (an older file of that name stays as it
    was).  ``on_file(event, path)`` is told each file ``"planned"`` (before any is written; the
    CSV tables once the Dataset is built), ``"dropped"`` (planned, but this kind of result has
    no such file) and ``"written"`` (complete on disk).  Returns the paths written, by role.
    """
    if not isinstance(name, str) or not name.strip() or name != Path(name).name:
        raise InputError("name", f"must be a plain file name (no folder, not empty), got {name!r}", value=name)
    folder = Path(out_dir)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError("--out", f"cannot create the folder {folder}: {exc.strerror or exc}", value=str(out_dir)) from None
    if case is None:
        case = getattr(result, "case", None)
        if case is None and isinstance(result, (list, tuple)) and result:
            case = getattr(result[0], "case", None)
    tell = on_file if on_file is not None else (lambda event, path: None)
    stored = result is not None or codec_of(result, doc) is not None
    plan = ([folder / f"{name}.nc", folder / f"{name}.csv"] if stored else []) \
        + ([folder / f"{name}.json"] if doc is not None else []) \
        + ([folder / f"{name}.case.toml"] if case is not None else [])
    for path in plan:
        tell("planned", path)
    written: dict[str, Path] = {}

    def write(role: str, path: Path, fill: Callable[[str], None]) -> None:
        _atomic(path, fill)
        written[role] = path
        tell("written", path)

    ds = None
    if stored:
        ds = result_to_dataset(result, case=case, doc=doc, name=name)
    if ds is not None:
        if attrs:
            ds.attrs.update({k: v for k, v in attrs.items() if v is not None})
        tables = _tables(ds)
        if "" not in tables:  # this kind has no main table
            tell("dropped", folder / f"{name}.csv")
        for suffix in tables:
            tell("planned", folder / f"{name}{suffix}.csv")
        write("netcdf", folder / f"{name}.nc", lambda tmp: ds.to_netcdf(tmp, engine=ENGINE, format="NETCDF3_64BIT"))
        for suffix, rows in tables.items():
            text = rows if isinstance(rows, str) else _csv_text(rows)
            write("csv" + suffix, folder / f"{name}{suffix}.csv",
                  lambda tmp, text=text: Path(tmp).write_text(text, encoding="utf-8"))
    if doc is not None:
        text = json.dumps(plain(doc), indent=1) + "\n"
        write("json", folder / f"{name}.json", lambda tmp: Path(tmp).write_text(text, encoding="utf-8"))
    if case is not None:
        text = case_file_text(case)
        write("case", folder / f"{name}.case.toml", lambda tmp: Path(tmp).write_text(text, encoding="utf-8"))
    return written


def load_dataset(path):
    """The stored Dataset of a result file (``NAME.nc``, or any of its sibling files), in memory."""
    xr = _xr()
    p = result_file(path)
    try:
        ds = xr.load_dataset(p, engine=ENGINE)
    except (OSError, ValueError, TypeError, IndexError, KeyError, EOFError, struct.error) as exc:
        # a file cut short (an interrupted copy) fails deep in the netCDF reader with any of these
        raise InputError(str(path), f"is not a flexwing result file, or is cut short "
                                    f"({type(exc).__name__}: {exc})") from None
    version = int(ds.attrs.get("format_version", 0))
    if version < 1 or "result_kind" not in ds.attrs:
        raise InputError(str(path), "is not a flexwing result file (no result_kind / format_version attributes)")
    if version > FORMAT_VERSION:
        raise InputError(str(path), f"was written in result format {version}; this flexwing reads up to {FORMAT_VERSION}",
                         hint="upgrade flexwing")
    return ds


def read_result(path):
    """Rebuild the result written by :func:`write_result` from ``NAME.nc`` (see the module doc)."""
    return dataset_to_result(load_dataset(path))


def result_to_dataset(result, *, case=None, doc=None, name: str = ""):
    """The Dataset of a result (static, path, modes, flutter, store sweep, time history, or any dataclass)."""
    if case is None:
        case = getattr(result, "case", None)
    codec = codec_of(result, doc)
    if codec is None:
        raise InputError("result", f"cannot store a result of type {type(result).__name__}")
    kind, ds = codec.kind, codec.to_dataset(result, case, doc)
    from flexwing import __version__
    from flexwing.compiled import provenance

    attrs = {"title": (getattr(case, "title", "") or name), "result_kind": kind, "result_type": type(result).__name__,
             "name": name, "format_version": FORMAT_VERSION, "flexwing_version": __version__,
             "source": f"flexwing {__version__}", "kernels": provenance(), "frames": _GLOBAL_AXES}
    if case is not None:
        text, resolved = _case_text(case)
        attrs["case_toml"] = text
        attrs["case_toml_resolved"] = resolved
    ds.attrs = attrs | {k: v for k, v in ds.attrs.items()}
    return ds


def dataset_to_result(ds):
    """The result object a Dataset of :func:`result_to_dataset` describes (the Dataset itself for
    a kind that has no result object)."""
    codec = _BY_KIND.get(ds.attrs.get("result_kind"))
    if codec is None or codec.from_dataset is None:
        return ds
    case = _case_from(ds)
    beam = beam_from_dataset(ds, case) if "reference_position" in ds else None
    return codec.from_dataset(ds, case, beam)


def case_from_dataset(ds):
    """The case a result was computed for (None when its text no longer validates here)."""
    return _case_from(ds)


def _tables(ds) -> dict[str, list[dict]]:
    """CSV tables of a Dataset: suffix -> rows (header from the first row's keys)."""
    codec = _BY_KIND.get(ds.attrs["result_kind"])
    return codec.tables(ds) if codec is not None and codec.tables is not None else {}


def result_file(path) -> Path:
    """The NAME.nc of a result given by any of its files (NAME.json, NAME.csv, NAME.case.toml)."""
    import os

    if not isinstance(path, (str, os.PathLike)):
        raise InputError("path", f"must be the name of a result file, got {type(path).__name__}",
                         value=repr(path)[:80], hint="the NAME.nc written by --out of any command")
    if not str(path).strip():
        raise InputError("RESULT", "an empty file name", value=str(path),
                         hint="give the NAME.nc written by --out of any command")
    p = Path(path)
    if p.suffix == ".nc":
        target = p
    else:
        name = p.name
        for suffix in (".case.toml", "_strips.csv", ".csv", ".json"):
            if name.endswith(suffix):
                name = name[: -len(suffix)]
                break
        target = p.with_name(name + ".nc")
    if not target.is_file():
        raise InputError(str(path), f"no result file {target}",
                         hint="give the NAME.nc written by --out of any command: a static equilibrium, a path, "
                              "modes, flutter, a store sweep, flutter versus U0, a time history, limit cycles (marched "
                              "or by continuation), a gust response, tuned gusts, a parameter sweep, a section run or "
                              "a polar")
    return target
