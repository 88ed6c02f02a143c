"""Nonlinear time marching of the structure: beam dynamics + unsteady strip aerodynamics, monolithic.

The one residual (:mod:`flexwing.system.residual`) with inertia, damping and the lag states,

    R   = T^T [f_in(q, v, vdot) + f_int(q) - f_loads(q) - f_aero(q, v, X, t)] + k_h phi + c_h phi_dot + C_s v = 0
    R_X = Xdot - G(q, v, X, t) = 0

integrated by the Lie-group generalised-α scheme of :mod:`flexwing.solvers.integrator` in the
strain chart of :mod:`flexwing.system.dynamics`.  C_s is the structural damping of the case
(modal ratios or Rayleigh) about the initial equilibrium.  Clamps hold, or follow a prescribed
pitch rotation.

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
from dataclasses import dataclass, replace
from typing import Callable, Sequence

import numpy as np

from flexwing.analysis.excitation import Perturbation, apply_perturbations, strain_consistent  # noqa: F401
from flexwing.errors import ConvergenceError, InputError, is_number, whole_number
from flexwing.results.history import InitialCondition, TimeHistory, section_twists
from flexwing.model import Case
from flexwing.numerics import blas_threads
from flexwing.solvers.integrator import GeneralisedAlpha, IntegratorOptions, StepFailure, StepState
from flexwing.structure.beam import BeamState, nodal_inertia, strain_energy, weight_moments
from flexwing.structure.mesh import BeamModel, build_beam
from flexwing.system.dynamics import Dynamics
from flexwing.system.inputs import Flow, RootPitch, SpeedRamp
from flexwing.system.residual import Residual

__all__ = ["simulate", "TimeHistory", "InitialCondition", "section_twists", "mechanical_energy",
           "strain_consistent", "IntegratorOptions"]

GENERALISED_ALPHA, ENERGY_MOMENTUM = "generalised-alpha", "energy-momentum"
#: the time integration schemes of :func:`simulate`
SCHEMES = (GENERALISED_ALPHA, ENERGY_MOMENTUM)
RECORD_FIELDS = ("t", "x", "p", "v", "X", "cl", "cd", "cm", "alpha", "root_load", "iterations")


def mechanical_energy(beam: BeamModel, x: np.ndarray, p: np.ndarray, v: np.ndarray, gravity=None) -> float:
    """Kinetic + strain (+ gravity potential) energy of one state; ``v`` nodal (n_node, 6).

    T = sum 1/2 m |u|^2 + u . (omega x S) + 1/2 omega . J omega over the nodal bodies; gravity
    potential -g . (m x + S) (the first moments of the weight, ``beam.S``, where a corrected
    lumped inertia has its own kinetic ones).
    """
    st = BeamState(np.asarray(x, float), np.asarray(p, float))
    S, J = nodal_inertia(beam, st)
    u, w = v[:, :3], v[:, 3:]
    if beam.consistent is not None:  # T = 1/2 v . M v of the consistent elements
        from flexwing.structure.inertia import consistent_kinetic_energy

        T = consistent_kinetic_energy(beam.consistent, st.p, v)
    else:
        T = 0.5 * np.sum(beam.mass * np.sum(u * u, axis=1)) + np.sum(u * np.cross(w, S)) \
            + 0.5 * np.einsum("ni,nij,nj->", w, J, w)
    E = T + float(np.real(strain_energy(beam, st)))
    if gravity is not None:
        g = np.asarray(gravity, float)
        E -= float(np.sum(beam.mass * (st.x @ g)) + np.sum(weight_moments(beam, st) @ g))
    return float(E)


# ---- set-up ------------------------------------------------------------------------------------
def dynamic_equilibrium(case: Case, beam: BeamModel, U: float, model, gravity: bool) -> BeamState:
    """Static equilibrium with the time model's own steady loads (its strips at rest)."""
    from flexwing.analysis.static import newton_problem, solve_static
    from flexwing.solvers.newton import solve_with_load_stepping

    eq = solve_static(case, speed=U, aerodynamics=model is not None, gravity=gravity)
    if not eq.converged:
        raise ConvergenceError(
            f"the static equilibrium at U = {U:g} m/s did not converge ({eq.message}); "
            "the speed may be past divergence", result=eq)
    state = eq.state
    if model is not None:
        at_rest = Residual(case, beam, speed=U, model=model, gravity=gravity)
        state, rep = solve_with_load_stepping(newton_problem(at_rest, case.solver.update), eq.state, case.solver,
                                              start=1.0)
        if not rep.converged:
            raise ConvergenceError(f"the equilibrium with the {model.name} model's steady loads did not "
                                   f"converge at U = {U:g} m/s ({rep.message})")
    return BeamState(np.array(state.x, float), np.array(state.p, float), np.array(state.phi, float))


