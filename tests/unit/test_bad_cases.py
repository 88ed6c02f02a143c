"""A corpus of hand-written bad case files: each must fail `flexwing check` with exit code 2 and a
message that names the offending key (and says what is wrong), without a traceback."""

from __future__ import annotations

import pytest

from flexwing.cli import main

WING = """\
[wing]
span = 0.45
elements = 8
"""

SECTION = """\
[section]
chord = 0.05
GJ = 0.95
EI_flap = 0.42
EI_lag = 18.4
mass = 0.235
inertia_twist = 2e-5
"""

STATIONS = """\
[[sections]]
eta = 0.0
chord = 0.05
GJ = 0.95
EI_flap = 0.42
EI_lag = 18.4
mass = 0.235
inertia_twist = 2e-5

[[sections]]
eta = 0.5
chord = 0.04
GJ = 0.8
EI_flap = 0.3
EI_lag = 15.0
mass = 0.2
inertia_twist = 1.5e-5

[[sections]]
eta = 1.0
chord = 0.03
GJ = 0.6
EI_flap = 0.2
EI_lag = 10.0
mass = 0.15
inertia_twist = 1e-5
"""

STORE = """\
[[store]]
eta = 1.0
mass = 0.0417
offset = [0.0, 0.0]
inertia = [0.3783e-5, 0.9753e-4, 0.9753e-4]
"""

VALID = WING + SECTION


def sub(text: str, old: str, new: str) -> str:
    """``text`` with ``old`` replaced (which must be there)."""
    assert old in text, old
    return text.replace(old, new)


STIFFNESS = "stiffness = [[1e6, 0, 0, 0, 0, 0], [0, 1e7, 0, 0, 0, 0], [0, 0, 1e6, 0, 0, 0],\n" \
            "             [0, 0, 0, 0.42, {a}, 0], [0, 0, 0, {b}, 0.95, 0], [0, 0, 0, 0, 0, 18.4]]\n"

