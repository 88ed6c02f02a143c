"""The compiled kernels (numba) against the numpy reference implementation, to round-off.

Both paths evaluate the same residual: beam element frames, strains and internal forces, the
lumped inertia, gravity, the strip kinematics and loads, and the Wagner and Risø models with
their polars.  They are compared on every shipped case at a random state far from the
reference (large rotations, rates, lag states off their steady values), with complex-step
batches (the exact tangents), and through whole analyses: a static solve, modes and a short
time history.  Tolerances: the two paths add the same terms in a different order, so they agree
to a few ulps of the largest term of each quantity (1e-13 relative); through an analysis the
iterative solvers keep the difference at their own tolerance's round-off floor.
"""

import numpy as np
import pytest

pytest.importorskip("numba")

from flexwing import compiled  # noqa: E402
from flexwing.aero.strips import make_aero_model  # noqa: E402
from flexwing.io.case_file import load_case, shipped_cases  # noqa: E402
from flexwing.structure.beam import BeamState  # noqa: E402
from flexwing.system.residual import Residual  # noqa: E402

CASES = sorted(shipped_cases())


def _residual(name, speed=25.0):
    case = load_case(name)
    model, _ = make_aero_model(case)
    return Residual(case, speed=speed, model=model)


def _random(res, rng, amp=0.2):
    d = amp * rng.standard_normal(res.n_dof)
    state = res.update(res.reference_state(), d)
    v = rng.standard_normal(res.n_dof)
    vd = 10.0 * rng.standard_normal(res.n_dof)
    X = res.steady_states(state) * (1.0 + 0.1 * rng.standard_normal(res.X_shape)) if res.n_states else None
    return state, v, vd, X


def _both(fn):
    with compiled.use_compiled(False):
        ref = fn()
    with compiled.use_compiled(True):
        new = fn()
    return ref, new


def _close(a, b, rtol=1e-13):
    a, b = np.asarray(a), np.asarray(b)
    scale = max(np.abs(a).max(initial=0.0), 1e-300)
    assert np.abs(a - b).max(initial=0.0) <= rtol * scale


@pytest.mark.parametrize("name", CASES)
def test_residual_at_rest_and_moving(name):
    rng = np.random.default_rng(3)
    res = _residual(name)
    state, v, vd, X = _random(res, rng)
    fresh = lambda: BeamState(state.x.copy(), state.p.copy(), state.phi)  # noqa: E731 (no shared memo)
    (R0, _, e0), (R1, _, e1) = _both(lambda: res.evaluate(fresh(), diagnostics=True))
    _close(R0, R1)
    _close(e0["cl"], e1["cl"])
    (R0, X0, _), (R1, X1, _) = _both(lambda: res.evaluate(fresh(), v, vd, X, np.zeros_like(X) if X is not None else None))
    _close(R0, R1)
    _close(X0, X1)


@pytest.mark.parametrize("name", CASES)
def test_complex_step_tangents(name):
    rng = np.random.default_rng(4)
    res = _residual(name)
    state, *_ = _random(res, rng)
    K0, K1 = _both(lambda: res.static_jacobian(BeamState(state.x.copy(), state.p.copy(), state.phi)).toarray())
    _close(K0, K1, 1e-12)
    from flexwing.system.linear import linearise

    L0, L1 = _both(lambda: linearise(res, BeamState(state.x.copy(), state.p.copy(), state.phi)))
    _close(L0.A, L1.A, 1e-12)


def test_models_off_their_steady_states():
    """Risø and Wagner, each method alone, real and complex, against the numpy models."""
    from flexwing.aero.models import StripInput, make_model

    rng = np.random.default_rng(5)
    n = 200
    a = np.radians(rng.uniform(-40.0, 60.0, n))
    inp = StripInput(U=rng.uniform(5, 40, n), b=np.full(n, 0.25), alpha_34=a, theta_dot=rng.uniform(-3, 3, n),
                     theta_geo=a + 0.01)
    cinp = StripInput(U=inp.U + 1e-30j, b=inp.b, alpha_34=a + 1e-30j * rng.standard_normal(n),
                      theta_dot=inp.theta_dot, theta_geo=inp.theta_geo)
    for name, airfoil in (("riso", "naca6315"), ("riso", "naca0012"), ("wagner", "naca0012"),
                          ("wagner", "flat_plate"), ("steady", "naca6315"), ("quasi-steady", "naca0012")):
        model = make_model(name, airfoil)
        for i in (inp, cinp):
            x0, x1 = _both(lambda: model.steady_state(i))
            _close(x0, x1)
            x = x0 * (1.0 + 0.2 * rng.standard_normal(x0.shape)) if model.n_states else x0
            if model.n_states == 4:
                x[:, 3] = rng.uniform(-0.01, 1.0, n)  # the regularised sqrt below 1e-6 too
            if model.n_states:
                _close(*_both(lambda: model.state_derivative(x, i)))
            for c0, c1 in zip(*_both(lambda: model.coefficients(x, i))):
                _close(c0, c1)
                _close(np.imag(c0), np.imag(c1), 1e-12)


