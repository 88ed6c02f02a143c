"""The limit-cycle branch as data: its JSON document, its drawing, its files and resume, its inputs.

A coarse Tang & Dowell wing (6 elements, so that a few orbits take seconds) stands in for the
real one; the physics of the branch is checked in tests/validation/test_lco_continuation.py.
"""

from __future__ import annotations

import json

import pytest

from flexwing.analysis.periodic import branch_document, lco_continuation
from flexwing.errors import InputError
from flexwing.io.case_file import load_case, set_case_value, shipped_cases


@pytest.fixture(scope="module")
def coarse():
    return set_case_value(load_case(shipped_cases()["tang_dowell_naca0012"]), "wing.elements", 6)


@pytest.fixture(scope="module")
def branch(coarse):
    return lco_continuation(coarse, speeds=(20.0, 40.0), max_orbits=4)


def test_the_document_has_exactly_the_keys_of_the_issue(branch):
    doc = json.loads(json.dumps(branch_document(branch)))  # plain JSON
    assert set(doc) == {"hopf", "branch", "folds", "end"}
    assert set(doc["hopf"]) == {"speed", "frequency_hz", "kind"}
    assert doc["hopf"]["kind"] == "supercritical"
    assert len(doc["branch"]) == 4
    for e in doc["branch"]:
        assert set(e) == {"speed", "amplitude_flap", "amplitude_twist_deg", "frequency_hz", "stable", "floquet_max"}
    assert doc["end"] == "max-orbits"
    amps = [e["amplitude_twist_deg"] for e in doc["branch"]]
    assert amps == sorted(amps) and amps[0] > 0.5  # growing away from the Hopf point
    speeds = [e["speed"] for e in doc["branch"]]
    assert all(s > doc["hopf"]["speed"] for s in speeds)  # supercritical: above the flutter speed
    assert all(e["stable"] and e["floquet_max"] < 1.0 for e in doc["branch"])


def test_a_parameter_other_than_the_speed_is_named_in_the_document(branch):
    from dataclasses import replace

    other = replace(branch, parameter="flight.root_aoa_deg")
    doc = branch_document(other)
    assert doc["parameter"] == "flight.root_aoa_deg"
    assert "value" in doc["hopf"] and all("value" in e for e in doc["branch"])


def test_the_diagram_draws_stable_solid_unstable_dashed_and_marching_points(branch, tmp_path):
    pytest.importorskip("matplotlib")
    from dataclasses import replace

    from flexwing.plot.bifurcation import plot_branch

    o = branch.orbits
    folded = replace(branch, orbits=o[:2] + (replace(o[2], special="fold"), replace(o[3], stable=False)))
    file = tmp_path / "branch.png"
    ax = plot_branch(folded, marching=[(o[1].speed, o[1].amplitude_twist_deg)], file=file)
    assert file.exists() and file.stat().st_size > 1000
    styles = {(ln.get_label(), ln.get_linestyle()) for ln in ax.get_lines()}
    assert ("stable limit cycles", "-") in styles and ("unstable limit cycles", "--") in styles
    labels = {ln.get_label() for ln in ax.get_lines()}
    assert "fold" in labels and "time marching" in labels
    with pytest.raises(InputError):
        plot_branch(branch, quantity="nope")


def test_the_branch_is_written_as_it_grows_and_resumes(coarse, tmp_path):
    first = lco_continuation(coarse, speeds=(20.0, 40.0), max_orbits=2, out=tmp_path)
    doc = json.loads((tmp_path / "branch.json").read_text())
    assert len(doc["branch"]) == 2 and doc["end"] == "max-orbits"
    seen = []
    resumed = lco_continuation(coarse, speeds=(20.0, 40.0), max_orbits=4, out=tmp_path, resume=True,
                               progress=seen.append)
    assert len(resumed.orbits) == 4 and len(seen) == 2  # only the new orbits are computed
    assert resumed.hopf.value == first.hopf.value
    whole = lco_continuation(coarse, speeds=(20.0, 40.0), max_orbits=4)
    # the same steps from the same points; the corrector's history differs (its tolerance, 1e-5 in
    # rad of tip rotation and relative speed, is the precision of a point along the branch)
    for a, b in zip(resumed.orbits, whole.orbits):
        assert a.speed == pytest.approx(b.speed, rel=2e-5)
        assert a.amplitude_twist_deg == pytest.approx(b.amplitude_twist_deg, abs=2e-3)
    assert len(json.loads((tmp_path / "branch.json").read_text())["branch"]) == 4
    with pytest.raises(InputError, match="other inputs") as err:  # other inputs: not the same branch
        lco_continuation(coarse, speeds=(20.0, 41.0), max_orbits=4, out=tmp_path, resume=True)
    assert err.value.key == "--resume"  # the command line's option, as every resume refusal names it


