"""Consistent inertia of the beam elements: the centre-of-mass line interpolated between the nodes.

With ``inertia = "lumped"`` (the default) each half element is a rigid body attached to its node
(:func:`flexwing.structure.mesh.build_beam`).  With ``inertia = "consistent"`` an element's kinetic
energy is that of its centre-of-mass line, interpolated linearly between the nodes, plus the
rotary inertia of its sections about that line, lumped at the nodes:

    c_i   = x_i + r_i,  r_i = R(p_i) r0          centre of mass of the section at node i (r0 the
                                                  element's offset d e1, reference global axes)
    c(s)  = N1(s) c_1 + N2(s) c_2,  N1 = 1 - s/L0, N2 = s/L0
    T_e   = 1/2 int mu |c'(s)|^2 ds + sum_i 1/2 omega_i . J_i omega_i
          = 1/2 [c'_1, c'_2] . m_e/6 [[2, 1], [1, 2]] [c'_1, c'_2] + ...,   m_e = mu L0,

with ``J_i = R(p_i) (L0/2) J_c R(p_i)^T`` and ``J_c`` the section's inertia per unit length about
its centre of mass (``inertia_twist - mu d^2`` in twist, ``inertia_flap``, ``inertia_lag``).
Virtual work gives the inertia forces exactly, with the same interpolation for the virtual
motions ``delta c_i = delta x_i + delta theta_i x r_i``:

    c''_i = a_i + alpha_i x r_i + omega_i x (omega_i x r_i)         (exact acceleration of c_i)
    F_i   = sum_j m_e/6 [[2, 1], [1, 2]]_ij (c''_j - g)              (force at c_i, gravity folded in)
    f_i   = [F_i,  r_i x F_i]                                       (nodal force and moment)

and the rotary part ``[0, J_i alpha_i + omega_i x J_i omega_i]`` as for a lumped body.  The mass
matrix is the derivative of these forces with respect to the accelerations, so the modes, the
linearised analyses and time marching use one kinetic energy:

    M = sum_e B_e^T (m_e/6 [[2, 1], [1, 2]] (x) I_3) B_e + blockdiag(J_i),   B_i = [I, -hat(r_i)].

For a rigid motion of a straight element ``c'(s) = V + Omega x c(s)`` is linear in s, so the
interpolation is exact: an element's mass, centre of mass and inertia tensor are those of the
distributed section (the lumped bodies keep the mass and centre of mass, and the inertia to
O(h^2)).  Lumped with one body per node the mass matrix is M = m_e/2 I per node and the natural
frequencies of bending converge from below as h^2; consistent they converge from above, as h^2.
Stores stay point bodies at their nodes, and gravity is the same in both (mass and first moment
at each node), so statics do not change.

Everything here is numpy (complex-step safe); the compiled kernels and the fused time step do
not implement it and stand aside for a model with consistent elements.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexwing.structure.rotations import cross, matvec, quat_to_matrix, skew

#: the consistent mass of linear interpolation on [0, L0] over m_e: [[2, 1], [1, 2]] / 6
CONSISTENT = np.array([[2.0, 1.0], [1.0, 2.0]]) / 6.0


@dataclass(frozen=True, eq=False)
class ConsistentInertia:
    """The inertia of a beam model with consistent elements (global axes of the reference).

    ``elements`` the consistent elements, ``n1, n2`` their nodes, ``mass`` their masses m_e = mu L0,
    ``offset`` their centre-of-mass offsets r0 from the reference line; ``node_mass``, ``node_S``,
    ``node_J`` what stays lumped at the nodes (stores, the lumped elements' half bodies, the
    consistent elements' rotary inertia about their centre-of-mass line)."""

    elements: np.ndarray  # (n_c,)
    n1: np.ndarray  # (n_c,)
    n2: np.ndarray  # (n_c,)
    mass: np.ndarray  # (n_c,) kg
    offset: np.ndarray  # (n_c, 3) m
    node_mass: np.ndarray  # (n_node,)
    node_S: np.ndarray  # (n_node, 3)
    node_J: np.ndarray  # (n_node, 3, 3)


def _offsets(ci: ConsistentInertia, p):
    """Current offsets r_i (..., n_c, 3) of the consistent elements' centres of mass at both ends."""
    R1 = quat_to_matrix(p[..., ci.n1, :])
    R2 = quat_to_matrix(p[..., ci.n2, :])
    return matvec(R1, ci.offset), matvec(R2, ci.offset)


def _lumped(mass, S0, J0, p, g, v_n, vd_n):
    """Inertia forces minus gravity of nodal rigid bodies (mass, first moment, inertia about the node)."""
    R = quat_to_matrix(p)
    S = matvec(R, S0)
    J = R @ J0 @ np.swapaxes(R, -1, -2)
    w, al = v_n[..., 3:], vd_n[..., 3:]
    acc = vd_n[..., :3] - g
    F = mass[:, None] * acc + cross(al, S) + cross(w, cross(w, S))
    M = cross(S, acc) + matvec(J, al) + cross(w, matvec(J, w))
    return np.concatenate((F, M), axis=-1)


def consistent_inertia_forces(ci: ConsistentInertia, p, g, v_n, vd_n) -> np.ndarray:
    """Nodal inertia forces minus gravity (..., n_node, 6) of a model with consistent elements at
    nodal rates ``v_n, vd_n`` (the module's equations); ``p`` the nodal quaternions (..., n_node, 4)."""
    batch = np.broadcast_shapes(p.shape[:-2], v_n.shape[:-2], vd_n.shape[:-2])
    p = np.broadcast_to(p, batch + p.shape[-2:])
    v_n = np.broadcast_to(v_n, batch + v_n.shape[-2:])
    vd_n = np.broadcast_to(vd_n, batch + vd_n.shape[-2:])
    out = _lumped(ci.node_mass, ci.node_S, ci.node_J, p, g, v_n, vd_n)
    if ci.elements.size == 0:
        return out
    r1, r2 = _offsets(ci, p)

    def centre_acceleration(n, r):
        w, al = v_n[..., n, 3:], vd_n[..., n, 3:]
        return vd_n[..., n, :3] - g + cross(al, r) + cross(w, cross(w, r))

    a1, a2 = centre_acceleration(ci.n1, r1), centre_acceleration(ci.n2, r2)
    m = ci.mass[:, None]
    F1 = m * (CONSISTENT[0, 0] * a1 + CONSISTENT[0, 1] * a2)
    F2 = m * (CONSISTENT[1, 0] * a1 + CONSISTENT[1, 1] * a2)
    out = np.array(out)
    for n, r, F in ((ci.n1, r1, F1), (ci.n2, r2, F2)):
        np.add.at(out, (Ellipsis, n, slice(None)), np.concatenate((F, cross(r, F)), axis=-1))
    return out


def consistent_mass_matrix(ci: ConsistentInertia, p) -> np.ndarray:
    """The nodal mass matrix (6 n_node, 6 n_node) of a model with consistent elements about the
    rotations ``p`` (n_node, 4): the derivative of :func:`consistent_inertia_forces` with respect to
    the nodal accelerations."""
    n_node = p.shape[0]
    M = np.zeros((n_node, 6, n_node, 6), dtype=np.result_type(p, float))
    R = quat_to_matrix(p)
    S = matvec(R, ci.node_S)
    J = R @ ci.node_J @ np.swapaxes(R, -1, -2)
    i = np.arange(n_node)
    M[i, :3, i, :3] = ci.node_mass[:, None, None] * np.eye(3)
    M[i, :3, i, 3:] = -skew(S)
    M[i, 3:, i, :3] = skew(S)
    M[i, 3:, i, 3:] = J
    if ci.elements.size:
        r1, r2 = _offsets(ci, p)
        eye = np.broadcast_to(np.eye(3), r1.shape[:-1] + (3, 3))
        B = [np.concatenate((eye, -skew(r1)), axis=-1), np.concatenate((eye, -skew(r2)), axis=-1)]  # (n_c, 3, 6)
        nodes = (ci.n1, ci.n2)
        for a in range(2):
            for b in range(2):
                blk = CONSISTENT[a, b] * ci.mass[:, None, None] * np.einsum("eki,ekj->eij", B[a], B[b])
                np.add.at(M, (nodes[a], slice(None), nodes[b], slice(None)), blk)
    return M.reshape(6 * n_node, 6 * n_node)


def consistent_kinetic_energy(ci: ConsistentInertia, p, v_n) -> float:
    """Kinetic energy 1/2 v . M v of nodal velocities ``v_n`` (n_node, 6)."""
    v = np.asarray(v_n).reshape(-1)
    return 0.5 * float(np.real(v @ consistent_mass_matrix(ci, p) @ v))
