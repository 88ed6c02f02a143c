"""Parameter sweeps in one process: the grid, the labelled result, failed points, the result
folder (atomic points, resume) and the ``flexwing sweep`` command."""

from __future__ import annotations

import json
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import flexwing
from flexwing.analysis.modal import solve_modes
from flexwing.analysis.static import solve_static
from flexwing.studies.sweep import Grid, Modes, Static, SweepResult, analysis_named, available, sweep, sweep_csv
from flexwing.cli import main
from flexwing.commands.sweep import parse_vary
from flexwing.errors import InputError
from flexwing.io.case_file import load_case, set_case_value


@pytest.fixture(scope="module")
def coarse():
    """The Tang & Dowell wing with its tip store on 6 elements (fast, and bit-reproducible)."""
    return set_case_value(load_case("tang_dowell_store"), "wing.elements", 6)


def serial_modes(case, vary: dict, n: int) -> np.ndarray:
    """The plain loop over the grid that a sweep must reproduce."""
    keys = list(vary)
    shape = tuple(len(v) for v in vary.values())
    f = np.empty(shape + (n,))
    for idx in np.ndindex(shape):
        c = case
        for k, i in zip(keys, idx):
            c = set_case_value(c, k, vary[k][i])
        f[idx] = [m.frequency_hz for m in solve_modes(c, n=n).modes]
    return f


# ---- the grid ---------------------------------------------------------------------------------


def test_grid_is_the_full_product_first_key_slowest():
    g = Grid.of({"a": [1, 2], "b": [10, 20, 30]})
    assert g.shape == (2, 3) and g.dims == ("a", "b") and g.size == 6
    assert g.points() == [(1, 10), (1, 20), (1, 30), (2, 10), (2, 20), (2, 30)]


def test_zip_pairs_the_values_along_one_dimension():
    g = Grid.of({"a": [1, 2, 3], "b": [10, 20, 30]}, zip=True)
    assert g.shape == (3,) and g.dims == ("point",)
    assert g.points() == [(1, 10), (2, 20), (3, 30)]
    with pytest.raises(InputError, match="same number of values"):
        Grid.of({"a": [1, 2], "b": [1, 2, 3]}, zip=True)


def test_nothing_to_vary_is_an_input_error():
    with pytest.raises(InputError, match="nothing to vary"):
        Grid.of({})


def test_vary_specs_from_the_command_line():
    vary = parse_vary(["store.0.eta=0.5:1:3", "wing.elements=6,8", "aero.model=steady,riso", "section.GJ=0.9,1.0"])
    assert vary["store.0.eta"] == [0.5, 0.75, 1.0]
    assert vary["wing.elements"] == [6, 8] and all(type(v) is int for v in vary["wing.elements"])
    assert vary["aero.model"] == ["steady", "riso"]
    assert vary["section.GJ"] == [0.9, 1.0]
    assert parse_vary(["aero.apparent_mass=false,true"])["aero.apparent_mass"] == [False, True]
    for bad in ("store.0.eta", "=1,2", "store.0.eta=0:1"):
        with pytest.raises(InputError):
            parse_vary([bad])
    with pytest.raises(InputError, match="twice"):
        parse_vary(["section.GJ=1", "section.GJ=2"])


def test_every_point_is_validated_before_any_runs(coarse):
    calls = []
    with pytest.raises(InputError, match="store"):
        sweep(coarse, {"store.0.mass": [0.04, -1.0]}, "modes", workers=1, progress=calls.append)
    assert calls == []  # nothing started
    with pytest.raises(InputError, match="unknown analysis"):
        analysis_named("bogus")
    with pytest.raises(InputError, match="needs --speeds"):
        analysis_named("flutter")


# ---- results ---------------------------------------------------------------------------------------


