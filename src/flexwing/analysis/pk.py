"""Exact Theodorsen lift deficiency in the linearised stability analysis (p-k method).

The ``wagner`` and ``riso`` strip models carry Jones' two-lag approximation of the Wagner
function: per strip, x1 and x2 make the effective angle

    alpha_E = alpha_34 (1 - A1 - A2) + x1 + x2,    dx_i/dt = b_i / T_u (A_i alpha_34 - x_i),

which, for motion e^(s t) with p = s T_u, is alpha_E = R(p) alpha_34 with

    R(p) = 1 - A1 p / (p + b1) - A2 p / (p + b2),

Jones' fit of Theodorsen's C(k) = H1(k) / (H1(k) + i H0(k)) (Hankel functions of the second
kind) at p = i k.  Everything else of the linearised system B y' = A y
(:mod:`flexwing.system.linear`) is unchanged by the choice.  Eliminating x1 and x2 of
every strip leaves the reduced system on the other states r (structure, and x3, x4 of ``riso``)

    s B_rr y = [A_rr + sum_e c_e g_e^T (R(s T_u,e) - (1 - A1 - A2))] y,

where c_e is the column through which alpha_E of strip e enters (the x1 and x2 columns of A,
equal) and g_e^T alpha_34's row (the x1 row of A over A1 b1 / T_u).  Putting C(k) for R
gives the exact lift deficiency for harmonic motion; the p-k method solves the eigenvalue
problem for each mode with k = omega T_u,e taken from its own frequency omega, iterated to
a fixed point.  It is exact where the motion is harmonic (Re s = 0): at a flutter crossing.
Taking R(i k) instead of C(k) in the same iteration must reproduce the state-space flutter
speed, which is how this reduction is verified.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
import scipy.linalg as sla
import scipy.special as ss

from flexwing.results.flutter import REAL_TOL
from flexwing.solvers.eigen import Eigen
from flexwing.system.linear import LinearSystem
from flexwing.errors import ConvergenceError, InputError

LIFT_DEFICIENCIES = ("jones", "theodorsen")


def theodorsen(k) -> np.ndarray:
    """Theodorsen's function C(k) = H1(k) / (H1(k) + i H0(k)) (second-kind Hankel functions) for
    reduced frequency k = omega b / U; C(0) = 1, C(-k) = conj C(k)."""
    k = np.asarray(k, dtype=float)
    out = np.ones(k.shape, dtype=complex)
    big = np.abs(k) > 1e-12
    ka = np.abs(k[big])
    H1, H0 = ss.hankel2(1, ka), ss.hankel2(0, ka)
    c = H1 / (H1 + 1j * H0)
    out[big] = np.where(k[big] < 0, np.conj(c), c)
    return out


def jones_function(constants) -> Callable[[np.ndarray], np.ndarray]:
    """R(i k) of the model's constants: the state-space models' own lift deficiency."""
    A1, A2, b1, b2 = constants.A1, constants.A2, constants.b1, constants.b2

    def R(k):
        p = 1j * np.asarray(k, dtype=float)
        return 1.0 - A1 * p / (p + b1) - A2 * p / (p + b2)

    return R


def require_lag_states(model) -> None:
    """The p-k reduction needs the Wagner lag states x1, x2 (``wagner``, ``riso``)."""
    from flexwing.aero.models import _LagStates

    if not isinstance(getattr(model, "base", model), _LagStates):
        raise InputError("lift_deficiency", f"the exact Theodorsen function replaces the Wagner lag states, "
                                            f"which the {model.name!r} model does not have",
                         value="theodorsen", hint="use aero model wagner or riso")


@dataclass(frozen=True, eq=False)
class CirculatoryReduction:
    """The linearised system with the x1, x2 states of every strip eliminated (see module)."""

    A_rr: np.ndarray
    B_inv: np.ndarray  # inverse of B_rr (block diagonal: I, M^-1, I)
    columns: np.ndarray  # (n_r, n_strip) c_e
    rows: np.ndarray  # (n_strip, n_r) g_e^T
    T_u: np.ndarray  # (n_strip,) b / U_r of each strip
    direct: float  # 1 - A1 - A2
    n_free: int
    basis: np.ndarray | None

    @classmethod
    def from_linear(cls, lin: LinearSystem, model) -> "CirculatoryReduction":
        require_lag_states(model)
        c = model.constants
        ns, nf = model.n_states, lin.n_free
        A = lin.A
        n_strip = lin.n_aero // ns
        i1 = 2 * nf + ns * np.arange(n_strip)
        i2 = i1 + 1
        keep = np.setdiff1d(np.arange(A.shape[0]), np.concatenate((i1, i2)))
        T_u = c.b1 / -A[i1, i1]
        if not np.all(np.isfinite(T_u)) or np.any(T_u <= 0):
            raise ValueError("the x1 rows are not Jones lag rows")
        cols1, cols2 = A[np.ix_(keep, i1)], A[np.ix_(keep, i2)]
        rows1 = A[np.ix_(i1, keep)] / (c.b1 * c.A1 / T_u)[:, None]
        rows2 = A[np.ix_(i2, keep)] / (c.b2 * c.A2 / T_u)[:, None]
        scale_c, scale_r = max(np.abs(cols1).max(), 1e-300), max(np.abs(rows1).max(), 1e-300)
        if (np.abs(cols1 - cols2).max() > 1e-8 * scale_c or np.abs(rows1 - rows2).max() > 1e-6 * scale_r
                or not np.allclose(c.b2 / -A[i2, i2], T_u, rtol=1e-10)):
            raise ValueError("the linearised strips do not have the Jones lag structure")
        B_inv = np.eye(keep.size)
        B_inv[nf:2 * nf, nf:2 * nf] = sla.inv(lin.M)
        return cls(A[np.ix_(keep, keep)], B_inv, cols1, rows1, T_u, 1.0 - c.A1 - c.A2, nf, lin.basis)

    def matrix(self, omega: float, function) -> np.ndarray:
        """B_rr^-1 [A_rr + sum_e c_e g_e^T (F(omega T_u,e) - (1 - A1 - A2))]."""
        factor = np.asarray(function(abs(omega) * self.T_u)) - self.direct
        return self.B_inv @ (self.A_rr + (self.columns * factor[None, :]) @ self.rows)

    def structural(self, V: np.ndarray) -> np.ndarray:
        q = V[: self.n_free]
        return q if self.basis is None else self.basis @ q


def pk_eigen(lin: LinearSystem, model, start: Eigen, *, function=theodorsen, tol: float = 1e-9,
             max_iter: int = 60, n_modes: int | None = None) -> Eigen:
    """Eigenvalues of the p-k method with lift deficiency ``function`` (default: exact C(k)).

    Each oscillatory eigenvalue of ``start`` (the state-space eigenvalues of ``lin``) is
    iterated until the frequency at which C is taken is the mode's own (to ``tol``), the
    ``n_modes`` lowest in frequency if given; real eigenvalues are those of the quasi-steady
    limit k = 0 (where C = R = 1).  Raises
    :class:`ConvergenceError` naming the mode when a fixed point is not found."""
    red = CirculatoryReduction.from_linear(lin, model)
    vals, vecs = [], []
    # real (non-oscillatory) structural eigenvalues: k = 0
    w0, V0 = sla.eig(red.matrix(0.0, function))
    q0 = red.structural(V0)
    real = (np.abs(w0.imag) <= REAL_TOL * np.maximum(np.abs(w0), 1.0)) & np.isfinite(w0)
    real &= np.linalg.norm(q0, axis=0) > 1e-6 * np.linalg.norm(V0, axis=0)
    for j in np.flatnonzero(real):
        vals.append(complex(w0[j].real))
        vecs.append(q0[:, j])
    osc = np.abs(start.values.imag) > REAL_TOL * np.maximum(np.abs(start.values), 1.0)
    if n_modes is not None:  # start is sorted by frequency
        osc &= np.cumsum(osc) <= n_modes
    for s0, v0 in zip(start.values[osc], start.vectors[:, osc].T):
        s, v = _pk_mode(red, function, complex(s0), v0, tol, max_iter, start.speed)
        vals.append(s)
        vecs.append(v)
    vals = np.array(vals, dtype=complex)
    Q = np.array(vecs, dtype=complex).T.reshape(start.vectors.shape[0], len(vecs))
    Q = Q / np.maximum(np.linalg.norm(Q, axis=0), 1e-300)
    order = np.lexsort((vals.real, np.abs(vals.imag)))
    return Eigen(vals[order], Q[:, order], start.speed)


def _pk_mode(red: CirculatoryReduction, function, s0: complex, v0: np.ndarray, tol, max_iter, speed):
    """Fixed point omega = Im s(omega) for the mode that starts at (s0, v0), secant-accelerated.

    At each omega the eigenpair is continued from the previous one by Rayleigh-quotient
    iteration (shifted inverse iteration: it converges to the eigenvalue nearest the shift),
    so the mode cannot jump to another branch between nearby frequencies."""
    x = np.linalg.lstsq(red.basis, v0, rcond=None)[0] if red.basis is not None else v0
    v = np.zeros(red.A_rr.shape[0], dtype=complex)
    v[: red.n_free] = x
    v[red.n_free:2 * red.n_free] = s0 * x  # velocities of e^(s t)

    def eigpair(omega, s, v):
        E = red.matrix(omega, function)
        eye = np.eye(E.shape[0])
        s_in = s
        for _ in range(20):
            try:
                lu = sla.lu_factor(E - s * eye, check_finite=False)
            except (ValueError, np.linalg.LinAlgError):
                return s, v  # the shift is an eigenvalue to machine precision
            y = sla.lu_solve(lu, v, check_finite=False)
            ny = np.linalg.norm(y)
            if not np.isfinite(ny) or ny == 0.0:
                return s, v
            v = y / ny
            s_new = np.vdot(v, E @ v)
            if abs(s_new - s) <= 1e-13 * max(abs(s), 1.0):
                return s_new, v
            s = s_new
        # slow (a nearly defective pair, two modes about to coalesce): the dense eigenproblem,
        # the eigenvalue nearest the incoming one
        w, V = sla.eig(E, check_finite=False)
        j = int(np.argmin(np.abs(w - s_in)))
        return w[j], V[:, j] / np.linalg.norm(V[:, j])

    omega = abs(s0.imag)
    s, v = eigpair(omega, complex(s0), v)
    h = abs(s.imag) - omega
    prev = None
    for _ in range(max_iter):
        if abs(h) <= tol * max(omega, 1.0):
            q = red.structural(v)
            return complex(s.real, abs(s.imag)), q / max(np.linalg.norm(q), 1e-300)
        if prev is not None and prev[1] != h:
            step = -h * (omega - prev[0]) / (h - prev[1])
            nxt = omega + step if 0.0 < omega + step < 4.0 * omega + 1.0 else omega + h
        else:
            nxt = omega + h
        prev = (omega, h)
        omega = nxt
        s, v = eigpair(omega, s, v)
        h = abs(s.imag) - omega
    raise ConvergenceError(
        f"p-k iteration did not converge at U = {speed:.6g} m/s for the mode starting at "
        f"{abs(s0.imag) / (2 * np.pi):.4g} Hz: after {max_iter} iterations the mode's frequency and the one "
        f"of the lift deficiency differ by {abs(h):.3g} rad/s")