# (id, case file text, key the message must name, fragment of the message)
CORPUS = [
    ("misspelt key", sub(VALID, "EI_flap = 0.42", "EI_flp = 0.42"), "section.EI_flp", "did you mean `EI_flap`?"),
    ("missing required key", sub(VALID, "GJ = 0.95\n", ""), "section.GJ", "is missing: required, torsional"),
    ("negative stiffness", sub(VALID, "GJ = 0.95", "GJ = -0.95"), "section.GJ", "must be > 0 (N m^2)"),
    ("zero chord", sub(VALID, "chord = 0.05", "chord = 0"), "section.chord", "must be > 0 (m)"),
    ("number in quotes", sub(VALID, "chord = 0.05", 'chord = "0.05"'), "section.chord", "remove the quotes"),
    ("boolean as a number", sub(VALID, "mass = 0.235", "mass = true"), "section.mass", "a boolean is not a number"),
    ("fractional element count", sub(VALID, "elements = 8", "elements = 8.5"), "wing.elements",
     "expected an integer"),
    ("no elements", sub(VALID, "elements = 8", "elements = 0"), "wing.elements", "must be >= 1"),
    ("zero span", sub(VALID, "span = 0.45", "span = 0.0"), "wing.span", "must be > 0"),
    ("span and reference line", sub(VALID, "span = 0.45", "span = 0.45\nreference_line = [[0, 0, 0], [0, 1, 0]]"),
     "wing.reference_line", "not both"),
    ("neither span nor reference line", sub(VALID, "span = 0.45\n", ""), "wing.span", "reference_line"),
    ("one-point reference line", sub(VALID, "span = 0.45", "reference_line = [[0, 0, 0]]"), "wing.reference_line",
     "needs at least 2 entries"),
    ("zero-length segment", sub(VALID, "span = 0.45", "reference_line = [[0, 0, 0], [0, 1, 0], [0, 1, 0]]"),
     "wing.reference_line[2]", "zero length"),
    ("two-coordinate keypoint", sub(VALID, "span = 0.45", "reference_line = [[0, 0, 0], [0, 1]]"),
     "wing.reference_line[1]", "expected 3 values"),
    ("store eta beyond the tip", VALID + STORE + sub(STORE, "eta = 1.0", "eta = 1.5"), "store[1].eta",
     "must be in [0, 1]"),
    ("massless store", VALID + sub(STORE, "mass = 0.0417", "mass = 0.0"), "store[0].mass", "must be > 0 (kg)"),
    ("negative store inertia", VALID + sub(STORE, "0.3783e-5, 0.9753e-4", "0.3783e-5, -0.9753e-4"),
     "store[0].inertia[1]", ">= 0"),
    ("store offset with three values", VALID + sub(STORE, "[0.0, 0.0]", "[0.0, 0.0, 0.0]"), "store[0].offset",
     "expected 2 values"),
    ("store as a single table", VALID + sub(STORE, "[[store]]", "[store]"), "store", "[[store]] (double brackets)"),
    ("section as an array of tables", WING + sub(SECTION, "[section]", "[[section]]"), "section",
     "stations along the span are [[sections]]"),
    ("section and sections", VALID + STATIONS, "sections", "not both"),
    ("no section", WING, "section", "is missing"),
    ("stations not ascending", WING + sub(STATIONS, "eta = 0.5", "eta = 0.0"), "sections[1].eta", "ascending"),
    ("first station not at the root", WING + sub(STATIONS, "eta = 0.0", "eta = 0.1"), "sections[0].eta",
     "at the root"),
    ("last station not at the tip", WING + sub(STATIONS, "eta = 1.0", "eta = 0.9"), "sections[2].eta", "at the tip"),
    ("single station", WING + STATIONS.split("\n\n")[0] + "\n", "sections", "needs at least 2 entries"),
    ("station without eta", WING + sub(STATIONS, "eta = 0.5\n", ""), "sections[1].eta", "is missing"),
    ("eta in a uniform section", sub(VALID, "[section]", "[section]\neta = 0.5"), "section.eta",
     "[[sections]]"),
    ("asymmetric stiffness", VALID + STIFFNESS.format(a=0.1, b=0.2), "section.stiffness[3][4]", "not symmetric"),
    ("indefinite stiffness", VALID + STIFFNESS.format(a=5.0, b=5.0), "section.stiffness", "not positive definite"),
    ("five-row stiffness", VALID + "stiffness = [[1, 0, 0, 0, 0, 0]]\n", "section.stiffness",
     "expected 6 values, got 1"),
    ("elastic axis off the chord", sub(VALID, "chord = 0.05", "chord = 0.05\nelastic_axis = 1.2"),
     "section.elastic_axis", "must be in [0, 1] (chord fraction)"),
    ("inertia below m d^2", sub(VALID, "chord = 0.05", "chord = 0.05\nmass_axis = 0.9"), "section.inertia_twist",
     "includes m d^2"),
    ("nan speed", VALID + "[flight]\nspeed = nan\n", "flight.speed", "must be a finite number"),
    ("infinite force", VALID + "[[load]]\neta = 1.0\nforce = [0.0, 0.0, -inf]\n", "load[0].force[2]",
     "must be a finite number (N)"),
    ("negative density", VALID + "[flight]\ndensity = -1.225\n", "flight.density", "must be >= 0"),
    ("root angle beyond 90 degrees", VALID + "[flight]\nroot_aoa_deg = 120\n", "flight.root_aoa_deg",
     "in [-90, 90] (deg)"),
    ("built-in twist beyond 90 degrees", WING + sub(STATIONS, "mass = 0.15", "mass = 0.15\ntwist_deg = -95"),
     "sections[2].twist_deg", "in [-90, 90] (deg)"),
    ("station airfoil file missing", WING + sub(STATIONS, "mass = 0.15", 'mass = 0.15\nairfoil = "nope.csv"'),
     "sections[2].airfoil", "nor a polar file"),
    ("damping ratio of 1", VALID + "[damping]\nratios = [0.02, 0.02, 1.0]\n", "damping.ratios[2]",
     "must be in [0, 1)"),
    ("unknown aero model", VALID + '[aero]\nmodel = "Riso"\n', "aero.model", "did you mean `riso`?"),
    ("aero model as a number", VALID + "[aero]\nmodel = 3\n", "aero.model", "expected one of"),
    ("airfoil file that does not exist", VALID + '[aero]\nairfoil = "polars/none.csv"\n', "aero.airfoil",
     "nor a polar file"),
    ("indicial constants beyond 1", VALID + "[aero]\nA1 = 0.6\nA2 = 0.6\n", "aero.A2", "exceeds 1"),
    ("misspelt table", VALID + "[flght]\nspeed = 10\n", "flght", "did you mean `flight`?"),
    ("key in the wrong table", sub(VALID, "elements = 8", "elements = 8\nspeed = 10"), "wing.speed",
     "belongs in [flight]"),
    ("title after a table header", VALID + 'title = "late"\n', "section.title", "top of the file"),
    ("unquoted string", VALID + "[aero]\nairfoil = naca0012\n", "aero.airfoil", 'strings need quotes: "naca0012"'),
    ("decimal comma", sub(VALID, "mass = 0.235", "mass = 0,235"), "section.mass", "decimal separator is a point"),
    ("key given twice", sub(VALID, "GJ = 0.95", "GJ = 0.95\nGJ = 0.96"), "section.GJ", "is given twice"),
    ("follower as a string", VALID + '[[load]]\neta = 1.0\nfollower = "yes"\n', "load[0].follower",
     "expected true or false"),
    ("zero tolerance", VALID + "[solver]\ntolerance = 0\n", "solver.tolerance", "must be in (0, 1)"),
    ("negative cutbacks", VALID + "[solver]\nmax_cutbacks = -1\n", "solver.max_cutbacks", "must be >= 0"),
    ("table where a value belongs", VALID + "[flight]\nspeed = {value = 10}\n", "flight.speed",
     "expected a number (m/s), got a table"),
    ("several problems", sub(sub(VALID, "span = 0.45", "span = -1"), "GJ = 0.95", "GJ = 0"), "wing.span",
     "section.GJ = 0: must be > 0"),
]


