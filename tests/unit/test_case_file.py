"""Case files: shipped cases load with their published data, round trip, overrides, warnings, `check`."""

from __future__ import annotations

import json
import math
import warnings
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flexwing.cli import main
from flexwing.errors import InputError
from flexwing.io.case_file import (CaseError, CaseWarning, case_to_toml, load_case, loads_case, set_case_value,
                                   shipped_cases)
from flexwing.io.schema import BUILTIN_AIRFOILS
from flexwing.model import Case

MINIMAL = """\
[wing]
span = 0.45
elements = 8

[section]
chord = 0.05
GJ = 0.95
EI_flap = 0.42
EI_lag = 18.4
mass = 0.235
inertia_twist = 2e-5
"""

RICH = """\
title = "swept wing with two stations"

[wing]
reference_line = [[0, 0, 0], [0.1, 1.0, 0.0], [0.3, 2.0, 0.1]]
elements = 12

[[sections]]
eta = 0
chord = 0.3
elastic_axis = 0.4
mass_axis = 0.45
GJ = 100
EI_flap = 200
EI_lag = 4000
mass = 2.0
inertia_twist = 0.02
EA = 1e7
stiffness = [[1e6, 0, 0, 0, 0, 0], [0, 1e7, 0, 0, 0, 0], [0, 0, 1e6, 0, 0, 0],
             [0, 0, 0, 200, 10, 0], [0, 0, 0, 10, 100, 0], [0, 0, 0, 0, 0, 4000]]

[[sections]]
eta = 1
chord = 0.2
GJ = 50
EI_flap = 100
EI_lag = 2000
mass = 1.0
inertia_twist = 0.01
inertia_flap = 1e-4

[[store]]
eta = 0.6
mass = 0.5
offset = [0.02, -0.01]
inertia = [1e-4, 2e-4, 2e-4]

[[load]]
eta = 1.0
force = [0, 0, -2.5]
moment = [0.1, 0, 0]
follower = true

[flight]
speed = 20
density = 1.0
root_aoa_deg = 2
gravity = 9.81

[damping]
ratios = [0.01, 0.02]
rayleigh_mass = 0.1
rayleigh_stiffness = 1e-4

[aero]
airfoil = "naca0012_re5e6"
model = "wagner"
b1 = 0.0455
A1 = 0.165

[solver]
tolerance = 1e-8
max_iterations = 40
load_steps = 4
max_cutbacks = 6
adaptive = false
"""


