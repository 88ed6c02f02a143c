"""Geometrically exact (special Cosserat / Simo-Reissner) beam: strains and nodal forces.

Symbols (seed paper Eqs. 1-3; Simo & Vu-Quoc 1986; Crisfield & Jelenić 1999):

- ``x``        nodal positions of the elastic line, ``(n_node, 3)``
- ``p``        nodal rotations as unit quaternions relative to the reference, ``(n_node, 4)``;
               the section frame at node i of element e is ``Lambda_i = R(p_i) E_e``
- ``psi``      relative rotation vector of an element, ``exp(hat psi) = Lambda_1^T Lambda_2``
               (material, frame 1): the rotation is interpolated objectively, and the
               element's frame at its midpoint is ``Lambda_m = Lambda_1 exp(hat psi / 2)``
- ``Gamma``    force strains ``Lambda_m^T x' - e2`` (chordwise shear, stretch, vertical shear)
- ``kappa``    moment strains ``psi / L0`` (flap bending, twist, lag bending)
- ``n, m``     material stress resultants ``[n, m] = C [Gamma, kappa]``

Each element is integrated at one point (its midpoint), which is free of shear
locking.  Nodal forces are the exact first variation of the strain energy under
spatial spins ``delta Lambda_i = hat(delta theta_i) Lambda_i``:

    delta Gamma = Lambda_m^T (delta x' + x' x delta theta_m)
    delta theta_m = delta theta_1 + 1/2 Lambda_1 J_l(psi/2) J_l(psi)^-1 Lambda_1^T (delta theta_2 - delta theta_1)
    delta kappa = J_l(psi)^-1 Lambda_1^T (delta theta_2 - delta theta_1) / L0

All of it is analytic, so tangents are taken by complex step (exact to round-off).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from flexwing import compiled
from flexwing.structure.mesh import BeamModel
from flexwing.structure.rotations import (
    J_l_inv_T_apply,
    J_l_T_apply,
    cross,
    matTvec,
    matvec,
    quat_conj,
    quat_first_order,
    quat_from_rotvec,
    quat_mul,
    quat_sqrt,
    quat_to_matrix,
    rotvec_from_quat,
)

E2 = np.array([0.0, 1.0, 0.0])


@dataclass(frozen=True, eq=False)
class BeamState:
    """Configuration of the structure: nodal positions and rotations (quaternions, relative to the
    reference), and the angles of its hinges (rad; empty without hinges)."""

    x: np.ndarray
    p: np.ndarray
    phi: np.ndarray = None

    def __post_init__(self):
        if self.phi is None:
            object.__setattr__(self, "phi", np.zeros(0))

    @staticmethod
    def reference(beam: BeamModel) -> "BeamState":
        p = np.zeros((beam.n_node, 4))
        p[:, 0] = 1.0
        n_hinge = len(beam.topology.hinges) if beam.topology is not None else 0
        return BeamState(beam.X0.copy(), p, np.zeros(n_hinge))

    def perturbed(self, delta: np.ndarray, dphi=None) -> "BeamState":
        """The state moved by ``delta`` (..., n_node, 6) = [dx, spin] to first order (complex step),
        and the hinge angles by ``dphi``.

        Leading axes of ``delta`` make a batch of states (one per perturbation)."""
        phi = self.phi if dphi is None else self.phi + dphi
        return BeamState(self.x + delta[..., :3], quat_mul(quat_first_order(delta[..., 3:]), self.p), phi)

    def updated(self, delta: np.ndarray) -> "BeamState":
        """The state moved by a finite nodal increment (exponential map for the spins)."""
        p = quat_mul(quat_from_rotvec(delta[:, 3:]), self.p)
        p /= np.linalg.norm(p, axis=1)[:, None]
        return BeamState(self.x + delta[:, :3], p, self.phi)

    def rotation(self) -> np.ndarray:
        """Nodal rotation tensors relative to the reference, (n_node, 3, 3)."""
        return quat_to_matrix(self.p)


@dataclass(frozen=True, eq=False)
class ElementFrames:
    """The rotational part of the element kinematics (a function of the nodal rotations only)."""

    Lambda_1: np.ndarray  # (n_elem, 3, 3)
    Lambda_m: np.ndarray  # (n_elem, 3, 3)
    psi: np.ndarray  # (n_elem, 3)
    q_m: np.ndarray  # (n_elem, 4) midpoint frame quaternion (global)


@dataclass(frozen=True, eq=False)
class ElementKinematics:
    Lambda_1: np.ndarray  # (n_elem, 3, 3)
    Lambda_m: np.ndarray  # (n_elem, 3, 3)
    psi: np.ndarray  # (n_elem, 3)
    dx: np.ndarray  # (n_elem, 3) x2 - x1
    Gamma: np.ndarray  # (n_elem, 3)
    kappa: np.ndarray  # (n_elem, 3)
    q_m: np.ndarray  # (n_elem, 4) midpoint frame quaternion (global)


# A BeamState is immutable, so what is derived from it is computed once: the element frames and
# kinematics are kept on the state (for the beam they belong to), and the internal forces, the
# strip loads and the integrator's chart of one configuration share them.
def _memo(state: BeamState, key: str, beam: BeamModel):
    got = state.__dict__.get(key)
    return got[1] if got is not None and got[0] is beam else None


def _remember(state: BeamState, key: str, beam: BeamModel, value):
    object.__setattr__(state, key, (beam, value))
    return value


def element_ends(beam: BeamModel):
    """Index objects selecting the first and the second node of every element from nodal arrays
    (..., n_node, k): slices for a chain of elements (views, no copy), index arrays otherwise."""
    if beam.topology is None or beam.topology.is_chain:
        return slice(None, -1), slice(1, None)
    return beam.conn[:, 0], beam.conn[:, 1]


def element_frames(beam: BeamModel, state: BeamState) -> ElementFrames:
    """Element frames from the nodal rotations; states may carry leading batch axes."""
    got = _memo(state, "_frames", beam)
    if got is not None:
        return got
    K = compiled.kernels("structure")
    if K is not None:
        return _remember(state, "_frames", beam, _compiled_frames(K, beam, state.p))
    n1, n2 = element_ends(beam)
    q1 = quat_mul(state.p[..., n1, :], beam.E_quat)
    q2 = quat_mul(state.p[..., n2, :], beam.E_quat)
    q_r = quat_mul(quat_conj(q1), q2)
    q_r = np.where(q_r[..., :1].real < 0, -q_r, q_r)
    psi = rotvec_from_quat(q_r)
    q_m = quat_mul(q1, quat_sqrt(q_r))
    return _remember(state, "_frames", beam, ElementFrames(quat_to_matrix(q1), quat_to_matrix(q_m), psi, q_m))


def with_positions(state: BeamState, x: np.ndarray) -> BeamState:
    """``state`` with its rotations and new positions ``x`` (its element frames, if known, kept)."""
    out = replace(state, x=x)
    if "_frames" in state.__dict__:
        object.__setattr__(out, "_frames", state.__dict__["_frames"])
    return out


def chain_positions(beam: BeamModel, x: np.ndarray, Lm: np.ndarray, G: np.ndarray) -> np.ndarray:
    """Positions ``x`` (..., n_node, 3) built in place along the spanning tree of the structure
    (:mod:`flexwing.structure.topology`) from its roots, whose rows of ``x`` are taken as given:
    across each tree element ``x_2 = x_1 + s L0 Lambda_m (Gamma + e2)`` (s = -1 where the tree walks
    the element from its second node), a hinge's slave node at its master.  ``Lm`` (..., n_elem, 3, 3)
    are the elements' midpoint frames and ``G`` (..., n_elem, 3) their force strains; leading axes
    make a batch.  The strain chart's positions (:meth:`flexwing.system.residual.Residual.strain_update`,
    :class:`flexwing.system.dynamics.Dynamics`)."""
    L0 = beam.L0
    for step in beam.topology.steps:
        if step[0] == "copy":
            x[..., step[2], :] = x[..., step[1], :]
            continue
        b = step[1]
        dx = L0[b.elements][:, None] * matvec(Lm[..., b.elements, :, :], G[..., b.elements, :] + E2)
        if np.any(b.signs != 1.0):
            dx = b.signs[:, None] * dx
        x[..., b.nodes, :] = x[..., b.start, :][..., None, :] + np.cumsum(dx, axis=-2)
    return x


def kinematics(beam: BeamModel, state: BeamState) -> ElementKinematics:
    """Element kinematics; states may carry leading batch axes (..., n_node, k)."""
    got = _memo(state, "_kinematics", beam)
    if got is not None:
        return got
    f = element_frames(beam, state)
    K = compiled.kernels("structure")
    if K is not None:
        kin, forces = _compiled_kinematics(K, beam, state.x, f)
        _remember(state, "_forces", beam, forces)
        return _remember(state, "_kinematics", beam, kin)
    n1, n2 = element_ends(beam)
    dx = state.x[..., n2, :] - state.x[..., n1, :]
    Gamma = matTvec(f.Lambda_m, dx) / beam.L0[:, None] - E2
    kappa = f.psi / beam.L0[:, None]
    return _remember(state, "_kinematics", beam, ElementKinematics(f.Lambda_1, f.Lambda_m, f.psi, dx, Gamma, kappa, f.q_m))


def _kernel_ends(beam: BeamModel):
    """(n1, n2) node index arrays of the elements, for the compiled kernels (cached on the model)."""
    got = beam.__dict__.get("_kernel_ends")
    if got is None:
        conn = np.ascontiguousarray(beam.conn, dtype=np.int64)
        got = (conn[:, 0].copy(), conn[:, 1].copy(), np.ascontiguousarray(beam.E_quat, float),
               np.ascontiguousarray(beam.L0, float), np.ascontiguousarray(beam.C, float))
        object.__setattr__(beam, "_kernel_ends", got)
    return got


def _compiled_frames(K, beam: BeamModel, p) -> ElementFrames:
    n1, n2, Eq, _, _ = _kernel_ends(beam)
    batch = p.shape[:-2]
    L1, Lm, psi, qm = K.element_frames(compiled.flat(p, batch, p.shape[-2:], p.dtype), n1, n2, Eq)
    E = n1.shape[0]
    return ElementFrames(L1.reshape(batch + (E, 3, 3)), Lm.reshape(batch + (E, 3, 3)), psi.reshape(batch + (E, 3)),
                         qm.reshape(batch + (E, 4)))


def _compiled_kinematics(K, beam: BeamModel, x, f: ElementFrames):
    n1, n2, _, L0, C = _kernel_ends(beam)
    dt = np.result_type(x, f.Lambda_m)
    batch = np.broadcast_shapes(x.shape[:-2], f.psi.shape[:-2])
    E, N = n1.shape[0], x.shape[-2]

    def flat(a, tail):
        return compiled.flat(a, batch, tail, dt)

    dx, Gamma, kappa, forces = K.element_forces(flat(x, (N, 3)), flat(f.Lambda_1, (E, 3, 3)),
                                                flat(f.Lambda_m, (E, 3, 3)), flat(f.psi, (E, 3)), n1, n2, L0, C, N)
    kin = ElementKinematics(f.Lambda_1, f.Lambda_m, f.psi, dx.reshape(batch + (E, 3)), Gamma.reshape(batch + (E, 3)),
                            kappa.reshape(batch + (E, 3)), f.q_m)
    return kin, forces.reshape(batch + (N, 6))


def strains(beam: BeamModel, state: BeamState) -> np.ndarray:
    """Generalised strains [Gamma, kappa] of every element, (n_elem, 6)."""
    k = kinematics(beam, state)
    return np.concatenate((k.Gamma, k.kappa), axis=-1)


def scatter_to_nodes(beam: BeamModel, f1: np.ndarray, f2: np.ndarray) -> np.ndarray:
    """Sum element contributions (..., n_elem, k) at the first and second node into (..., n_node, k).

    For a chain of elements (element e joins nodes e and e + 1) this is two shifted adds; otherwise
    the contributions are accumulated node by node (a node may end several elements).
    """
    shape = f1.shape[:-2] + (beam.n_node, f1.shape[-1])
    f = np.zeros(shape, dtype=np.result_type(f1, f2, float))
    n1, n2 = element_ends(beam)
    if isinstance(n1, slice):
        f[..., n1, :] += f1
        f[..., n2, :] += f2
    else:
        np.add.at(f, (Ellipsis, n1, slice(None)), f1)
        np.add.at(f, (Ellipsis, n2, slice(None)), f2)
    return f


def internal_forces(beam: BeamModel, state: BeamState) -> np.ndarray:
    """Nodal internal forces [force, moment] in global axes, (n_node, 6)."""
    k = kinematics(beam, state)
    got = _memo(state, "_forces", beam)
    if got is not None:  # computed with the kinematics by the compiled kernel
        return got
    eps = np.concatenate((k.Gamma, k.kappa), axis=-1)
    sigma = np.einsum("eij,...ej->...ei", beam.C, eps)
    n, m = sigma[..., :3], sigma[..., 3:]
    N = matvec(k.Lambda_m, n)
    c = cross(N, k.dx)
    # g = 1/2 Lambda_1 A^T Lambda_1^T c with A = J_l(psi/2) J_l(psi)^-1, and Ms = Lambda_1 J_l(psi)^-T m,
    # applied as vector operations (no 3x3 products)
    y = J_l_inv_T_apply(k.psi, J_l_T_apply(0.5 * k.psi, matTvec(k.Lambda_1, c)))
    g = 0.5 * matvec(k.Lambda_1, y)
    Ms = matvec(k.Lambda_1, J_l_inv_T_apply(k.psi, m))
    return scatter_to_nodes(beam, np.concatenate((-N, c - g - Ms), axis=-1), np.concatenate((N, g + Ms), axis=-1))


def strain_energy(beam: BeamModel, state: BeamState) -> complex:
    eps = strains(beam, state)
    return 0.5 * np.einsum("e,...ei,eij,...ej->...", beam.L0, eps, beam.C, eps)


def nodal_inertia(beam: BeamModel, state: BeamState):
    """Current first moments and inertia tensors of the lumped nodal bodies (global axes), those
    of their kinetic energy (``beam.kinetic_S``; gravity acts on ``beam.S``, :func:`weight_moments`);
    with consistent or cubic elements those of the lumped model, which gravity acts on."""
    R = state.rotation()
    S = matvec(R, beam.kinetic_S)
    J = R @ beam.J @ np.swapaxes(R, -1, -2)
    return S, J


def weight_moments(beam: BeamModel, state: BeamState):
    """The current first moments gravity acts on (global axes): ``beam.S``, turned by the nodes."""
    return matvec(state.rotation(), beam.S)


def inertia_forces(beam: BeamModel, state: BeamState, g: np.ndarray, v_n: np.ndarray, vd_n: np.ndarray) -> np.ndarray:
    """Nodal inertia forces minus gravity (..., n_node, 6) of the lumped bodies at nodal rates
    ``v_n, vd_n`` (the compiled kernel; :meth:`flexwing.system.residual.Residual.inertia` has the
    numpy form)."""
    from flexwing.structure import kernels as K

    p = state.p
    batch = np.broadcast_shapes(p.shape[:-2], v_n.shape[:-2], vd_n.shape[:-2])
    dt = np.result_type(p, v_n, vd_n, float)
    N = beam.n_node

    def flat(a, k):
        return compiled.flat(a, batch, (N, k), dt)

    S0, J0, mass = _inertia_arrays(beam)
    out = K.inertia_forces(flat(p, 4), S0, J0, mass, np.ascontiguousarray(g, float), flat(v_n, 6), flat(vd_n, 6))
    out = out.reshape(batch + (N, 6))
    moved = weight_offset_moments(beam, p, g)
    if moved is not None:
        out[..., 3:] += moved
    return out


def weight_offset_moments(beam: BeamModel, p: np.ndarray, g: np.ndarray):
    """The moments (..., n_node, 3) to add to inertia forces whose weight acted on the kinetic
    first moments, so that it acts on ``beam.S``: -(R(p) (S - S_kinetic)) x g; None where the two
    are one (or without gravity)."""
    dW = beam.weight_offset
    if dW is None or not np.any(g):
        return None
    d = matvec(quat_to_matrix(p), dW)
    return -cross(d, np.broadcast_to(g, d.shape))


def _inertia_arrays(beam: BeamModel):
    """(kinetic first moments, inertia tensors, masses) of the nodal bodies, for the kernels."""
    got = beam.__dict__.get("_kernel_inertia")
    if got is None:
        got = (np.ascontiguousarray(beam.kinetic_S, float), np.ascontiguousarray(beam.J, float),
               np.ascontiguousarray(beam.mass, float))
        object.__setattr__(beam, "_kernel_inertia", got)
    return got


def external_forces(beam: BeamModel, state: BeamState, *, gravity_scale: float = 1.0, load_scale: float = 1.0,
                    g: np.ndarray | None = None) -> np.ndarray:
    """Gravity on the lumped bodies and the prescribed point loads, (n_node, 6); ``g`` the gravity
    vector (default: the model's, ``beam.gravity``)."""
    f = np.zeros(state.x.shape[:-1] + (6,), dtype=np.result_type(state.x, state.p, float))
    gravity = beam.gravity if g is None else np.asarray(g, float)
    if gravity_scale != 0.0 and np.any(gravity):
        g = gravity_scale * gravity
        K = compiled.kernels("structure")
        if K is not None:
            _, _, mass = _inertia_arrays(beam)
            S0 = np.ascontiguousarray(beam.S, float)  # the weight's (not the kinetic) first moments
            p = np.ascontiguousarray(state.p, dtype=f.dtype)
            f = f + K.gravity_forces(p.reshape((-1,) + p.shape[-2:]), S0, mass,
                                     np.asarray(g, float)).reshape(p.shape[:-1] + (6,))
        else:
            S = matvec(quat_to_matrix(state.p), beam.S)
            f[..., :3] += beam.mass[:, None] * g
            f[..., 3:] += cross(S, np.broadcast_to(g, S.shape))
    if load_scale != 0.0 and beam.load_node.size:
        for k, node in enumerate(beam.load_node):
            F, M = beam.load_force[k], beam.load_moment[k]
            if beam.load_follower[k]:
                R = quat_to_matrix(state.p[..., node, :])
                F, M = matvec(R, F), matvec(R, M)
            f[..., node, :3] += load_scale * F
            f[..., node, 3:] += load_scale * M
    return f


def mass_matrix_blocks(beam: BeamModel, state: BeamState) -> np.ndarray:
    """Nodal 6x6 mass blocks [[m I, -hat(S)], [hat(S), J]] about the current state, (n_node, 6, 6).

    From the inertia force m a + alpha x S + ... and moment S x a + J alpha + ... of
    a rigid body whose mass centre is at S/m from the node.  These are the lumped bodies: a model
    with consistent or cubic elements (``beam.consistent``) has a coupled mass matrix,
    :meth:`flexwing.system.residual.Residual.mass_matrix`.
    """
    from flexwing.structure.rotations import skew

    S, J = nodal_inertia(beam, state)
    M = np.zeros((beam.n_node, 6, 6))
    M[:, range(3), range(3)] = beam.mass[:, None]
    M[:, :3, 3:] = -skew(S)
    M[:, 3:, :3] = skew(S)
    M[:, 3:, 3:] = J
    return M


def section_twist(beam: BeamModel, state: BeamState, node: int | None = None) -> float:
    """Nose-up rotation (rad) of a node's section about its own deformed spanwise axis.

    The reference section frame is carried to the deformed spanwise direction by the
    smallest rotation (about s0 x s); the twist is the angle, about s, from the chord
    axis so carried to the deformed chord axis.  Bending alone gives zero twist.
    """
    node = beam.tip_node if node is None else node
    E = beam.node_frames[node]
    F = quat_to_matrix(np.asarray(state.p[node]).real) @ E
    s0, s = E[:, 1], F[:, 1]
    axis = np.cross(s0, s)
    sin_a, cos_a = np.linalg.norm(axis), float(s0 @ s)
    if sin_a < 1e-14:
        Q = np.eye(3)
    else:
        from flexwing.structure.rotations import rotation_about

        Q = rotation_about(axis, np.arctan2(sin_a, cos_a))
    c_ref, c = Q @ E[:, 0], F[:, 0]
    return float(np.arctan2(np.cross(c_ref, c) @ s, c_ref @ c))