def test_inputs_are_checked(coarse):
    with pytest.raises(InputError):
        lco_continuation(coarse, speeds=(40.0, 20.0))
    with pytest.raises(InputError):
        lco_continuation(coarse, speeds=(-1.0, 20.0))
    with pytest.raises(InputError):
        lco_continuation(coarse, parameter="flight.root_aoa_deg")  # a range is needed
    with pytest.raises(InputError):
        lco_continuation(coarse, speeds=(20.0, 40.0), max_orbits=0)
    with pytest.raises(InputError):
        lco_continuation(set_case_value(coarse, "aero.model", "steady"), speeds=(20.0, 40.0), max_orbits=1)


def test_no_flutter_in_the_range_is_an_error_that_says_so(coarse):
    from flexwing.errors import ConvergenceError

    with pytest.raises(ConvergenceError, match="no flutter"):
        lco_continuation(coarse, speeds=(10.0, 20.0), max_orbits=1)


def test_any_case_key_can_be_the_parameter(coarse):
    from flexwing.io.case_file import set_case_value

    case = set_case_value(coarse, "flight.speed", 29.7)  # above the coarse wing's flutter at 1 deg
    res = lco_continuation(case, parameter="flight.root_aoa_deg", speeds=(0.0, 3.0), max_orbits=2)
    # at 29.7 m/s the twist mode flutters once the root angle passes about 0.86 deg (the
    # equilibrium's twist and bending feed it); the cycles grow with the angle, stable
    assert 0.5 < res.hopf.value < 1.2 and res.hopf.speed == 29.7
    assert res.hopf.kind == "supercritical"
    assert all(o.speed == 29.7 and o.value > res.hopf.value and o.stable for o in res.orbits)
    doc = branch_document(res)
    assert doc["parameter"] == "flight.root_aoa_deg" and doc["branch"][0]["value"] == res.orbits[0].value


def test_the_result_files_give_the_branch_back(branch, tmp_path):
    pytest.importorskip("xarray")
    import numpy as np

    from flexwing.io.results import read_result, write_result

    files = write_result(tmp_path, "lco_branch", branch_document(branch), result=branch)
    back = read_result(files["netcdf"])
    assert type(back).__name__ == "LimitCycleBranch" and back.end == branch.end and back.message == branch.message
    assert branch_document(back) == branch_document(branch)  # the same numbers, to the last digit
    assert back.hopf.flutter_speed == branch.hopf.flutter_speed and back.hopf.curvature == branch.hopf.curvature
    for a, b in zip(back.orbits, branch.orbits):
        assert np.array_equal(a.multipliers, b.multipliers) and a.special == b.special
    rows = files["csv"].read_text().splitlines()
    assert rows[0].startswith("orbit,speed_m_s,amplitude_flap_m,amplitude_twist_deg,frequency_hz") and len(rows) == 5


def test_the_command_line_prints_the_document_and_writes_the_files(tmp_path, capsys):
    from flexwing.cli import main

    # --speeds A:B as the issue writes it (A,B is the same)
    argv = ["lco", "tang_dowell_naca0012", "--continuation", "--set", "wing.elements=6", "--speeds", "20:40",
            "--max-orbits", "2", "--json", "--out", str(tmp_path)]
    assert main(argv) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["end"] == "max-orbits" and len(doc["branch"]) == 2 and doc["hopf"]["kind"] == "supercritical"
    assert json.loads((tmp_path / "lco_branch.json").read_text()) == doc
    for name in ("lco_branch.nc", "lco_branch.csv", "lco_branch.case.toml", "branch.json", "continuation.npz"):
        assert (tmp_path / name).is_file(), name
    pytest.importorskip("matplotlib")
    assert main(["plot", str(tmp_path / "lco_branch.nc"), "--out", str(tmp_path / "again.png")]) == 0
    assert (tmp_path / "again.png").stat().st_size > 1000


def test_the_range_of_the_branch_reads_as_a_to_b_or_a_comma_pair():
    from flexwing.cli import build_parser
    from flexwing.commands.transient import _continuation_inputs

    def speeds(text):
        args = build_parser().parse_args(["lco", "tang_dowell_naca0012", "--continuation", "--speeds", text,
                                          "--first-step-deg", "0.5", "--max-step-deg", "6"])
        return _continuation_inputs(args)[0]

    assert speeds("28:31") == speeds("28,31") == speeds("31,28") == (28.0, 31.0)
