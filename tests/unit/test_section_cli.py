"""``flexwing polar`` and ``flexwing section`` on the command line, and the ``run_section`` API."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from flexwing.analysis.section import (HarmonicPitch, MexicanHat, PitchSeries, RampPitch, SectionResult,
                                       StepPitch, run_section)
from flexwing.cli import main

SHORT = "# attached only\nalpha_deg,cl,cd,cm\n-4,-0.44,0.01,0\n0,0,0.008,0\n4,0.44,0.01,0\n8,0.88,0.012,0\n"


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_polar_json(capsys):
    code, out, err = run(capsys, "polar", "naca0012", "--json")
    assert code == 0
    doc = json.loads(out)
    assert doc["alpha0_deg"] == pytest.approx(0.0, abs=1e-9)
    assert doc["CLa_per_rad"] == pytest.approx(0.11 * 180 / math.pi)
    assert doc["CD0"] == pytest.approx(0.0064) and doc["CM0"] == 0.0
    assert set(doc["table"]) == {"alpha_deg", "cl", "cd", "cm", "f_st", "cl_fs"}
    assert len(doc["x_st"]["f"]) == 11 and any("Sheldahl" in s for s in doc["provenance"])


def test_polar_table_and_plot(capsys, tmp_path):
    png = tmp_path / "polar.png"
    code, out, _ = run(capsys, "polar", "naca6315", "--plot", str(png))
    assert code == 0 and png.stat().st_size > 20_000
    assert "alpha0" in out and "CLa" in out and "Risoe-R-1354" in out


def test_polar_from_a_path(capsys, tmp_path):
    path = tmp_path / "short.csv"
    path.write_text(SHORT)
    code, out, _ = run(capsys, "polar", str(path), "--json")
    assert code == 0 and json.loads(out)["CLa_per_deg"] == pytest.approx(0.11)


def test_section_harmonic_json_is_the_last_cycle(capsys):
    code, out, _ = run(capsys, "section", "naca6315", "--mean-deg", "12", "--amplitude-deg", "4", "--k", "0.1",
                       "--cycles", "3", "--steps-per-cycle", "120", "--json")
    assert code == 0
    doc = json.loads(out)
    assert set(doc) == {"t", "alpha_deg", "cl", "cd", "cm"}
    assert len(doc["t"]) == 121
    period = 2 * math.pi / 0.1  # T_u = 1 s by default
    assert doc["t"][-1] - doc["t"][0] == pytest.approx(period)
    assert min(doc["alpha_deg"]) == pytest.approx(8.0, abs=1e-6) and max(doc["alpha_deg"]) == pytest.approx(16.0)
    assert max(doc["cl"]) > 1.45  # dynamic overshoot above the static maximum 1.40


def test_section_mexican_hat_json_is_the_whole_run(capsys):
    code, out, _ = run(capsys, "section", "naca6315", "--mexican-hat", "--mean-deg", "12", "--amplitude-deg", "4",
                       "--tw", "15", "--t0", "100", "--json")
    doc = json.loads(out)
    assert code == 0 and doc["t"][0] == 0.0 and doc["t"][-1] == pytest.approx(200.0)
    i = int(np.argmax(doc["alpha_deg"]))
    assert doc["t"][i] == pytest.approx(100.0) and doc["alpha_deg"][i] == pytest.approx(16.0)


def test_section_options_change_the_result(capsys):
    base = ["section", "naca6315", "--mean-deg", "12", "--cycles", "2", "--steps-per-cycle", "90", "--json"]
    cl = {}
    for tag, extra in {"riso": [], "wagner": ["--model", "wagner"], "tau_f": ["--set", "tau_f=6"],
                       "pivot": ["--pivot", "0.5"], "speed": ["--speed", "2.0"]}.items():
        code, out, _ = run(capsys, *base, *extra)
        assert code == 0
        cl[tag] = np.array(json.loads(out)["cl"])
    for tag in ("wagner", "tau_f", "pivot"):
        assert np.max(np.abs(cl[tag] - cl["riso"])) > 1e-3, tag
    # --speed only rescales time (T_u = b/U): the same k gives the same coefficients
    assert np.max(np.abs(cl["speed"] - cl["riso"])) < 1e-9


def test_section_step_ramp_series_and_plot(capsys, tmp_path):
    code, out, _ = run(capsys, "section", "flat_plate", "--step", "--amplitude-deg", "2", "--model", "wagner",
                       "--t-end", "20", "--json")
    doc = json.loads(out)
    assert code == 0 and doc["cl"][-1] < 2 * math.pi * math.radians(2)
    code, out, _ = run(capsys, "section", "naca6315", "--ramp", "--mean-deg", "0", "--amplitude-deg", "20",
                       "--duration", "20", "--json")
    assert code == 0 and max(json.loads(out)["alpha_deg"]) == pytest.approx(20.0)
    series = tmp_path / "pitch.csv"
    t = np.linspace(0, 50, 101)
    series.write_text("t,alpha_deg\n" + "\n".join(f"{a},{5 + 3 * math.sin(0.2 * a)}" for a in t) + "\n")
    png = tmp_path / "series.png"
    code, out, _ = run(capsys, "section", "naca6315", "--series", str(series), "--plot", str(png))
    assert code == 0 and png.stat().st_size > 20_000 and "whole run" in out
    png = tmp_path / "loops.png"
    code, out, _ = run(capsys, "section", "naca6315", "--mean-deg", "21", "--plot", str(png))
    assert code == 0 and png.stat().st_size > 20_000 and "loop area" in out


@pytest.mark.parametrize("argv,words", [
    (["section", "naca6315", "--set", "tauf=3"], "tauf"),
    (["section", "naca6315", "--set", "tau_f"], "NAME=VALUE"),
    (["section", "naca6315", "--set", "tau_f=slow"], "number"),
    (["section", "naca9999"], "built-in"),
    (["section", "naca6315", "--model", "theodorsen"], "riso"),
    (["section", "naca6315", "--step", "--k", "0.2"], "harmonic"),
    (["section", "naca6315", "--k", "-1"], "argument --k: must be 0 < value <= 10"),
    (["section", "naca6315", "--half-chord", "0"], "argument --half-chord: must be 0 < value <= 100 m"),
    (["polar", "naca9999"], "built-in"),
])
def test_bad_input_exits_2_without_traceback(capsys, argv, words):
    code, out, err = run(capsys, *argv)
    assert code == 2 and "Traceback" not in err and words in err, err


def test_riso_on_a_polar_without_stall_names_file_and_line(capsys, tmp_path):
    path = tmp_path / "short.csv"
    path.write_text(SHORT)
    code, _, err = run(capsys, "section", str(path))
    assert code == 2 and f"{path}:6" in err and "stall" in err
    code, out, _ = run(capsys, "section", str(path), "--model", "wagner", "--json")
    assert code == 0


def test_run_section_api():
    res = run_section("naca6315", HarmonicPitch(12.0, 4.0, 0.1, cycles=2), model="riso", steps_per_cycle=100)
    assert isinstance(res, SectionResult) and res.periodic and res.reduced_frequency == 0.1
    assert res.states.shape == (201, 4) and res.cl.shape == res.t.shape
    lc = res.last_cycle()
    assert len(lc.t) == 101 and lc.t[0] == pytest.approx(res.period)
    for motion in (MexicanHat(3.0, 4.0), StepPitch(0.0, 5.0), RampPitch(0.0, 10.0, 5.0),
                   PitchSeries((0.0, 10.0, 20.0), (0.0, 5.0, 0.0))):
        r = run_section("naca6315", motion, model="quasi-steady")
        assert not r.periodic and r.last_cycle() is r and np.all(np.isfinite(r.cl))


# ---- input checks: each refused with exit code 2, the argument and the value named, no traceback ----


@pytest.fixture
def no_run(monkeypatch):
    """A refused command line must stop before the section is run."""
    import flexwing.analysis.section as section

    def refuse(*args, **kwargs):
        raise AssertionError("run_section started although the command line is invalid")

    monkeypatch.setattr(section, "run_section", refuse)


def refused(capsys, *argv):
    code, out, err = run(capsys, *argv)
    assert code == 2 and "Traceback" not in err and 'File "' not in err, (argv, err)
    return err


def test_cycles_times_steps_per_cycle_is_capped(capsys, no_run):
    err = refused(capsys, "section", "naca0012", "--cycles", "1000", "--steps-per-cycle", "100000")
    assert "--cycles 1000" in err and "--steps-per-cycle 100000" in err and "100,000,000" in err, err
    assert "10,000,000" in err, err


def test_a_pitch_series_beyond_180_deg_names_file_row_time_and_value(capsys, tmp_path, no_run):
    path = tmp_path / "s4.csv"
    path.write_text("t,alpha_deg\n0,0\n1,1\n2,300\n")
    err = refused(capsys, "section", "naca0012", "--series", str(path))
    assert f"{path}:4" in err and "alpha_deg = 300" in err and "t = 2 s" in err and "180" in err, err
    path.write_text("t,alpha_deg\n0,0\n1,-180.5\n")
    err = refused(capsys, "section", "naca0012", "--series", str(path))
    assert f"{path}:3" in err and "-180.5" in err, err


def test_a_pitch_series_of_one_row_says_it_needs_two(capsys, tmp_path, no_run):
    path = tmp_path / "s1.csv"
    path.write_text("t,alpha_deg\n0,0\n")
    err = refused(capsys, "section", "naca0012", "--series", str(path))
    assert f"{path}:2" in err and "1 data row" in err and "at least two rows" in err, err


def test_pitch_series_api_checks_the_angles_and_the_count():
    from flexwing.errors import InputError

    with pytest.raises(InputError, match=r"alpha_deg = 233 at t = 1 s"):
        PitchSeries((0.0, 1.0), (0.0, 233.0))
    with pytest.raises(InputError, match="at least two times, got 1"):
        PitchSeries((0.0,), (0.0,))
    PitchSeries((0.0, 1.0), (-180.0, 180.0))  # the ends of the range are allowed


@pytest.mark.parametrize("argv,option,value,allowed", [
    (["--cycles", "1", "--dt", "0.1"], "--dt", "given 0.1", "--series"),
    (["--step", "--steps-per-cycle", "100"], "--steps-per-cycle", "given 100", "harmonic"),
    (["--step", "--cycles", "6"], "--cycles", "given 6", "harmonic"),  # its default value, given: refused too
    (["--tw", "3"], "--tw", "given 3", "--mexican-hat"),
    (["--t0", "5"], "--t0", "given 5", "--ramp"),
    (["--t-end", "5"], "--t-end", "given 5", "--step"),
    (["--step", "--duration", "3"], "--duration", "given 3", "--ramp"),
    (["--mexican-hat", "--k", "0.2"], "--k", "given 0.2", "harmonic"),
    (["--ramp", "--tw", "3"], "--tw", "given 3", "--mexican-hat"),
    (["--series", "{series}", "--mean-deg", "2"], "--mean-deg", "given 2", "--ramp"),
    (["--series", "{series}", "--t-end", "9"], "--t-end", "given 9", "--ramp"),
    (["--series", "{series}", "--steps-per-cycle", "90"], "--steps-per-cycle", "given 90", "harmonic"),
])
def test_an_option_the_motion_does_not_read_is_refused(capsys, tmp_path, no_run, argv, option, value, allowed):
    series = tmp_path / "pitch.csv"
    series.write_text("t,alpha_deg\n0,0\n1,1\n2,0\n")
    argv = [a.replace("{series}", str(series)) for a in argv]
    err = refused(capsys, "section", "naca0012", *argv)
    assert f"error: {option}:" in err and value in err and allowed in err and "applies only to" in err, err


def test_the_options_each_motion_reads_are_accepted(capsys, tmp_path):
    series = tmp_path / "pitch.csv"
    series.write_text("t,alpha_deg\n0,0\n1,1\n2,0\n")
    for argv in (["--k", "0.2", "--cycles", "1", "--steps-per-cycle", "40", "--mean-deg", "1", "--amplitude-deg", "2"],
                 ["--mexican-hat", "--tw", "2", "--t0", "5", "--t-end", "10", "--dt", "0.1", "--mean-deg", "1"],
                 ["--step", "--t-end", "3", "--dt", "0.1", "--amplitude-deg", "2"],
                 ["--ramp", "--duration", "1", "--t0", "1", "--t-end", "3", "--dt", "0.1"],
                 ["--series", str(series), "--dt", "0.1"]):
        code, out, err = run(capsys, "section", "naca0012", "--model", "quasi-steady", *argv, "--json")
        assert code == 0, (argv, err)


@pytest.mark.parametrize("argv,option,words", [
    (["--ramp", "--duration", "1", "--t-end", "3", "--t0", "5"], "--t0", ["--t0 5 s", "--t-end 3 s"]),
    (["--ramp", "--t-end", "3", "--t0", "3"], "--t0", ["--t0 3 s", "--t-end 3 s"]),
    (["--mexican-hat", "--t0", "60", "--t-end", "50"], "--t0", ["--t0 60 s", "--t-end 50 s"]),
    (["--mexican-hat", "--t-end", "50"], "--t-end", ["100 s (the default of --t0)", "--t-end 50 s"]),
    (["--mexican-hat", "--t0", "0"], "--t0", ["--t0 0 s", "0 s"]),
])
def test_a_motion_that_starts_after_the_end_of_the_run_is_refused(capsys, no_run, argv, option, words):
    err = refused(capsys, "section", "naca0012", *argv)
    assert f"error: {option}:" in err and all(w in err for w in words), err


@pytest.mark.parametrize("item,words", [
    ("tau_p=-1", ["--set tau_p", "must be positive", "got -1"]),
    ("A1=abc", ["--set A1", "must be a number", "'abc'"]),
    ("tau_f=nan", ["--set tau_f", "finite", "got nan"]),
    ("A2=0.9", ["--set A2", "A1 + A2 < 1", "A2 = 0.9"]),
    ("b1=0", ["--set b1", "must be positive", "got 0"]),
])
def test_a_bad_model_constant_names_set_the_key_and_the_value(capsys, no_run, item, words):
    err = refused(capsys, "section", "naca0012", "--set", item)
    assert all(w in err for w in words), err
