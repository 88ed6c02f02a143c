"""The tables of one wing and its surroundings: ``[wing]``, ``[section]`` / ``[[sections]]``,
``[[store]]``, ``[[load]]``, ``[flight]``, ``[damping]``, ``[aero]`` and ``[solver]``."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Literal, Optional

import numpy as np
from pydantic import Field, ValidationInfo, field_validator, model_validator

from flexwing.io.schema.common import (AERO_MODELS, BUILTIN_AIRFOILS, INERTIA_DESCRIPTION, INERTIA_MODELS, NO_VALUE,
                                       WAGNER_A1, WAGNER_A2, InertiaKind, NonNegative, Row6, Table, Vec2, Vec3,
                                       check_inertia, check_line, did_you_mean, key, problem)


#: order of the rows/columns of the section stiffness matrix, and the scalar each diagonal entry stands for
STIFFNESS_ORDER = ("GA_chord", "EA", "GA_flap", "EI_flap", "GJ", "EI_lag")


class WingTable(Table):
    """``[wing]``: the reference line (elastic axis) and the mesh."""

    span: Optional[float] = key(
        "length of a straight wing along +y from the root; the reference line is then [[0,0,0],[0,span,0]]",
        None, unit="m", gt=0, default_text="(give span or reference_line)")
    reference_line: Optional[Annotated[list[Vec3], Field(min_length=2)]] = key(
        "keypoints [x, y, z] of the elastic axis, root first, joined by straight segments "
        "(swept, kinked or curved wings); instead of span", None, unit="m",
        default_text="(give span or reference_line)", allowed_text="at least 2 points, no zero-length segment")
    elements: int = key("number of beam elements along the reference line", ge=1)
    inertia: InertiaKind = key(
        INERTIA_DESCRIPTION, "lumped", allowed_text=" | ".join(INERTIA_MODELS))

    _inertia = field_validator("inertia", mode="before")(classmethod(lambda cls, v: check_inertia(v)))

    @field_validator("reference_line")
    @classmethod
    def _segments(cls, points):
        return check_line(points)

    @model_validator(mode="after")
    def _one_of_span_or_line(self):
        if self.span is None and self.reference_line is None:
            raise problem("is missing: give span (m) for a straight wing or reference_line for any other",
                          at=("span",))
        if self.span is not None and self.reference_line is not None:
            raise problem("give span or reference_line, not both", at=("reference_line",),
                          value=self.reference_line, hint="remove one of them")
        return self


class SectionTable(Table):
    """``[section]``: a uniform cross-section."""

    chord: float = key("chord length", unit="m", gt=0)
    elastic_axis: float = key("elastic axis (the reference line) from the leading edge", 0.5,
                              unit="chord fraction", ge=0, le=1)
    mass_axis: float = key("centre of mass from the leading edge", 0.5, unit="chord fraction", ge=0, le=1)
    aero_center: float = key("aerodynamic centre from the leading edge", 0.25, unit="chord fraction", ge=0, le=1)
    EA: Optional[float] = key("axial stiffness", None, unit="N", gt=0, default_text="effectively inextensible")
    GA_chord: Optional[float] = key("shear stiffness, chordwise", None, unit="N", gt=0,
                                    default_text="shear-rigid")
    GA_flap: Optional[float] = key("shear stiffness, vertical", None, unit="N", gt=0, default_text="shear-rigid")
    GJ: float = key("torsional stiffness", unit="N m^2", gt=0)
    EI_flap: float = key("flap bending stiffness, out of the wing plane", unit="N m^2", gt=0)
    EI_lag: float = key("lag bending stiffness, in the wing plane", unit="N m^2", gt=0)
    mass: float = key("mass per unit length (0: the mass is all in [[store]] point masses)", unit="kg/m", ge=0)
    inertia_twist: float = key(
        "mass moment of inertia per unit length about the elastic axis, including m d^2 of the "
        "centre-of-mass offset d", unit="kg m", ge=0)
    inertia_flap: float = key("rotary inertia per unit length about the chordwise axis, flap rotation", 0.0,
                              unit="kg m", ge=0)
    inertia_lag: float = key("rotary inertia per unit length about the vertical axis, lag rotation", 0.0,
                             unit="kg m", ge=0)
    twist_deg: float = key(
        "built-in (jig) twist of the section about the reference line, nose-up, on top of the root angle of "
        "attack; negative toward the tip is washout", 0.0, unit="deg", ge=-90, le=90)
    stiffness: Optional[Annotated[list[Row6], Field(min_length=6, max_length=6)]] = key(
        "full 6x6 section stiffness matrix, order [force e1 chordwise, e2 axial, e3 vertical, moment about e1 "
        "(flap bending), e2 (twist), e3 (lag bending)]; overrides EA, GA_*, GJ, EI_*", None,
        unit="N, N m, N m^2", default_text="from the scalars", allowed_text="6x6, symmetric, positive definite")

    @field_validator("stiffness")
    @classmethod
    def _spd(cls, rows):
        if rows is None:
            return rows
        K = np.array(rows, dtype=float)
        d = np.diag(K)
        for i in range(6):
            if d[i] <= 0:
                raise problem(f"diagonal entry ({STIFFNESS_ORDER[i]}) must be > 0", at=(i, i), value=rows[i][i],
                              hint="the matrix must be positive definite")
        scale = np.outer(np.sqrt(d), np.sqrt(d))
        for i in range(6):
            for j in range(i + 1, 6):
                if abs(K[i, j] - K[j, i]) > 1e-9 * scale[i, j]:
                    raise problem(f"is not symmetric: [{i}][{j}] = {rows[i][j]!r} but [{j}][{i}] = {rows[j][i]!r}",
                                  at=(i, j), value=rows[i][j])
        smallest = float(np.linalg.eigvalsh(K / scale).min())
        if smallest <= 1e-12:
            raise problem(f"is not positive definite (smallest eigenvalue of the diagonally scaled matrix: "
                          f"{smallest:.3g})", value=NO_VALUE, hint="check the coupling terms")
        return rows

    @model_validator(mode="after")
    def _inertia_about_centre_of_mass(self):
        d = (self.mass_axis - self.elastic_axis) * self.chord
        if self.inertia_twist < self.mass * d * d * (1 - 1e-12):
            raise problem(
                f"is below m d^2 = {self.mass * d * d:.4g} kg m of the centre-of-mass offset d = {d:.4g} m: the "
                "inertia about the centre of mass would be negative", at=("inertia_twist",), value=self.inertia_twist,
                hint="inertia_twist is about the elastic axis and includes m d^2")
        return self


def resolve_airfoil(value: str, info: ValidationInfo) -> str:
    """A built-in airfoil name as it is, or a polar file's absolute path (relative to the case file)."""
    if value in BUILTIN_AIRFOILS:
        return value
    base = Path((info.context or {}).get("base_dir") or ".")
    path = (base / value).expanduser() if value else base
    if path.is_file():
        return str(path.resolve())
    where = "is a folder" if path.is_dir() else "does not exist"
    raise problem(f"is neither a built-in airfoil ({', '.join(BUILTIN_AIRFOILS)}) nor a polar file "
                  f"({path.resolve()} {where})", value=value, hint=did_you_mean(value, BUILTIN_AIRFOILS))


