"""LAPACK called from compiled code, so that other threads run meanwhile.

scipy.linalg's wrappers hold Python's interpreter lock while LAPACK works; a routine called here
from numba's compiled code (:func:`flexwing.compiled.lapack`, the very routine of scipy's own
LAPACK) does not.  A flutter sweep computes each speed's modes in a thread of its own
(:func:`flexwing.analysis.flutter._sweep_points`), and the generalised symmetric eigen solve of the
Galerkin basis and the eigenvalues of the state space are the largest pieces of its work, which
would otherwise keep the others waiting.

- :func:`sygvx` is ``scipy.linalg.eigh(a, b, subset_by_index=[lo, hi])`` to the last bit
  (:func:`flexwing.solvers.eigen.structural_modes` calls it);
- :func:`geev` is ``scipy.linalg.eig(a)`` (right eigenvectors) to the last bit
  (:func:`flexwing.solvers.eigen.state_space_eigen`).

And the search of the mode tracking's assignment (:func:`assignment_columns`, the loop of
:func:`flexwing.numerics.linear_assignment` compiled), which the calling thread runs after them.

Each is the same routine with the same arguments: the same layouts, and the workspace scipy asks
LAPACK for, which chooses the blocked algorithm.  The tests compare them with scipy's.
"""

from __future__ import annotations

import numpy as np
from numba import types as _nt

from flexwing.compiled import jit, lapack

_P = _nt.CPointer
_i, _d, _c = _P(_nt.int32), _P(_nt.float64), _P(_nt.int8)
#: dsygvx(itype, jobz, range, uplo, n, a, lda, b, ldb, vl, vu, il, iu, abstol, m, w, z, ldz, work, lwork, iwork,
#: ifail, info)
_sygvx = lapack("dsygvx", _nt.void(_i, _c, _c, _c, _i, _d, _i, _d, _i, _d, _d, _i, _i, _d, _i, _d, _d, _i, _d, _i,
                                   _i, _i, _i))

#: dgeev(jobvl, jobvr, n, a, lda, wr, wi, vl, ldvl, vr, ldvr, work, lwork, info)
_geev = lapack("dgeev", _nt.void(_c, _c, _i, _d, _i, _d, _d, _d, _i, _d, _i, _d, _i, _i))

#: returned as ``info`` when an input is not finite (scipy's check_finite then raises its error)
NOT_FINITE = -1000


@jit
def sygvx(a, b, lo, hi, lwork):
    """(w (n,), v (n, hi - lo + 1) Fortran-ordered, m, info) of A v = w B v for the eigenvalues
    ``lo``..``hi`` (0-based, ascending) of the symmetric ``a``, ``b`` (C-ordered, their upper
    triangles read as LAPACK reads the lower ones of scipy's Fortran copies); ``lwork`` the workspace
    of LAPACK's query (``scipy.linalg.lapack.dsygvx_lwork``)."""
    n = a.shape[0]
    k = hi - lo + 1
    w = np.zeros(n)
    z = np.zeros((k, n))  # column-major (n, k): z.T
    for i in range(n):
        for j in range(n):
            if not (np.isfinite(a[i, j]) and np.isfinite(b[i, j])):
                return w, z.T, 0, NOT_FINITE
    af = a.T.copy()  # column-major a, as scipy hands it to LAPACK
    bf = b.T.copy()
    ints = np.array([1, n, lo + 1, hi + 1, 0, lwork, 0], np.int32)  # itype, n, il, iu, m, lwork, info
    reals = np.zeros(3)  # vl, vu (not read for a range of indices), abstol
    reals[1] = 1.0
    chars = np.array([86, 73, 76], np.int8)  # "V", "I", "L": vectors, a range of indices, lower
    work = np.zeros(max(lwork, 1))
    iwork = np.zeros(5 * n, np.int32)
    ifail = np.zeros(n, np.int32)
    _sygvx(ints[0:].ctypes, chars[0:].ctypes, chars[1:].ctypes, chars[2:].ctypes, ints[1:].ctypes, af.ctypes,
           ints[1:].ctypes, bf.ctypes, ints[1:].ctypes, reals[0:].ctypes, reals[1:].ctypes, ints[2:].ctypes,
           ints[3:].ctypes, reals[2:].ctypes, ints[4:].ctypes, w.ctypes, z.ctypes, ints[1:].ctypes, work.ctypes,
           ints[5:].ctypes, iwork.ctypes, ifail.ctypes, ints[6:].ctypes)
    return w, z.T, ints[4], ints[6]


