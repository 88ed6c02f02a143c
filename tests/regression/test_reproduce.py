"""Regression: ``flexwing reproduce --quick`` makes every promised file, and its tables hold the
numbers of the analyses they name (recomputed here independently through the public API).

These are regression pins of the shipped reproduction, not validation: the comparison with the
paper itself is what the run reports (docs/validation.md).
"""

from __future__ import annotations

import html
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from flexwing.studies.reproduce import paper
from flexwing.studies.reproduce.settings import QUICK
from flexwing.studies.reproduce.tables import fmt, read_csv

FIGURES = ("fig03_static_polar", "fig04_pitch_loops", "fig05_mexican_hat", "fig06_paths_naca0012",
           "fig07ab_paths_naca6315", "fig07c_frequencies_vs_speed", "fig07d_frequencies_vs_store", "fig08_wing3d",
           "flutter_vg", "fig09ab_root_loci", "fig09c_growth_vs_speed", "fig09d_flutter_vs_u0", "fig10_flutter_mode",
           "lco_branch", "pazy_comparison")
TABLES = ("table1_frequencies", "fig03_polar_quantities", "fig04_loops", "fig05_mexican_hat", "fig06_paths_naca0012",
          "fig07ab_paths_naca6315", "fig07ab_hardening", "fig07c_frequencies_vs_speed", "fig07c_in_vacuo",
          "fig07d_frequencies_vs_store", "fig08_tip_positions", "flutter_speeds", "flutter_ratios",
          "fig09abc_eigenvalues", "fig09d_flutter_vs_u0", "fig10_flutter_mode", "paper_vs_flexwing",
          "pazy_frequencies", "pazy_static_5deg", "pazy_flutter", "lco_branch", "lco_branch_points",
          "lco_branch_vs_marching")
DOC = Path(__file__).resolve().parents[2] / "docs" / "validation.md"


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    from flexwing.cli import main

    out = tmp_path_factory.mktemp("reproduce")
    code = main(["reproduce", "--quick", "--out", str(out), "--quiet"])
    return out, code


def _table(out, stem):
    return read_csv(out / "tables" / f"{stem}.csv")[1]


def _report(out) -> str:
    return (out / "report.html").read_text(encoding="utf-8")


def test_exit_code_and_every_promised_file(run):
    out, code = run
    assert code == 0
    man = json.loads((out / "manifest.json").read_text())
    assert all(r["status"] == "done" for r in man["pieces"].values())
    for stem in FIGURES:
        for ext in ("png", "svg"):
            p = out / "figures" / f"{stem}.{ext}"
            assert p.is_file() and p.stat().st_size > 1000, p
    for stem in TABLES:
        p = out / "tables" / f"{stem}.csv"
        assert p.is_file() and p.stat().st_size > 0 and len(read_csv(p)[1]) >= 1, p
    for name in ("report.html", "validation.md"):
        assert (out / name).stat().st_size > 0
    assert sorted(p.stem for p in (out / "cases").glob("*.toml")) == [
        "tang_dowell", "tang_dowell_naca0012", "tang_dowell_naca0012_root2p2deg", "tang_dowell_store"]
    assert not (out / ".cache").exists()  # a finished run leaves nothing to resume


def test_report_is_self_contained(run):
    out, _ = run
    text = _report(out)
    made = [s for s in FIGURES if (out / "figures" / f"{s}.png").is_file()]
    assert text.count("src='data:image/png;base64,") == len(made)
    from flexwing import __version__

    assert f"<td>{__version__}</td>" in text and "run time of this invocation" in text
    assert "[[store]]" in text and "tang_dowell_store.toml" in text  # the case files, as text
    if not (out / "figures" / "lco_branch.png").is_file():  # an absent piece is said so
        assert "Not in this report" in text and "Post-flutter limit cycles" in text


