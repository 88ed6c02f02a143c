"""Eigen solvers: the structure's natural modes and the eigenvalues of a linearised system.

- :func:`structural_modes` -- K phi = omega^2 M phi, the lowest modes, mass-normalised: the one
  structural eigen solver (modes about an equilibrium, the Galerkin basis of the flutter
  analysis, modal damping, perturbation shapes);
- :func:`state_space_eigen` -- B y' = A y of :mod:`flexwing.system.linear`, one of each conjugate
  pair, the aerodynamic lag poles left out.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from flexwing import compiled

#: relative asymmetry of K below which it is treated as symmetric
SYMMETRY_TOL = 1e-6


def structural_modes(K: np.ndarray, M: np.ndarray, n: int, *, symmetric: bool | None = True):
    """The ``n`` lowest modes (omega^2 (n,), Phi (n_dof, n)) of (K, M), mass-normalised.

    ``symmetric=True`` takes the symmetric part of K (a conservative structure); ``None`` decides
    from K itself (a follower load makes it unsymmetric: then the real parts of the generalised
    eigenproblem's solutions, lowest first).

    The symmetric problem is solved in its inverse form, M phi = mu (K + s M) phi, mu = 1/(omega^2 + s):
    the lowest modes are then the dominant ones, which a dense eigensolver finds to round-off of
    their own size rather than of the largest eigenvalue's (a nearly inextensible beam's axial
    modes are 1e6 times stiffer).  The shift s is 0 for a positive definite K; it is raised
    until K + s M is (a structure with rigid-body modes, or prestressed past a buckling load)."""
    N = K.shape[0]
    n = min(n, N)
    if symmetric is None:
        asym = np.abs(K - K.T).max() / max(np.abs(K).max(), 1e-300)
        symmetric = asym < SYMMETRY_TOL
    if not symmetric:
        w2, V = sla.eig(K, M)
        keep = np.isfinite(w2)
        w2, V = w2[keep].real, V[:, keep].real
        order = np.argsort(w2)[:n]
        V = V[:, order]
        V = V / np.sqrt(np.einsum("in,ij,jn->n", V, M, V))[None, :]
        return w2[order], V
    Ks = 0.5 * (K + K.T)
    scale = float(np.trace(Ks) / max(np.trace(M), 1e-300))
    shift = 0.0
    for _ in range(60):
        try:
            mu, V = _eigh_subset(M, Ks + shift * M, N - n, N - 1)
            break
        except sla.LinAlgError:  # K + s M is not positive definite: shift further
            shift = 1e-12 * scale if shift == 0.0 else 10.0 * shift
    else:
        raise np.linalg.LinAlgError("no shift makes the stiffness positive definite")
    mu, V = mu[::-1], V[:, ::-1]  # the largest mu: the lowest frequencies first
    w2 = 1.0 / mu - shift
    # eigh normalises V to V^T (K + s M) V = I: to unit modal mass
    V = V / np.sqrt(np.einsum("in,ij,jn->n", V, M, V))[None, :]
    return w2, V


def _eigh_subset(a: np.ndarray, b: np.ndarray, lo: int, hi: int):
    """``scipy.linalg.eigh(a, b, subset_by_index=[lo, hi])``, through the compiled call of the same
    LAPACK routine when the compiled kernels are in use (:mod:`flexwing.solvers.kernels`: the same
    bits, without holding the interpreter's lock)."""
    k = compiled.kernels("solvers")
    if k is None or a.dtype != np.float64 or b.dtype != np.float64:
        return sla.eigh(a, b, subset_by_index=[lo, hi])
    n = a.shape[0]
    lwork = _SYGVX_WORK.get(n)
    if lwork is None:
        work, info = sla.lapack.dsygvx_lwork(n, uplo="L")  # scipy's query, rounded as scipy does
        if info != 0:
            return sla.eigh(a, b, subset_by_index=[lo, hi])
        lwork = _SYGVX_WORK[n] = int(work)
    w, v, m, info = k.sygvx(np.ascontiguousarray(a), np.ascontiguousarray(b), lo, hi, lwork)
    if info == k.NOT_FINITE:
        return sla.eigh(a, b, subset_by_index=[lo, hi])  # scipy's own error for it
    if info != 0:  # as scipy.linalg.eigh: not positive definite, or no convergence
        raise sla.LinAlgError(f"LAPACK's dsygvx returned info = {info}")
    return w[:m], v[:, :m]


_SYGVX_WORK: dict[int, int] = {}  # LAPACK's workspace for dsygvx, by the order of the matrices


def _eig(a: np.ndarray):
    """``scipy.linalg.eig(a, overwrite_a=True, check_finite=False)`` of a real ``a`` (eigenvalues and
    right eigenvectors), through the compiled call of the same LAPACK routine when the compiled
    kernels are in use (:mod:`flexwing.solvers.kernels`: the same bits, without holding the
    interpreter's lock)."""
    k = compiled.kernels("solvers")
    if k is None or a.dtype != np.float64:
        return sla.eig(a, overwrite_a=True, check_finite=False)
    n = a.shape[0]
    lwork = _GEEV_WORK.get(n)
    if lwork is None:
        work, info = sla.lapack.dgeev_lwork(n, compute_vl=0, compute_vr=1)  # scipy's query and rounding
        if info != 0:
            return sla.eig(a, overwrite_a=True, check_finite=False)
        lwork = _GEEV_WORK[n] = int(work)
    wr, wi, vr, v, info = k.geev(np.ascontiguousarray(a), lwork)
    if info != 0:  # as scipy.linalg.eig
        raise sla.LinAlgError(f"eig algorithm (geev) did not converge or failed (info = {info})")
    w = wr + _I * wi  # scipy's very operations
    return (w, vr) if v.size == 0 else (w, v)


_GEEV_WORK: dict[int, int] = {}  # LAPACK's workspace for dgeev, by the order of the matrix
_I = np.array(1j, dtype="F")  # scipy.linalg's imaginary unit, a complex64 array


@dataclass(frozen=True, eq=False)
class Eigen:
    """Eigenvalues (rad/s) and structural parts of the eigenvectors, sorted by frequency."""

    values: np.ndarray  # (k,) complex
    vectors: np.ndarray  # (n_dof, k) complex: displacement part
    speed: float

    @property
    def frequency_hz(self) -> np.ndarray:
        return np.abs(self.values.imag) / (2 * np.pi)

    @property
    def damping_ratio(self) -> np.ndarray:
        return -self.values.real / np.maximum(np.abs(self.values), 1e-300)


def state_space_eigen(lin, speed: float, *, keep_real: bool = True) -> Eigen:
    """Eigenvalues of B y' = A y with Im >= 0 (one of each conjugate pair) and finite."""
    # B = diag(I, M, I): solve with M once and take the standard eigenproblem (faster than QZ)
    nf = lin.n_free
    A = lin.A.copy()
    try:
        A[nf:2 * nf] = sla.solve(lin.M, A[nf:2 * nf], assume_a="pos")
        w, V = _eig(A)
    except (sla.LinAlgError, np.linalg.LinAlgError):
        # nodes without mass (M singular): the generalised problem, its infinite eigenvalues left out
        (al, be), V = sla.eig(lin.A, lin.B, homogeneous_eigvals=True, check_finite=False)
        finite = np.abs(be) > 1e-10 * np.abs(al)
        w = np.where(finite, al / np.where(finite, be, 1.0), np.inf)
    ok = np.isfinite(w) & (w.imag >= -1e-9 * np.maximum(np.abs(w), 1.0))
    w, V = w[ok], V[:, ok]
    q = V[: lin.n_free]
    if lin.basis is not None:
        q = lin.basis @ q
    # discard eigenvectors that live in the aerodynamic states only (lag poles); keep modes
    # with a structural part, normalised
    sn = np.linalg.norm(q, axis=0)
    vn = np.linalg.norm(V, axis=0)
    structural = sn > 1e-6 * vn
    if not keep_real:
        structural &= np.abs(w.imag) > 1e-9
    w, q = w[structural], q[:, structural]
    q = q / np.linalg.norm(q, axis=0)
    order = np.lexsort((w.real, np.abs(w.imag)))
    return Eigen(w[order], q[:, order], speed)
