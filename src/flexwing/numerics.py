"""Exact sparse Jacobians by complex-step differentiation with column colouring.

For a residual r(d) that is analytic in a perturbation vector d, column j of the
Jacobian is Im r(i h e_j) / h with an error of order h^2 (h = 1e-30: exact to
round-off, no subtractive cancellation).  Columns that share no row are
perturbed together (greedy colouring of the known sparsity pattern), so the cost
is one complex residual evaluation per colour, independent of the mesh size.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.sparse as sp

from flexwing.threads import PINNED, thread_count

H = 1e-30
_COLOURINGS: dict = {}  # pattern -> ColouredPattern


@dataclass(frozen=True, eq=False)
class ColouredPattern:
    """Sparsity pattern (n_res x n_var) and its column colouring."""

    shape: tuple[int, int]
    groups: list[np.ndarray]  # columns of each colour
    rows: list[np.ndarray]  # for each colour: the row of every non-zero in its columns
    cols: list[np.ndarray]  # for each colour: the column of every non-zero

    @staticmethod
    def from_pattern(pattern: sp.spmatrix) -> "ColouredPattern":
        """The pattern and its greedy colouring (computed once per distinct pattern: a sweep or a
        path builds the same mesh at every point)."""
        A = sp.csc_matrix(pattern, dtype=bool)
        A.eliminate_zeros()
        A.sort_indices()
        key = (A.shape, A.indptr.tobytes(), A.indices.tobytes())
        got = _COLOURINGS.get(key)
        if got is None:
            if len(_COLOURINGS) >= 64:
                _COLOURINGS.pop(next(iter(_COLOURINGS)))
            got = _COLOURINGS[key] = ColouredPattern._colour(A)
        return got

    @staticmethod
    def _colour(A: sp.csc_matrix) -> "ColouredPattern":
        n = A.shape[1]
        overlap = (A.T @ A).tocsr()  # columns sharing a row
        colour = -np.ones(n, int)
        for j in range(n):
            nbr = overlap.indices[overlap.indptr[j]:overlap.indptr[j + 1]]
            used = set(colour[nbr][colour[nbr] >= 0].tolist())
            c = 0
            while c in used:
                c += 1
            colour[j] = c
        groups, rows, cols = [], [], []
        for c in range(colour.max() + 1 if n else 0):
            g = np.flatnonzero(colour == c)
            sub = A[:, g].tocoo()
            groups.append(g)
            rows.append(sub.row)
            cols.append(g[sub.col])
        return ColouredPattern(A.shape, groups, rows, cols)

    @property
    def n_colours(self) -> int:
        return len(self.groups)

    @cached_property
    def csc_layout(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(colour, row, indptr, order) of the non-zeros in compressed-column order: the colour
        whose evaluation carries each and its row (each (row, column) occurs once); ``order``
        takes the non-zeros listed colour by colour (as in ``rows``, ``cols``) to that order."""
        rows = np.concatenate(self.rows) if self.rows else np.zeros(0, int)
        cols = np.concatenate(self.cols) if self.cols else np.zeros(0, int)
        colour = np.repeat(np.arange(len(self.rows)), [len(r) for r in self.rows])
        order = np.lexsort((rows, cols))
        indptr = np.zeros(self.shape[1] + 1, np.int32)
        np.cumsum(np.bincount(cols, minlength=self.shape[1]), out=indptr[1:])
        return colour[order], rows[order], indptr, order

    @cached_property
    def perturbations(self) -> np.ndarray:
        """(n_colours, n_var): the complex step i H on the columns of each colour (read-only)."""
        D = np.zeros((self.n_colours, self.shape[1]), complex)
        for i, g in enumerate(self.groups):
            D[i, g] = 1j * H
        D.flags.writeable = False
        return D


def cs_jacobian(fun, pattern: ColouredPattern, *, batched: bool = False) -> sp.csc_matrix:
    """Sparse Jacobian of ``fun`` (complex vector of length n_var -> vector) at 0.

    With ``batched=True``, ``fun`` takes all colours at once, a (n_colours, n_var)
    array, and returns (n_colours, n_res): one vectorised evaluation in all.
    """
    n_res, n_var = pattern.shape
    k = pattern.n_colours
    if not k:
        return sp.csc_matrix(pattern.shape)
    colour, row, indptr, order = pattern.csc_layout
    if batched:
        outs = np.asarray(fun(pattern.perturbations)).imag / H
        data = outs[colour, row]
    else:
        data = []
        for i, (g, r) in enumerate(zip(pattern.groups, pattern.rows)):
            d = np.zeros(n_var, complex)
            d[g] = 1j * H
            data.append((np.asarray(fun(d)).imag / H)[r])
        data = np.concatenate(data)[order]
    return sp.csc_matrix((data, row.astype(np.int32), indptr), shape=pattern.shape)


def block_diagonal(blocks: np.ndarray) -> np.ndarray:
    """The dense block-diagonal matrix of ``blocks`` (k, m, m), as ``scipy.linalg.block_diag``
    gives it (k m, k m), without a Python loop over the blocks."""
    k, m = blocks.shape[0], blocks.shape[1] if blocks.ndim == 3 else 0
    out = np.zeros((k * m, k * m), dtype=blocks.dtype)
    i = m * np.arange(k)[:, None, None] + np.arange(m)[None, :, None]
    out[i, i.transpose(0, 2, 1)] = blocks
    return out