def check_polar_file(value: str, path: str) -> str:
    """``path`` (``value`` resolved by :func:`resolve_airfoil`) if it is a built-in name or a
    readable polar file; else the polar's error, its file and line included.  The airfoils of
    members and stations are read here: their errors would otherwise surface where the strips
    are built, under the key alone."""
    if path in BUILTIN_AIRFOILS:
        return path
    from flexwing.errors import InputError

    from flexwing.aero.polar import load_polar

    try:
        load_polar(path)
    except InputError as exc:
        raise problem(f"is not a readable polar: {exc.key}: {exc.message}", value=value, hint=exc.hint) from None
    return path


class _Station(Table):
    eta: float = key("span fraction of this station (0 root, 1 tip); first 0, last 1, ascending",
                     unit="span fraction", ge=0, le=1)
    airfoil: Optional[str] = key(
        "airfoil of this station: built-in name or polar file (relative to the case file's folder); between "
        "two stations each strip takes the polar blended linearly between theirs", None,
        default_text="[aero] airfoil", allowed_text="a built-in name or an existing file")

    @field_validator("airfoil")
    @classmethod
    def _station_airfoil(cls, value, info: ValidationInfo):
        return None if value is None else check_polar_file(value, resolve_airfoil(value, info))


class StationTable(SectionTable, _Station):
    """``[[sections]]``: one station of a varying section (properties linear between stations)."""


