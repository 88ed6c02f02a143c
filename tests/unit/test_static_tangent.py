"""The structure's tangent at rest in one compiled call (flexwing.system.kernels.static_tangent) is the
coloured complex-step tangent (flexwing.numerics.cs_jacobian through the compiled kernels) bit for
bit, wherever it serves the residual; elsewhere the coloured tangent is taken as before.  The same
for the residual at rest itself (flexwing.system.kernels.static_forces against Residual.evaluate)."""

from __future__ import annotations

import numpy as np
import pytest

from flexwing import compiled
from flexwing.analysis.static import solve_static, static_residual
from flexwing.io.case_file import load_case, set_case_value, set_case_values
from flexwing.model import Case, Clamp, Flight, Joint, Member, MemberPoint, PointLoad, Section
from flexwing.numerics import cs_jacobian
from flexwing.system.residual import Residual
from flexwing.system.sparsity import structural_pattern

from factories import beam_case, tip_load

pytest.importorskip("numba")

SEC = Section(chord=0.1, EA=693.0e6, GA_chord=231.0e6, GA_flap=231.0e6, GJ=1.0e6, EI_flap=1.0e6, EI_lag=1.0e6,
              mass=1.0, inertia_twist=1.0)


def geradin_cardona() -> Case:
    """The cantilever of Geradin & Cardona (L = 10 m, 600 kN at the tip, dead): a large rotation."""
    return beam_case(n=12, L=10.0, loads=[tip_load(force=(0.0, 0.0, 600e3))], EI=1.0e6, GJ=1.0e6, EI_lag=1.0e6,
                     EA=693.0e6, GA_chord=231.0e6, GA_flap=231.0e6, mass=1.0, inertia_twist=1.0)


def frame_with_weight() -> Case:
    """Two members at a right angle, the second one running back towards the clamp's side (its
    elements numbered from its own root), with weight, a store and a dead load."""
    a = Member("a", ((0.0, 0.0, 0.0), (0.0, 1.0, 0.0)), 5, (SEC,))
    b = Member("b", ((1.0, 1.0, 0.2), (0.0, 1.0, 0.0)), 4, (SEC,))
    load = PointLoad(eta=0.0, member="b", force=(0.0, 0.0, -3e4))
    return Case(members=(a, b), joints=(Joint(MemberPoint("a", 1.0), MemberPoint("b", 1.0)),),
                clamps=(Clamp(MemberPoint("a", 0.0)),), loads=(load,), flight=Flight(gravity=9.81))


def star() -> Case:
    """Three members meeting at one node (four elements end there), with weight and a dead load."""
    a = Member("a", ((0.0, 0.0, 0.0), (0.0, 1.0, 0.0)), 4, (SEC,))
    b = Member("b", ((0.0, 1.0, 0.0), (1.0, 1.0, 0.0)), 3, (SEC,))
    c = Member("c", ((-1.0, 1.2, 0.3), (0.0, 1.0, 0.0)), 3, (SEC,))
    d = Member("d", ((0.0, 1.0, 0.0), (0.0, 2.0, -0.2)), 3, (SEC,))
    joints = tuple(Joint(MemberPoint("a", 1.0), MemberPoint(m, eta)) for m, eta in (("b", 0.0), ("c", 1.0), ("d", 0.0)))
    load = PointLoad(eta=1.0, member="d", force=(0.0, 2e4, -3e4))
    return Case(members=(a, b, c, d), joints=joints, clamps=(Clamp(MemberPoint("a", 0.0)),), loads=(load,),
                flight=Flight(gravity=9.81))


def pazy_tip_loss() -> Case:
    """The Pazy wing with strip theory and the exponential tip loss (a tabulated NACA 0018)."""
    return set_case_values(load_case("pazy"), [("aero.induced", "none"), ("aero.tip_loss", "exponential"),
                                               ("aero.tip_loss_tau", 6.3)])


def pazy_strips() -> Case:
    return set_case_value(load_case("pazy"), "aero.induced", "none")


AIR = {  # case, speed (m/s): strips with a tabulated static polar
    "tang_dowell_store": (lambda: load_case("tang_dowell_store"), 20.0),
    "tang_dowell_naca0012": (lambda: load_case("tang_dowell_naca0012"), 30.0),
    "pazy, strip theory": (pazy_strips, 40.0),
}