def fd_jacobian(fun, n_var: int, step: float = 1e-6) -> np.ndarray:
    """Dense central finite-difference Jacobian at 0 (for verification in tests)."""
    cols = []
    for j in range(n_var):
        d = np.zeros(n_var)
        d[j] = step
        cols.append((np.asarray(fun(d)).real - np.asarray(fun(-d)).real) / (2 * step))
    return np.stack(cols, axis=1)


def blas_threads(n: int | None = 1):
    """Context limiting the BLAS/OpenMP thread pools to ``n`` threads (threadpoolctl).

    The analyses factor and decompose small dense matrices (a few hundred unknowns) many
    times: extra threads only add synchronisation, and on a loaded machine they can make a
    200 x 200 LU a hundred times slower.  ``FLEXWING_BLAS_THREADS`` overrides ``n``; ``None``
    leaves the pools alone."""
    import contextlib
    import os

    n = os.environ.get("FLEXWING_BLAS_THREADS", n)
    if n is None:
        return contextlib.nullcontext()
    n = thread_count(n)
    if os.environ.get(PINNED) == str(n):  # the pools started with n threads (pin_blas_threads)
        return contextlib.nullcontext()
    return _thread_pools().limit(limits=n)


_CONTROLLER = []  # the one threadpoolctl controller of the process (finding the pools costs ~1 ms)


def _thread_pools():
    """The process's thread pools (threadpoolctl), found once, after numpy and scipy.linalg have
    loaded their BLAS libraries (the pools a limit has to reach)."""
    if not _CONTROLLER:
        import scipy.linalg  # noqa: F401  (load scipy's own BLAS, if it carries one, so it is limited too)
        from threadpoolctl import ThreadpoolController

        _CONTROLLER.append(ThreadpoolController())
    return _CONTROLLER[0]


def linear_assignment(cost: np.ndarray, columns=None) -> tuple[np.ndarray, np.ndarray]:
    """Minimum-cost assignment of rows to distinct columns (rows, cols), like
    scipy.optimize.linear_sum_assignment, whose algorithm this is: shortest augmenting paths
    with dual variables (Crouse 2016, a modified Jonker-Volgenant without initialisation), the
    same visiting order and tie-breaking, so the same assignment.  For the small matrices of
    mode tracking (it spares the import of scipy.optimize).  ``columns``: a compiled twin of the
    search below, (column of each row, feasible) of a (rows <= columns) float matrix."""
    cost = np.asarray(cost, dtype=float)
    if cost.ndim != 2:
        raise ValueError("expected a matrix")
    transpose = cost.shape[1] < cost.shape[0]
    if transpose:
        cost = cost.T
    nr, nc = cost.shape
    if nr == 0:
        return np.zeros(0, int), np.zeros(0, int)
    if np.any(np.isnan(cost)) or np.any(cost == -np.inf):
        raise ValueError("matrix contains invalid numeric entries")
    if columns is not None:
        col4row, feasible = columns(np.ascontiguousarray(cost))
        if not feasible:
            raise ValueError("cost matrix is infeasible")
    else:
        col4row = _shortest_paths(cost)
    if transpose:
        order = np.argsort(col4row, kind="stable")
        return col4row[order], order
    return np.arange(nr), col4row


def _shortest_paths(cost: np.ndarray) -> np.ndarray:
    """The column of each row of :func:`linear_assignment` (rows <= columns)."""
    nr, nc = cost.shape
    u, v = np.zeros(nr), np.zeros(nc)
    path = np.full(nc, -1)
    col4row, row4col = np.full(nr, -1), np.full(nc, -1)
    for cur in range(nr):
        # shortest augmenting path from row ``cur``
        shortest = np.full(nc, np.inf)
        SR, SC = np.zeros(nr, bool), np.zeros(nc, bool)
        remaining = list(range(nc - 1, -1, -1))
        min_val, i, sink = 0.0, cur, -1
        while sink == -1:
            SR[i] = True
            rem = np.array(remaining)
            r = min_val + cost[i, rem] - u[i] - v[rem]
            better = r < shortest[rem]
            path[rem[better]] = i
            shortest[rem[better]] = r[better]
            sp_rem = shortest[rem]
            lowest = sp_rem.min()
            if lowest == np.inf:
                raise ValueError("cost matrix is infeasible")
            # the first minimum, or the last minimum whose column is still unassigned
            ties = np.flatnonzero(sp_rem == lowest)
            free = ties[row4col[rem[ties]] == -1]
            index = int(free[-1]) if free.size else int(ties[0])
            min_val = lowest
            j = remaining[index]
            if row4col[j] == -1:
                sink = j
            else:
                i = row4col[j]
            SC[j] = True
            remaining[index] = remaining[-1]
            remaining.pop()
        # dual update and augmentation
        u[cur] += min_val
        others = SR.copy()
        others[cur] = False
        u[others] += min_val - shortest[col4row[others]]
        v[SC] -= min_val - shortest[SC]
        j = sink
        while True:
            i = path[j]
            row4col[j] = i
            col4row[i], j = j, col4row[i]
            if i == cur:
                break
    return col4row
