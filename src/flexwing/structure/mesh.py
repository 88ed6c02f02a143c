"""From a :class:`~flexwing.model.Case` to the arrays of the beam model.

The reference line is split into two-node elements; nodes are placed at every
keypoint of the line and at every store and point-load station, the remaining
elements spread over the segments in proportion to their length.  Each element
carries a reference frame ``E`` (columns e1 chordwise aft, e2 along the element,
e3 up), section stiffness ``C`` (6x6 in that frame, order: forces along e1, e2,
e3, then moments about e1 (flap bending), e2 (twist), e3 (lag bending)) and its
distributed inertia, which is lumped at the nodes as rigid bodies (mass ``m``,
first moment ``S`` and inertia tensor ``J`` about the node, stored in the global
frame of the reference configuration).  The whole reference configuration is
pitched about the root by the root angle of attack, and each element's section is
turned nose-up about its own axis by the built-in twist at its midpoint.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexwing.model import Case, Section
from flexwing.structure.rotations import matrix_to_quat, rotation_about

#: a stiffness "effectively rigid" when not given: this factor times max(EI, GJ) / span^2
RIGID_FACTOR = 1.0e6

_SECTION_FIELDS = (
    "chord", "elastic_axis", "mass_axis", "aero_center", "GJ", "EI_flap", "EI_lag", "mass",
    "inertia_twist", "inertia_flap", "inertia_lag", "twist_deg",
)


@dataclass(frozen=True, eq=False)
class BeamModel:
    """Arrays of the discretised wing (reference configuration, SI units)."""

    X0: np.ndarray  # (n_node, 3) reference node positions
    eta: np.ndarray  # (n_node,) span fraction (arc length) of each node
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
        return self.n_node - 1


def _interp_section(sections: tuple[Section, ...], eta: np.ndarray) -> dict[str, np.ndarray]:
    """Section properties at span fractions ``eta`` (linear between stations)."""
    if len(sections) == 1:
        s = sections[0]
        return {k: np.full(eta.shape, float(getattr(s, k))) for k in _SECTION_FIELDS}
    stations = np.array([s.eta for s in sections])
    return {k: np.interp(eta, stations, [float(getattr(s, k)) for s in sections]) for k in _SECTION_FIELDS}


def _stiffness(case: Case, eta_mid: np.ndarray, props: dict[str, np.ndarray]) -> np.ndarray:
    span = case.wing.span
    secs = case.wing.sections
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


def _breakpoints(case: Case, seg_len: np.ndarray) -> np.ndarray:
    """Span fractions where a node must be: keypoints, stores, point loads."""
    span = seg_len.sum()
    pts = {0.0, 1.0}
    pts.update(float(v) for v in np.cumsum(seg_len)[:-1] / span)
    pts.update(float(s.eta) for s in case.stores)
    pts.update(float(p.eta) for p in case.loads)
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


def build_beam(case: Case) -> BeamModel:
    """Discretise the wing of ``case`` into two-node geometrically exact beam elements."""
    P = np.asarray(case.wing.reference_line, float)
    seg_len = np.linalg.norm(np.diff(P, axis=0), axis=1)
    span = seg_len.sum()
    cum = np.concatenate(([0.0], np.cumsum(seg_len))) / span

    bps = _breakpoints(case, seg_len)
    counts = _distribute(np.diff(bps), case.wing.elements)
    eta = np.concatenate([np.linspace(a, b, c, endpoint=False) for a, b, c in zip(bps[:-1], bps[1:], counts)] + [[1.0]])
    X = np.stack([np.interp(eta, cum, P[:, i]) for i in range(3)], axis=-1)
    # merge keypoint-station nodes exactly onto the polyline (interp already does) and pitch about the root
    pitch = np.deg2rad(case.flight.root_aoa_deg)
    R_pitch = rotation_about([0.0, 1.0, 0.0], pitch)
    X = (X - P[0]) @ R_pitch.T + P[0]

    n_node = X.shape[0]
    conn = np.stack((np.arange(n_node - 1), np.arange(1, n_node)), axis=-1)
    dX = X[1:] - X[:-1]
    L0 = np.linalg.norm(dX, axis=1)
    e2 = dX / L0[:, None]
    up = R_pitch @ np.array([0.0, 0.0, 1.0])
    e3 = up - (e2 @ up)[:, None] * e2
    bad = np.linalg.norm(e3, axis=1) < 1e-8  # element along the vertical: use the chordwise axis
    if np.any(bad):
        aft = R_pitch @ np.array([1.0, 0.0, 0.0])
        alt = np.cross(aft, e2[bad])
        e3[bad] = alt
    e3 /= np.linalg.norm(e3, axis=1)[:, None]
    e1 = np.cross(e2, e3)
    E = np.stack((e1, e2, e3), axis=-1)  # columns

    eta_mid = 0.5 * (eta[1:] + eta[:-1])
    props = _interp_section(case.wing.sections, eta_mid)
    # built-in twist: each element's section turns nose-up about its own e2 by the twist at its
    # midpoint (a stepped twist, converging as h^2; the nodes are rigid joints between the steps)
    E = E @ _about_e2(np.deg2rad(props["twist_deg"]))
    E_quat = matrix_to_quat(E)
    C = _stiffness(case, eta_mid, props)

    # ---- lumped inertia: each half element is a rigid body attached to its node
    mass = np.zeros(n_node)
    S = np.zeros((n_node, 3))
    J = np.zeros((n_node, 3, 3))
    mu = props["mass"]
    d = (props["mass_axis"] - props["elastic_axis"]) * props["chord"]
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
        # rotary inertia of the half element about the node, about the two bending axes
        J_mat = J_sec * half[:, None, None]
        J_mat[:, 0, 0] += m_half * half**2 / 3
        J_mat[:, 2, 2] += m_half * half**2 / 3
        np.add.at(mass, nodes, m_half)
        np.add.at(S, nodes, np.einsum("eij,ej->ei", E, s_mat))
        np.add.at(J, nodes, np.einsum("eij,ejk,elk->eil", E, J_mat, E))

    store_nodes = []
    for st in case.stores:
        i = int(np.argmin(np.abs(eta - st.eta)))
        e = min(max(i - 1, 0), n_node - 2)  # frame of the inboard element
        Ee = E[e]
        o = np.array([st.offset[0], 0.0, st.offset[1]])
        Jc = np.diag(st.inertia).astype(float)
        Jn = Jc + st.mass * (o @ o * np.eye(3) - np.outer(o, o))
        mass[i] += st.mass
        S[i] += Ee @ (st.mass * o)
        J[i] += Ee @ Jn @ Ee.T
        store_nodes.append(i)

    ln, lf, lm, lfol = [], [], [], []
    for ld in case.loads:
        i = int(np.argmin(np.abs(eta - ld.eta)))
        ln.append(i)
        lf.append(ld.force)
        lm.append(ld.moment)
        lfol.append(ld.follower)

    return BeamModel(
        X0=X, eta=eta, conn=conn, L0=L0, E=E, E_quat=E_quat, C=C,
        chord=props["chord"], elastic_axis=props["elastic_axis"], aero_center=props["aero_center"],
        mass=mass, S=S, J=J,
        gravity=np.array([0.0, 0.0, -case.flight.gravity]),
        load_node=np.array(ln, int), load_force=np.array(lf, float).reshape(-1, 3),
        load_moment=np.array(lm, float).reshape(-1, 3), load_follower=np.array(lfol, bool),
        store_node=np.array(store_nodes, int), root_pitch=pitch,
    )
