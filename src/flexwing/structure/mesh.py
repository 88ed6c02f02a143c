"""From a :class:`~flexwing.model.Case` to the arrays of the beam model.

Each member's reference line is split into two-node elements; nodes are placed at every
keypoint of the line and at every station something is attached to (stores, point loads,
joints, clamps), the remaining elements spread over the segments in proportion to their
length.  The members' nodes are numbered member after member; the two points of a rigid joint
are one node, the two points of a hinge two coincident nodes (the second one's motion is the
first one's plus the hinge rotation, :mod:`flexwing.structure.topology`).

Each element carries a reference frame ``E`` (columns e1, e2 along the element, e3), section
stiffness ``C`` (6x6 in that frame, order: forces along e1, e2, e3, then moments about e1
(flap bending), e2 (twist), e3 (lag bending)) and its distributed inertia, which is lumped at
the nodes as rigid bodies (mass ``m``, first moment ``S`` and inertia tensor ``J`` about the
node, stored in the global frame of the reference configuration).  e3 is "up" (global z made
normal to the element; for a vertical element, e1 x e2 with e1 aft), and ``chord_sign`` is +1
where e1 points aft and -1 where it points forward (a member whose reference line runs toward
-y, a left wing): the section's aft direction is ``chord_sign * e1``, so chordwise offsets, the
built-in twist (nose-up) and the strips are the same on both sides of an aircraft.  The whole
reference configuration is pitched about the first clamp by the root angle of attack, and each
element's section is turned nose-up about its own axis by the built-in twist at its midpoint.
"""

from __future__ import annotations

import weakref
from collections import OrderedDict
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from flexwing.model import Case, JointKind, Member, Section
from flexwing.structure.inertia import TABLES, ConsistentInertia
from flexwing.structure.rotations import matrix_to_quat, rotation_about
from flexwing.structure.topology import Topology, build_topology

#: a stiffness "effectively rigid" when not given: this factor times max(EI, GJ) / L^2 (see
#: :func:`rigid_length`)
RIGID_FACTOR = 1.0e6
#: ... L the length of the whole structure, but at most this many times the member's own
RIGID_LENGTH_RATIO = 10.0

_SECTION_FIELDS = (
    "chord", "elastic_axis", "mass_axis", "aero_center", "GJ", "EI_flap", "EI_lag", "mass",
    "inertia_twist", "inertia_flap", "inertia_lag", "twist_deg",
)


@dataclass(frozen=True, eq=False)
class MemberMesh:
    """Where a member lies in the beam model: its nodes (root to tip) and elements, in order."""

    name: str
    index: int
    nodes: np.ndarray  # (k + 1,) global node indices along the member
    elements: np.ndarray  # (k,) global element indices along the member
    eta: np.ndarray  # (k + 1,) arc-length fraction of each of its nodes
    length: float
    aero: bool

    @property
    def tip_node(self) -> int:
        return int(self.nodes[-1])

    def node_at(self, eta: float) -> int:
        """The node nearest the arc-length fraction ``eta``."""
        return int(self.nodes[int(np.argmin(np.abs(self.eta - eta)))])


