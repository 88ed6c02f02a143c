"""LAPACK called from compiled code (flexwing.solvers.kernels) is scipy.linalg's LAPACK call to the
last bit: the same routine of the same library with the same arguments, layouts and workspace.  So
the modes (structural_modes) and the eigenvalues of a linearised system (state_space_eigen) are
unchanged by it, bit for bit and signed zeros included; only the interpreter's lock is let go
meanwhile, so that a flutter sweep's speeds can run in threads (test_threaded_sweep.py)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla

from flexwing import compiled
from flexwing.analysis.flutter import _Evaluator
from flexwing.io.case_file import load_case, set_case_value
from flexwing.solvers import eigen as E
from flexwing.structure.mesh import build_beam
from flexwing.system.linear import chart_matrices, linearise
from flexwing.system.residual import Residual

pytest.importorskip("numba")


def _same(a, b) -> bool:
    """The same array to the last bit (signed zeros included), in the same memory layout."""
    return (a.dtype == b.dtype and a.shape == b.shape and a.strides == b.strides
            and np.array_equal(np.ascontiguousarray(a).view(np.uint8), np.ascontiguousarray(b).view(np.uint8)))


def _case(name):
    case = load_case(name)
    return set_case_value(case, "wing.elements", 20) if name == "tang_dowell_store" else case


SPEEDS = {"tang_dowell_store": 30.0, "goland": 120.0, "patil": 25.0, "pazy": 40.0}


@pytest.fixture(scope="module")
def state_spaces():
    """The state-space matrices A (B = I after the solve with M) of four wings at a speed, about
    their static aeroelastic equilibria: the matrices a flutter sweep decomposes."""
    out = {}
    with compiled.use_compiled(True):
        for name, U in SPEEDS.items():
            ev = _Evaluator(_case(name), "nonlinear", None, None, 8, 30)
            eq = ev.equilibrium(U)
            state, _, M, P, _, C, _ = ev.structure_about(eq)
            lin = linearise(ev.operator(U), state, basis=P, M=M, damping_reduced=C)
            nf = lin.n_free
            A = lin.A.copy()
            A[nf:2 * nf] = sla.solve(lin.M, A[nf:2 * nf], assume_a="pos")
            out[name] = A
    return out


def _matrices(state_spaces):
    rng = np.random.default_rng(20261218)
    yield from state_spaces.items()
    for n in (1, 2, 3, 17, 64, 141):
        yield f"random {n}", rng.standard_normal((n, n))
    yield "real eigenvalues only", np.triu(rng.standard_normal((6, 6))) + np.diag(np.arange(6.0))
    yield "a rotation (one pair)", np.array([[0.0, -1.0], [1.0, 0.0]])
    yield "repeated pairs", np.kron(np.eye(3), np.array([[0.0, -2.0], [2.0, 0.0]]))
    yield "zeros", np.zeros((4, 4))


def test_geev_is_scipys_eig_to_the_last_bit(state_spaces):
    with compiled.use_compiled(True):
        for name, A in _matrices(state_spaces):
            w0, v0 = sla.eig(A.copy(), overwrite_a=True, check_finite=False)
            w1, v1 = E._eig(A.copy())
            assert _same(w0, w1), name
            assert _same(v0, v1), name


def test_the_state_space_eigenvalues_do_not_change_with_the_compiled_call(state_spaces):
    """state_space_eigen, the eigenvalues a flutter sweep follows, with the compiled LAPACK call and
    with scipy's: the same eigenvalues and structural vectors, to the bit."""

    class Lin:  # a linearised system whose B is the identity (M = I)
        def __init__(self, A, nf):
            self.A, self.n_free, self.M, self.basis = A, nf, np.eye(nf), None

    for name, A in state_spaces.items():
        nf = 30
        got = []
        for flag in (False, True):
            with compiled.use_compiled(flag):
                got.append(E.state_space_eigen(Lin(A, nf), 1.0))
        assert _same(got[0].values, got[1].values), name
        assert _same(got[0].vectors, got[1].vectors), name


PAIRS = list(SPEEDS) + ["random 1", "random 5", "random 40"]


def _pair(name):
    """(a, b): the chart matrices (M, K) of the modes of a wing about its static aeroelastic
    equilibrium, or a random symmetric pair (b positive definite)."""
    if name.startswith("random"):
        n = int(name.split()[1])
        a, b = np.random.default_rng(n).standard_normal((2, n, n))
        return a + a.T, b @ b.T + n * np.eye(n)
    from flexwing.analysis.static import solve_static

    case = _case(name)
    with compiled.use_compiled(True):
        eq = solve_static(case, speed=SPEEDS[name])
        K, M, _ = chart_matrices(Residual(case, build_beam(case)), eq.state)
    return M, 0.5 * (K + K.T)


@pytest.mark.parametrize("name", PAIRS)
def test_sygvx_is_scipys_eigh_with_a_subset_to_the_last_bit(name):
    a, b = _pair(name)
    N = a.shape[0]
    with compiled.use_compiled(True):
        for n in sorted({1, min(10, N), min(30, N), N}):
            w0, v0 = sla.eigh(a, b, subset_by_index=[N - n, N - 1])
            w1, v1 = E._eigh_subset(a, b, N - n, N - 1)
            assert _same(w0, w1), (name, n)
            assert _same(v0, v1), (name, n)


def test_the_modes_do_not_change_with_the_compiled_call():
    case = _case("tang_dowell_store")
    from flexwing.analysis.static import solve_static

    eq = solve_static(case, speed=30.0)
    K, M, _ = chart_matrices(Residual(case, build_beam(case)), eq.state)
    got = []
    for flag in (False, True):
        with compiled.use_compiled(flag):
            got.append(E.structural_modes(K, M, 30))
    assert _same(got[0][0], got[1][0]) and _same(got[0][1], got[1][1])


def test_a_stiffness_that_is_not_positive_definite_is_shifted_as_with_scipy():
    """structural_modes raises the shift when K + s M is not positive definite (LAPACK's info > n,
    a LinAlgError from both calls): a free-free beam's rigid-body modes."""
    k = np.array([[1.0, -1.0], [-1.0, 1.0]])
    K = np.kron(np.eye(2), k) + np.diag([0, 0, 0, 0.0])  # two free springs: two zero eigenvalues
    M = np.eye(4)
    got = []
    for flag in (False, True):
        with compiled.use_compiled(flag):
            with pytest.raises(sla.LinAlgError):
                E._eigh_subset(M, K, 0, 1)
            got.append(E.structural_modes(K, M, 4))
    assert _same(got[0][0], got[1][0]) and _same(got[0][1], got[1][1])
    assert np.allclose(got[1][0], [0.0, 0.0, 2.0, 2.0], atol=1e-9)  # the springs' omega^2 = 2 k / m


def test_a_matrix_that_is_not_finite_gets_scipys_error():
    a = np.eye(3)
    a[1, 1] = np.nan
    for flag in (False, True):
        with compiled.use_compiled(flag), pytest.raises(ValueError, match="infs or NaNs"):
            E._eigh_subset(a, np.eye(3), 0, 2)
