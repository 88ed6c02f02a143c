"""Helpers shared by the result codecs: variables with units, the beam's geometry and states,
strips, the case text, CSV cells and atomic writes.

Every codec (one module per result kind) builds its Dataset from these, so that the same
quantity has the same name, units and long name in every kind of file.
"""

from __future__ import annotations

import csv
import io
import math
import warnings
from pathlib import Path

import numpy as np

from flexwing.errors import InputError
from flexwing.io.atomic import replacing

FORMAT_VERSION = 1
ENGINE = "scipy"  # netCDF 3: deterministic bytes, available wherever scipy is
AXIS = ["x", "y", "z"]
QUAT = ["w", "x", "y", "z"]
FRAME = ["e1", "e2", "e3"]
DOF = ["ux", "uy", "uz", "rx", "ry", "rz"]
ENERGY = ["flap", "lag", "twist", "axial"]
_STRIP_UNITS = {"alpha_deg": "deg", "cl": "1", "cd": "1", "cm": "1", "lift_per_span": "N/m", "f_st": "1"}
_GLOBAL_AXES = "global axes: x chordwise aft (free stream), y spanwise root to tip, z up"


def _xr():
    try:
        import xarray
    except ImportError:  # pragma: no cover - depends on the installation
        raise InputError("--out", "writing and reading result files needs xarray",
                         hint="pip install 'flexwing[results]'") from None
    return xarray


def _var(dims, data, units: str | None, long_name: str, **attrs):
    a = {"long_name": long_name}
    if units is not None:
        a["units"] = units
    return (dims, np.asarray(data), a | attrs)


def _coords(beam) -> dict:
    c = {"node": ("node", np.arange(beam.n_node), {"long_name": "node index, root = 0"}),
         "eta": ("node", np.asarray(beam.eta, float), {"units": "1", "long_name": "span fraction (arc length) of the node"}),
         "axis": ("axis", AXIS), "quaternion": ("quaternion", QUAT),
         "element": ("element", np.arange(beam.n_elem)), "frame_axis": ("frame_axis", FRAME)}
    return c


def _geometry(beam) -> dict:
    return {
        "reference_position": _var(("node", "axis"), beam.X0, "m", "node position in the reference configuration"),
        "element_frame": _var(("element", "axis", "frame_axis"), beam.E, "1",
                              "reference section frame of each element: columns e1 chordwise aft, e2 spanwise, e3 up"),
        "chord": _var(("element",), beam.chord, "m", "chord"),
        "elastic_axis": _var(("element",), beam.elastic_axis, "1", "elastic axis position, fraction of the chord aft of the leading edge"),
        "aero_center": _var(("element",), beam.aero_center, "1", "aerodynamic centre, fraction of the chord aft of the leading edge"),
        "store_node": _var(("store",), np.asarray(beam.store_node, np.int32), None, "node index of each store"),
    }


def _state_vars(beam, states, lead: tuple = (), prefix: str = "") -> dict:
    """position / rotation / displacement / twist of one state or a stack of them."""
    from flexwing.structure.beam import section_twist

    x = np.stack([np.asarray(s.x).real for s in states])
    p = np.stack([np.asarray(s.p).real for s in states])
    tw = np.stack([[section_twist(beam, s, i) for i in range(beam.n_node)] for s in states])
    if not lead:
        x, p, tw = x[0], p[0], tw[0]
    what = f"{prefix.rstrip('_').replace('_', ' ')} " if prefix else ""
    return {
        prefix + "position": _var(lead + ("node", "axis"), x, "m", f"{what}node position"),
        prefix + "displacement": _var(lead + ("node", "axis"), x - beam.X0, "m", f"{what}node displacement"),
        prefix + "rotation": _var(lead + ("node", "quaternion"), p, "1",
                                  f"{what}nodal rotation relative to the reference, unit quaternion (w, x, y, z)"),
        prefix + "twist_deg": _var(lead + ("node",), np.rad2deg(tw), "deg", f"{what}nose-up elastic twist of the section"),
    }


def _strip_vars(strips_list, lead: tuple = ()) -> tuple[dict, dict]:
    """Strip quantities (one dict per state, or None) as variables on the ``strip`` dimension."""
    first = next((s for s in strips_list if s is not None), None)
    if first is None:
        return {}, {}
    n = len(first["eta"])
    coords = {"strip_eta": ("strip", np.asarray(first["eta"], float), {"units": "1", "long_name": "span fraction of the strip (element midpoint)"})}
    out = {}
    for key in first:
        if key == "eta":
            continue
        rows = [np.asarray(s[key], float) if s is not None else np.full(n, np.nan) for s in strips_list]
        data = np.stack(rows) if lead else rows[0]
        units = _STRIP_UNITS.get(key, "deg" if key.endswith("_deg") else None)
        out["strip_" + key] = _var(lead + ("strip",), data, units, f"aerodynamic strip quantity {key}")
    return out, coords


def case_from_dataset(ds):
    """The case a result was computed for (None when its text no longer validates here)."""
    return _case_from(ds)