@dataclass(frozen=True, eq=False)
class BeamModel:
    """Arrays of the discretised structure (reference configuration, SI units)."""

    X0: np.ndarray  # (n_node, 3) reference node positions
    eta: np.ndarray  # (n_node,) arc-length fraction of each node along its (first) member
    conn: np.ndarray  # (n_elem, 2) node indices
    L0: np.ndarray  # (n_elem,) reference element lengths
    E: np.ndarray  # (n_elem, 3, 3) reference element frames
    E_quat: np.ndarray  # (n_elem, 4)
    C: np.ndarray  # (n_elem, 6, 6) section stiffness in the element frame
    chord: np.ndarray  # (n_elem,)
    elastic_axis: np.ndarray  # (n_elem,) chord fraction
    aero_center: np.ndarray  # (n_elem,) chord fraction
    mass: np.ndarray  # (n_node,) lumped mass
    S: np.ndarray  # (n_node, 3) first moment of mass about the node (reference, global axes)
    J: np.ndarray  # (n_node, 3, 3) inertia tensor about the node (reference, global axes)
    gravity: np.ndarray  # (3,) gravitational acceleration vector
    load_node: np.ndarray  # (n_load,) node index of each point load
    load_force: np.ndarray  # (n_load, 3)
    load_moment: np.ndarray  # (n_load, 3)
    load_follower: np.ndarray  # (n_load,) bool
    store_node: np.ndarray  # (n_store,) node index of each store
    root_pitch: float  # rad
    topology: Topology = None  # the DOF map: free, clamped and hinged nodes
    members: tuple[MemberMesh, ...] = ()
    elem_member: np.ndarray = None  # (n_elem,) index of each element's member
    eta_mid: np.ndarray = None  # (n_elem,) arc-length fraction of each element's midpoint on its member
    chord_sign: np.ndarray = None  # (n_elem,) +1 where e1 points aft, -1 where forward
    aero_elements: np.ndarray = None  # (n_elem,) indices of the elements that carry strips
    pitch_center: np.ndarray = None  # (3,) the point the root angle of attack turns the structure about
    #: the inertia of consistent elements (None: every element lumped, the bodies mass, S, J above)
    consistent: ConsistentInertia = None
    #: (n_node, 3) the first moments of the bodies in their kinetic energy where they differ from
    #: ``S`` (the one gravity acts on): ``lumped-corrected`` members (:func:`half_element_arm`)
    S_kinetic: np.ndarray = None

    @property
    def kinetic_S(self) -> np.ndarray:
        """The first moments of the lumped bodies in the kinetic energy (reference, global axes)."""
        return self.S if self.S_kinetic is None else self.S_kinetic

    @cached_property
    def weight_offset(self) -> np.ndarray | None:
        """``S - S_kinetic`` (n_node, 3): how far the weight's first moments lie from the kinetic
        ones, which the inertia forces carry (None where they are one)."""
        return None if self.S_kinetic is None else self.S - self.S_kinetic

    @property
    def n_node(self) -> int:
        return self.X0.shape[0]

    @property
    def n_elem(self) -> int:
        return self.conn.shape[0]

    @property
    def n_dof(self) -> int:
        return 6 * self.n_node

    @property
    def tip_node(self) -> int:
        """The end (eta = 1) of the first member: the tip of a wing (the last node of a stored
        geometry without members)."""
        return self.members[0].tip_node if self.members else self.n_node - 1

    @property
    def is_chain(self) -> bool:
        if self.topology is None:
            return True
        """Elements e join nodes e and e + 1 (one member, or members end to end)."""
        return self.topology.is_chain

    def member(self, name: str | None) -> MemberMesh:
        """The mesh of the member called ``name`` (None: the first)."""
        from flexwing.model.case import named

        return named(self.members, name)

    @cached_property
    def node_frames(self) -> np.ndarray:
        """Reference section frame per node, (n_node, 3, 3): that of the element before it along its
        member (the first element's at a member's first node); columns (aft, spanwise, up)."""
        if not self.members:  # a stored geometry: a chain
            return self.section_frames[np.clip(np.arange(self.n_node) - 1, 0, self.n_elem - 1)]
        e = np.empty(self.n_node, int)
        seen = np.zeros(self.n_node, bool)
        for m in self.members:  # the first member a node belongs to names its frame
            els = np.concatenate(([m.elements[0]], m.elements))
            new = ~seen[m.nodes]
            e[m.nodes[new]] = els[new]
            seen[m.nodes] = True
        return self.section_frames[e]

    @cached_property
    def section_frames(self) -> np.ndarray:
        """Reference section frames of the elements with the aft direction first, (n_elem, 3, 3):
        columns (aft, spanwise, up), right-handed (``chord_sign`` applied to e1 and e2)."""
        if self.chord_sign is None or np.all(self.chord_sign == 1.0):
            return self.E
        F = self.E.copy()
        F[:, :, :2] *= self.chord_sign[:, None, None]
        return F


def _interp_section(sections: tuple[Section, ...], eta: np.ndarray) -> dict[str, np.ndarray]:
    """Section properties at span fractions ``eta`` (linear between stations)."""
    if len(sections) == 1:
        s = sections[0]
        return {k: np.full(eta.shape, float(getattr(s, k))) for k in _SECTION_FIELDS}
    stations = np.array([s.eta for s in sections])
    return {k: np.interp(eta, stations, [float(getattr(s, k)) for s in sections]) for k in _SECTION_FIELDS}