def structural_matrices(case, beam, state, gravity):
    """(K, M): structural tangent (internal forces minus gravity and loads) and mass matrix at
    ``state``, on the unknowns."""
    from flexwing.system.linear import structural_matrices as matrices

    return matrices(Residual(case, beam, gravity=gravity), state)


def generalised_velocities(residual: Residual, state: BeamState, v_nodal: np.ndarray) -> np.ndarray:
    """The generalised velocities (n_dof,) of nodal ones (n_node, 6): the free nodes' rows and each
    hinge's rate, the hinged node's angular velocity relative to its master along the axis."""
    topo = residual.topology
    v = [np.asarray(v_nodal, float)[topo.free].reshape(-1)]
    if topo.hinges:
        a = topo.current_axes(state.p)
        rel = v_nodal[topo.hinge_slaves, 3:] - v_nodal[topo.hinge_masters, 3:]
        v.append(np.einsum("hi,hi->h", a, rel))
    return np.concatenate(v)


def _as_tuple(x) -> tuple:
    if x is None:
        return ()
    if isinstance(x, (list, tuple)):
        return tuple(x)
    return (x,)


# ---- checks of the arguments (before any work) -------------------------------------------------
def _check_number(key: str, value) -> None:
    """A real number (not text, a bool or an array), else an InputError naming ``key``."""
    if not is_number(value):
        raise InputError(key, f"must be a number, got {type(value).__name__} {value!r}", value=value,
                         hint=f"e.g. {key}=1e-3" if key == "dt" else None)


def _check_instance(key: str, value, types, what: str) -> None:
    """``value`` None or one of ``types``, else an InputError naming ``key`` and ``what`` it takes."""
    if value is not None and not isinstance(value, types):
        raise InputError(key, f"expected {what}, got {type(value).__name__} {value!r}", value=value)


def _is_gust(g) -> bool:
    """A gust as :class:`~flexwing.system.inputs.Flow` uses one: ``vertical(s)``, ``start``, ``x0``."""
    return not isinstance(g, (str, dict)) and callable(getattr(g, "vertical", None)) \
        and hasattr(g, "start") and hasattr(g, "x0")


def _check_trim(trim, case: Case, U: float) -> None:
    """A given trim must have converged, at the run's speed (to round-off), of this aircraft."""
    from flexwing.analysis.trim import _same_aircraft
    from flexwing.results.trim import TrimResult

    _check_instance("trim", trim, TrimResult, "a TrimResult (flexwing.trim)")
    if trim is None:
        return
    if not trim.converged:
        raise InputError("trim", f"the trim at U = {trim.speed:g} m/s did not converge ({trim.message}): a run "
                         "from it would start out of equilibrium", value=f"converged=False at {trim.speed:g} m/s",
                         hint="give a converged trim, or leave trim out to trim at the run's speed")
    if not case.is_free:
        raise InputError("trim", "the case is not a free aircraft (no [body]): it has no trim to start from",
                         value=f"trim at {trim.speed:g} m/s", hint="leave trim out")
    if trim.rigid:
        raise InputError("trim", "the trim is of the rigid aircraft (rigid=True): its undeformed structure is not "
                         "an equilibrium of the flexible one", value="rigid=True",
                         hint="trim with rigid=False, or leave trim out")
    if trim.load_factor != 1.0:
        raise InputError("trim", f"the trim is a steady pull-up (load factor {trim.load_factor:g}): a run from it "
                         "would start without its pitch rate, out of that equilibrium", value=trim.load_factor,
                         hint="a trim in straight flight (load factor 1), then a control input for the pull-up")
    if not _same_aircraft(trim.case, case):
        n, m = getattr(trim.beam, "n_node", None), build_beam(case).n_node
        sizes = f" ({n} nodes, the case's {m})" if n != m else ""
        raise InputError("trim", f"the trim is of another aircraft{sizes} (the case {trim.case.title!r}, "
                         f"the run's {case.title!r}, or its properties differ)", value=trim.case.title,
                         hint="trim this case (flexwing.trim(case, speed=...)), or leave trim out")
    if abs(trim.speed - U) > 1e-9 * max(1.0, abs(U)):
        raise InputError("trim", f"the trim is at U = {trim.speed:g} m/s, the run at {U:g} m/s: the aircraft would "
                         "start out of equilibrium", value=trim.speed,
                         hint=f"trim at {U:g} m/s (flexwing.trim(case, speed={U:g})), or leave trim out")