def test_modes_sweep_equals_the_serial_loop_and_the_store_lowers_the_frequencies(coarse):
    vary = {"store.0.eta": [0.25, 0.5, 0.75, 1.0], "store.0.mass": [0.02, 0.0417]}
    res = sweep(coarse, vary, Modes(n=4), workers=1)
    assert isinstance(res, SweepResult) and res.shape == (4, 2) and res.dims == ("store.0.eta", "store.0.mass")
    np.testing.assert_array_equal(res.outputs["frequency_hz"], serial_modes(coarse, vary, 4))
    assert not res.failed.any() and res.done.all() and not res.reused.any()
    # physics: the store moving outboard, or getting heavier, lowers the first flap frequency
    f1 = res.frequency_of("flap", 1)
    assert np.all(np.diff(f1, axis=0) < 0) and np.all(f1[:, 1] < f1[:, 0])
    assert f1[-1, 1] == pytest.approx(2.3, abs=0.05)  # seed Table 1, tip store: 2.316 Hz (6 elements)
    assert set(res.outputs["kind"].ravel()) <= {"flap", "lag", "twist", "axial"}
    assert np.isnan(res.frequency_of("twist", 5)).all()


def test_thread_pool_client_gives_the_same_numbers(coarse):
    vary = {"store.0.eta": [0.5, 1.0], "section.GJ": [0.8, 0.9539]}
    serial = sweep(coarse, vary, Modes(n=4), workers=1)
    with ThreadPoolExecutor(2) as pool:
        threaded = flexwing.sweep(coarse, vary, Modes(n=4), client=pool)
    np.testing.assert_array_equal(threaded.outputs["frequency_hz"], serial.outputs["frequency_hz"])
    # torsional stiffness raises the twist frequency, as sqrt(GJ) for a fixed mode shape
    ft = serial.frequency_of("twist")
    assert 0.9 * np.sqrt(0.9539 / 0.8) < ft[0, 1] / ft[0, 0] <= 1.001 * np.sqrt(0.9539 / 0.8)


def test_static_sweep_and_zip(coarse):
    res = sweep(coarse, {"store.0.mass": [0.02, 0.04], "store.0.eta": [0.5, 1.0]}, Static(), zip=True, workers=1)
    assert res.shape == (2,) and res.dims == ("point",)
    for i, (m, eta) in enumerate([(0.02, 0.5), (0.04, 1.0)]):
        c = set_case_value(set_case_value(coarse, "store.0.mass", m), "store.0.eta", eta)
        np.testing.assert_array_equal(res.outputs["tip_displacement"][i], solve_static(c).tip_displacement)
    uz = res.outputs["tip_displacement"][:, 2]
    assert uz[1] < uz[0] < 0  # a heavier store further out sags the tip more
    assert res.point_values(1) == {"store.0.mass": 0.04, "store.0.eta": 1.0}


def test_a_failed_point_is_marked_and_the_sweep_goes_on(coarse):
    res = sweep(coarse, {"solver.max_iterations": [1, 25]}, Modes(n=3), workers=1)
    assert res.failed.tolist() == [True, False]
    assert "did not converge" in res.messages[0]
    assert np.isnan(res.outputs["frequency_hz"][0]).all() and res.outputs["kind"][0].tolist() == ["", "", ""]
    assert res.outputs["frequency_hz"][1, 0] == pytest.approx(2.3, abs=0.05)


def test_tables_csv_dataframe_and_dataset(coarse):
    res = sweep(coarse, {"store.0.eta": [0.5, 1.0], "wing.elements": [4, 6]}, Modes(n=2), workers=1)
    assert res.headers == ["store.0.eta", "wing.elements", "f1_hz", "f2_hz", "kind1", "kind2", "order1", "order2",
                           "failed", "message"]
    text = sweep_csv(res)
    lines = text.splitlines()
    assert lines[0] == ",".join(res.headers) and len(lines) == 5
    row = lines[4].split(",")
    assert row[:2] == ["1.0", "6"] and float(row[2]) == res.outputs["frequency_hz"][1, 1, 0]  # full precision
    doc = res.to_document()
    assert doc["shape"] == [2, 2] and doc["done"] == 4 and doc["points"][3]["f1_hz"] == float(row[2])
    json.dumps(doc, allow_nan=False)
    pd = pytest.importorskip("pandas")
    df = res.to_dataframe()
    assert isinstance(df, pd.DataFrame) and df.loc[(1.0, 6), "f1_hz"] == res.outputs["frequency_hz"][1, 1, 0]
    xr = pytest.importorskip("xarray")
    ds = res.to_xarray()
    assert isinstance(ds, xr.Dataset) and ds["frequency_hz"].dims == ("store.0.eta", "wing.elements", "mode")
    at = ds["frequency_hz"].sel({"store.0.eta": 1.0, "wing.elements": 6})
    assert float(at[0]) == res.outputs["frequency_hz"][1, 1, 0]


