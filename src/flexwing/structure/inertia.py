"""Consistent and cubic inertia of the beam elements: the element's kinetic energy interpolated.

With ``inertia = "lumped"`` (the default) each half element is a rigid body attached to its node
(:func:`flexwing.structure.mesh.build_beam`).  Otherwise an element's kinetic energy is that of
its centre-of-mass line, interpolated between the nodes, plus the rotary inertia of its sections
about that line, lumped at the nodes.  The velocity of the centre of mass of the section at
``xi = s / L0`` is interpolated from six "points" of the element, each carried by a node:

    u_1 = v_1,  u_2 = omega_1 x L0 t_1,  u_3 = v_2,  u_4 = omega_2 x L0 t_2   (reference line)
    u_5 = omega_1 x r_1,  u_6 = omega_2 x r_2                                 (offset of the centre of mass)
    c'(xi) = sum_a phi_a(xi) u_a

with ``t_i = R(p_i) t0`` the element's axis turned by node i, ``r_i = R(p_i) r0`` its centre-of-mass
offset d e1, and

- ``"consistent"``: phi = [N1, 0, N2, 0, N1, N2], N1 = 1 - xi, N2 = xi: the velocity linear between
  the nodes (the 2 x 2 consistent mass m_e/6 [[2, 1], [1, 2]] on the centres' velocities);
- ``"cubic"``: phi = [H1, H2, H3, H4, N1, N2], the cubic Hermite polynomials of the reference line
  from its nodal positions and tangents (the element's shear-rigid limit), the offset linear.

    T_e = 1/2 m_e sum_ab W_ab u_a . u_b + sum_i 1/2 omega_i . J_i omega_i,   W_ab = int_0^1 phi_a phi_b d xi,

``m_e = mu L0``, ``J_i = R(p_i) (L0/2) J_c R(p_i)^T`` with ``J_c`` the section's inertia per unit
length about its centre of mass (``inertia_twist - mu d^2`` in twist, ``inertia_flap``,
``inertia_lag``).  Each point moves rigidly with its node (arm ``r_a``: 0, L0 t_i or r_i), so its
acceleration is exact and its virtual motion is ``delta u_a = [delta x_i] + delta theta_i x r_a``:

    u'_a = [a_i] + alpha_i x r_a + omega_i x (omega_i x r_a)
    F_a  = m_e sum_b W_ab u'_b,      f_i += [F_a (translating points only),  r_a x F_a]

and the rotary part ``[0, J_i alpha_i + omega_i x J_i omega_i]`` as for a lumped body.  The mass
matrix is the derivative of these forces with respect to the accelerations, so the modes, the
linearised analyses and time marching use one kinetic energy:

    M = sum_e sum_ab m_e W_ab B_a^T B_b + blockdiag(J_i),   B_a = [[a translates] I, -hat(r_a)].

For a rigid motion of a straight element ``c'(s) = V + Omega x c(s)`` is linear in s, and both
interpolations reproduce it: an element's mass, centre of mass and inertia tensor are those of
the distributed section.  Gravity acts on the nodal masses and first moments of the lumped model
(what statics uses), so the equilibria do not change.  Stores stay point bodies at their nodes.
The linear element's rotations enter only through the offsets and ``J_c``: without rotary inertia
of the sections in flap, twist and lag (about their centre of mass) some nodal rotations have no
inertia, in directions that turn with the nodes.  The modes and the linearised analyses solve
with that singular mass matrix; time marching refuses it (:func:`flexwing.analysis.transient.simulate`).

Everything here is numpy (complex-step safe); the compiled kernels and the fused time step do
not implement it and stand aside for a model with consistent or cubic elements.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexwing.structure.rotations import cross, matvec, quat_to_matrix, skew

#: the element kinds, by ``inertia`` key
KINDS = ("consistent", "cubic")


def _shape_table(cubic: bool) -> np.ndarray:
    """W_ab = int_0^1 phi_a phi_b d xi of the six interpolation functions of an element's points
    (reference line at node 1, its tangent there, at node 2, its tangent there, the offsets at
    node 1 and 2): linear [N1, 0, N2, 0, N1, N2] or cubic [H1, H2, H3, H4, N1, N2]."""
    xi, w = np.polynomial.legendre.leggauss(4)  # exact for the degree-6 products
    xi, w = 0.5 * (xi + 1.0), 0.5 * w
    N1, N2 = 1.0 - xi, xi
    if cubic:
        phi = np.array([1 - 3 * xi**2 + 2 * xi**3, xi - 2 * xi**2 + xi**3, 3 * xi**2 - 2 * xi**3, xi**3 - xi**2, N1, N2])
    else:
        phi = np.array([N1, 0 * xi, N2, 0 * xi, N1, N2])
    return (phi * w) @ phi.T


#: W of a linear ("consistent") and of a cubic element
TABLES = {"consistent": _shape_table(False), "cubic": _shape_table(True)}
#: which of the six points follow the node's translation (the others only turn with it)
_TRANSLATES = np.array([1.0, 0.0, 1.0, 0.0, 0.0, 0.0])


@dataclass(frozen=True, eq=False)
class ConsistentInertia:
    """The inertia of a beam model with consistent (or cubic) elements, global axes of the reference.

    ``elements`` those elements, ``n1, n2`` their nodes, ``mass`` their masses m_e = mu L0,
    ``offset`` their centre-of-mass offsets r0 from the reference line, ``tangent`` L0 times their
    axis e2, ``table`` their W (n_c, 6, 6); ``node_mass``, ``node_S``, ``node_J`` what stays lumped
    at the nodes (stores, the lumped elements' half bodies, the rotary inertia of the sections
    about their centre-of-mass line); ``gravity_mass``, ``gravity_S`` the nodal mass and first
    moment that gravity acts on (those of the lumped model, so that statics do not change);
    ``singular`` names a member whose mass matrix is singular (linear elements, no rotary inertia)."""

    elements: np.ndarray  # (n_c,)
    n1: np.ndarray  # (n_c,)
    n2: np.ndarray  # (n_c,)
    mass: np.ndarray  # (n_c,) kg
    offset: np.ndarray  # (n_c, 3) m
    tangent: np.ndarray  # (n_c, 3) m
    table: np.ndarray  # (n_c, 6, 6)
    node_mass: np.ndarray  # (n_node,)
    node_S: np.ndarray  # (n_node, 3)
    node_J: np.ndarray  # (n_node, 3, 3)
    gravity_mass: np.ndarray  # (n_node,)
    gravity_S: np.ndarray  # (n_node, 3)
    #: the first member whose linear elements leave a rotation without inertia (None: a regular mass)
    singular: str | None = None


def _points(ci: ConsistentInertia, p):
    """(nodes (6, n_c), arms r_a (..., n_c, 6, 3)) of the elements' six points: the arm of point a
    from its node (zero for the reference line, L0 t_i for a tangent, r_i for an offset)."""
    R1 = quat_to_matrix(p[..., ci.n1, :])
    R2 = quat_to_matrix(p[..., ci.n2, :])
    t1, t2 = matvec(R1, ci.tangent), matvec(R2, ci.tangent)
    r1, r2 = matvec(R1, ci.offset), matvec(R2, ci.offset)
    zero = np.zeros_like(t1)
    arms = np.stack((zero, t1, zero, t2, r1, r2), axis=-2)
    nodes = (ci.n1, ci.n1, ci.n2, ci.n2, ci.n1, ci.n2)
    return nodes, arms


def _lumped(mass, S0, J0, p, v_n, vd_n):
    """Inertia forces of nodal rigid bodies (mass, first moment, inertia about the node), no gravity."""
    R = quat_to_matrix(p)
    S = matvec(R, S0)
    J = R @ J0 @ np.swapaxes(R, -1, -2)
    w, al, acc = v_n[..., 3:], vd_n[..., 3:], vd_n[..., :3]
    F = mass[:, None] * acc + cross(al, S) + cross(w, cross(w, S))
    M = cross(S, acc) + matvec(J, al) + cross(w, matvec(J, w))
    return np.concatenate((F, M), axis=-1)


def consistent_inertia_forces(ci: ConsistentInertia, p, g, v_n, vd_n) -> np.ndarray:
    """Nodal inertia forces minus gravity (..., n_node, 6) at nodal rates ``v_n, vd_n`` (the
    module's equations); ``p`` the nodal quaternions (..., n_node, 4), ``g`` gravity (3,)."""
    batch = np.broadcast_shapes(p.shape[:-2], v_n.shape[:-2], vd_n.shape[:-2])
    p = np.broadcast_to(p, batch + p.shape[-2:])
    v_n = np.broadcast_to(v_n, batch + v_n.shape[-2:])
    vd_n = np.broadcast_to(vd_n, batch + vd_n.shape[-2:])
    out = _lumped(ci.node_mass, ci.node_S, ci.node_J, p, v_n, vd_n)
    if np.any(g):  # gravity as on the lumped bodies (the loads of statics)
        S = matvec(quat_to_matrix(p), ci.gravity_S)
        out = out - np.concatenate((np.broadcast_to(ci.gravity_mass[:, None] * g, S.shape),
                                    cross(S, np.broadcast_to(g, S.shape))), axis=-1)
    if ci.elements.size == 0:
        return out
    nodes, arms = _points(ci, p)
    acc = []
    for a in range(6):  # the exact acceleration of each point
        n, r = nodes[a], arms[..., a, :]
        w, al = v_n[..., n, 3:], vd_n[..., n, 3:]
        acc.append(_TRANSLATES[a] * vd_n[..., n, :3] + cross(al, r) + cross(w, cross(w, r)))
    acc = np.stack(acc, axis=-2)  # (..., n_c, 6, 3)
    F = ci.mass[:, None, None] * np.einsum("eab,...ebk->...eak", ci.table, acc)
    out = np.array(out)
    for a in range(6):
        Fa = F[..., a, :]
        np.add.at(out, (Ellipsis, nodes[a], slice(None)),
                  np.concatenate((_TRANSLATES[a] * Fa, cross(arms[..., a, :], Fa)), axis=-1))
    return out


def consistent_mass_matrix(ci: ConsistentInertia, p) -> np.ndarray:
    """The nodal mass matrix (6 n_node, 6 n_node) about the rotations ``p`` (n_node, 4): the
    derivative of :func:`consistent_inertia_forces` with respect to the nodal accelerations."""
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
        nodes, arms = _points(ci, p)
        eye = np.broadcast_to(np.eye(3), arms.shape[:-2] + (3, 3))
        B = [np.concatenate((_TRANSLATES[a] * eye, -skew(arms[:, a, :])), axis=-1) for a in range(6)]  # (n_c, 3, 6)
        for a in range(6):
            for b in range(6):
                w = ci.mass * ci.table[:, a, b]
                if not np.any(w):
                    continue
                blk = w[:, None, None] * np.einsum("eki,ekj->eij", B[a], B[b])
                np.add.at(M, (nodes[a], slice(None), nodes[b], slice(None)), blk)
    return M.reshape(6 * n_node, 6 * n_node)


def consistent_kinetic_energy(ci: ConsistentInertia, p, v_n) -> float:
    """Kinetic energy 1/2 v . M v of nodal velocities ``v_n`` (n_node, 6)."""
    v = np.asarray(v_n).reshape(-1)
    return 0.5 * float(np.real(v @ consistent_mass_matrix(ci, p) @ v))
