"""What a command says, and keeps, when it is interrupted (Ctrl-C) or fails.

The final line tells where the interrupt came, which files are complete on disk and what was
lost; it is also the last line of the log (``--out DIR``: ``DIR/flexwing.log``).  Result files
are written whole or not at all.  A sweep over speeds either keeps the speeds done, marked
unfinished (a static path: the analysis hands each equilibrium back), or says that it keeps
nothing and how many speeds were done (flutter, modes versus speed).

Every interrupt is a KeyboardInterrupt raised at a known point of the run (after the N-th step
of a stage, or while the N-th result file is being written), through :func:`flexwing.cli.main`
in-process: nothing depends on how fast the machine is.
"""

from __future__ import annotations

import json
import re
import signal
import sys

import numpy as np
import pytest

pytest.importorskip("xarray")

from flexwing.cli import main  # noqa: E402
from flexwing.commands import _progress  # noqa: E402
from flexwing.commands._progress import Progress  # noqa: E402
from flexwing.io.case_file import load_case, set_case_value  # noqa: E402
from flexwing.io.results import load_dataset, read_result  # noqa: E402


@pytest.fixture(scope="module")
def case(tmp_path_factory):
    p = tmp_path_factory.mktemp("case") / "wing.toml"
    p.write_text(set_case_value(load_case("tang_dowell_naca0012"), "wing.elements", 6).source)
    return str(p)


def interrupt_after(monkeypatch, n: int, stage: str | None = None):
    """A KeyboardInterrupt right after the ``n``-th step of the stage ``stage`` (any: None)."""
    advance = _progress.Stage.advance
    count = {"n": 0}

    def advance_then_interrupt(self, *args, **kwargs):
        advance(self, *args, **kwargs)
        if stage is None or self.name == stage:
            count["n"] += 1
            if count["n"] == n:
                raise KeyboardInterrupt

    monkeypatch.setattr(_progress.Stage, "advance", advance_then_interrupt)


def interrupt_writing(monkeypatch, n: int):
    """A KeyboardInterrupt while the ``n``-th result file is written (its temporary file full,
    not yet renamed into place)."""
    import flexwing.io.results as results
    from flexwing.io.atomic import replacing

    atomic, calls = results._atomic, []

    def cut(path, write):
        calls.append(path)
        if len(calls) == n:
            with replacing(path) as tmp:
                write(str(tmp))
                raise KeyboardInterrupt
        return atomic(path, write)

    monkeypatch.setattr(results, "_atomic", cut)
    return calls


def last_line(text: str) -> str:
    return text.strip().splitlines()[-1]


def files(folder) -> list[str]:
    """Every file of ``folder``, hidden ones (temporary files) included, but the log."""
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file() and p.name != "flexwing.log")


FLUTTER = ["flutter", "{case}", "--approach", "linear", "--speeds", "20:35:6", "--modes", "4"]
MODES = ["modes", "{case}", "--n", "3", "--speeds", "10:30:6"]


@pytest.mark.parametrize("argv, stage, what", [(FLUTTER, "flutter (linear)", "a flutter sweep"),
                                               (MODES, "modes versus speed", "a sweep of the modes")])
def test_a_sweep_interrupted_says_it_kept_nothing_and_how_many_speeds_were_done(argv, stage, what, case, tmp_path,
                                                                               capsys, monkeypatch):
    out = tmp_path / "out"
    interrupt_after(monkeypatch, 3, stage)
    assert main([a.replace("{case}", case) for a in argv] + ["--out", str(out)]) == 130
    err = capsys.readouterr().err
    line = last_line(err)
    assert line.startswith(f"flexwing {argv[0]}: interrupted during {stage} at 3/6 speeds; nothing was kept; ")
    assert f"{what} keeps no partial result: the 3 of 6 speeds computed are lost" in line
    assert "finished results were kept" not in err
    assert files(out) == []  # nothing but the log
    log = (out / "flexwing.log").read_text().splitlines()
    assert log[-2] == f"flexwing {argv[0]}: {stage}: interrupted, 3/6 speeds after " + log[-2].split(" after ")[-1]
    assert log[-1] == line + " (exit code 130)"  # the final status is the log's last line


