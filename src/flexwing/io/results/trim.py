"""Codec of trims of a free aircraft (``trim``) and trims over speeds (``trim_path``): the deformed
aircraft as a static equilibrium (:mod:`flexwing.io.results.static`) with the trim variables."""

from __future__ import annotations

import json

from flexwing.io.results.common import _var
from flexwing.io.results.static import path_dataset, path_tables, static_dataset, static_from, static_tables

_IMBALANCE = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")


def is_trim(result, doc=None) -> bool:
    from flexwing.results.trim import TrimResult

    return isinstance(result, TrimResult)


def is_trim_path(result, doc=None) -> bool:
    from flexwing.results.trim import TrimResult

    return isinstance(result, (list, tuple)) and bool(result) and all(isinstance(r, TrimResult) for r in result)


def _trim_vars(results, lead=()):
    one = not lead
    pick = (lambda f: f(results[0])) if one else (lambda f: [f(r) for r in results])
    first = results[0]
    data = {
        "alpha_deg": _var(lead, pick(lambda r: r.alpha_deg), "deg", "attitude: pitch of the reference section"),
        "load_factor": _var(lead, pick(lambda r: r.load_factor), "1", "load factor"),
        "trim_converged": _var(lead, pick(lambda r: bool(r.converged)), None, "trim converged"),
        "pitch_rate": _var(lead, pick(lambda r: r.pitch_rate), "rad/s", "steady pitch rate (pull-up)"),
        "path_angle_deg": _var(lead, pick(lambda r: r.path_angle_deg), "deg",
                               "flight path angle above the horizontal (< 0: a glide)"),
    }
    for name in first.thrust:
        data[f"thrust__{name}"] = _var(lead, pick(lambda r, n=name: r.thrust[n]), "N", f"thrust {name}")
    for name in first.controls:
        data[f"control__{name}"] = _var(lead, pick(lambda r, n=name: r.controls[n]), "deg", f"deflection of {name}")
    for k in _IMBALANCE:
        unit = "N" if k.startswith("F") else "N m"
        data[f"imbalance_{k}"] = _var(lead, pick(lambda r, k=k: r.imbalance.get(k, 0.0)), unit,
                                      f"unbalanced {k} of the whole aircraft (about the reference point)")
    return data


def trim_dataset(res, case=None, doc=None):
    ds = static_dataset(res.equilibrium, case, doc)
    ds = ds.assign(_trim_vars([res]))
    ds.attrs |= {"trim_message": res.message, "rigid": int(bool(res.rigid)), "trimmed": json.dumps(list(res.trimmed)),
                 "trim_iterations": int(res.iterations)}
    return ds


def trim_path_dataset(path, case=None, doc=None):
    ds = path_dataset([r.equilibrium for r in path], case, doc)
    ds = ds.assign(_trim_vars(list(path), ("speed",)))
    ds.attrs |= {"rigid": int(bool(path[0].rigid)), "trimmed": json.dumps(list(path[0].trimmed))}
    return ds


def _trim_from(ds, case, beam, eq):
    from flexwing.results.trim import TrimResult

    thrust = {k[len("thrust__"):]: float(ds[k].values) for k in ds.data_vars if k.startswith("thrust__")}
    controls = {k[len("control__"):]: float(ds[k].values) for k in ds.data_vars if k.startswith("control__")}
    return TrimResult(case=case, speed=eq.speed, load_factor=float(ds["load_factor"].values),
                      rigid=bool(ds.attrs.get("rigid", 0)), converged=bool(ds["trim_converged"].values),
                      iterations=int(ds.attrs.get("trim_iterations", eq.iterations)), residual_norm=eq.residual_norm,
                      message=str(ds.attrs.get("trim_message", eq.message)), alpha_deg=float(ds["alpha_deg"].values),
                      thrust=thrust, controls=controls, equilibrium=eq,
                      imbalance={k: float(ds[f"imbalance_{k}"].values) for k in _IMBALANCE},
                      trimmed=tuple(json.loads(ds.attrs.get("trimmed", "[]"))),
                      pitch_rate=float(ds["pitch_rate"].values),
                      path_angle_deg=float(ds["path_angle_deg"].values) if "path_angle_deg" in ds else 0.0)


def trim_from(ds, case, beam):
    return _trim_from(ds, case, beam, static_from(ds, case, beam))


def trim_path_from(ds, case, beam):
    out = []
    for i in range(ds.sizes["speed"]):
        sub = ds.isel(speed=i)
        out.append(_trim_from(sub, case, beam, static_from(sub, case, beam)))
    return out


def _trim_columns(ds, i=None):
    def v(name):
        x = ds[name].values
        return x if i is None else x[i]

    row = {"alpha_deg": float(v("alpha_deg")), "load_factor": float(v("load_factor"))}
    if "path_angle_deg" in ds:
        row["path_angle_deg"] = float(v("path_angle_deg"))
    row |= {f"thrust_{k[len('thrust__'):]}_N": float(v(k)) for k in ds.data_vars if k.startswith("thrust__")}
    row |= {f"{k[len('control__'):]}_deg": float(v(k)) for k in ds.data_vars if k.startswith("control__")}
    return row


def trim_tables(ds):
    out = static_tables(ds)
    out["_trim"] = [_trim_columns(ds)]
    return out


def trim_path_tables(ds):
    rows = path_tables(ds)[""]
    return {"": [r | _trim_columns(ds, i) for i, r in enumerate(rows)]}