def rigid_length(case: Case, member: Member) -> float:
    """The length L of the effectively rigid axial and shear stiffness of a member, RIGID_FACTOR
    max(EI, GJ) / L^2: the length of the whole structure (the sum of its members'), so that a wing
    cut into members is the same wing, but at most RIGID_LENGTH_RATIO times the member's own, so
    that a short member of a long structure (a pod) stays nearly inextensible beside its own
    bending stiffness."""
    return min(case.length_scale, RIGID_LENGTH_RATIO * member.span)


def _stiffness(member: Member, eta_mid: np.ndarray, props: dict[str, np.ndarray], span: float) -> np.ndarray:
    secs = member.sections
    n = eta_mid.size
    C = np.zeros((n, 6, 6))
    rigid_ref = max(max(s.EI_flap, s.EI_lag, s.GJ) for s in secs) * RIGID_FACTOR / span**2

    def optional(name):
        vals = [getattr(s, name) for s in secs]
        vals = [rigid_ref if v is None else float(v) for v in vals]
        if len(secs) == 1:
            return np.full(n, vals[0])
        return np.interp(eta_mid, [s.eta for s in secs], vals)

    diag = np.stack(
        (optional("GA_chord"), optional("EA"), optional("GA_flap"), props["EI_flap"], props["GJ"], props["EI_lag"]),
        axis=-1,
    )
    C[:, range(6), range(6)] = diag
    full = [s.stiffness for s in secs]
    if any(f is not None for f in full):
        mats = [np.asarray(f, float) if f is not None else None for f in full]
        if len(secs) == 1:
            C[:] = mats[0]
        else:
            st = np.array([s.eta for s in secs])
            for e in range(n):
                k = int(np.clip(np.searchsorted(st, eta_mid[e]) - 1, 0, len(secs) - 2))
                a, b = mats[k], mats[k + 1]
                if a is None or b is None:
                    continue
                w = (eta_mid[e] - st[k]) / (st[k + 1] - st[k])
                C[e] = (1 - w) * a + w * b
    return C


def _attachments(case: Case, member: Member) -> set[float]:
    """Arc-length fractions of ``member`` where something is attached: a node must be there."""
    first = case.members[0].name
    pts = {float(s.eta) for s in case.stores if (s.member or first) == member.name}
    pts.update(float(p.eta) for p in case.loads if (p.member or first) == member.name)
    for j in case.joints:
        pts.update(float(p.eta) for p in (j.a, j.b) if p.member == member.name)
    pts.update(float(c.at.eta) for c in case.clamps if c.at.member == member.name)
    pts.update(float(th.at.eta) for th in case.thrusts if th.at.member == member.name)
    if case.body is not None and case.reference_point.member == member.name:
        pts.add(float(case.reference_point.eta))
    return pts


def _breakpoints(case: Case, member: Member, seg_len: np.ndarray) -> np.ndarray:
    """Span fractions where a node must be: keypoints and attachments."""
    span = seg_len.sum()
    pts = {0.0, 1.0}
    pts.update(float(v) for v in np.cumsum(seg_len)[:-1] / span)
    pts.update(_attachments(case, member))
    return np.array(sorted(pts))


def _distribute(lengths: np.ndarray, total: int) -> np.ndarray:
    """Integer element counts per interval, at least one each, proportional to length."""
    k = len(lengths)
    total = max(total, k)
    counts = np.ones(k, int)
    for _ in range(total - k):  # greedy: give the next element to the coarsest interval
        counts[np.argmax(lengths / counts)] += 1
    return counts


def _about_e2(angle: np.ndarray) -> np.ndarray:
    """Rotations (n, 3, 3) about the local axis 2 by ``angle``: nose-up in a section frame."""
    c, s = np.cos(angle), np.sin(angle)
    R = np.zeros(angle.shape + (3, 3))
    R[..., 0, 0] = c
    R[..., 0, 2] = s
    R[..., 2, 0] = -s
    R[..., 2, 2] = c
    R[..., 1, 1] = 1.0
    return R


def _member_nodes(case: Case, member: Member):
    """(eta of the nodes, positions, unpitched) of one member."""
    P = np.asarray(member.reference_line, float)
    seg_len = np.linalg.norm(np.diff(P, axis=0), axis=1)
    span = seg_len.sum()
    cum = np.concatenate(([0.0], np.cumsum(seg_len))) / span
    bps = _breakpoints(case, member, seg_len)
    counts = _distribute(np.diff(bps), member.elements)
    eta = np.concatenate([np.linspace(a, b, c, endpoint=False) for a, b, c in zip(bps[:-1], bps[1:], counts)] + [[1.0]])
    X = np.stack([np.interp(eta, cum, P[:, i]) for i in range(3)], axis=-1)
    return eta, X


