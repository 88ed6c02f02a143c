"""The Pazy wing (shipped case ``pazy``) against its tests and UM/NAST.

References (numbers transcribed with their sources in flexwing.studies.reproduce.pazy):
- UM/NAST's equivalent beam of the wing with skin (Riso & Cesnik, AIAA 2022-2313, J. Aircraft 2023;
  AePW3-LDWG): its frequencies, its static tip displacement without weight at 5 deg (tip loss;
  spanwise lift slopes), its hump-mode boundaries at 5 deg;
- the ground vibration test and the static aeroelastic tests (Avin et al., AIAA J. 2022), the
  flutter tests (Drachinsky et al., AIAA J. 2022).

Measured with flexwing (15 strips, the tunnel's weight along the span unless said otherwise):
frequencies within 0.01 % of UM/NAST's (in-plane bending 0.18 %, the 1e7 N shear stiffness); at
5 deg the hump mode's onset 42.57 m/s at 29.91 Hz with the lifting line (test 43 m/s, 29.9 Hz;
UM/NAST 41.44 m/s, 31.10 Hz), 44.08 m/s at 30.34 Hz with tip loss; strip theory has no hump: its
first flutter is a flap-dominated mode at 74.5 m/s, 10.4 Hz (the issue's 75 m/s, 10 Hz).  The static
tip displacement is within 10 % of the test at 20 and 50 m/s but up to 20 % (lifting line) and 12 %
(tip loss) above it at 30-45 m/s, where UM/NAST's two models are 9-16 % above it too (see
docs/three-dimensional-aerodynamics.md for the numbers and what may cause the gap); a second, raw
record of the same test differs from the digitised one by 4-8 % there, and the lifting line is
within 12 % of it from 40 m/s on.  Without air
(the wind-off static tests) the beam is UM/NAST's to 0.1 % in bending and torsion up to 46 % of the
span, within 1 % of the test in bending up to 16 % of the span and 4-8 % stiffer beyond; the wing
twists 11-20 % less than both beams.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from flexwing.io.case_file import CaseWarning, case_to_toml, load_case, loads_case
from flexwing.studies.reproduce import pazy as P


def test_the_case_is_the_beam_model_of_the_sources():
    """Loads without warnings; 15 elements whose nodes are the model's 16 stations; 15 point masses
    (nodes 2-16 of inertia_skin1.xlsx: 0.3565955 kg less node 1's 0.0191186 kg on the clamp); the
    sections carry none; it round-trips through its TOML."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", CaseWarning)
        case = load_case("pazy")
        again = loads_case(case_to_toml(case))
    from dataclasses import replace

    assert replace(again, source="") == replace(case, source="")
    assert case.wing.elements == 15 and len(case.stores) == 15
    assert sum(s.mass for s in case.stores) == pytest.approx(0.3565955 - 0.0191186108, abs=2e-7)
    assert all(s.mass == 0.0 for s in case.wing.sections)
    from flexwing.structure.mesh import build_beam

    beam = build_beam(case)
    y = beam.X0[:, 1] if case.flight.root_aoa_deg == 0 else np.hypot(beam.X0[:, 0], beam.X0[:, 1])
    assert y[-1] == pytest.approx(P.SEMISPAN, rel=1e-12)
    assert np.diff(y)[:13] == pytest.approx(0.03825, rel=1e-6)  # the rib pitch


def test_frequencies_against_um_nast_and_the_ground_vibration_test():
    """Without weight the beam is UM/NAST's: OOP1-3 and T1 within 0.01 %, IP1 within 0.2 % (the
    shear stiffness of 1e7 N, see the case's header).  Against the test (about the equilibrium
    under the tunnel's weight along the span): OOP1 -3.4 %, OOP2 and T1 -0.3 %, OOP3 +1.8 %,
    within the 4 % that UM/NAST itself departs from the test's deformed-wing rows (-4.5 % in
    OOP1); the test's IP1 (60.7 Hz) no beam model finds below 100 Hz and is not asserted."""
    free, tunnel = P.frequencies(False), P.frequencies(True)
    for label, kind, order, gvt, nast in P.FREQUENCIES:
        assert free[(kind, order)] == pytest.approx(nast, rel=2e-3 if kind == "lag" else 1e-4), label
        if kind != "lag":
            assert tunnel[(kind, order)] == pytest.approx(gvt, rel=0.04), label
    assert tunnel[("flap", 1)] < free[("flap", 1)]  # the weight compresses the upright wing


