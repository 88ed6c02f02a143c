"""Bad input to the Python API of the section runs, the prescribed motions, gusts and inputs of a
time history, the gust responses and the plots is refused with an ``InputError`` that names the
argument (or field), before any work; valid calls give the same numbers as before."""

from __future__ import annotations

import math

import numpy as np
import pytest

from flexwing.analysis.section import HarmonicPitch, HarmonicPlunge, MexicanHat, RampPitch, StepPitch, run_section
from flexwing.errors import InputError
from flexwing.io.case_file import load_case, set_case_value
from flexwing.system import inputs
from flexwing.system.controls import DoubletInput, StepInput

nan, inf = math.nan, math.inf


def refused(key, fn, *args, **kwargs) -> InputError:
    with pytest.raises(InputError) as exc:
        fn(*args, **kwargs)
    assert exc.value.key == key, str(exc.value)
    return exc.value


@pytest.fixture(scope="module")
def case():
    return set_case_value(load_case("tang_dowell"), "wing.elements", 6)


# ---- section motions and run_section ----------------------------------------------------------
@pytest.mark.parametrize("build, key", [
    (lambda: HarmonicPitch(nan, 8, 0.1, cycles=2), "mean_deg"),
    (lambda: HarmonicPitch(10, inf, 0.1, cycles=2), "amplitude_deg"),
    (lambda: HarmonicPitch(10, 8, inf), "k"),
    (lambda: HarmonicPitch(10, 8, nan), "k"),
    (lambda: HarmonicPitch(10, 8, 0.1, cycles=2.5), "cycles"),
    (lambda: HarmonicPitch(10, 8, 0.1, cycles=inf), "cycles"),
    (lambda: HarmonicPlunge(0, nan, 0.1), "amplitude_deg"),
    (lambda: StepPitch(0, nan), "final_deg"),
    (lambda: StepPitch(nan, 5), "initial_deg"),
    (lambda: StepPitch(0, 5, t_end=nan), "t_end"),
    (lambda: StepPitch(0, 5, t_end=inf), "t_end"),
    (lambda: StepPitch(0, 5, t_end=-1.0), "t_end"),
    (lambda: MexicanHat(5, 4, t_end=-5), "t_end"),
    (lambda: MexicanHat(nan, 4), "mean_deg"),
    (lambda: MexicanHat(5, nan), "amplitude_deg"),
    (lambda: MexicanHat(5, 4, tw=inf), "tw"),
    (lambda: MexicanHat(5, 4, t0=nan), "t0"),
    (lambda: RampPitch(0, nan, 1.0), "final_deg"),
    (lambda: RampPitch(0, 5, inf), "duration"),
    (lambda: RampPitch(0, 5, 1.0, t_start=nan), "t_start"),
    (lambda: RampPitch(0, 5, 1.0, t_end=inf), "t_end"),
])
def test_a_motion_needs_finite_values_and_whole_cycles(build, key):
    refused(key, build)


@pytest.mark.parametrize("kwargs, key", [
    (dict(dt=inf), "dt"),
    (dict(dt=nan), "dt"),
    (dict(speed=inf), "speed"),
    (dict(speed="20"), "speed"),
    (dict(half_chord=inf), "half_chord"),
    (dict(method="kernel", rtol=-1), "rtol"),
    (dict(rtol=nan), "rtol"),
    (dict(pivot="0.25"), "pivot"),
])
def test_run_section_refuses_bad_arguments(kwargs, key):
    refused(key, run_section, "naca0012", StepPitch(0, 5, t_end=2.0), **kwargs)


@pytest.mark.parametrize("motion", ["harmonic", None, 3.0])
def test_run_section_needs_a_motion(motion):
    refused("motion", run_section, "naca0012", motion)


def test_run_section_names_the_argument_of_a_bad_duration_or_step_count():
    refused("t0", run_section, "naca0012", MexicanHat(5, 4, t0=-3))  # 2 t0 < 0: no t_end given
    refused("steps_per_cycle", run_section, "naca0012", HarmonicPitch(10, 8, 0.1, cycles=1), steps_per_cycle=100.5)


def test_valid_runs_keep_their_numbers():
    a = run_section("naca0012", HarmonicPitch(10, 8, 0.1, cycles=2), steps_per_cycle=40)
    b = run_section("naca0012", HarmonicPitch(10.0, 8.0, 0.1, cycles=2.0), steps_per_cycle=40.0)
    assert a.t.size == 81 and np.array_equal(a.cl, b.cl) and np.all(np.isfinite(a.cl))
    r = run_section("naca0012", MexicanHat(5, 4, tw=2.0, t0=5.0, t_end=10.0), dt=0.1, method="kernel", rtol=1e-6)
    assert r.t.size == 101 and np.all(np.isfinite(r.cl))


