"""Linearised aeroelastic stability about an equilibrium.

The same residual as every other analysis, now with velocities and aerodynamic lag
states: for the free structural DOFs q (translations and spins), their rates v
(velocities and angular velocities) and the strip states X,

    M(q) v' + C_s v + f_int(q) - f_grav(q) - f_aero(q, v, X) = 0
    X' = G(q, v, X)

Linearised about (q_eq, v = 0, X_eq) — gyroscopic terms vanish there — this is the
first-order system  B y' = A y,  y = [dq, dv, dX],

    A = [[0, I, 0], [-K, -(C_s + C_a), -K_X], [G_q, G_v, G_X]],   B = diag(I, M, I)

with every block taken by complex step of the residual (exact); M includes the flat plate's
apparent mass when the case asks for it (``aero.apparent_mass``).  Its eigenvalues
s = sigma + i omega give frequencies |omega|/2 pi and damping ratios -sigma/|s|.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from flexwing.analysis.modal import mass_matrix
from flexwing.analysis.system import StructuralSystem
from flexwing.coupling import StripTheory
from flexwing.errors import InputError
from flexwing.numerics import ColouredPattern, cs_jacobian


@dataclass(frozen=True, eq=False)
class LinearSystem:
    """B y' = A y with y = [eta, eta', dX]; the displacements are q = basis @ eta."""

    A: np.ndarray
    B: np.ndarray
    n_free: int  # size of the structural coordinates eta (modal or nodal)
    n_aero: int
    K: np.ndarray
    M: np.ndarray
    basis: np.ndarray | None = None  # (n_dof, n_free) modal basis, None for nodal coordinates


@lru_cache(maxsize=32)
def coloured_pattern(n_node: int, n_s: int) -> ColouredPattern:
    return ColouredPattern.from_pattern(_pattern(n_node, n_s))


def _pattern(n_node, n_s: int) -> sp.csr_matrix:
    """Sparsity of [r_s; Xdot] with respect to [dq, dv, dX] (elements form a chain).

    ``n_node`` may also be the BeamModel itself."""
    n_node = getattr(n_node, "n_node", n_node)
    n_e = n_node - 1
    nf = n_node - 1
    node_node = sp.diags([np.ones(nf - abs(k)) for k in (-1, 0, 1)], [-1, 0, 1], shape=(nf, nf))
    # element e touches free nodes e-1 and e (node index minus one), when they exist
    rows, cols = [], []
    for e in range(n_e):
        for nd in (e, e + 1):
            if nd >= 1:
                rows.append(nd - 1)
                cols.append(e)
    node_elem = sp.csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(nf, n_e))
    blk6 = np.ones((6, 6))
    qq = sp.kron(node_node, blk6)
    if n_s == 0:
        return sp.hstack([qq, qq]).tocsr()
    qX = sp.kron(node_elem, np.ones((6, n_s)))
    Xq = sp.kron(node_elem.T, np.ones((n_s, 6)))
    XX = sp.kron(sp.eye(n_e), np.ones((n_s, n_s)))
    top = sp.hstack([qq, qq, qX])
    bottom = sp.hstack([Xq, Xq, XX])
    return sp.vstack([top, bottom]).tocsr()


class AeroelasticOperator:
    """Builds the linearised first-order system of a wing at a speed about a given state."""

    def __init__(self, case, beam, model, *, speed: float, gravity: bool = True):
        self.case = case
        self.beam = beam
        self.model = model
        self.speed = float(speed)
        self.structure = StructuralSystem(case, beam=beam, gravity=gravity)
        self.strips = StripTheory(case, beam, model, speed=speed) if speed > 0 else None
        self.n_s = model.n_states if self.strips is not None else 0
        self.pattern = coloured_pattern(beam.n_node, self.n_s)

    def steady_states(self, state):
        if self.n_s == 0:
            return np.zeros((self.beam.n_elem, 0))
        kin = self.strips.kinematics(state)
        return np.asarray(self.model.steady_state(kin.inp)).real

    def residual(self, state, X_eq, z, gust=None):
        """[r_s; X'] at the perturbation z (..., 2 n_free + n_aero); leading axes batch.

        ``gust`` (..., n_elem): a vertical air velocity (m/s, up) at each strip."""
        st = self.structure
        nf = st.n_free
        batch = z.shape[:-1]
        s = state.perturbed(st.expand(z[..., :nf]))
        vv = st.expand(z[..., nf:2 * nf])
        r = st.internal(s) - st.external(s)
        out_X = None
        if self.strips is not None:
            X = X_eq + z[..., 2 * nf:].reshape(batch + X_eq.shape) if self.n_s else None
            air = None
            if gust is not None:
                def air(pos, w=gust):
                    out = np.zeros(np.broadcast_shapes(pos.shape, w.shape + (3,)), dtype=complex)
                    out[..., 2] = w
                    return out
            f, dX, _, _ = self.strips.evaluate(s, vv[..., :3], vv[..., 3:], X, gust=air)
            r = r - f
            if self.n_s:
                out_X = dX.reshape(batch + (-1,))
        r = r[..., 1:, :].reshape(batch + (-1,))
        return r if out_X is None else np.concatenate((r, out_X), axis=-1)

    def linearise(self, state, *, damping: np.ndarray | None = None, basis: np.ndarray | None = None,
                  M: np.ndarray | None = None, damping_reduced: np.ndarray | None = None) -> LinearSystem:
        """The first-order system about ``state``; with ``basis`` (n_dof, k) the structure is
        projected on those modes (Galerkin), the aerodynamic states are kept in full.
        ``damping`` is the structural damping matrix on the nodal DOFs, ``damping_reduced``
        the same already projected on ``basis``."""
        X_eq = self.steady_states(state)
        nq = self.structure.n_free
        J = cs_jacobian(lambda z: self.residual(state, X_eq, z), self.pattern, batched=True).toarray()
        na = X_eq.size
        K = J[:nq, :nq]
        Ca = J[:nq, nq:2 * nq]
        KX = J[:nq, 2 * nq:]
        G = J[nq:, :]
        M = mass_matrix(self.beam, state) if M is None else M
        if self.strips is not None and self.strips.apparent_mass:
            M = M + sla.block_diag(*self.strips.apparent_mass_blocks(state)[1:])
        C = Ca + (damping if damping is not None else 0.0)
        nf = nq
        if basis is not None:
            P = basis
            K, C, M, KX = P.T @ K @ P, P.T @ C @ P, P.T @ M @ P, P.T @ KX
            if damping_reduced is not None:
                C = C + damping_reduced
            if na:
                G = np.concatenate((G[:, :nq] @ P, G[:, nq:2 * nq] @ P, G[:, 2 * nq:]), axis=1)
            nf = P.shape[1]
        n = 2 * nf + na
        A = np.zeros((n, n))
        A[:nf, nf:2 * nf] = np.eye(nf)
        A[nf:2 * nf, :nf] = -K
        A[nf:2 * nf, nf:2 * nf] = -C
        if na:
            A[nf:2 * nf, 2 * nf:] = -KX
            A[2 * nf:, :] = G
        B = np.eye(n)
        B[nf:2 * nf, nf:2 * nf] = M
        return LinearSystem(A, B, nf, na, K, M, basis)


    def gust_input(self, state, lin: LinearSystem) -> np.ndarray:
        """The input matrix of strip gusts: B y' = A y + F w, w (n_elem,) the vertical gust
        velocity at each strip's three-quarter chord, F (n, n_elem) by complex step."""
        from flexwing.numerics import H

        if self.strips is None:
            raise InputError("speed", "a gust response needs aerodynamics (speed > 0)", value=self.speed)
        X_eq = self.steady_states(state)
        n_e = self.beam.n_elem
        nq = self.structure.n_free
        z = np.zeros((n_e, 2 * nq + X_eq.size))
        J = self.residual(state, X_eq, z, gust=1j * H * np.eye(n_e)).imag.T / H  # (n_rows, n_elem)
        F_q, F_X = -J[:nq], J[nq:]  # M v' = -r  and  X' = G
        if lin.basis is not None:
            F_q = lin.basis.T @ F_q
        nf = lin.n_free
        return np.concatenate((np.zeros((nf, n_e)), F_q, F_X), axis=0)


def modal_basis(K_struct: np.ndarray, M: np.ndarray, n: int):
    """The ``n`` lowest undamped modes (omega^2, Phi) of (K, M), mass-normalised."""
    n = min(n, K_struct.shape[0])
    w2, Phi = sla.eigh(0.5 * (K_struct + K_struct.T), M, subset_by_index=[0, n - 1])
    return w2, Phi


def structural_damping(case, K_struct: np.ndarray, M: np.ndarray, modes=None, *, beam=None,
                       state=None) -> np.ndarray | None:
    """Damping matrix from the case: modal ratios about (K, M) and/or Rayleigh.

    C = M Phi diag(2 zeta_i omega_i) Phi^T M over the damped modes, so that each of them has
    exactly its ratio zeta_i.  The ratios are the case's ``damping.ratios`` for the lowest modes in
    frequency order, or, with ``damping.flap_ratio`` / ``lag_ratio`` / ``twist_ratio``, the ratio
    of each mode's kind (its largest strain-energy share, :func:`flexwing.analysis.modal.label_modes`;
    that needs ``beam`` and ``state``, the configuration of K and M) for the lowest
    ``damping.kind_modes`` modes.  ``modes`` = (omega^2, Phi), mass-normalised, if already
    computed (enough of them)."""
    d = case.damping
    C = None
    by_kind = d.by_kind
    if d.ratios or by_kind:
        n = min(len(d.ratios) if not by_kind else d.kind_modes, K_struct.shape[0])
        if modes is not None and modes[1].shape[1] >= n:
            w2, Phi = modes[0][:n], modes[1][:, :n]
        else:
            w2, Phi = sla.eigh(0.5 * (K_struct + K_struct.T), M, subset_by_index=[0, n - 1])
        if by_kind:
            if beam is None or state is None:
                raise ValueError("damping ratios by mode kind need the beam and the state of K and M")
            from flexwing.analysis.modal import label_modes

            shapes = np.zeros((n, beam.n_node, 6))
            shapes[:, 1:] = Phi.T.reshape(n, -1, 6)
            kinds, _, _ = label_modes(None, shapes, beam, state)
            zeta = np.array([by_kind.get(k, 0.0) for k in kinds])
        else:
            zeta = np.asarray(d.ratios[:n])
        w = np.sqrt(np.maximum(w2, 0.0))
        MPhi = M @ Phi
        C = MPhi @ np.diag(2.0 * zeta * w) @ MPhi.T
    if d.rayleigh_mass or d.rayleigh_stiffness:
        R = d.rayleigh_mass * M + d.rayleigh_stiffness * K_struct
        C = R if C is None else C + R
    return C


@dataclass(frozen=True, eq=False)
class Eigen:
    """Eigenvalues (rad/s) and structural parts of the eigenvectors, sorted by frequency."""

    values: np.ndarray  # (k,) complex
    vectors: np.ndarray  # (n_free, k) complex: displacement part
    speed: float

    @property
    def frequency_hz(self) -> np.ndarray:
        return np.abs(self.values.imag) / (2 * np.pi)

    @property
    def damping_ratio(self) -> np.ndarray:
        return -self.values.real / np.maximum(np.abs(self.values), 1e-300)


def eigen(lin: LinearSystem, speed: float, *, keep_real: bool = True) -> Eigen:
    """Eigenvalues of B y' = A y with Im >= 0 (one of each conjugate pair) and finite."""
    # B = diag(I, M, I): solve with M once and take the standard eigenproblem (faster than QZ)
    nf = lin.n_free
    A = lin.A.copy()
    A[nf:2 * nf] = sla.solve(lin.M, A[nf:2 * nf], assume_a="pos")
    w, V = sla.eig(A, overwrite_a=True, check_finite=False)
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