def _structure(beam: BeamModel) -> tuple:
    """What a state must fit: nodes, elements, hinges and unknowns (generalised velocities)."""
    topo = beam.topology
    return beam.n_node, beam.n_elem, len(topo.hinges), topo.n_dof


def _check_history(hist: TimeHistory, beam: BeamModel) -> None:
    """The final state of ``hist`` must be of the structure ``beam`` (the case's): the same
    nodes, elements, hinges and unknowns, and finite; lag states of another shape (another
    aerodynamic model) are replaced by the steady ones, as before."""
    fs = hist.final_state
    n, n_elem, n_hinge, n_dof = _structure(beam)
    want = f"{n} nodes, {n_elem} elements, {n_hinge} hinges, {n_dof} unknowns"
    hint = "continue a run of the same structure: the same elements, members, clamps and hinges"
    if hist.beam is not None and (_structure(hist.beam) != _structure(beam)
                                  or not np.array_equal(hist.beam.conn, beam.conn)):
        n1, e1, h1, d1 = _structure(hist.beam)
        raise InputError("initial", f"the history is of another structure ({n1} nodes, {e1} elements, {h1} hinges, "
                         f"{d1} unknowns) than the case ({want})", value=f"{n1} nodes", hint=hint)
    shapes = {"x": (n, 3), "p": (n, 4), "phi": (n_hinge,), "v": (n_dof,)}
    for name, shape in shapes.items():
        a = np.asarray(getattr(fs, name))
        if a.shape != shape:
            raise InputError("initial", f"the history's final state is of another structure: {name} has the shape "
                             f"{a.shape}, the case's {shape} ({want})", value=a.shape, hint=hint)
        if not np.all(np.isfinite(a)):
            raise InputError("initial", f"the history's final state holds NaN or Inf (in {name})", value=name)
    X = np.asarray(fs.X)
    if X.ndim != 2 or not np.all(np.isfinite(X)):
        raise InputError("initial", f"the history's final lag states must be a finite (n_strip, n_s) array, got "
                         f"the shape {X.shape}", value=X.shape)


def _check_initial_condition(ic: InitialCondition, beam: BeamModel) -> None:
    """An :class:`InitialCondition` of the structure ``beam``: positions (n_node, 3), quaternions
    (n_node, 4), hinge angles (n_hinge,) and velocities (n_node, 6), finite."""
    n, _, n_hinge, _ = _structure(beam)
    st = ic.state
    if not isinstance(st, BeamState):
        raise InputError("initial", f"InitialCondition.state must be a BeamState, got {type(st).__name__}",
                         value=type(st).__name__, hint="e.g. BeamState.reference(build_beam(case))")
    arrays = {"state.x": (st.x, (n, 3)), "state.p": (st.p, (n, 4)), "state.phi": (st.phi, (n_hinge,))}
    if ic.velocity is not None:
        arrays["velocity"] = (ic.velocity, (n, 6))
    for name, (a, shape) in arrays.items():
        try:
            a = np.asarray(a, float)
        except (TypeError, ValueError):
            raise InputError("initial", f"InitialCondition.{name} must be an array of numbers of the shape {shape}",
                             value=type(a).__name__) from None
        if a.shape != shape:
            raise InputError("initial", f"InitialCondition.{name} must have the shape {shape} (the case has {n} "
                             f"nodes, {n_hinge} hinges), got {a.shape}", value=a.shape)
        if not np.all(np.isfinite(a)):
            raise InputError("initial", f"InitialCondition.{name} holds NaN or Inf", value=name,
                             hint="give finite numbers")
        if name == "state.p":  # rotations: unit quaternions
            worst = float(np.abs(np.linalg.norm(a, axis=-1) - 1.0).max()) if a.size else 0.0
            if worst > 1e-6:
                raise InputError("initial", f"InitialCondition.state.p must hold unit quaternions (the nodes' "
                                 f"rotations), its norms are off 1 by up to {worst:.3g}", value=worst,
                                 hint="normalise them, e.g. p / |p|")


