"""What kind a mode shape is: where its strain energy lies.

A shape (nodal increments (n_node, 6), and hinge angles) strains each element by
``d eps = d(eps)/dq . shape`` (complex step); its strain energy by component,
``1/2 L0 d eps_i (C d eps)_i``, summed over the elements, is split into flap (vertical shear and
flap bending), lag (chordwise shear and lag bending), twist and axial, and a hinge spring's
``1/2 k dphi^2`` into hinge.  A shape is labelled by its largest share; one that strains nothing
(a rigid-body motion, or a hinge with no spring) is ``rigid``, or ``hinge`` if a hinge turns in it.
The order of a mode counts the modes of the same kind.
"""

from __future__ import annotations

import numpy as np

from flexwing.numerics import H
from flexwing.structure.beam import strains

KINDS = ("flap", "lag", "twist", "axial", "hinge", "rigid")
_GROUPS = {"lag": (0, 5), "axial": (1,), "flap": (2, 3), "twist": (4,)}
#: strains (times element length) below this fraction of a shape's size count as none: a rigid-body motion,
#: or a hinge turning, restrained by gravity or a spring, not by the members' stiffness (an elastic mode's
#: strains are about the shape's size over the number of elements)
RIGID_TOL = 1e-4


def strain_increments(beam, state, shapes: np.ndarray) -> np.ndarray:
    """The element strains of nodal shapes (..., n_node, 6) to first order, (..., n_elem, 6): all of
    them in one complex step (each shape's its own, as if alone)."""
    return strains(beam, state.perturbed(1j * H * shapes)).imag / H


def strain_energy_fractions(beam, state, shape: np.ndarray, dphi=None, deps: np.ndarray | None = None) -> dict[str, float]:
    """Fractions of the strain energy of a nodal shape (n_node, 6) by kind: flap, lag, twist, axial
    (and hinge, on a structure with hinges).  All zero for a shape that strains nothing.  ``deps``:
    its strains (:func:`strain_increments`), if already known."""
    if deps is None:
        deps = strain_increments(beam, state, shape)
    w = np.einsum("e,ei,ei->i", beam.L0, deps, np.einsum("eij,ej->ei", beam.C, deps))
    parts = {k: float(w[list(idx)].sum()) for k, idx in _GROUPS.items()}
    hinges = beam.topology.hinges if beam.topology is not None else ()
    if hinges:
        turns = np.zeros(len(hinges)) if dphi is None else np.real(np.asarray(dphi, complex))
        parts["hinge"] = float(sum(h.stiffness * a * a for h, a in zip(hinges, turns)))
    total = sum(parts.values())
    # unstrained (a rigid-body motion, a free hinge): every element's strain times its length,
    # a displacement, is round-off beside the shape's own size
    stretch = float(np.max(np.abs(deps) * beam.L0[:, None], initial=0.0))
    if total <= 0.0 or stretch <= RIGID_TOL * max(float(np.abs(shape).max()), 1e-300):
        return {k: 0.0 for k in parts}
    return {k: v / total for k, v in parts.items()}


def label_modes(shapes, beam, state, dphi=None):
    """(kinds, orders, fractions) of nodal mode shapes (each (n_node, 6)); ``dphi`` their hinge
    angles (one array per shape) on a structure with hinges."""
    kinds, fractions = [], []
    deps = strain_increments(beam, state, np.asarray(shapes)) if len(shapes) else ()
    for j, phi in enumerate(shapes):
        d = None if dphi is None else dphi[j]
        fr = strain_energy_fractions(beam, state, phi, d, deps[j])
        fractions.append(fr)
        if any(fr.values()):
            kinds.append(max(fr, key=fr.get))
        else:
            turns = d is not None and np.abs(np.asarray(d)).max(initial=0.0) > 1e-6 * max(np.abs(phi).max(), 1e-300)
            kinds.append("hinge" if turns else "rigid")
    counts = {k: 0 for k in KINDS}
    orders = []
    for k in kinds:
        counts[k] += 1
        orders.append(counts[k])
    return kinds, orders, fractions
