"""The time step's Newton iterations in one compiled call (flexwing.system.kernels.step_newton)
against the integrator's own Python loop, which stays the reference: the same corrections, the
same decisions (one rule, flexwing.solvers.modified_newton.decision, compiled from its one
source), the same LAPACK solve, so the same states, bit for bit, and the same counts.

Why bit for bit: every floating-point operation on the unknowns is the same one in the same
order (the fused residual, LAPACK's getrs on the same factors, z + dz); only the size of a
correction (the convergence test) is summed in another order, which could change a decision only
for a correction within an ulp of the tolerance."""

import math

import numpy as np
import pytest

pytest.importorskip("numba")

from flexwing import compiled  # noqa: E402
from flexwing.io.case_file import load_case, set_case_value  # noqa: E402
from flexwing.solvers import modified_newton as MN  # noqa: E402
from flexwing.solvers.integrator import GeneralisedAlpha, StepFailure  # noqa: E402


def _python_loop(monkeypatch):
    """The integrator without its compiled loop (the fused residual kernel still in use)."""
    monkeypatch.setattr(GeneralisedAlpha, "_compiled_iterations", lambda self, s, z, h: None)


def _run(name="tang_dowell_store", speed=20.0, perturbation=None):
    """The integrator and the start of a run of ``name`` (6 elements), as :func:`simulate` makes them."""
    from flexwing.analysis.transient import _prepare
    from flexwing.solvers.integrator import IntegratorOptions

    case = set_case_value(load_case(name), "wing.elements", 6)
    run = _prepare(case, speed=speed, dt=1e-3, t_end=0.01, model=None, perturbation=perturbation, gusts=None,
                   root_pitch=None, speed_ramp=None, initial=None, gravity=True, aerodynamics=True, damping=True,
                   options=IntegratorOptions())
    return run.integ, run.start


@pytest.mark.parametrize("name", ["tang_dowell_store", "goland"])
def test_time_history_is_the_python_loops_bit_for_bit(name, monkeypatch):
    from flexwing.analysis.transient import simulate

    case = set_case_value(load_case(name), "wing.elements", 8)
    U = 25.0 if name != "goland" else 120.0
    with compiled.use_compiled(True):
        new = simulate(case, speed=U, t_end=0.06, dt=2e-3, perturbation="tip-velocity=0.5")
        with monkeypatch.context() as m:
            _python_loop(m)
            ref = simulate(case, speed=U, t_end=0.06, dt=2e-3, perturbation="tip-velocity=0.5")
    assert new.converged and ref.converged
    for k in ("positions", "rotations", "velocities", "aero_states", "cl", "cd", "cm", "alpha", "root_loads",
              "iterations"):
        assert np.array_equal(getattr(ref, k), getattr(new, k)), k
    assert ref.statistics == new.statistics


def test_the_loop_is_taken_and_counts_alike():
    """The compiled loop serves a plain step of the fused system, and counts its iterations."""
    with compiled.use_compiled(True):
        integ, s = _run(perturbation="tip-velocity=0.1")
        z = integ.predictor(s, 1e-3)
        integ.tangent = integ._jacobian(s, z, 1e-3)
        assert integ._compiled_iterations(s, z, 1e-3) is not None
        before = integ.stats.iterations
        _, _, it = integ.try_step_from(s, 1e-3, z)
        assert it >= 1 and integ.stats.iterations - before == it


@pytest.mark.parametrize("use", [True, False])
def test_nan_in_the_residual_fails_the_step_on_both_loops(use, monkeypatch):
    with compiled.use_compiled(True):
        integ, s = _run()
        if not use:
            _python_loop(monkeypatch)
        z = integ.predictor(s, 1e-3)
        integ.tangent = integ._jacobian(s, z, 1e-3)
        z[0] = np.nan
        with pytest.raises(StepFailure, match="NaN or Inf in the residual"):
            integ.try_step_from(s, 1e-3, z)


def test_lu_solve_is_scipys_lu_solve_bit_for_bit():
    """LAPACK's getrs called from compiled code on scipy's factors gives scipy's solution."""
    import scipy.linalg as sla

    from flexwing.system.kernels import lu_solve

    rng = np.random.default_rng(3)
    for n in (1, 7, 200):
        J = rng.standard_normal((n, n)) + n * np.eye(n)
        b = rng.standard_normal(n)
        lu, piv = sla.lu_factor(J, check_finite=False)
        x, info = lu_solve(lu, (piv + 1).astype(np.int32), b)
        assert info == 0
        assert np.array_equal(x, sla.lu_solve((lu, piv), b, check_finite=False))
        assert np.allclose(J @ x, b, rtol=1e-10, atol=1e-12 * n)


def test_decision_rule():
    """The rule of docs/time-marching.md's modified Newton, case by case, and its compiled twin."""
    from flexwing.system.kernels import _decision

    tol = 1e-8
    cases = [
        ((5e-9, -1.0, 1, True), MN.CONVERGED),  # below the tolerance
        ((1e-7, 1e-5, 2, True), MN.CONVERGED),  # rate 0.01: error left 1e-9
        ((5e-8, 6e-8, 2, False), MN.CONVERGED),  # stalled at 5 tolerances (the round-off floor)
        ((1e-5, -1.0, 1, True), MN.ITERATE),  # no rate yet
        ((1e-5, 1e-4, 2, True), MN.ITERATE),  # contracting fast enough
        ((8e-5, 1e-4, 2, False), MN.NEW_TANGENT),  # stalled (rate 0.8), tangent of an earlier step
        ((8e-5, 1e-4, 3, True), MN.CUT),  # stalled with a tangent of this step, three tries
        ((8e-5, 1e-4, 2, True), MN.NEW_TANGENT),  # stalled, this step's tangent, two tries
        ((1e-5, 4e-5, 4, True), MN.NEW_TANGENT),  # rate 1/4 after four tries: > 2 more needed
        ((1e-6, 1e-4, 4, True), MN.ITERATE),  # rate 0.01 after four tries: one more
    ]
    for (e, e_prev, tries, fresh), want in cases:
        assert MN.decision(e, e_prev, tries, fresh, tol, 4) == want, (e, e_prev, tries, fresh)
        assert _decision(e, e_prev, tries, fresh, tol, 4) == want
    assert math.log(tol / 1e-5) / math.log(0.25) > 2.0  # (the case of four tries above)