def test_an_interrupt_while_writing_keeps_whole_files_only_and_says_which(case, tmp_path, capsys, monkeypatch):
    out = tmp_path / "out"
    argv = [a.replace("{case}", case) for a in FLUTTER] + ["--out", str(out)]
    calls = interrupt_writing(monkeypatch, 2)  # flutter.nc written, then the signal during flutter.csv
    assert main(argv) == 130
    assert [p.name for p in calls] == ["flutter.nc", "flutter.csv"]
    line = last_line(capsys.readouterr().err)
    assert line.startswith("flexwing flutter: interrupted while writing the results (after flutter (linear): "
                           f"6/6 speeds); kept (complete): flutter.nc in {out}/; not written: flutter.csv, "
                           "flutter.json, flutter.case.toml")
    assert files(out) == ["flutter.nc"]  # no half-written file, no temporary file left
    assert len(read_result(out / "flutter.nc").speeds) == 6  # the file kept is complete
    assert (out / "flexwing.log").read_text().splitlines()[-1] == line + " (exit code 130)"

    # files of an earlier run under the names not written are said to be from that run
    monkeypatch.undo()
    assert main(argv) == 0
    interrupt_writing(monkeypatch, 3)  # the signal during flutter.json
    assert main(argv) == 130
    line = last_line(capsys.readouterr().err)
    assert "kept (complete): flutter.csv and flutter.nc in" in line
    assert re.search(r"not written: flutter\.json, flutter\.case\.toml(?: and the VTK files)? \(flutter\.json "
                     r"and flutter\.case\.toml in .+ are from an earlier run\)", line), line


