"""Codec of eigenvalues versus speed: flutter sweeps and aeroelastic modes versus speed (``flutter``)."""

from __future__ import annotations

import numpy as np

from flexwing.io.results.common import DOF, _coords, _equilibrium, _geometry, _state, _state_vars, _var, _xr


def is_flutter(result, doc=None) -> bool:
    return type(result).__name__ == "FlutterResult"


def flutter_dataset(res, case=None, doc=None):
    xr = _xr()
    pts = res.points
    speeds = np.array([p.speed for p in pts])
    nb = res.branches.shape[1]
    lead = ("speed",)
    n_all = max((len(p.eigen.values) for p in pts), default=0)
    all_vals = np.full((len(pts), n_all), np.nan + 1j * np.nan)
    for i, p in enumerate(pts):
        all_vals[i, :len(p.eigen.values)] = p.eigen.values
    nan = lambda v: np.nan if v is None else float(v)  # noqa: E731
    data = {
        "eigenvalue_real": _var(lead + ("branch",), res.branches.real, "1/s", "real part of the eigenvalue s of the tracked branch (growth rate)"),
        "eigenvalue_imag": _var(lead + ("branch",), res.branches.imag, "rad/s", "imaginary part of the eigenvalue s of the tracked branch"),
        "frequency_hz": _var(lead + ("branch",), res.frequency_hz, "Hz", "frequency |Im s| / 2 pi"),
        "damping_ratio": _var(lead + ("branch",), res.damping_ratio, "1", "damping ratio -Re s / |s|"),
        "all_eigenvalue_real": _var(lead + ("eigenvalue",), all_vals.real, "1/s", "real part of every structural eigenvalue (Im s >= 0), NaN padded"),
        "all_eigenvalue_imag": _var(lead + ("eigenvalue",), all_vals.imag, "rad/s", "imaginary part of every structural eigenvalue, NaN padded"),
        "flutter_speed": _var((), nan(res.flutter_speed), "m/s", "flutter speed (NaN: none in the range)"),
        "flutter_frequency_hz": _var((), nan(res.flutter_frequency_hz), "Hz", "frequency at flutter"),
        "divergence_speed": _var((), nan(res.divergence_speed), "m/s", "divergence speed (NaN: none in the range)"),
        "u0": _var((), nan(res.u0), "m/s", "prestress speed U0 of the incremental approach (NaN: not used)"),
        "failed_speed": _var(("failed",), np.asarray(res.failed_speeds, float), "m/s", "speeds where the analysis stopped"),
    }
    cr = getattr(res, "crossings", ())
    data |= {
        "crossing_speed": _var(("crossing",), np.array([c.speed for c in cr], float), "m/s",
                               "speed of each crossing of the imaginary axis by an oscillatory branch"),
        "crossing_frequency_hz": _var(("crossing",), np.array([c.frequency_hz for c in cr], float), "Hz",
                                      "frequency of the branch at the crossing"),
        "crossing_kind": _var(("crossing",), np.array([c.kind for c in cr], dtype=str), None,
                              "onset (the branch turns unstable as the speed rises) or offset (stable again)"),
        "crossing_branch": _var(("crossing",), np.array([c.branch for c in cr], np.int32), None,
                                "the tracked branch that crosses (from 1)"),
        "crossing_refined": _var(("crossing",), np.array([c.refined for c in cr], bool), None,
                                 "refined to the speed tolerance (else interpolated between two speeds)"),
    }
    coords = {"speed": ("speed", speeds, {"units": "m/s", "long_name": "airspeed"}),
              "branch": ("branch", np.arange(1, nb + 1), {"long_name": "tracked branch, from 1"}),
              "branch_kind": ("branch", np.array(res.branch_kinds, dtype=str), {"long_name": "kind of the branch's mode at the first speed"}),
              "branch_order": ("branch", np.array(res.branch_orders, np.int32), {"long_name": "order of the branch's mode within its kind"}),
              "branch_label": ("branch", np.array([f"{k} {o}" for k, o in zip(res.branch_kinds, res.branch_orders)], dtype=str))}
    beam = _flutter_beam(res, case)
    if beam is not None:
        data |= _geometry(beam)
        coords |= _coords(beam) | {"dof": ("dof", DOF)}
        eqs = [p.equilibrium for p in pts]
        if all(e is not None for e in eqs) and eqs:
            data |= _state_vars(beam, [e.state for e in eqs], lead, prefix="equilibrium_")
            data["equilibrium_speed"] = _var(lead, [e.speed for e in eqs], "m/s", "airspeed of the equilibrium linearised about")
        if res.flutter_vector is not None:
            phi = np.zeros((beam.n_node, 6), complex)
            phi[1:] = np.asarray(res.flutter_vector).reshape(-1, 6)
            data["flutter_shape_real"] = _var(("node", "dof"), phi.real, "1", "flutter eigenvector (structural part), real part")
            data["flutter_shape_imag"] = _var(("node", "dof"), phi.imag, "1", "flutter eigenvector (structural part), imaginary part")
        if res.flutter_equilibrium is not None:
            eq = res.flutter_equilibrium
            data |= _state_vars(beam, [eq.state], prefix="flutter_equilibrium_")
            data["flutter_equilibrium_speed"] = _var((), eq.speed, "m/s", "airspeed of the equilibrium at flutter")
    ds = xr.Dataset(data, coords=coords)
    ds.attrs = {"approach": res.approach, "lift_deficiency": res.lift_deficiency,
                "flutter_mode": res.flutter_mode or "", "messages": "\n".join(res.messages)}
    return ds