def test_the_weight_along_the_span_shifts_the_first_bending_frequency_by_its_rayleigh_quotient():
    """Weight along the span puts the wing in tension when it hangs and in compression when it
    stands; to first order in that axial force N (Rayleigh's quotient on the unloaded mode w), the
    square of OOP1's circular frequency moves by

        d(omega^2) = +-  sum_e N_e q_e^T G_e q_e / sum_i m_i w_i^2,

    G_e the beam element's geometric stiffness per unit axial force (cubic Hermite interpolation of
    the nodal w and dw/dy: Przemieniecki, Theory of Matrix Structural Analysis, 1968, ch. 15), N_e
    the weight of the masses outboard of element e.  Measured: 25.51 (rad/s)^2 predicted, +25.35
    hung and -25.36 standing (0.6 %: the estimate's neglected second order and rotary inertia;
    tolerance 2 %).  The two orientations' shifts are opposite to 0.03 % (tolerance 0.5 %)."""
    from flexwing.analysis.modal import solve_modes
    from flexwing.io.case_file import set_case_values

    free = P.case_for("lifting-line", gravity=False)
    unloaded = solve_modes(free, n=4, undeformed=True)
    mode = unloaded.first("flap", 1)
    y = unloaded.beam.X0[:, 1]
    w, slope = mode.shape[:, 2], mode.shape[:, 3]  # dw/dy is the rotation about x for a span along y
    assert np.allclose(np.diff(w) / np.diff(y), 0.5 * (slope[1:] + slope[:-1]), rtol=0.15, atol=0.02)
    mass = np.zeros(len(y))
    for store in free.stores:
        mass[int(np.argmin(np.abs(y / y[-1] - store.eta)))] += store.mass
    g = load_case("pazy").flight.gravity
    geometric = 0.0
    for e, h in enumerate(np.diff(y)):
        q = np.array([w[e], slope[e], w[e + 1], slope[e + 1]])
        G = np.array([[36, 3 * h, -36, 3 * h], [3 * h, 4 * h * h, -3 * h, -h * h],
                      [-36, -3 * h, 36, -3 * h], [3 * h, -h * h, -3 * h, 4 * h * h]]) / (30 * h)
        geometric += g * mass[e + 1:].sum() * (q @ G @ q)
    predicted = geometric / np.sum(mass * w ** 2)
    shift = {}
    for name, direction in (("hung", [0.0, 1.0, 0.0]), ("standing", [0.0, -1.0, 0.0])):
        case = set_case_values(P.case_for("lifting-line"), [("flight.gravity_direction", direction)])
        f = solve_modes(case, n=4).first("flap", 1).frequency_hz
        shift[name] = (2 * np.pi) ** 2 * (f ** 2 - mode.frequency_hz ** 2)
    assert shift["hung"] == pytest.approx(predicted, rel=0.02)
    assert -shift["standing"] == pytest.approx(predicted, rel=0.02)
    assert -shift["standing"] == pytest.approx(shift["hung"], rel=0.005)


SPEEDS = (20.0, 30.0, 40.0, 50.0)


@pytest.fixture(scope="module")
def paths():
    return {m: P.static_path(m, SPEEDS) for m in ("tip-loss", "lifting-line")}


def test_static_tip_displacement_at_5_deg(paths):
    """Within 10 % of the test at 20 and 50 m/s with the lifting line and with tip loss (measured:
    +3.4, +7.1 % and -3.0, -3.1 %); between them, where the test's displacement is below both of
    UM/NAST's models (+9 to +16 %), within 25 % (measured: lifting line up to +20 %, tip loss
    +12 %), above the test as UM/NAST is."""
    for m, path in paths.items():
        for U, got in zip(SPEEDS, path):
            test, ja, jfs = P.STATIC_5DEG[U]
            assert got is not None, (m, U)
            tol = 0.10 if U in (20.0, 50.0) else 0.25
            assert got == pytest.approx(test, rel=tol), (m, U)
            if U in (30.0, 40.0):
                assert got > test and ja > test and jfs > test, (m, U)