class StoreTable(Table):
    """``[[store]]``: a concentrated mass (rigid body) attached to a member."""

    member: Optional[str] = key("the member it is attached to ([[member]] cases)", None,
                                default_text="the first member")
    eta: float = key("span fraction of the attachment along its member (0 root, 1 tip)", unit="span fraction",
                     ge=0, le=1)
    mass: float = key("store mass", unit="kg", gt=0)
    offset: Vec2 = key("centre of mass [aft of the elastic axis, above it]", [0.0, 0.0], unit="m")
    offset_xyz: Optional[Vec3] = key(
        "centre of mass from the attachment point in section axes [aft, spanwise (toward the member's end), "
        "above]: instead of offset, when it is off the section plane too", None, unit="m",
        default_text="[offset[0], 0, offset[1]]")
    inertia: Annotated[list[NonNegative], Field(min_length=3, max_length=3)] = key(
        "moments of inertia about the store's centre of mass, about section axes [x chordwise, y spanwise, "
        "z vertical]", [0.0, 0.0, 0.0], unit="kg m^2")
    inertia_products: Vec3 = key(
        "products of inertia about the centre of mass in section axes, the off-diagonal entries [J_xy, J_xz, "
        "J_yz] of its inertia tensor (J_xy = -integral of x y dm; a Nastran CONM2 card's I21, I31, I32 with "
        "their signs changed)", [0.0, 0.0, 0.0], unit="kg m^2")

    @model_validator(mode="after")
    def _one_offset_and_a_tensor(self):
        if self.offset_xyz is not None and "offset" in self.model_fields_set:
            raise problem("give offset [aft, above] or offset_xyz [aft, spanwise, above], not both",
                          at=("offset_xyz",), value=self.offset_xyz, hint="remove one of them")
        if any(self.inertia_products):
            (a, b, c), (xy, xz, yz) = self.inertia, self.inertia_products
            J = np.array([[a, xy, xz], [xy, b, yz], [xz, yz, c]], float)
            low = float(np.linalg.eigvalsh(J).min())
            if low < -1e-12 * max(float(np.abs(J).max()), 1e-300):
                raise problem(f"with these products the inertia tensor is not positive semidefinite (principal "
                              f"moment {low:.4g} kg m^2): not a body's inertia", at=("inertia_products",),
                              value=self.inertia_products, hint="check the signs and units of the products")
        return self


class LoadTable(Table):
    """``[[load]]``: a prescribed point load."""

    member: Optional[str] = key("the member it acts on ([[member]] cases)", None, default_text="the first member")
    eta: float = key("span fraction of the point of application along its member", unit="span fraction", ge=0,
                     le=1)
    force: Vec3 = key("force [x, y, z] (global axes, or section axes when follower)", [0.0, 0.0, 0.0], unit="N")
    moment: Vec3 = key("moment [x, y, z] (global axes, or section axes when follower)", [0.0, 0.0, 0.0],
                       unit="N m")
    follower: bool = key("true: the load turns with the section; false: fixed direction", False)


