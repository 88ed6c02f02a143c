"""The one residual of the structure: R = f_int(q) - lam * f_ext(q), on the free DOFs.

The root node is clamped (its six DOFs are removed); every other node has three
translations and three spatial spins.  ``extra_loads`` (for example the
aerodynamic strip loads of :mod:`flexwing.coupling`) is any complex-safe function
of the beam state that couples only the two nodes of an element, so the same
colouring serves the Jacobian.  A linear structural model (small displacements:
``f_int = K0 u``, rotations as additive rotation vectors) is the same residual
with the internal forces linearised about the reference.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Callable, Optional

import numpy as np
import scipy.sparse as sp

from flexwing.model import Case
from flexwing.numerics import ColouredPattern, cs_jacobian
from flexwing.structure.beam import BeamState, external_forces, internal_forces
from flexwing.structure.mesh import BeamModel, build_beam
from flexwing.structure.rotations import quat_from_rotvec


@dataclass(frozen=True, eq=False)
class LinearBeamState(BeamState):
    """State of the linear structural model: rotations kept as additive rotation vectors."""

    theta: np.ndarray = None

    @staticmethod
    def reference(beam: BeamModel) -> "LinearBeamState":
        theta = np.zeros((beam.n_node, 3))
        return LinearBeamState(beam.X0.copy(), quat_from_rotvec(theta), theta)

    def perturbed(self, delta):
        th = self.theta + delta[..., 3:]
        return LinearBeamState(self.x + delta[..., :3], quat_from_rotvec(th), th)

    def updated(self, delta):
        return self.perturbed(delta)


@lru_cache(maxsize=32)
def structural_pattern(n_node: int) -> ColouredPattern:
    """Coloured pattern of the structural tangent on the free DOFs (cached per mesh size)."""
    return ColouredPattern.from_pattern(node_pattern(n_node))


def node_pattern(n_node: int, bandwidth: int = 1) -> sp.csr_matrix:
    """Block pattern (6x6 blocks) of node-to-node coupling within ``bandwidth``, free nodes only."""
    n_free = n_node - 1
    blocks = sp.diags([np.ones(n_free - abs(k)) for k in range(-bandwidth, bandwidth + 1)],
                      list(range(-bandwidth, bandwidth + 1)), shape=(n_free, n_free))
    return sp.kron(blocks, np.ones((6, 6)), format="csr")


@lru_cache(maxsize=32)
def _full_pattern(n: int) -> ColouredPattern:
    blocks = sp.diags([np.ones(n - abs(k)) for k in (-1, 0, 1)], [-1, 0, 1], shape=(n, n))
    return ColouredPattern.from_pattern(sp.kron(blocks, np.ones((6, 6)), format="csr"))


class StructuralSystem:
    """Residual, tangent and state updates of the clamped beam under gravity, point and extra loads."""

    def __init__(
        self,
        case: Case,
        *,
        beam: BeamModel | None = None,
        extra_loads: Optional[Callable[[BeamState], np.ndarray]] = None,
        linear: bool = False,
        gravity: bool = True,
        point_loads: bool = True,
    ):
        self.case = case
        self.beam = beam if beam is not None else build_beam(case)
        self.extra_loads = extra_loads
        self.linear = linear
        self.gravity_scale = 1.0 if gravity else 0.0
        self.load_scale = 1.0 if point_loads else 0.0
        n = self.beam.n_node
        self.n_free = 6 * (n - 1)
        self.pattern = structural_pattern(n)
        self._K0 = None
        if linear:
            ref = BeamState.reference(self.beam)
            self._K0 = self._full_jacobian(lambda s: internal_forces(self.beam, s), ref, full=True)

    # ---- states ---------------------------------------------------------------------------
    def reference_state(self) -> BeamState:
        return (LinearBeamState if self.linear else BeamState).reference(self.beam)

    def expand(self, d: np.ndarray) -> np.ndarray:
        """Free-DOF vector(s) (..., n_free) -> (..., n_node, 6) with a zero root."""
        full = np.zeros(d.shape[:-1] + (self.beam.n_node, 6), dtype=d.dtype)
        full[..., 1:, :] = d.reshape(d.shape[:-1] + (-1, 6))
        return full

    def update(self, state: BeamState, dq: np.ndarray) -> BeamState:
        return state.updated(self.expand(dq))

    def increment_norm(self, dq: np.ndarray) -> float:
        """Size of a correction: translations over the span, rotations in rad."""
        d = dq.reshape(-1, 6)
        return float(max(np.abs(d[:, :3]).max(initial=0.0) / self.case.wing.span, np.abs(d[:, 3:]).max(initial=0.0)))

    # ---- forces ---------------------------------------------------------------------------
    def internal(self, state: BeamState) -> np.ndarray:
        if not self.linear:
            return internal_forces(self.beam, state)
        u = np.concatenate((state.x - self.beam.X0, state.theta), axis=-1)
        u = u.reshape(u.shape[:-2] + (-1,))
        return (u @ self._K0.T).reshape(u.shape[:-1] + (-1, 6))

    def external(self, state: BeamState) -> np.ndarray:
        f = external_forces(self.beam, state, gravity_scale=self.gravity_scale, load_scale=self.load_scale)
        if self.extra_loads is not None:
            f = f + self.extra_loads(state)
        return f

    def residual(self, state: BeamState, lam: float = 1.0):
        """(R on the free DOFs, force scale for the convergence test)."""
        fi = self.internal(state)
        fe = lam * self.external(state)
        R = (fi - fe)[1:].reshape(-1)
        scale = max(np.linalg.norm(fe[1:]), np.linalg.norm(fi[1:]))
        return R, float(scale)

    def jacobian(self, state: BeamState, lam: float = 1.0) -> sp.csc_matrix:
        """Exact tangent dR/dq on the free DOFs (complex step, coloured)."""

        def fun(D):  # a batch of perturbations, one per colour
            s = state.perturbed(self.expand(D))
            r = (self.internal(s) - lam * self.external(s))[..., 1:, :]
            return r.reshape(r.shape[:-2] + (-1,))

        return cs_jacobian(fun, self.pattern, batched=True)

    def _full_jacobian(self, forces, state, full=False):
        pat = _full_pattern(self.beam.n_node)

        def fun(D):
            f = forces(state.perturbed(D.reshape(D.shape[:-1] + (-1, 6))))
            return f.reshape(f.shape[:-2] + (-1,))

        return cs_jacobian(fun, pat, batched=True)