def _check_aero_states(X, shape: tuple) -> None:
    """An :class:`InitialCondition`'s lag states: finite, of the run's shape (n_strip, n_s)."""
    try:
        a = np.asarray(X, float)
    except (TypeError, ValueError):
        raise InputError("initial", f"InitialCondition.aero_states must be an array of numbers of the shape {shape}",
                         value=type(X).__name__) from None
    if a.shape != tuple(shape):
        raise InputError("initial", f"InitialCondition.aero_states must have the shape {tuple(shape)} (strips, lag "
                         f"states of the model), got {a.shape}", value=a.shape,
                         hint="or None: the steady states of the start")
    if not np.all(np.isfinite(a)):
        raise InputError("initial", "InitialCondition.aero_states holds NaN or Inf", value="aero_states")


def _check_controls(controls, case: Case, flying: bool) -> dict:
    """The control inputs as {name: input} (:func:`flexwing.system.controls.control_inputs`), of
    controls of the case, with air to act in."""
    from flexwing.system.controls import ControlSchedule, control_inputs

    controls = control_inputs(controls, "controls")
    if not controls:
        return controls
    if not case.controls:
        raise InputError("--control", "the case has no controls (no [[control]] tables): there is nothing to "
                         "deflect", value=", ".join(controls),
                         hint="add [[control]] surfaces, or leave the controls out")
    if not flying:
        raise InputError("--control", "the control surfaces act through the strips: they need air "
                         "(speed > 0, density > 0)", value=", ".join(controls))
    ControlSchedule(case.control_names(), controls, key="controls")  # the names and deflections
    return controls


@dataclass
class _Run:
    """Everything a run needs, built by :func:`_prepare`."""

    case: Case
    beam: BeamModel
    system: Dynamics
    integ: GeneralisedAlpha
    start: StepState
    diag0: dict
    U: float
    model_name: str
    meta: dict


