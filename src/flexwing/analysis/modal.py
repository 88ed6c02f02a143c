"""Natural modes about an equilibrium (or about the undeformed wing).

The tangent stiffness of the static residual at the equilibrium (prestress from
gravity, stores and loads included) and the lumped mass about the deformed state
give K phi = omega^2 M phi.  Each mode is labelled by where its strain energy
lies: flap (vertical shear and flap bending), lag (chordwise shear and lag
bending), twist, or axial; its order counts modes of the same kind.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from flexwing.analysis.static import build_static_system, solve_static
from flexwing.model import Case
from flexwing.numerics import H
from flexwing.results import Mode, ModalResult, StaticResult
from flexwing.structure.beam import mass_matrix_blocks, strains

KINDS = ("flap", "lag", "twist", "axial")
_GROUPS = {"lag": (0, 5), "axial": (1,), "flap": (2, 3), "twist": (4,)}


def mass_matrix(beam, state) -> np.ndarray:
    """Dense mass matrix on the free DOFs (root removed)."""
    blocks = mass_matrix_blocks(beam, state)[1:]
    return sla.block_diag(*blocks)


def strain_energy_fractions(beam, state, shape: np.ndarray) -> dict[str, float]:
    """Fractions of the modal strain energy by kind, for a nodal shape (n_node, 6)."""
    deps = strains(beam, state.perturbed(1j * H * shape)).imag / H
    w = np.einsum("e,ei,ei->i", beam.L0, deps, np.einsum("eij,ej->ei", beam.C, deps))
    total = w.sum()
    if total <= 0:
        return {k: 0.0 for k in KINDS}
    return {k: float(w[list(idx)].sum() / total) for k, idx in _GROUPS.items()}


def label_modes(freqs, shapes, beam, state):
    kinds = []
    fractions = []
    for phi in shapes:
        fr = strain_energy_fractions(beam, state, phi)
        fractions.append(fr)
        kinds.append(max(fr, key=fr.get))
    counts = {k: 0 for k in KINDS}
    orders = []
    for k in kinds:
        counts[k] += 1
        orders.append(counts[k])
    return kinds, orders, fractions


def solve_modes(case: Case, *, n: int = 10, undeformed: bool = False, about: StaticResult | None = None) -> ModalResult:
    """The ``n`` lowest natural modes about the static equilibrium of the case.

    ``undeformed=True`` takes them about the reference (no prestress); ``about``
    takes them about a given equilibrium (which must have converged).  The modes are in vacuo:
    at a flight speed the aerodynamic loads prestress the wing, but their stiffness and damping
    are left to the aeroelastic eigenproblem (:mod:`flexwing.analysis.stability`).
    """
    from flexwing.errors import ConvergenceError

    if undeformed:
        system = build_static_system(case, aerodynamics=False)
        state = system.reference_state()
        eq = None
        K = system.jacobian(state, 0.0)
    else:
        eq = about if about is not None else solve_static(case)
        if not eq.converged:
            raise ConvergenceError(f"the static equilibrium did not converge: {eq.message}", result=eq)
        # in vacuo modes about the deformed wing: the prestress of the air is in the state, its
        # stiffness is not (that belongs to the aeroelastic eigenproblem, analysis.stability)
        system = build_static_system(case, speed=eq.speed, linear_structure=eq.linear_structure, beam=eq.beam,
                                     aerodynamics=False)
        state = eq.state
        K = system.jacobian(state, 1.0)
    beam = system.beam
    K = K.toarray()
    M = mass_matrix(beam, state)
    asym = np.abs(K - K.T).max() / max(np.abs(K).max(), 1e-300)
    n = min(n, K.shape[0])
    if asym < 1e-6:
        w2, V = sla.eigh(0.5 * (K + K.T), M, subset_by_index=[0, n - 1])
    else:
        w2, V = sla.eig(K, M)
        keep = np.isfinite(w2)
        w2, V = w2[keep].real, V[:, keep].real
        order = np.argsort(w2)[:n]
        w2, V = w2[order], V[:, order]
    freqs = np.sqrt(np.maximum(w2, 0.0)) / (2 * np.pi)
    shapes = []
    for j in range(V.shape[1]):
        phi = np.zeros((beam.n_node, 6))
        phi[1:] = V[:, j].reshape(-1, 6)
        scale = np.abs(phi[:, :3]).max()
        if scale == 0:
            scale = np.abs(phi).max()
        k = np.unravel_index(np.argmax(np.abs(phi)), phi.shape)
        phi = phi / scale * np.sign(phi[k])
        shapes.append(phi)
    kinds, orders, fractions = label_modes(freqs, shapes, beam, state)
    modes = tuple(
        Mode(float(f), k, o, s, fr) for f, k, o, s, fr in zip(freqs, kinds, orders, shapes, fractions)
    )
    return ModalResult(modes=modes, equilibrium=eq, undeformed=undeformed, beam=beam)