def test_table1_is_solve_modes(run):
    """Table 1's flexwing column is solve_modes about the gravity equilibrium of the case files written."""
    from flexwing.analysis.modal import solve_modes
    from flexwing.io.case_file import load_case

    out, _ = run
    rows = _table(out, "table1_frequencies")
    report = html.unescape(_report(out))
    for name, label in (("tang_dowell", "without store"), ("tang_dowell_store", "with store at the tip")):
        case = load_case(out / "cases" / f"{name}.toml")
        assert case.wing.elements == QUICK.elements
        modes = solve_modes(case, n=QUICK.n_modes)
        for r in (r for r in rows if r["configuration"] == label):
            f = modes.first(r["kind"], int(r["order"])).frequency_hz
            assert r["flexwing_hz"] == pytest.approx(f, rel=1e-9)
            assert f"<td>{fmt(f, 'f3')}</td>" in report
            pm = paper.TABLE1[(label != "without store", "model")][(r["kind"], int(r["order"]))]
            assert r["paper_model_hz"] == pm
            assert r["diff_model_pct"] == pytest.approx(100 * (f - pm) / pm, rel=1e-9)


def test_self_weight_flutter_speed_is_flutter_sweep(run):
    from flexwing.analysis.flutter import flutter_sweep
    from flexwing.io.case_file import load_case

    out, _ = run
    case = load_case(out / "cases" / "tang_dowell_store.toml")
    res = flutter_sweep(case, np.array(QUICK.flutter_speeds), approach="self-weight", tolerance=QUICK.flutter_tolerance)
    row = next(r for r in _table(out, "flutter_speeds") if r["approach"] == "self-weight")
    assert res.flutter_speed is not None
    assert row["flexwing_flutter_m_s"] == pytest.approx(res.flutter_speed, rel=1e-9)
    assert row["paper_flutter_m_s"] == paper.FLUTTER_SPEED["self-weight"].value
    assert row["flexwing_frequency_hz"] == pytest.approx(res.flutter_frequency_hz, rel=1e-9)
    summary = next(r for r in _table(out, "paper_vs_flexwing") if r["quantity"] == "flutter speed, self-weight approach")
    assert summary["flexwing"] == row["flexwing_flutter_m_s"] and summary["paper"] == 33.8
    assert f"<td>{fmt(res.flutter_speed, 'g4')}</td>" in _report(out)


def test_paths_are_static_path(run):
    """Fig. 6 at root 2.2 deg: the tip flap displacement at 20 m/s is that of solve_static."""
    from flexwing.analysis.static import solve_static
    from flexwing.io.case_file import load_case

    out, _ = run
    case = load_case(out / "cases" / "tang_dowell_naca0012_root2p2deg.toml")
    assert case.flight.root_aoa_deg == 2.2
    row = next(r for r in _table(out, "fig06_paths_naca0012") if r["speed_m_s"] == 20.0)
    eq = solve_static(case, speed=20.0)
    assert row["tip_uz_root2p2deg_m"] == pytest.approx(eq.tip_displacement[2], rel=1e-6, abs=1e-9)


def test_csv_tables_hold_no_run_metadata(run):
    out, _ = run
    for p in (out / "tables").glob("*.csv"):
        text = p.read_text()
        assert not re.search(r"\d{4}-\d{2}-\d{2}|\d{2}:\d{2}:\d{2}", text), p  # no dates or clock times
        cols, _ = read_csv(p)
        assert not {"date", "time", "elapsed_s", "run_time_s"} & set(cols), p


def test_resume_skips_finished_pieces(run):
    from flexwing.studies.reproduce import reproduce

    out, _ = run
    before = {p: p.stat().st_mtime_ns for p in (out / "figures").glob("*.png")}
    events = []
    rep = reproduce(out, quick=True, resume=True, progress=events.append)
    done = {e.name: e.status for e in events if e.status not in ("start", "update")}
    assert rep.ok
    assert {n for n, s in done.items() if s != "skipped"} == {"summary"}
    assert {p: p.stat().st_mtime_ns for p in (out / "figures").glob("*.png")} == before


