"""The residual linearised about an equilibrium: M, C, K, the aerodynamic blocks and the gust input.

For the unknowns q, their rates v and the strip states X, the one residual
(:mod:`flexwing.system.residual`) linearised about (q_eq, v = 0, X_eq) — gyroscopic terms
vanish there — is the first-order system  B y' = A y,  y = [dq, dv, dX],

    A = [[0, I, 0], [-K, -(C_s + C_a), -K_X], [G_q, G_v, G_X]],   B = diag(I, M, I)

with every block taken by complex step of the residual (exact); M is the mass matrix of the
unknowns, with the flat plate's apparent mass when the case asks for it (``aero.apparent_mass``).
With a basis P (in vacuo modes) the structure is projected (Galerkin), the strip states kept
in full.  The gust input is F with  B y' = A y + F w,  w the vertical gust at each strip.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexwing.errors import InputError
from flexwing.numerics import H, cs_jacobian
from flexwing.structure.beam import BeamState, mass_matrix_blocks
from flexwing.system.residual import Residual
from flexwing.system.sparsity import stability_pattern


@dataclass(frozen=True, eq=False)
class LinearSystem:
    """B y' = A y with y = [eta, eta', dX]; the displacements are q = basis @ eta."""

    A: np.ndarray
    B: np.ndarray
    n_free: int  # size of the structural coordinates eta (modal or nodal)
    n_aero: int
    K: np.ndarray
    M: np.ndarray
    basis: np.ndarray | None = None  # (n_dof, n_free) modal basis, None for the unknowns themselves


def linearisation_residual(residual: Residual, state: BeamState, X_eq: np.ndarray, z: np.ndarray, gust=None):
    """[R; Xdot] at the perturbation z (..., 2 n_dof + n_aero) of [q, v, X] about (state, 0, X_eq);
    leading axes batch.  ``gust`` (..., n_strip): a vertical air velocity (m/s, up) at each strip."""
    nq = residual.n_dof
    batch = z.shape[:-1]
    s = residual.perturbed(state, z[..., :nq])
    X = X_eq + z[..., 2 * nq:].reshape(batch + X_eq.shape) if residual.n_states else None
    air = None if gust is None else _vertical_air(gust)
    r, r_X, _ = residual.evaluate(s, z[..., nq:2 * nq], None, X, None, gust=air, damping=False)
    if residual.n_states:
        return np.concatenate((r, -r_X), axis=-1)  # Xdot = G at the perturbed point
    return r


def _vertical_air(w: np.ndarray):
    """The air velocity field of a vertical gust ``w`` (..., n_strip) at the strips, as the residual
    asks for it (a function of the positions)."""

    def air(pos):
        out = np.zeros(np.broadcast_shapes(pos.shape, w.shape + (3,)), dtype=complex)
        out[..., 2] = w
        return out

    return air


def linearise(residual: Residual, state: BeamState, *, damping: np.ndarray | None = None,
              basis: np.ndarray | None = None, M: np.ndarray | None = None,
              damping_reduced: np.ndarray | None = None) -> LinearSystem:
    """The first-order system about ``state`` at rest; with ``basis`` (n_dof, k) the structure is
    projected on those modes (Galerkin), the aerodynamic states are kept in full.  ``damping`` is
    the structural damping matrix on the unknowns, ``damping_reduced`` the same already projected
    on ``basis``."""
    X_eq = residual.steady_states(state)
    nq = residual.n_dof
    strips = residual.strips
    elements = strips.elements if strips is not None else np.zeros(0, int)
    pattern = stability_pattern(residual.topology, elements, residual.n_states, coupled=residual.coupled_strips)
    J = cs_jacobian(lambda z: linearisation_residual(residual, state, X_eq, z), pattern, batched=True).toarray()
    na = X_eq.size if residual.n_states else 0
    K = J[:nq, :nq]
    Ca = J[:nq, nq:2 * nq]
    KX = J[:nq, 2 * nq:]
    G = J[nq:, :]
    M = residual.mass_matrix(state) if M is None else M
    if strips is not None and strips.apparent_mass:
        M = M + residual.added_mass_matrix(state)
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


def gust_input(residual: Residual, state: BeamState, lin: LinearSystem) -> np.ndarray:
    """The input matrix of strip gusts: B y' = A y + F w, w (n_strip,) the vertical gust velocity
    at each strip's three-quarter chord, F (n, n_strip) by complex step."""
    if residual.strips is None:
        raise InputError("speed", "a gust response needs aerodynamics (speed > 0)", value=residual.speed)
    X_eq = residual.steady_states(state)
    n_e = residual.strips.n_strips
    nq = residual.n_dof
    z = np.zeros((n_e, 2 * nq + (X_eq.size if residual.n_states else 0)))
    J = linearisation_residual(residual, state, X_eq, z, gust=1j * H * np.eye(n_e)).imag.T / H  # (rows, n_strip)
    F_q, F_X = -J[:nq], J[nq:]  # M v' = -R  and  X' = G
    if lin.basis is not None:
        F_q = lin.basis.T @ F_q
    nf = lin.n_free
    return np.concatenate((np.zeros((nf, n_e)), F_q, F_X), axis=0)


