"""Natural modes about an equilibrium (or about the undeformed structure).

The tangent stiffness of the residual at rest at the equilibrium (prestress from gravity,
stores and loads included), without the air, and the mass matrix about the deformed state give
K phi = omega^2 M phi (:func:`flexwing.system.linear.natural_modes`, in the strain chart).  Each mode is labelled
by where its strain energy lies (:mod:`flexwing.structure.modes`): flap, lag, twist, axial,
hinge, or rigid; its order counts modes of the same kind.
"""

from __future__ import annotations

import numpy as np

from flexwing.analysis.static import solve_static, static_residual
from flexwing.model import Case
from flexwing.results import ModalResult, Mode, StaticResult
from flexwing.structure.modes import label_modes
from flexwing.system.linear import natural_modes


def nodal_shapes(residual, state, V: np.ndarray) -> tuple[list[np.ndarray], list[np.ndarray] | None]:
    """Mode shapes on the unknowns (columns of V) as nodal shapes (n_node, 6), and their hinge
    angles (None without hinges)."""
    topo = residual.topology
    shapes = [np.real(topo.expand(V[:, j], state.p)) for j in range(V.shape[1])]
    dphi = [V[6 * topo.n_free_nodes:, j] for j in range(V.shape[1])] if topo.hinges else None
    return shapes, dphi


def _same_structure(a: Case, b: Case) -> bool:
    """Whether two cases have one structure: they may differ in what modes in vacuo about a given
    equilibrium do not read (the title, the air and its control surfaces, the speed and the path,
    the damping, the solver)."""
    from dataclasses import replace

    def key(c):
        return replace(c, title="", source="", aero=None, controls=(), damping=None, solver=None,
                       flight=replace(c.flight, speed=0.0, density=0.0, path_angle_deg=0.0))

    return a is b or key(a) == key(b)


def solve_modes(case: Case, *, n: int = 10, undeformed: bool = False, about: StaticResult | None = None) -> ModalResult:
    """The ``n`` lowest natural modes about the static equilibrium of the case.

    ``undeformed=True`` takes them about the reference (no prestress); ``about`` takes them about
    a given equilibrium (which must have converged); a free structure (``[body]``) has no static
    equilibrium, so its modes are about the undeformed structure, its six rigid-body motions first
    (kind ``rigid``, frequency zero to round-off).  The modes are in vacuo: at a flight speed
    the aerodynamic loads prestress the structure, but their stiffness and damping are left to the
    aeroelastic eigenproblem (:mod:`flexwing.analysis.flutter`).
    """
    from flexwing.errors import ConvergenceError, InputError, whole_number

    whole_number(n, "n")
    if about is not None:
        if undeformed:
            raise InputError("undeformed", "give either undeformed=True or an equilibrium to take the modes about "
                             "(about=), not both", value=undeformed)
        if not isinstance(about, StaticResult):
            raise InputError("about", f"must be a StaticResult (an equilibrium), got {type(about).__name__}",
                             value=repr(about)[:80])
        if not _same_structure(about.case, case):
            raise InputError("about", "is an equilibrium of another structure than the case's "
                             f"({about.case.title or 'untitled'} against {case.title or 'untitled'})",
                             hint="solve the case's own equilibrium (solve_static) or leave about out")
    if case.is_free and about is None:  # a free structure has no static equilibrium: about its reference
        undeformed = True
    if undeformed:
        system = static_residual(case, aerodynamics=False)
        state = system.reference_state()
        eq = None
        lam = 0.0
    else:
        eq = about if about is not None else solve_static(case)
        if not eq.converged:
            raise ConvergenceError(f"the static equilibrium did not converge: {eq.message}", result=eq)
        # in vacuo modes about the deformed structure: the prestress of the air is in the state, its
        # stiffness is not (that belongs to the aeroelastic eigenproblem)
        system = static_residual(case, speed=eq.speed, linear_structure=eq.linear_structure, beam=eq.beam,
                                 aerodynamics=False)
        state = eq.state
        lam = 1.0
    beam = system.beam
    from flexwing.numerics import blas_threads

    # one BLAS thread, as the flutter sweeps and the command line: on these small dense matrices
    # more threads only synchronise (10 modes of the 20-element wing with store, about its
    # equilibrium: 9.7 ms against 15.6 ms on 2 cores)
    with blas_threads(1):
        if system.linear:  # the linear structural model has no strain chart: its K is well scaled as it is
            from flexwing.solvers.eigen import structural_modes

            w2, V = structural_modes(system.static_jacobian(state, lam).toarray(), system.mass_matrix(state), n,
                                     symmetric=None)
        else:
            w2, V = natural_modes(system, state, n, load_factor=lam, symmetric=None)
    freqs = np.sqrt(np.maximum(w2, 0.0)) / (2 * np.pi)
    raw, dphi = nodal_shapes(system, state, V)
    shapes, turns = [], []
    for j, phi in enumerate(raw):
        scale = np.abs(phi[:, :3]).max()
        if scale == 0:
            scale = np.abs(phi).max()
        k = np.unravel_index(np.argmax(np.abs(phi)), phi.shape)
        shapes.append(phi / scale * np.sign(phi[k]))
        if dphi is not None:
            turns.append(np.real(dphi[j]) / scale * np.sign(phi[k]))
    kinds, orders, fractions = label_modes(shapes, beam, state, turns if dphi is not None else None)
    modes = tuple(
        Mode(float(f), k, o, s, fr) for f, k, o, s, fr in zip(freqs, kinds, orders, shapes, fractions)
    )
    return ModalResult(modes=modes, equilibrium=eq, undeformed=undeformed, beam=beam)
