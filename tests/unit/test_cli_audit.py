"""Inputs that used to pass unnoticed or end in a traceback, and results that used to be reported
as a success although they are not one: each now ends with a message that names the argument and
the value (exit code 2), or is reported as what it is.

- a range's count (too many, zero, one for two different ends), and an empty item of a list;
- ``flexwing plot``: an empty file name, a file cut short, a mode label that is not among the
  computed modes, an empty mode, and the options a kind of drawing does not read;
- a flutter sweep whose first speed is already past a flutter (or divergence) speed: "none in
  the range" would hide it, so the result says so;
- a trim whose equations are solved only by a control turned beyond its range, or by an attitude
  of the aircraft flying backwards: no trim (exit code 3), with what the solution had;
- a sweep's point files: they hold no timing, so identical runs give identical bytes;
- a result's ``NAME.case.toml`` runs again from the results' folder, a case's own polar file too.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from flexwing.cli import main
from flexwing.commands._common import parse_range
from flexwing.errors import InputError


@pytest.mark.parametrize("text, words", [
    ("10:20:100000", ["100000 values is too many", "at most 10000"]),
    ("40:20:0", ["count", "whole number >= 1", "got 0"]),
    ("10:20:2.5", ["count", "got 2.5"]),
    ("10:20:1", ["count of 1 needs start = stop"]),
    ("1,,2", ["cannot read the range '1,,2'"]),
    ("1,2,", ["cannot read the range '1,2,'"]),
])
def test_a_range_says_what_is_wrong_with_it(text, words):
    with pytest.raises(InputError) as err:
        parse_range(text, "--speeds")
    for w in words:
        assert w in str(err.value), (w, str(err.value))
    assert parse_range("20:20:1", "--speeds").tolist() == [20.0]  # one value: start = stop
    assert parse_range("1, 2", "--speeds").tolist() == [1.0, 2.0]


@pytest.fixture(scope="module")
def modes_nc(tmp_path_factory):
    out = tmp_path_factory.mktemp("modes")
    assert main(["modes", "tang_dowell_store", "--set", "wing.elements=4", "--n", "3", "--out", str(out)]) == 0
    return out / "modes.nc"


def _fails(capsys, argv, *words):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    for w in words:
        assert w in err, (w, err)
    return err


def test_plot_refuses_an_empty_name_and_a_file_cut_short(capsys, modes_nc, tmp_path):
    _fails(capsys, ["plot", ""], "RESULT", "an empty file name")
    cut = tmp_path / "cut.nc"
    cut.write_bytes(modes_nc.read_bytes()[:2000])  # an interrupted copy
    _fails(capsys, ["plot", str(cut)], "cut.nc", "is not a flexwing result file, or is cut short")


def test_plot_names_the_modes_there_are(capsys, modes_nc, tmp_path):
    png = str(tmp_path / "m.png")
    err = _fails(capsys, ["plot", str(modes_nc), "--kind", "mode", "--mode", "twist 9", "--out", png],
                 "--mode", "'twist 9'", "flap 1")
    assert "KeyError" not in err
    _fails(capsys, ["plot", str(modes_nc), "--kind", "mode", "--mode", "", "--out", png], "--mode", "an empty mode")
    _fails(capsys, ["plot", str(modes_nc), "--kind", "modes", "--modes", "1,,2", "--out", png],
           "--modes", "an empty item")
    _fails(capsys, ["plot", str(modes_nc), "--kind", "modes", "--modes", "1,twist 9", "--out", png],
           "--modes", "'twist 9'")
    assert main(["plot", str(modes_nc), "--kind", "mode", "--mode", "flap 1", "--out", png]) == 0


@pytest.mark.parametrize("extra, flag", [
    (["--kind", "modes", "--damping", "ratio"], "--damping"),
    (["--kind", "modes", "--normalise"], "--normalise"),
    (["--kind", "modes", "--branches", "flap 1"], "--branches"),
    (["--kind", "modes", "--every", "2"], "--every"),
    (["--kind", "mode", "--scale", "3"], "--scale"),
    (["--kind", "mode", "--modes", "1,2"], "--modes"),
    (["--kind", "modes", "--mode", "2"], "--mode"),
    (["--kind", "mode", "--fps", "5"], "--fps"),
    (["--kind", "vtk", "--svg"], "--svg"),
])
def test_plot_refuses_an_option_its_kind_does_not_read(capsys, modes_nc, tmp_path, extra, flag):
    suffix = ".vtu" if "vtk" in extra else ".png"
    _fails(capsys, ["plot", str(modes_nc), *extra, "--out", str(tmp_path / f"x{suffix}")], flag, "does not apply")


def test_a_sweep_that_starts_past_flutter_says_so():
    """The Tang & Dowell wing with its store flutters at 29.04 m/s (linear approach, the default
    sweep); started at 30 m/s its twist branch is unstable at every speed, so no crossing can be
    found, and the result must not read like a stable range."""
    from flexwing.analysis.flutter import flutter_sweep
    from flexwing.io.case_file import load_case

    res = flutter_sweep(load_case("tang_dowell_store"), np.linspace(30.0, 45.0, 4), approach="linear")
    assert res.flutter_speed is None
    assert any("unstable already at the first speed, 30 m/s" in m and "twist 1" in m for m in res.messages)
    below = flutter_sweep(load_case("tang_dowell_store"), np.linspace(20.0, 35.0, 4), approach="linear")
    assert below.flutter_speed == pytest.approx(29.04, abs=0.05)
    assert not any("first speed" in m for m in below.messages)


@pytest.mark.parametrize("argv, words", [
    (["trim", "hale", "--speed", "1"], ["no trim within the model's range", "attitude"]),
    (["trim", "hale", "--load-factor", "10"], ["no trim within the model's range", "elevator", "+-45 deg"]),
])
def test_a_trim_beyond_the_model_is_no_trim(capsys, argv, words):
    """At 1 m/s the HALE aircraft's trim equations are solved only at an attitude of -90 deg; at a
    load factor of 10 only with the elevator at thousands of degrees.  Neither is a trim."""
    assert main(argv) == 3
    err = capsys.readouterr().err
    assert "Traceback" not in err
    for w in words:
        assert w in err, (w, err)


def test_a_sweeps_point_files_hold_no_timing(tmp_path):
    from flexwing.studies.sweep.grid import PointRecord

    rec = PointRecord(3, {"f": [1.0, 2.0]}, False, "", seconds=0.25)
    doc = rec.to_json()
    assert "seconds" not in doc
    back = PointRecord.from_json(json.loads(json.dumps(doc)))
    assert back.values == rec.values and np.isnan(back.seconds)
    old = dict(doc, seconds=1.5)  # a folder written before: its timing is not read back either
    assert np.isnan(PointRecord.from_json(old).seconds)


def test_the_case_file_of_a_result_runs_again_from_its_folder(tmp_path, monkeypatch, capsys):
    """A case that names its polar file relative to its own folder: ``NAME.case.toml`` in the
    results' folder names it by its absolute path (the user's text, which would not find it from
    there, stays in NAME.nc's ``case_toml``), and runs again to the same equilibrium."""
    from flexwing.io.case_file import shipped_cases

    src = tmp_path / "case"
    src.mkdir()
    text = shipped_cases()["tang_dowell_store"].read_text().replace('airfoil = "naca6315"', 'airfoil = "mine.csv"')
    assert 'airfoil = "mine.csv"' in text
    (src / "case.toml").write_text(text)
    polar = shipped_cases()["tang_dowell_store"].parents[1] / "polars" / "naca6315.csv"
    (src / "mine.csv").write_text(polar.read_text())
    monkeypatch.chdir(tmp_path)
    assert main(["static", "case/case.toml", "--speed", "20", "--out", "r1", "--json"]) == 0
    first = json.loads(capsys.readouterr().out)
    again = (tmp_path / "r1" / "static.case.toml").read_text()
    assert str((src / "mine.csv").resolve()) in again
    assert main(["static", "r1/static.case.toml", "--speed", "20", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["tip"] == first["tip"]
    plain = tmp_path / "r2"  # a case with built-in airfoils only: its text as written
    assert main(["static", "tang_dowell_store", "--speed", "20", "--out", str(plain), "--json"]) == 0
    capsys.readouterr()
    assert (plain / "static.case.toml").read_text() == shipped_cases()["tang_dowell_store"].read_text()


def test_modes_versus_speed_says_which_branches_stay_real(capsys):
    """Beside the modes, the sweep follows the two lowest real roots: the table gives their rate
    (1/s), labelled "(real)", not a frequency of 0 and a damping of 1 under a label the modes have."""
    assert main(["modes", "tang_dowell_store", "--set", "wing.elements=4", "--speeds", "10:30:3", "--n", "4",
                 "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    modes = doc["sweep"][0]["modes"]
    labels = [m["label"] for m in modes]
    assert len(set(labels)) == len(labels)
    real = [m for m in modes if m.get("real")]
    assert len(real) == 2 and all("(real)" in m["label"] and m["rate"] < 0 for m in real)
    assert all(m["frequency_hz"] > 0 for m in modes if not m.get("real"))


@pytest.mark.parametrize("argv, flag", [
    (["modes", "tang_dowell_store", "--speeds", "10"], "--speeds"),
    (["flutter", "tang_dowell_store", "--theodorsen", "--model", "steady"], "--theodorsen"),
    (["modes", "tang_dowell_store", "--speeds", "10:20:2", "--theodorsen", "--set", "aero.model=steady"],
     "--theodorsen"),
])
def test_modes_and_flutter_refuse_before_they_start(capsys, argv, flag):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert f"error: {flag}:" in err and "started" not in err and "Traceback" not in err


def test_more_modes_than_the_model_has_is_said(capsys):
    assert main(["modes", "tang_dowell_store", "--set", "wing.elements=4", "--n", "1000"]) == 0
    assert "--n 1000: the model has 24 modes; all of them are given" in capsys.readouterr().err


@pytest.mark.parametrize("argv, flag, words", [
    (["static", "hale", "--speed", "10"], "hale", ["is a free aircraft", "flexwing trim"]),
    (["flutter", "hale", "--speeds", "5:10:2"], "hale", ["is a free aircraft", "--about trim"]),
    (["modes", "hale", "--speeds", "10:20:2"], "hale", ["is a free aircraft", "--about trim"]),
    (["gust", "hale", "--speed", "25"], "hale", ["is a free aircraft", "simulate --gust"]),
    (["sweep", "hale", "--vary", "flight.speed=20,25", "--analysis", "static"], "hale", ["is a free aircraft"]),
    (["flutter", "tang_dowell", "--about", "trim", "--speeds", "20:30:3"], "--about trim", ["not a free aircraft"]),
    (["modes", "tang_dowell", "--about", "trim"], "--about trim", ["not a free aircraft"]),
    (["flutter", "hale", "--about", "trim", "--approach", "linear", "--speeds", "20:30:3"], "--approach",
     ["does not go with --about trim"]),
    (["sweep", "tang_dowell", "--vary", "flight.speed=1,2", "--analysis", "static", "--speed", "5"], "--speed",
     ["varies flight.speed"]),
    (["sweep", "tang_dowell_store", "--vary", "damping.ratios=[0.01,0.02]", "--analysis", "modes"], "--vary",
     ["a list cannot be varied"]),
    (["gust", "tang_dowell", "--speed", "20", "--tuned-gust", "5", "--gust-velocity", "0"], "--gust-velocity",
     ["nonzero"]),
])
def test_an_analysis_that_does_not_apply_to_the_case_is_refused_first(capsys, argv, flag, words):
    """A free aircraft held for a static solve drifts as a rigid body until it has no lift (150 m
    at 10 m/s, 'converged'); the analyses about a clamped structure refuse it, and those about
    trim a clamped case, before any work."""
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert f"error: {flag}:" in err and "Traceback" not in err and "started" not in err, err
    for w in words:
        assert w in err, (w, err)


def test_a_structure_without_mass_has_no_modes(tmp_path, capsys):
    case = tmp_path / "z.toml"
    case.write_text("[wing]\nspan = 0.4508\nelements = 6\n[section]\nchord = 0.0508\nGJ = 0.9539\n"
                    "EI_flap = 0.4186\nEI_lag = 18.44\nmass = 0.0\ninertia_twist = 0.0\n")
    for argv in (["modes", str(case), "--n", "3"], ["flutter", str(case), "--approach", "linear", "--speeds", "5:20:4"]):
        assert main(argv) == 2
        captured = capsys.readouterr()
        assert "the structure carries no mass" in captured.err and "Traceback" not in captured.err
        assert "DSYGVX" not in captured.out


def test_an_overflow_is_not_an_equilibrium(tmp_path, capsys):
    """A tip force of 1e200 N overflows the residual: its norm and the convergence threshold (scaled by
    the loads) are both inf, which used to pass for converged in 0 iterations."""
    case = tmp_path / "big.toml"
    case.write_text("[wing]\nspan = 0.4508\nelements = 6\n[section]\nchord = 0.0508\nGJ = 0.9539\n"
                    "EI_flap = 0.4186\nEI_lag = 18.44\nmass = 0.2351\ninertia_twist = 2.056e-5\n"
                    "[[load]]\neta = 1.0\nforce = [0, 0, 1e200]\n")
    assert main(["static", str(case)]) == 3
    err = capsys.readouterr().err
    assert "did not converge" in err and "not finite" in err


def test_a_polar_whose_lift_falls_through_zero_is_named(tmp_path):
    from flexwing.aero.polar import load_polar

    p = tmp_path / "falling.csv"
    p.write_text("alpha_deg,cl,cd,cm\n-4,0.4,0.01,0\n-2,0.2,0.01,0\n2,-0.2,0.01,0\n4,-0.4,0.01,0\n")
    with pytest.raises(InputError) as err:
        load_polar(str(p))
    assert "falls through zero between -2 and 2 deg" in str(err.value)


@pytest.mark.parametrize("name, value", [("FLEXWING_KERNELS", "xyz"), ("FLEXWING_CASE_CACHE", "maybe")])
def test_an_unknown_switch_of_the_environment_is_refused(monkeypatch, capsys, name, value):
    monkeypatch.setenv(name, value)
    assert main(["check", "tang_dowell"]) == 2
    assert f"error: {name}: unknown value {value!r}" in capsys.readouterr().err


def test_a_command_without_progress_that_wrote_results_ends_its_log_too(tmp_path, capsys):
    """A single static solve has no progress to report, but its folder gets the final line as every
    other command's does; a command refused before any work writes nothing there."""
    out = tmp_path / "s"
    assert main(["static", "tang_dowell_store", "--set", "wing.elements=4", "--speed", "10", "--out", str(out)]) == 0
    assert (out / "flexwing.log").read_text().splitlines()[-1] == "flexwing static: finished (exit code 0)"
    before = {p.name: p.stat().st_mtime_ns for p in out.iterdir()}
    assert main(["static", "tang_dowell_store", "--speed", "nan", "--out", str(out)]) == 2
    assert {p.name: p.stat().st_mtime_ns for p in out.iterdir()} == before
    capsys.readouterr()