class FlightTable(Table):
    """``[flight]``: free stream and gravity."""

    speed: float = key("free-stream speed (along +x)", 0.0, unit="m/s", ge=0)
    density: float = key("air density", 1.225, unit="kg/m^3", ge=0)
    root_aoa_deg: float = key("angle of attack of the root section (pitch about +y, nose up)", 0.0, unit="deg",
                              ge=-90, le=90)
    gravity: float = key("gravitational acceleration (along gravity_direction); 0 switches gravity off", 9.80665,
                         unit="m/s^2", ge=0)
    gravity_direction: Vec3 = key(
        "direction of gravity in global axes (any length but zero): down, [0, 0, -1], for a wing in flight; "
        "along the span, [0, -1, 0], for a wing mounted span-vertical from a wind-tunnel floor", [0.0, 0.0, -1.0],
        allowed_text="not [0, 0, 0]")
    path_angle_deg: float = key(
        "flight path angle above the horizontal of the trim of a free aircraft whose thrust is trimmed (a climb > 0, "
        "a descent < 0); an aircraft without a thrust to trim climbs or glides at the angle trim finds", 0.0,
        unit="deg", default_text="0: level flight", gt=-90, lt=90)

    @field_validator("gravity_direction")
    @classmethod
    def _direction(cls, d):
        if not any(d):
            raise problem("is zero: gravity needs a direction", value=d,
                          hint="e.g. [0, 0, -1]; set gravity = 0 to switch it off")
        return d


class DampingTable(Table):
    """``[damping]``: structural damping."""

    ratios: list[Annotated[float, Field(ge=0, lt=1)]] = key(
        "modal damping ratios (fractions of critical), lowest modes first", [], default_text="[] (none)")
    flap_ratio: Optional[float] = key(
        "damping ratio of every flap mode among the lowest `kind_modes` (instead of `ratios`: each mode gets the "
        "ratio of its kind, by its largest strain-energy share)", None, ge=0, lt=1, default_text="none")
    lag_ratio: Optional[float] = key("damping ratio of every lag mode among the lowest `kind_modes`", None, ge=0,
                                     lt=1, default_text="none")
    twist_ratio: Optional[float] = key("damping ratio of every twist mode among the lowest `kind_modes`", None, ge=0,
                                       lt=1, default_text="none")
    kind_modes: int = key("how many of the lowest modes the ratios by kind apply to (the others, and the "
                          "axial modes, get none)", 10, ge=1, le=200)
    rayleigh_mass: float = key("Rayleigh coefficient of the mass matrix", 0.0, unit="1/s", ge=0)
    rayleigh_stiffness: float = key("Rayleigh coefficient of the stiffness matrix", 0.0, unit="s", ge=0)

    @model_validator(mode="after")
    def _one_way_of_giving_ratios(self):
        kinds = [k for k in ("flap_ratio", "lag_ratio", "twist_ratio") if getattr(self, k) is not None]
        if kinds and self.ratios:
            raise problem(f"given together with {', '.join(kinds)}: give the ratios in frequency order or by mode "
                          "kind, not both", at=("ratios",), value=self.ratios, hint="drop one of them")
        return self


_CONSTANT = dict(default=None, default_text="model default")
#: three-dimensional corrections of the strips (``[aero] induced``, ``tip_loss``)
INDUCED = ("none", "lifting-line")
TIP_LOSSES = ("none", "exponential")


class TipLossRowTable(Table):
    """``[[aero.tip_loss_table]]``: one row of a tabulated tip-loss factor F(eta) on the circulatory
    lift (linear between rows, constant beyond the first and last)."""

    eta: float = key("span fraction of the row along the member's undeformed reference line (0 root, 1 tip)",
                     unit="span fraction", ge=0, le=1)
    factor: float = key("factor F on the strip's circulatory lift at this eta", unit="-", ge=0, le=1)


