"""The strain chart's configurations of a complex-step batch in one compiled call
(flexwing.system.kernels.chart_configuration, reached through Dynamics.configuration) are numpy's
(Dynamics._chart_configuration) bit for bit, signed zeros included: positions, rotations, element
frames and increments.  So the chart matrices of the modes and of every linearisation
(flexwing.system.linear.chart_matrices) are unchanged by it, to the last bit.  Where it does not
serve, or where its first batch in a process disagrees with numpy's, numpy computes."""

from __future__ import annotations

import numpy as np
import pytest

from flexwing import compiled
from flexwing.analysis.static import solve_static
from flexwing.io.case_file import load_case, set_case_value
from flexwing.model import Case, Clamp, Flight, Joint, JointKind, Member, MemberPoint
from flexwing.numerics import H
from flexwing.solvers.integrator import StepState
from flexwing.structure.beam import BeamState, element_frames
from flexwing.system import dynamics as D
from flexwing.system.linear import chart_matrices
from flexwing.system.residual import Residual

from test_static_tangent import SEC, _cantilever, kinked, star

pytest.importorskip("numba")

CASES = {
    "tang_dowell_store": lambda: set_case_value(load_case("tang_dowell_store"), "wing.elements", 20),
    "goland": lambda: load_case("goland"),
    "patil": lambda: load_case("patil"),
    "pazy": lambda: load_case("pazy"),  # point masses with offsets, weight along the span
    "geradin_cardona": lambda: _cantilever(20, (150e3, 40e3, 300e3), (2e4, 5e4, -3e4)),  # large 3-D rotations
    "two members, kinked": kinked,
    "fork": lambda: fork(),  # two branches from one node
}


def fork() -> Case:
    """A member with two more from its tip, each walked from that node, with weight."""
    a = Member("a", ((0.0, 0.0, 0.0), (0.0, 1.0, 0.0)), 6, (SEC,))
    b = Member("b", ((0.0, 1.0, 0.0), (1.0, 1.2, 0.0)), 4, (SEC,))
    c = Member("c", ((0.0, 1.0, 0.0), (-0.3, 2.0, -0.2)), 5, (SEC,))
    joints = tuple(Joint(MemberPoint("a", 1.0), MemberPoint(m, 0.0)) for m in ("b", "c"))
    return Case(members=(a, b, c), joints=joints, clamps=(Clamp(MemberPoint("a", 0.0)),), flight=Flight(gravity=9.81))


def _setup(case: Case, where: str):
    """(Dynamics, StepState, chart coordinates at rest) about the equilibrium, the reference or a
    state near the equilibrium off any symmetry."""
    eq = solve_static(case, speed=0.0)
    residual = Residual(case, eq.beam)
    dyn = D.Dynamics(residual)
    state = eq.state
    if where == "reference":
        state = residual.reference_state()
    elif where == "off":
        rng = np.random.default_rng(3)
        p = state.p + 1e-2 * rng.standard_normal(state.p.shape)
        p /= np.linalg.norm(p, axis=1, keepdims=True)
        state = BeamState(state.x + 1e-3 * rng.standard_normal(state.x.shape), p, state.phi)
    n = residual.n_dof
    zero = np.zeros(n)
    X = np.zeros((dyn.X_shape[0], 0))
    s = StepState(0.0, state.x, state.p, zero, zero, zero, X, X, X, None, state.phi)
    return dyn, s, dyn.chart_coordinates(s, zero)


def _parts(dyn, got):
    state, dq = got
    f = element_frames(dyn.beam, state)
    return {"x": state.x, "p": state.p, "dq": dq, "Lambda_1": f.Lambda_1, "Lambda_m": f.Lambda_m, "psi": f.psi,
            "q_m": f.q_m}


def _assert_same_bits(dyn, fused, ref):
    a, b = _parts(dyn, fused), _parts(dyn, ref)
    for key in a:
        assert D._same_bits(a[key], b[key]), f"{key}: not numpy's bits"
    assert np.count_nonzero(a["dq"].imag) > 0


@pytest.fixture
def checked(monkeypatch):
    """The kernel taken as agreeing (the comparison is the test's)."""
    monkeypatch.setattr(D, "_CHART_AGREES", True)


@pytest.mark.parametrize("name", sorted(CASES))
@pytest.mark.parametrize("where", ["equilibrium", "reference", "off"])
def test_the_chart_directions_are_numpys_configurations_bit_for_bit(checked, name, where):
    """One complex-step member per chart coordinate, as chart_matrices takes them."""
    with compiled.use_compiled(True):
        dyn, s, y0 = _setup(CASES[name](), where)
        y = y0 + 1j * H * np.eye(y0.size)
        fused = dyn._fused_chart(s, y, 0.0)
        assert fused is not None
        _assert_same_bits(dyn, fused, dyn._chart_configuration(s, y, 0.0))