# ---- the result folder ---------------------------------------------------------------------------


def test_out_keeps_every_point_and_resume_reuses_them(coarse, tmp_path):
    vary = {"store.0.eta": [0.25, 0.5, 0.75, 1.0]}
    out = tmp_path / "s"
    first = sweep(coarse, vary, Modes(n=3), workers=1, out=out)
    points = sorted((out / "points").glob("*.json"))
    assert [p.name for p in points] == ["000000.json", "000001.json", "000002.json", "000003.json"]
    assert not list(out.rglob("*.tmp"))  # written through temporary files, all replaced
    # as if the run had stopped after two points
    points[1].unlink()
    points[3].unlink()
    seen = []
    again = sweep(coarse, vary, Modes(n=3), workers=1, out=out, resume=True, progress=seen.append)
    assert seen[0].reused == 2 and seen[0].to_compute == 2
    assert sorted(s.record.index for s in seen[1:]) == [1, 3]  # only the missing points ran
    assert again.reused.tolist() == [True, False, True, False]
    np.testing.assert_array_equal(again.outputs["frequency_hz"], first.outputs["frequency_hz"])
    assert again.outputs["kind"].tolist() == first.outputs["kind"].tolist()
    csv_rows = (out / "sweep.csv").read_text().splitlines()
    assert len(csv_rows) == 5
    assert json.loads((out / "sweep.json").read_text())["done"] == 4


def test_out_refuses_to_mix_sweeps(coarse, tmp_path):
    out = tmp_path / "s"
    sweep(coarse, {"store.0.eta": [0.5, 1.0]}, Modes(n=2), workers=1, out=out)
    with pytest.raises(InputError, match="holds a sweep already"):
        sweep(coarse, {"store.0.eta": [0.5, 1.0]}, Modes(n=2), workers=1, out=out)
    with pytest.raises(InputError, match="different sweep"):
        sweep(coarse, {"store.0.eta": [0.5, 0.9]}, Modes(n=2), workers=1, out=out, resume=True)
    with pytest.raises(InputError, match="needs the folder"):
        sweep(coarse, {"store.0.eta": [0.5]}, Modes(n=2), workers=1, resume=True)


def test_a_spoilt_point_file_is_computed_again(coarse, tmp_path):
    out = tmp_path / "s"
    first = sweep(coarse, {"store.0.eta": [0.5, 1.0]}, Modes(n=2), workers=1, out=out)
    (out / "points" / "000001.json").write_text('{"index": 1, "valu')
    again = sweep(coarse, {"store.0.eta": [0.5, 1.0]}, Modes(n=2), workers=1, out=out, resume=True)
    assert again.reused.tolist() == [True, False]
    np.testing.assert_array_equal(again.outputs["frequency_hz"], first.outputs["frequency_hz"])


# ---- the command ------------------------------------------------------------------------------------


