"""Values that are valid but probably a mistake; the loader turns what these checks find into
warnings."""

from __future__ import annotations

import math
from typing import Iterator

from flexwing.io.schema.document import CaseDocument
from flexwing.io.schema.structure import parse_member_point
from flexwing.io.schema.tables import STIFFNESS_ORDER, SectionTable

# ---- valid but suspicious values: each check yields (key, message); the loader warns --------------


def _check_flight(doc: CaseDocument) -> Iterator[tuple[str, str]]:
    """flight.root_aoa_deg: 0 < |value| < 0.5 (looks like radians) or |value| > 30;
    flight.density: nonzero and below 0.01 or above 1.5 kg/m^3; flight.speed: above 340 m/s;
    flight.gravity: nonzero and below 1 or above 30 m/s^2"""
    f = doc.flight
    a = f.root_aoa_deg
    if 0 < abs(a) < 0.5:
        yield ("flight.root_aoa_deg", f"root_aoa_deg is in degrees: {a:g} rad would be {math.degrees(a):.3g}°, "
                                      "is that intended?")
    elif abs(a) > 30:
        yield ("flight.root_aoa_deg", f"{a:g}° at the root is far beyond stall for most airfoils; is that intended?")
    if f.density > 0 and not 0.01 <= f.density <= 1.5:
        yield ("flight.density", f"{f.density:g} kg/m^3 is far from air (1.225 at sea level, 0.0889 at 20 km); "
                                 "is that intended?")
    if f.speed > 340:
        yield ("flight.speed", f"{f.speed:g} m/s is above the speed of sound at sea level (340 m/s); the "
                               "aerodynamic models are incompressible")
    if f.gravity > 0 and not 1 <= f.gravity <= 30:
        yield ("flight.gravity", f"{f.gravity:g} m/s^2: gravity is an acceleration (9.80665 m/s^2 on Earth); "
                                 "is that intended?")


def _section_tables(doc: CaseDocument) -> list[tuple[str, SectionTable]]:
    """Every section table of the file with its dotted key."""
    if doc.wing is not None:
        return ([("section", doc.section)] if doc.section else
                [(f"sections[{i}]", s) for i, s in enumerate(doc.sections or ())])
    out = []
    for k, m in enumerate(doc.member):
        out += ([(f"member[{k}].section", m.section)] if m.section else
                [(f"member[{k}].sections[{i}]", s) for i, s in enumerate(m.sections or ())])
    return out


def _check_sections(doc: CaseDocument) -> Iterator[tuple[str, str]]:
    """section.inertia_twist: radius of gyration sqrt(inertia_twist / mass) larger than the chord;
    section.GJ, EI_flap, EI_lag, EA, GA_chord, GA_flap: differs from the diagonal of a given
    stiffness matrix (the matrix is used)"""
    for name, s in _section_tables(doc):
        r = math.sqrt(s.inertia_twist / s.mass) if s.mass > 0 else 0.0
        if r > s.chord:
            yield (f"{name}.inertia_twist", f"radius of gyration sqrt(inertia_twist/mass) = {r:.3g} m exceeds the "
                                            f"chord {s.chord:g} m: inertia_twist is in kg m (per unit length)")
        if s.stiffness is not None:
            for i, scalar in enumerate(STIFFNESS_ORDER):
                given = getattr(s, scalar)
                if given is not None and abs(given - s.stiffness[i][i]) > 1e-6 * abs(s.stiffness[i][i]):
                    yield (f"{name}.{scalar}", f"{scalar} = {given:g} differs from stiffness[{i}][{i}] = "
                                               f"{s.stiffness[i][i]:g}; the stiffness matrix is used")


