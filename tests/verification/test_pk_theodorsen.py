"""Exact Theodorsen lift deficiency by the p-k method (flexwing.analysis.pk).

References:
- Theodorsen's function C(k) = F + iG: T. Theodorsen, NACA Report 496 (1935); tabulated in
  Bisplinghoff, Ashley & Halfman, Aeroelasticity (1955), Table 5-1, to four decimals.
- The reduction is verified against the state-space analysis itself: with Jones' R(ik) in
  place of C(k), the p-k iteration solves the very eigenproblem of the lag-state model at
  Re s = 0, so the two flutter speeds must agree to the refinement tolerance.
- Goland wing (Goland 1945; strip theory, sea level): flutter 137.2 m/s at 70.7 rad/s; Patil,
  Hodges & Cesnik HALE wing (J. Aircraft 38(1), 2001): 32.21 m/s at 22.61 rad/s. Tolerances
  as for the state-space analysis (2 % in speed, 3 % in frequency): the strip model omits the
  apparent-mass acceleration terms, as the seed does, which is the larger difference.
"""

import json

import numpy as np
import pytest

from flexwing.analysis.flutter import flutter_sweep
from flexwing.analysis.pk import jones_function, theodorsen
from flexwing.cli import main
from flexwing.aero.strips import make_aero_model
from flexwing.errors import InputError
from flexwing.io.case_file import load_case, set_case_value, shipped_cases

TABLE = {0.1: (0.8319, -0.1723), 0.2: (0.7276, -0.1886), 0.5: (0.5979, -0.1507), 1.0: (0.5394, -0.1003)}


def test_theodorsen_function_matches_the_table():
    k = np.array(sorted(TABLE))
    C = theodorsen(k)
    want = np.array([complex(*TABLE[x]) for x in k])
    assert np.max(np.abs(C - want)) < 1e-4  # the table's last digit
    assert theodorsen(0.0) == 1.0
    assert abs(theodorsen(1e4) - 0.5) < 1e-4  # C -> 1/2 as k -> infinity
    assert theodorsen(-0.3) == pytest.approx(np.conj(theodorsen(0.3)))


def test_jones_function_is_within_its_published_error_of_theodorsen():
    # Jones' two-lag fit: "about 2 % in magnitude and 1.3 deg in phase" for k in [0.001, 2]
    # (docs/theory.md §7); measured 2.08 % and 1.31 deg, so the bounds of test_aero_indicial.py
    model, _ = make_aero_model(load_case(shipped_cases()["patil"]))
    k = np.geomspace(1e-3, 2.0, 200)
    R, C = jones_function(model.constants)(k), theodorsen(k)
    assert np.max(np.abs(np.abs(R) / np.abs(C) - 1.0)) < 0.022
    assert np.max(np.abs(np.angle(R / C, deg=True))) < 1.5


@pytest.mark.parametrize("name, approach, speeds", [
    ("patil", "linear", np.linspace(28.0, 36.0, 5)),                       # wagner
    ("tang_dowell_naca0012", "nonlinear", np.linspace(26.0, 32.0, 4)),     # riso, gravity, prestress
])
def test_pk_with_the_models_own_lift_deficiency_reproduces_the_state_space_flutter(name, approach, speeds):
    case = load_case(shipped_cases()[name])
    model, _ = make_aero_model(case)
    # refined to 1e-3 m/s each (measured agreement: 1e-4 m/s when both are refined to 1e-4)
    ss = flutter_sweep(case, speeds, approach=approach, tolerance=1e-3)
    pk = flutter_sweep(case, speeds, approach=approach, tolerance=1e-3,
                       lift_deficiency=jones_function(model.constants))
    assert pk.lift_deficiency == "custom"
    assert ss.flutter_speed is not None and pk.flutter_speed is not None
    assert pk.flutter_speed == pytest.approx(ss.flutter_speed, abs=2e-3)
    assert pk.flutter_frequency_hz == pytest.approx(ss.flutter_frequency_hz, rel=1e-4)
    assert pk.flutter_mode == ss.flutter_mode