def _case_from(ds):
    from flexwing.io.case_file import loads_case

    for key in ("case_toml_resolved", "case_toml"):
        text = ds.attrs.get(key)
        if not text:
            continue
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                return loads_case(text, name=f"{ds.attrs.get('name', 'result')} ({key})")
        except InputError:
            continue
    return None


def beam_from_dataset(ds, case=None):
    """The beam model of a stored result: rebuilt from its case when that gives the stored
    mesh, else a model with the stored geometry only (no stiffness or inertia, NaN)."""
    X0 = np.asarray(ds["reference_position"].values, float)
    if case is not None:
        from flexwing.structure.mesh import build_beam

        try:
            beam = build_beam(case)
        except Exception:  # noqa: BLE001 - fall back to the stored geometry
            beam = None
        if beam is not None and beam.X0.shape == X0.shape and np.allclose(beam.X0, X0, rtol=0, atol=1e-12):
            return beam
    from flexwing.structure.mesh import BeamModel
    from flexwing.structure.rotations import matrix_to_quat

    n, E = X0.shape[0], np.asarray(ds["element_frame"].values, float)
    conn = np.stack((np.arange(n - 1), np.arange(1, n)), axis=-1)
    ne = n - 1
    return BeamModel(
        X0=X0, eta=np.asarray(ds["eta"].values, float), conn=conn, L0=np.linalg.norm(np.diff(X0, axis=0), axis=1),
        E=E, E_quat=matrix_to_quat(E), C=np.full((ne, 6, 6), np.nan),
        chord=np.asarray(ds["chord"].values, float), elastic_axis=np.asarray(ds["elastic_axis"].values, float),
        aero_center=np.asarray(ds["aero_center"].values, float), mass=np.full(n, np.nan), S=np.full((n, 3), np.nan),
        J=np.full((n, 3, 3), np.nan), gravity=np.zeros(3), load_node=np.zeros(0, int), load_force=np.zeros((0, 3)),
        load_moment=np.zeros((0, 3)), load_follower=np.zeros(0, bool),
        store_node=np.asarray(ds["store_node"].values, int), root_pitch=float("nan"))


def _state(ds, prefix: str):
    from flexwing.structure.beam import BeamState

    return BeamState(np.asarray(ds[prefix + "position"].values, float), np.asarray(ds[prefix + "rotation"].values, float))


def _strips_from(ds):
    keys = [k for k in ds.data_vars if k.startswith("strip_")]
    if not keys:
        return None
    out = {"eta": np.asarray(ds["strip_eta"].values, float)}
    out |= {k[len("strip_"):]: np.asarray(ds[k].values, float) for k in keys}
    if all(np.all(np.isnan(v)) for k, v in out.items() if k != "eta"):
        return None
    return out


def _equilibrium(case, beam, state, speed):
    from flexwing.results import StaticResult

    return StaticResult(case=case, beam=beam, state=state, speed=float(speed), converged=True, iterations=0,
                        residual_norm=float("nan"), load_level=1.0, message="reloaded from a result file")


def _cell(x) -> str:
    if isinstance(x, (bool, np.bool_)):
        return "true" if x else "false"
    if isinstance(x, (float, np.floating)):
        return repr(float(x)) if math.isfinite(x) else ("nan" if math.isnan(x) else ("inf" if x > 0 else "-inf"))
    return str(x)


def _csv_text(rows: list[dict]) -> str:
    buf = io.StringIO()
    if rows:
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(list(rows[0]))
        for r in rows:
            w.writerow([_cell(x) for x in r.values()])
    return buf.getvalue()


def _case_text(case) -> tuple[str, str]:
    """(the case file as the user wrote it, the case with every key written)."""
    from flexwing.io.case_file import case_to_toml

    resolved = case_to_toml(case)
    return (case.source or resolved), resolved


def case_file_text(case) -> str:
    """The text of ``NAME.case.toml``: the case file as the user wrote it, ready to run again from
    the results' folder; when it names a polar file by a relative path (relative to the case
    file's folder, which the results' folder is not), the case with every key written, where each
    polar file is named by its absolute path."""
    source, resolved = _case_text(case)
    if not _relative_airfoils(source):
        return source
    return ("# the case as run, every key written: its polar files by their absolute paths (the case file\n"
            "# named them relative to its own folder)\n" + resolved)


def _relative_airfoils(text: str) -> list[str]:
    """The ``airfoil`` values of a case file's text that are relative paths of polar files."""
    import tomllib

    from flexwing.io.schema.common import BUILTIN_AIRFOILS

    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError:
        return []
    found = []

    def walk(node):
        if isinstance(node, dict):
            for k, v in node.items():
                if k == "airfoil" and isinstance(v, str) and v not in BUILTIN_AIRFOILS and not Path(v).expanduser().is_absolute():
                    found.append(v)
                else:
                    walk(v)
        elif isinstance(node, list):
            for v in node:
                walk(v)

    walk(doc)
    return found


def _atomic(path: Path, write) -> None:
    """Write through a temporary file in the same folder, then rename it into place."""
    with replacing(path) as tmp:
        write(str(tmp))