def _check_stores_and_loads(doc: CaseDocument) -> Iterator[tuple[str, str]]:
    """store[].eta: at a clamped point (a [wing]'s root); store[].offset: more than 5 chords from
    the elastic axis; store[].inertia: breaks the triangle inequality (I_x + I_y >= I_z and
    permutations); load[].eta: at a clamped point; load[]: force and moment both zero"""
    chord = max(s.chord for _, s in _section_tables(doc))
    clamped = {("wing" if doc.wing is not None else doc.member[0].name, 0.0)}
    clamped |= {parse_member_point(c.at) for c in doc.clamp}
    first = "wing" if doc.wing is not None else doc.member[0].name
    for i, st in enumerate(doc.store):
        if (st.member or first, st.eta) in clamped and (doc.wing is not None or doc.clamp):
            yield (f"store[{i}].eta", "the store is at the clamped root: it has no effect" if doc.wing is not None
                   else "the store is at a clamped point: it has no effect")
        given = ("offset_xyz", st.offset_xyz) if st.offset_xyz is not None else ("offset", st.offset)
        if math.hypot(*given[1]) > 5 * chord:
            yield (f"store[{i}].{given[0]}", f"{given[0]} {given[1]} m is more than 5 chords from the elastic axis; "
                                             f"{given[0]} is in metres")
        ix, iy, iz = st.inertia
        if ix + iy < iz or iy + iz < ix or iz + ix < iy:
            yield (f"store[{i}].inertia", f"{st.inertia} breaks the triangle inequality of a rigid body's "
                                          "moments of inertia")
    for i, ld in enumerate(doc.load):
        if (ld.member or first, ld.eta) in clamped and (doc.wing is not None or doc.clamp):
            yield (f"load[{i}].eta", "the load is at the clamped root: it has no effect on the wing"
                   if doc.wing is not None else "the load is at a clamped point: it has no effect on the structure")
        if not any(ld.force) and not any(ld.moment):
            yield (f"load[{i}]", "force and moment are both zero")


def _check_wing_and_damping(doc: CaseDocument) -> Iterator[tuple[str, str]]:
    """wing.elements, member[].elements: fewer than the reference-line segments, or above 1000 in
    all; wing.reference_line: the tip not at a larger y than the root; damping.ratios,
    damping.*_ratio: a ratio above 0.2"""
    w = doc.wing
    if w is not None and w.reference_line is not None:
        if w.elements < len(w.reference_line) - 1:
            yield ("wing.elements", f"{w.elements} elements for {len(w.reference_line) - 1} segments of the "
                                    "reference line: the mesh cannot follow every keypoint")
        if w.reference_line[-1][1] <= w.reference_line[0][1]:
            yield ("wing.reference_line", "the tip is not at a larger y than the root: y runs spanwise root to tip")
    if w is not None and w.elements > 1000:
        yield ("wing.elements", f"{w.elements} elements: analyses will be slow; 20-100 is usually enough")
    for k, m in enumerate(doc.member):
        if m.elements < len(m.reference_line) - 1:
            yield (f"member[{k}].elements", f"{m.elements} elements for {len(m.reference_line) - 1} segments of "
                                            "the reference line: the mesh cannot follow every keypoint")
    total = sum(m.elements for m in doc.member)
    if total > 1000:
        yield ("member", f"{total} elements in all: analyses will be slow")
    for i, zeta in enumerate(doc.damping.ratios):
        if zeta > 0.2:
            yield (f"damping.ratios[{i}]", f"{zeta:g} is {zeta * 100:g}% of critical: ratios are fractions "
                                           "(0.02 = 2%)")
    for name in ("flap_ratio", "lag_ratio", "twist_ratio"):
        zeta = getattr(doc.damping, name)
        if zeta is not None and zeta > 0.2:
            yield (f"damping.{name}", f"{zeta:g} is {zeta * 100:g}% of critical: ratios are fractions (0.02 = 2%)")


SUSPICIOUS = (_check_flight, _check_sections, _check_stores_and_loads, _check_wing_and_damping)


def suspicious_values(doc: CaseDocument) -> list[tuple[str, str]]:
    """All (key, message) pairs the checks in ``SUSPICIOUS`` find in a valid document."""
    return [found for check in SUSPICIOUS for found in check(doc)]