@pytest.mark.xfail(strict=True, reason="the 10 % of the issue over all of 20-50 m/s: at 30-45 m/s the test lies "
                   "12-20 % below the lifting line (and 9-16 % below UM/NAST's models); "
                   "docs/three-dimensional-aerodynamics.md")
def test_static_tip_displacement_within_10_percent_over_20_to_50(paths):
    for U, got in zip(SPEEDS, paths["lifting-line"]):
        assert got == pytest.approx(P.STATIC_5DEG[U][0], rel=0.10), U


#: A second record of the 5 deg static test, raw: AeroBeams.jl (luizpancini/AeroBeams.jl, commit
#: f8f3d69), test/referenceData/Pazy/tip_u3Vsq_rootPitch5_ExpTest1.txt, "test 1", the tunnel's dynamic
#: pressure q (Pa) raised in steps against the tip displacement (m).  Each plateau: the points within
#: 1.2 % of its q, the mean, least and largest displacement in % of the semispan (0.5498 m).
RAW_TEST_1 = {553.0: (8.63, 8.44, 8.76), 970.0: (17.27, 16.67, 18.41), 1500.0: (29.52, 27.92, 32.19),
              1805.0: (38.95, 38.19, 39.99)}


def test_against_the_raw_record_of_test_1_at_the_same_dynamic_pressure():
    """docs/three-dimensional-aerodynamics.md: the raw record and the digitised points of the same test
    differ by 4-8 % at 30-50 m/s and 20 % at 54 m/s; against the raw one, at its dynamic pressures,
    the lifting line is within 12 % from 970 Pa on (measured +11.1, +3.1, -5.8 %) and the tip loss
    within 8 % at 970 and 1500 Pa (+3.6, -6.5 %); at 553 Pa (30 m/s) both lie more than 10 % above
    it (+21.8, +14.6 %), as above the digitised points.  The tolerances are the measured margins
    rounded up by 1 %: of the order of the plateaus' own spread (up to +-7 % at 1500 Pa)."""
    speeds = [float(np.sqrt(2.0 * q / 1.225)) for q in RAW_TEST_1]  # the sources' density
    raw = [mean for mean, _, _ in RAW_TEST_1.values()]
    ll = P.static_path("lifting-line", speeds)
    tl = P.static_path("tip-loss", speeds)
    assert ll[0] > 1.10 * raw[0] and tl[0] > 1.10 * raw[0]
    for got, ref in zip(ll[1:], raw[1:]):
        assert got == pytest.approx(ref, rel=0.12)
    for got, ref in zip(tl[1:3], raw[1:3]):
        assert got == pytest.approx(ref, rel=0.08)
    assert tl[3] < 0.90 * raw[3]  # beyond the hump's offset the tip loss falls 16 % short


def test_lifting_line_matches_um_nast_without_weight():
    """The lifting line on UM/NAST's beam, both without weight, against UM/NAST with its spanwise
    lift slopes (JFS), which the lifting line reproduces on the rigid wing within 1 % over 77 % of
    the span (docs/three-dimensional-aerodynamics.md): within 6 % at 20-50 m/s (measured +3.1,
    +2.3, +0.8, -0.8 % on 15 strips; 30 strips are 1-2 % lower, the first-order error of the
    strips)."""
    got = P.static_path("lifting-line", SPEEDS, gravity=False)
    for U, g in zip(SPEEDS, got):
        assert g == pytest.approx(P.STATIC_5DEG[U][2], rel=0.06), U


