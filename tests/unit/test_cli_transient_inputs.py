"""``flexwing simulate`` and ``flexwing lco``: input that is refused with a message naming the
argument, the value and the rule (exit code 2, no traceback, nothing computed): control inputs
(``--control``), a pitch table beyond 90 deg (``--pitch``), options of an excitation that is not
given, a perturbation given twice, an excitation that starts after the end of the run, and
``--resume`` on a folder that holds another command's result."""

from __future__ import annotations

import json

import pytest

from flexwing.cli import main

SIMULATE = ["simulate", "tang_dowell_store", "--set", "wing.elements=4", "--t-end", "0.01", "--speed", "20"]
HALE = ["simulate", "hale", "--t-end", "0.02", "--dt", "0.01"]
LCO = ["lco", "tang_dowell_store", "--set", "wing.elements=4", "--speeds", "20", "--t-end", "0.01", "--dt", "0.005"]


@pytest.fixture
def no_computation(monkeypatch):
    """The analyses fail the test if they are called: the input is refused before any work."""
    import flexwing.analysis.periodic as periodic
    import flexwing.analysis.transient as transient
    import flexwing.studies.bifurcation as bifurcation

    def refuse(*args, **kwargs):
        raise AssertionError("the computation started although the command line is invalid")

    monkeypatch.setattr(transient, "simulate", refuse)
    monkeypatch.setattr(bifurcation, "bifurcation_sweep", refuse)
    monkeypatch.setattr(periodic, "lco_continuation", refuse)


def _refused(capsys, argv, *names):
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2, (argv, err)
    assert "Traceback" not in err and 'File "' not in err, err
    for name in names:
        assert name in err, (name, err)
    return err


# ---- 1. --control ------------------------------------------------------------------------------
def test_control_messages_name_the_real_problem(tmp_path, monkeypatch, capsys, no_computation):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "c1.csv").write_text("t,deflection_deg\n0,0\n0.01,nan\n")
    err = _refused(capsys, [*HALE, "--control", "elevator=table:nonexist.csv"], "--control",
                   "elevator=table:nonexist.csv", "'nonexist.csv' does not exist")
    assert "must be numbers" not in err
    _refused(capsys, [*HALE, "--control", "elevator=step:abc"], "--control", "elevator=step:abc",
             "the amplitude 'abc' is not a number", "+-45 deg")
    _refused(capsys, [*HALE, "--control", "elevator=doublet:1:-1"], "--control", "elevator=doublet:1:-1",
             "the duration must be a finite time > 0 s, got -1")
    _refused(capsys, [*HALE, "--control", "elevator=table:c1.csv"], "--control", "c1.csv, line 3",
             "'nan' is not a finite number")


def test_control_tables_are_read_as_documented(tmp_path, monkeypatch, capsys, no_computation):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "noheader.csv").write_text("0,0\n0.01,1\n")
    (tmp_path / "big.csv").write_text("t,d\n0,0\n0.01,50\n")
    (tmp_path / "back.csv").write_text("t,d\n0,0\n0.01,1\n0.005,1\n")
    _refused(capsys, [*HALE, "--control", "elevator=table:noheader.csv"], "--control", "line 1", "header")
    _refused(capsys, [*HALE, "--control", "elevator=table:big.csv"], "--control", "big.csv, line 3", "50 deg",
             "+-45 deg")
    _refused(capsys, [*HALE, "--control", "elevator=table:back.csv"], "--control", "back.csv, line 4",
             "must increase")
    _refused(capsys, [*HALE, "--control", "elevator=step:60"], "--control", "elevator=step:60", "+-45 deg", "60")
    _refused(capsys, [*HALE, "--control", "elevator=doublet:3"], "--control", "elevator=doublet:3",
             "AMP_DEG:DURATION_S")
    _refused(capsys, [*HALE, "--control", "elevator=step:1:0.05"], "--control", "elevator=step:1:0.05",
             "0.05 s", "--t-end 0.02 s")


def test_an_unknown_control_is_named_before_its_input_is_read(capsys, no_computation):
    err = _refused(capsys, [*SIMULATE, "--control", "x=table:nonexist.csv"], "--control", "x=table:nonexist.csv",
                   "'x' is not a control of the case", "has no controls")
    assert "nonexist" not in err.split("'x' is not")[1]
    _refused(capsys, [*HALE, "--control", "flap=step:1"], "--control", "flap=step:1",
             "'elevator', 'aileron', 'rudder'")


