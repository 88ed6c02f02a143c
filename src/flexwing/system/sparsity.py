"""Sparsity patterns of the residual, from the DOF map (and their column colourings, cached on it).

Rows and columns come in groups: the six unknowns of a free node, the one of a hinge, the
``n_s`` lag states of a strip.  Two groups couple when an element (or a strip, or a hinge) ties
the nodes they are made of (:meth:`flexwing.structure.topology.Topology.pattern`).  Nothing here
assumes a chain of elements or a clamped node 0.

With the lifting line (``coupled``) every strip's load and lag states depend on every strip's
inputs (the induced angles, :mod:`flexwing.aero.induced`): the rows any strip loads, and the
strips' states, then couple with every unknown any strip reads, in one dense block.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from flexwing.numerics import ColouredPattern
from flexwing.structure.topology import Topology


#: coloured patterns by (the DOF map's connectivity, key): the meshes a path or a sweep builds at
#: every point are the same, and their patterns with them
_SHARED: dict = {}


def _cached(topology: Topology, key, make):
    store = topology.__dict__.setdefault("_patterns", {})
    if key not in store:
        shared = (topology.n_node, topology.conn.tobytes(), topology.free.tobytes(), topology.fixed.tobytes(),
                  tuple((h.master, h.slave, h.dof) for h in topology.hinges), key)
        got = _SHARED.get(shared)
        if got is None:
            if len(_SHARED) >= 64:
                _SHARED.pop(next(iter(_SHARED)))
            got = _SHARED[shared] = make()
        store[key] = got
    return store[key]


def structural_pattern(topology: Topology) -> ColouredPattern:
    """Coloured pattern of dR/dq: the unknowns' rows with respect to the unknowns."""
    return _cached(topology, "structural", lambda: ColouredPattern.from_pattern(topology.pattern()))


def nodal_pattern(topology: Topology) -> ColouredPattern:
    """Coloured pattern of the nodal forces (every node) with respect to every node's increment."""

    def make():
        A = topology.node_adjacency()
        return ColouredPattern.from_pattern(sp.kron(A, np.ones((6, 6)), format="csr"))

    return _cached(topology, "nodal", make)


def _strip_blocks(topology: Topology, strip_elements: np.ndarray, n_s: int, coupled: bool = False):
    """(qq, qX, Xq, XX) blocks of the coupled structure-and-strips pattern."""
    from flexwing.structure.topology import expand_group_pattern

    qq = topology.pattern()
    sizes = topology._groups[0]
    loads, reads = topology.element_pattern(strip_elements)
    n_e = len(strip_elements)
    if coupled:
        loads, reads, qq = _all_strips(topology, loads, reads)
    qX = expand_group_pattern(loads, sizes, np.full(n_e, n_s))
    Xq = expand_group_pattern(reads, np.full(n_e, n_s), sizes)
    XX = (sp.csr_matrix(np.ones((n_e * n_s, n_e * n_s))) if coupled
          else sp.kron(sp.eye(n_e), np.ones((n_s, n_s)), format="csr"))
    return qq, qX, Xq, XX


def _all_strips(topology: Topology, loads, reads):
    """(loads, reads, qq) when every strip depends on every strip's inputs: each strip loads the
    rows any strip loads and reads the unknowns any strip reads; qq gains their dense block."""
    from flexwing.structure.topology import expand_group_pattern

    sizes = topology._groups[0]
    loaded = np.asarray(loads.sum(axis=1)).ravel() > 0  # groups x 1
    read = np.asarray(reads.sum(axis=0)).ravel() > 0  # 1 x groups
    n_e = loads.shape[1]
    L = sp.csr_matrix(np.repeat(loaded[:, None], n_e, axis=1).astype(float))
    Rd = sp.csr_matrix(np.repeat(read[None, :], n_e, axis=0).astype(float))
    block = expand_group_pattern(sp.csr_matrix(np.outer(loaded, read).astype(float)), sizes, sizes)
    qq = ((topology.pattern() + block) > 0).astype(float).tocsr()
    return L, Rd, qq


def coupled_structural_pattern(topology: Topology, strip_elements: np.ndarray) -> ColouredPattern:
    """Coloured pattern of dR/dq at rest with strips coupled by the lifting line."""

    def make():
        loads, reads = topology.element_pattern(strip_elements)
        return ColouredPattern.from_pattern(_all_strips(topology, loads, reads)[2])

    return _cached(topology, ("coupled", tuple(strip_elements.tolist())), make)


def step_pattern(topology: Topology, strip_elements: np.ndarray, n_s: int, *, coupled: bool = False) -> ColouredPattern:
    """Coloured pattern of [R; R_X] with respect to [q increments; X] (one time step); ``coupled``:
    the strips are coupled by the lifting line."""

    def make():
        if n_s == 0:
            if coupled:
                return coupled_structural_pattern(topology, strip_elements)
            return ColouredPattern.from_pattern(topology.pattern())
        qq, qX, Xq, XX = _strip_blocks(topology, strip_elements, n_s, coupled)
        return ColouredPattern.from_pattern(sp.vstack([sp.hstack([qq, qX]), sp.hstack([Xq, XX])]).tocsr())

    key = ("step", tuple(strip_elements.tolist()), n_s) + (("coupled",) if coupled else ())
    return _cached(topology, key, make)


def stability_pattern(topology: Topology, strip_elements: np.ndarray, n_s: int, *,
                      coupled: bool = False) -> ColouredPattern:
    """Coloured pattern of [R; Xdot] with respect to [dq, dv, dX] (the linearisation); ``coupled``:
    the strips are coupled by the lifting line."""

    def make():
        qq = topology.pattern()
        if n_s == 0:
            if coupled:
                loads, reads = topology.element_pattern(strip_elements)
                qq = _all_strips(topology, loads, reads)[2]
            return ColouredPattern.from_pattern(sp.hstack([qq, qq]).tocsr())
        qq, qX, Xq, XX = _strip_blocks(topology, strip_elements, n_s, coupled)
        top = sp.hstack([qq, qq, qX])
        bottom = sp.hstack([Xq, Xq, XX])
        return ColouredPattern.from_pattern(sp.vstack([top, bottom]).tocsr())

    key = ("stability", tuple(strip_elements.tolist()), n_s) + (("coupled",) if coupled else ())
    return _cached(topology, key, make)