def _flutter_beam(res, case):
    for e in [res.flutter_equilibrium] + [p.equilibrium for p in res.points]:
        if e is not None:
            return e.beam
    if case is not None:
        from flexwing.structure.mesh import build_beam

        return build_beam(case)
    return None


def flutter_from(ds, case, beam):
    from flexwing.results.flutter import FlutterResult, SpeedPoint
    from flexwing.solvers.eigen import Eigen
    from flexwing.structure.beam import BeamState

    speeds = np.asarray(ds["speed"].values, float)
    allv = ds["all_eigenvalue_real"].values + 1j * ds["all_eigenvalue_imag"].values
    points = []
    for i, U in enumerate(speeds):
        v = allv[i][~np.isnan(allv[i].real)]
        eq = None
        if "equilibrium_position" in ds and beam is not None:
            st = BeamState(np.asarray(ds["equilibrium_position"].values[i], float), np.asarray(ds["equilibrium_rotation"].values[i], float))
            eq = _equilibrium(case, beam, st, ds["equilibrium_speed"].values[i])
        points.append(SpeedPoint(float(U), Eigen(v, np.zeros((0, v.size), complex), float(U)), eq))
    opt = lambda name: None if np.isnan(float(ds[name].values)) else float(ds[name].values)  # noqa: E731
    vec = None
    if "flutter_shape_real" in ds:
        vec = (ds["flutter_shape_real"].values + 1j * ds["flutter_shape_imag"].values)[1:].reshape(-1)
    fl_eq = None
    if "flutter_equilibrium_position" in ds and beam is not None:
        fl_eq = _equilibrium(case, beam, _state(ds, "flutter_equilibrium_"), ds["flutter_equilibrium_speed"].values)
    messages = ds.attrs.get("messages", "")
    kinds = tuple(str(k) for k in ds["branch_kind"].values)
    orders = tuple(int(o) for o in ds["branch_order"].values)
    crossings = ()
    if "crossing_speed" in ds:
        from flexwing.results.flutter import Crossing

        crossings = tuple(
            Crossing(float(u), float(f), kinds[int(b) - 1], str(k), int(b), orders[int(b) - 1], bool(r))
            for u, f, k, b, r in zip(ds["crossing_speed"].values, ds["crossing_frequency_hz"].values,
                                     ds["crossing_kind"].values, ds["crossing_branch"].values,
                                     ds["crossing_refined"].values))
    return FlutterResult(
        approach=str(ds.attrs.get("approach", "")), u0=opt("u0"), points=tuple(points),
        branches=ds["eigenvalue_real"].values + 1j * ds["eigenvalue_imag"].values,
        branch_kinds=kinds, branch_orders=orders,
        flutter_speed=opt("flutter_speed"), flutter_frequency_hz=opt("flutter_frequency_hz"),
        flutter_mode=str(ds.attrs.get("flutter_mode", "")) or None, divergence_speed=opt("divergence_speed"),
        flutter_equilibrium=fl_eq, flutter_vector=vec,
        failed_speeds=tuple(float(u) for u in ds["failed_speed"].values),
        messages=tuple(messages.split("\n")) if messages else (),
        lift_deficiency=str(ds.attrs.get("lift_deficiency", "jones")), crossings=crossings)