# ---- 2. --pitch FILE beyond 90 deg --------------------------------------------------------------
def test_a_pitch_table_beyond_90_degrees_is_refused(tmp_path, capsys, no_computation):
    s5 = tmp_path / "s5.csv"
    s5.write_text("t,alpha_deg\n0,0\n0.005,300\n")
    _refused(capsys, [*SIMULATE, "--pitch", str(s5)], "--pitch", "s5.csv", "t = 0.005 s", "300 deg",
             "-90 <= value <= 90 deg")
    s30 = tmp_path / "s30.csv"
    s30.write_text("t,alpha_deg\n0,0\n0.005,30\n")
    _refused(capsys, [*SIMULATE, "--set", "flight.root_aoa_deg=70", "--pitch", str(s30)], "--pitch", "s30.csv",
             "root angle 70 deg", "100 deg")
    _refused(capsys, [*SIMULATE, "--pitch", str(tmp_path / "none.csv")], "--pitch", "none.csv", "harmonic")


# ---- 3. options that do not apply, duplicates, events after the end ----------------------------
@pytest.mark.parametrize("extra, key", [
    (["--pitch-frequency-hz", "2"], "--pitch-frequency-hz"),
    (["--pitch-amplitude-deg", "3"], "--pitch-amplitude-deg"),
    (["--pitch-center", "0.005"], "--pitch-center"),
    (["--pitch-width", "0.005"], "--pitch-width"),
    (["--pitch", "mexican-hat", "--pitch-frequency-hz", "2"], "--pitch-frequency-hz"),
    (["--pitch", "harmonic", "--pitch-width", "0.005"], "--pitch-width"),
    (["--gust-amplitude", "5"], "--gust-amplitude"),
    (["--gust-length", "2"], "--gust-length"),
    (["--gust-start", "0.005"], "--gust-start"),
    (["--gust", "sharp-edged", "--gust-length", "2"], "--gust-length"),
    (["--ramp-start", "0.005"], "--ramp-start"),
    (["--ramp-time", "1"], "--ramp-time"),
    (["--ramp-to", "30"], "--ramp-to"),
])
def test_an_option_of_an_excitation_not_given_is_refused(extra, key, capsys, no_computation):
    value = extra[-1]
    err = _refused(capsys, [*SIMULATE, *extra], key, f"{key}: {value} ")
    assert "ignored" in err or "needs both" in err


def test_an_option_given_with_its_default_value_is_refused_too(capsys, no_computation):
    _refused(capsys, [*SIMULATE, "--gust-amplitude", "1"], "--gust-amplitude", "no --gust is given")


def test_a_pitch_table_takes_no_amplitude(tmp_path, capsys, no_computation):
    s = tmp_path / "s.csv"
    s.write_text("t,alpha_deg\n0,0\n0.005,1\n")
    _refused(capsys, [*SIMULATE, "--pitch", str(s), "--pitch-amplitude-deg", "3"], "--pitch-amplitude-deg", "3",
             "s.csv")


@pytest.mark.parametrize("first, second, name", [
    ("tip-velocity=1", "tip-velocity=2", "tip-velocity"),
    ("mode=2:0.01", "mode=2:0.02", "mode 2"),
])
def test_a_perturbation_given_twice_is_refused(first, second, name, capsys, no_computation):
    _refused(capsys, [*SIMULATE, "--perturb", first, "--perturb", second], "--perturb", name, "twice", first, second)
    _refused(capsys, [*LCO, "--perturb", first, "--perturb", second], "--perturb", name, "twice")


@pytest.mark.parametrize("extra, key", [
    (["--ramp-to", "30", "--ramp-time", "1", "--ramp-start", "5"], "--ramp-start"),
    (["--gust", "one-minus-cosine", "--gust-start", "5"], "--gust-start"),
    (["--gust", "sharp-edged", "--gust-start", "0.01"], "--gust-start"),
])
def test_an_event_after_the_end_of_the_run_is_refused(extra, key, capsys, no_computation):
    _refused(capsys, [*SIMULATE, *extra], key, f"{key}: {extra[-1]} s", "--t-end 0.01 s")


def test_a_gust_needs_a_speed(capsys, no_computation):
    _refused(capsys, [*SIMULATE, "--speed", "0", "--gust", "harmonic"], "--gust", "harmonic", "speed is 0 m/s")


# ---- 4. --resume on a folder that holds something else ------------------------------------------
@pytest.fixture
def static_result(tmp_path, capsys):
    out = tmp_path / "static"
    assert main(["static", "tang_dowell_store", "--set", "wing.elements=4", "--speed", "10", "--out", str(out)]) == 0
    capsys.readouterr()
    return out


def _files(folder):
    return {p.name: p.stat().st_mtime_ns for p in folder.iterdir()}


@pytest.mark.parametrize("argv", [SIMULATE, LCO, ["lco", "tang_dowell_store", "--set", "wing.elements=4",
                                                  "--continuation", "--max-orbits", "1"]],
                         ids=["simulate", "lco", "lco --continuation"])