def test_interrupt_keeps_finished_pieces_and_resume_finishes(tmp_path):
    from flexwing.studies.reproduce import reproduce

    only = ["table1", "fig03", "fig04"]

    def stop_after_table1(ev):
        if ev.name == "table1" and ev.status == "done":
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        reproduce(tmp_path, quick=True, only=only, progress=stop_after_table1)
    assert (tmp_path / "tables" / "table1_frequencies.csv").stat().st_size > 0
    assert not (tmp_path / "figures" / "fig03_static_polar.png").exists()
    assert "INTERRUPTED" in _report(tmp_path)
    first = (tmp_path / "tables" / "table1_frequencies.csv").read_bytes()
    events = []
    reproduce(tmp_path, quick=True, resume=True, only=only, progress=events.append)
    status = {e.name: e.status for e in events if e.status not in ("start", "update")}
    assert status == {"table1": "skipped", "fig03": "done", "fig04": "done"}
    assert (tmp_path / "figures" / "fig03_static_polar.svg").stat().st_size > 0
    # determinism: the same piece made again writes the same bytes
    reproduce(tmp_path / "again", quick=True, only=["table1"])
    assert (tmp_path / "again" / "tables" / "table1_frequencies.csv").read_bytes() == first


def test_resume_refuses_other_settings(tmp_path):
    from flexwing.errors import InputError
    from flexwing.studies.reproduce import reproduce

    reproduce(tmp_path, quick=True, only=["fig03"])
    with pytest.raises(InputError, match="other settings"):
        reproduce(tmp_path, quick=False, resume=True, only=["fig03"])


def test_generated_validation_doc(run):
    """The run's validation.md and the committed docs/validation.md are generator output: parsing
    the CSV data they carry and rendering it again gives them back byte for byte; the committed
    one has the same sections as the quick run's, and its paper columns are the paper's."""
    from flexwing.studies.reproduce.validation_doc import check, parse

    out, _ = run
    quick_doc = (out / "validation.md").read_text(encoding="utf-8")
    assert check(quick_doc)
    tables, _, quick, _ = parse(quick_doc)
    assert quick and tables["table1_frequencies"] == (out / "tables" / "table1_frequencies.csv").read_text()
    committed = DOC.read_text(encoding="utf-8")
    assert check(committed), "docs/validation.md was edited by hand: regenerate it"
    ctables, _, cquick, _ = parse(committed)
    assert not cquick, "docs/validation.md should come from a full run"
    heads = lambda t: [ln for ln in t.splitlines() if ln.startswith("## ")]
    assert heads(committed) == heads(quick_doc)
    import csv
    import io

    rows = list(csv.DictReader(io.StringIO(ctables["table1_frequencies"])))
    for r in rows:
        store = r["configuration"] != "without store"
        assert float(r["paper_model_hz"]) == paper.TABLE1[(store, "model")][(r["kind"], int(float(r["order"])))]
    fl = {r["approach"]: r for r in csv.DictReader(io.StringIO(ctables["flutter_speeds"]))}
    for ap, pub in paper.FLUTTER_SPEED.items():
        assert float(fl[ap]["paper_flutter_m_s"]) == pub.value
        ours = fl[ap]["flexwing_flutter_m_s"]
        if ours:
            assert math.isclose(float(fl[ap]["diff_pct"]), 100 * (float(ours) - pub.value) / pub.value, rel_tol=1e-12)


def test_every_link_of_the_report_has_its_target(run):
    out, _ = run
    text = _report(out)
    targets = set(re.findall(r"href='#([^']+)'", text))
    ids = set(re.findall(r"id='([^']+)'", text))
    assert "piece-summary" in targets and targets <= ids, sorted(targets - ids)


def test_the_main_results_are_result_files_that_plot(run, capsys):
    """The README's `flexwing plot flexwing-output/static.nc` works right after the main job."""
    from flexwing.cli import main
    from flexwing.io.results import read_result

    out, _ = run
    for name in ("static", "static_path", "modes", "flutter", "lco_branch"):
        assert (out / f"{name}.nc").is_file() and (out / f"{name}.csv").is_file(), name
    assert read_result(out / "flutter.nc").approach == "linear"
    assert main(["plot", str(out / "static.nc")]) == 0
    assert capsys.readouterr().out.strip() == str(out / "static_deformed.png")
    assert (out / "static.vtu").is_file() and (out / "static_path.pvd").is_file()
    assert "flexwing plot static.nc" in _report(out)