def test_tip_twist_without_weight_is_um_nasts():
    """The tip twist along the path at 5 deg (the tip chord's rotation, from its leading- and
    trailing-edge heights as [A] measures it), the lifting line and UM/NAST with its spanwise lift
    slopes (JFS) both without weight: within 10 % at 20-50 m/s (measured +1.2, -0.8, -3.7,
    -7.7 %). The difference grows with the speed, more than the displacement's (+3.1 to -0.8 %):
    the lifting line's spanwise load is not UM/NAST's, and the twist is the small difference of
    two moments about the axis (the lift's ahead of it, the pitching moment's)."""
    got = P.static_path("lifting-line", SPEEDS, gravity=False, quantity="twist")
    for U, g in zip(SPEEDS, got):
        assert g == pytest.approx(P.STATIC_5DEG_TWIST[U][2], rel=0.10), U


def test_the_test_twists_more_and_bends_less_than_the_lifting_line():
    """At 30-45 m/s, where the displacement misses the issue's 10 %, the test's tip twists more
    than the lifting line's (measured 0.09-0.45 deg more; the test's digitised points scatter by
    about 0.1 deg) while its tip rises 12-20 % less: a lift slope or a torsional stiffness moves
    both the same way, so neither alone closes the gap (docs/three-dimensional-aerodynamics.md)."""
    speeds = (30.0, 35.0, 40.0, 45.0)
    uz = P.static_path("lifting-line", speeds)
    twist = P.static_path("lifting-line", speeds, quantity="twist")
    for U, u, t in zip(speeds, uz, twist):
        assert t < P.STATIC_5DEG_TWIST[U][0] and u > P.STATIC_5DEG[U][0], U
    with pytest.raises(ValueError, match="quantity"):
        P.static_path("lifting-line", speeds[:1], quantity="rotation")


def test_hump_mode_at_5_deg_with_the_lifting_line():
    """Onset 42.57 m/s at 29.91 Hz (test, speed raised: 43 m/s, 29.9 Hz; UM/NAST 41.44 m/s,
    31.10 Hz): within 10 % of the test in speed and frequency (the target), and of UM/NAST; the mode
    is the first torsion, and it is stable again by 46.6 m/s (test 51 m/s raised, UM/NAST
    47.2 m/s)."""
    h = P.hump("lifting-line", np.arange(30.0, 62.6, 2.5))
    t, n = P.FLUTTER_5DEG_TEST, P.FLUTTER_5DEG_UM_NAST
    assert h["mode"] == "twist"
    assert h["onset"] == pytest.approx(t["onset_up"], rel=0.10)
    assert h["onset_hz"] == pytest.approx(t["onset_up_hz"], rel=0.10)
    assert h["onset"] == pytest.approx(n["onset"], rel=0.10)
    assert h["onset_hz"] == pytest.approx(n["onset_hz"], rel=0.10)
    assert h["onset"] < h["offset"] < t["offset_up"]
    assert h["offset"] == pytest.approx(n["offset"], rel=0.10)


@pytest.mark.slow
def test_hump_mode_at_5_deg_with_tip_loss_and_strip_theory():
    """Tip loss (tau of Riso & Cesnik at each boundary's speed): onset 44.08 m/s at 30.34 Hz,
    offset 49.6 m/s, within 10 % of the test.  Strip theory: no hump; its first crossing is a
    flap-dominated mode at 74.5 m/s, 10.4 Hz (the issue measured 75 m/s, 10 Hz)."""
    tl = P.hump("tip-loss", np.arange(30.0, 62.6, 2.5))
    t = P.FLUTTER_5DEG_TEST
    assert tl["mode"] == "twist"
    assert tl["onset"] == pytest.approx(t["onset_up"], rel=0.10)
    assert tl["onset_hz"] == pytest.approx(t["onset_up_hz"], rel=0.10)
    assert tl["offset"] == pytest.approx(t["offset_up"], rel=0.10)
    st = P.hump("strip", np.arange(30.0, 90.1, 3.0))
    assert st["mode"] == "flap" and st["onset"] == pytest.approx(74.5, abs=1.5)
    assert st["onset_hz"] == pytest.approx(10.4, abs=0.5)