# ---- gusts, speed ramps, root pitch, control inputs -------------------------------------------
@pytest.mark.parametrize("build, key", [
    (lambda: inputs.OneMinusCosineGust(1.0, 10.0, start=nan), "gust.start"),
    (lambda: inputs.OneMinusCosineGust(1.0, 10.0, x0=inf), "gust.x0"),
    (lambda: inputs.SharpEdgedGust(1.0, start=inf), "gust.start"),
    (lambda: inputs.SharpEdgedGust(1.0, x0=nan), "gust.x0"),
    (lambda: inputs.HarmonicGust(1.0, 5.0, start=nan), "gust.start"),
    (lambda: inputs.OneMinusCosineGust("1", 10.0), "gust.amplitude"),
    (lambda: inputs.SpeedRamp(inf, 0.01), "ramp.final_speed"),
    (lambda: inputs.SpeedRamp(30.0, inf), "ramp.duration"),
    (lambda: inputs.SpeedRamp(30.0, 0.01, start=nan), "ramp.start"),
    (lambda: inputs.HarmonicPitch(nan, 5.0), "pitch.amplitude_deg"),
    (lambda: inputs.HarmonicPitch(1.0, inf), "pitch.frequency_hz"),
    (lambda: inputs.HarmonicPitch(1.0, 5.0, phase_deg=nan), "pitch.phase_deg"),
    (lambda: inputs.MexicanHatPitch(nan, 1.0, 0.5), "pitch.amplitude_deg"),
    (lambda: inputs.MexicanHatPitch(1.0, nan, 0.5), "pitch.center"),
    (lambda: inputs.MexicanHatPitch(1.0, 1.0, inf), "pitch.width"),
    (lambda: StepInput(1.0, nan), "control.start"),
    (lambda: StepInput(nan), "control.amplitude"),
    (lambda: DoubletInput(1.0, 1.0, start=inf), "control.start"),
])
def test_inputs_of_a_time_history_need_finite_values(build, key):
    refused(key, build)


def test_valid_inputs_are_unchanged():
    g = inputs.OneMinusCosineGust(2.0, 4.0, start=0.1, x0=-0.5)
    assert float(g.vertical(np.array(1.0))) == 0.5 * 2.0 * (1.0 - math.cos(2.0 * math.pi / 4.0))
    assert inputs.Flow(20.0, ramp=inputs.SpeedRamp(30.0, 1.0, start=0.5)).speed(1.0) == 25.0
    assert StepInput(2.0, 0.5).deflection_deg(0.5) == 2.0
    assert inputs.MexicanHatPitch(4.0, 1.0, 0.5).angle(1.0) == math.radians(4.0)


# ---- gust responses ---------------------------------------------------------------------------
def test_tuned_gust_bounds_the_gust_gradient(case):
    from flexwing.analysis.gust_response import tuned_gust

    err = refused("gradients_m", tuned_gust, case, speed=20.0, gradients_m=[1e7])  # was a 78.5 GiB MemoryError
    assert "10000 m" in str(err)
    refused("gradients_m", tuned_gust, case, speed=20.0, gradients_m="abc")


def test_tuned_gust_bounds_the_number_of_time_samples(case):
    from flexwing.analysis.gust_response import MAX_SAMPLES, tuned_gust

    err = refused("gradients_m", tuned_gust, case, speed=20.0, gradients_m=[1.0, 1e-6])  # a tiny gust: tiny steps
    assert f"{MAX_SAMPLES:,}" in str(err) and "at 20 m/s the gradients allowed are" in err.hint
    err = refused("gradients_m", tuned_gust, case, speed=1.0, gradients_m=[1e4])  # slow: a long march
    lo, hi = (float(v) for v in err.hint.split("are ")[1].removesuffix(" m").split(" to "))
    assert 0 < lo < 1 < hi < 1e4


@pytest.mark.parametrize("kwargs, key", [
    (dict(amplitude="1"), "amplitude"),
    (dict(speed="20"), "speed"),
    (dict(speed=None), "speed"),
    (dict(settle_periods="3"), "settle_periods"),
])
def test_tuned_gust_refuses_arguments_that_are_not_numbers(case, kwargs, key):
    from flexwing.analysis.gust_response import tuned_gust

    refused(key, tuned_gust, case, **({"speed": 20.0, "gradients_m": [1.0]} | kwargs))


@pytest.mark.parametrize("speed", ["20", None])
def test_gust_response_needs_a_speed(case, speed):
    from flexwing.analysis.gust_response import gust_response

    refused("speed", gust_response, case, speed=speed)
    refused("speed", gust_response, case, speed=speed, turbulence="dryden")