@pytest.mark.parametrize("name", ["geradin_cardona", "fork", "pazy"])
def test_any_direction_without_a_real_rotation_too(checked, name):
    """Directions of any size in every coordinate at once (each rotation then has three components
    and every element turns), and strains of their own in the real part."""
    rng = np.random.default_rng(11)
    with compiled.use_compiled(True):
        dyn, s, y0 = _setup(CASES[name](), "equilibrium")
        n = y0.size
        rot = np.zeros(n, bool)
        rot[: 6 * dyn.F] = np.tile([False, False, False, True, True, True], dyn.F)
        real = y0 + np.where(rot, 0.0, 1e-4 * rng.standard_normal(n))
        y = real + 1j * rng.standard_normal((9, n)) * 10.0 ** rng.uniform(-30, -1, (9, 1))
        fused = dyn._fused_chart(s, y, 0.0)
        assert fused is not None
        _assert_same_bits(dyn, fused, dyn._chart_configuration(s, y, 0.0))


@pytest.mark.parametrize("name", ["tang_dowell_store", "two members, kinked", "fork"])
def test_the_chart_matrices_are_unchanged_by_it(monkeypatch, name):
    """K_y, M_y and T of the modes about the equilibrium, with the kernel and with numpy alone."""
    with compiled.use_compiled(True):
        case = CASES[name]()
        eq = solve_static(case, speed=0.0)
        residual = Residual(case, eq.beam)
        monkeypatch.setattr(D, "_CHART_AGREES", True)
        served = []
        fused_chart = D.Dynamics._fused_chart
        monkeypatch.setattr(D.Dynamics, "_fused_chart", lambda *a: served.append(1) or fused_chart(*a))
        with_kernel = chart_matrices(residual, eq.state)
        assert served
        monkeypatch.setattr(D, "_CHART_AGREES", False)
        with_numpy = chart_matrices(residual, eq.state)
    for a, b in zip(with_kernel, with_numpy):
        assert D._same_bits(a, b)


def test_what_it_does_not_serve_numpy_computes(checked):
    with compiled.use_compiled(True):
        dyn, s, y0 = _setup(CASES["tang_dowell_store"](), "equilibrium")
        y = y0 + 1j * H * np.eye(y0.size)
        # a rotation with a real part: numpy's products with a fused multiply-add would differ
        turned = y.copy()
        turned[:, 4] += 1e-3
        assert dyn._fused_chart(s, turned, 0.0) is None
        assert dyn.configuration(s, turned, 0.0)[1].shape == turned.shape
        assert dyn._fused_chart(s, y[0].copy(), 0.0) is None  # one configuration, not a batch
        assert dyn._fused_chart(s, np.tile(y0, (3, 1)), 0.0) is None  # real numbers
    with compiled.use_compiled(False):
        assert D.Dynamics(dyn.residual)._fused_chart(s, y, 0.0) is None
    # a member walked from its tip (star's third) and a hinge: the kernel chains neither
    with compiled.use_compiled(True):
        dyn, s, y0 = _setup(star(), "reference")
        assert dyn._fused_chart(s, y0 + 1j * H * np.eye(y0.size), 0.0) is None
    a = Member("a", ((0.0, 0.0, 0.0), (0.0, 1.0, 0.0)), 6, (SEC,))
    b = Member("b", ((0.0, 1.0, 0.0), (0.0, 1.5, 0.0)), 3, (SEC,))
    hinged = Case(members=(a, b), joints=(Joint(MemberPoint("a", 1.0), MemberPoint("b", 0.0), kind=JointKind.HINGE,
                                                axis=(1.0, 0.0, 0.0), stiffness=10.0),),
                  clamps=(Clamp(MemberPoint("a", 0.0)),), flight=Flight(gravity=9.81))
    with compiled.use_compiled(True):
        dyn, s, y0 = _setup(hinged, "reference")
        assert dyn._fused_chart(s, y0 + 1j * H * np.eye(y0.size), 0.0) is None


def test_a_kernel_that_disagrees_with_numpy_is_not_used(monkeypatch):
    """The first batch the kernel serves in a process is compared with numpy's: one bit apart, and
    numpy computes that batch and every later one."""
    from flexwing.system import kernels as SK

    monkeypatch.setattr(D, "_CHART_AGREES", None)
    true_kernel = SK.chart_configuration

    def one_bit_off(*args):
        out = true_kernel(*args)
        x = out[1].copy()
        x[0, -1, 2] = np.nextafter(x[0, -1, 2].real, np.inf) + 1j * x[0, -1, 2].imag
        return (out[0], x) + out[2:]

    monkeypatch.setattr(SK, "chart_configuration", one_bit_off)
    with compiled.use_compiled(True):
        dyn, s, y0 = _setup(CASES["goland"](), "equilibrium")
        y = y0 + 1j * H * np.eye(y0.size)
        got = dyn.configuration(s, y, 0.0)
        assert D._CHART_AGREES is False
        ref = dyn._chart_configuration(s, y, 0.0)
        _assert_same_bits(dyn, got, ref)
        assert dyn._fused_chart(s, y, 0.0) is None