@pytest.mark.slow
def test_hump_band_shrinks_and_moves_down_with_the_root_angle():
    """The tests' observation (Drachinsky et al., as summarised with the AePW3 data): the unstable
    band shrinks and moves to lower speed as the root angle grows.  Lifting line, measured:
    3 deg 49.2-55.2 m/s, 5 deg 42.6-46.6 m/s, 7 deg 38.4-41.2 m/s."""
    bands = [P.hump("lifting-line", np.arange(30.0, 62.6, 2.5), r) for r in (3.0, 5.0, 7.0)]
    on = [b["onset"] for b in bands]
    width = [b["offset"] - b["onset"] for b in bands]
    assert on[0] > on[1] > on[2]
    assert width[0] > width[1] > width[2] > 0


@pytest.fixture(scope="module")
def wind_off():
    """The wind-off static tests' loads (kg), and flexwing's tip u_z and twist under each."""
    bending = (0.2, 0.4, 0.6, 0.8, 1.0, 1.4, 2.0, 2.4, 3.0)
    torsion = (0.2, 0.6, 1.0, 1.4, 2.0, 2.4, 2.8, 3.0)
    return (dict(zip(bending, P.wind_off(bending, "bending"))), dict(zip(torsion, P.wind_off(torsion, "torsion"))))


def test_wind_off_bending_and_torsion_are_um_nasts(wind_off):
    """The static tests without air (Avin et al. via AePW3-LDWG: the wing horizontal, a mass hung at
    the tip's mid-chord, or 0.08 m behind its trailing edge) computed on UM/NAST's beam, against
    UM/NAST (Riso & Cesnik, J. Aircraft 2023) under the same loads, to 0.2 %: the same beam model,
    both geometrically exact, at tip displacements up to 46 % of the span.  Measured: tip u_z
    -20.011, -35.451, -46.259 % of the semispan at 1, 2, 3 kg (UM/NAST -20.010, -35.444, -46.244);
    twist 5.393, 9.177, 11.466 deg (UM/NAST 5.389, 9.171, 11.459)."""
    bending, torsion = wind_off
    for m in (1.0, 2.0, 3.0):
        assert bending[m] is not None and torsion[m] is not None, m
        assert bending[m][0] == pytest.approx(P.BENDING_UM_NAST[m], rel=2e-3), m
        assert torsion[m][1] == pytest.approx(P.TORSION_UM_NAST[m], rel=2e-3), m


def test_wind_off_tests_put_the_beam_as_stiff_as_the_wing_in_bending_or_stiffer(wind_off):
    """Against the tests themselves.  Bending: within 1 % of the test up to 0.8 kg, 16 % of the span
    (measured +0.3 to +0.9 %); above 1 kg the wing deflects more than the beam, within 10 %
    (measured 3.9-7.6 % more at 1-3 kg), as it does more than UM/NAST's beam.  Torsion: the wing
    twists less than the beam, by 10-25 % (measured 11-20 % at 0.2-2.8 kg).  So over the 10-25 % of
    the span of the static aeroelastic tests the beam is not softer in bending than the wing, and
    the beam model does not explain why the static aeroelastic displacements computed at 30-45 m/s
    lie above the test (docs/three-dimensional-aerodynamics.md)."""
    bending, torsion = wind_off
    for m, (uz, _) in bending.items():
        test = P.BENDING_TEST[m]
        if m <= 0.8:
            assert uz == pytest.approx(test, rel=0.01), m
        else:
            assert abs(test) > abs(uz) and uz == pytest.approx(test, rel=0.10), m
    for m, (_, twist) in torsion.items():
        if m in P.TORSION_TEST:
            test = P.TORSION_TEST[m]
            assert 1.10 * test < twist < 1.25 * test, m


def test_a_method_the_study_does_not_know_is_refused():
    """``case_for`` takes one of METHODS; another name (``lifting_line``) once gave strip theory."""
    with pytest.raises(ValueError, match="lifting-line.*got 'lifting_line'"):
        P.case_for("lifting_line")
    assert P.case_for("lifting-line").aero.induced == "lifting-line"
