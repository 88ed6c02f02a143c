"""The whole-aircraft terms of the residual: thrust forces, and the rigid-body quantities of a
free structure (mass, centre of gravity, inertia, rigid-body motions).

A thrust ``T_k`` at node ``i`` along the unit direction ``d_k`` (global axes of the undeformed
structure) is the nodal force ``T_k R(p_i) d_k`` when it follows the section (a propeller on its
nacelle), ``T_k d_k`` when its direction is fixed; it acts on the reference line, with no
moment about the node.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexwing.structure.rotations import cross, matvec, quat_to_matrix


class ThrustForces:
    """The thrusts of a case on its mesh; :meth:`loads` gives their nodal forces for magnitudes
    given per thrust name (in the order of ``names``)."""

    def __init__(self, case, beam):
        self.names = case.thrust_names()
        self.node = np.array([beam.member(t.at.member).node_at(t.at.eta) for t in case.thrusts], int)
        R0 = _pitch(beam)
        d = np.array([t.direction for t in case.thrusts], float).reshape(-1, 3)
        d = d / np.linalg.norm(d, axis=1)[:, None] if d.size else d
        self.direction = d @ R0.T  # the structure is pitched by flight.root_aoa_deg: so is each thrust line
        self.follower = np.array([t.follower for t in case.thrusts], bool)
        self.group = np.array([self.names.index(t.name) for t in case.thrusts], int)
        self.given = np.array([next((t.magnitude for t in case.thrusts if t.name == n), None) is not None
                               for n in self.names], bool)
        self.defaults = np.array([next(t.magnitude for t in case.thrusts if t.name == n) or 0.0 for n in self.names],
                                 float)

    @property
    def n(self) -> int:
        return len(self.names)

    def loads(self, state, magnitudes) -> np.ndarray:
        """Nodal loads (..., n_node, 6) of thrust magnitudes (..., n_thrust names)."""
        x = state.x
        T = np.asarray(magnitudes)
        out = np.zeros(x.shape[:-1] + (6,), dtype=np.result_type(x, state.p, T, float))
        for k, i in enumerate(self.node):
            d = self.direction[k]
            if self.follower[k]:
                d = matvec(quat_to_matrix(state.p[..., i, :]), d)
            out[..., i, :3] += T[..., self.group[k], None] * d
        return out


def _pitch(beam) -> np.ndarray:
    from flexwing.structure.rotations import rotation_about

    return rotation_about([0.0, 1.0, 0.0], float(beam.root_pitch))


@dataclass(frozen=True)
class MassProperties:
    """Mass, centre of gravity and inertia tensor (about the centre of gravity, global axes) of
    the lumped structure in a configuration."""

    mass: float
    cg: np.ndarray  # (3,) m
    inertia: np.ndarray  # (3, 3) kg m^2 about the cg

    def as_dict(self) -> dict:
        return {"mass": float(self.mass), "cg": self.cg.tolist(), "inertia": self.inertia.tolist()}


def mass_properties(beam, state=None) -> MassProperties:
    """Mass properties of the structure's nodal rigid bodies (stores included), in ``state``
    (default: the reference configuration)."""
    from flexwing.structure.beam import BeamState, nodal_inertia

    state = state if state is not None else BeamState.reference(beam)
    if beam.consistent is not None:
        return _consistent_mass_properties(beam, state)
    x = np.asarray(state.x, float).real
    S, J = nodal_inertia(beam, state)
    S, J = np.asarray(S, float).real, np.asarray(J, float).real
    m = beam.mass
    M = float(m.sum())
    first = (m[:, None] * x + S).sum(axis=0)
    cg = first / M
    r = x - cg
    # each nodal body about the cg: its own J about the node, moved from the node by r (with S the
    # body's first moment about its node: J_cg = J_node + m (r.r I - r r^T) + the S cross terms)
    I = np.zeros((3, 3))
    for i in range(x.shape[0]):
        ri, si = r[i], S[i]
        I += J[i] + m[i] * (ri @ ri * np.eye(3) - np.outer(ri, ri)) \
            + (2.0 * (ri @ si) * np.eye(3) - np.outer(ri, si) - np.outer(si, ri))
    return MassProperties(M, cg, I)


def _consistent_mass_properties(beam, state) -> MassProperties:
    """Mass properties of a model with consistent elements: its mass matrix on the rigid-body
    motions about the origin, Phi^T M Phi = [[m I, -m hat(c)], [m hat(c), I_O]]."""
    from flexwing.structure.inertia import consistent_mass_matrix

    Phi = rigid_body_modes(beam, state, np.zeros(3))
    M6 = Phi.T @ np.real(consistent_mass_matrix(beam.consistent, np.asarray(state.p, float))) @ Phi
    m = float(M6[0, 0])
    mc = np.array([M6[5, 1], M6[3, 2], M6[4, 0]])  # hat(m c) = M6[3:, :3]
    cg = mc / m
    I = M6[3:, 3:] - m * (cg @ cg * np.eye(3) - np.outer(cg, cg))
    return MassProperties(m, cg, 0.5 * (I + I.T))


def rigid_body_modes(beam, state, centre) -> np.ndarray:
    """(6 n_node, 6): nodal motions [dx, dtheta] of unit rigid translations along x, y, z and unit
    rotations about x, y, z through ``centre``."""
    x = np.asarray(state.x, float).real
    n = x.shape[0]
    out = np.zeros((n, 6, 6))
    r = x - np.asarray(centre, float)
    for k in range(3):
        out[:, k, k] = 1.0
        e = np.zeros(3)
        e[k] = 1.0
        out[:, :3, 3 + k] = cross(np.broadcast_to(e, r.shape), r)
        out[:, 3 + k, 3 + k] = 1.0
    return out.reshape(6 * n, 6)