def test_resume_refuses_a_folder_holding_another_commands_result(argv, static_result, capsys, no_computation):
    before = _files(static_result)
    _refused(capsys, [*argv, "--out", str(static_result), "--resume"], "--resume", str(static_result),
             "holds no interrupted", "static.json")
    assert _files(static_result) == before  # nothing written there


def test_resume_refuses_the_folder_of_the_other_command(tmp_path, capsys):
    sim, lco = tmp_path / "sim", tmp_path / "lco"
    assert main([*SIMULATE, "--out", str(sim)]) == 0
    assert main([*LCO, "--direction", "up", "--out", str(lco)]) == 0
    capsys.readouterr()
    _refused(capsys, [*LCO, "--out", str(sim), "--resume"], "--resume", "no interrupted sweep", "run.json")
    _refused(capsys, [*SIMULATE, "--out", str(lco), "--resume"], "--resume", "no interrupted run",
             "bifurcation.json")
    assert main([*SIMULATE, "--out", str(sim), "--resume"]) == 0  # its own folder: resumed
    assert "holds no interrupted" not in capsys.readouterr().err


@pytest.mark.parametrize("argv, what", [(SIMULATE, "run"), (LCO + ["--direction", "up"], "sweep")],
                         ids=["simulate", "lco"])
def test_resume_on_an_empty_or_missing_folder_starts_anew_and_says_so(argv, what, tmp_path, capsys):
    empty = tmp_path / "empty"
    empty.mkdir()
    for folder in (empty, tmp_path / "missing"):
        assert main([*argv, "--out", str(folder), "--resume", "--json"]) == 0
        out, err = capsys.readouterr()
        assert json.loads(out)
        assert f"holds no interrupted {what}; starting a new {what} there" in err, err


def test_a_pitch_table_is_the_same_run_however_its_path_is_spelled(tmp_path, monkeypatch, capsys):
    """The run's fingerprint (what ``--resume`` compares) reads the table's times and angles, not
    the path it was given by: the same file from another folder is the same run."""
    (tmp_path / "cp").mkdir()
    (tmp_path / "cp" / "pitch.csv").write_text("t,alpha_deg\n0,0\n0.005,0.5\n0.01,0\n")
    monkeypatch.chdir(tmp_path)
    assert main([*SIMULATE, "--pitch", "cp/pitch.csv", "--out", "a"]) == 0
    monkeypatch.chdir(tmp_path / "cp")
    assert main([*SIMULATE, "--pitch", "pitch.csv", "--out", "../b"]) == 0
    assert (tmp_path / "a" / "run.json").read_bytes() == (tmp_path / "b" / "run.json").read_bytes()
    assert main([*SIMULATE, "--pitch", "pitch.csv", "--out", "../a", "--resume"]) == 0
    capsys.readouterr()


def test_resume_completes_a_runs_vtk_series_cut_short(tmp_path, capsys):
    """A sweep interrupted while it wrote a finished run's VTK series: ``--resume`` writes the series
    again (its index, ``history.pvd``, is written last and marks it complete)."""
    from flexwing.io import vtk as vtk_io

    if not vtk_io.available():
        pytest.skip("meshio is not installed")
    argv = [*LCO[:-4], "--t-end", "0.05", "--perturb", "tip-velocity=0.1", "--direction", "up",
            "--out", str(tmp_path / "L")]
    assert main(argv) == 0
    run = next(p for p in (tmp_path / "L").iterdir() if p.is_dir())
    frames = sorted((run / "history_vtu").glob("*.vtu"))
    assert len(frames) > 3
    (run / "history.pvd").unlink()
    for f in frames[2:]:
        f.unlink()
    assert main(argv + ["--resume"]) == 0
    assert (run / "history.pvd").is_file()
    assert len(list((run / "history_vtu").glob("*.vtu"))) == len(frames)
    capsys.readouterr()


def test_resume_refuses_a_limit_cycle_sweep_of_other_inputs(tmp_path, capsys):
    """Its runs are named by speed: without the sweep's digest a resume with other speeds, or
    another case, would take the runs it finds for its own."""
    out = str(tmp_path / "L")
    argv = [*LCO[:-6], "--t-end", "0.05", "--perturb", "tip-velocity=0.1", "--direction", "up", "--out", out]
    assert main([*argv, "--speeds", "20"]) == 0
    capsys.readouterr()
    _refused(capsys, [*argv, "--speeds", "20,22", "--resume"], "--resume", "other inputs")
    _refused(capsys, [*argv, "--speeds", "20", "--set", "flight.root_aoa_deg=2", "--resume"], "--resume",
             "other inputs")
    assert main([*argv, "--speeds", "20", "--resume"]) == 0