def _point(case: Case, at) -> np.ndarray:
    P = np.asarray(case.member(at.member).reference_line, float)
    seg = np.linalg.norm(np.diff(P, axis=0), axis=1)
    cum = np.concatenate(([0.0], np.cumsum(seg))) / seg.sum()
    return np.array([np.interp(at.eta, cum, P[:, i]) for i in range(3)])


def _frames(dX: np.ndarray, R_pitch: np.ndarray):
    """Element frames E (columns e1, e2 along the element, e3 up) and the chord sign."""
    L0 = np.linalg.norm(dX, axis=1)
    e2 = dX / L0[:, None]
    up = R_pitch @ np.array([0.0, 0.0, 1.0])
    aft = R_pitch @ np.array([1.0, 0.0, 0.0])
    e3 = up - (e2 @ up)[:, None] * e2
    bad = np.linalg.norm(e3, axis=1) < 1e-8  # element along the vertical: use the chordwise axis
    if np.any(bad):
        e3[bad] = np.cross(aft, e2[bad])
    e3 /= np.linalg.norm(e3, axis=1)[:, None]
    e1 = np.cross(e2, e3)
    sign = np.where(e1 @ aft < -1e-12, -1.0, 1.0)
    return L0, np.stack((e1, e2, e3), axis=-1), sign


def _gravity(flight) -> np.ndarray:
    """The gravitational acceleration vector: ``gravity`` along ``gravity_direction``."""
    d = tuple(getattr(flight, "gravity_direction", (0.0, 0.0, -1.0)))
    if d == (0.0, 0.0, -1.0):
        return np.array([0.0, 0.0, -flight.gravity])
    return np.array(flight.gravity_vector, float)


#: the beam models of the cases discretised last (id(case) -> (weak reference to it, its beam))
_BEAMS: "OrderedDict[int, tuple[weakref.ref, BeamModel]]" = OrderedDict()
_BEAMS_KEPT = 16


def build_beam(case: Case) -> BeamModel:
    """Discretise the members of ``case`` into two-node geometrically exact beam elements.

    A case is immutable, and so is what it discretises into: the beam of one of the cases asked
    for last (the very object) is given again, not built anew (an analysis makes its residuals
    and its solves from the same case many times; building takes about 1.5 ms for 20 elements).
    The beam's arrays are shared: read them, never write into them."""
    key = id(case)
    hit = _BEAMS.get(key)
    if hit is not None and hit[0]() is case:
        return hit[1]
    beam = _build_beam(case)
    try:
        ref = weakref.ref(case, lambda r, key=key: _forget_beam(key, r))
    except TypeError:  # an object without weak references: not kept
        return beam
    _BEAMS[key] = (ref, beam)
    while len(_BEAMS) > _BEAMS_KEPT:
        _BEAMS.popitem(last=False)
    return beam


def _forget_beam(key: int, ref) -> None:
    """The case of ``ref`` is gone: so is its beam (unless the key already holds another case's)."""
    hit = _BEAMS.get(key)
    if hit is not None and hit[0] is ref:
        _BEAMS.pop(key, None)