def test_gust_spectrum_refuses_arguments_that_are_not_numbers():
    from flexwing.analysis.gust_response import gust_spectrum

    refused("sigma", gust_spectrum, "dryden", 1.0, speed=20.0, sigma="1", scale=762.0)


# ---- plots ------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def flutter(case):
    from flexwing.analysis.flutter import flutter_sweep

    return flutter_sweep(case, [10.0, 20.0], approach="linear")


@pytest.fixture(scope="module")
def modes(case):
    from flexwing.analysis.modal import solve_modes

    return solve_modes(case, n=4)


@pytest.fixture(scope="module")
def section():
    return run_section("naca0012", HarmonicPitch(10, 8, 0.1, cycles=1), steps_per_cycle=40)


@pytest.mark.parametrize("branches", [[99], [-1], [1.5], "flap 1", 3])
def test_vg_and_root_locus_refuse_a_branch_that_does_not_exist(flutter, branches):
    from flexwing.plot.flutter import plot_root_locus, plot_vg

    refused("branches", plot_vg, flutter, branches=branches)
    refused("branches", plot_root_locus, flutter, branches=branches)


def test_plot_path_needs_a_path_and_quantities(case):
    from flexwing.analysis.static import solve_static
    from flexwing.plot.static import plot_path

    eq = solve_static(case, speed=10.0)
    refused("quantities", plot_path, [eq], quantities=())
    refused("path", plot_path, eq)
    refused("path", plot_path, {"a": [eq], "b": eq})
    refused("path", plot_path, {"a": [eq], "b": []})
    refused("path", plot_path, [object()])


def test_polar_and_section_plots_refuse_bad_arguments(section):
    from flexwing.aero.polar import load_polar
    from flexwing.plot.aero import plot_polar, plot_section_history, plot_section_loops

    p = load_polar("naca0012")
    refused("quantity", plot_polar, p, quantity="cll")
    refused("polar", plot_polar, "naca0012")
    refused("alpha_range_deg", plot_polar, p, alpha_range_deg=(nan, 10.0))
    refused("coefficient", plot_section_loops, section, coefficient="cx")
    refused("coefficient", plot_section_history, section, coefficient="cx")
    refused("result", plot_section_loops, p)


def test_plot_mode_needs_a_finite_amplitude(modes):
    from flexwing.plot.wing3d import plot_mode

    refused("amplitude", plot_mode, modes, 1, amplitude=nan)
    refused("amplitude", plot_mode, modes, 1, amplitude="0.1")


def test_plots_refuse_the_wrong_kind_of_result(modes, section):
    from flexwing.plot.flutter import plot_root_locus, plot_vg
    from flexwing.plot.gust import plot_gust_response, plot_tuned_gust
    from flexwing.plot.history import plot_history
    from flexwing.plot.wing3d import plot_flutter_mode, plot_mode, plot_modes

    refused("result", plot_mode, section, 1)
    refused("result", plot_modes, section)
    refused("result", plot_vg, modes)
    refused("result", plot_root_locus, modes)
    refused("result", plot_flutter_mode, modes)
    refused("hist", plot_history, modes)
    refused("result", plot_gust_response, modes)
    refused("result", plot_tuned_gust, modes)


def test_a_figure_file_must_be_png_svg_or_pdf(tmp_path, flutter, modes, section):
    from flexwing.aero.polar import load_polar
    from flexwing.plot.aero import save_polar_figure, save_section_figure
    from flexwing.plot.common import new_figure, save
    from flexwing.plot.flutter import plot_vg
    from flexwing.plot.wing3d import plot_mode

    bad = tmp_path / "x.xyz"
    err = refused("file", plot_vg, flutter, file=bad)
    assert ".png" in err.hint and ".pdf" in err.hint
    refused("file", plot_mode, modes, 1, file=bad)
    refused("file", save, new_figure(), bad)
    refused("path", save_section_figure, section, bad)
    refused("path", save_polar_figure, load_polar("naca0012"), bad)
    assert not list(tmp_path.iterdir())
    assert save(new_figure(), tmp_path / "ok.PDF") == [tmp_path / "ok.PDF"]


def test_run_section_bounds_its_samples():
    # a step of 1 ns over two cycles asked for 1.3e11 samples (the command line caps its runs the same way)
    from flexwing.analysis.section import MAX_SAMPLES, HarmonicPitch, run_section

    with pytest.raises(InputError) as err:
        run_section("naca0012", HarmonicPitch(10, 8, 0.1, cycles=2), dt=1e-9)
    assert err.value.key == "dt" and f"{MAX_SAMPLES:,}" in str(err.value)