def _prepare(case, *, speed, dt, t_end, model, perturbation, gusts, root_pitch, speed_ramp, initial,
             gravity, aerodynamics, damping, options, controls=None, trim=None, scheme=GENERALISED_ALPHA) -> _Run:
    from flexwing.system.damping import kind_labeller, structural_damping

    from flexwing.analysis.static import check_speed

    U = case.flight.speed if speed is None else check_speed(speed)
    _check_number("dt", dt)
    _check_number("t_end", t_end)
    if not (dt > 0 and math.isfinite(dt)):
        raise InputError("dt", f"must be > 0, got {dt}", value=dt)
    if not (t_end > 0 and math.isfinite(t_end)):
        raise InputError("t_end", f"must be > 0, got {t_end}", value=t_end)
    if dt > t_end:  # the run would march past t_end (ceil(t_end / dt) steps)
        raise InputError("dt", f"the time step {dt:g} s is longer than t_end {t_end:g} s", value=dt,
                         hint="give a step at most the duration, e.g. dt=1e-3")
    gusts = _as_tuple(gusts)
    for g in gusts:
        if not _is_gust(g):
            raise InputError("gusts", f"expected a gust (OneMinusCosineGust, HarmonicGust or SharpEdgedGust) or a "
                             f"sequence of them, got {type(g).__name__} {g!r}", value=g,
                             hint="e.g. gusts=OneMinusCosineGust(amplitude=1.0, length=5.0)")
    for p in _as_tuple(perturbation):
        if not isinstance(p, (Perturbation, str)):
            raise InputError("perturbation", f"expected a Perturbation or its text, or a sequence of them, got "
                             f"{type(p).__name__} {p!r}", value=p,
                             hint='e.g. "tip-velocity=0.1" or Perturbation("tip-velocity", 0.1)')
    _check_instance("root_pitch", root_pitch, RootPitch, "a RootPitch (HarmonicPitch, MexicanHatPitch or "
                    "TabulatedPitch)")
    _check_instance("speed_ramp", speed_ramp, SpeedRamp, "a SpeedRamp(final_speed, duration, start)")
    _check_instance("options", options, IntegratorOptions, "IntegratorOptions (flexwing.solvers.integrator)")
    if root_pitch is not None and case.is_free:
        raise InputError("root_pitch", "a free aircraft ([body]) has no clamp to pitch: a prescribed root pitch "
                         "turns the clamps", value=repr(root_pitch),
                         hint="leave root_pitch out; excite the aircraft with controls, a gust or a perturbation")
    perturbation = tuple(p if isinstance(p, Perturbation) else Perturbation.parse(p) for p in _as_tuple(perturbation))
    flying = aerodynamics and U > 0 and case.flight.density > 0
    if (gusts or speed_ramp is not None) and not flying:
        raise InputError("gust", "gusts and speed ramps need aerodynamics (speed > 0, density > 0)")
    controls = _check_controls(controls, case, flying)
    _check_trim(trim, case, U)
    theta0 = root_pitch.angle(0.0) if root_pitch is not None else 0.0
    if theta0:
        case = replace(case, flight=replace(case.flight, root_aoa_deg=case.flight.root_aoa_deg + math.degrees(theta0)))
    aero_model, model_name = None, "none"
    if flying:
        from flexwing.aero.strips import make_aero_model

        aero_model, _ = make_aero_model(case, model)
        model_name = aero_model.name
    ref = None  # the state the damping matrix and mode shapes are taken about
    fs = None
    if isinstance(initial, TimeHistory):
        if initial.final_state is None:
            raise InputError("initial", "this history has no final state to continue from")
        own = build_beam(case)
        _check_history(initial, own)
        beam = initial.beam if initial.beam is not None else own
        fs = initial.final_state
        eq = BeamState(fs.x, fs.p, fs.phi)
        if case.is_free:  # a free aircraft has no static equilibrium: about the start itself
            ref = eq
        else:
            try:
                ref = dynamic_equilibrium(case, beam, U, aero_model, gravity)
            except ConvergenceError:  # no equilibrium (past divergence): about the start itself
                ref = eq
    elif isinstance(initial, InitialCondition):
        beam = build_beam(case)
        _check_initial_condition(initial, beam)
        st = initial.state
        eq = BeamState(np.array(st.x, float), np.array(st.p, float), np.array(st.phi, float))
    elif initial is None and case.is_free:  # a free aircraft starts from its trim (or at rest, without air)
        beam = build_beam(case)
        if trim is None and flying:
            from flexwing.analysis.trim import trim as trim_aircraft

            trim = trim_aircraft(case, speed=U)
            if not trim.converged:
                raise ConvergenceError(f"the trim at U = {U:g} m/s did not converge ({trim.message})", result=trim)
        eq = BeamState.reference(beam) if trim is None else BeamState(
            np.array(trim.state.x, float), np.array(trim.state.p, float), np.array(trim.state.phi, float))
    elif initial is None:
        beam = build_beam(case)
        eq = dynamic_equilibrium(case, beam, U, aero_model, gravity)
    else:
        raise InputError("initial", f"expected a TimeHistory or InitialCondition, got {type(initial).__name__}")
    ref = eq if ref is None else ref
    from flexwing.system.linear import natural_modes

    if beam.consistent is not None and beam.consistent.singular is not None:
        name = beam.consistent.singular
        raise InputError("wing.inertia" if case.is_single_wing else f"member.{name}.inertia",
                         "the consistent (linear) elements leave nodal rotations without inertia where the sections "
                         "have no rotary inertia (inertia_flap, inertia_lag, inertia_twist - m d^2 about the centre of "
                         "mass): time marching needs a regular mass matrix", value="consistent",
                         hint='use inertia = "cubic" (or "lumped") to march in time')
    vacuo = Residual(case, beam, gravity=gravity)
    M = vacuo.mass_matrix(ref)
    C = None
    if damping and (case.damping.ratios or case.damping.by_kind or case.damping.rayleigh_mass
                    or case.damping.rayleigh_stiffness):
        d = case.damping
        n = max(len(d.ratios), d.kind_modes if d.by_kind else 0, 1)
        K = vacuo.static_jacobian(ref).toarray() if d.rayleigh_stiffness else None
        C = structural_damping(case, K, M, natural_modes(vacuo, ref, n), labels=kind_labeller(vacuo, ref))
    flow = Flow(U, gusts, speed_ramp)
    residual = Residual(case, beam, speed=U, model=aero_model, gravity=gravity, damping=C, flow=flow,
                        root_pitch=root_pitch, pitch_offset=theta0)
    if isinstance(initial, InitialCondition) and initial.aero_states is not None:
        _check_aero_states(initial.aero_states, residual.X_shape)
    inputs = _aircraft_inputs(residual, trim, controls)
    residual = residual.with_inputs(**inputs)
    system = Dynamics(residual)
    if scheme == ENERGY_MOMENTUM:
        from flexwing.solvers.energy_momentum import EnergyMomentum
        from flexwing.system.energy_momentum import EnergyMomentumSystem

        integ = EnergyMomentum(EnergyMomentumSystem(residual), options)
    else:
        integ = GeneralisedAlpha(system, options)
    at_rest = Residual(case, beam, speed=U, model=aero_model, gravity=gravity).with_inputs(
        **{k: v for k, v in inputs.items() if k != "control_input"}) if aero_model is not None else None
    X0 = None
    n_dof = residual.n_dof
    if fs is not None:
        state0, v0 = eq, np.array(fs.v)
        X0 = np.array(fs.X) if fs.X.shape == system.X_shape else None
    elif isinstance(initial, InitialCondition):
        state0 = eq
        v0 = np.zeros(n_dof) if initial.velocity is None else \
            generalised_velocities(residual, eq, np.array(initial.velocity, float))
        X0 = None if initial.aero_states is None else np.array(initial.aero_states, float)
    else:
        state0, v0 = eq, np.zeros(n_dof)
    if perturbation:
        state0, dv = apply_perturbations(perturbation, vacuo, state0, M, about=ref, case=case,
                                         at_rest=at_rest, hold_current=fs is not None
                                         or isinstance(initial, InitialCondition))
        v0 = v0 + dv
    if X0 is None:  # at rest, or a held start: the lag states are steady there
        X0 = residual.steady_states(state0)
    if residual.topology.hinges or beam.consistent is not None:
        mass = residual.mass_matrix(state0) + residual.added_mass_matrix(state0)
    else:
        from flexwing.structure.beam import mass_matrix_blocks

        blocks = mass_matrix_blocks(beam, state0)
        if residual.strips is not None and residual.strips.apparent_mass:
            blocks = blocks + residual.strips.apparent_mass_blocks(state0)
        mass = blocks[residual.topology.free]
    start = integ.initial_state(0.0, state0, v0, X0, mass)
    _, _, diag0 = system.evaluate(0.0, start.beam_state, start.v, start.vdot, start.X, start.Xdot, True)
    meta = {
        "speed": U, "dt": float(dt), "t_end": float(t_end), "model": model_name,
        "perturbation": [[p.kind.value, p.amplitude, p.mode] for p in perturbation],
        "gusts": [repr(g) for g in gusts], "root_pitch": repr(root_pitch), "speed_ramp": repr(speed_ramp),
        "initial": "equilibrium" if initial is None else type(initial).__name__,
        "gravity": bool(gravity), "aerodynamics": bool(flying), "damping": bool(damping and C is not None),
        "controls": repr(residual.control_input), "trim": None if trim is None else
        {"alpha_deg": trim.alpha_deg, "thrust": trim.thrust, "controls": trim.controls}
        | ({"path_angle_deg": trim.path_angle_deg} if trim.path_angle_deg else {}),
        "options": repr(integ.opt), "title": case.title,
    }
    if scheme != GENERALISED_ALPHA:
        meta["scheme"] = scheme
    return _Run(case, beam, system, integ, start, diag0, U, model_name, meta)


