"""``flexwing gust``: JSON keys, result files, exit codes, and agreement with the Python API."""

import json

import numpy as np
import pytest

from flexwing.analysis.gust_response import OUTPUTS, gust_response
from flexwing.cli import main
from flexwing.io.case_file import load_case, shipped_cases


def run(capsys, *args):
    code = main(list(args))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_gust_json_matches_the_api(capsys, tmp_path):
    code, out, _ = run(capsys, "gust", "tang_dowell_naca0012", "--speed", "20", "--frequencies", "0:10:11",
                       "--turbulence", "dryden", "--scale", "50", "--json", "--out", str(tmp_path),
                       "--plot", str(tmp_path / "g.png"))
    assert code == 0
    doc = json.loads(out)
    assert set(doc) == {"speed", "approach", "model", "frequency_hz", "outputs", "turbulence", "poles"}
    assert doc["frequency_hz"] == pytest.approx(np.linspace(0, 10, 11).tolist())
    assert set(doc["outputs"]) == set(OUTPUTS)
    assert set(doc["turbulence"]) == {"kind", "sigma", "scale", "variance_fraction", "rms", "a_bar", "n0_hz"}
    api = gust_response(load_case(shipped_cases()["tang_dowell_naca0012"]), speed=20.0,
                        frequencies_hz=np.linspace(0, 10, 11), turbulence="dryden", scale=50.0)
    np.testing.assert_allclose(doc["outputs"]["tip_uz"]["magnitude"], api.magnitude("tip_uz"), rtol=1e-9)
    assert doc["turbulence"]["rms"]["root_flap_moment"] == pytest.approx(api.turbulence.rms["root_flap_moment"])
    for name in ("gust.json", "gust.csv", "gust.case.toml", "g.png", "g_psd.png"):
        assert (tmp_path / name).stat().st_size > 0
    rows = (tmp_path / "gust.csv").read_text().splitlines()
    assert len(rows) == 12 and rows[0].startswith("frequency_hz,tip_uz_magnitude")


def test_gust_table(capsys):
    code, out, _ = run(capsys, "gust", "tang_dowell_naca0012", "--speed", "20", "--frequencies", "0:5:6")
    assert code == 0
    assert "root_flap_moment" in out and "per 1 m/s of vertical gust" in out


@pytest.mark.parametrize("args, fragment", [
    (["--speed", "31"], "unstable at 31 m/s"),
    (["--speed", "20", "--frequencies", "5:1:3"], "--frequencies"),
    (["--speed", "20", "--turbulence", "dryden", "--sigma", "0"], "sigma"),
    (["--speed", "0"], "--speed"),
    (["--speed", "20", "--approach", "incremental"], "--u0"),
])
def test_gust_bad_input_exits_2_with_the_field(capsys, args, fragment):
    code, _, err = run(capsys, "gust", "tang_dowell_naca0012", *args)
    assert code == 2
    assert fragment in err and "Traceback" not in err


def test_tuned_gust_json_and_plot(capsys, tmp_path):
    code, out, _ = run(capsys, "gust", "tang_dowell_naca0012", "--speed", "20", "--tuned-gust", "0.5:2:3",
                       "--gust-velocity", "0.5", "--json", "--plot", str(tmp_path / "t.png"), "--out", str(tmp_path))
    assert code == 0
    doc = json.loads(out)
    assert set(doc) == {"speed", "approach", "model", "tuned_gust"}
    tg = doc["tuned_gust"]
    assert tg["gradient_m"] == [0.5, 1.25, 2.0] and tg["gust_velocity"] == [0.5] * 3
    assert set(tg["outputs"]) == set(OUTPUTS)
    o = tg["outputs"]["root_flap_moment"]
    assert set(o) == {"unit", "description", "peak", "trough", "critical_gradient_m"} and o["unit"] == "N m"
    assert o["critical_gradient_m"] in tg["gradient_m"]
    assert (tmp_path / "t.png").stat().st_size > 0 and (tmp_path / "tuned_gust.json").stat().st_size > 0


@pytest.mark.parametrize("args, fragment", [
    (["--tuned-gust", "0:2:3"], "must be 0 < value <= 10000 m"),
    (["--tuned-gust", "1:2:3", "--turbulence", "dryden"], "no --turbulence"),
    (["--tuned-gust", "1:2:3", "--gust-velocity", "0"], "--gust-velocity: must be nonzero"),
])
def test_tuned_gust_bad_input_exits_2(capsys, args, fragment):
    code, _, err = run(capsys, "gust", "tang_dowell_naca0012", "--speed", "20", *args)
    assert code == 2
    assert fragment in err and "Traceback" not in err
