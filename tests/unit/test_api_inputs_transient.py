"""Bad input to ``flexwing.simulate`` (and ``IntegratorOptions``) is an InputError that names the
argument, before any work: a history or trim of another structure or speed, a root pitch on a
free aircraft, a step longer than the run, wrong shapes, wrong types."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import flexwing
from flexwing.analysis.trim import trim
from flexwing.analysis.excitation import Perturbation
from flexwing.analysis.transient import InitialCondition
from flexwing.errors import InputError
from flexwing.io.case_file import load_case, set_case_value
from flexwing.solvers.integrator import IntegratorOptions
from flexwing.structure.beam import BeamState
from flexwing.structure.mesh import build_beam
from flexwing.system.controls import StepInput
from flexwing.system.inputs import HarmonicPitch, OneMinusCosineGust, SpeedRamp

RUN = dict(speed=10.0, t_end=0.02, dt=0.01)


def E(name, n=6):
    return set_case_value(load_case(name), "wing.elements", n)


def _hale():
    h = load_case("hale")
    h = set_case_value(h, "member.right_wing.elements", 4)
    return set_case_value(h, "member.left_wing.elements", 4)


@pytest.fixture(scope="module")
def wing():
    return E("tang_dowell")


@pytest.fixture(scope="module")
def hale():
    return _hale()


@pytest.fixture(scope="module")
def hale_trim(hale):
    t = trim(hale, speed=25.0)
    assert t.converged
    return t


def _refused(key, **kw):
    case = kw.pop("case")
    with pytest.raises(InputError) as err:
        flexwing.simulate(case, **kw)
    assert err.value.key == key, err.value
    return err.value


# ---- 1. a history of another structure ---------------------------------------------------------
@pytest.fixture(scope="module")
def history8():
    return flexwing.simulate(E("tang_dowell", 8), **RUN)


def test_history_of_another_mesh_is_refused(wing, history8):
    e = _refused("initial", case=wing, initial=history8, **RUN)
    assert "9 nodes" in str(e) and "7 nodes" in str(e)


def test_history_without_its_beam_is_checked_by_its_final_state(wing, history8):
    loaded = dataclasses.replace(history8, beam=None)  # as load_history gives it
    e = _refused("initial", case=wing, initial=loaded, **RUN)
    assert "(9, 3)" in str(e) and "(7, 3)" in str(e)


def test_history_with_a_nan_final_state_is_refused(history8):
    fs = history8.final_state
    x = fs.x.copy()
    x[3, 2] = np.nan
    bad = dataclasses.replace(history8, final_state=dataclasses.replace(fs, x=x))
    e = _refused("initial", case=E("tang_dowell", 8), initial=bad, **RUN)
    assert "NaN" in str(e)


def test_history_of_the_same_structure_still_continues(history8):
    h = flexwing.simulate(E("tang_dowell", 8), speed=12.0, t_end=0.02, dt=0.01, initial=history8)
    assert h.converged


# ---- 2. a trim that did not converge, at another speed, of another aircraft --------------------
def test_trim_that_did_not_converge_is_refused(hale, hale_trim):
    bad = dataclasses.replace(hale_trim, converged=False, message="Newton did not converge")
    e = _refused("trim", case=hale, speed=25.0, t_end=0.04, dt=0.02, trim=bad)
    assert "did not converge" in str(e)


def test_trim_at_another_speed_is_refused(hale, hale_trim):
    e = _refused("trim", case=hale, speed=20.0, t_end=0.04, dt=0.02, trim=hale_trim)
    assert "25" in str(e) and "20" in str(e)


def test_trim_of_another_aircraft_is_refused(hale):
    other = trim(load_case("helios"), speed=12.0)
    e = _refused("trim", case=hale, speed=12.0, t_end=0.04, dt=0.02, trim=other)
    assert "another aircraft" in str(e)


def test_rigid_trim_and_trim_of_a_clamped_wing_are_refused(hale, hale_trim, wing):
    rigid = dataclasses.replace(hale_trim, rigid=True)
    _refused("trim", case=hale, speed=25.0, t_end=0.04, dt=0.02, trim=rigid)
    _refused("trim", case=wing, speed=25.0, t_end=0.04, dt=0.02, trim=hale_trim)
    _refused("trim", case=hale, speed=25.0, t_end=0.04, dt=0.02, trim={"alpha_deg": 2.0})


def test_a_pull_up_trim_is_refused_as_the_start_of_a_run(hale, hale_trim):
    # a steady pull-up turns at its pitch rate: a run from its state at rest would start out of it
    pull = dataclasses.replace(hale_trim, load_factor=1.5, pitch_rate=0.2)
    err = _refused("trim", case=hale, speed=25.0, t_end=0.04, dt=0.02, trim=pull)
    assert "pull-up" in str(err)


def test_trim_of_a_reloaded_case_at_the_speed_to_round_off_is_used(hale_trim):
    h = flexwing.simulate(_hale(), speed=25.0 * (1 + 1e-12), t_end=0.04, dt=0.02, trim=hale_trim)
    assert h.converged


# ---- 3. a root pitch on a free aircraft ---------------------------------------------------------
def test_root_pitch_of_a_free_aircraft_is_refused(hale):
    _refused("root_pitch", case=hale, speed=25.0, t_end=0.1, dt=0.02, root_pitch=HarmonicPitch(10, 5))


# ---- 4. a step longer than the run --------------------------------------------------------------
def test_step_longer_than_the_run_is_refused(wing):
    e = _refused("dt", case=wing, speed=20.0, t_end=0.05, dt=1.0)
    assert "longer than t_end" in str(e)


# ---- 5. integration options and record_every ----------------------------------------------------
@pytest.mark.parametrize("key, value", [
    ("tolerance", math.inf), ("tolerance", math.nan), ("tolerance", "1e-8"), ("tolerance", 0.0),
    ("max_iterations", 2.5), ("max_iterations", 0), ("max_iterations", True), ("refresh_after", 1.5),
    ("max_cutbacks", -1), ("max_cutbacks", 2.0), ("rho_inf", "0.9"),
])
def test_bad_integrator_options_are_refused(key, value):
    with pytest.raises(InputError) as err:
        IntegratorOptions(**{key: value})
    assert err.value.key == key


def test_integer_integrator_options_of_numpy_are_accepted():
    assert IntegratorOptions(max_iterations=np.int64(30), tolerance=np.float64(1e-10)).max_iterations == 30


@pytest.mark.parametrize("value", [math.nan, 2.5, 0, True, "2"])
def test_bad_record_every_is_refused(wing, value):
    _refused("record_every", case=wing, record_every=value, **RUN)


# ---- 6. an InitialCondition of the wrong shape or not finite ------------------------------------
def _ic_cases(wing):
    ref = BeamState.reference(build_beam(wing))
    nan = ref.x.copy()
    nan[2, 1] = np.nan
    return {
        "x": InitialCondition(BeamState(ref.x[:3], ref.p, ref.phi)),
        "p": InitialCondition(BeamState(ref.x, ref.p[:, :3], ref.phi)),
        "phi": InitialCondition(BeamState(ref.x, ref.p, np.zeros(2))),
        "velocity": InitialCondition(ref, velocity=np.zeros((2, 6))),
        "nan velocity": InitialCondition(ref, velocity=np.full((ref.x.shape[0], 6), np.nan)),
        "aero_states": InitialCondition(ref, aero_states=np.zeros((2, 3))),
        "nan aero_states": InitialCondition(ref, aero_states=np.full((6, 4), np.nan)),
        "nan x": InitialCondition(BeamState(nan, ref.p, ref.phi)),
        "not unit p": InitialCondition(BeamState(ref.x, 2.0 * ref.p, ref.phi)),  # ran with stretched rotations
        "not a state": InitialCondition((ref.x, ref.p)),
    }


@pytest.mark.parametrize("which", ["x", "p", "phi", "velocity", "nan velocity", "aero_states", "nan aero_states",
                                   "nan x", "not unit p", "not a state"])
def test_bad_initial_condition_is_refused(wing, which):
    _refused("initial", case=wing, initial=_ic_cases(wing)[which], **RUN)


# ---- 7. control inputs as objects or text, checked before the trim ------------------------------
def test_control_text_is_read_like_the_command_line(hale, hale_trim):
    kw = dict(speed=25.0, t_end=0.04, dt=0.02, trim=hale_trim)
    a = flexwing.simulate(hale, controls={"elevator": "step:1"}, **kw)
    b = flexwing.simulate(hale, controls={"elevator": StepInput(1.0)}, **kw)
    assert a.converged and np.array_equal(a.positions, b.positions)


@pytest.mark.parametrize("controls", [{"elevator": 1.0}, {"elevator": "step:99"}, {"elevator": "wiggle:1"},
                                      {"flap": "step:1"}, "elevator=step:1", {1: "step:1"}])
def test_bad_controls_are_refused_before_the_trim(hale, monkeypatch, controls):
    import flexwing.analysis.trim as trim_module

    def no_trim(*a, **k):
        raise AssertionError("the trim was solved before the controls were checked")

    monkeypatch.setattr(trim_module, "trim", no_trim)
    _refused("controls", case=hale, speed=25.0, t_end=0.04, dt=0.02, controls=controls)


# ---- 8. controls on a case without [[control]] tables -------------------------------------------
def test_controls_without_control_tables_say_so(wing):
    e = _refused("--control", case=wing, speed=20.0, t_end=0.02, dt=0.01, controls={"elevator": StepInput(1.0)})
    assert "no [[control]]" in str(e) and "need air" not in str(e)


def test_controls_without_air_still_say_they_need_air(hale):
    e = _refused("--control", case=hale, speed=0.0, t_end=0.02, dt=0.01, controls={"elevator": StepInput(1.0)})
    assert "need air" in str(e)


# ---- 9. arguments of the wrong type -------------------------------------------------------------
@pytest.mark.parametrize("key, value", [
    ("speed", [20.0]), ("t_end", "0.05"), ("dt", [1e-3]), ("dt", "1e-3"), ("perturbation", 5),
    ("perturbation", [Perturbation("tip-velocity", 0.1), 2]),
    ("gusts", "1-cos"), ("gusts", {"amplitude": 1.0, "length": 5.0}), ("root_pitch", 2.0),
    ("speed_ramp", (30, 0.01)), ("options", {"tolerance": 1e-6}), ("options", {}),
])
def test_arguments_of_the_wrong_type_are_refused(wing, key, value):
    kw = dict(RUN, **{key: value})
    e = _refused(key, case=wing, **kw)
    assert "expected" in str(e) or "must be a number" in str(e)


def test_arguments_of_the_right_type_still_run(wing):
    h = flexwing.simulate(wing, speed=20.0, t_end=0.02, dt=0.01, perturbation="tip-velocity=0.1",
                          gusts=[OneMinusCosineGust(1.0, 5.0)], speed_ramp=SpeedRamp(21.0, 0.01),
                          options=IntegratorOptions(), record_every=np.int64(1))
    assert h.converged and len(h.t) == 3
