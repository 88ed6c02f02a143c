"""The Python API checks its arguments as the command line does: a bad value is an InputError that
names the argument, before any work (the analyses, the trim, the modes, the continuation, the
case and result files, the sweep).  Each case here once ran on and returned a wrong or empty
result (an unrefined flutter speed, modes of another wing, an endless refinement loop), or
ended in a traceback from deep inside numpy."""

from __future__ import annotations

import numpy as np
import pytest

import flexwing
from flexwing.analysis.flutter import flutter_sweep
from flexwing.analysis.modal import solve_modes
from flexwing.analysis.periodic import lco_continuation
from flexwing.analysis.static import solve_static, static_path
from flexwing.errors import InputError
from flexwing.io.case_file import case_to_toml, load_case, loads_case, set_case_value, set_case_values
from flexwing.io.results import read_result, write_result


@pytest.fixture(scope="module")
def td():
    return set_case_value(load_case("tang_dowell"), "wing.elements", 6)


@pytest.fixture(scope="module")
def goland():
    return set_case_value(load_case("goland"), "wing.elements", 6)


def _refused(call, key, words=""):
    with pytest.raises(InputError) as err:
        call()
    assert err.value.key == key, str(err.value)
    assert words in str(err.value)


@pytest.mark.parametrize("kwargs, key", [
    ({"tolerance": 0.0}, "tolerance"),  # refining to a zero interval never ended
    ({"tolerance": -1.0}, "tolerance"),
    ({"tolerance": float("nan")}, "tolerance"),  # gave the unrefined midpoint as the flutter speed
    ({"n_modes": 0}, "n_modes"),  # tracked no oscillatory branch: "no flutter"
    ({"n_modes": 2.5}, "n_modes"),
    ({"n_basis": 2}, "n_basis"),  # fewer modes than tracked
    ({"approach": "incremental", "u0": float("nan")}, "u0"),
])
def test_flutter_sweep_options(goland, kwargs, key):
    _refused(lambda: flutter_sweep(goland, [100.0, 150.0, 200.0], **kwargs), key)


@pytest.mark.parametrize("speeds", [[100.0, float("nan"), 200.0], [-200.0, -150.0, -100.0], [100.0], 120.0,
                                    [150.0, 100.0], ["a", "b"]])
def test_flutter_sweep_speeds(goland, speeds):
    _refused(lambda: flutter_sweep(goland, speeds), "speeds")


def test_a_basis_smaller_than_the_damped_modes_is_refused(td):
    # the Tang & Dowell case damps its five lowest modes: a basis of four cannot carry them
    _refused(lambda: flutter_sweep(td, [5.0, 30.0], n_modes=2, n_basis=4), "n_basis", "[damping]")
    assert flutter_sweep(td, [5.0, 30.0], n_modes=2, n_basis=5, refine=False).branches.shape[0] == 2


@pytest.mark.parametrize("speed", [float("nan"), -10.0, float("inf"), [10.0, 20.0], "abc", True])
def test_solve_static_speed(td, speed):
    # NaN or a negative speed switched the air off and reported the wing under gravity as converged
    _refused(lambda: solve_static(td, speed=speed), "speed")


def test_static_path_speeds(td):
    _refused(lambda: static_path(td, 10.0), "speeds")
    _refused(lambda: static_path(td, [10.0, float("nan")]), "speeds")
    _refused(lambda: solve_static(td, initial="x"), "initial")


def test_a_free_aircraft_is_refused_by_the_analyses_about_a_static_equilibrium():
    hale = load_case("hale")
    _refused(lambda: solve_static(hale, speed=25.0), "case", "free aircraft")
    _refused(lambda: flutter_sweep(hale, [20.0, 25.0]), "case", "stability_sweep")