@jit
def geev(a, lwork):
    """(wr, wi, vr, v, info) of LAPACK's dgeev on the C-ordered ``a``: the right eigenvectors as
    LAPACK returns them (``vr`` (n, n) Fortran-ordered, a complex pair's real and imaginary parts in
    two columns) and as scipy makes them complex (``v``, :func:`complex_vectors`; (0, 0) when every
    eigenvalue is real, where scipy keeps ``vr``); ``lwork`` the workspace of LAPACK's query
    (``scipy.linalg.lapack.dgeev_lwork``).  One compiled object for both: each costs about 10 ms to
    load at a process's first call."""
    n = a.shape[0]
    af = a.T.copy()  # column-major a, as scipy hands it to LAPACK
    wr = np.zeros(n)
    wi = np.zeros(n)
    vl = np.zeros(1)
    vr = np.zeros((n, n))  # column-major (n, n): vr.T
    ints = np.array([n, 1, lwork, 0], np.int32)  # n, ldvl, lwork, info
    chars = np.array([78, 86], np.int8)  # "N", "V": no left eigenvectors, right ones
    work = np.zeros(max(lwork, 1))
    _geev(chars[0:].ctypes, chars[1:].ctypes, ints[0:].ctypes, af.ctypes, ints[0:].ctypes, wr.ctypes, wi.ctypes,
          vl.ctypes, ints[1:].ctypes, vr.ctypes, ints[0:].ctypes, work.ctypes, ints[2:].ctypes, ints[3:].ctypes)
    if ints[3] == 0 and np.any(wi != 0.0):  # scipy's test, all(w.imag == 0), on the same numbers
        return wr, wi, vr.T, complex_vectors(wi, vr.T), ints[3]
    return wr, wi, vr.T, np.zeros((0, 0), np.complex128).T, ints[3]


@jit
def complex_vectors(w_imag, vr):
    """The complex eigenvectors of a real matrix from LAPACK's ``vr``: scipy.linalg's
    ``_make_complex_eigvecs`` step for step (in order, the column of a complex pair's first
    eigenvalue, Im > 0 or the next one's Im < 0, gets the next column as its imaginary part, and the
    next column becomes its conjugate).  ``w_imag`` are LAPACK's ``wi``: scipy tests the imaginary
    parts of ``wr + 1j wi``, which are ``wi`` but for the sign of a zero, which the tests ignore."""
    n, k = vr.shape
    v = np.empty((k, n), np.complex128).T  # Fortran-ordered, as scipy's copy of ``vr`` is
    for j in range(k):
        for i in range(n):
            v[i, j] = vr[i, j]
    for j in range(k):
        if w_imag[j] > 0 or (j + 1 < k and w_imag[j + 1] < 0):
            for i in range(n):
                v[i, j] = complex(v[i, j].real, vr[i, j + 1])
                v[i, j + 1] = np.conj(v[i, j])
    return v


@jit
def assignment_columns(cost):
    """(column of each row, feasible) of the minimum-cost assignment of the rows of ``cost``
    (rows <= columns): :func:`flexwing.numerics.linear_assignment`'s search step for step (the same
    sums in the same order, the same visiting order and tie-breaking), so the same assignment.  Mode
    tracking calls it once per speed; in Python it is a loop over small arrays."""
    nr, nc = cost.shape
    u = np.zeros(nr)
    v = np.zeros(nc)
    path = np.full(nc, -1, np.int64)
    col4row = np.full(nr, -1, np.int64)
    row4col = np.full(nc, -1, np.int64)
    shortest = np.empty(nc)
    SR = np.zeros(nr, np.bool_)
    SC = np.zeros(nc, np.bool_)
    remaining = np.empty(nc, np.int64)
    for cur in range(nr):
        shortest[:] = np.inf
        SR[:] = False
        SC[:] = False
        n_rem = nc
        for k in range(nc):
            remaining[k] = nc - 1 - k
        min_val = 0.0
        i = cur
        sink = -1
        while sink == -1:
            SR[i] = True
            lowest = np.inf
            for k in range(n_rem):
                j = remaining[k]
                r = min_val + cost[i, j] - u[i] - v[j]
                if r < shortest[j]:
                    path[j] = i
                    shortest[j] = r
                if shortest[j] < lowest:
                    lowest = shortest[j]
            if lowest == np.inf:
                return col4row, False
            # the first minimum, or the last minimum whose column is still unassigned
            first = -1
            index = -1
            for k in range(n_rem):
                if shortest[remaining[k]] == lowest:
                    if first == -1:
                        first = k
                    if row4col[remaining[k]] == -1:
                        index = k
            if index == -1:
                index = first
            min_val = lowest
            j = remaining[index]
            if row4col[j] == -1:
                sink = j
            else:
                i = row4col[j]
            SC[j] = True
            remaining[index] = remaining[n_rem - 1]
            n_rem -= 1
        # dual update and augmentation
        u[cur] += min_val
        for k in range(nr):
            if SR[k] and k != cur:
                u[k] += min_val - shortest[col4row[k]]
        for k in range(nc):
            if SC[k]:
                v[k] -= min_val - shortest[k]
        j = sink
        while True:
            i = path[j]
            row4col[j] = i
            nxt = col4row[i]
            col4row[i] = j
            j = nxt
            if i == cur:
                break
    return col4row, True
