"""Codec of a branch of limit cycles by continuation (``lco_branch``): one entry per periodic
orbit in the order the continuation found them, with its Floquet stability; the Hopf point the
branch starts from, the end of the branch and its message as attributes.

The orbits' start states (period-map coordinates) are not stored: the files describe the branch,
``continuation.npz`` of :func:`flexwing.analysis.periodic.lco_continuation`'s ``out=`` resumes it.
"""

from __future__ import annotations

import math

import numpy as np

from flexwing.io.results.common import _var, _xr

#: (units, long name) of the numeric fields of :class:`flexwing.results.limit_cycle_branch.Orbit`
_FIELDS = {
    "value": (None, "value of the continuation parameter"),
    "speed": ("m/s", "airspeed of the orbit"),
    "amplitude_flap": ("m", "half the peak-to-peak tip flap displacement over the orbit"),
    "amplitude_twist_deg": ("deg", "half the peak-to-peak tip twist over the orbit"),
    "frequency_hz": ("Hz", "frequency of the orbit, 1/T"),
    "floquet_max": (None, "largest non-trivial Floquet multiplier modulus (stable below 1)"),
    "mean_flap": ("m", "mean tip flap displacement over the orbit"),
    "mean_twist_deg": ("deg", "mean tip twist over the orbit"),
    "min_separation": (None, "least Riso separation point f'' over the strips and the orbit (NaN: no stall model)"),
}
_HOPF = ("value", "speed", "frequency_hz", "growth_slope", "flutter_speed", "flutter_frequency_hz", "curvature")
#: CSV column of a field whose name does not carry its unit
_COLUMN = {"speed": "speed_m_s", "amplitude_flap": "amplitude_flap_m", "mean_flap": "mean_flap_m"}


def is_lco_branch(result, doc=None) -> bool:
    return type(result).__name__ == "LimitCycleBranch"


def _f(v) -> float:
    return float(v) if v is not None else math.nan


def lco_branch_dataset(res, case=None, doc=None):
    xr = _xr()
    orbits = list(res.orbits)
    lead = ("orbit",)
    data = {}
    for name, (units, long_name) in _FIELDS.items():
        long = f"value of {res.parameter}" if name == "value" else long_name
        data[name] = _var(lead, np.array([_f(getattr(o, name)) for o in orbits], float), units, long)
    data["stable"] = _var(lead, np.array([bool(o.stable) for o in orbits], bool), None,
                          "every non-trivial Floquet multiplier inside the unit circle")
    data["special"] = _var(lead, np.array([o.special or "" for o in orbits], dtype=str), None,
                           "fold, period-doubling, neimark-sacker or branch-point at a special orbit, else empty")
    data["iterations"] = _var(lead, np.array([int(o.iterations) for o in orbits], np.int32), None,
                              "iterations of the shooting corrector")
    k = max([len(o.multipliers) for o in orbits] + [0])
    mu = np.full((len(orbits), k), complex(math.nan))
    for i, o in enumerate(orbits):
        mu[i, : len(o.multipliers)] = o.multipliers
    data["multiplier_real"] = _var(("orbit", "multiplier"), mu.real, None,
                                   "largest non-trivial Floquet multipliers by modulus, real part (NaN: none)")
    data["multiplier_imag"] = _var(("orbit", "multiplier"), mu.imag, None, "the same, imaginary part")
    h = res.hopf
    attrs = {"parameter": res.parameter, "end": res.end, "message": res.message,
             "steps_per_period": int(res.steps_per_period), "hopf_kind": h.kind,
             "hopf_eigenvalue_real": float(np.real(h.eigenvalue)), "hopf_eigenvalue_imag": float(np.imag(h.eigenvalue))}
    for name in _HOPF:
        attrs[f"hopf_{name}"] = _f(getattr(h, name))
    coords = {"orbit": ("orbit", np.arange(len(orbits)), {"long_name": "orbit, in the order the branch was followed"}),
              "multiplier": ("multiplier", np.arange(k), {"long_name": "Floquet multiplier, by decreasing modulus"})}
    ds = xr.Dataset(data, coords=coords)
    ds.attrs = attrs
    return ds


def lco_branch_from(ds, case=None, beam=None):
    from flexwing.results.limit_cycle_branch import HopfPoint, LimitCycleBranch, Orbit

    a = ds.attrs

    def opt(key):
        v = float(a[key])
        return None if math.isnan(v) else v

    hopf = HopfPoint(str(a["parameter"]), float(a["hopf_value"]), float(a["hopf_speed"]), float(a["hopf_frequency_hz"]),
                     complex(float(a["hopf_eigenvalue_real"]), float(a["hopf_eigenvalue_imag"])),
                     float(a["hopf_growth_slope"]), np.zeros(0), opt("hopf_flutter_speed"),
                     opt("hopf_flutter_frequency_hz"), str(a["hopf_kind"]), float(a["hopf_curvature"]))
    mu = ds["multiplier_real"].values + 1j * ds["multiplier_imag"].values
    orbits = []
    for i in range(ds.sizes["orbit"]):
        kw = {n: float(ds[n].values[i]) for n in _FIELDS}
        m = mu[i][np.isfinite(mu[i])]
        special = str(ds["special"].values[i]) or None
        orbits.append(Orbit(kw["value"], kw["speed"], kw["amplitude_flap"], kw["amplitude_twist_deg"],
                            kw["frequency_hz"], bool(ds["stable"].values[i]), kw["floquet_max"], m,
                            mean_flap=kw["mean_flap"], mean_twist_deg=kw["mean_twist_deg"],
                            min_separation=kw["min_separation"], special=special,
                            iterations=int(ds["iterations"].values[i])))
    return LimitCycleBranch(case, str(a["parameter"]), hopf, tuple(orbits), str(a["end"]), str(a["message"]),
                            int(a["steps_per_period"]))


def lco_branch_tables(ds) -> dict[str, list[dict]]:
    rows = []
    for i in range(ds.sizes["orbit"]):
        row = {"orbit": i}
        for name in _FIELDS:
            if name == "value" and ds.attrs.get("parameter") == "flight.speed":
                continue
            row[_COLUMN.get(name, name)] = float(ds[name].values[i])
        row["stable"] = bool(ds["stable"].values[i])
        row["special"] = str(ds["special"].values[i])
        rows.append(row)
    return {"": rows}