def _aircraft_inputs(residual: Residual, trim, controls) -> dict:
    """The residual's thrust and control deflections (a trim's, else the case's), the gravity of a
    trim's climb or glide (turned in the axes of the flight) and the control inputs in time."""
    out = {}
    if trim is not None:
        if residual.thrust is not None:
            out["thrust"] = np.array([trim.thrust[n] for n in residual.thrust.names], float)
        if residual.controls is not None:
            out["deflections"] = np.deg2rad([trim.controls[n] for n in residual.controls.names])
        if trim.path_angle_deg:
            out["gravity"] = trim.gravity
    if controls:
        from flexwing.system.controls import ControlSchedule

        if residual.controls is None:  # refused before by _check_controls
            raise InputError("--control", "the control surfaces act through the strips: they need air "
                             "(speed > 0, density > 0) and [[control]] tables", value=", ".join(controls))
        out["control_input"] = ControlSchedule(residual.controls.names, controls, key="controls")
    return out


def _fingerprint(case: Case, meta: dict, start: StepState) -> str:
    h = hashlib.sha256()
    h.update(repr(replace(case, source="")).encode())
    h.update(json.dumps(meta, sort_keys=True).encode())
    for k in StepState.FIELDS:
        h.update(np.ascontiguousarray(getattr(start, k)).tobytes())
    return h.hexdigest()


