"""Result files: saved results reload into the same numbers, are self-describing and deterministic.

Real results of the shipped Tang & Dowell wing with its tip store, on a coarse mesh (10 elements).
"""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

xr = pytest.importorskip("xarray")
pd = pytest.importorskip("pandas")

from flexwing.analysis.flutter import flutter_sweep  # noqa: E402
from flexwing.analysis.modal import solve_modes  # noqa: E402
from flexwing.analysis.static import solve_static, static_path  # noqa: E402
from flexwing.errors import InputError  # noqa: E402
from flexwing.io.case_file import load_case, set_case_value  # noqa: E402
from flexwing.io.results import load_dataset, read_result, write_result  # noqa: E402


@pytest.fixture(scope="module")
def case():
    return set_case_value(load_case("tang_dowell_store"), "wing.elements", 10)


@pytest.fixture(scope="module")
def static(case):
    return solve_static(case, speed=25.0)


@pytest.fixture(scope="module")
def path(case):
    return static_path(case, [0.0, 10.0, 20.0, 30.0])


@pytest.fixture(scope="module")
def modes(case):
    return solve_modes(case, n=6)


@pytest.fixture(scope="module")
def flutter(case):
    return flutter_sweep(case, np.linspace(20.0, 40.0, 5), approach="linear", tolerance=0.5)


def _same_state(a, b):
    np.testing.assert_array_equal(a.positions, b.positions)
    np.testing.assert_array_equal(np.asarray(a.state.p), np.asarray(b.state.p))


def test_static_round_trip(tmp_path, static, case):
    assert static.converged and static.strips is not None
    files = write_result(tmp_path, "static", {"tip": static.tip_displacement}, result=static, case=case)
    assert set(files) == {"netcdf", "csv", "csv_strips", "json", "case"}
    back = read_result(files["netcdf"])
    _same_state(static, back)
    assert back.speed == static.speed == 25.0
    assert back.converged and back.iterations == static.iterations
    assert back.residual_norm == static.residual_norm and back.load_level == static.load_level
    assert back.tip_twist_deg == pytest.approx(static.tip_twist_deg, abs=1e-14)
    np.testing.assert_array_equal(back.twist, static.twist)
    for k, v in static.strips.items():
        np.testing.assert_array_equal(back.strips[k], v)
    # the beam is rebuilt from the embedded case: the same mesh and section data
    np.testing.assert_array_equal(back.beam.X0, static.beam.X0)
    np.testing.assert_array_equal(back.beam.C, static.beam.C)
    assert replace(back.case, source="") == replace(case, source="")


def test_path_round_trip(tmp_path, path):
    files = write_result(tmp_path, "path", None, result=path)
    back = read_result(files["netcdf"])
    assert isinstance(back, list) and len(back) == len(path)
    for a, b in zip(path, back):
        _same_state(a, b)
        assert b.speed == a.speed and b.converged == a.converged
        assert (b.strips is None) == (a.strips is None)
    # the tip rises with speed past the weight (lift of the NACA 6315 section at zero angle)
    uz = [r.tip_displacement[2] for r in back]
    assert uz[0] < 0 < uz[-1] and np.all(np.diff(uz) > 0)


def test_modes_round_trip(tmp_path, modes, case):
    files = write_result(tmp_path, "modes", None, result=modes, case=case)
    back = read_result(files["json"] if "json" in files else files["netcdf"])
    assert [m.kind for m in back.modes] == [m.kind for m in modes.modes]
    assert [m.order for m in back.modes] == [m.order for m in modes.modes]
    np.testing.assert_array_equal(back.frequencies_hz, modes.frequencies_hz)
    for a, b in zip(modes.modes, back.modes):
        np.testing.assert_array_equal(a.shape, b.shape)
        assert a.energy_fractions == pytest.approx(b.energy_fractions, abs=0)
    _same_state(modes.equilibrium, back.equilibrium)
    # the lowest mode of the wing with its tip store is the first flap mode near seed Table 1's 2.316 Hz
    assert back.modes[0].kind == "flap" and back.modes[0].frequency_hz == pytest.approx(2.316, rel=0.03)


def test_undeformed_modes_keep_their_mesh(tmp_path, case):
    res = solve_modes(case, n=3, undeformed=True)
    files = write_result(tmp_path, "modes", None, result=res, case=case)
    ds = load_dataset(files["netcdf"])
    assert np.isnan(float(ds["equilibrium_speed"])) and ds.attrs["undeformed"] == 1
    np.testing.assert_array_equal(ds["equilibrium_position"].values, ds["reference_position"].values)
    back = read_result(files["netcdf"])
    assert back.undeformed and back.equilibrium is None
    np.testing.assert_array_equal(back.frequencies_hz, res.frequencies_hz)