def test_corpus_is_large_and_ids_are_unique():
    assert len(CORPUS) >= 25
    assert len({c[0] for c in CORPUS}) == len(CORPUS)


@pytest.mark.parametrize("text, key, fragment", [c[1:] for c in CORPUS], ids=[c[0] for c in CORPUS])
def test_bad_case_is_rejected_with_a_useful_message(tmp_path, capsys, text, key, fragment):
    path = tmp_path / "bad.toml"
    path.write_text(text, encoding="utf-8")
    assert main(["check", str(path)]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err.startswith(f"flexwing check: error: {path}")
    assert key in err, err
    assert fragment in err, err
    assert "Traceback" not in err
    assert len(err.splitlines()) <= 25


def test_first_problem_in_the_file_comes_first(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text(sub(sub(VALID, "span = 0.45", "span = -1"), "GJ = 0.95", "GJ = 0") + "[flight]\nspeed = -1\n")
    assert main(["check", str(path)]) == 2
    lines = capsys.readouterr().err.splitlines()
    assert lines[0].endswith("3 problems")
    assert [ln.split(": ")[1].split(" = ")[0] for ln in lines[1:]] == ["wing.span", "section.GJ", "flight.speed"]


def test_not_a_text_file(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00")
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert str(path) in err and "UTF-8" in err and "Traceback" not in err


def test_no_such_file(tmp_path, capsys):
    assert main(["check", str(tmp_path / "none.toml")]) == 2
    err = capsys.readouterr().err
    assert "no such case file" in err and "tang_dowell_store" in err