# ---- the run -----------------------------------------------------------------------------------
def _record(system: Dynamics, s: StepState, diag: dict, iterations: int) -> dict:
    v = system.nodal_velocities(s.beam_state, s.v, s.t)
    return {"t": s.t, "x": s.x, "p": s.p, "v": v, "X": s.X, "cl": diag["cl"], "cd": diag["cd"], "cm": diag["cm"],
            "alpha": diag["alpha"], "root_load": diag["root_load"], "iterations": iterations}


def stack_records(records: list[dict]) -> dict[str, np.ndarray]:
    return {k: np.array([r[k] for r in records]) for k in RECORD_FIELDS}


def _failure_message(exc: StepFailure, s: StepState, span: float, beam) -> str:
    tip = s.x[beam.tip_node] - beam.X0[beam.tip_node]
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
    controls: dict | None = None,
    trim=None,
    scheme: str = GENERALISED_ALPHA,
) -> TimeHistory:
    """March the wing of ``case`` in time at ``speed`` (m/s) from 0 to ``t_end`` (s), step ``dt``
    (a whole number of steps: a ``t_end`` between two is rounded up to the next, as the command
    line's runs are).

    Starts from the static aeroelastic equilibrium at the speed (or ``initial``: the final
    state of an earlier :class:`TimeHistory`, or an :class:`InitialCondition`), plus
    ``perturbation``; ``gusts`` (one or a sequence of :class:`OneMinusCosineGust`, :class:`HarmonicGust` or
    :class:`SharpEdgedGust`), ``root_pitch`` (:class:`HarmonicPitch`, :class:`MexicanHatPitch`,
    :class:`TabulatedPitch`) and ``speed_ramp`` excite it.  ``model`` overrides the case's
    aerodynamic model.  ``record_every`` keeps every k-th step.  ``progress(step, t)`` is
    called after each step.  ``writer`` (:class:`flexwing.io.history.HistoryWriter`) writes the
    run as it goes; with ``resume=True`` a run found in the writer's folder is continued.

    A free aircraft (``[body]``) starts from its trim at the speed (``trim``: a given
    :class:`~flexwing.results.trim.TrimResult`), its thrust and control deflections held;
    ``controls`` maps control names to inputs in time (:mod:`flexwing.system.controls`: step,
    doublet, table) added to the trimmed deflections.  Its trajectory and attitude are
    :attr:`TimeHistory.flight_path` and :attr:`TimeHistory.attitude_deg`.  From the trim of a
    climb or glide (no thrust to trim) the run is in the axes of that steady path, as the trim is:
    the air along +x, gravity turned by the path angle; the trajectory and the attitude are then
    in those axes (x against the path, z normal to it).

    ``scheme``: ``"generalised-alpha"`` (:mod:`flexwing.solvers.integrator`, numerical dissipation
    by ``options.rho_inf``) or ``"energy-momentum"`` (:mod:`flexwing.system.energy_momentum`: no
    dissipation; a free structure without external loads keeps its linear and angular momentum
    and its energy to the Newton tolerance; lumped inertia and no hinges).

    A step that fails even after the cut-backs ends the run: the history holds every finished
    step and ``converged`` is False with a message (time reached, residual, likely cause).
    """
    whole_number(record_every, "record_every")
    if scheme not in SCHEMES:
        raise InputError("scheme", f"must be one of {', '.join(SCHEMES)}, got {scheme!r}", value=scheme)
    _check_instance("options", options, IntegratorOptions, "IntegratorOptions (flexwing.solvers.integrator)")
    with blas_threads(1):
        return _simulate(case, t_end=t_end, speed=speed, dt=dt, model=model, perturbation=perturbation, gusts=gusts,
                         root_pitch=root_pitch, speed_ramp=speed_ramp, initial=initial, gravity=gravity,
                         aerodynamics=aerodynamics, damping=damping, options=options, record_every=record_every,
                         progress=progress, writer=writer, resume=resume, controls=controls, trim=trim,
                         scheme=scheme)