def _build_beam(case: Case) -> BeamModel:
    pitch = np.deg2rad(case.flight.root_aoa_deg)
    R_pitch = rotation_about([0.0, 1.0, 0.0], pitch)
    center = _point(case, case.reference_point)  # the first clamp, or a free structure's reference point

    # ---- nodes of every member, joined: rigid joints share a node, hinges get a node of their own
    meshes = [_member_nodes(case, m) for m in case.members]
    index = {m.name: k for k, m in enumerate(case.members)}
    merged: dict[tuple[int, int], tuple[int, int]] = {}  # (member, local node) -> the node it is
    for j in case.joints:
        if j.kind is JointKind.RIGID:
            ka, kb = index[j.a.member], index[j.b.member]
            ia = int(np.argmin(np.abs(meshes[ka][0] - j.a.eta)))
            ib = int(np.argmin(np.abs(meshes[kb][0] - j.b.eta)))
            a, b = (ka, ia), (kb, ib)
            while a in merged:
                a = merged[a]
            while b in merged:
                b = merged[b]
            if a != b:
                merged[max(a, b)] = min(a, b)  # the later member's node becomes the earlier one's
    numbers: dict[tuple[int, int], int] = {}
    positions = []
    for k, (eta, X) in enumerate(meshes):
        for i in range(eta.size):
            a = (k, i)
            while a in merged:
                a = merged[a]
            if a != (k, i):
                numbers[(k, i)] = numbers[a]
            else:
                numbers[(k, i)] = len(positions)
                positions.append(X[i])
    X = (np.array(positions) - center) @ R_pitch.T + center
    n_node = X.shape[0]

    members, conn, elem_member, eta_mid = [], [], [], []
    node_eta = np.zeros(n_node)
    assigned = np.zeros(n_node, bool)
    for k, (m, (eta, _)) in enumerate(zip(case.members, meshes)):
        nodes = np.array([numbers[(k, i)] for i in range(eta.size)])
        first = len(conn)
        conn += [(nodes[i], nodes[i + 1]) for i in range(eta.size - 1)]
        elem_member += [k] * (eta.size - 1)
        eta_mid.append(0.5 * (eta[1:] + eta[:-1]))
        new = ~assigned[nodes]
        node_eta[nodes[new]] = eta[new]
        assigned[nodes] = True
        members.append(MemberMesh(m.name, k, nodes, np.arange(first, len(conn)), eta, m.span, m.aero))
    conn = np.array(conn, int).reshape(-1, 2)
    elem_member = np.array(elem_member, int)
    eta_mid = np.concatenate(eta_mid)

    dX = X[conn[:, 1]] - X[conn[:, 0]]
    L0, E, chord_sign = _frames(dX, R_pitch)

    props = {k: np.empty(conn.shape[0]) for k in _SECTION_FIELDS}
    C = np.zeros((conn.shape[0], 6, 6))
    for mm, m in zip(members, case.members):
        sub = _interp_section(m.sections, eta_mid[mm.elements])
        for k in _SECTION_FIELDS:
            props[k][mm.elements] = sub[k]
        C[mm.elements] = _stiffness(m, eta_mid[mm.elements], sub, rigid_length(case, m))
    # built-in twist: each element's section turns nose-up about its own e2 by the twist at its
    # midpoint (a stepped twist, converging as h^2; the nodes are rigid joints between the steps)
    E = E @ _about_e2(chord_sign * np.deg2rad(props["twist_deg"]))
    E_quat = matrix_to_quat(E)

    # ---- lumped inertia: each half element is a rigid body attached to its node
    arm = half_element_arm([case.members[k].inertia for k in elem_member])
    mass = np.zeros(n_node)
    S = np.zeros((n_node, 3))
    dS = np.zeros((n_node, 3))
    J = np.zeros((n_node, 3, 3))
    mu = props["mass"]
    d = chord_sign * (props["mass_axis"] - props["elastic_axis"]) * props["chord"]  # along e1
    J_sec = np.zeros((eta_mid.size, 3, 3))
    J_sec[:, 0, 0] = props["inertia_flap"]
    J_sec[:, 1, 1] = props["inertia_twist"]
    # inertia_twist is about the elastic axis (it includes m d^2, as the case file says);
    # inertia_lag is taken about the centre of mass, so the chordwise offset adds m d^2 here
    J_sec[:, 2, 2] = props["inertia_lag"] + mu * d**2
    for side in (0, 1):
        nodes = conn[:, side]
        half = 0.5 * L0
        m_half = mu * half
        s_mat = np.zeros((eta_mid.size, 3))
        s_mat[:, 0] = m_half * d
        if np.any(arm):  # the corrected bodies' first moment along the element, toward its middle (kinetic only)
            np.add.at(dS, nodes, E[:, :, 1] * ((1.0 if side == 0 else -1.0) * arm * m_half * L0)[:, None])
        # rotary inertia of the half element about the node, about the two bending axes
        J_mat = J_sec * half[:, None, None]
        J_mat[:, 0, 0] += m_half * half**2 / 3
        J_mat[:, 2, 2] += m_half * half**2 / 3
        np.add.at(mass, nodes, m_half)
        np.add.at(S, nodes, np.einsum("eij,ej->ei", E, s_mat))
        np.add.at(J, nodes, np.einsum("eij,ejk,elk->eil", E, J_mat, E))

    first = case.members[0].name
    store_nodes, store_bodies = [], []
    for st in case.stores:
        mm = members[index[st.member or first]]
        local = int(np.argmin(np.abs(mm.eta - st.eta)))
        i = int(mm.nodes[local])
        e = int(mm.elements[min(max(local - 1, 0), mm.elements.size - 1)])  # frame of the inboard element
        Ee = E[e]
        cs = chord_sign[e]
        D = np.array([cs, cs, 1.0])  # section axes (aft, spanwise, up) -> the element's frame
        o = D * np.asarray(st.offset_vector, float)
        Jc = np.diag(st.inertia).astype(float)
        if any(st.inertia_products):
            Jc = D[:, None] * np.asarray(st.inertia_tensor, float) * D[None, :]
        Jn = Jc + st.mass * (o @ o * np.eye(3) - np.outer(o, o))
        mass[i] += st.mass
        S[i] += Ee @ (st.mass * o)
        J[i] += Ee @ Jn @ Ee.T
        store_nodes.append(i)
        store_bodies.append((i, st.mass, Ee @ (st.mass * o), Ee @ Jn @ Ee.T))
    consistent = _consistent_inertia(case, conn, elem_member, E, L0, mu, d, J_sec, n_node, store_bodies, mass, S)

    ln, lf, lm, lfol = [], [], [], []
    for ld in case.loads:
        ln.append(members[index[ld.member or first]].node_at(ld.eta))
        lf.append(ld.force)
        lm.append(ld.moment)
        lfol.append(ld.follower)

    topology = build_topology(case, X, conn, members, R_pitch)
    aero_elements = np.flatnonzero(np.array([case.members[k].aero for k in elem_member], bool))
    return BeamModel(
        X0=X, eta=node_eta, conn=conn, L0=L0, E=E, E_quat=E_quat, C=C,
        chord=props["chord"], elastic_axis=props["elastic_axis"], aero_center=props["aero_center"],
        mass=mass, S=S, J=J, S_kinetic=S + dS if np.any(arm) else None,
        gravity=_gravity(case.flight),
        load_node=np.array(ln, int), load_force=np.array(lf, float).reshape(-1, 3),
        load_moment=np.array(lm, float).reshape(-1, 3), load_follower=np.array(lfol, bool),
        store_node=np.array(store_nodes, int), root_pitch=pitch,
        topology=topology, members=tuple(members), elem_member=elem_member, eta_mid=eta_mid,
        chord_sign=chord_sign, aero_elements=aero_elements, pitch_center=center, consistent=consistent,
    )