def test_command_prints_the_table(tmp_path, capsys):
    case = tmp_path / "wing.toml"
    from flexwing.io.case_file import case_to_toml

    case.write_text(case_to_toml(set_case_value(load_case("tang_dowell_store"), "wing.elements", 6)))
    assert main(["sweep", str(case), "--vary", "store.0.eta=0.5:1:3", "--analysis", "modes", "--n", "3",
                 "--workers", "1"]) == 0
    out = capsys.readouterr().out
    assert "modes sweep, 3 points" in out and "flap1" in out
    assert main(["sweep", str(case), "--vary", "store.0.eta=0.5:1:3", "--analysis", "modes", "--n", "3",
                 "--workers", "1", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert [p["store.0.eta"] for p in doc["points"]] == [0.5, 0.75, 1.0]
    f1 = [p["f1_hz"] for p in doc["points"]]
    assert f1[0] > f1[1] > f1[2]


def test_a_key_that_changes_no_output_is_named(coarse, tmp_path, capsys):
    """A modes sweep (in vacuo) does not read the aerodynamic model: every point gives the same
    numbers, and the command says so (on stderr, with --json too, and in the log); a key that
    changes the outputs is not named, nor one whose other values all failed."""
    res = sweep(coarse, {"aero.model": ["wagner", "riso"], "store.0.eta": [0.5, 1.0]}, Modes(n=3), workers=1)
    assert res.unchanged_keys() == [("aero.model",)]
    zipped = sweep(coarse, {"aero.model": ["wagner", "riso"], "title": ["a", "b"]}, Modes(n=3), zip=True, workers=1)
    assert zipped.unchanged_keys() == [("aero.model", "title")]
    failing = sweep(coarse, {"solver.max_iterations": [1, 25]}, Modes(n=3), workers=1)
    assert failing.unchanged_keys() == []  # one converged point: nothing to compare
    argv = ["sweep", "tang_dowell_store", "--workers", "1", "--vary", "wing.elements=6", "--vary",
            "aero.model=wagner,riso", "--vary", "store.0.mass=0.02,0.04", "--analysis", "modes", "--n", "3",
            "--out", str(tmp_path / "s")]
    assert main(argv + ["--json"]) == 0
    err = capsys.readouterr().err
    assert "warning: no output changes with aero.model" in err and "store.0.mass" not in err
    assert "no output changes with aero.model" in (tmp_path / "s" / "flexwing.log").read_text()


def test_command_exit_codes(capsys):
    base = ["sweep", "tang_dowell_store", "--workers", "1", "--vary", "wing.elements=6"]
    assert main(base + ["--vary", "solver.max_iterations=1,25", "--analysis", "modes", "--json"]) == 3
    captured = capsys.readouterr()
    doc = json.loads(captured.out)
    assert doc["failed"] == 1 and doc["points"][0]["failed"] and doc["points"][0]["f1_hz"] is None
    assert "1 of 2 points failed" in captured.err and "solver.max_iterations = 1" in captured.err
    assert main(base + ["--analysis", "flutter"]) == 2
    assert "--speeds" in capsys.readouterr().err
    assert main(base + ["--vary", "store.0.mass=0,1", "--analysis", "static"]) == 2
    assert main(base + ["--analysis", "modes", "--resume"]) == 2
    assert main(base + ["--analysis", "modes", "--workers", "0"]) == 2
    assert main(base + ["--analysis", "modes", "--speed", "20"]) == 2  # not silently ignored
    assert "not an option of a modes sweep" in capsys.readouterr().err


def test_simulate_runs_or_says_it_is_not_available(capsys):
    code = main(["sweep", "tang_dowell_store", "--vary", "wing.elements=6", "--analysis", "simulate",
                 "--speed", "10", "--t-end", "0.02", "--dt", "0.001", "--perturb", "tip-velocity=0.1",
                 "--workers", "1", "--json"])
    captured = capsys.readouterr()
    if not available("simulate"):
        assert code == 2 and "simulate is not available" in captured.err
        return
    assert code == 0, captured.err
    point = json.loads(captured.out)["points"][0]
    # a 0.1 m/s tip kick moves the tip by about v / omega_flap1 = 0.1 / (2 pi 2.3) ~ 7 mm
    assert 1e-4 < point["tip_uz_range_m"] < 0.03
    assert point["tip_uz_final_m"] < 0  # about the gravity sag


def test_pool_workers_start_with_one_blas_thread(monkeypatch):
    import os

    from flexwing.studies.sweep.backends import SINGLE_THREADED, _process_pool

    monkeypatch.delenv("OMP_NUM_THREADS", raising=False)
    monkeypatch.setenv("MKL_NUM_THREADS", "3")  # a user's own setting is kept
    with _process_pool(1) as pool:
        env = dict(zip(SINGLE_THREADED, pool.map(os.getenv, SINGLE_THREADED)))
    assert env["OMP_NUM_THREADS"] == env["OPENBLAS_NUM_THREADS"] == "1" and env["MKL_NUM_THREADS"] == "3"
    assert "OMP_NUM_THREADS" not in os.environ and set(SINGLE_THREADED) >= {"OMP_NUM_THREADS"}