def _simulate(case, *, t_end, speed, dt, model, perturbation, gusts, root_pitch, speed_ramp, initial, gravity,
              aerodynamics, damping, options, record_every, progress, writer, resume, controls=None,
              trim=None, scheme=GENERALISED_ALPHA) -> TimeHistory:
    run = _prepare(case, speed=speed, dt=dt, t_end=t_end, model=model, perturbation=perturbation, gusts=gusts,
                   root_pitch=root_pitch, speed_ramp=speed_ramp, initial=initial, gravity=gravity,
                   aerodynamics=aerodynamics, damping=damping, options=options or IntegratorOptions(),
                   controls=controls, trim=trim, scheme=scheme)
    n_steps = max(1, int(math.ceil(t_end / dt - 1e-9)))
    integ, beam = run.integ, run.beam
    s = run.start
    first_step = 0
    chunks: list[dict] = []
    records = [_record(run.system, s, run.diag0, 0)]
    if writer is not None:
        meta = dict(run.meta, record_every=record_every, n_steps=n_steps,
                    fingerprint=_fingerprint(run.case, run.meta, run.start))
        extra = {"reference_positions": beam.X0, "frames": beam.node_frames, "span": np.array(run.case.length_scale),
                 "tip_node": np.array(beam.tip_node)}
        if run.case.is_free:  # where the flight path and attitude are measured
            extra |= {"reference_node": np.array(int(beam.topology.roots[0])),
                      "root_aoa_deg": np.array(float(run.case.flight.root_aoa_deg))}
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

        # None: a handler installed outside Python; put Python's own back on the way out
        old_handler = signal.signal(signal.SIGINT, on_sigint) or signal.default_int_handler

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
                converged, message = False, _failure_message(exc, s, run.case.length_scale, beam)
                step -= 1
                break
            s = s_new
            if step % record_every == 0 or step == n_steps:
                records.append(_record(run.system, s, diag, its))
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
        iterations=data["iterations"], reference_positions=beam.X0, frames=beam.node_frames,
        span=run.case.length_scale, speed=run.U, model=run.model_name, converged=converged, message=message,
        statistics={k: int(v) for k, v in integ.stats.arrays().items()}, final_state=s, beam=beam,
        tip_node=beam.tip_node, reference_node=int(beam.topology.roots[0]) if beam.topology.roots.size else 0,
        root_aoa_deg=float(run.case.flight.root_aoa_deg),
    )
    if stop["requested"]:
        raise KeyboardInterrupt
    if writer is not None:
        writer.finish(hist.summary())
    return hist