def test_flutter_round_trip(tmp_path, flutter, case):
    assert flutter.flutter_speed is not None, "the fixture needs a flutter crossing in 20-40 m/s"
    files = write_result(tmp_path, "flutter", {"flutter_speed": flutter.flutter_speed}, result=flutter, case=case)
    back = read_result(files["netcdf"])
    np.testing.assert_array_equal(back.speeds, flutter.speeds)
    np.testing.assert_array_equal(back.branches, flutter.branches)
    np.testing.assert_array_equal(back.frequency_hz, flutter.frequency_hz)
    np.testing.assert_array_equal(back.damping_ratio, flutter.damping_ratio)
    assert back.branch_kinds == flutter.branch_kinds and back.branch_orders == flutter.branch_orders
    assert back.flutter_speed == flutter.flutter_speed
    assert back.flutter_frequency_hz == flutter.flutter_frequency_hz
    assert back.flutter_mode == flutter.flutter_mode and back.approach == "linear" and back.u0 is None
    assert back.divergence_speed == flutter.divergence_speed
    np.testing.assert_array_equal(back.flutter_vector, flutter.flutter_vector)
    for a, b in zip(flutter.points, back.points):
        np.testing.assert_array_equal(a.eigen.values, b.eigen.values)
        assert a.equilibrium is None and b.equilibrium is None  # the linear approach has none
    assert json.loads(files["json"].read_text())["flutter_speed"] == flutter.flutter_speed
    assert back.crossings == flutter.crossings and flutter.crossings[0].speed == flutter.flutter_speed


def test_flutter_crossings_onset_and_offset(tmp_path):
    """A hump mode (the Pazy wing with tip loss): its onset and its offset are listed, each with its
    branch and frequency, the onset first and equal to the flutter speed; they survive the result
    file and appear in the flutter command's JSON."""
    from flexwing.commands.aeroelastic import flutter_document
    from flexwing.io.case_file import set_case_values

    case = set_case_values(load_case("pazy"), [("aero.induced", "none"), ("aero.tip_loss", "exponential"),
                                               ("aero.tip_loss_tau", 6.28)])
    res = flutter_sweep(case, np.arange(38.0, 54.1, 4.0), n_modes=5, tolerance=0.05)
    kinds = [c.kind for c in res.crossings]
    assert kinds == ["onset", "offset"]
    on, off = res.crossings
    assert on.speed == res.flutter_speed and on.frequency_hz == res.flutter_frequency_hz
    assert on.branch == off.branch and on.mode == off.mode == res.flutter_mode == "twist"
    assert 40.0 < on.speed < off.speed < 54.0 and off.frequency_hz < on.frequency_hz
    doc = flutter_document(res)
    assert [c["kind"] for c in doc["crossings"]] == kinds and doc["crossings"][1]["speed"] == off.speed
    back = read_result(write_result(tmp_path, "f", doc, result=res, case=case)["netcdf"])
    assert back.crossings == res.crossings
    unrefined = flutter_sweep(case, np.arange(38.0, 54.1, 4.0), n_modes=5, refine=False)
    assert [c.kind for c in unrefined.crossings] == kinds and not unrefined.crossings[0].refined
    assert unrefined.crossings[0].speed == pytest.approx(on.speed, abs=1.0)


def test_nonlinear_flutter_keeps_the_equilibria(tmp_path, case):
    res = flutter_sweep(case, [10.0, 20.0], approach="nonlinear", refine=False)
    back = read_result(write_result(tmp_path, "f", None, result=res)["netcdf"])
    for a, b in zip(res.points, back.points):
        _same_state(a.equilibrium, b.equilibrium)
        assert b.equilibrium.speed == a.equilibrium.speed


def test_store_sweep_round_trip(tmp_path, case):
    rows = []
    for eta in (0.5, 1.0):
        m = solve_modes(set_case_value(case, "store.0.eta", eta), n=4)
        rows.append({"store_eta": eta, "modes": [{"frequency_hz": x.frequency_hz, "kind": x.kind, "order": x.order}
                                                 for x in m.modes]})
    doc = {"store_sweep": rows}
    files = write_result(tmp_path, "store", doc, case=case)
    assert read_result(files["netcdf"]) == doc
    table = pd.read_csv(files["csv"])
    assert list(table.columns) == ["store_eta", "mode", "frequency_hz", "kind", "order"] and len(table) == 8