def test_modes_about_another_structure_or_with_bad_counts(td, goland):
    _refused(lambda: solve_modes(td, n=4, about=solve_static(goland, speed=10.0)), "about", "another structure")
    _refused(lambda: solve_modes(td, n=4, undeformed=True, about=solve_static(td)), "undeformed")
    _refused(lambda: solve_modes(td, n=4, about="x"), "about")
    for n in (0, -2, 2.5, "4"):  # 0 and -2 were reported as "the structure carries no mass"
        _refused(lambda: solve_modes(td, n=n), "n")
    assert len(solve_modes(td, n=4, about=solve_static(td)).modes) == 4


def test_trim_and_the_stability_about_it():
    hale = load_case("hale")
    _refused(lambda: flexwing.trim(hale, speed=float("inf")), "speed")
    _refused(lambda: flexwing.trim(hale, rigid=True, rigid_factor=0.0), "rigid_factor")
    _refused(lambda: flexwing.trim(hale, initial="x"), "initial")
    _refused(lambda: flexwing.trim_path(hale, 25.0), "speeds")
    _refused(lambda: flexwing.stability_sweep(hale, [25.0, 20.0]), "speeds")  # flutter_sweep refused it already
    _refused(lambda: flexwing.stability_sweep(hale, [25.0], n_basis=3), "n_basis")


def test_continuation_arguments(td):
    _refused(lambda: lco_continuation(td, speeds=(20.0, 40.0), stop_at="fold"), "stop_at")  # was ('f','o','l','d')
    _refused(lambda: lco_continuation(td, speeds=(20.0, 40.0), stop_at=("perioddoubling",)), "stop_at")
    _refused(lambda: lco_continuation(td, hopf_points=1), "hopf_points")  # was "speeds: ... got []"
    _refused(lambda: lco_continuation(td, speeds=(5.0, 30.0, 60.0)), "speeds")
    _refused(lambda: lco_continuation(td, speeds=30.0), "speeds")
    _refused(lambda: lco_continuation(td, speeds=(20.0, 40.0), max_orbits=2.5), "max_orbits")


def test_case_and_result_files(td, tmp_path):
    _refused(lambda: load_case(None), "path")
    _refused(lambda: load_case(td), "path", "already a Case")
    _refused(lambda: loads_case(5), "text")
    _refused(lambda: read_result(None), "path")
    _refused(lambda: set_case_values(td, 5), "items")
    _refused(lambda: write_result(tmp_path, "", result=solve_static(td)), "name")  # wrote hidden .nc, .csv
    _refused(lambda: write_result(tmp_path, "a/b", result=solve_static(td)), "name")
    # what is accepted: UTF-8 bytes of a case file, and a mapping of keys to values
    assert loads_case(case_to_toml(td).encode()).title == td.title
    changed = set_case_values(td, {"flight.speed": 3.0, "wing.elements": 4})
    assert changed.flight.speed == 3.0 and changed.members[0].elements == 4


def test_a_sweep_takes_its_own_analyses(td):
    _refused(lambda: flexwing.sweep(td, {"store.0.eta": [0.5]}, flexwing.solve_modes), "analysis")


def test_the_functions_the_documentation_lists_are_exported():
    for name in ("trim", "trim_path", "stability_sweep", "bifurcation_sweep", "simulate", "lco_continuation"):
        assert callable(getattr(flexwing, name)), name
        assert name in flexwing.__all__


def test_the_checks_leave_valid_calls_alone(goland):
    # the Goland wing's flutter speed at 6 elements (141.4 m/s), unchanged by the checks
    res = flutter_sweep(goland, [100.0, 150.0, 200.0])
    assert res.flutter_speed == pytest.approx(141.4, abs=0.5)
    assert np.isfinite(res.flutter_speed)


def test_a_free_aircraft_run_continues_from_its_history():
    # the start of a continued run is its state about which the damping is taken: a free aircraft
    # has no static equilibrium to take instead (and refusing one must not stop the run)
    hale = load_case("hale")
    first = flexwing.simulate(hale, t_end=0.04, dt=0.02)
    more = flexwing.simulate(hale, t_end=0.04, dt=0.02, initial=first)
    assert first.converged and more.converged