def test_pazy_tables_are_the_analyses(run):
    """The Pazy piece: the frequencies are solve_modes of the case without weight, the lifting
    line's static displacement at 40 m/s is solve_static's, the onset at 5 deg is flutter_sweep's
    first crossing."""
    from flexwing.analysis.static import solve_static
    from flexwing.studies.reproduce import pazy as P

    out, _ = run
    f = _table(out, "pazy_frequencies")[0]
    assert f["flexwing_no_weight_hz"] == pytest.approx(P.frequencies(False)[("flap", 1)], rel=1e-9)
    row = next(r for r in _table(out, "pazy_static_5deg") if r["speed_m_s"] == 40.0)
    eq = solve_static(P.case_for("lifting-line"), speed=40.0)
    assert row["lifting_line_pct"] == pytest.approx(P.tip_uz_percent(eq), rel=1e-6)
    assert row["test_pct"] == P.STATIC_5DEG[40.0][0]
    onset = next(r for r in _table(out, "pazy_flutter") if r["quantity"] == "flutter onset")
    assert onset["root_angle_deg"] == 5.0 and onset["test"] == 43.0
    assert 40.0 < onset["lifting_line"] < 46.0



def test_post_flutter_piece_is_the_branch_checked_by_time_marching(run):
    """The post-flutter piece: its checks are measured against orbits of the branch it tabulates
    (the unstable one nearest the settings' threshold speed; the stable one at the check speeds lies
    on the stable part of the branch), and each check's outcome follows from its numbers."""
    from flexwing.studies.reproduce.tables import pct

    out, _ = run
    branch = _table(out, "lco_branch")
    checks = {r["check"]: r for r in _table(out, "lco_branch_vs_marching")}
    assert set(checks) == {"on the stable cycle", "from the equilibrium", "inside the unstable cycle",
                           "outside the unstable cycle"}
    is_stable = lambda r: str(r["stable"]).lower() == "true"
    stable = sorted((r for r in branch if is_stable(r)), key=lambda r: r["speed_m_s"])
    unstable = [r for r in branch if not is_stable(r)]
    assert stable and unstable
    on = checks["on the stable cycle"]
    assert on["speed_m_s"] == QUICK.lco_speeds[0] and on["t_end_s"] == QUICK.lco_t_end
    a = np.interp(on["speed_m_s"], [r["speed_m_s"] for r in stable], [r["amplitude_twist_deg"] for r in stable])
    assert on["cycle_amplitude_twist_deg"] == pytest.approx(a, rel=0.02)  # on the branch, between its orbits
    # started on the cycle, the run stays on it: the tolerances (1 %, 0.5 %)
    assert abs(on["diff_amplitude_pct"]) < 1.0 and abs(on["diff_frequency_pct"]) < 0.5
    assert on["diff_amplitude_pct"] == pytest.approx(pct(on["marching_amplitude_twist_deg"],
                                                         on["cycle_amplitude_twist_deg"]), rel=1e-9)
    assert on["outcome"] == "stays on the cycle"
    near = min(unstable, key=lambda r: abs(r["speed_m_s"] - QUICK.lco_threshold_speed))
    for where in ("inside", "outside"):
        c = checks[f"{where} the unstable cycle"]
        assert c["speed_m_s"] == near["speed_m_s"]
        assert c["cycle_amplitude_twist_deg"] == near["amplitude_twist_deg"]
        assert c["floquet_max"] == near["floquet_max"] and c["floquet_max"] > 1.0
    inside, outside = checks["inside the unstable cycle"], checks["outside the unstable cycle"]
    assert inside["end_amplitude_twist_deg"] < inside["start_amplitude_twist_deg"] < near["amplitude_twist_deg"]
    assert inside["outcome"] == "moves away inwards"
    assert outside["outcome"] in ("moves away outwards", "runs away")
    # the deviation from the unstable cycle grows as its Floquet multiplier says (linear: within 20 %)
    for c in (inside, outside):
        assert c["deviation_growth"] > 1.0
        assert c["deviation_growth"] == pytest.approx(c["floquet_growth"], rel=0.2)