def chart_matrices(residual: Residual, state: BeamState, *, load_factor: float = 1.0, M: np.ndarray | None = None):
    """(K_y, M_y, T): stiffness and mass of the structure at rest about ``state`` in the strain
    chart y of :mod:`flexwing.system.dynamics` (element strains and rotations), and T = dq/dy.

    In the chart the stiff axial and shear strains of a nearly inextensible beam are coordinates
    of their own, so K_y holds its huge springs on their own rows; K T is taken as directional
    derivatives of the residual along the columns of T (complex step through the chart), never
    from the assembled K, whose rounding in the stiff entries (1e-16 of 1e6 times the bending
    stiffness) would otherwise swamp the lowest eigenvalues.  At an equilibrium K_y = T^T K T.
    ``M``: ``residual.mass_matrix(state)``, if the caller has it already."""
    from flexwing.numerics import H
    from flexwing.solvers.integrator import StepState
    from flexwing.system.dynamics import Dynamics

    n = residual.n_dof
    dyn = Dynamics(residual)
    zero = np.zeros(n)
    X = np.zeros((dyn.X_shape[0], 0))
    s = StepState(0.0, state.x, state.p, zero, zero, zero, X, X, X, None, state.phi)
    y0 = dyn.chart_coordinates(s, zero)
    moved, dq = dyn.configuration(s, y0 + 1j * H * np.eye(n), 0.0, chart=True)
    T = (dq.imag / H).T
    KT = residual.perturbed_rows(moved, load_factor).T
    M = residual.mass_matrix(state) if M is None else M
    return T.T @ KT, T.T @ M @ T, T


def natural_modes(residual: Residual, state: BeamState, n: int, *, load_factor: float = 1.0,
                  symmetric: bool | None = True, M: np.ndarray | None = None):
    """The ``n`` lowest in vacuo modes (omega^2, Phi (n_dof, n) on the unknowns, unit modal mass) of
    the structure of ``residual`` (without air) about ``state``: the one structural eigen solver
    (:func:`flexwing.solvers.eigen.structural_modes`) on the matrices of the strain chart
    (:func:`chart_matrices`), so that the lowest frequencies and shapes are found to round-off.
    ``M``: ``residual.mass_matrix(state)``, if the caller has it already."""
    from flexwing.solvers.eigen import structural_modes

    K_y, M_y, T = chart_matrices(residual, state, load_factor=load_factor, M=M)
    # unknowns without mass (nodes whose mass is all elsewhere) have no mode of their own
    n = min(n, residual.n_dof - _massless_unknowns(residual, state, M))
    if n <= 0:  # not a bad request: a structure without inertia has no dynamics at all
        raise InputError("mass", "the structure carries no mass (every section's and store's is zero): it has no "
                         "natural modes, and no flutter or dynamic response", value=0.0,
                         hint="give the sections a mass (section.mass > 0), or add a [[store]]")
    if _unloaded_free(residual, load_factor):
        w2, V = _free_modes(residual, state, K_y, M_y, n, symmetric)
    else:
        w2, V = structural_modes(K_y, M_y, n, symmetric=symmetric)
    return w2, T @ V


