"""The command line of a free aircraft: ``trim`` (its JSON contract), ``modes`` of a free
structure and about trim, ``flutter --about trim``, ``simulate --control``, ``check``, and the
case-file checks of ``[body]``, ``[[control]]`` and ``[[thrust]]``.

The aircraft is ``tests/data/cases/stiff_aircraft.toml`` (nearly rigid, so every command is
quick); the numbers are checked against hand calculations in
tests/verification/test_free_flight.py, here only their form and consistency."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from flexwing.cli import main
from flexwing.errors import InputError
from flexwing.io.case_file import case_to_toml, load_case, loads_case

CASE = str(Path(__file__).resolve().parents[1] / "data" / "cases" / "stiff_aircraft.toml")


def _json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_trim_json_has_the_contract_keys(capsys):
    doc = _json(capsys, ["trim", CASE, "--speed", "20", "--json"])
    for key in ("converged", "speed", "alpha_deg", "thrust", "controls", "members"):
        assert key in doc, key
    assert doc["converged"] and doc["speed"] == 20.0
    assert set(doc["thrust"]) == {"motor"} and set(doc["controls"]) == {"elevator"}
    assert [m["name"] for m in doc["members"]] == ["right", "left", "boom", "nose", "tail"]
    for m in doc["members"]:
        assert set(m) == {"name", "eta", "displacement", "twist_deg"}
    path = _json(capsys, ["trim", CASE, "--speeds", "15:25:3", "--json"])
    assert [p["speed"] for p in path["path"]] == [15.0, 20.0, 25.0]
    assert path["path"][1]["alpha_deg"] == pytest.approx(doc["alpha_deg"], rel=1e-9)
    alphas = [p["alpha_deg"] for p in path["path"]]
    assert alphas[0] > alphas[1] > alphas[2]  # faster: less incidence


def test_trim_rigid_and_pull_up(capsys):
    level = _json(capsys, ["trim", CASE, "--speed", "20", "--rigid", "--json"])
    pull = _json(capsys, ["trim", CASE, "--speed", "20", "--rigid", "--load-factor", "2", "--json"])
    assert level["rigid"] and pull["load_factor"] == 2.0
    assert pull["alpha_deg"] > level["alpha_deg"] and pull["pitch_rate"] > 0


def test_trim_text_and_files(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["trim", CASE, "--speed", "20", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "angle of attack" in text and "thrust motor" in text and "(trimmed)" in text
    for name in ("trim.nc", "trim.csv", "trim.json", "trim.case.toml"):
        assert (out / name).exists(), name
    from flexwing.io.results import read_result

    back = read_result(out / "trim.nc")
    doc = json.loads((out / "trim.json").read_text())
    assert back.alpha_deg == pytest.approx(doc["alpha_deg"], rel=1e-12)
    assert back.controls["elevator"] == pytest.approx(doc["controls"]["elevator"], rel=1e-12)


def test_trim_of_a_glider_reports_its_glide_and_keeps_it_in_the_files(tmp_path, capsys):
    """The motor's magnitude given as 0: no thrust to trim, so the path angle is trimmed (a glide);
    the text, the JSON and the result files carry it, and the file reads back the same glide."""
    glide = ["trim", CASE, "--speed", "20", "--set", "thrust.motor.magnitude=0"]
    doc = _json(capsys, glide + ["--json"])
    assert doc["converged"] and doc["path_angle_deg"] < 0 and doc["thrust"] == {"motor": 0.0}
    assert doc["glide_ratio"] == pytest.approx(1 / np.tan(np.radians(-doc["path_angle_deg"])), rel=1e-12)
    assert doc["sink_rate"] == pytest.approx(20 * np.sin(np.radians(-doc["path_angle_deg"])), rel=1e-12)
    level = _json(capsys, ["trim", CASE, "--speed", "20", "--json"])
    assert level["path_angle_deg"] == 0.0 and level["glide_ratio"] is None
    out = tmp_path / "g"
    assert main(glide + ["--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "trim, glide at U = 20 m/s" in text and "glide ratio" in text and "unbalanced" not in text
    from flexwing.io.results import read_result

    back = read_result(out / "trim.nc")
    assert back.path_angle_deg == pytest.approx(doc["path_angle_deg"], rel=1e-12) and "path_angle" in back.trimmed
    assert "path_angle_deg" in (out / "trim_trim.csv").read_text().splitlines()[0]
    climb = _json(capsys, ["trim", CASE, "--speed", "20", "--set", "thrust.motor.magnitude=20", "--json"])
    assert climb["path_angle_deg"] > 0 and climb["sink_rate"] < 0


def test_trim_of_a_clamped_wing_is_an_input_error(capsys):
    assert main(["trim", "patil", "--speed", "20"]) == 2
    err = capsys.readouterr().err
    assert "[body]" in err and "Traceback" not in err


def test_modes_of_a_free_structure_list_its_rigid_body_modes_first(capsys):
    doc = _json(capsys, ["modes", CASE, "--n", "8", "--json"])
    kinds = [m["kind"] for m in doc["modes"]]
    assert kinds[:6] == ["rigid"] * 6 and "rigid" not in kinds[6:]
    f = [m["frequency_hz"] for m in doc["modes"]]
    assert max(f[:6]) < 1e-6 * f[6]


def test_modes_about_trim_names_the_flight_modes(capsys):
    doc = _json(capsys, ["modes", CASE, "--about", "trim", "--speed", "20", "--json"])
    assert doc["about"] == "trim" and len(doc["sweep"]) == 1
    names = [m["name"] for m in doc["sweep"][0]["modes"]]
    for mode in ("phugoid", "short period", "roll"):
        assert mode in names
    assert doc["sweep"][0]["alpha_deg"] > 0


def test_flutter_about_trim(capsys):
    doc = _json(capsys, ["flutter", CASE, "--about", "trim", "--speeds", "15:25:3", "--json"])
    assert doc["approach"] == "trim" and len(doc["trim"]) == 3
    assert "phugoid" in [m["kind"] for m in doc["modes"]]
    assert isinstance(doc["unstable"], list)


def test_simulate_a_doublet_from_trim(capsys):
    doc = _json(capsys, ["simulate", CASE, "--speed", "20", "--t-end", "0.4", "--dt", "0.02",
                         "--control", "elevator=doublet:3:0.2", "--json"])
    assert doc["converged"]
    att = np.asarray(doc["attitude_deg"])
    path = np.asarray(doc["flight_path"])
    assert att.shape == (21, 3) and path.shape == (21, 3)
    assert path[-1, 0] == pytest.approx(-20.0 * 0.4, rel=0.02)  # flying forward (-x) at 20 m/s
    assert np.ptp(att[:, 1]) > 0.05  # the doublet pitches it
    assert np.abs(att[:, [0, 2]]).max() < 1e-6  # and only pitches it


@pytest.mark.parametrize("bad", ["elevator=doublet:3", "rudder=step:2", "elevator=wiggle:1", "elevator=step:60",
                                 "=step:1"])
def test_simulate_control_inputs_are_checked(capsys, bad):
    assert main(["simulate", CASE, "--speed", "20", "--t-end", "0.1", "--control", bad]) == 2
    err = capsys.readouterr().err
    assert "--control" in err and "Traceback" not in err


def test_check_prints_mass_centre_of_gravity_and_inertia(capsys):
    assert main(["check", CASE]) == 0
    text = capsys.readouterr().out
    assert "40.6 kg" in text and "centre of gravity (-0.1567" in text and "Ixx" in text
    doc = _json(capsys, ["check", CASE, "--json"])
    assert doc["mass_properties"]["mass"] == pytest.approx(40.6)
    assert doc["controls"][0]["cl_delta"] == pytest.approx(3.8264, rel=1e-4)  # thin-airfoil, 25 % flap
    assert doc["thrusts"][0]["magnitude"] is None


def test_aircraft_cases_round_trip_through_toml():
    for name in ("hale", "helios"):
        case = load_case(name)
        again = loads_case(case_to_toml(case), name=name)
        assert again.body == case.body and again.controls == case.controls and again.thrusts == case.thrusts


BASE = Path(CASE).read_text()


@pytest.mark.parametrize("edit, key, words", [
    (BASE.replace('[body]\nreference = "right:0.0"', '[body]\nreference = "right:0.0"\n\n[[clamp]]\nat = "right:0.0"'),
     "clamp", "no [[clamp]]"),
    (BASE.replace('reference = "right:0.0"', 'reference = "rihgt:0.0"'), "body.reference", "names no member"),
    (BASE.replace('reference = "right:0.0"', 'reference = "right:0.0"\ntrim_control = "rudder"'),
     "body.trim_control", "names no control"),
    (BASE.replace('member = "tail"\ncd_delta', 'member = "boom"\ncd_delta'), "control[0].member", "without strips"),
    (BASE.replace('cd_delta = 0.05', 'cd_delta = 0.05\neta = [0.8, 0.2]'), "control[0].eta", "start < end"),
    (BASE.replace('cd_delta = 0.05', 'cd_delta = 0.05\ngain = 0.0'), "control[0].gain", "zero"),
    (BASE.replace('at = "right:0.0"\n\n[flight]', 'at = "right:0.0"\nmagnitude = -3.0\n\n[flight]'),
     "thrust[0].magnitude", ">= 0"),
    (BASE.replace('name = "motor"', 'name = "elevator"'), "thrust[0].name", "name of a control"),
])
def test_aircraft_tables_are_checked(edit, key, words):
    with pytest.raises(InputError) as exc:
        loads_case(edit)
    assert key in str(exc.value) and words in str(exc.value)