def test_analyses_agree():
    """A static solve, modes about it and 50 steps of time marching of the store case."""
    from flexwing.analysis.modal import solve_modes
    from flexwing.analysis.static import solve_static
    from flexwing.analysis.transient import simulate

    case = load_case("tang_dowell_store")

    def run():
        eq = solve_static(case, speed=20.0)
        m = solve_modes(case, n=6, about=eq)
        h = simulate(case, speed=25.0, t_end=0.05, dt=1e-3, perturbation="tip-velocity=0.1")
        return eq.state.x, m.frequencies_hz, h.positions, h.aero_states

    for a, b in zip(*_both(run)):
        _close(a, b, 1e-10)


def test_switch():
    with compiled.use_compiled(False):
        assert compiled.kernels("structure") is None
    with compiled.use_compiled(True):
        assert compiled.kernels("aero") is not None


def test_result_files_record_the_kernels(tmp_path, monkeypatch):
    """A result file's ``kernels`` attribute names the code that computed it."""
    from flexwing.analysis.static import solve_static
    from flexwing.io.results import result_to_dataset

    case = load_case("tang_dowell_store")
    for flag, expect in ((False, "numpy"), (True, "numba ")):
        monkeypatch.setattr(compiled, "_used", set())
        with compiled.use_compiled(flag):
            r = solve_static(case, speed=10.0)
            kinds = result_to_dataset(r, case=case).attrs["kernels"]
        assert kinds.startswith(expect) and ("and" not in kinds), kinds
    with compiled.use_compiled(False):
        solve_static(case, speed=10.0)
    assert compiled.provenance().startswith("numpy and numba ")


@pytest.mark.parametrize("name", ["tang_dowell_store", "goland"])
def test_fused_step_is_the_step_residual(name):
    """The integrator's residual of a step by the fused kernel against the numpy path."""
    from flexwing.solvers.integrator import GeneralisedAlpha
    from flexwing.system.dynamics import Dynamics
    from flexwing.solvers.integrator import StepState

    rng = np.random.default_rng(6)
    res = _residual(name, speed=20.0)
    state, v, vd, X = _random(res, rng, amp=0.05)
    dyn = Dynamics(res)
    integ = GeneralisedAlpha(dyn)
    Xs = X if X is not None else np.zeros(res.X_shape)
    s = StepState(0.0, state.x, state.p, v, vd, vd.copy(), Xs, 0.1 * Xs, 0.1 * Xs, None, state.phi)
    z = integ.predictor(s, 1e-3)
    z = z + 1e-4 * rng.standard_normal(z.shape)
    (r0, d0), (r1, d1) = _both(lambda: integ.residual(s, z, 1e-3, diagnostics=True))
    with compiled.use_compiled(True):
        assert dyn.fused_step(s, z, 1e-3, np.array([0.3, 0.6, 0.1, 0.5])) is not None
    _close(r0, r1, 1e-12)
    for k in ("root_load", "cl", "cd", "cm", "alpha"):
        _close(d0[k], d1[k], 1e-12)
    a0, a1 = _both(lambda: integ._accept(s, z, 1e-3))
    for f in ("x", "p", "v", "vdot", "a", "X", "Xdot", "b"):
        _close(getattr(a0, f), getattr(a1, f), 1e-12)


def test_strip_kinematics_in_a_gust_batched():
    """Strip kinematics with a gust field over a complex-step batch of states."""
    rng = np.random.default_rng(7)
    res = _residual("tang_dowell_naca0012")
    state, v, vd, X = _random(res, rng)
    d = 1e-30j * rng.standard_normal((5, res.n_dof))
    moved = res.perturbed(state, d)
    v_n, _ = res.nodal_rates(moved, np.broadcast_to(v, d.shape), np.broadcast_to(vd, d.shape), 0.0)

    def gust(pos):
        out = np.zeros(pos.shape, dtype=complex)
        out[..., 2] = 0.5 * np.sin(pos[..., 0] + 2.0 * pos[..., 1])
        return out

    def run():
        s = BeamState(moved.x.copy(), moved.p.copy(), moved.phi)
        k = res.strips.kinematics(s, v_n[..., :3], v_n[..., 3:], gust)
        return k.inp.alpha_34, k.inp.U, k.l, k.q

    for a, b in zip(*_both(run)):
        _close(a, b)
        _close(np.imag(a), np.imag(b), 1e-12)


def test_a_long_job_compiles_the_kernels_first_only_when_the_cache_is_cold(monkeypatch):
    # compile_now: under auto, numba present, nothing decided and a cold cache -> compile (here a stub)
    from flexwing import compiled

    done = []
    monkeypatch.setattr(compiled, "_run_warm_up", lambda: done.append(1))
    monkeypatch.setattr(compiled, "_enabled", None)
    monkeypatch.delenv(compiled.DECIDED, raising=False)
    monkeypatch.delenv("FLEXWING_NO_WARM_UP", raising=False)
    monkeypatch.setenv("FLEXWING_KERNELS", "auto")
    monkeypatch.setattr(compiled, "warm", lambda: False)
    assert compiled.compile_now() and done == [1]
    monkeypatch.setattr(compiled, "warm", lambda: True)  # warm cache: nothing to do
    assert not compiled.compile_now()
    monkeypatch.setattr(compiled, "warm", lambda: False)
    monkeypatch.setenv("FLEXWING_KERNELS", "numpy")  # the reference asked for
    assert not compiled.compile_now()
    monkeypatch.setenv("FLEXWING_KERNELS", "auto")
    monkeypatch.setenv(compiled.DECIDED, "numpy")  # a parent process decided
    assert not compiled.compile_now()
    assert done == [1]
