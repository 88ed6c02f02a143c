"""The analysis case as data: frozen dataclasses in SI units, no numerics.

A :class:`Case` is what a case file (TOML) describes once validated by
:mod:`flexwing.io.case_file`: a structure of named :class:`Member` beams, the
:class:`Joint` s that tie them and the :class:`Clamp` s that hold them (topology and
boundary conditions are data), with stores, loads, flight condition and options.
Frames: global x chordwise aft (free stream), y spanwise root to tip, z up.  The
section frame of an undeformed member along +y coincides with the global one: e1
chordwise aft, e2 along the reference line, e3 up.  A positive rotation about +y
(e2) is nose-up.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from enum import Enum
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
class Member:
    """One beam of the structure: a wing, a tail, a boom, a pod, a hinged tip.

    ``reference_line`` is a list of keypoints in global axes (m), joined by straight segments;
    ``sections`` are the section stations along it (``eta`` = arc-length fraction from its first
    keypoint); ``aero`` says whether it carries aerodynamic strips; ``airfoil`` (None: the case's
    ``aero.airfoil``) is the airfoil of its strips unless a station names its own.  ``inertia``
    is how its elements carry their distributed inertia: ``"lumped"`` (rigid bodies at the nodes),
    ``"lumped-corrected"`` (the same bodies with the trapezoidal rule's end correction,
    :func:`flexwing.structure.mesh.half_element_arm`), ``"consistent"`` or ``"cubic"`` (the
    centre-of-mass line interpolated linearly or by cubic Hermite polynomials between the nodes,
    :mod:`flexwing.structure.inertia`)."""

    name: str
    reference_line: tuple[Vec3, ...]
    elements: int
    sections: tuple[Section, ...]
    aero: bool = True
    airfoil: Optional[str] = None
    inertia: str = "lumped"

    @property
    def span(self) -> float:
        """Length of the reference line (m)."""
        import math

        pts = self.reference_line
        return sum(math.dist(a, b) for a, b in zip(pts[:-1], pts[1:]))


@dataclass(frozen=True)
class MemberPoint:
    """A point of a member: ``eta`` is the arc-length fraction along its reference line."""

    member: str
    eta: float

    def __str__(self) -> str:
        return f"{self.member}:{float(self.eta)!r}"


class JointKind(Enum):
    RIGID = "rigid"  # the two points move as one (one node)
    HINGE = "hinge"  # one relative rotation about an axis is free (with its spring)


@dataclass(frozen=True)
class Joint:
    """Ties a point of one member to a point of another; the two points coincide.

    A hinge leaves the rotation about ``axis`` (global axes, undeformed; it turns with the first
    point's section) free, restrained by a rotational spring ``stiffness`` (N m/rad) and dashpot
    ``damping`` (N m s/rad)."""

    a: MemberPoint
    b: MemberPoint
    kind: JointKind = JointKind.RIGID
    axis: Vec3 = (1.0, 0.0, 0.0)
    stiffness: float = 0.0
    damping: float = 0.0


@dataclass(frozen=True)
class Clamp:
    """A point of a member fixed in space (position and rotation); ``flight.root_aoa_deg``
    pitches the structure about the first clamp."""

    at: MemberPoint


@dataclass(frozen=True)
class Store:
    """Concentrated mass on ``member`` (None: the first) at ``eta``.  ``offset`` = [aft of the
    elastic axis, above it] (m), or ``offset_xyz`` = [aft, spanwise (outboard), above] when given;
    ``inertia`` about the store's centre of mass in section axes [x, y, z] (kg m^2), with the
    ``inertia_products`` [J_xy, J_xz, J_yz]: the off-diagonal entries of that tensor
    (J_xy = -integral of x y dm)."""

    eta: float
    mass: float
    offset: Vec2 = (0.0, 0.0)
    inertia: Vec3 = (0.0, 0.0, 0.0)
    member: Optional[str] = None
    offset_xyz: Optional[Vec3] = None
    inertia_products: Vec3 = (0.0, 0.0, 0.0)

    @property
    def offset_vector(self) -> Vec3:
        """The centre of mass from the attachment, section axes [aft, spanwise, up] (m)."""
        if self.offset_xyz is not None:
            return tuple(float(v) for v in self.offset_xyz)
        return (float(self.offset[0]), 0.0, float(self.offset[1]))

    @property
    def inertia_tensor(self):
        """The 3 x 3 inertia tensor about the centre of mass, section axes (kg m^2), as nested tuples."""
        (a, b, c), (xy, xz, yz) = self.inertia, self.inertia_products
        return ((a, xy, xz), (xy, b, yz), (xz, yz, c))


@dataclass(frozen=True)
class PointLoad:
    """Prescribed point load on ``member`` (None: the first) at ``eta``; ``follower`` turns it
    with the section."""

    eta: float
    force: Vec3 = (0.0, 0.0, 0.0)
    moment: Vec3 = (0.0, 0.0, 0.0)
    follower: bool = False
    member: Optional[str] = None


@dataclass(frozen=True)
class Flight:
    """Free stream (along +x), air density, root angle of attack, and gravity: ``gravity`` (m/s^2)
    along the unit ``gravity_direction`` in global axes (down, -z, by default; a wing mounted
    span-vertical in a wind tunnel has it along the span).  ``path_angle_deg``: the flight path
    angle above the horizontal that the trim of a free aircraft with a thrust to trim flies (a
    climb > 0, a descent < 0; :mod:`flexwing.analysis.trim`)."""

    speed: float = 0.0
    density: float = 1.225
    root_aoa_deg: float = 0.0
    gravity: float = 9.80665
    gravity_direction: Vec3 = (0.0, 0.0, -1.0)
    path_angle_deg: float = 0.0

    @property
    def gravity_vector(self) -> tuple[float, float, float]:
        """The gravitational acceleration (m/s^2), global axes."""
        import math

        d = tuple(float(v) for v in self.gravity_direction)
        n = math.sqrt(sum(v * v for v in d))
        return tuple(self.gravity * v / n for v in d)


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
    """Aerodynamic model choice: airfoil (built-in name or path), model name, constants, and the
    three-dimensional corrections of the strips: the induced angles of a lifting line on the deformed
    wing (``induced = "lifting-line"``, with its image in the plane y = 0 when ``mirror``), or a
    tip-loss factor on the circulatory lift (``tip_loss = "exponential"`` with ``tip_loss_tau``, or
    a table of (eta, factor) rows)."""

    airfoil: str = "flat_plate"
    model: str = "steady"
    constants: tuple[tuple[str, float], ...] = ()
    apparent_mass: bool = False  # the flat plate's added mass (Theodorsen's acceleration terms)
    induced: str = "none"  # "none" | "lifting-line"
    mirror: bool = True  # the lifting line's image in the plane y = 0 (wall, aircraft centre line)
    tip_loss: str = "none"  # "none" | "exponential"
    tip_loss_tau: Optional[float] = None
    tip_loss_table: tuple[tuple[float, float], ...] = ()  # (eta, factor) rows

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
    #: how a correction moves the structure: "nodal" adds it to the nodal positions, "strain"
    #: rebuilds the positions from the element strains (Residual.strain_update)
    update: str = "nodal"


@dataclass(frozen=True)
class Case:
    """The analysis case: a structure of ``members`` tied by ``joints`` and held by ``clamps``,
    its stores and loads, the flight condition and the model options."""

    members: tuple[Member, ...]
    joints: tuple[Joint, ...] = ()
    clamps: tuple[Clamp, ...] = ()
    title: str = ""
    stores: tuple[Store, ...] = ()
    loads: tuple[PointLoad, ...] = ()
    flight: Flight = field(default_factory=Flight)
    damping: Damping = field(default_factory=Damping)
    aero: Aero = field(default_factory=Aero)
    solver: Solver = field(default_factory=Solver)
    source: str = ""  # the case file's text (for traceability of results)
    body: Optional[object] = None  # free flight: a Body (flexwing.model.aircraft)
    controls: tuple = ()  # Control surfaces (flexwing.model.aircraft)
    thrusts: tuple = ()  # Thrust forces (flexwing.model.aircraft)

    @property
    def is_free(self) -> bool:
        """Whether the structure flies free (a [body] table: no clamp holds it)."""
        return self.body is not None

    @property
    def reference_point(self) -> "MemberPoint":
        """The point the structure is pitched about and held by: the first clamp, or the body's
        reference point (the first member's first point by default)."""
        if self.clamps:
            return self.clamps[0].at
        if self.body is not None and self.body.reference is not None:
            return self.body.reference
        return MemberPoint(self.members[0].name, 0.0)

    def stiffened(self, factor: float) -> "Case":
        """The case with every member's stiffness (GJ, EI, EA and GA where given, the full matrix)
        multiplied by ``factor``: the aircraft "made rigid" for comparison."""
        def section(s: Section) -> Section:
            scaled = {k: (None if getattr(s, k) is None else factor * getattr(s, k))
                      for k in ("GJ", "EI_flap", "EI_lag", "EA", "GA_chord", "GA_flap")}
            if s.stiffness is not None:
                scaled["stiffness"] = tuple(tuple(factor * v for v in row) for row in s.stiffness)
            return replace(s, **scaled)

        return replace(self, members=tuple(replace(m, sections=tuple(section(s) for s in m.sections))
                                           for m in self.members))

    def control_names(self) -> tuple[str, ...]:
        """The controls, each name once, in the order of their first surface."""
        return tuple(dict.fromkeys(c.name for c in self.controls))

    def thrust_names(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(t.name for t in self.thrusts))

    def with_speed(self, speed: float) -> "Case":
        return replace(self, flight=replace(self.flight, speed=float(speed)))

    def member(self, name: str | None) -> Member:
        """The member called ``name`` (None: the first)."""
        return named(self.members, name)

    @property
    def is_single_wing(self) -> bool:
        """One member clamped at its root and nothing else: what a ``[wing]`` table describes."""
        return (len(self.members) == 1 and not self.joints and len(self.clamps) == 1 and self.body is None
                and not self.controls and not self.thrusts
                and self.clamps[0].at == MemberPoint(self.members[0].name, 0.0))

    @property
    def wing(self) -> Member:
        """The wing of a one-member case (a ``[wing]`` case file: one member clamped at its root)."""
        if len(self.members) != 1:
            raise AttributeError(f"this case has {len(self.members)} members; use case.members or case.member(name)")
        return self.members[0]

    @property
    def length_scale(self) -> float:
        """A length of the structure (m): the total length of its members (a wing's span, whatever
        members it is cut into); scales translations in the solvers' convergence tests."""
        return sum(m.span for m in self.members)


def clamped_wing(wing: Member, **fields) -> Case:
    """A case of one member clamped at its root (eta = 0), the other fields as given."""
    return Case(members=(wing,), clamps=(Clamp(MemberPoint(wing.name, 0.0)),), **fields)


def named(items, name: str | None):
    """The item of ``items`` (members, or anything with a ``name``) called ``name``; None: the first."""
    if name is None:
        return items[0]
    for item in items:
        if item.name == name:
            return item
    raise KeyError(f"no member {name!r}; the members are {', '.join(m.name for m in items)}")
