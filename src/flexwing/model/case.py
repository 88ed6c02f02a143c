"""The analysis case as data: frozen dataclasses in SI units, no numerics.

A :class:`Case` is what a case file (TOML) describes once validated by
:mod:`flexwing.io.case_file`.  Frames: global x chordwise aft (free stream), y
spanwise root to tip, z up.  The section frame of the undeformed straight wing
coincides with the global one: e1 chordwise aft, e2 along the reference line,
e3 up.  A positive rotation about +y (e2) is nose-up.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Optional

Vec2 = tuple[float, float]
Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class Section:
    """Cross-section properties (one station).  ``eta`` is the span fraction."""

    chord: float
    GJ: float
    EI_flap: float
    EI_lag: float
    mass: float
    inertia_twist: float
    elastic_axis: float = 0.5
    mass_axis: float = 0.5
    aero_center: float = 0.25
    EA: Optional[float] = None
    GA_chord: Optional[float] = None
    GA_flap: Optional[float] = None
    inertia_flap: float = 0.0
    inertia_lag: float = 0.0
    stiffness: Optional[tuple[tuple[float, ...], ...]] = None
    twist_deg: float = 0.0
    eta: float = 0.0
    airfoil: Optional[str] = None  # a station's own airfoil ([[sections]] only; None: the case's)

    @property
    def mass_offset(self) -> float:
        """Chordwise distance (m, aft positive) from the elastic axis to the centre of mass."""
        return (self.mass_axis - self.elastic_axis) * self.chord


@dataclass(frozen=True)
class Wing:
    """Reference line and mesh density.  ``reference_line`` is a list of keypoints (m)."""

    reference_line: tuple[Vec3, ...]
    elements: int
    sections: tuple[Section, ...]

    @property
    def span(self) -> float:
        import math

        pts = self.reference_line
        return sum(math.dist(a, b) for a, b in zip(pts[:-1], pts[1:]))


@dataclass(frozen=True)
class Store:
    """Concentrated mass.  ``offset`` = [aft of the elastic axis, above it] (m);
    ``inertia`` about the store's centre of mass in section axes [x, y, z] (kg m^2)."""

    eta: float
    mass: float
    offset: Vec2 = (0.0, 0.0)
    inertia: Vec3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class PointLoad:
    """Prescribed point load at span fraction ``eta``; ``follower`` turns it with the section."""

    eta: float
    force: Vec3 = (0.0, 0.0, 0.0)
    moment: Vec3 = (0.0, 0.0, 0.0)
    follower: bool = False


@dataclass(frozen=True)
class Flight:
    speed: float = 0.0
    density: float = 1.225
    root_aoa_deg: float = 0.0
    gravity: float = 9.80665


@dataclass(frozen=True)
class Damping:
    """Structural damping: modal ratios (lowest modes first, or by mode kind) and/or Rayleigh
    coefficients."""

    ratios: tuple[float, ...] = ()
    flap_ratio: float | None = None
    lag_ratio: float | None = None
    twist_ratio: float | None = None
    kind_modes: int = 10
    rayleigh_mass: float = 0.0
    rayleigh_stiffness: float = 0.0

    @property
    def by_kind(self) -> dict[str, float] | None:
        """{kind: ratio} when the ratios are given by mode kind, else None."""
        given = {k: getattr(self, f"{k}_ratio") for k in ("flap", "lag", "twist")}
        if all(v is None for v in given.values()):
            return None
        return {k: (0.0 if v is None else float(v)) for k, v in given.items()}


@dataclass(frozen=True)
class Aero:
    """Aerodynamic model choice: airfoil (built-in name or path), model name, constants."""

    airfoil: str = "flat_plate"
    model: str = "steady"
    constants: tuple[tuple[str, float], ...] = ()
    apparent_mass: bool = False  # the flat plate's added mass (Theodorsen's acceleration terms)

    def constant(self, name: str, default: float) -> float:
        return dict(self.constants).get(name, default)


@dataclass(frozen=True)
class Solver:
    """Newton options for the nonlinear solvers (case file table ``[solver]``)."""

    tolerance: float = 1e-9  # relative residual norm
    max_iterations: int = 25  # per load step
    load_steps: int = 1  # initial number of load increments
    max_cutbacks: int = 12  # halvings of the load step before giving up
    adaptive: bool = True  # False: no automatic load stepping (one step of the given size)


@dataclass(frozen=True)
class Case:
    wing: Wing
    title: str = ""
    stores: tuple[Store, ...] = ()
    loads: tuple[PointLoad, ...] = ()
    flight: Flight = field(default_factory=Flight)
    damping: Damping = field(default_factory=Damping)
    aero: Aero = field(default_factory=Aero)
    solver: Solver = field(default_factory=Solver)
    source: str = ""  # the case file's text (for traceability of results)

    def with_speed(self, speed: float) -> "Case":
        return replace(self, flight=replace(self.flight, speed=float(speed)))
