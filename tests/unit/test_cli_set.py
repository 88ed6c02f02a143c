"""``--set KEY=VALUE`` on the commands that take a case: the override is what runs, it is
validated like the file, and a bad one exits 2 naming the key."""

import json

import pytest

import flexwing
from flexwing.cli import main
from flexwing.commands._common import parse_override
from flexwing.io.case_file import set_case_value


def run(capsys, *args):
    code = main(list(args))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_override_gives_the_same_equilibrium_as_the_api(capsys):
    code, out, _ = run(capsys, "static", "tang_dowell_naca0012", "--speed", "30",
                       "--set", "flight.root_aoa_deg=2.2", "--set", "aero.model=wagner", "--json")
    assert code == 0
    got = json.loads(out)["tip"]["displacement"][2]
    case = flexwing.load_case("tang_dowell_naca0012")
    case = set_case_value(set_case_value(case, "flight.root_aoa_deg", 2.2), "aero.model", "wagner")
    want = flexwing.solve_static(case, speed=30.0).tip_displacement[2]
    assert got == pytest.approx(want, rel=1e-9)
    base = flexwing.solve_static(flexwing.load_case("tang_dowell_naca0012"), speed=30.0).tip_displacement[2]
    assert got > base + 0.01  # a higher root angle lifts the tip (it did change the case)


def test_strain_update_gives_the_default_update_s_equilibrium_in_fewer_iterations(capsys):
    """``--set solver.update=strain`` runs (docs/theory.md section 3): the Tang & Dowell wing's
    sag under its weight, the same tip to round-off, in 4 Newton iterations against 5."""
    runs = {}
    for update in ("nodal", "strain"):
        code, out, _ = run(capsys, "static", "tang_dowell", "--set", f"solver.update={update}", "--json")
        assert code == 0
        runs[update] = json.loads(out)
    assert runs["strain"]["tip"]["displacement"] == pytest.approx(runs["nodal"]["tip"]["displacement"], abs=1e-12)
    assert runs["strain"]["iterations"] < runs["nodal"]["iterations"]


def test_overrides_apply_in_order_and_check_reports_them(capsys):
    code, out, _ = run(capsys, "check", "tang_dowell_store", "--set", "store.0.eta=0.5",
                       "--set", "store.0.eta=0.75", "--json")
    assert code == 0
    doc = json.loads(out)
    assert doc["valid"] and doc["stores"][0]["eta"] == 0.75


@pytest.mark.parametrize("text, value", [
    ("flight.speed=20", 20), ("damping.ratios=[0.02, 0.03]", [0.02, 0.03]), ("aero.model=riso", "riso"),
    ("aero.airfoil=\"my polar.csv\"", "my polar.csv"), ("wing.elements = 12", 12),
])
def test_values_are_read_as_toml_or_bare_strings(text, value):
    assert parse_override(text)[1] == value


@pytest.mark.parametrize("item, words", [
    ("flight.root_aoa=2", ["flight.root_aoa", "root_aoa_deg"]),       # misspelt key: the suggestion
    ("flight.density=-1", ["flight.density"]),                         # out of range
    ("flight.speed=fast", ["flight.speed", "number"]),                 # wrong type
    ("damping.ratios=[0.02,", ["damping.ratios", "TOML"]),             # unreadable value
    ("flight.speed", ["--set", "KEY=VALUE"]),                          # no '='
    ("solver.update=sideways", ["solver.update", '"nodal", "strain"']),  # not one of the choices
])
def test_bad_override_exits_2_and_names_it(capsys, item, words):
    code, out, err = run(capsys, "static", "tang_dowell_store", "--set", item)
    assert code == 2
    assert "Traceback" not in err
    for w in words:
        assert w in err, (w, err)


def test_the_written_case_records_the_override_and_reloads_to_it(capsys, tmp_path):
    code, _, _ = run(capsys, "static", "tang_dowell_naca0012", "--speed", "10",
                     "--set", "flight.root_aoa_deg=2.2", "--out", str(tmp_path))
    assert code == 0
    text = (tmp_path / "static.case.toml").read_text()
    assert "# override: flight.root_aoa_deg = 2.2" in text
    assert flexwing.load_case(tmp_path / "static.case.toml").flight.root_aoa_deg == 2.2


def test_a_reader_that_closes_the_pipe_ends_the_command_quietly():
    # `flexwing check CASE | head -1`: the reader goes away before the summary is written
    import subprocess
    import sys

    p = subprocess.Popen([sys.executable, "-m", "flexwing", "check", "tang_dowell_store"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    p.stdout.close()
    err = p.stderr.read().decode()
    assert p.wait(timeout=120) == 141
    assert "Traceback" not in err and "BrokenPipe" not in err, err
