"""Nonlinear time marching of the wing: beam dynamics + unsteady strip aerodynamics, monolithic.

The residual (one for all analyses, ARCHITECTURE.md) with inertia, damping and the lag states:

    r_s = f_inertia(q, v, vdot) + C_s v + f_int(q) - f_ext(q) - f_aero(q, v, X, t) = 0   (free nodes)
    r_X = Xdot - G(q, v, X, t) = 0                                                        (strips)

Inertia of the lumped nodal rigid bodies (mass m, first moment S and inertia J about the node,
both current and spatial, :func:`~flexwing.structure.beam.nodal_inertia`), gravity g folded in:

    force  = m (a - g) + alpha x S + omega x (omega x S)
    moment = S x (a - g) + J alpha + omega x (J omega)

with v = [velocity, spatial angular velocity omega] and vdot = [a, alpha]; with
``aero.apparent_mass`` the flat plate's added mass adds M_a(q) vdot
(:meth:`~flexwing.coupling.StripTheory.apparent_mass_blocks`).  C_s is the
structural damping of the case (modal ratios or Rayleigh, :func:`structural_damping`) about the
initial equilibrium.  The scheme is :mod:`flexwing.analysis.integrator` (generalised-α on the
rotation group).  The root node is clamped, or follows a prescribed pitch rotation.

``simulate`` starts by default from the static aeroelastic equilibrium at the speed, computed
with the steady loads of the very aerodynamic model used in time (so an unperturbed run stays
at rest), adds the perturbations, and marches to ``t_end``.  Non-convergence is data on the
result (``converged``, ``message``); with a ``writer`` (:mod:`flexwing.io.history`) the run is
written as it goes, survives Ctrl-C and can be resumed bit-identically.
"""

from __future__ import annotations

import hashlib
import json
import math
import signal
import threading
from dataclasses import dataclass, field, replace
from typing import Callable, Sequence

import numpy as np
import scipy.sparse as sp

from flexwing.analysis.excitation import (  # noqa: F401  (strain_consistent: re-exported)
    Flow, Perturbation, RootPitch, SpeedRamp, apply_perturbations, strain_consistent,
)
from flexwing.analysis.integrator import (
    GeneralisedAlpha, IntegratorOptions, StepFailure, StepState,
)
from flexwing.errors import ConvergenceError, InputError
from flexwing.model import Case
from flexwing.numerics import ColouredPattern, blas_threads
from flexwing.structure.beam import (
    BeamState, external_forces, internal_forces, mass_matrix_blocks, nodal_inertia, strain_energy,
)
from flexwing.structure.mesh import BeamModel, build_beam
from flexwing.structure.rotations import cross, matvec, quat_from_rotvec, quat_mul, quat_to_matrix

__all__ = ["simulate", "TimeHistory", "InitialCondition", "AeroelasticDynamics", "section_twists",
           "mechanical_energy", "strain_consistent", "IntegratorOptions"]

#: weight of the lag states in Newton's convergence test (the structure's translations are
#: weighted by 1/span, its rotations by 1 rad)
AERO_STATE_WEIGHT = 0.1

RECORD_FIELDS = ("t", "x", "p", "v", "X", "cl", "cd", "cm", "alpha", "root_load", "iterations")


# ---- the dynamic system ------------------------------------------------------------------------
def step_pattern(n_node: int, n_s: int) -> sp.csr_matrix:
    """Sparsity of [r_s (free nodes); r_X (strips)] w.r.t. [h Dq (free nodes); X] for a chain of
    elements: node i couples to nodes i-1..i+1 (elements, strip loads) and strip e to nodes e, e+1."""
    nf, n_e = n_node - 1, n_node - 1
    nn = sp.diags([np.ones(nf - abs(k)) for k in (-1, 0, 1)], [-1, 0, 1], shape=(nf, nf))
    qq = sp.kron(nn, np.ones((6, 6)))
    if n_s == 0:
        return qq.tocsr()
    rows = [e - 1 for e in range(n_e) if e >= 1] + list(range(n_e))  # free index of nodes e and e+1
    cols = [e for e in range(n_e) if e >= 1] + list(range(n_e))
    ne = sp.csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(nf, n_e))
    top = sp.hstack([qq, sp.kron(ne, np.ones((6, n_s)))])
    bottom = sp.hstack([sp.kron(ne.T, np.ones((n_s, 6))), sp.kron(sp.eye(n_e), np.ones((n_s, n_s)))])
    return sp.vstack([top, bottom]).tocsr()


