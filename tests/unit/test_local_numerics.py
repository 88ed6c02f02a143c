"""Small local replacements of scipy routines (kept off the command line's import path) agree
with scipy: the PCHIP knot slopes and the linear assignment of mode tracking."""

import numpy as np
import pytest
from scipy.interpolate import PchipInterpolator
from scipy.optimize import linear_sum_assignment

from flexwing.aero.cubic import pchip_slopes
from flexwing.numerics import linear_assignment


def _samples(seed, count=300):
    rng = np.random.default_rng(seed)
    for k in range(count):
        n = int(rng.integers(2, 30))
        x = np.cumsum(rng.uniform(0.05, 1.0, n)) - 3.0
        y = rng.standard_normal(n) if k % 3 else np.round(rng.standard_normal(n), 1)
        if k % 5 == 0:
            y[rng.integers(0, n, size=n // 2)] = 0.0  # flat pieces and extrema
        yield x, y


def test_pchip_slopes_are_scipys():
    for x, y in _samples(0):
        ref = PchipInterpolator(x, y).derivative()(x)
        got = pchip_slopes(x, y)
        # scipy evaluates the last knot's slope from the last cubic: equal up to rounding
        assert np.array_equal(got[:-1], ref[:-1])
        assert got[-1] == pytest.approx(ref[-1], rel=1e-13, abs=1e-13 * np.abs(np.diff(y) / np.diff(x)).max())


def test_periodic_pchip_slopes_are_scipys():
    for x, y in _samples(1):
        if x.size < 3:
            continue
        period = x[-1] - x[0] + 0.3
        m = min(3, x.size - 1)
        xp = np.concatenate([x[-m:] - period, x, x[:m] + period])
        yp = np.concatenate([y[-m:], y, y[:m]])
        assert np.array_equal(pchip_slopes(x, y, period=period), PchipInterpolator(xp, yp).derivative()(x))


def _compiled_search():
    pytest.importorskip("numba")
    from flexwing.solvers.kernels import assignment_columns

    return assignment_columns


@pytest.mark.parametrize("search", ["python", "compiled"])
@pytest.mark.parametrize("kind", ["normal", "integer ties", "constant", "clustered", "infinite costs"])
def test_linear_assignment_is_scipys(kind, search):
    """The Python search and its compiled twin (flexwing.solvers.kernels.assignment_columns, which
    mode tracking uses with the compiled kernels) give scipy's assignment, ties included."""
    columns = _compiled_search() if search == "compiled" else None
    rng = np.random.default_rng(2)
    for _ in range(200):
        nr, nc = rng.integers(1, 13, 2)
        if kind == "normal":
            C = rng.standard_normal((nr, nc))
        elif kind == "integer ties":
            C = rng.integers(0, 3, (nr, nc)).astype(float)
        elif kind == "constant":
            C = np.ones((nr, nc))
        elif kind == "clustered":
            C = rng.uniform(0, 1, (nr, nc)) + 10.0 * (rng.uniform(size=(nr, nc)) < 0.3)
        else:  # forbidden pairs, as many as leave the assignment feasible
            C = rng.uniform(0, 1, (nr, nc))
            C[rng.uniform(size=(nr, nc)) < 0.3] = np.inf
            try:
                linear_sum_assignment(C)
            except ValueError:
                with pytest.raises(ValueError, match="infeasible"):
                    linear_assignment(C, columns)
                continue
        r_ref, c_ref = linear_sum_assignment(C)
        r, c = linear_assignment(C, columns)
        assert np.array_equal(r, r_ref) and np.array_equal(c, c_ref)
