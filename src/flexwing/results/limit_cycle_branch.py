"""Branches of limit cycles by continuation (:func:`flexwing.analysis.periodic.lco_continuation`):
the Hopf point a branch starts from, its orbits with their Floquet stability, and its JSON document.

Amplitudes are half the peak-to-peak excursion over the orbit of the tip flap displacement (m)
and the tip twist (deg), as :func:`flexwing.results.limit_cycle.detect_limit_cycle` measures them
on a time history (from the N samples of the period by trigonometric interpolation); frequency
1/T; ``floquet_max`` the largest non-trivial Floquet multiplier modulus (stable below 1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from flexwing.solvers.continuation import FOLD
from flexwing.solvers.periodic import NEIMARK_SACKER, PERIOD_DOUBLING

SPEED = "flight.speed"

#: names of the ends of a branch, for the document and the command line
END_NAMES = {PERIOD_DOUBLING: "period-doubling", NEIMARK_SACKER: "torus", "max-points": "max-orbits",
             "parameter-bound": "parameter-bound", "solver-failure": "solver-failure", "hopf": "hopf",
             "period-unbounded": "period-unbounded"}
#: what each end means
END_REASONS = {"period-doubling": "a Floquet multiplier crosses -1 (period doubling)",
               "torus": "a complex pair of Floquet multipliers crosses the unit circle (Neimark-Sacker: a torus)",
               "max-orbits": "the number of orbits asked for is reached",
               "parameter-bound": "the branch leaves the parameter range",
               "hopf": "the orbits shrink back to the equilibrium",
               "period-unbounded": "the period grows without bound",
               "solver-failure": "the shooting corrector failed"}


@dataclass(frozen=True, eq=False)
class HopfPoint:
    """The Hopf point the branch starts from (``value`` of the parameter; ``speed`` m/s)."""

    parameter: str
    value: float
    speed: float
    frequency_hz: float
    eigenvalue: complex
    growth_slope: float  # d sigma / d lam of the critical eigenvalue (1/s per unit of lam)
    vector: np.ndarray = field(repr=False)  # eigenvector in the period map's coordinates
    flutter_speed: float | None = None  # flutter_sweep's (approach "nonlinear"), for comparison
    flutter_frequency_hz: float | None = None
    kind: str = "unknown"  # supercritical, subcritical (from the branch), degenerate, unknown
    curvature: float = math.nan  # c in lam - lam_H = c A^2, A the tip twist amplitude in deg


@dataclass(frozen=True, eq=False)
class Orbit:
    """One periodic orbit of the branch (amplitudes: half peak-to-peak at the tip)."""

    value: float  # the parameter's
    speed: float
    amplitude_flap: float  # m
    amplitude_twist_deg: float
    frequency_hz: float
    stable: bool
    floquet_max: float  # largest non-trivial |mu|
    multipliers: np.ndarray = field(repr=False)  # the largest non-trivial ones, by modulus
    trivial_multiplier: complex = complex(math.nan)
    mean_flap: float = math.nan
    mean_twist_deg: float = math.nan
    min_separation: float = math.nan  # least Risø f'' over the strips and the cycle
    special: str | None = None  # fold, period-doubling, neimark-sacker for a refined special point
    state: np.ndarray | None = field(default=None, repr=False)  # the orbit's start (period map coordinates)
    iterations: int = 0  # of the shooting corrector

    @property
    def period(self) -> float:
        return 1.0 / self.frequency_hz


@dataclass(frozen=True, eq=False)
class LimitCycleBranch:
    """The branch of limit cycles from a Hopf point (:func:`~flexwing.analysis.periodic.lco_continuation`)."""

    case: object = field(repr=False)
    parameter: str
    hopf: HopfPoint
    orbits: tuple[Orbit, ...]
    end: str  # max-orbits, parameter-bound, period-doubling, torus, hopf, period-unbounded, solver-failure
    message: str
    steps_per_period: int
    statistics: dict = field(default_factory=dict)

    @property
    def folds(self) -> tuple[Orbit, ...]:
        return tuple(o for o in self.orbits if o.special == FOLD)

    def special(self, kind: str) -> tuple[Orbit, ...]:
        return tuple(o for o in self.orbits if o.special == kind)

    @property
    def values(self) -> np.ndarray:
        return np.array([o.value for o in self.orbits])


def _num(v):
    return float(v) if v is not None and math.isfinite(v) else None


def branch_document(result: LimitCycleBranch) -> dict:
    """The JSON document of a branch: ``{"hopf": {"speed", "frequency_hz", "kind"}, "branch":
    [{"speed", "amplitude_flap", "amplitude_twist_deg", "frequency_hz", "stable", "floquet_max"}...],
    "folds": [{"speed", "amplitude_twist_deg"}...], "end": "reason"}``.  For a parameter other
    than the speed, ``"parameter"`` names it and every entry also has its ``"value"``."""
    other = result.parameter != SPEED
    h = result.hopf

    def entry(o: Orbit) -> dict:
        e = {"speed": _num(o.speed), "amplitude_flap": _num(o.amplitude_flap),
             "amplitude_twist_deg": _num(o.amplitude_twist_deg), "frequency_hz": _num(o.frequency_hz),
             "stable": bool(o.stable), "floquet_max": _num(o.floquet_max)}
        if other:
            e["value"] = _num(o.value)
        return e

    hopf = {"speed": _num(h.speed), "frequency_hz": _num(h.frequency_hz), "kind": h.kind}
    if other:
        hopf["value"] = _num(h.value)
    folds = []
    for o in result.folds:
        f = {"speed": _num(o.speed), "amplitude_twist_deg": _num(o.amplitude_twist_deg)}
        if other:
            f["value"] = _num(o.value)
        folds.append(f)
    doc = {"hopf": hopf, "branch": [entry(o) for o in result.orbits], "folds": folds, "end": result.end}
    if other:
        doc["parameter"] = result.parameter
    return doc