def _massless_unknowns(residual: Residual, state: BeamState, M: np.ndarray | None = None) -> int:
    """How many unknowns carry no mass: the zero rows of the mass matrix on the unknowns (``M``, if
    the caller has it; else, without hinges, those of the free nodes' 6 x 6 blocks, without
    assembling the matrix)."""
    topo = residual.topology
    if M is None and (topo.hinges or residual.beam.consistent is not None):
        M = residual.mass_matrix(state)
    if M is not None:
        return int(np.sum(~np.any(M != 0.0, axis=1)))
    blocks = mass_matrix_blocks(residual.beam, state)[topo.free]
    return int(np.sum(~np.any(blocks != 0.0, axis=-1)))


def _unloaded_free(residual: Residual, load_factor: float) -> bool:
    """A free structure (no clamp) with nothing loading it: its rigid-body motions cost no energy."""
    if residual.topology.fixed.size or residual.strips is not None:
        return False
    if load_factor == 0.0:
        return True
    return not residual.gravity_on and not residual.point_loads and residual.thrust is None \
        and residual.dead_load is None


def _free_modes(residual: Residual, state: BeamState, K_y, M_y, n: int, symmetric):
    """Modes of an unloaded free structure: its six rigid-body motions (chart basis R, their own
    6 x 6 Rayleigh-Ritz problem, whose eigenvalues are the round-off of R^T K R) and the elastic
    modes in the M-orthogonal complement Q of R (Q^T K Q, Q^T M Q), so that the round-off of the
    stiff axial springs in K_y (1e-16 of them) cannot leak into the zero-frequency modes."""
    import scipy.linalg as sla

    from flexwing.solvers.eigen import structural_modes
    from flexwing.solvers.integrator import StepState
    from flexwing.system.dynamics import Dynamics

    nd = residual.n_dof
    zero = np.zeros(nd)
    X = np.zeros((residual.X_shape[0], 0))
    s = StepState(0.0, state.x, state.p, zero, zero, zero, X, X, X, None, state.phi)
    R = Dynamics(residual).rigid_chart_basis(s)
    Q = sla.null_space((M_y @ R).T)  # the M-orthogonal complement of the rigid motions
    Ks = 0.5 * (K_y + K_y.T)
    w2r, a = sla.eigh(R.T @ Ks @ R, R.T @ M_y @ R)
    Vr = R @ a
    m = min(n, nd) - 6
    w2e, b = structural_modes(Q.T @ K_y @ Q, Q.T @ M_y @ Q, max(m, 0), symmetric=symmetric) if m > 0 \
        else (np.zeros(0), np.zeros((Q.shape[1], 0)))
    w2 = np.concatenate((w2r, w2e))[: min(n, nd)]
    V = np.concatenate((Vr, Q @ b), axis=1)[:, : min(n, nd)]
    V = V / np.sqrt(np.einsum("in,ij,jn->n", V, M_y, V))[None, :]
    return w2, V


def structural_matrices(residual: Residual, state: BeamState) -> tuple[np.ndarray, np.ndarray]:
    """(K, M) of the structure at ``state``: the tangent of the residual at rest without the air
    (internal forces, gravity and point loads) and the mass matrix, both on the unknowns (dense).
    ``residual`` should have no aerodynamics (in vacuo)."""
    K = residual.static_jacobian(state).toarray()
    return K, residual.mass_matrix(state)