#: the inertia kinds lumped at the nodes, and the spanwise distance from its node of the centre
#: of mass of each half element's body, in element lengths (:func:`half_element_arm`)
LUMPED_ARMS = {"lumped": 0.0, "lumped-corrected": 1.0 / 6.0}


def half_element_arm(kinds) -> np.ndarray:
    """For each element (its member's ``inertia``), where its half bodies have their centre of
    mass along the element, from their node toward the element's middle, in element lengths.

    ``lumped``: at the node (0).  ``lumped-corrected``: at L/6, the end correction of the
    trapezoidal rule.  The lumped kinetic energy of the translations is the trapezoidal rule
    over each element, int_0^L mu |v|^2 ds ~ L/2 mu (|v_1|^2 + |v_2|^2); the corrected
    (Euler-Maclaurin) rule, exact for cubics, subtracts L^2/12 [d/ds mu |v|^2]_1^2, and with
    d v/ds = omega x t at a node (the shear-rigid limit) that is the kinetic energy
    v . (omega x S) of a first moment S = +-mu L^2/12 t = m_half (L/6) t at each node.  Inside a
    uniform chain the two first moments at a node cancel, and the rotary inertia m_half (L/2)^2/3
    of the half elements cancels the one-point stiffness's own (kh)^2/24 in the bending
    frequencies; the correction removes what is left, at the free ends: the bending frequencies
    converge as h^4 (docs/theory.md, Accuracy).  Torsion and extension keep their h^2.

    The correction is of the kinetic energy only (``BeamModel.S_kinetic``): gravity still does its
    work on the lumped forces, which is exact for the element's linear displacements (and makes
    the tip deflection of a uniform cantilever under its weight exact at the nodes); the
    equilibria are those of ``lumped``, and an equilibrium is at rest in the equations of motion."""
    return np.array([LUMPED_ARMS.get(k, 0.0) for k in kinds], float)