class AeroelasticDynamics:
    """The residual of the wing in motion, in the form :class:`GeneralisedAlpha` integrates."""

    def __init__(self, case: Case, beam: BeamModel, *, speed: float, model=None, gravity: bool = True,
                 damping: np.ndarray | None = None, flow: Flow | None = None,
                 root_pitch: RootPitch | None = None, pitch_offset: float = 0.0):
        self.case = case
        self.beam = beam
        self.n_node = beam.n_node
        self.n_free = 6 * (beam.n_node - 1)
        self.g = np.array(beam.gravity, float) if gravity else np.zeros(3)
        self.has_loads = bool(beam.load_node.size)
        self.strips = None
        if model is not None:
            from flexwing.coupling import StripTheory

            self.strips = StripTheory(case, beam, model, speed=speed)
        self.model = model
        n_s = model.n_states if model is not None else 0
        self.X_shape = (beam.n_elem, n_s)
        self.damping = damping
        self.flow = flow if flow is not None else Flow(speed)
        self.root_pitch = root_pitch
        self.pitch_offset = float(pitch_offset)  # theta(t0), already built into the reference
        self.pattern = ColouredPattern.from_pattern(step_pattern(beam.n_node, n_s))
        w = np.ones((beam.n_node - 1, 6))
        w[:, :3] = 1.0 / case.wing.span
        # lag states (angles, CL, separation point, all O(1)) converge to a tenth of the accuracy
        # asked of the structure: their errors reach the loads multiplied by q c, not by a stiffness
        self.weights = np.concatenate((w.reshape(-1), np.full(beam.n_elem * n_s, AERO_STATE_WEIGHT)))

    def root_motion(self, t: float):
        x0 = self.beam.X0[0]
        if self.root_pitch is None:
            return x0, np.array([1.0, 0.0, 0.0, 0.0]), np.zeros(6), np.zeros(6)
        rp = self.root_pitch
        th = rp.angle(t) - self.pitch_offset
        p = quat_from_rotvec(np.array([0.0, th, 0.0]))
        v = np.array([0.0, 0.0, 0.0, 0.0, rp.rate(t), 0.0])
        a = np.array([0.0, 0.0, 0.0, 0.0, rp.acceleration(t), 0.0])
        return x0, p, v, a

    # ---- Newton's coordinates of the configuration (see GeneralisedAlpha) -------------------------
    def chart(self, x_n, p_n, y, x_root, p_root) -> BeamState:
        """The configuration (x, p) from y = per free node i [strain Gamma of element i-1 (3), rotation increment (3)].

        Rotations p_i = exp(psi_i) p_n,i; positions chained from the root, each element's chord
        vector L0 Lambda_m (Gamma + e2) — so the stiff axial and shear strains are unknowns of
        their own and do not turn with the wing.  Complex-safe, leading batch axes allowed.
        """
        from flexwing.structure.beam import E2, element_frames, with_positions

        batch = y.shape[:-1]
        Y = y.reshape(batch + (-1, 6))
        nn = self.n_node
        p = np.empty(batch + (nn, 4), y.dtype)
        p[..., 0, :] = p_root
        p[..., 1:, :] = quat_mul(quat_from_rotvec(Y[..., 3:]), p_n[1:])
        rotated = BeamState(x_n, p)  # the element frames depend on the rotations only
        Lm = element_frames(self.beam, rotated).Lambda_m
        dx = self.beam.L0[:, None] * matvec(Lm, Y[..., :3] + E2)
        x = np.empty(batch + (nn, 3), y.dtype)
        x[..., 0, :] = x_root
        x[..., 1:, :] = x_root + np.cumsum(dx, axis=-2)
        return with_positions(rotated, x)

    def chart_coordinates(self, x_n, p_n, dq, memory=None):
        """y for nodal rotation increments dq[:, 3:] with the element strains of (x_n, p_n)
        (``memory``: those strains, kept from the step that made the state)."""
        from flexwing.structure.beam import kinematics

        G = kinematics(self.beam, BeamState(x_n, p_n)).Gamma if memory is None else memory
        return np.concatenate((G, dq[:, 3:]), axis=1).reshape(-1)

    @staticmethod
    def chart_memory(y):
        """What the chart keeps of an accepted configuration: its element strains."""
        return np.array(y.reshape(-1, 6)[:, :3])

    def inertia(self, state: BeamState, v, vdot):
        """Nodal inertia forces minus gravity, (..., n_node, 6)."""
        S, J = nodal_inertia(self.beam, state)
        w = v[..., 3:]
        acc = vdot[..., :3] - self.g
        al = vdot[..., 3:]
        F = self.beam.mass[:, None] * acc + cross(al, S) + cross(w, cross(w, S))
        M = cross(S, acc) + matvec(J, al) + cross(w, matvec(J, w))
        return np.concatenate((F, M), axis=-1)

    def evaluate(self, t, state, v, vdot, X, Xdot, diagnostics=False):
        """(r_s (..., n_free), r_X (..., n_X), diagnostics); leading axes of the inputs batch."""
        batch = v.shape[:-2]
        r = internal_forces(self.beam, state) + self.inertia(state, v, vdot)
        if self.strips is not None and self.strips.apparent_mass:
            r = r + np.einsum("...nij,...nj->...ni", self.strips.apparent_mass_blocks(state), vdot)
        if self.has_loads:
            r = r - external_forces(self.beam, state, gravity_scale=0.0)
        r_X = np.zeros(batch + (0,), dtype=r.dtype)
        coeffs = kin = None
        if self.strips is not None:
            n_s = self.X_shape[1]
            f, dX, coeffs, kin = self.strips.evaluate(state, v[..., :3], v[..., 3:], X if n_s else None,
                                                      gust=self.flow.increment(t))
            r = r - f
            if n_s:
                r_X = (Xdot - dX).reshape(batch + (-1,))
        diag = None
        if diagnostics:
            zero = np.zeros(self.beam.n_elem)
            diag = {
                "root_load": -np.asarray(r[..., 0, :]).real,
                "cl": np.asarray(coeffs[0]).real if coeffs else zero,
                "cd": np.asarray(coeffs[1]).real if coeffs else zero,
                "cm": np.asarray(coeffs[2]).real if coeffs else zero,
                "alpha": np.asarray(kin.inp.alpha_34).real.reshape(batch + (-1,)) if kin is not None else zero,
            }
        return r[..., 1:, :].reshape(batch + (-1,)), r_X, diag

    def steady_states(self, state: BeamState) -> np.ndarray:
        if self.strips is None or self.X_shape[1] == 0:
            return np.zeros(self.X_shape)
        kin = self.strips.kinematics(state)
        return np.asarray(self.model.steady_state(kin.inp)).real