CASES = {
    "star": star,
    "tang_dowell_store": lambda: load_case("tang_dowell_store"),  # weight, a tip store, root angle
    "pazy": lambda: load_case("pazy"),  # point masses with offsets, weight along the span, couplings
    "geradin_cardona": geradin_cardona,
    "frame": frame_with_weight,
}


def _assert_same(fused, ref):
    """The same sparse matrix, bit for bit: pattern and values."""
    assert fused is not None
    np.testing.assert_array_equal(fused.indptr, ref.indptr)
    np.testing.assert_array_equal(fused.indices, ref.indices)
    np.testing.assert_array_equal(fused.data, ref.data)
    assert np.count_nonzero(fused.data) > 0


def _coloured(residual: Residual, state, lam):
    def fun(D):
        return residual.evaluate(residual.perturbed(state, D), load_factor=lam)[0]

    return cs_jacobian(fun, structural_pattern(residual.topology), batched=True)


@pytest.mark.parametrize("name", sorted(CASES))
@pytest.mark.parametrize("where", ["reference", "equilibrium"])
def test_the_fused_tangent_is_the_coloured_one_bit_for_bit(name, where):
    case = CASES[name]()
    with compiled.use_compiled(True):
        residual = static_residual(case, speed=0.0)
        state = residual.reference_state()
        if where == "equilibrium":
            eq = solve_static(case, speed=0.0)
            assert eq.converged
            state = eq.state
        for lam in (1.0, 0.37):
            _assert_same(residual._fused_static_tangent(state, lam, structural_pattern(residual.topology)),
                         _coloured(residual, state, lam))


@pytest.mark.parametrize("name", sorted(AIR))
def test_with_the_strips_in_the_air_too(name):
    make, speed = AIR[name]
    case = make()
    with compiled.use_compiled(True):
        residual = static_residual(case, speed=speed)
        eq = solve_static(case, speed=speed)
        assert eq.converged and residual.strips is not None
        for state in (residual.reference_state(), eq.state):
            for lam in (1.0, 0.37):
                fused = residual._fused_static_tangent(state, lam, structural_pattern(residual.topology))
                _assert_same(fused, _coloured(residual, state, lam))
        # the air is in it: the same tangent without the strips differs
        bare = static_residual(case, speed=0.0)._fused_static_tangent(eq.state, 1.0, structural_pattern(residual.topology))
        assert np.max(np.abs(fused.toarray() - bare.toarray())) > 0.0


@pytest.mark.parametrize("fused_call", ["_fused_static_tangent", "_fused_static_forces"])
@pytest.mark.parametrize("speed", [0.0, 30.0])
def test_a_static_solve_is_the_same_with_and_without_the_fused_kernels(monkeypatch, speed, fused_call):
    """Newton's Python loop with and without each fused kernel (the loop in one call is left out
    here: it is compared with the Python loop below)."""
    case = set_case_value(load_case("tang_dowell_store"), "wing.elements", 20)
    monkeypatch.setattr(Residual, "fused_newton", lambda self, *a: None)
    with compiled.use_compiled(True):
        fused = solve_static(case, speed=speed)
        monkeypatch.setattr(Residual, fused_call, lambda self, *a: None)
        plain = solve_static(case, speed=speed)
    assert fused.converged and fused.iterations == plain.iterations
    np.testing.assert_array_equal(fused.state.x, plain.state.x)
    np.testing.assert_array_equal(fused.state.p, plain.state.p)


def _cantilever(n: int, force, moment=(0.0, 0.0, 0.0)) -> Case:
    return beam_case(n=n, L=10.0, loads=[tip_load(force=force, moment=moment)], EI=1.0e6, GJ=1.0e6, EI_lag=1.0e6,
                     EA=693.0e6, GA_chord=231.0e6, GA_flap=231.0e6, mass=1.0, inertia_twist=1.0)


