"""Everyday use of the command line: warnings in the command's own format, progress that reads
well in a log, headings that show what was run, and the small messages (TOML syntax, polar
columns, plot kinds, the README's examples)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from flexwing.cli import main
from flexwing.commands._progress import Progress

ROOT = Path(__file__).resolve().parents[2]


def run(capsys, *args):
    code = main(list(args))
    out = capsys.readouterr()
    return code, out.out, out.err


# ---- warnings ------------------------------------------------------------------------------------


def test_a_case_warning_outside_check_is_printed_in_the_commands_format(capsys):
    code, out, err = run(capsys, "modes", "tang_dowell_store", "--set", "store.0.eta=0", "--n", "2")
    assert code == 0
    assert "flexwing modes: warning: override store.0.eta = 0: store[0].eta: the store is at the clamped root" in err
    assert "Warning:" not in err and ".py:" not in err  # not Python's raw "file.py:12: CaseWarning: ..."


def test_numerical_warnings_are_named_and_printed_once():
    import io
    import warnings

    from flexwing.cli import command_warnings

    stream = io.StringIO()
    with command_warnings("simulate", stream=stream):
        for _ in range(3):
            warnings.warn_explicit("overflow encountered in multiply", RuntimeWarning, "numpy/core.py", 1)
    assert stream.getvalue() == "flexwing simulate: warning: numerical: overflow encountered in multiply\n"


# ---- progress -----------------------------------------------------------------------------------------


class Clock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


def test_progress_in_a_log_is_a_line_per_stage_and_one_every_ten_seconds(tmp_path):
    import io

    clock, stream = Clock(), io.StringIO()
    p = Progress("flutter", stream=stream, clock=clock, terminal=False, log=tmp_path / "flexwing.log")
    with p.stage("flutter (linear)", 100, "speeds") as s:
        for k in range(100):
            clock.t += 1.0  # one speed a second: 100 s in all
            s.advance(note=f"{k} m/s")
    lines = stream.getvalue().splitlines()
    assert lines[0] == "flexwing flutter: flutter (linear): started, 100 speeds"
    assert lines[-1] == "flexwing flutter: flutter (linear): done, 100/100 speeds in 1 min 40 s"
    between = lines[1:-1]
    assert len(between) == 9  # at 10, 20, ... 90 s: never thousands of lines
    assert between[0] == "flexwing flutter: flutter (linear): 10/100 speeds, 10 s, about 1 min 30 s left (9 m/s)"
    assert (tmp_path / "flexwing.log").read_text().splitlines() == lines


def test_progress_is_off_with_json_but_still_logged(tmp_path, capsys):
    out = tmp_path / "o"
    code, _, err = run(capsys, "static", "tang_dowell_store", "--speeds", "0:10:2", "--json", "--out", str(out))
    assert code == 0 and "equilibrium path" not in err
    log = (out / "flexwing.log").read_text()
    assert "flexwing static: equilibrium path: started, 2 speeds" in log and "done, 2/2 speeds" in log


def test_a_long_command_reports_its_stages_on_stderr(capsys):
    code, _, err = run(capsys, "flutter", "tang_dowell_store", "--approach", "linear", "--speeds", "20:30:3",
                       "--modes", "4")
    assert code == 0
    assert re.search(r"flexwing flutter: flutter \(linear\): started, 3 speeds\n"
                     r"flexwing flutter: flutter \(linear\): done, 3/3 speeds in [\d.]+ s", err), err


def test_reproduce_progress_gives_elapsed_time_and_an_estimate():
    import io

    from flexwing.commands.reproduce import Display
    from flexwing.studies.reproduce import PIECE_NAMES, ProgressEvent

    clock, stream = Clock(), io.StringIO()
    p = Progress("reproduce", stream=stream, clock=clock, terminal=False)
    n = len(PIECE_NAMES)
    with Display(p, quick=False, clock=clock) as show:
        show(ProgressEvent(1, n, "table1", "Table 1", "start"))
        clock.t += 0.2
        show(ProgressEvent(1, n, "table1", "Table 1", "done", 0.2))
        show(ProgressEvent(14, n, "lco_branch", "Post-flutter limit cycles", "start"))
        for k in range(1, 4):
            clock.t += 20.0
            show(ProgressEvent(14, n, "lco_branch", "Post-flutter limit cycles", "update", 20.0 * k, f"orbit {k}"))
    lines = stream.getvalue().splitlines()
    assert lines[0] == f"flexwing reproduce: [1/{n}] Table 1: started"
    assert lines[1].startswith(f"flexwing reproduce: [1/{n}] Table 1: done (0.2 s); 0.2 s in all, about ")
    assert lines[2] == f"flexwing reproduce: [14/{n}] Post-flutter limit cycles: started (typically 1 min 03 s)"
    # Table 1 took 0.2 s against its typical 1.6 s: the pace (0.2 + 20)/(1.6 + 20) scales the limit
    # cycles' typical 63 s to 58.9 s, 38.9 s of them left after the first 20 s
    assert lines[3] == (f"flexwing reproduce: [14/{n}] Post-flutter limit cycles: orbit 1, 20 s so far, "
                        "about 39 s left in it")
    assert len(lines) == 6


def test_the_readme_says_how_long_the_main_job_takes():
    quick = ROOT.joinpath("README.md").read_text().split("## Quick start")[1].split("\n## ")[0]
    assert re.search(r"takes about \w+ minutes", quick), "say how long the main job takes"


# ---- what was run is what is shown -------------------------------------------------------------------


def test_the_heading_shows_the_case_changes(capsys):
    code, out, _ = run(capsys, "static", "tang_dowell_naca0012", "--speeds", "0:10:2", "--set",
                       "flight.root_aoa_deg=2.2")
    assert code == 0
    heading = out.splitlines()[0]
    assert "[with flight.root_aoa_deg = 2.2]" in heading and "0-10 m/s" in heading


def test_flutter_without_speeds_says_the_range_it_searched(capsys):
    code, out, _ = run(capsys, "flutter", "goland", "--approach", "linear", "--speeds", "20:40:3", "--modes", "4")
    assert code == 0
    assert "flutter speed      none in 20-40 m/s" in out and "speeds             20-40 m/s (3 speeds)" in out


# ---- small things ---------------------------------------------------------------------------------------


def test_a_toml_syntax_error_names_the_line_once(capsys, tmp_path):
    case = tmp_path / "broken.toml"
    case.write_text('title = "x"\n[wing\nspan = 1\n')
    code, _, err = run(capsys, "check", str(case))
    assert code == 2 and "line 2: wing: invalid TOML" in err and err.count("line 2") == 1


def test_a_polar_error_names_the_column_as_written(capsys, tmp_path):
    polar = tmp_path / "p.csv"
    polar.write_text("alpha_deg,cl,cd,cm\n0,0,0.01,0\n2,0.2,0.01,0\n4,0.4,0.01\n6,0.6,0.01,0\n")
    code, _, err = run(capsys, "polar", str(polar))
    assert code == 2 and "columns alpha_deg, cl, cd, cm" in err and "alphadeg" not in err


def test_the_plot_command_lists_every_kind_of_result(capsys, tmp_path):
    code, _, err = run(capsys, "plot", str(tmp_path / "nothing.nc"))
    assert code == 2
    for kind in ("static", "path", "modes", "flutter", "time history", "gust", "sweep"):
        assert kind in err, err


def test_every_readme_example_that_exits_3_says_so():
    block = ROOT.joinpath("README.md").read_text().split("## Using it")[1].split("```bash")[1].split("```")[0]
    lco = next(ln for ln in block.splitlines() if "lco tang_dowell_naca0012 --speeds 26:34:5" in ln)
    assert "exit code 3" in lco


@pytest.mark.parametrize("argv", [["--version"], ["static", "--help"]])
def test_help_and_version_return_0(argv, capsys):
    assert main(argv) == 0
    assert capsys.readouterr().out