def test_files_are_self_describing(tmp_path, static, case):
    files = write_result(tmp_path, "static", None, result=static, case=case)
    ds = xr.open_dataset(files["netcdf"])  # the user's one line
    try:
        from flexwing import __version__

        assert ds.attrs["flexwing_version"] == __version__ and ds.attrs["result_kind"] == "static"
        assert ds.attrs["case_toml"] == case.source
        assert "[wing]" in ds.attrs["case_toml_resolved"]
        for name, var in ds.data_vars.items():
            if var.dtype.kind == "f":
                assert "units" in var.attrs, name
            assert var.attrs.get("long_name"), name
        assert ds["position"].attrs["units"] == "m" and ds["twist_deg"].attrs["units"] == "deg"
        assert float(ds["tip_displacement"].sel(axis="z")) == static.tip_displacement[2]
    finally:
        ds.close()
    nodes = pd.read_csv(files["csv"])
    assert nodes["uz_m"].iloc[-1] == static.tip_displacement[2]
    strips = pd.read_csv(tmp_path / "static_strips.csv")
    np.testing.assert_array_equal(strips["cl"].to_numpy(), static.strips["cl"])
    assert (tmp_path / "static.case.toml").read_text() == case.source


def test_identical_runs_give_identical_files(tmp_path, case, path):
    again = static_path(case, [0.0, 10.0, 20.0, 30.0])
    a = write_result(tmp_path / "a", "path", {"n": 4}, result=path, case=case)
    b = write_result(tmp_path / "b", "path", {"n": 4}, result=again, case=case)
    for role in a:
        assert a[role].read_bytes() == b[role].read_bytes(), role


def test_writes_are_atomic_and_replace(tmp_path, static):
    write_result(tmp_path, "r", None, result=static)
    first = (tmp_path / "r.nc").read_bytes()
    write_result(tmp_path, "r", None, result=static)  # overwrite in place
    assert (tmp_path / "r.nc").read_bytes() == first
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temporary files left


def test_geometry_only_when_the_case_no_longer_loads(tmp_path, static):
    files = write_result(tmp_path, "r", None, result=static)
    ds = load_dataset(files["netcdf"])
    ds.attrs["case_toml"] = ds.attrs["case_toml_resolved"] = "[wing]\nspan = -1\n"
    ds.to_netcdf(tmp_path / "broken.nc", engine="scipy")
    back = read_result(tmp_path / "broken.nc")
    assert back.case is None and np.all(np.isnan(back.beam.C))
    _same_state(static, back)
    np.testing.assert_allclose(back.twist, static.twist, atol=1e-15)


def test_unreadable_files_are_reported(tmp_path, static):
    with pytest.raises(InputError, match="no result file"):
        read_result(tmp_path / "missing.nc")
    files = write_result(tmp_path, "r", None, result=static)
    ds = load_dataset(files["netcdf"])
    ds.attrs["format_version"] = 99
    ds.to_netcdf(tmp_path / "future.nc", engine="scipy")
    with pytest.raises(InputError, match="result format 99"):
        read_result(tmp_path / "future.nc")
    (tmp_path / "junk.nc").write_text("not netcdf")
    with pytest.raises(InputError, match="not a flexwing result"):
        read_result(tmp_path / "junk.nc")


@pytest.mark.parametrize("speed", [20.0, 0.0], ids=["in-air", "in-vacuo"])
def test_time_history_round_trip(tmp_path, case, speed):
    """In vacuo there are no lag states: a netCDF-3 dimension of length 0 would be read back as the
    unlimited one, so the file leaves the variable out and the reader restores the empty array."""
    from flexwing.analysis.transient import simulate

    h = simulate(case, t_end=0.02, speed=speed, dt=2e-3, perturbation="tip-displacement=0.01")
    assert h.converged and len(h.t) == 11
    assert (h.aero_states.shape[-1] == 0) == (speed == 0)
    files = write_result(tmp_path, "history", None, result=h, case=case)
    back = read_result(files["netcdf"])
    assert type(back).__name__ == "TimeHistory"
    for name in ("t", "positions", "rotations", "velocities", "aero_states", "cl", "cd", "cm", "alpha", "root_loads",
                 "iterations", "reference_positions", "frames"):
        np.testing.assert_array_equal(getattr(back, name), getattr(h, name), err_msg=name)
    assert (back.speed, back.model, back.converged, back.statistics) == (h.speed, h.model, h.converged, h.statistics)
    np.testing.assert_array_equal(back.beam.X0, h.beam.X0)
    table = pd.read_csv(files["csv"], header=[0, 1])  # channels: names, then units (as OpenFAST .out files)
    np.testing.assert_array_equal(table[("tip_uz", "(m)")].to_numpy(), h.tip_displacement[:, 2])
    np.testing.assert_array_equal(table[("root_Mx", "(N m)")].to_numpy(), h.root_loads[:, 3])
    assert table[("time", "(s)")].iloc[-1] == pytest.approx(0.02)