def kinked() -> Case:
    """Two members joined end to end at an angle (20 elements: a banded tangent), weight and a
    three-dimensional tip load."""
    a = Member("a", ((0.0, 0.0, 0.0), (0.0, 1.0, 0.0)), 12, (SEC,))
    b = Member("b", ((0.0, 1.0, 0.0), (0.4, 1.8, 0.2)), 8, (SEC,))
    load = PointLoad(eta=1.0, member="b", force=(1e5, 0.0, -3e5), moment=(0.0, 2e4, 0.0))
    return Case(members=(a, b), joints=(Joint(MemberPoint("a", 1.0), MemberPoint("b", 0.0)),),
                clamps=(Clamp(MemberPoint("a", 0.0)),), loads=(load,), flight=Flight(gravity=9.81))


def _stopped(case: Case) -> Case:
    """Three iterations allowed and no load stepping: Newton stops short."""
    from dataclasses import replace

    return replace(case, solver=replace(case.solver, max_iterations=3, adaptive=False))


NEWTON = {  # case, speed (m/s); 20 elements or more: a banded tangent (smaller ones go to SuperLU)
    "geradin_cardona, 20 el.": (lambda: _cantilever(20, (0.0, 0.0, 600e3)), 0.0),
    # rotations about every axis, load steps cut back: every operation of the update matters
    "geradin_cardona, 3-D tip force and moment": (lambda: _cantilever(20, (150e3, 40e3, 300e3), (2e4, 5e4, -3e4)),
                                                  0.0),
    "geradin_cardona, stopped short": (lambda: _stopped(_cantilever(20, (0.0, 0.0, 600e3))), 0.0),
    "two members, kinked": (kinked, 0.0),
    "tang_dowell_store at rest": (lambda: set_case_value(load_case("tang_dowell_store"), "wing.elements", 20), 0.0),
    "tang_dowell_store at 30 m/s": (lambda: set_case_value(load_case("tang_dowell_store"), "wing.elements", 20),
                                    30.0),
    "tang_dowell_naca0012 at 30 m/s, 2.2 deg": (lambda: set_case_value(load_case("tang_dowell_naca0012"),
                                                                      "flight.root_aoa_deg", 2.2), 30.0),
}


@pytest.mark.parametrize("name", sorted(NEWTON))
def test_newton_at_rest_in_one_call_is_the_python_loop_bit_for_bit(monkeypatch, name):
    """flexwing.system.kernels.newton_at_rest against flexwing.solvers.newton.newton_iterations:
    the same states, iterations, residual norm and outcome, to the last bit."""
    make, speed = NEWTON[name]
    case = make()
    served = []
    one_call = Residual.fused_newton

    def counted(self, *a):
        got = one_call(self, *a)
        served.append(got is not None)
        return got

    with compiled.use_compiled(True):
        monkeypatch.setattr(Residual, "fused_newton", counted)
        fast = solve_static(case, speed=speed)
        monkeypatch.setattr(Residual, "fused_newton", lambda self, *a: None)
        loop = solve_static(case, speed=speed)
    assert served and all(served)  # every load step in one call
    assert (fast.converged, fast.iterations, fast.load_level, fast.message) == \
        (loop.converged, loop.iterations, loop.load_level, loop.message)
    assert fast.residual_norm == loop.residual_norm
    np.testing.assert_array_equal(fast.state.x, loop.state.x)
    np.testing.assert_array_equal(fast.state.p, loop.state.p)
    if "stopped" in name:
        assert not fast.converged
    else:
        assert fast.converged and fast.iterations > 0


def test_the_compiled_update_gives_numpys_quaternions():
    """The update of Newton in one call against Residual.update's numpy (rotations in all three
    axes, series and closed forms, one node and many): where this machine's numpy takes its sums
    in another order the loop in one call stands aside (_update_agrees) and this check is moot."""
    from flexwing.structure.rotations import _QUAT_MUL, quat_from_rotvec, quat_mul
    from flexwing.system.residual import _update_agrees

    with compiled.use_compiled(True):
        if not _update_agrees():
            pytest.skip("this machine's numpy sums in another order: Newton at rest runs its Python loop")
        SK = compiled.kernels("system")
    rng = np.random.default_rng(7)
    for n in (1, 4, 20, 41):
        for size in (1e-4, 0.02, 0.5, 3.0):
            D = rng.standard_normal((n, 6))
            D[:, 3:] *= size
            p = quat_from_rotvec(rng.standard_normal((n, 3)))
            q = quat_mul(quat_from_rotvec(D[:, 3:]), p)
            got, norm = SK.update_probe(D, p, np.ascontiguousarray(_QUAT_MUL[0]), D.ravel())
            np.testing.assert_array_equal(got, q / np.linalg.norm(q, axis=1)[:, None])
            assert norm == np.linalg.norm(D.ravel())