@pytest.mark.parametrize("name, speeds, U_ref, w_ref", [
    ("goland", np.linspace(120.0, 160.0, 5), 137.2, 70.7),
    ("patil", np.linspace(28.0, 36.0, 5), 32.21, 22.61),
])
def test_exact_theodorsen_flutter_of_published_wings(name, speeds, U_ref, w_ref):
    case = load_case(shipped_cases()[name])
    res = flutter_sweep(case, speeds, approach="linear", lift_deficiency="theodorsen")
    assert res.lift_deficiency == "theodorsen"
    assert res.flutter_speed == pytest.approx(U_ref, rel=0.02)
    assert 2 * np.pi * res.flutter_frequency_hz == pytest.approx(w_ref, rel=0.03)
    # Jones' fit differs from C(k) by under 2 %: the flutter speed moves by less than that
    ss = flutter_sweep(case, speeds, approach="linear")
    assert res.flutter_speed != ss.flutter_speed
    assert abs(res.flutter_speed / ss.flutter_speed - 1.0) < 0.02


def test_models_without_wagner_lag_states_are_refused():
    case = set_case_value(load_case(shipped_cases()["patil"]), "aero.model", "quasi-steady")
    with pytest.raises(InputError, match="lift_deficiency"):
        flutter_sweep(case, [10.0, 20.0], approach="linear", lift_deficiency="theodorsen")
    with pytest.raises(InputError, match="lift_deficiency"):
        flutter_sweep(load_case(shipped_cases()["patil"]), [10.0, 20.0], lift_deficiency="sears")


def test_command_line_theodorsen(capsys):
    code = main(["flutter", "goland", "--approach", "linear", "--speeds", "120:160:5", "--theodorsen", "--json"])
    doc = json.loads(capsys.readouterr().out)
    assert code == 0
    assert doc["lift_deficiency"] == "theodorsen"
    assert doc["flutter_speed"] == pytest.approx(137.2, rel=0.02)
    code = main(["flutter", "goland", "--speeds", "120:160:5", "--theodorsen", "--model", "steady"])
    assert code == 2
    assert "error: --theodorsen:" in capsys.readouterr().err  # the argument, as every input error names it


def test_saved_flutter_result_keeps_the_lift_deficiency(tmp_path, capsys):
    from flexwing.io.results import read_result

    code = main(["flutter", "patil", "--approach", "linear", "--speeds", "28:36:5", "--theodorsen",
                 "--out", str(tmp_path)])
    assert code == 0
    res = read_result(tmp_path / "flutter.nc")
    assert res.lift_deficiency == "theodorsen"
    assert res.flutter_speed == pytest.approx(31.97, abs=0.02)


def test_modes_versus_speed_with_theodorsen(capsys):
    code = main(["modes", "patil", "--speeds", "10:30:3", "--n", "4", "--theodorsen", "--json"])
    doc = json.loads(capsys.readouterr().out)
    assert code == 0 and doc["lift_deficiency"] == "theodorsen"
    code = main(["modes", "patil", "--speeds", "10:30:3", "--n", "4", "--json"])
    jones = json.loads(capsys.readouterr().out)
    assert jones["lift_deficiency"] == "jones"
    a = [m["damping_ratio"] for m in doc["sweep"][-1]["modes"]]
    b = [m["damping_ratio"] for m in jones["sweep"][-1]["modes"]]
    # the same four oscillatory modes, damped differently; the state space also tracks two real
    # eigenvalues (lag poles of x1, x2 with a structural part), which the p-k reduction removes
    assert len(a) == 4 and len(b) == 6
    assert all(x != y for x, y in zip(a[:3], b[:3])) and abs(a[3]) < 1e-12 > abs(b[3])  # lag: no drag
    assert main(["modes", "patil", "--theodorsen"]) == 2
    assert "--speeds" in capsys.readouterr().err


def test_nearly_coalescing_damped_pair_does_not_stop_the_sweep():
    # about the deformed NACA 0012 wing at 51 m/s two heavily damped branches nearly coalesce
    # (-16.6 + 8.2i 1/s); shifted inverse iteration stalls there, and the dense eigenproblem
    # takes over instead of failing the sweep
    case = load_case(shipped_cases()["tang_dowell_naca0012"])
    res = flutter_sweep(case, [50.0, 51.0, 52.0], approach="nonlinear", lift_deficiency="theodorsen", refine=False)
    assert res.failed_speeds == () and len(res.points) == 3
    assert np.all(np.isfinite(res.branches))