# ---- results -----------------------------------------------------------------------------------
def section_twists(node_frames: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Nose-up twist (rad) of each node's section about its deformed spanwise axis.

    The vectorised form of :func:`flexwing.structure.beam.section_twist` (same definition: the
    reference chord axis carried to the deformed spanwise direction by the smallest rotation,
    then the angle about that direction to the deformed chord axis).  ``node_frames``
    (n_node, 3, 3) are the reference frames used per node, ``p`` (..., n_node, 4).
    """
    R = quat_to_matrix(np.asarray(p, float))
    F = R @ node_frames
    E = np.broadcast_to(node_frames, F.shape)
    s0, s = E[..., :, 1], F[..., :, 1]
    e1, c = E[..., :, 0], F[..., :, 0]
    k = np.cross(s0, s)
    cos = np.sum(s0 * s, axis=-1)
    # Rodrigues with the unnormalised axis k = s0 x s: Q u = u cos + k x u + k (k.u) / (1 + cos)
    c_ref = (e1 * cos[..., None] + np.cross(k, e1)
             + k * (np.sum(k * e1, axis=-1) / (1.0 + cos))[..., None])
    return np.arctan2(np.sum(np.cross(c_ref, c) * s, axis=-1), np.sum(c_ref * c, axis=-1))


def node_frames(beam: BeamModel) -> np.ndarray:
    """Reference frame per node: that of its inboard element (the outboard one at the root)."""
    e = np.clip(np.arange(beam.n_node) - 1, 0, beam.n_elem - 1)
    return beam.E[e]


@dataclass(frozen=True, eq=False)
class TimeHistory:
    """Time histories of a transient run (global axes, SI units; angles in rad unless ``_deg``).

    ``positions`` (n_t, n_node, 3), ``rotations`` (n_t, n_node, 4) quaternions relative to the
    reference, ``velocities`` (n_t, n_node, 6) [velocity, spatial angular velocity],
    ``aero_states`` (n_t, n_elem, n_s) (Risø: x1, x2, x3, x4 = f''), ``cl, cd, cm, alpha``
    (n_t, n_elem) per strip (alpha: 3/4-chord angle of attack), ``root_loads`` (n_t, 6): force
    and moment (about the root node) that the wing applies to its clamp.
    """

    t: np.ndarray
    positions: np.ndarray
    rotations: np.ndarray
    velocities: np.ndarray
    aero_states: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    cm: np.ndarray
    alpha: np.ndarray
    root_loads: np.ndarray
    iterations: np.ndarray
    reference_positions: np.ndarray  # (n_node, 3)
    frames: np.ndarray  # (n_node, 3, 3) reference section frame per node
    span: float
    speed: float
    model: str
    converged: bool
    message: str = ""
    statistics: dict = field(default_factory=dict)
    final_state: StepState | None = None  # the integrator's state at the last step reached
    beam: BeamModel | None = None

    @property
    def n_steps(self) -> int:
        return len(self.t) - 1

    @property
    def displacements(self) -> np.ndarray:
        return self.positions - self.reference_positions

    @property
    def tip_displacement(self) -> np.ndarray:
        return self.displacements[:, -1]

    @property
    def twist(self) -> np.ndarray:
        """(n_t, n_node) nose-up elastic twist, rad."""
        return section_twists(self.frames, self.rotations)

    @property
    def tip_twist_deg(self) -> np.ndarray:
        return np.rad2deg(section_twists(self.frames[-1:], self.rotations[:, -1:])[:, 0])

    @property
    def root_force(self) -> np.ndarray:
        return self.root_loads[:, :3]

    @property
    def root_moment(self) -> np.ndarray:
        return self.root_loads[:, 3:]

    @property
    def separation(self) -> np.ndarray | None:
        """f'' = x4 of the Risø model per strip (n_t, n_elem), or None for other models."""
        return self.aero_states[..., 3] if self.aero_states.shape[-1] == 4 else None

    def limit_cycle(self, **options):
        """Limit-cycle analysis of the tip flap displacement and twist (see :mod:`.lco`)."""
        from flexwing.analysis.lco import detect_limit_cycle

        return detect_limit_cycle(self.t, self.tip_displacement[:, 2], self.tip_twist_deg, span=self.span, **options)

    def summary(self) -> dict:
        """A compact, deterministic summary (no timings)."""
        lc = self.limit_cycle()
        tip = self.tip_displacement
        return {
            "converged": bool(self.converged),
            "message": self.message,
            "speed": self.speed,
            "model": self.model,
            "t_reached": float(self.t[-1]),
            "steps": int(self.n_steps),
            "tip_displacement_final": tip[-1].tolist(),
            "tip_displacement_max_abs": np.abs(tip).max(axis=0).tolist(),
            "tip_twist_deg_final": float(self.tip_twist_deg[-1]),
            "root_load_max_abs": np.abs(self.root_loads).max(axis=0).tolist(),
            "lco": lc.as_dict(),
            "statistics": {k: int(v) for k, v in self.statistics.items()},
        }


@dataclass(frozen=True, eq=False)
class InitialCondition:
    """A user-given start: state, nodal velocities (n_node, 6) and lag states (n_elem, n_s).

    ``velocity`` None means at rest; ``aero_states`` None means the steady states of the start.
    """

    state: BeamState
    velocity: np.ndarray | None = None
    aero_states: np.ndarray | None = None


def mechanical_energy(beam: BeamModel, x: np.ndarray, p: np.ndarray, v: np.ndarray, gravity=None) -> float:
    """Kinetic + strain (+ gravity potential) energy of one state.

    T = sum 1/2 m |u|^2 + u . (omega x S) + 1/2 omega . J omega over the nodal bodies; gravity
    potential -g . (m x + S).
    """
    st = BeamState(np.asarray(x, float), np.asarray(p, float))
    S, J = nodal_inertia(beam, st)
    u, w = v[:, :3], v[:, 3:]
    T = 0.5 * np.sum(beam.mass * np.sum(u * u, axis=1)) + np.sum(u * np.cross(w, S)) \
        + 0.5 * np.einsum("ni,nij,nj->", w, J, w)
    E = T + float(np.real(strain_energy(beam, st)))
    if gravity is not None:
        g = np.asarray(gravity, float)
        E -= float(np.sum(beam.mass * (st.x @ g)) + np.sum(S @ g))
    return float(E)


# ---- set-up ------------------------------------------------------------------------------------
def dynamic_equilibrium(case: Case, beam: BeamModel, U: float, model, gravity: bool) -> BeamState:
    """Static equilibrium with the time model's own steady loads (its strips at rest)."""
    from flexwing.analysis.newton import _Problem, solve_with_load_stepping
    from flexwing.analysis.static import solve_static
    from flexwing.analysis.system import StructuralSystem

    eq = solve_static(case, speed=U, aerodynamics=model is not None, gravity=gravity)
    if not eq.converged:
        raise ConvergenceError(
            f"the static equilibrium at U = {U:g} m/s did not converge ({eq.message}); "
            "the speed may be past divergence", result=eq)
    state = eq.state
    if model is not None:
        from flexwing.coupling import StripTheory

        strips = StripTheory(case, beam, model, speed=U)
        system = StructuralSystem(case, beam=beam, extra_loads=lambda s: strips.evaluate(s)[0], gravity=gravity)
        problem = _Problem(system.residual, system.jacobian, system.update, system.increment_norm)
        state, rep = solve_with_load_stepping(problem, eq.state, case.solver, start=1.0)
        if not rep.converged:
            raise ConvergenceError(f"the equilibrium with the {model.name} model's steady loads did not "
                                   f"converge at U = {U:g} m/s ({rep.message})")
    return BeamState(np.array(state.x, float), np.array(state.p, float))


def structural_matrices(case, beam, state, gravity):
    """(K, M): structural tangent (internal forces minus gravity) and mass matrix at ``state``."""
    from flexwing.analysis.modal import mass_matrix
    from flexwing.analysis.system import StructuralSystem

    K = StructuralSystem(case, beam=beam, gravity=gravity).jacobian(state).toarray()
    return K, mass_matrix(beam, state)


def _as_tuple(x) -> tuple:
    if x is None:
        return ()
    if isinstance(x, (list, tuple)):
        return tuple(x)
    return (x,)


@dataclass
class _Run:
    """Everything a run needs, built by :func:`_prepare`."""

    case: Case
    beam: BeamModel
    system: AeroelasticDynamics
    integ: GeneralisedAlpha
    start: StepState
    diag0: dict
    U: float
    model_name: str
    meta: dict


def _prepare(case, *, speed, dt, t_end, model, perturbation, gusts, root_pitch, speed_ramp, initial,
             gravity, aerodynamics, damping, options) -> _Run:
    from flexwing.analysis.stability import structural_damping

    U = case.flight.speed if speed is None else float(speed)
    if not (U >= 0 and math.isfinite(U)):
        raise InputError("speed", f"must be >= 0, got {speed}", value=speed)
    if not (dt > 0 and math.isfinite(dt)):
        raise InputError("dt", f"must be > 0, got {dt}", value=dt)
    if not (t_end > 0 and math.isfinite(t_end)):
        raise InputError("t_end", f"must be > 0, got {t_end}", value=t_end)
    gusts = _as_tuple(gusts)
    perturbation = tuple(p if isinstance(p, Perturbation) else Perturbation.parse(p) for p in _as_tuple(perturbation))
    flying = aerodynamics and U > 0 and case.flight.density > 0
    if (gusts or speed_ramp is not None) and not flying:
        raise InputError("gust", "gusts and speed ramps need aerodynamics (speed > 0, density > 0)")
    theta0 = root_pitch.angle(0.0) if root_pitch is not None else 0.0
    if theta0:
        case = replace(case, flight=replace(case.flight, root_aoa_deg=case.flight.root_aoa_deg + math.degrees(theta0)))
    aero_model, model_name = None, "none"
    if flying:
        from flexwing.coupling import make_aero_model

        aero_model, _ = make_aero_model(case, model)
        model_name = aero_model.name
    ref = None  # the state the damping matrix and mode shapes are taken about
    if isinstance(initial, TimeHistory):
        if initial.final_state is None:
            raise InputError("initial", "this history has no final state to continue from")
        beam = initial.beam if initial.beam is not None else build_beam(case)
        fs = initial.final_state
        eq = BeamState(fs.x, fs.p)
        try:
            ref = dynamic_equilibrium(case, beam, U, aero_model, gravity)
        except ConvergenceError:  # no equilibrium (past divergence): about the start itself
            ref = eq
    elif isinstance(initial, InitialCondition):
        beam = build_beam(case)
        eq = BeamState(np.array(initial.state.x, float), np.array(initial.state.p, float))
    elif initial is None:
        beam = build_beam(case)
        eq = dynamic_equilibrium(case, beam, U, aero_model, gravity)
    else:
        raise InputError("initial", f"expected a TimeHistory or InitialCondition, got {type(initial).__name__}")
    ref = eq if ref is None else ref
    K, M = structural_matrices(case, beam, ref, gravity)
    C = structural_damping(case, K, M, beam=beam, state=ref) if damping else None
    flow = Flow(U, gusts, speed_ramp)
    system = AeroelasticDynamics(case, beam, speed=U, model=aero_model, gravity=gravity, damping=C,
                                 flow=flow, root_pitch=root_pitch, pitch_offset=theta0)
    integ = GeneralisedAlpha(system, options)
    aero_loads = None
    if aero_model is not None:
        aero_loads = lambda s: system.strips.evaluate(s)[0]  # noqa: E731  (steady loads at rest)
    X0 = None
    if isinstance(initial, TimeHistory):
        state0, v0 = eq, np.array(fs.v)
        X0 = np.array(fs.X) if fs.X.shape == system.X_shape else None
    elif isinstance(initial, InitialCondition):
        state0 = eq
        v0 = np.zeros((beam.n_node, 6)) if initial.velocity is None else np.array(initial.velocity, float)
        X0 = None if initial.aero_states is None else np.array(initial.aero_states, float)
    else:
        state0, v0 = eq, np.zeros((beam.n_node, 6))
    if perturbation:
        state0, dv = apply_perturbations(perturbation, beam, state0, K, M, about=ref, case=case,
                                         aero_loads=aero_loads, gravity=gravity,
                                         hold_current=isinstance(initial, (TimeHistory, InitialCondition)))
        v0 = v0 + dv
    if X0 is None:  # at rest, or a held start: the lag states are steady there
        X0 = system.steady_states(state0)
    blocks = mass_matrix_blocks(beam, state0)
    if system.strips is not None and system.strips.apparent_mass:
        blocks = blocks + system.strips.apparent_mass_blocks(state0)
    start = integ.initial_state(0.0, state0, v0, X0, blocks)
    _, _, diag0 = system.evaluate(0.0, start.beam_state, start.v, start.vdot, start.X, start.Xdot, True)
    meta = {
        "speed": U, "dt": float(dt), "t_end": float(t_end), "model": model_name,
        "perturbation": [[p.kind.value, p.amplitude, p.mode] for p in perturbation],
        "gusts": [repr(g) for g in gusts], "root_pitch": repr(root_pitch), "speed_ramp": repr(speed_ramp),
        "initial": "equilibrium" if initial is None else type(initial).__name__,
        "gravity": bool(gravity), "aerodynamics": bool(flying), "damping": bool(damping and C is not None),
        "options": repr(integ.opt), "title": case.title,
    }
    return _Run(case, beam, system, integ, start, diag0, U, model_name, meta)


def _fingerprint(case: Case, meta: dict, start: StepState) -> str:
    h = hashlib.sha256()
    h.update(repr(replace(case, source="")).encode())
    h.update(json.dumps(meta, sort_keys=True).encode())
    for k in StepState.FIELDS:
        h.update(np.ascontiguousarray(getattr(start, k)).tobytes())
    return h.hexdigest()


# ---- the run -----------------------------------------------------------------------------------
def _record(s: StepState, diag: dict, iterations: int) -> dict:
    return {"t": s.t, "x": s.x, "p": s.p, "v": s.v, "X": s.X, "cl": diag["cl"], "cd": diag["cd"], "cm": diag["cm"],
            "alpha": diag["alpha"], "root_load": diag["root_load"], "iterations": iterations}


def stack_records(records: list[dict]) -> dict[str, np.ndarray]:
    return {k: np.array([r[k] for r in records]) for k in RECORD_FIELDS}


def _failure_message(exc: StepFailure, s: StepState, span: float, beam) -> str:
    tip = s.x[-1] - beam.X0[-1]
    size = float(np.linalg.norm(tip)) / span
    if not math.isfinite(exc.residual) or size > 0.3:
        cause = ("the response grew without bound (tip displacement {:.0%} of the span): the speed is probably "
                 "past divergence or flutter with no limit cycle; if not, try a smaller time step").format(size)
    else:
        cause = (f"the time step is probably too large for this response (tip displacement {size:.1%} of the "
                 "span): try a smaller --dt; a speed past divergence gives the same symptom")
    return (f"time step did not converge at t = {exc.t:.6g} s (after {exc.h:.3g} s sub-steps): {exc.reason}, "
            f"residual {exc.residual:.3e}; likely cause: {cause}")


def simulate(
    case: Case,
    *,
    t_end: float,
    speed: float | None = None,
    dt: float = 1e-3,
    model: str | None = None,
    perturbation: Perturbation | Sequence[Perturbation] | str | None = None,
    gusts=None,
    root_pitch: RootPitch | None = None,
    speed_ramp: SpeedRamp | None = None,
    initial: "TimeHistory | InitialCondition | None" = None,
    gravity: bool = True,
    aerodynamics: bool = True,
    damping: bool = True,
    options: IntegratorOptions | None = None,
    record_every: int = 1,
    progress: Callable[[int, float], None] | None = None,
    writer=None,
    resume: bool = False,
) -> TimeHistory:
    """March the wing of ``case`` in time at ``speed`` (m/s) from 0 to ``t_end`` (s), step ``dt``.

    Starts from the static aeroelastic equilibrium at the speed (or ``initial``: the final
    state of an earlier :class:`TimeHistory`, or an :class:`InitialCondition`), plus
    ``perturbation``; ``gusts`` (one or a sequence of :class:`OneMinusCosineGust`, :class:`HarmonicGust` or
    :class:`SharpEdgedGust`), ``root_pitch`` (:class:`HarmonicPitch`, :class:`MexicanHatPitch`,
    :class:`TabulatedPitch`) and ``speed_ramp`` excite it.  ``model`` overrides the case's
    aerodynamic model.  ``record_every`` keeps every k-th step.  ``progress(step, t)`` is
    called after each step.  ``writer`` (:class:`flexwing.io.history.HistoryWriter`) writes the
    run as it goes; with ``resume=True`` a run found in the writer's folder is continued.

    A step that fails even after the cut-backs ends the run: the history holds every finished
    step and ``converged`` is False with a message (time reached, residual, likely cause).
    """
    if record_every < 1:
        raise InputError("record_every", f"must be >= 1, got {record_every}", value=record_every)
    with blas_threads(1):
        return _simulate(case, t_end=t_end, speed=speed, dt=dt, model=model, perturbation=perturbation, gusts=gusts,
                         root_pitch=root_pitch, speed_ramp=speed_ramp, initial=initial, gravity=gravity,
                         aerodynamics=aerodynamics, damping=damping, options=options, record_every=record_every,
                         progress=progress, writer=writer, resume=resume)


def _simulate(case, *, t_end, speed, dt, model, perturbation, gusts, root_pitch, speed_ramp, initial, gravity,
              aerodynamics, damping, options, record_every, progress, writer, resume) -> TimeHistory:
    run = _prepare(case, speed=speed, dt=dt, t_end=t_end, model=model, perturbation=perturbation, gusts=gusts,
                   root_pitch=root_pitch, speed_ramp=speed_ramp, initial=initial, gravity=gravity,
                   aerodynamics=aerodynamics, damping=damping, options=options or IntegratorOptions())
    n_steps = max(1, int(math.ceil(t_end / dt - 1e-9)))
    integ, beam = run.integ, run.beam
    s = run.start
    first_step = 0
    chunks: list[dict] = []
    records = [_record(s, run.diag0, 0)]
    if writer is not None:
        meta = dict(run.meta, record_every=record_every, n_steps=n_steps,
                    fingerprint=_fingerprint(run.case, run.meta, run.start))
        extra = {"reference_positions": beam.X0, "frames": node_frames(beam), "span": np.array(run.case.wing.span)}
        if run.system.damping is not None:
            extra["damping"] = run.system.damping
        found = writer.start(meta, extra, resume=resume)
        if found is not None:  # continue a run from its last checkpoint
            prev, ck = found
            chunks.append(prev)
            records = []
            s = StepState.from_arrays({k[6:]: v for k, v in ck.items() if k.startswith("state_")})
            integ.restore_cache({k[6:]: v for k, v in ck.items() if k.startswith("integ_")})
            first_step = int(ck["step"])
            if "damping" in extra:
                run.system.damping = np.array(writer.start_arrays["damping"])

    stop = {"requested": False}
    old_handler = None
    if writer is not None and threading.current_thread() is threading.main_thread():
        def on_sigint(signum, frame):  # first Ctrl-C: finish the step, write, stop; second: now
            if stop["requested"]:
                raise KeyboardInterrupt
            stop["requested"] = True

        old_handler = signal.signal(signal.SIGINT, on_sigint)

    def checkpoint(step):
        ck = {"step": np.array(step)}
        ck.update({"state_" + k: v for k, v in s.arrays().items()})
        ck.update({"integ_" + k: v for k, v in integ.cache_arrays().items()})
        return ck

    converged, message = True, ""
    step = first_step
    try:
        for step in range(first_step + 1, n_steps + 1):
            try:
                with np.errstate(invalid="ignore", over="ignore", divide="ignore"):  # NaN/Inf are caught
                    s_new, diag, its = integ.advance(s, dt, t_target=step * dt)
            except StepFailure as exc:
                converged, message = False, _failure_message(exc, s, run.case.wing.span, beam)
                step -= 1
                break
            s = s_new
            if step % record_every == 0 or step == n_steps:
                records.append(_record(s, diag, its))
                if writer is not None and len(records) >= writer.chunk_size:
                    chunk = stack_records(records)
                    writer.write_chunk(chunk, checkpoint(step))
                    chunks.append(chunk)
                    records = []
            if progress is not None:
                progress(step, s.t)
            if stop["requested"]:
                break
    finally:
        if old_handler is not None:
            signal.signal(signal.SIGINT, old_handler)
    if records:
        chunk = stack_records(records)
        chunks.append(chunk)
        if writer is not None:
            writer.write_chunk(chunk, checkpoint(step))
    data = {k: np.concatenate([c[k] for c in chunks]) for k in RECORD_FIELDS}
    hist = TimeHistory(
        t=data["t"], positions=data["x"], rotations=data["p"], velocities=data["v"], aero_states=data["X"],
        cl=data["cl"], cd=data["cd"], cm=data["cm"], alpha=data["alpha"], root_loads=data["root_load"],
        iterations=data["iterations"], reference_positions=beam.X0, frames=node_frames(beam),
        span=run.case.wing.span, speed=run.U, model=run.model_name, converged=converged, message=message,
        statistics={k: int(v) for k, v in integ.stats.arrays().items()}, final_state=s, beam=beam,
    )
    if stop["requested"]:
        raise KeyboardInterrupt
    if writer is not None:
        writer.finish(hist.summary())
    return hist