def test_what_newton_in_one_call_does_not_serve_runs_the_python_loop():
    """The strain update, a tangent out of a narrow band (SuperLU's: a small structure, a tree)
    and every residual the fused kernels leave to numpy keep Newton's loop."""
    from flexwing.analysis.static import newton_problem

    with compiled.use_compiled(True):
        residual = static_residual(load_case("tang_dowell_store"))
        assert newton_problem(residual, "strain").iterations is None
        assert newton_problem(residual, "nodal").iterations is not None
        opts = residual.case.solver
        assert residual.fused_newton(residual.reference_state(), 1.0, opts) is not None
        for other in _not_served() + tuple(static_residual(make()) for make in (frame_with_weight, star,
                                                                               geradin_cardona)):
            assert other.fused_newton(other.reference_state(), 1.0, opts) is None
    with compiled.use_compiled(False):
        assert residual.fused_newton(residual.reference_state(), 1.0, opts) is None


def test_the_compiled_move_of_a_tree_is_residual_update():
    """The update of the free nodes of a structure that is not a chain (kernels._move, chain =
    False) against Residual.update, bit for bit."""
    from flexwing.structure.rotations import _QUAT_MUL

    rng = np.random.default_rng(3)
    with compiled.use_compiled(True):
        residual = static_residual(star())
        SK = compiled.kernels("system")
        assert not residual.topology.is_chain
        state = solve_static(star()).state
        for size in (1e-4, 0.3):
            d = size * rng.standard_normal(residual.n_dof)
            ref = residual.update(state, d)
            x, p = np.array(state.x), np.array(state.p)
            SK._move(x, p, residual._fused_beam_data()[0], d, False, np.ascontiguousarray(_QUAT_MUL[0]))
            np.testing.assert_array_equal(x, ref.x)
            np.testing.assert_array_equal(p, ref.p)


def _not_served():
    """Residuals the fused kernels at rest leave to the numpy path: a follower load, the linear
    structure, the lifting line, tip loss and an analytic polar."""
    follower = beam_case(n=6, loads=[tip_load(force=(0.0, 0.0, 1.0), follower=True)])
    return (static_residual(follower), static_residual(load_case("tang_dowell_store"), linear_structure=True),
            static_residual(load_case("pazy"), speed=40.0), static_residual(pazy_tip_loss(), speed=40.0),
            static_residual(load_case("goland"), speed=100.0))


def test_what_the_fused_tangent_does_not_serve_takes_the_coloured_one():
    flying = load_case("tang_dowell_store")
    with compiled.use_compiled(True):
        for residual in _not_served():
            state = residual.reference_state()
            assert residual._fused_static_tangent(state, 1.0, structural_pattern(residual.topology)) is None
            assert residual.static_jacobian(state).nnz > 0
    with compiled.use_compiled(False):  # the numpy reference has no fused tangent
        residual = static_residual(flying)
        state = residual.reference_state()
        assert residual._fused_static_tangent(state, 1.0, structural_pattern(residual.topology)) is None


def test_the_weight_turning_with_an_offset_mass_is_in_the_tangent():
    """The Pazy wing's point masses sit off the axis: their weight's moment turns with the nodes,
    which the tangent's rotation rows and columns hold (against the same tangent without weight,
    which differs nowhere else)."""
    case = load_case("pazy")
    with compiled.use_compiled(True):
        residual = static_residual(case, speed=0.0)
        state = residual.reference_state()
        pattern = structural_pattern(residual.topology)
        weighed = residual._fused_static_tangent(state, 1.0, pattern).toarray()
        bare = residual._fused_static_tangent(state, 0.0, pattern).toarray()  # the load factor scales the weight
    diff = weighed - bare
    rot = np.arange(diff.shape[0]) % 6 >= 3
    assert np.max(np.abs(diff[np.ix_(rot, rot)])) > 0.0
    assert np.max(np.abs(diff[~rot])) == 0.0 and np.max(np.abs(diff[:, ~rot])) == 0.0


