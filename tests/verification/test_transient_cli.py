"""``flexwing simulate`` and ``flexwing lco``: the JSON documents, exit codes and failure messages;
the Python API's failure reporting (a step that does not converge, NaN in the residual)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from factories import tang_dowell
from flexwing.solvers.integrator import IntegratorOptions
from flexwing.analysis.transient import simulate
from flexwing.cli import main
from flexwing.io.case_file import shipped_cases


def _coarse(tmp_path, name="tang_dowell_store", elements=6, extra=""):
    text = Path(shipped_cases()[name]).read_text()
    p = tmp_path / f"{name}_{elements}.toml"
    p.write_text(text.replace("elements = 20", f"elements = {elements}").replace("elements = 32", f"elements = {elements}")
                 + extra)
    return str(p)


def test_simulate_json_keys_and_values(tmp_path, capsys):
    case = _coarse(tmp_path)
    png = tmp_path / "h.png"
    rc = main(["simulate", case, "--speed", "20", "--t-end", "0.05", "--dt", "0.005", "--perturb", "tip-velocity=0.1",
               "--gust", "one-minus-cosine", "--gust-amplitude", "0.5", "--gust-length", "2", "--json", "--plot", str(png)])
    assert rc == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(doc) == {"t", "tip_displacement", "tip_twist_deg", "lco", "converged"}
    assert {"detected", "amplitude_flap", "amplitude_twist_deg", "frequency_hz"} <= set(doc["lco"])
    assert doc["converged"] is True
    assert len(doc["t"]) == 11 and doc["t"][-1] == pytest.approx(0.05)
    assert np.array(doc["tip_displacement"]).shape == (11, 3) and len(doc["tip_twist_deg"]) == 11
    assert png.stat().st_size > 1000


def test_simulate_harmonic_gust_moves_the_wing_once_its_front_arrives(tmp_path, capsys):
    # a 0.5 m/s sine gust of wavelength 2 m met at 20 m/s (10 Hz) whose front passes the root at
    # 0.02 s: the wing stays at its equilibrium until then and moves after
    case = _coarse(tmp_path)
    rc = main(["simulate", case, "--speed", "20", "--t-end", "0.05", "--dt", "0.005", "--gust", "harmonic",
               "--gust-amplitude", "0.5", "--gust-length", "2", "--gust-start", "0.02", "--json"])
    assert rc == 0
    doc = json.loads(capsys.readouterr().out)
    t, uz = np.array(doc["t"]), np.array(doc["tip_displacement"])[:, 2]
    assert np.all(np.abs(uz[t <= 0.02] - uz[0]) < 1e-9)
    assert abs(uz[-1] - uz[0]) > 1e-5
    assert main(["simulate", case, "--t-end", "0.1", "--gust", "harmonic", "--gust-length", "0"]) == 2
    assert "--gust-length" in capsys.readouterr().err


def test_simulate_bad_input_exits_2(tmp_path, capsys):
    case = _coarse(tmp_path)
    assert main(["simulate", case, "--t-end", "0.1", "--dt", "-1"]) == 2
    assert "--dt" in capsys.readouterr().err
    assert main(["simulate", case, "--t-end", "0.1", "--perturb", "wobble=3"]) == 2
    assert "perturbation" in capsys.readouterr().err
    assert main(["simulate", case, "--t-end", "0.1", "--resume"]) == 2


def test_simulate_energy_momentum_scheme(tmp_path, capsys):
    """``--scheme energy-momentum`` marches the same case (in air here) to nearly the same motion
    as the default (both second order: 2e-8 m apart at 1 ms, test_energy_momentum.py); ``--rho-inf``
    belongs to the other scheme and is refused before anything runs; a hinged structure is named."""
    case = _coarse(tmp_path)
    docs = []
    for scheme in ("generalised-alpha", "energy-momentum"):
        rc = main(["simulate", case, "--speed", "15", "--t-end", "0.02", "--dt", "0.001", "--perturb",
                   "tip-velocity=0.5", "--scheme", scheme, "--json"])
        assert rc == 0
        docs.append(json.loads(capsys.readouterr().out))
    assert docs[1]["converged"] is True
    a, b = (np.array(d["tip_displacement"]) for d in docs)
    assert np.abs(a - b).max() < 1e-7 and np.abs(b - b[0]).max() > 1e-4
    assert main(["simulate", case, "--t-end", "0.1", "--scheme", "energy-momentum", "--rho-inf", "0.5"]) == 2
    err = capsys.readouterr().err
    assert "--rho-inf" in err and "time marching" not in err
    hinged = str(Path(__file__).resolve().parents[1] / "data" / "cases" / "hinged_tip.toml")
    assert main(["simulate", hinged, "--t-end", "0.01", "--scheme", "energy-momentum"]) == 2
    assert "hinges" in capsys.readouterr().err
    assert main(["simulate", case, "--t-end", "0.1", "--scheme", "newmark"]) == 2
    from flexwing.analysis.transient import SCHEMES
    from flexwing.commands import transient as command

    assert command.SCHEMES == SCHEMES  # the command line names the analysis's schemes, default first


def test_simulate_that_fails_exits_3_with_time_residual_and_cause(tmp_path, capsys, monkeypatch):
    """A step that cannot converge (here: one Newton iteration allowed, no cut-back) ends the
    run with exit 3 and says at what time, with what residual, and the likely cause; the JSON
    document of the steps done is still printed."""
    import flexwing.commands.transient as cmd

    monkeypatch.setattr(cmd, "_options", lambda args: IntegratorOptions(max_iterations=1, max_cutbacks=0))
    case = _coarse(tmp_path)
    rc = main(["simulate", case, "--speed", "20", "--t-end", "0.1", "--dt", "0.02", "--perturb", "tip-velocity=3",
               "--json"])
    assert rc == 3
    out, err = capsys.readouterr()
    assert json.loads(out)["converged"] is False
    assert "t = 0 s" in err and "residual" in err and "likely cause" in err


def test_a_failing_step_ends_the_run_with_time_residual_and_cause():
    h = simulate(tang_dowell(n=4), t_end=0.1, dt=0.05, perturbation="tip-velocity=5", aerodynamics=False,
                 options=IntegratorOptions(max_iterations=1, max_cutbacks=1))
    assert not h.converged and h.n_steps == 0
    assert "t = 0 s" in h.message and "residual" in h.message and "likely cause" in h.message
    assert "time step" in h.message


@dataclass(frozen=True)
class _PoisonedGust:
    """A gust that turns into NaN at t = 0.02 s (a stand-in for any NaN in the residual)."""

    start: float = 0.0
    x0: float = 0.0

    def vertical(self, s):
        return np.where(np.asarray(s).real > 0.02 * 20.0, np.nan, 0.0 * s)


def test_nan_in_the_residual_stops_the_run_with_that_message(tmp_path):
    from flexwing.io.case_file import load_case

    case = load_case(_coarse(tmp_path))
    h = simulate(case, speed=20.0, t_end=0.1, dt=0.005, gusts=_PoisonedGust(x0=-0.05))
    assert not h.converged
    assert "NaN or Inf" in h.message
    assert 0.015 <= h.t[-1] <= 0.025 and np.all(np.isfinite(h.positions))  # every finished step kept


def test_lco_json(tmp_path, capsys):
    case = _coarse(tmp_path)
    rc = main(["lco", case, "--speeds", "20:24:2", "--t-end", "0.1", "--dt", "0.005", "--json"])
    assert rc == 0
    doc = json.loads(capsys.readouterr().out)
    assert [p["speed"] for p in doc["up"]] == [20.0, 24.0] and [p["speed"] for p in doc["down"]] == [20.0]
    assert doc["converged"] is True
    assert {"detected", "amplitude_flap", "amplitude_twist_deg", "frequency_hz", "state"} <= set(doc["up"][0])