def _quiet(fn, *args):
    """Call ``fn`` with case warnings turned into errors."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", CaseWarning)
        return fn(*args)


# ---- shipped cases -------------------------------------------------------------------------------

# (span m, chord m, elastic axis, mass axis, GJ, EI_flap, EI_lag, mass kg/m, inertia_twist kg m)
TANG_DOWELL = (0.4508, 0.0508, 0.5, 0.5, 0.9539, 0.4186, 18.44, 0.2351, 0.2056e-4)
PUBLISHED = {
    "tang_dowell": TANG_DOWELL,
    "tang_dowell_store": TANG_DOWELL,
    "tang_dowell_naca0012": TANG_DOWELL,
    "patil": (16.0, 1.0, 0.5, 0.5, 1e4, 2e4, 4e6, 0.75, 0.1),
    "goland": (6.096, 1.8288, 0.33, 0.43, 0.987581e6, 9.77221e6, 100 * 9.77221e6, 35.71, 8.64),
}


#: aircraft: (member, its length m, GJ, EI_flap, EI_lag N m^2, mass kg/m) of the published wing, total mass kg
AIRCRAFT = {
    # Patil, Hodges & Cesnik, J. Aircraft 38(1), 2001 (inputs as AeroBeams.jl builds them)
    "hale": ("right_wing", 16.0, 1.0e4, 2.0e4, 4.0e6, 0.75, 75.4),
    # Patil & Hodges, J. Aircraft 43(6), 2006: 80 + 40 ft per side, 8.929 kg/m; pods' point masses 72.6 kg
    "helios": ("right_inner", 24.384, 1.6530e5, 1.0331e6, 1.2398e7, 8.929, 8.929 * 73.152 + 72.576),
}


def test_all_shipped_cases_are_tested():
    # pazy (stations, point masses): its data and round trip are checked in tests/validation/test_pazy.py
    assert set(shipped_cases()) == set(PUBLISHED) | set(AIRCRAFT) | {"pazy"}


@pytest.mark.parametrize("name", sorted(AIRCRAFT))
def test_shipped_aircraft_has_the_published_data(name):
    from flexwing.structure.mesh import build_beam

    member, length, GJ, EIf, EIl, mass, total = AIRCRAFT[name]
    case = _quiet(load_case, shipped_cases()[name])
    m = case.member(member)
    s = m.sections[0]
    assert case.is_free and m.span == pytest.approx(length, rel=1e-12)
    assert (s.GJ, s.EI_flap, s.EI_lag, s.mass) == pytest.approx((GJ, EIf, EIl, mass), rel=1e-12)
    # the pods and tails of the models carry 1e-3 kg/m or 0.08 kg/m; the total is the papers' within that
    assert build_beam(case).mass.sum() == pytest.approx(total, rel=2e-3)
    assert case.source.startswith("#") and "Source" in case.source


@pytest.mark.parametrize("name", sorted(PUBLISHED))
def test_shipped_case_has_the_published_data(name):
    case = _quiet(load_case, shipped_cases()[name])
    s = case.wing.sections[0]
    got = (case.wing.span, s.chord, s.elastic_axis, s.mass_axis, s.GJ, s.EI_flap, s.EI_lag, s.mass, s.inertia_twist)
    assert got == pytest.approx(PUBLISHED[name], rel=1e-12)
    assert len(case.wing.sections) == 1
    assert case.wing.reference_line == ((0.0, 0.0, 0.0), (0.0, PUBLISHED[name][0], 0.0))
    assert case.source.startswith("#")  # the provenance header travels with the case
    assert "Source" in case.source


def test_seed_configuration_with_tip_store():
    case = _quiet(load_case, "tang_dowell_store")  # a shipped case by name
    (store,) = case.stores
    assert (store.eta, store.mass, store.offset) == (1.0, 0.0417, (0.0, 0.0))
    assert store.inertia == (0.3783e-5, 0.9753e-4, 0.9753e-4)
    assert (case.aero.airfoil, case.aero.model) == ("naca6315", "riso")
    assert case.flight.gravity == pytest.approx(9.80665)
    assert case.damping.ratios == (0.02, 0.02, 0.031)


@pytest.mark.parametrize("name, airfoil, model, density, gravity, aoa", [
    ("tang_dowell_naca0012", "naca0012", "riso", 1.225, 9.80665, 1.0),
    ("patil", "flat_plate", "wagner", 0.0889, 0.0, 0.0),
    ("goland", "flat_plate", "wagner", 1.225, 0.0, 0.0),
])
def test_shipped_flight_and_aero(name, airfoil, model, density, gravity, aoa):
    case = _quiet(load_case, name)
    assert (case.aero.airfoil, case.aero.model) == (airfoil, model)
    assert (case.flight.density, case.flight.gravity, case.flight.root_aoa_deg) == (density, gravity, aoa)


@pytest.mark.parametrize("name", sorted(PUBLISHED))
def test_shipped_case_round_trips(name):
    case = _quiet(load_case, name)
    again = _quiet(loads_case, case_to_toml(case))
    assert replace(again, source="") == replace(case, source="")


# ---- conversion ----------------------------------------------------------------------------------


def test_minimal_case_defaults_and_types():
    case = _quiet(loads_case, MINIMAL)
    assert isinstance(case, Case)
    assert case.source == MINIMAL
    assert case.title == ""
    assert case.wing.elements == 8 and case.wing.span == pytest.approx(0.45)
    s = case.wing.sections[0]
    assert (s.elastic_axis, s.mass_axis, s.aero_center, s.eta) == (0.5, 0.5, 0.25, 0.0)
    assert s.EA is None and s.GA_chord is None and s.stiffness is None
    assert case.stores == () and case.loads == ()
    assert case.aero.airfoil == "flat_plate" and case.aero.constants == ()
    assert case.solver.max_iterations == 25


def test_rich_case_converts_every_table():
    case = _quiet(loads_case, RICH)
    w = case.wing
    assert w.reference_line == ((0.0, 0.0, 0.0), (0.1, 1.0, 0.0), (0.3, 2.0, 0.1))
    assert w.span == pytest.approx(math.dist((0, 0, 0), (0.1, 1, 0)) + math.dist((0.1, 1, 0), (0.3, 2, 0.1)))
    root, tip = w.sections
    assert (root.eta, tip.eta) == (0.0, 1.0)
    assert root.stiffness[3][4] == 10.0 and len(root.stiffness) == 6
    assert isinstance(root.GJ, float) and root.EA == 1e7 and tip.inertia_flap == 1e-4
    assert case.stores[0].offset == (0.02, -0.01)
    assert case.loads[0].follower is True and case.loads[0].force == (0.0, 0.0, -2.5)
    assert case.flight.speed == 20.0 and isinstance(case.flight.speed, float)
    assert case.damping.ratios == (0.01, 0.02) and case.damping.rayleigh_stiffness == 1e-4
    assert case.aero.constants == (("A1", 0.165), ("b1", 0.0455))  # sorted (name, value) pairs
    assert case.aero.constant("A2", 0.335) == 0.335
    assert case.solver.adaptive is False and case.solver.load_steps == 4


def test_rich_case_round_trips():
    case = _quiet(loads_case, RICH)
    text = case_to_toml(case)
    assert "[[sections]]" in text and "reference_line" in text and "span" not in text
    assert replace(_quiet(loads_case, text), source="") == replace(case, source="")


_positive = st.floats(min_value=1e-6, max_value=1e6)
_fraction = st.floats(min_value=0.0, max_value=1.0)


@settings(max_examples=100, deadline=None)
@given(span=_positive, elements=st.integers(1, 500), chord=_positive, ea=_fraction,
       stiff=st.lists(_positive, min_size=4, max_size=4), mass=_positive, store_eta=_fraction,
       aoa=st.floats(-90, 90), title=st.text(st.characters(blacklist_categories=("Cs",)), max_size=30))
def test_round_trip_property(span, elements, chord, ea, stiff, mass, store_eta, aoa, title):
    text = MINIMAL.replace("span = 0.45", f"span = {span!r}").replace("elements = 8", f"elements = {elements}")
    store = replace(_quiet(loads_case, RICH).stores[0], eta=store_eta)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CaseWarning)  # random values may well be suspicious
        case = loads_case(text.replace("chord = 0.05", f"chord = {chord!r}\nelastic_axis = {ea!r}\nmass_axis = {ea!r}"))
        case = replace(case, title=title, stores=(store,))
        for key, value in (("section.GJ", stiff[0]), ("section.EI_flap", stiff[1]), ("section.EI_lag", stiff[2]),
                           ("section.mass", mass), ("section.inertia_twist", stiff[3]),
                           ("flight.root_aoa_deg", aoa)):
            case = set_case_value(case, key, value)
        again = loads_case(case_to_toml(case))
    assert replace(again, source="") == replace(case, source="")


def test_airfoil_path_is_resolved_relative_to_the_case_file(tmp_path):
    (tmp_path / "polars").mkdir()
    polar = tmp_path / "polars" / "my_airfoil.csv"
    polar.write_text("alpha_deg,cl,cd,cm\n0,0,0.01,0\n")
    case_file = tmp_path / "case.toml"
    case_file.write_text(MINIMAL + '\n[aero]\nairfoil = "polars/my_airfoil.csv"\n')
    case = _quiet(load_case, case_file)
    assert case.aero.airfoil == str(polar.resolve())
    assert replace(_quiet(loads_case, case_to_toml(case)), source="") == replace(case, source="")


def test_missing_airfoil_file_is_an_error(tmp_path):
    case_file = tmp_path / "case.toml"
    case_file.write_text(MINIMAL + '\n[aero]\nairfoil = "polars/none.csv"\n')
    with pytest.raises(CaseError) as info:
        load_case(case_file)
    assert info.value.key == "aero.airfoil"
    assert str(tmp_path / "polars" / "none.csv") in str(info.value)


def test_builtin_airfoils_are_the_polar_library_names():
    polar = pytest.importorskip("flexwing.aero.polar")
    if not hasattr(polar, "builtin_names"):
        pytest.skip("the polar library has no list of built-in names")
    assert set(BUILTIN_AIRFOILS) == set(polar.builtin_names())


def test_check_reads_an_airfoil_file(tmp_path, capsys):
    pytest.importorskip("flexwing.aero.polar")
    (tmp_path / "junk.csv").write_text("this is not a polar\n")
    case_file = tmp_path / "case.toml"
    case_file.write_text(MINIMAL + '\n[aero]\nairfoil = "junk.csv"\n')
    assert main(["check", str(case_file)]) == 2
    err = capsys.readouterr().err
    assert "aero.airfoil" in err and "junk.csv" in err and "Traceback" not in err


# ---- errors --------------------------------------------------------------------------------------


def test_errors_are_collected_in_file_order_into_one_input_error():
    text = MINIMAL.replace("span = 0.45", "span = -0.45").replace("GJ = 0.95", 'GJ = "stiff"').replace(
        "mass = 0.235", "mass = 0.235\nEI_flp = 3")
    with pytest.raises(InputError) as info:
        loads_case(text, name="wing.toml")
    exc = info.value
    assert isinstance(exc, CaseError) and exc.exit_code == 2
    assert [p.key for p in exc.problems] == ["wing.span", "section.GJ", "section.EI_flp"]
    assert exc.key == "wing.span" and exc.value == -0.45
    message = str(exc)
    assert message.splitlines()[0] == "wing.toml: 3 problems"
    assert "line 2: wing.span = -0.45: must be > 0 (m)" in message
    assert 'line 7: section.GJ = "stiff": expected a number (N m^2), got a string' in message
    assert "did you mean `EI_flap`?" in message
    assert "section.EI_flap: is missing" not in message  # the misspelling explains it


def test_many_problems_stay_on_one_screen():
    text = "[wing]\nspan = 1\nelements = 2\n[section]\nchord = 1\n" + "".join(f"bad_{i} = {i}\n" for i in range(40))
    with pytest.raises(CaseError) as info:
        loads_case(text)
    lines = str(info.value).splitlines()
    assert len(info.value.problems) > 40
    assert len(lines) <= 15 and lines[-1].startswith("  ... and ")


def test_toml_syntax_error_names_the_key_and_line():
    with pytest.raises(CaseError) as info:
        loads_case(MINIMAL.replace("mass = 0.235", "mass = 0.235.1"), name="x.toml")
    assert info.value.key == "section.mass"
    assert str(info.value).startswith("x.toml, line 10: section.mass: invalid TOML")


def test_missing_file_and_binary_file(tmp_path):
    with pytest.raises(InputError, match="no such case file"):
        load_case(tmp_path / "nothing.toml")
    binary = tmp_path / "binary.toml"
    binary.write_bytes(b"\xff\xfe\x00title")
    with pytest.raises(InputError, match="UTF-8"):
        load_case(binary)


# ---- dotted overrides ----------------------------------------------------------------------------


@pytest.fixture
def store_case():
    return _quiet(load_case, "tang_dowell_store")


@pytest.mark.parametrize("key, value, get", [
    ("store.0.eta", 0.5, lambda c: c.stores[0].eta),
    ("store[0].eta", 0.25, lambda c: c.stores[0].eta),
    ("store.0.mass", 0.1, lambda c: c.stores[0].mass),
    ("section.GJ", 1.5, lambda c: c.wing.sections[0].GJ),
    ("flight.root_aoa_deg", 3.0, lambda c: c.flight.root_aoa_deg),
    ("flight.speed", np.float64(25.0), lambda c: c.flight.speed),
    ("wing.elements", np.int64(40), lambda c: c.wing.elements),
    ("store.0.offset", (0.01, 0.0), lambda c: c.stores[0].offset),
    ("damping.rayleigh_mass", 0.2, lambda c: c.damping.rayleigh_mass),
])
def test_override_sets_one_value(store_case, key, value, get):
    new = _quiet(set_case_value, store_case, key, value)
    assert get(new) == pytest.approx(value)
    assert type(get(new)) is type(get(store_case))
    assert new.source.startswith(f"# override: {key} = ")
    assert replace(set_case_value(new, key, get(store_case)), source="") == replace(store_case, source="")


def test_override_adds_an_aero_constant(store_case):
    new = _quiet(set_case_value, store_case, "aero.tau_f", 2.5)
    assert new.aero.constants == (("tau_f", 2.5),)


def test_overrides_accumulate_in_the_source(store_case):
    new = _quiet(set_case_value, _quiet(set_case_value, store_case, "store.0.eta", 0.5), "section.GJ", 2.0)
    assert new.source.splitlines()[:2] == ["# override: store.0.eta = 0.5", "# override: section.GJ = 2.0"]
    assert (new.stores[0].eta, new.wing.sections[0].GJ) == (0.5, 2.0)


@pytest.mark.parametrize("key, value, expected_key, fragment", [
    ("store.0.eta", 1.5, "store[0].eta", "in [0, 1]"),
    ("section.GJ", -1.0, "section.GJ", "must be > 0"),
    ("section.GJ", "1.0", "section.GJ", "remove the quotes"),
    ("wing.elements", 2.5, "wing.elements", "expected an integer"),
    ("section.GJJ", 1.0, "section.GJJ", "did you mean `GJ`?"),
    ("flight.speed", math.inf, "flight.speed", "finite"),
    ("store.3.eta", 0.5, "store.3.eta", "has 1 entries"),
    ("store.eta", 0.5, "store.eta", "give an index"),
    ("flight.speed.x", 1.0, "flight.speed.x", "is a value, not a table"),
])
def test_override_is_validated(store_case, key, value, expected_key, fragment):
    with pytest.raises(InputError) as info:
        set_case_value(store_case, key, value)
    assert info.value.key == expected_key
    assert fragment in str(info.value)
    assert str(info.value).startswith(f"override {key} = ") or info.value.key == key


def test_override_of_a_station_property():
    case = _quiet(loads_case, RICH)
    with pytest.raises(InputError, match=r"sections.<i>.GJ"):
        set_case_value(case, "section.GJ", 1.0)
    assert _quiet(set_case_value, case, "sections.1.GJ", 60.0).wing.sections[1].GJ == 60.0
    with pytest.raises(InputError, match="override wing.reference_line"):
        set_case_value(case, "wing.span", 3.0)
    line = [[0, 0, 0], [0, 2.0, 0]]
    assert _quiet(set_case_value, case, "wing.reference_line", line).wing.span == 2.0


def test_override_warns_like_a_file(store_case):
    with pytest.warns(CaseWarning, match=r"0.35 rad would be 20.1°"):
        set_case_value(store_case, "flight.root_aoa_deg", 0.35)


# ---- warnings ------------------------------------------------------------------------------------


@pytest.mark.parametrize("extra, key, fragment", [
    ("[flight]\nroot_aoa_deg = 0.35\n", "flight.root_aoa_deg", "root_aoa_deg is in degrees: 0.35 rad would be 20.1°"),
    ("[flight]\nroot_aoa_deg = -45\n", "flight.root_aoa_deg", "beyond stall"),
    ("[flight]\ndensity = 1000\n", "flight.density", "far from air"),
    ("[flight]\nspeed = 400\n", "flight.speed", "speed of sound"),
    ("[flight]\ngravity = 0.5\n", "flight.gravity", "9.80665"),
    ("[damping]\nratios = [0.02, 0.5]\n", "damping.ratios[1]", "fractions"),
    ("[[store]]\neta = 0\nmass = 1\n", "store[0].eta", "clamped root"),
    ("[[store]]\neta = 1\nmass = 1\noffset = [0.5, 0]\n", "store[0].offset", "more than 5 chords"),
    ("[[store]]\neta = 1\nmass = 1\ninertia = [0, 1e-4, 0]\n", "store[0].inertia", "triangle inequality"),
    ("[[load]]\neta = 1\n", "load[0]", "both zero"),
])
def test_suspicious_values_warn(extra, key, fragment):
    with pytest.warns(CaseWarning) as record:
        case = loads_case(MINIMAL + extra, name="w.toml")
    assert isinstance(case, Case)
    messages = [(w.message.key, str(w.message)) for w in record if issubclass(w.category, CaseWarning)]
    assert any(k == key and fragment in m and m.startswith("w.toml, line ") for k, m in messages), messages


def test_radius_of_gyration_and_mesh_warnings():
    text = MINIMAL.replace("inertia_twist = 2e-5", "inertia_twist = 2e-3").replace(
        "span = 0.45", "reference_line = [[0, 0, 0], [0, 0.2, 0], [0, 0.3, 0], [0, 0.4, 0.1]]").replace(
        "elements = 8", "elements = 2")
    with pytest.warns(CaseWarning) as record:
        loads_case(text)
    keys = {w.message.key for w in record}
    assert {"section.inertia_twist", "wing.elements"} <= keys


def test_warning_points_at_the_caller():
    with pytest.warns(CaseWarning) as record:
        loads_case(MINIMAL + "[flight]\nspeed = 400\n")
    assert record[0].filename == __file__


# ---- flexwing check ------------------------------------------------------------------------------


def test_check_prints_a_summary(capsys):
    assert main(["check", str(shipped_cases()["tang_dowell_store"])]) == 0
    out, err = capsys.readouterr()
    assert out.splitlines()[0] == "Tang & Dowell wing with tip store"
    for fragment in ("span 0.4508 m, 20 elements", "uniform: chord 0.0508 m", "1: 0.0417 kg at eta 1",
                     "loads     none", "density 1.225 kg/m^3", "naca6315, riso", "ratios 0.02, 0.02, 0.031"):
        assert fragment in out
    assert out.rstrip().endswith("valid") and err == ""


def test_check_json(tmp_path, capsys):
    path = tmp_path / "rich.toml"
    path.write_text(RICH)
    assert main(["check", str(path), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["valid"] is True and summary["elements"] == 12
    assert len(summary["sections"]) == 2 and summary["sections"][0]["stiffness_matrix"] is True
    assert summary["stores"][0]["mass"] == 0.5 and summary["loads"][0]["follower"] is True
    assert summary["aero"] == {"airfoil": "naca0012_re5e6", "model": "wagner", "constants": {"A1": 0.165,
                                                                                            "b1": 0.0455},
                               "apparent_mass": False, "induced": "none", "mirror": True, "tip_loss": "none",
                               "tip_loss_tau": None, "tip_loss_table": []}
    assert summary["warnings"] == []


def test_check_reports_warnings_and_problems(tmp_path, capsys):
    path = tmp_path / "case.toml"
    path.write_text(MINIMAL + "[flight]\nroot_aoa_deg = 0.2\n")
    assert main(["check", str(path)]) == 0
    out, err = capsys.readouterr()
    assert "flexwing check: warning:" in err and "flight.root_aoa_deg" in err
    assert out.rstrip().endswith("valid (1 warning)")
    path.write_text(MINIMAL.replace("elements = 8", "elements = 0"))
    assert main(["check", str(path), "--json"]) == 2
    out, err = capsys.readouterr()
    report = json.loads(out)
    assert report["valid"] is False and report["problems"][0]["key"] == "wing.elements"
    assert report["problems"][0]["line"] == 3
    assert err.startswith("flexwing check: error: ") and "wing.elements = 0: must be >= 1" in err
