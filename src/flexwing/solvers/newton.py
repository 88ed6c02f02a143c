"""Newton's method with automatic load stepping and cut-back.

The load factor ``lam`` goes from 0 to 1; each increment is solved by Newton from
the last converged state.  A step that does not converge (iteration limit, a
residual that grows without bound, NaN or Inf) is halved, up to ``max_cutbacks``
times; after a success the increment grows again.  With ``adaptive=False`` the
given number of equal steps is taken and a failure is final.  The outcome is data
(:class:`NewtonReport`): converged or not, iterations, residual, load reached.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from flexwing.model import Solver


@dataclass(frozen=True)
class NewtonReport:
    converged: bool
    iterations: int
    residual_norm: float
    load_level: float
    steps: int
    message: str = ""


@dataclass
class Problem:
    residual: Callable[[Any, float], tuple[np.ndarray, float]]  # (state, lam) -> (R, scale)
    jacobian: Callable[[Any, float], Any]  # (state, lam) -> sparse matrix
    update: Callable[[Any, np.ndarray], Any]  # (state, dq) -> state
    increment_norm: Callable[[np.ndarray], float] | None = None  # dimensionless size of a correction
    #: Newton at one load level in one call, the same iterations (state, lam, options) ->
    #: (state, converged, iterations, norm), or None where it does not serve
    iterations: Callable[[Any, float, Solver], Any] | None = None

#: the largest correction (rotation in rad, translation per span) applied in one iteration
MAX_STEP = 1.0
#: a Newton correction below this (dimensionless) size means round-off has been reached
INCREMENT_TOL = 1e-8


def sparse_solve(K, b: np.ndarray) -> np.ndarray:
    """K^-1 b for a sparse K: a banded LU (LAPACK gbsv) where the non-zeros lie in a narrow band
    (a chain of elements in node order: six unknowns a node, neighbours only), else SuperLU.

    The band's layout is computed once per sparsity pattern (the tangents of a Newton iteration,
    of a path and of a sweep share it) and LAPACK's gbsv is called directly, on the same storage
    as ``scipy.linalg.solve_banded`` builds (the same solution to the last bit)."""
    K = K.tocsc()
    n = K.shape[0]
    if n and K.nnz:
        band = _band_layout(K)
        if band is not None and band[0] == band[1] == 1:  # tridiagonal: scipy's gtsv path
            import scipy.linalg as sla

            lower, upper, at = band
            ab = np.zeros((3, n), dtype=K.dtype)
            ab.flat[at - n] = K.data
            return sla.solve_banded((1, 1), ab, b, check_finite=False)
        if band is not None:
            lower, upper, at = band
            gbsv = _gbsv(K.dtype, np.result_type(K.dtype, b.dtype))
            ab = np.zeros((2 * lower + upper + 1, n), dtype=gbsv.dtype)
            ab.reshape(-1)[at] = K.data  # (a view of the contiguous storage: faster than ab.flat)
            rhs = np.array(b, dtype=gbsv.dtype, order="F")
            _, _, x, info = gbsv(lower, upper, ab, rhs, overwrite_ab=True, overwrite_b=True)
            if info > 0:
                raise np.linalg.LinAlgError("singular matrix")
            if info < 0:
                raise ValueError(f"illegal value in argument {-info} of gbsv")
            return x
    import scipy.sparse.linalg as spla

    return spla.splu(K).solve(b)


_BANDS: dict = {}


def _band_layout(K):
    """(lower, upper, flat index of each stored entry in gbsv's (2 l + u + 1, n) storage) of a CSC
    matrix whose non-zeros lie in a narrow band, or None; cached per pattern."""
    return band_layout(K.shape, K.indptr, K.indices)


def band_layout(shape, indptr, indices):
    """:func:`_band_layout` of the CSC pattern (``indptr``, ``indices``) of a matrix of ``shape``."""
    key = (shape, indptr.tobytes(), indices.tobytes())
    if key in _BANDS:
        return _BANDS[key]
    n = shape[0]
    rows = indices.astype(np.intp)
    cols = np.repeat(np.arange(n), np.diff(indptr))
    lower, upper = max(int(np.max(rows - cols)), 0), max(int(np.max(cols - rows)), 0)
    got = None
    if 4 * (lower + upper + 1) < n:
        # row u + i - j of the (l + u + 1)-row band storage, below the l rows gbsv keeps for the fill
        got = (lower, upper, (lower + upper + rows - cols) * n + cols)
    if len(_BANDS) >= 64:
        _BANDS.pop(next(iter(_BANDS)))
    _BANDS[key] = got
    return got


@functools.lru_cache(maxsize=None)
def _gbsv(*dtypes):
    """LAPACK's gbsv for arrays of these dtypes (looked up once per pair)."""
    import scipy.linalg.lapack as lapack

    return lapack.get_lapack_funcs(("gbsv",), tuple(np.empty(0, d) for d in dtypes))[0]


def newton_iterations(problem: Problem, state, lam: float, options: Solver):
    """Newton at a fixed load level. Returns (state, converged, iterations, residual_norm).
    (``problem.iterations``, where it serves, runs these very iterations in one compiled call.)"""
    if problem.iterations is not None:
        got = problem.iterations(state, lam, options)
        if got is not None:
            return got
    R, scale = problem.residual(state, lam)
    norm = float(np.linalg.norm(R))
    first = norm
    tol = options.tolerance * max(scale, 1e-300)
    for it in range(1, options.max_iterations + 1):
        if norm <= tol and np.isfinite(norm):  # (an overflow makes both inf: not converged)
            return state, True, it - 1, norm
        if not np.isfinite(norm) or norm > 1e8 * max(first, tol):
            return state, False, it - 1, norm
        K = problem.jacobian(state, lam)
        try:
            dq = sparse_solve(K, -R)
        except (RuntimeError, np.linalg.LinAlgError):  # singular tangent
            return state, False, it, norm
        if not np.all(np.isfinite(dq)):
            return state, False, it, norm
        size = None
        if problem.increment_norm is not None:  # step-length control: at most MAX_STEP rad per iteration
            size = problem.increment_norm(dq)
            if size > MAX_STEP:
                dq = dq * (MAX_STEP / size)
                size = None  # (of the shortened correction: measured anew below)
        state = problem.update(state, dq)
        prev = norm
        R, scale = problem.residual(state, lam)
        norm = float(np.linalg.norm(R))
        tol = options.tolerance * max(scale, 1e-300)
        # stiff (nearly inextensible) sections leave a residual floor of round-off size: accept
        # when the correction itself is negligible and the residual no longer decreases much
        if (problem.increment_norm is not None
                and (problem.increment_norm(dq) if size is None else size) <= INCREMENT_TOL
                and np.isfinite(norm) and norm <= 10 * prev):
            return state, True, it, norm
    return state, bool(norm <= tol and np.isfinite(norm)), options.max_iterations, norm


def solve_with_load_stepping(problem: Problem, state0, options: Solver, *, start: float = 0.0):
    """Continue from ``lam = start`` to 1. Returns (state, NewtonReport) — the last converged state."""
    lam = start
    dlam = (1.0 - start) / max(options.load_steps, 1)
    state = state0
    total_it = 0
    steps = 0
    cutbacks = 0
    last_norm = 0.0
    if start >= 1.0:
        state, ok, it, last_norm = newton_iterations(problem, state, 1.0, options)
        return state, NewtonReport(ok, it, last_norm, 1.0 if ok else 0.0, 1,
                                   "" if ok else "Newton did not converge")
    while lam < 1.0 - 1e-14:
        target = min(1.0, lam + dlam)
        trial, ok, it, norm = newton_iterations(problem, state, target, options)
        total_it += it
        if ok:
            state, lam = trial, target
            steps += 1
            last_norm = norm
            if options.adaptive:
                dlam = min(dlam * (1.5 if it <= 6 else 1.0), 1.0)
            continue
        last_norm = norm
        if not options.adaptive or cutbacks >= options.max_cutbacks:
            why = "NaN or Inf in the residual" if not np.isfinite(norm) else f"residual {norm:.3e} after {it} iterations"
            return state, NewtonReport(
                False, total_it, float(norm), lam, steps,
                f"Newton did not converge at load level {target:.4g} ({why}); "
                f"last converged load level {lam:.4g}",
            )
        cutbacks += 1
        dlam *= 0.5
    return state, NewtonReport(True, total_it, float(last_norm), 1.0, steps, "converged")
