"""The lifting line coupled to the one residual ([aero] induced = "lifting-line") on nearly rigid wings.

The kernel itself (flexwing.aero.lifting_line) is verified in test_lifting_line.py against
Prandtl, Glauert, Kinner and Bertin & Cummings; here the coupling is checked on wings built as
cases, whose structure is stiff enough (EI, GJ = 1e9 N m^2) that they do not deform:

- the static residual's induced angles and lift equal the kernel's steady solution for the same
  strips (geometry from the beam: quarter-chord line, three-quarter-chord collocation);
- an elliptic wing of aspect ratio 30 has L. Prandtl's CL_alpha = 2 pi / (1 + 2/AR) within 1 %
  (Weissinger's method approaches it as 1/AR^2: -0.6 % at AR 30, see
  docs/three-dimensional-aerodynamics.md);
- with the beam's elements as strips (each collocated at its midpoint) the lift slope converges at
  first order in their number, uniform or cosine-spaced;
- the induced angle enters the section model: a rigid wing's strips see alpha_34 + alpha_i, the
  induced drag is -alpha_i CL, and the tip-loss factor scales the circulatory lift exactly.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from flexwing.aero import lifting_line as ll
from flexwing.analysis.static import solve_static
from flexwing.model import Aero, Flight, Member, Section, clamped_wing

STIFF = 1e9


def rigid_wing(semispan, chord, n, *, spacing="uniform", aoa_deg=1.0, speed=10.0, aero=None):
    """A half wing along +y at a wall, ``n`` elements with edges at ``spacing`` stations, chord
    ``chord(eta)`` at each element's midpoint (stations at the midpoints), elastic axis on the
    quarter chord (the bound vortex line), flat plate, steady strips, no gravity."""
    eta = ll.span_stations(n, spacing)
    line = tuple((0.0, float(semispan * e), 0.0) for e in eta)
    mids = 0.5 * (eta[1:] + eta[:-1])
    stations = np.concatenate(([0.0], mids, [1.0]))
    c = [float(chord(e)) if callable(chord) else float(chord) for e in mids]
    cs = [c[0]] + c + [c[-1]]
    secs = tuple(Section(chord=ci, GJ=STIFF, EI_flap=STIFF, EI_lag=STIFF, mass=1.0, inertia_twist=0.1 * ci * ci,
                         elastic_axis=0.25, mass_axis=0.25, aero_center=0.25, eta=float(e))
                 for e, ci in zip(stations, cs))
    wing = Member("wing", reference_line=line, elements=n, sections=secs)
    aero = aero or Aero(airfoil="flat_plate", model="steady", induced="lifting-line")
    return clamped_wing(wing, flight=Flight(speed=speed, density=1.225, root_aoa_deg=aoa_deg, gravity=0.0),
                        aero=aero)


def lift_slope(res, aoa_deg):
    """CL / alpha of a static result (lift normal to the free stream, over the strips' area)."""
    s = res.strips
    L0 = res.beam.L0[res.beam.aero_elements]
    c = res.beam.chord[res.beam.aero_elements]
    return float(np.sum(s["cl"] * c * L0) / np.sum(c * L0)) / math.radians(aoa_deg)


def test_coupled_static_equals_the_kernel_on_a_rigid_wing():
    """Rectangular half wing, semispan 1 m, chord 0.25 m (AR 8), 16 uniform elements: the coupled
    residual's induced angles and section lift are those of lifting_line.solve_planform on the
    same strips to 1e-7 (the stiff wing twists by 1e-9 rad)."""
    case = rigid_wing(1.0, 0.25, 16)
    res = solve_static(case)
    assert res.converged
    eta = ll.span_stations(16, "uniform")
    ends = np.stack([np.stack([np.zeros(16), eta[:-1], np.zeros(16)], 1),
                     np.stack([np.zeros(16), eta[1:], np.zeros(16)], 1)], axis=1)
    a = math.radians(1.0)
    # the kernel's wing in the pitched frame of the case: the root angle turns the wing about y
    R = np.array([[math.cos(a), 0.0, math.sin(a)], [0.0, 1.0, 0.0], [-math.sin(a), 0.0, math.cos(a)]])
    # collocated half a chord behind the bound vortex along the free stream (in the plane of the legs)
    geo = ll.strip_geometry(ends @ R.T, np.full(16, 0.25), np.tile([1.0, 0.0, 0.0], (16, 1)),
                            np.tile(R @ [0.0, 0.0, 1.0], (16, 1)))
    sol = ll.solve_planform(geo, a, lift_slope=2.0 * math.pi)
    assert np.allclose(np.radians(res.strips["induced_alpha_deg"]), sol.alpha_i, rtol=1e-6, atol=1e-9)
    assert np.allclose(res.strips["cl"], sol.cl, rtol=1e-6)
    assert np.all(res.strips["induced_alpha_deg"] < 0.0)  # downwash everywhere


def test_elliptic_wing_of_aspect_ratio_30():
    """Prandtl: CL_alpha = 2 pi / (1 + 2/AR) = 5.8905 for AR 30; the coupled Weissinger line on
    40 cosine-spaced elements gives it within 1 % (measured -0.6 %, the 1/AR^2 gap of the
    three-quarter-chord method)."""
    AR = 30.0
    c0 = 8.0 / (math.pi * AR)
    case = rigid_wing(1.0, lambda e: c0 * math.sqrt(max(1.0 - e * e, 0.0)), 40, spacing="cosine")
    res = solve_static(case)
    exact = 2.0 * math.pi / (1.0 + 2.0 / AR)
    assert lift_slope(res, 1.0) == pytest.approx(exact, rel=0.01)


@pytest.mark.parametrize("spacing", ["uniform", "cosine"])
def test_lift_slope_converges_at_first_order(spacing):
    """Rectangular AR 6 half wing: with each strip collocated at its midpoint (the element's), the
    lift slope converges at first order, uniform or cosine-spaced elements alike (the tip strip's
    error; the kernel's cosine spacing with mid-angle collocation, not available on a beam mesh,
    converges at once): the observed order from 10, 20 and 40 elements, log2 of the ratio of the
    successive changes, is 1 within 0.1 (measured 0.96)."""
    s10, s20, s40 = (lift_slope(solve_static(rigid_wing(1.0, 1.0 / 3.0, n, spacing=spacing)), 1.0)
                     for n in (10, 20, 40))
    assert s10 > s20 > s40  # from above, as the tip strip's lift is overestimated
    assert math.log2((s10 - s20) / (s20 - s40)) == pytest.approx(1.0, abs=0.1)


def test_induced_drag_and_the_angle_the_section_takes():
    """Steady strips on a flat plate: cl = 2 pi (alpha + alpha_i) strip by strip, and the drag
    is the induced drag -alpha_i cl (the flat plate has none of its own)."""
    res = solve_static(rigid_wing(1.0, 0.25, 12, aoa_deg=2.0))
    s = res.strips
    a_eff = np.radians(s["alpha_deg"] + s["induced_alpha_deg"])
    assert np.allclose(s["cl"], 2.0 * math.pi * a_eff, rtol=1e-9)
    assert np.allclose(s["cd"], -np.radians(s["induced_alpha_deg"]) * s["cl"], rtol=1e-9)


def test_tip_loss_scales_the_lift():
    """With tip loss instead of the lifting line, each strip's lift is F(eta) 2 pi alpha, F the
    exponential law at the strip's midpoint (a rigid wing: alpha is the root angle)."""
    from flexwing.aero.tip_loss import exponential

    aero = Aero(airfoil="flat_plate", model="steady", tip_loss="exponential", tip_loss_tau=6.0)
    res = solve_static(rigid_wing(1.0, 0.25, 10, aero=aero))
    s = res.strips
    assert np.all(s["induced_alpha_deg"] == 0.0)
    expect = exponential(s["eta"], 6.0) * 2.0 * math.pi * np.radians(s["alpha_deg"])
    assert np.allclose(s["cl"], expect, rtol=1e-9)