@pytest.mark.parametrize("name", sorted(CASES))
def test_the_chart_directions_are_those_of_the_residual_bit_for_bit(name):
    """The directional derivatives of the strain chart (flexwing.system.linear.chart_matrices), one
    complex-step state per chart coordinate, by the kernel that evaluates only the perturbed
    elements and nodes: the rows of Residual.evaluate, bit for bit, about the equilibrium."""
    from flexwing.numerics import H
    from flexwing.solvers.integrator import StepState
    from flexwing.system.dynamics import Dynamics

    case = CASES[name]()
    with compiled.use_compiled(True):
        eq = solve_static(case, speed=0.0)
        residual = Residual(case, eq.beam)
        n = residual.n_dof
        dyn = Dynamics(residual)
        zero = np.zeros(n)
        X = np.zeros((dyn.X_shape[0], 0))
        s = StepState(0.0, eq.state.x, eq.state.p, zero, zero, zero, X, X, X, None, eq.state.phi)
        moved, _ = dyn.configuration(s, dyn.chart_coordinates(s, zero) + 1j * H * np.eye(n), 0.0, chart=True)
        for lam in (1.0, 0.37):
            fused = residual.perturbed_rows(moved, lam)
            plain = residual.evaluate(moved, load_factor=lam)[0].imag / H
            np.testing.assert_array_equal(fused, plain)
            assert np.count_nonzero(fused) > n


def _states(residual, eq):
    """The reference, the equilibrium and a state near it off any symmetry (unit quaternions)."""
    from flexwing.structure.beam import BeamState

    rng = np.random.default_rng(7)
    s = eq.state
    p = s.p + 1e-2 * rng.standard_normal(s.p.shape)
    p /= np.linalg.norm(p, axis=1, keepdims=True)
    return residual.reference_state(), s, BeamState(s.x + 1e-3 * rng.standard_normal(s.x.shape), p, s.phi)


@pytest.mark.parametrize("name", sorted(CASES) + sorted(AIR))
def test_the_fused_residual_at_rest_is_that_of_evaluate_bit_for_bit(name):
    """What the static solver drives to zero, and its force scale: the same numbers by the one
    compiled call as by Residual.evaluate (internal forces, weight, dead point loads, strips), at
    three states and three load factors (0: nothing applied)."""
    make, speed = AIR[name] if name in AIR else (CASES[name], 0.0)
    case = make()
    with compiled.use_compiled(True):
        residual = static_residual(case, speed=speed)
        eq = solve_static(case, speed=speed)
        assert eq.converged
        for state in _states(residual, eq):
            for lam in (1.0, 0.37, 0.0):
                assert residual._fused_static_forces(state, lam) is not None
                R, scale = residual.static_residual(state, lam)
                R_ref, _, extras = residual.evaluate(state, load_factor=lam)
                np.testing.assert_array_equal(R, R_ref)
                assert scale == extras["scale"]
                if lam == 1.0 and state is not eq.state:
                    assert np.max(np.abs(R)) > 1e-6 * scale  # off the equilibrium: a residual to compare


def test_what_the_fused_residual_does_not_serve_is_evaluated_as_before():
    flying = load_case("tang_dowell_store")
    with compiled.use_compiled(True):
        for residual in _not_served():
            state = residual.reference_state()
            assert residual._fused_static_forces(state, 1.0) is None
            R, scale = residual.static_residual(state, 1.0)
            assert np.isfinite(scale) and R.shape == (residual.n_dof,)
    with compiled.use_compiled(False):  # the numpy reference has no fused residual
        residual = static_residual(flying)
        assert residual._fused_static_forces(residual.reference_state(), 1.0) is None
    # nor does a residual built while the compiled code served, once the numpy code is asked for
    residual = static_residual(flying)
    state = residual.reference_state()
    with compiled.use_compiled(True):
        assert residual._fused_static_forces(state, 1.0) is not None
    with compiled.use_compiled(False):
        assert residual._fused_static_forces(state, 1.0) is None
        assert residual._fused_static_tangent(state, 1.0, structural_pattern(residual.topology)) is None
