"""Initial perturbations of a transient run (added to the static aeroelastic equilibrium).

A velocity or displacement field in the shape of the first flap mode scaled to a given tip
value, a tip twist in the shape of the first twist mode, or any natural mode with a given
amplitude (largest nodal translation, m).  The time-dependent inputs (gusts, root pitch,
speed ramps) are in :mod:`flexwing.system.inputs`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np

from flexwing.errors import ConvergenceError, InputError
from flexwing.structure.beam import BeamState
from flexwing.structure.rotations import quat_mul


# ---- perturbations ---------------------------------------------------------------------------
class PerturbationKind(Enum):
    TIP_VELOCITY = "tip-velocity"  # m/s at the tip, first flap mode shape
    TIP_DISPLACEMENT = "tip-displacement"  # m at the tip, first flap mode shape
    TIP_TWIST = "tip-twist-deg"  # deg at the tip, first twist mode shape
    MODE = "mode"  # amplitude (m, largest translation) of natural mode ``mode`` (1-based)


@dataclass(frozen=True)
class Perturbation:
    """An initial perturbation; see :class:`PerturbationKind`.  ``mode`` is 1-based (frequency order)."""

    kind: PerturbationKind
    amplitude: float
    mode: int = 1

    def __post_init__(self):
        if not isinstance(self.kind, PerturbationKind):
            object.__setattr__(self, "kind", parse_kind(self.kind))
        if not math.isfinite(self.amplitude):
            raise InputError("perturbation", f"amplitude must be finite, got {self.amplitude}")
        if self.mode < 1:
            raise InputError("perturbation", f"mode numbers start at 1, got {self.mode}")

    @staticmethod
    def parse(text: str) -> "Perturbation":
        """``tip-velocity=0.1``, ``tip-displacement=0.01``, ``tip-twist-deg=0.5``, ``mode=2:0.005``."""
        key, sep, value = text.partition("=")
        if not sep:
            raise InputError("--perturb", f"cannot read {text!r}", value=text,
                             hint="write KIND=VALUE, KIND one of " + ", ".join(k.value for k in PerturbationKind))
        kind = parse_kind(key.strip(), "--perturb")
        mode = 1
        try:
            if kind is PerturbationKind.MODE:
                m, _, a = value.partition(":")
                if not a:
                    raise ValueError
                mode, amp = int(m), float(a)
            else:
                amp = float(value)
        except ValueError:
            hint = "mode=INDEX:AMPLITUDE, e.g. mode=2:0.005" if kind is PerturbationKind.MODE else "a number"
            raise InputError("--perturb", f"cannot read the value in {text!r}", value=text, hint=hint) from None
        return Perturbation(kind, amp, mode)


def parse_kind(text, key: str = "perturbation") -> PerturbationKind:
    for k in PerturbationKind:
        if text == k.value or text == k.name or text == k:
            return k
    raise InputError(key, f"unknown perturbation {text!r}", value=text,
                     hint="one of " + ", ".join(k.value for k in PerturbationKind))


# ---- applying perturbations to a state ----------------------------------------------------------
def strain_consistent(residual, state: BeamState, d: np.ndarray) -> BeamState:
    """``state`` moved by a small increment ``d`` of the unknowns (n_dof,) of ``residual``.

    Rotations turn by exp(spin) (hinges by their angle); positions are rebuilt from the clamps
    along the spanning tree of the DOF map with the element strains changed only to first order
    in ``d`` (:meth:`flexwing.system.residual.Residual.strain_update`).  ``residual.update(state, d)``
    would add O(|spin|^2) stretch and shear, which the nearly rigid axial and shear springs turn
    into large forces (an eigenvector of amplitude 1e-4 rad then starts with axial accelerations
    of 1e4 m/s^2)."""
    return residual.strain_update(state, d)


def natural_modes(residual, state, n=12):
    """Lowest natural modes of ``residual`` (in vacuo) about ``state``, on the unknowns:
    (frequencies Hz, shapes on the unknowns, nodal shapes (n_node, 6), kinds).  Each shape is
    scaled so that its largest generalised displacement, max(|translation|, span x |rotation|),
    is 1 (a twist mode has next to no translation)."""
    from flexwing.analysis.modal import nodal_shapes
    from flexwing.structure.modes import label_modes
    from flexwing.system.linear import natural_modes as modes

    beam = residual.beam
    span = float(np.ptp(beam.X0, axis=0).max()) or 1.0
    w2, V = modes(residual, state, n)
    raw, _ = nodal_shapes(residual, state, V)
    scales = [max(np.abs(phi[:, :3]).max(), span * np.abs(phi[:, 3:]).max()) for phi in raw]
    V = V / np.array(scales)[None, :]
    shapes, dphi = nodal_shapes(residual, state, V)
    kinds, _, _ = label_modes(shapes, beam, state, dphi)
    return np.sqrt(np.maximum(w2, 0)) / (2 * np.pi), V, shapes, kinds


def nodal_load(residual, state, R: np.ndarray) -> np.ndarray:
    """A nodal load (n_node, 6) whose generalised forces are ``R`` (n_dof,): ``T^T f = R``."""
    topo = residual.topology
    F = topo.n_free_nodes
    f = np.zeros((residual.beam.n_node, 6))
    f[topo.free] = R[: 6 * F].reshape(F, 6)
    if topo.hinges:
        a = topo.current_axes(state.p)
        m = a * R[6 * F:][:, None]
        f[topo.hinge_slaves, 3:] += m
        np.add.at(f, (topo.hinge_masters, slice(3, 6)), -m)
    return f


def held_start(residual, state, load, at_rest=None):
    """The static equilibrium of ``at_rest`` (the run's loads: the residual at rest with the time
    model; or ``residual``, in vacuo) plus the dead nodal ``load`` (n_node, 6)."""
    from flexwing.analysis.static import newton_problem
    from flexwing.solvers.newton import solve_with_load_stepping

    base = at_rest if at_rest is not None else residual
    held = base.with_dead_load(load)
    problem = newton_problem(held, base.case.solver.update)
    out, rep = solve_with_load_stepping(problem, state, base.case.solver, start=1.0)
    if not rep.converged:
        out, rep = solve_with_load_stepping(problem, state, base.case.solver)
    if not rep.converged:
        raise InputError("perturbation", f"the wing cannot be held at this perturbation ({rep.message})",
                         hint="give a smaller amplitude")
    return BeamState(np.array(out.x, float), np.array(out.p, float), np.array(out.phi, float))


def apply_perturbations(perturbations, residual, state, M, *, about, case, at_rest=None,
                        hold_current: bool = False, modes=None):
    """(state displaced by the perturbations, their generalised velocity field); the natural modes
    of ``residual`` (the structure in vacuo, mass matrix M) at ``about`` (or ``modes``, from
    :func:`natural_modes`), and ``at_rest`` the residual at rest with the run's aerodynamics (None
    without air).

    A velocity perturbation is the mode shape times the amplitude.  A displacement perturbation
    is a held start: the static equilibrium under the run's loads plus a dead load in the shape
    of the mode's inertia forces (M phi), scaled so that the measured quantity (tip flap
    displacement, tip twist, largest nodal translation) equals the amplitude; the run releases
    it.  (Adding a finite mode shape to the positions directly would strain the nearly rigid
    axial and shear springs and start the stiff modes.)  With ``hold_current`` (a start that is
    not an equilibrium, e.g. the final state of a moving run) the dead load also holds ``state``
    itself, so the displacement is added to the current configuration rather than to the
    static equilibrium.
    """
    from flexwing.structure.beam import section_twist

    beam = residual.beam
    if not perturbations:
        return state, np.zeros(residual.n_dof)
    base = at_rest if at_rest is not None else residual
    preload = None
    if hold_current and any(pt.kind is not PerturbationKind.TIP_VELOCITY and pt.amplitude != 0.0
                            for pt in perturbations):
        preload = nodal_load(base, state, base.static_residual(state)[0])  # the load that holds ``state``
    freqs, V, shapes, kinds = modes if modes is not None else natural_modes(residual, about)
    vel = np.zeros(residual.n_dof)
    tip = beam.tip_node

    def first(kind):
        for j, k in enumerate(kinds):
            if k == kind:
                return j
        raise InputError("perturbation", f"no {kind} mode among the {len(shapes)} lowest modes")

    for pt in perturbations:
        if pt.amplitude == 0.0:
            continue
        if pt.kind is PerturbationKind.TIP_VELOCITY:
            j = first("flap")
            vel += pt.amplitude * V[:, j] / shapes[j][tip, 2]
            continue
        x0, tw0 = state.x, section_twist(beam, state)
        if pt.kind is PerturbationKind.TIP_DISPLACEMENT:
            j, target = first("flap"), pt.amplitude
            measure = lambda s: s.x[tip, 2] - x0[tip, 2]  # noqa: E731
        elif pt.kind is PerturbationKind.TIP_TWIST:
            j, target = first("twist"), math.radians(pt.amplitude)
            measure = lambda s: section_twist(beam, s) - tw0  # noqa: E731
        else:
            if pt.mode > len(shapes):
                raise InputError("perturbation", f"mode {pt.mode} is beyond the {len(shapes)} computed")
            j, target = pt.mode - 1, abs(pt.amplitude)
            span = case.length_scale

            def measure(s, x0=x0, p0=state.p):
                from flexwing.structure.rotations import quat_conj, rotvec_from_quat

                rot = rotvec_from_quat(quat_mul(s.p, quat_conj(p0)))
                return float(max(np.linalg.norm(s.x - x0, axis=1).max(), span * np.linalg.norm(rot, axis=1).max()))
        F = nodal_load(residual, about, (M @ V[:, j]) * (2 * np.pi * freqs[j]) ** 2)
        lin = measure(residual.update(state, 1e-6 * V[:, j])) / 1e-6  # response per unit load factor (linear)
        lam = target / lin
        held = state
        for _ in range(8):  # secant-free rescaling: the response is close to linear in lam
            load = lam * F if preload is None else lam * F + preload
            held = held_start(residual, held, load, at_rest)
            m = measure(held)
            if abs(m - target) <= 1e-6 * abs(target):
                break
            lam = lam * target / m if m != 0.0 else 2.0 * lam
        if not abs(m - target) <= 1e-3 * abs(target):
            raise ConvergenceError(f"perturbation {pt.kind.value}={pt.amplitude:g} not reached: the held start "
                                   f"gives {m:.6g} (target {target:.6g}) after 8 load rescalings; give a smaller "
                                   "amplitude")
        state = held
    return state, vel
