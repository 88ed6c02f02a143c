"""Sparsity patterns of the residual, from the DOF map (and their column colourings, cached on it).

Rows and columns come in groups: the six unknowns of a free node, the one of a hinge, the
``n_s`` lag states of a strip.  Two groups couple when an element (or a strip, or a hinge) ties
the nodes they are made of (:meth:`flexwing.structure.topology.Topology.pattern`).  Nothing here
assumes a chain of elements or a clamped node 0.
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


def _strip_blocks(topology: Topology, strip_elements: np.ndarray, n_s: int):
    """(qq, qX, Xq, XX) blocks of the coupled structure-and-strips pattern."""
    from flexwing.structure.topology import expand_group_pattern

    qq = topology.pattern()
    sizes = topology._groups[0]
    loads, reads = topology.element_pattern(strip_elements)
    n_e = len(strip_elements)
    qX = expand_group_pattern(loads, sizes, np.full(n_e, n_s))
    Xq = expand_group_pattern(reads, np.full(n_e, n_s), sizes)
    XX = sp.kron(sp.eye(n_e), np.ones((n_s, n_s)), format="csr")
    return qq, qX, Xq, XX


def step_pattern(topology: Topology, strip_elements: np.ndarray, n_s: int) -> ColouredPattern:
    """Coloured pattern of [R; R_X] with respect to [q increments; X] (one time step)."""

    def make():
        if n_s == 0:
            return ColouredPattern.from_pattern(topology.pattern())
        qq, qX, Xq, XX = _strip_blocks(topology, strip_elements, n_s)
        return ColouredPattern.from_pattern(sp.vstack([sp.hstack([qq, qX]), sp.hstack([Xq, XX])]).tocsr())

    return _cached(topology, ("step", tuple(strip_elements.tolist()), n_s), make)


def stability_pattern(topology: Topology, strip_elements: np.ndarray, n_s: int) -> ColouredPattern:
    """Coloured pattern of [R; Xdot] with respect to [dq, dv, dX] (the linearisation)."""

    def make():
        qq = topology.pattern()
        if n_s == 0:
            return ColouredPattern.from_pattern(sp.hstack([qq, qq]).tocsr())
        qq, qX, Xq, XX = _strip_blocks(topology, strip_elements, n_s)
        top = sp.hstack([qq, qq, qX])
        bottom = sp.hstack([Xq, Xq, XX])
        return ColouredPattern.from_pattern(sp.vstack([top, bottom]).tocsr())

    return _cached(topology, ("stability", tuple(strip_elements.tolist()), n_s), make)
