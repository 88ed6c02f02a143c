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
from flexwing.errors import ConvergenceError, InputError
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
        from flexwing.aero.strips import make_aero_model

        aero_model, _ = make_aero_model(case, model)
        model_name = aero_model.name
    ref = None  # the state the damping matrix and mode shapes are taken about
    fs = None
    if isinstance(initial, TimeHistory):
        if initial.final_state is None:
            raise InputError("initial", "this history has no final state to continue from")
        beam = initial.beam if initial.beam is not None else build_beam(case)
        fs = initial.final_state
        eq = BeamState(fs.x, fs.p, fs.phi)
        try:
            ref = dynamic_equilibrium(case, beam, U, aero_model, gravity)
        except ConvergenceError:  # no equilibrium (past divergence): about the start itself
            ref = eq
    elif isinstance(initial, InitialCondition):
        beam = build_beam(case)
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

        if residual.controls is None:
            raise InputError("--control", "the control surfaces act through the strips: they need air "
                             "(speed > 0, density > 0) and [[control]] tables", value=", ".join(controls))
        out["control_input"] = ControlSchedule(residual.controls.names, controls)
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
    """March the wing of ``case`` in time at ``speed`` (m/s) from 0 to ``t_end`` (s), step ``dt``.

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
    if record_every < 1:
        raise InputError("record_every", f"must be >= 1, got {record_every}", value=record_every)
    if scheme not in SCHEMES:
        raise InputError("scheme", f"must be one of {', '.join(SCHEMES)}, got {scheme!r}", value=scheme)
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