def test_the_write_phase_is_a_stage_of_the_progress_and_success_ends_the_log(case, tmp_path, capsys):
    out = tmp_path / "out"
    assert main([a.replace("{case}", case) for a in FLUTTER] + ["--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert "flexwing flutter: writing results: started\n" in err
    assert re.search(r"flexwing flutter: writing results: done, [45] files in [\d.]+ s", err), err
    log = (out / "flexwing.log").read_text().splitlines()
    assert "flexwing flutter: writing results: started" in log
    assert log[-1] == "flexwing flutter: finished (exit code 0)"


def test_a_static_path_interrupted_keeps_the_speeds_done_marked_unfinished(case, tmp_path, capsys, monkeypatch):
    speeds = ["static", case, "--speeds", "0:20:5"]
    ref = tmp_path / "ref"
    assert main([*speeds, "--out", str(ref)]) == 0
    out = tmp_path / "out"
    interrupt_after(monkeypatch, 2, "equilibrium path")
    assert main([*speeds, "--out", str(out)]) == 130
    line = last_line(capsys.readouterr().err)
    assert line.startswith("flexwing static: interrupted during equilibrium path at 2/5 speeds; kept (complete): "
                           "static_path.case.toml, static_path.csv, static_path.json, static_path.nc")
    assert "the result is unfinished: the 2 of 5 speeds done (marked so in static_path.json and static_path.nc); " \
           "the other 3 were not computed" in line
    part, full = read_result(out / "static_path.nc"), read_result(ref / "static_path.nc")
    assert [r.speed for r in part] == [r.speed for r in full[:2]]
    for a, b in zip(part, full):  # the same equilibria as the uninterrupted path
        assert np.array_equal(a.positions, b.positions)
    assert load_dataset(out / "static_path.nc").attrs["unfinished"].startswith("interrupted after 2 of 5 speeds")
    assert "unfinished" not in load_dataset(ref / "static_path.nc").attrs
    doc = json.loads((out / "static_path.json").read_text())
    assert doc["unfinished"]["done"] == 2 and doc["unfinished"]["requested"] == 5 and len(doc["path"]) == 2
    assert (out / "flexwing.log").read_text().splitlines()[-1] == line + " (exit code 130)"


def test_a_store_sweep_interrupted_keeps_the_positions_done(case, tmp_path, capsys, monkeypatch):
    out = tmp_path / "out"
    interrupt_after(monkeypatch, 1, "modes versus store position")
    assert main(["modes", case, "--n", "3", "--store-eta", "0.5:1:3", "--out", str(out)]) == 130
    line = last_line(capsys.readouterr().err)
    assert "kept (complete): modes_store.case.toml, modes_store.csv, modes_store.json and modes_store.nc" in line
    doc = json.loads((out / "modes_store.json").read_text())
    assert len(doc["store_sweep"]) == 1 and doc["unfinished"]["requested"] == 3


def test_a_parameter_sweep_interrupted_says_what_its_folder_keeps(case, tmp_path, capsys, monkeypatch):
    out = tmp_path / "out"
    interrupt_after(monkeypatch, 1, "modes sweep")
    argv = ["sweep", case, "--vary", "store.0.eta=0.5:1:3", "--analysis", "modes", "--n", "3", "--workers", "1",
            "--out", str(out)]
    assert main(argv) == 130
    line = last_line(capsys.readouterr().err)
    assert line.startswith("flexwing sweep: interrupted during modes sweep at 1/3 points; kept (complete): ")
    assert "points/ (1 file)" in line and line.endswith("; continue with --resume")
    monkeypatch.undo()
    assert main([*argv, "--resume"]) == 0


def test_an_error_is_the_last_line_of_the_log(case, tmp_path, capsys, monkeypatch):
    import flexwing.analysis.static as static
    from flexwing.errors import ConvergenceError

    def path_then_fail(case, speeds, *, progress=None, **kwargs):
        res = static.solve_static(case, speed=float(speeds[0]))
        progress(res)
        raise ConvergenceError("the equilibrium was lost")

    monkeypatch.setattr(static, "static_path", path_then_fail)
    out = tmp_path / "out"
    assert main(["static", case, "--speeds", "0:20:5", "--out", str(out)]) == 3
    err = capsys.readouterr().err
    assert last_line(err) == "flexwing static: error: the equilibrium was lost"
    log = (out / "flexwing.log").read_text().splitlines()
    assert log[-1] == "flexwing static: error: the equilibrium was lost (exit code 3)"
    assert log[-2].startswith("flexwing static: equilibrium path: stopped, 1/5 speeds after ")


def test_an_interrupt_without_out_says_nothing_was_kept(case, capsys, monkeypatch):
    interrupt_after(monkeypatch, 2, "flutter (linear)")
    assert main([a.replace("{case}", case) for a in FLUTTER]) == 130
    line = last_line(capsys.readouterr().err)
    assert line.startswith("flexwing flutter: interrupted during flutter (linear) at 2/6 speeds; nothing was kept "
                           "(no --out); a flutter sweep keeps no partial result")


def test_an_interrupt_after_the_run_had_finished_is_ignored(case, tmp_path, capsys, monkeypatch):
    """The program itself (``main()`` with no arguments): once the command has returned, its files
    complete and its final line said, a Ctrl-C has nothing to cut short and the exit code stays
    the command's (it used to end the interpreter's exit with 130 and no word)."""
    out = tmp_path / "out"
    monkeypatch.setattr(sys, "argv", ["flexwing", "static", case, "--speeds", "0:20:3", "--out", str(out)])
    handler = signal.getsignal(signal.SIGINT)
    try:
        assert main() == 0
        assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
        signal.raise_signal(signal.SIGINT)  # ignored: no KeyboardInterrupt here
    finally:
        signal.signal(signal.SIGINT, handler)
    capsys.readouterr()
    log = (out / "flexwing.log").read_text().splitlines()
    assert log[-1] == "flexwing static: finished (exit code 0)"


def test_a_resumed_stage_says_what_the_earlier_run_did():
    import io

    clock = lambda: 0.0  # noqa: E731
    stream = io.StringIO()
    p = Progress("simulate", stream=stream, clock=clock, terminal=False)
    with p.stage("time marching", 5000, "steps") as s:
        s.skip(5000)
    with p.stage("time marching", 10, "steps") as s:
        s.skip(4)
        for _ in range(6):
            s.advance()
    lines = stream.getvalue().splitlines()
    assert lines[1] == "flexwing simulate: time marching: already complete, 5000/5000 steps, nothing left to do"
    assert lines[3] == "flexwing simulate: time marching: done, 10/10 steps in 0.0 s (4 of them by the earlier run)"