def flutter_tables(ds) -> dict[str, list[dict]]:
    v = lambda name: ds[name].values  # noqa: E731
    rows = []
    for i, u in enumerate(v("speed")):
        for j, b in enumerate(v("branch")):
            rows.append({"speed_m_s": u, "branch": int(b), "kind": str(v("branch_kind")[j]),
                         "order": int(v("branch_order")[j]), "frequency_hz": v("frequency_hz")[i, j],
                         "damping_ratio": v("damping_ratio")[i, j], "eigenvalue_real_1_s": v("eigenvalue_real")[i, j],
                         "eigenvalue_imag_rad_s": v("eigenvalue_imag")[i, j]})
    return {"": rows}


# ---- flutter speed versus the prestress speed U0 (a document) ----------------------------------------


def is_flutter_u0(result, doc=None) -> bool:
    return result is None and isinstance(doc, dict) and isinstance(doc.get("u0_sweep"), list)


def flutter_u0_dataset(result, case=None, doc=None):
    xr = _xr()
    rows = doc["u0_sweep"]
    nan = lambda v: np.nan if v is None else float(v)  # noqa: E731
    lead = ("u0",)
    data = {"flutter_speed": _var(lead, [nan(r["flutter_speed"]) for r in rows], "m/s", "flutter speed (NaN: none)"),
            "flutter_frequency_hz": _var(lead, [nan(r["flutter_frequency_hz"]) for r in rows], "Hz", "frequency at flutter"),
            "flutter_mode": _var(lead, np.array([r["flutter_mode"] or "" for r in rows], dtype=str), None,
                                 "kind of the branch that flutters"),
            "divergence_speed": _var(lead, [nan(r["divergence_speed"]) for r in rows], "m/s", "divergence speed (NaN: none)"),
            "converged": _var(lead, np.array([bool(r["converged"]) for r in rows], bool), None,
                              "the prestressed equilibrium at U0 was found"),
            "message": _var(lead, np.array([r.get("message", "") for r in rows], dtype=str), None, "message")}
    ds = xr.Dataset(data, coords={"u0": ("u0", [float(r["u0"]) for r in rows],
                                         {"units": "m/s", "long_name": "prestress speed U0 of the incremental approach"})})
    ds.attrs = {"approach": str(doc.get("approach", "incremental")), "lift_deficiency": str(doc.get("lift_deficiency", ""))}
    return ds


def flutter_u0_from(ds, case=None, beam=None):
    opt = lambda x: None if np.isnan(x) else float(x)  # noqa: E731
    rows = []
    for i, u0 in enumerate(ds["u0"].values):
        r = {"u0": float(u0), "flutter_speed": opt(ds["flutter_speed"].values[i]),
             "flutter_frequency_hz": opt(ds["flutter_frequency_hz"].values[i]),
             "flutter_mode": str(ds["flutter_mode"].values[i]) or None,
             "divergence_speed": opt(ds["divergence_speed"].values[i]), "converged": bool(ds["converged"].values[i])}
        if str(ds["message"].values[i]):
            r["message"] = str(ds["message"].values[i])
        rows.append(r)
    return {"approach": ds.attrs.get("approach", "incremental"), "lift_deficiency": ds.attrs.get("lift_deficiency", ""),
            "u0_sweep": rows}


def flutter_u0_tables(ds) -> dict[str, list[dict]]:
    v = lambda name: ds[name].values  # noqa: E731
    return {"": [{"u0_m_s": float(u), "flutter_speed_m_s": float(fs), "flutter_frequency_hz": float(ff),
                  "flutter_mode": str(m), "divergence_speed_m_s": float(d), "converged": bool(c), "message": str(msg)}
                 for u, fs, ff, m, d, c, msg in zip(v("u0"), v("flutter_speed"), v("flutter_frequency_hz"),
                                                    v("flutter_mode"), v("divergence_speed"), v("converged"),
                                                    v("message"))]}