class AeroTable(Table):
    """``[aero]``: airfoil polar and aerodynamic model."""

    airfoil: str = key(
        "built-in airfoil (" + ", ".join(BUILTIN_AIRFOILS) + ") or the path of a polar file (relative to the "
        "case file's folder)", "flat_plate", allowed_text="a built-in name or an existing file")
    model: Literal["riso", "wagner", "quasi-steady", "steady"] = key(
        "aerodynamic model: Risø dynamic stall, Wagner indicial lift, quasi-steady, steady", "steady",
        allowed_text=" | ".join(AERO_MODELS))
    A1: Optional[float] = key("indicial (Wagner) coefficient A1", unit="-", gt=0, lt=1, **_CONSTANT)
    A2: Optional[float] = key("indicial (Wagner) coefficient A2", unit="-", gt=0, lt=1, **_CONSTANT)
    b1: Optional[float] = key("indicial (Wagner) exponent b1", unit="-", gt=0, **_CONSTANT)
    b2: Optional[float] = key("indicial (Wagner) exponent b2", unit="-", gt=0, **_CONSTANT)
    tau_p: Optional[float] = key("pressure-lag time constant, in units of b/U", unit="b/U", gt=0, **_CONSTANT)
    tau_f: Optional[float] = key("boundary-layer-lag time constant, in units of b/U", unit="b/U", gt=0,
                                 **_CONSTANT)
    pitch_rate_moment: Optional[float] = key("pitch-rate moment coefficient kappa_m (pi/2 by default)", unit="-",
                                             gt=0, **_CONSTANT)
    apparent_mass: bool = key("true: add the apparent (added) mass of the flat plate, pi rho b^2 normal to "
                              "the chord at mid-chord and pi rho b^4 / 8 in pitch (Theodorsen's acceleration "
                              "terms, which the seed leaves out); it acts in the dynamic and eigenvalue "
                              "analyses", False)
    induced: Literal["none", "lifting-line"] = key(
        "three-dimensional aerodynamics of the strips: none (strip theory), or the induced angle of a lifting line "
        "on the deformed wing (Weissinger's three-quarter-chord method: horseshoe vortices on the quarter-chord "
        "line, trailing along the free stream), which each strip's model adds to its angle in every analysis",
        "none", allowed_text=" | ".join(INDUCED))
    mirror: bool = key("the lifting line's image in the plane y = 0: a wing at a wind-tunnel wall or at an "
                       "aircraft's centre line; false for a structure that spans both sides of it", True)
    tip_loss: Literal["none", "exponential"] = key(
        "tip-loss factor F on the strips' circulatory lift: none, or exponential F = 1 - exp(-tip_loss_tau "
        "(1 - eta)) (Riso & Cesnik), eta the strip's span fraction; a [[aero.tip_loss_table]] gives F(eta) "
        "instead", "none", allowed_text=" | ".join(TIP_LOSSES))
    tip_loss_tau: Optional[float] = key("decay parameter tau of the exponential tip loss (Riso & Cesnik use "
                                        "5.9-6.9 for the Pazy wing)", None, unit="-", gt=0,
                                        default_text='(required with tip_loss = "exponential")')
    tip_loss_table: list[TipLossRowTable] = key("rows (eta, factor) of a tabulated tip-loss factor", [])

    @field_validator("induced", "tip_loss", mode="before")
    @classmethod
    def _known_choice(cls, value, info: ValidationInfo):
        allowed = INDUCED if info.field_name == "induced" else TIP_LOSSES
        if isinstance(value, str) and value not in allowed:
            raise problem("must be one of " + ", ".join(allowed), value=value, hint=did_you_mean(value, allowed))
        return value

    @field_validator("tip_loss_table")
    @classmethod
    def _ascending(cls, rows):
        if rows and len(rows) < 2:
            raise problem("needs two or more rows", value=NO_VALUE, hint="or use tip_loss = \"exponential\"")
        for i in range(1, len(rows)):
            if rows[i].eta <= rows[i - 1].eta:
                raise problem(f"eta must increase from row to row: not above tip_loss_table[{i - 1}].eta = "
                              f"{rows[i - 1].eta!r}", at=(i, "eta"), value=rows[i].eta)
        return rows

    @model_validator(mode="after")
    def _three_dimensional(self):
        if self.tip_loss == "exponential" and self.tip_loss_tau is None:
            raise problem('is required with tip_loss = "exponential"', at=("tip_loss_tau",),
                          hint="e.g. tip_loss_tau = 6.0")
        if self.tip_loss != "exponential" and self.tip_loss_tau is not None:
            raise problem('goes with tip_loss = "exponential"', at=("tip_loss_tau",), value=self.tip_loss_tau,
                          hint='set tip_loss = "exponential", or remove tip_loss_tau')
        if self.tip_loss == "exponential" and self.tip_loss_table:
            raise problem('give tip_loss = "exponential" or a [[aero.tip_loss_table]], not both',
                          at=("tip_loss_table",), value=NO_VALUE, hint="remove one of them")
        if self.induced != "none" and (self.tip_loss != "none" or self.tip_loss_table):
            at = ("tip_loss",) if self.tip_loss != "none" else ("tip_loss_table",)
            raise problem("a tip-loss factor and the lifting line both reduce the lift near the tip: choose one",
                          at=at, value=self.tip_loss if self.tip_loss != "none" else NO_VALUE,
                          hint='set tip_loss = "none" (and no tip_loss_table), or induced = "none"')
        return self

    @field_validator("model", mode="before")
    @classmethod
    def _known_model(cls, value):
        if isinstance(value, str) and value not in AERO_MODELS:
            raise problem("is not an aerodynamic model; choose one of " + ", ".join(AERO_MODELS), value=value,
                          hint=did_you_mean(value, AERO_MODELS))
        return value

    @field_validator("airfoil")
    @classmethod
    def _airfoil(cls, value: str, info: ValidationInfo):
        return resolve_airfoil(value, info)

    @model_validator(mode="after")
    def _wagner_sum(self):
        a1 = WAGNER_A1 if self.A1 is None else self.A1
        a2 = WAGNER_A2 if self.A2 is None else self.A2
        if a1 + a2 > 1:
            name = "A2" if self.A2 is not None else "A1"
            raise problem(f"A1 + A2 = {a1 + a2:.4g} exceeds 1: the indicial lift would start negative",
                          at=(name,), value=getattr(self, name))
        return self