def _consistent_inertia(case: Case, conn, elem_member, E, L0, mu, d, J_sec, n_node: int,
                        store_bodies, mass, S) -> ConsistentInertia | None:
    """The inertia of the members with ``inertia = "consistent"`` (:mod:`flexwing.structure.inertia`),
    None if every member is lumped.  ``d`` is each element's centre-of-mass offset along its e1,
    ``J_sec`` its section inertia per unit length about the reference line (element frame)."""
    kind = [case.members[k].inertia for k in elem_member]
    is_c = np.array([k not in LUMPED_ARMS for k in kind], bool)
    if not is_c.any():
        return None
    arm = half_element_arm(kind)
    node_mass = np.zeros(n_node)
    node_S = np.zeros((n_node, 3))
    node_J = np.zeros((n_node, 3, 3))
    half = 0.5 * L0
    # about the centre of mass: the offset along e1 leaves the rotary inertia about e1 alone
    J_c = J_sec.copy()
    J_c[:, 1, 1] -= mu * d**2
    J_c[:, 2, 2] -= mu * d**2
    for side in (0, 1):
        nodes = conn[:, side]
        m_half = np.where(is_c, 0.0, mu * half)
        s_mat = np.zeros((conn.shape[0], 3))
        s_mat[:, 0] = m_half * d
        s_mat[:, 1] = (1.0 if side == 0 else -1.0) * arm * m_half * L0  # lumped-corrected elements
        J_mat = np.where(is_c[:, None, None], J_c, J_sec) * half[:, None, None]
        J_mat[:, 0, 0] += m_half * half**2 / 3
        J_mat[:, 2, 2] += m_half * half**2 / 3
        np.add.at(node_mass, nodes, m_half)
        np.add.at(node_S, nodes, np.einsum("eij,ej->ei", E, s_mat))
        np.add.at(node_J, nodes, np.einsum("eij,ejk,elk->eil", E, J_mat, E))
    for i, m, s, j in store_bodies:
        node_mass[i] += m
        node_S[i] += s
        node_J[i] += j
    el = np.flatnonzero(is_c)
    offset = E[el, :, 0] * d[el, None]
    # the linear element's rotations have no inertia but the sections' own about their centre of mass
    linear = np.array([kind[e] == "consistent" for e in el], bool)
    diag = np.diagonal(J_c[el], axis1=1, axis2=2)
    massless = linear & np.any(diag <= 0.0, axis=1)
    singular = None
    if massless.any():
        singular = case.members[int(elem_member[el[np.flatnonzero(massless)[0]]])].name
    return ConsistentInertia(elements=el, n1=conn[el, 0].copy(), n2=conn[el, 1].copy(), mass=mu[el] * L0[el],
                             offset=offset, tangent=E[el, :, 1] * L0[el, None],
                             table=np.array([TABLES[kind[e]] for e in el]).reshape(-1, 6, 6),
                             node_mass=node_mass, node_S=node_S, node_J=node_J,
                             gravity_mass=mass.copy(), gravity_S=S.copy(), singular=singular)


def section_corners(beam: BeamModel, x: np.ndarray, R: np.ndarray) -> np.ndarray:
    """(n_elem, 4, 3): the leading and trailing edge at each end of every element (LE at its first
    node, TE there, LE at its second node, TE there) for node positions ``x`` (n_node, 3) and
    nodal rotation matrices ``R`` (n_node, 3, 3), each in the element's own section frame (so
    that members of different chords and directions meet cleanly at a joint).  For drawing."""
    conn = np.asarray(beam.conn, int)
    E = np.asarray(beam.E, float)
    sign = np.ones(conn.shape[0]) if beam.chord_sign is None else np.asarray(beam.chord_sign, float)
    c, ea = np.asarray(beam.chord, float), np.asarray(beam.elastic_axis, float)
    out = np.empty((conn.shape[0], 4, 3))
    for side in (0, 1):
        n = conn[:, side]
        e1 = np.einsum("eij,ej->ei", R[n], E[:, :, 0]) * sign[:, None]  # chordwise aft
        out[:, 2 * side] = x[n] - (ea * c)[:, None] * e1
        out[:, 2 * side + 1] = x[n] + ((1.0 - ea) * c)[:, None] * e1
    return out
