"""Defects of an audit of the case inputs, each fixed: bad input is refused with a message that
names the key (or FILE:LINE), the value and what is allowed, with exit code 2 and no traceback on
the command line; valid input the audit found refused (controls on a [wing], a name-based --set
that several entries share) works."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import flexwing
from flexwing.aero.polar import load_polar
from flexwing.aero.polar_io import read_polar_table
from flexwing.cli import main
from flexwing.errors import InputError
from flexwing.io.case_file import case_to_toml, loads_case, set_case_value, shipped_cases

from test_bad_cases import SECTION, STATIONS, WING, sub
from test_polar_io import HEADER, ROWS, write

MEMBERS = Path(__file__).resolve().parents[1] / "data" / "cases" / "hinged_tip.toml"
POLARS = Path(flexwing.__file__).resolve().parent / "data" / "polars"


def run(capsys, *args):
    code = main([str(a) for a in args])
    out = capsys.readouterr()
    return code, out.out, out.err


def refused(capsys, *args, words=()):
    """The command exits 2 without a traceback; its message has every one of ``words``."""
    code, _, err = run(capsys, *args)
    assert code == 2, err
    assert "Traceback" not in err, err
    for w in words:
        assert w in err, (w, err)
    return err


FLAP = '\n[[control]]\nname = "flap"\nmember = "wing"\neta = [0.5, 1.0]\n'


# ---- 1. [[control]] on a [wing] case ------------------------------------------------------------
def test_a_control_on_a_wing_case_is_checked_and_acts(tmp_path, capsys):
    path = write(tmp_path, WING + SECTION + FLAP, "flap.toml")
    code, out, err = run(capsys, "check", path, "--json")
    assert code == 0 and "Traceback" not in err, err
    doc = json.loads(out)
    assert doc["valid"] and [c["name"] for c in doc["controls"]] == ["flap"]
    code, _, err = run(capsys, "check", "tang_dowell", "--set", 'control=[{name="flap",member="wing"}]')
    assert code == 0, err
    # written back as the [wing] it was, so that the keys of a [wing] still override it
    case = flexwing.load_case(path)
    text = case_to_toml(case)
    assert "[wing]" in text and "[[member]]" not in text and "[[control]]" in text
    assert loads_case(text).controls == case.controls
    assert set_case_value(case, "section.GJ", 1.5).members[0].sections[0].GJ == 1.5
    # the flap deflected down lifts the tip
    tips = [flexwing.solve_static(set_case_value(case, "control.flap.deflection_deg", d), speed=20.0)
            .tip_displacement[2] for d in (0.0, 5.0)]
    assert tips[1] > tips[0] + 1e-3


def test_a_control_on_a_wing_case_must_name_the_wing(tmp_path, capsys):
    path = write(tmp_path, WING + SECTION + sub(FLAP, 'member = "wing"', 'member = "wong"'), "flap.toml")
    refused(capsys, "check", path, words=("control[0].member", '"wong"', "`wing`"))
    refused(capsys, "check", "tang_dowell", "--set", 'control=[{name="flap",member="tip"}]',
            words=("control[0].member", '"tip"', "`wing`"))


# ---- 2. a name-based --set sets every entry of that name -----------------------------------------
def test_a_name_shared_by_several_entries_sets_them_all(capsys):
    code, out, err = run(capsys, "check", "hale", "--set", "control.aileron.cl_delta=9", "--json")
    assert code == 0, err
    ailerons = [c for c in json.loads(out)["controls"] if c["name"] == "aileron"]
    assert len(ailerons) == 2 and all(c["cl_delta"] == 9.0 for c in ailerons)
    assert sorted(c["gain"] for c in ailerons) == [-1.0, 1.0]  # the rest of each entry is kept
    code, out, err = run(capsys, "check", "helios", "--set", "thrust.motors.magnitude=10", "--json")
    assert code == 0, err
    motors = [t for t in json.loads(out)["thrusts"] if t["name"] == "motors"]
    assert len(motors) == 5 and all(t["magnitude"] == 10.0 for t in motors)
    # by index, one entry
    hale = flexwing.load_case("hale")
    one = set_case_value(hale, "control.1.cl_delta", 9.0)
    assert [c.cl_delta for c in one.controls if c.name == "aileron"].count(9.0) == 1


def test_an_unknown_name_is_still_refused(capsys):
    refused(capsys, "check", "hale", "--set", "control.ailron.cl_delta=9",
            words=("control.ailron.cl_delta", "'ailron'", "did you mean `aileron`?"))


# ---- 3. a missing list is said to be missing -------------------------------------------------------
@pytest.mark.parametrize("case, item, words", [
    ("tang_dowell", "store.0.eta=0.5", ["store.0.eta", "no [[store]] entries", "add a [[store]] table"]),
    ("tang_dowell", "thrust.0.magnitude=1", ["thrust.0.magnitude", "no [[thrust]] entries"]),
    ("tang_dowell_store", "sections.0.GJ=1", ["sections.0.GJ", "one [section]", "not [[sections]]",
                                               "give section.GJ"]),
    ("helios", "member.right_inner.sections.0.GJ=1",
     ["member.right_inner.sections.0.GJ", "member.right_inner has one [member.section]",
      "give member.right_inner.section.GJ"]),
])
def test_a_missing_list_is_named_as_missing(capsys, case, item, words):
    err = refused(capsys, "check", case, "--set", item, words=words)
    assert "is a table, not a list" not in err


def test_the_member_of_a_wing_case_takes_the_wing_keys_and_names_the_others():
    case = flexwing.load_case("tang_dowell")
    assert set_case_value(case, "member.wing.inertia", "consistent").members[0].inertia == "consistent"
    with pytest.raises(InputError) as info:
        set_case_value(case, "member.wing.airfoil", "naca0012")
    assert "member.wing.airfoil" in str(info.value) and "aero.airfoil" in str(info.value)


# ---- 4. a name where the entries have none: the index in its place ------------------------------
def test_the_hint_for_a_name_where_entries_have_none_keeps_the_rest_of_the_key(capsys):
    err = refused(capsys, "check", "helios", "--set", "store.centre_pod.mass=10",
                  words=("store.centre_pod.mass", "without names", "e.g. store.0.mass"))
    assert "store.0.centre_pod" not in err


# ---- 5. polar files: a column twice, a negative drag ---------------------------------------------
def test_a_column_given_twice_is_refused(tmp_path, capsys):
    text = HEADER.replace("alpha_deg,cl,cd,cm", "alpha_deg,cl,cl,cd") + "\n".join(ROWS) + "\n"
    path = write(tmp_path, text, "twice.csv")
    with pytest.raises(InputError) as info:
        read_polar_table(path)
    assert f"{path}:2" in str(info.value) and "column cl is given twice" in str(info.value)
    refused(capsys, "polar", path, words=(f"{path}:2", "cl", "twice"))


def test_a_negative_drag_is_refused(tmp_path, capsys):
    rows = [",".join(r.split(",")[:2] + ["-0.5"] + r.split(",")[3:]) for r in ROWS]
    path = write(tmp_path, HEADER + "\n".join(rows) + "\n", "negative.csv")
    with pytest.raises(InputError) as info:
        load_polar(path)
    assert f"{path}:3" in str(info.value) and "cd = -0.5" in str(info.value) and "below zero" in str(info.value)
    refused(capsys, "check", "tang_dowell", "--set", f'aero.airfoil="{path}"', words=(f"{path}:3", "-0.5"))


def test_no_shipped_polar_has_a_column_twice_or_a_negative_drag():
    files = sorted(POLARS.glob("*.csv"))
    assert len(files) >= 6
    for path in files:
        table = read_polar_table(path)  # refuses either
        assert (table.cd >= 0).all(), path


# ---- 6. a joint given twice ---------------------------------------------------------------------
def test_a_joint_given_twice_is_refused(tmp_path, capsys):
    text = MEMBERS.read_text()
    twice = sub(text, "[[clamp]]", '[[joint]]\nat = ["tip:0.0", "inboard:1.0"]\nkind = "hinge"\n\n[[clamp]]')
    refused(capsys, "check", write(tmp_path, twice, "twice.toml"), words=("joint[1].at", "joint[0]", "twice"))


# ---- 7. a member's or a station's polar: the file and line named ---------------------------------
def test_member_and_station_polar_errors_name_the_file(tmp_path, capsys):
    p3 = write(tmp_path, HEADER + "\n".join(ROWS[:3]) + "\n", "p3.csv")
    where = f"{p3}:5"  # the last of its three rows
    members = sub(MEMBERS.read_text(), 'name = "tip"\n', 'name = "tip"\nairfoil = "p3.csv"\n')
    refused(capsys, "check", write(tmp_path, members, "member.toml"),
            words=("member[1].airfoil", '"p3.csv"', where, "only 3 data rows"))
    stations = WING + sub(STATIONS, "mass = 0.15", 'mass = 0.15\nairfoil = "p3.csv"')
    refused(capsys, "check", write(tmp_path, stations, "stations.toml"),
            words=("sections[2].airfoil", where, "only 3 data rows"))
    # the [aero] airfoil named the file already
    refused(capsys, "check", "tang_dowell", "--set", f'aero.airfoil="{p3}"', words=("aero.airfoil", where))


# ---- 8. TOML dates and times: shown as written ------------------------------------------------------
@pytest.mark.parametrize("written, kind", [("1979-05-27", "a date"), ("07:32:00", "a time"),
                                           ("1979-05-27T07:32:00", "a date-time")])
def test_a_date_where_a_number_belongs_is_shown_as_written(capsys, written, kind):
    err = refused(capsys, "check", "tang_dowell", "--set", f"flight.speed={written}",
                  words=(f"flight.speed = {written}", "expected a number", f"got {kind}"))
    assert "datetime" not in err


def test_a_date_in_a_case_file_is_shown_as_written(tmp_path, capsys):
    path = write(tmp_path, WING + SECTION + "\n[flight]\nspeed = 1979-05-27\n", "date.toml")
    err = refused(capsys, "check", path, words=("flight.speed = 1979-05-27", "expected a number"))
    assert "datetime" not in err
    refused(capsys, "check", "tang_dowell", "--set", "title=1979-05-27", words=('"1979-05-27"', "quotes"))


def test_every_shipped_case_is_still_valid_and_written_back_the_same():
    for name, path in shipped_cases().items():
        case = flexwing.load_case(path)
        again = loads_case(case_to_toml(case))
        assert again.members == case.members and again.controls == case.controls, name