def check_stations(stations):
    """Stations of a varying section: the first at eta = 0, ascending, the last at eta = 1."""
    if stations is None:
        return stations
    if stations[0].eta != 0:
        raise problem("the first station must be at the root (eta = 0)", at=(0, "eta"), value=stations[0].eta)
    for i in range(1, len(stations)):
        if stations[i].eta <= stations[i - 1].eta:
            raise problem(f"stations must be in ascending eta: this one is not above sections[{i - 1}].eta = "
                          f"{stations[i - 1].eta!r}", at=(i, "eta"), value=stations[i].eta)
    if stations[-1].eta != 1:
        raise problem("the last station must be at the tip (eta = 1)", at=(len(stations) - 1, "eta"),
                      value=stations[-1].eta)
    return stations


class SolverTable(Table):
    """``[solver]``: Newton options of the nonlinear solvers."""

    tolerance: float = key("convergence tolerance on the relative residual norm", 1e-9, gt=0, lt=1)
    max_iterations: int = key("Newton iterations per load step", 25, ge=1)
    load_steps: int = key("initial number of load increments", 1, ge=1)
    max_cutbacks: int = key("halvings of the load step before giving up", 12, ge=0)
    adaptive: bool = key("automatic load stepping (false: the given steps only)", True)
    update: Literal["nodal", "strain"] = key(
        "how a Newton correction moves the structure: added to the nodal positions (`nodal`), or "
        "with the positions rebuilt from the element strains changed to first order (`strain`: "
        "fewer iterations on large deflections and stiff axial or shear springs; docs/theory.md "
        "section 3)", "nodal")


