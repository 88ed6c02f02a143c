"""Trim of a free aircraft: steady level flight, a straight climb or glide, or a steady pull-up, of the
flexible structure.

The aircraft flies at ``speed`` through still air; in the inertial frame that moves with it the
trimmed aircraft is at rest and the air flows past along +x.  Trim is the static residual of the
free structure (:mod:`flexwing.system.residual`: internal forces, gravity, stores, steady strip
loads with the control increments, thrust) with

- the reference point (``[body] reference``) held in position and heading: its three
  translations and its rotations about x (roll) and z (yaw) are not unknowns, so the solution
  is the symmetric flight of a symmetric aircraft; its **pitch is free: the attitude alpha**,
  fixed by the balance of pitching moments of the whole structure;
- the **trim variables**: the magnitude of the thrust that has none given, and the deflection
  of the trim control (``[body] trim_control``, else ``elevator``);
- the **trim equations**: the reaction at the reference point along x (thrust = drag) and
  along z (lift = weight), driven to zero.

An aircraft with no thrust whose magnitude is free (a glider, or thrusts all given) has no
variable for the balance along x in level flight; its steady flight at ``speed`` is then a
straight path that climbs or descends, and the **flight path angle gamma** (nose-up positive: a
climb; a glide descends, gamma < 0) is its trim variable.  The frame of the trim moves with the
aircraft along its path, the air flowing along +x: in it gravity is turned about the y axis by
gamma (:func:`flexwing.model.aircraft.path_gravity`), so that it has the component W sin(gamma)
along x that balances the drag less the thrust (in a glide: sin(-gamma) = D/W, and the glide
ratio L/D = 1/tan(-gamma)).
The residual is linear in gravity, so its tangent along gamma is exact: the residual of the
derivative of the turned gravity less that of no gravity.  (A steady pull-up without a free
thrust has no steady path: its balance along x stays open, reported as the imbalance.)  An
aircraft with a thrust to trim flies the path of ``flight.path_angle_deg`` (default 0, level),
its gravity turned the same way: a climb needs the thrust of the drag and the weight's component
W sin(gamma).  (The pull-up is trimmed on a level path only.)

The rigid aircraft (``rigid=True``) is the undeformed structure pitched by alpha about the
reference point; its trim is the three equations of the whole body (pitching moment, forces
along x and z) in alpha and the trim variables.  It also starts the flexible trim: every load
level of the load stepping is the same trim of the rigid aircraft.

The reactions about x, y (sideways) and z of the held point are what a symmetric aircraft does
not need; they are reported (``imbalance``).  A steady pull-up at load factor n is a steady
rotation q = (n - 1) g / U nose-up: every point moves at omega x r and accelerates at
a_ref + omega x (omega x r), a_ref = (n - 1) g upward (:attr:`Residual.steady_motion`), so the
lift carries n times the weight and the tail sees the pitch rate.  The rigid
aircraft's result carries the case with every stiffness multiplied by ``rigid_factor``, the
elastic model its stability analysis linearises.

Newton's method with the exact tangent (the coloured complex-step Jacobian of the residual, plus
one complex step per trim variable) and load stepping: the load factor scales gravity, air and
thrust together, so every intermediate level is itself a trim (at a lower dynamic pressure and
weight), and the attitude changes little along the way.

A solution of the equations is a trim only within the model's range: the trim control within
+-45 deg (:data:`flexwing.system.controls.MAX_DEFLECTION_DEG`, the deflections a control input
may ask for), the attitude within +-90 deg (the aircraft flying forward) and the flight path
within +-90 deg of the horizontal.  Outside, Newton's
answer (e.g. at a speed far below the stall, where only a control turned through several turns
balances the weight) is reported as no trim, with the values it reached.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from flexwing.errors import InputError
from flexwing.model import Case, Solver
from flexwing.model.aircraft import path_gravity
from flexwing.numerics import H
from flexwing.results import StaticResult
from flexwing.results.trim import TrimResult
from flexwing.solvers.newton import NewtonReport, Problem, solve_with_load_stepping
from flexwing.structure.beam import BeamState

#: the stiffness factor of the aircraft "made rigid"
RIGID_FACTOR = 100.0
#: which of the reference node's six rows and unknowns trim holds (translations, roll, yaw)
_HELD = (0, 1, 2, 3, 5)
_PITCH = 4


def _path_gravity_rate(g, gamma: float) -> np.ndarray:
    """d path_gravity / d gamma (:func:`flexwing.model.aircraft.path_gravity`)."""
    g = np.asarray(g, float)
    c, s = np.cos(gamma), np.sin(gamma)
    return np.array([-s * g[0] - c * g[2], 0.0, c * g[0] - s * g[2]])


@dataclass
class _State:
    beam: BeamState
    tau: np.ndarray  # the trim variables: [thrust (N) or flight path angle (rad)], [control deflection (rad)]


class _TrimSystem:
    """The trim problem on the residual of the free structure (see the module docstring)."""

    def __init__(self, residual, case: Case, *, load_factor: float, speed: float, update: str = "nodal"):
        topo = residual.topology
        if topo.fixed.size or case.body is None:
            raise InputError("case", "trim is for a free aircraft: give it a [body] table and no [[clamp]]",
                             hint="flexwing static solves a clamped structure")
        self.residual = residual
        self.case = case
        ref = int(topo.roots[0])
        k = int(np.flatnonzero(topo.free == ref)[0])
        self.ref_node, base = ref, 6 * k
        th = residual.thrust
        trimmed_thrust = [n for n, given in zip(th.names, th.given) if not given] if th is not None else []
        if len(trimmed_thrust) > 1:
            raise InputError("thrust.magnitude", f"trim finds one thrust magnitude; {len(trimmed_thrust)} thrusts "
                             f"({', '.join(trimmed_thrust)}) have none", value=None,
                             hint="give the magnitude of all but one, or give them one name to share it")
        control = _trim_control(case)
        if control is not None and residual.controls is None:
            raise InputError("flight.speed", "trim needs the air: the control surfaces act through the strips",
                             value=speed, hint="a speed > 0 and an air density > 0")
        self.thrust_name = trimmed_thrust[0] if trimmed_thrust else None
        self.control_name = control
        self.load_factor = float(load_factor)
        self.g0 = np.array(residual.g, float)
        # no free thrust: the path's angle balances along x (in level flight: no pull-up)
        self.path_trimmed = self.thrust_name is None and self.load_factor == 1.0 and bool(np.any(self.g0))
        self.given_path = float(np.deg2rad(case.flight.path_angle_deg))  # flown with a thrust to trim
        if self.given_path and self.thrust_name is None:
            raise InputError("flight.path_angle_deg", "a given flight path needs a thrust to trim (thrust = drag "
                             "+ the weight's component along the path): the aircraft has none without a magnitude",
                             value=case.flight.path_angle_deg,
                             hint="leave the path angle out (trim finds the climb or glide), or a thrust's magnitude")
        rows_drop = [base + 1, base + 3, base + 5]
        if self.thrust_name is None and not self.path_trimmed:
            rows_drop.append(base + 0)
        if self.control_name is None:
            rows_drop.append(base + 2)
        n = residual.n_dof
        self.held = np.array([base + i for i in _HELD])
        self.cols = np.setdiff1d(np.arange(n), self.held)
        self.rows = np.setdiff1d(np.arange(n), rows_drop)
        self.ref_rows = base + np.arange(6)
        self.n_tau = int(self.thrust_name is not None or self.path_trimmed) + int(self.control_name is not None)
        if self.rows.size != self.cols.size + self.n_tau:
            raise AssertionError("trim equations and unknowns do not match")
        self.move = residual.corrector(update)  # how a correction moves the structure ([solver] update)
        if self.given_path and self.load_factor != 1.0:
            raise InputError("load_factor", "a pull-up is trimmed on a level path: flight.path_angle_deg is "
                             f"{case.flight.path_angle_deg:g} deg", value=self.load_factor,
                             hint="a load factor of 1 (the straight path), or a path angle of 0")
        g = float(np.linalg.norm(residual.g))
        if self.load_factor != 1.0:
            q = (self.load_factor - 1.0) * g / speed
            self.motion = (np.array([0.0, q, 0.0]), np.array([0.0, 0.0, (self.load_factor - 1.0) * g]),
                           np.asarray(residual.beam.X0[ref], float))
        else:
            self.motion = None
        self.pitch_rate = 0.0 if self.motion is None else float(self.motion[0][1])

    # ---- inputs of the residual from the trim variables
    def path_angle(self, tau) -> float:
        """The flight path angle (rad) of the trim variables ``tau`` (the given one, 0 in level
        flight, where a thrust is trimmed)."""
        return float(np.real(tau[0])) if self.path_trimmed else self.given_path

    def at(self, tau, gravity=None) -> object:
        """The residual at the trim variables ``tau``; ``gravity`` (the vector) in place of the
        path's."""
        res = self.residual
        kw = {}
        i = 0
        if self.thrust_name is not None:
            T = np.array(res.thrust_values, dtype=np.result_type(res.thrust_values, tau))
            T[res.thrust.names.index(self.thrust_name)] = tau[i]
            kw["thrust"] = T
            i += 1
        elif self.path_trimmed:
            kw["gravity"] = path_gravity(self.g0, self.path_angle(tau))
            i += 1
        if self.given_path:
            kw["gravity"] = path_gravity(self.g0, self.given_path)
        if gravity is not None:
            kw["gravity"] = gravity
        if self.control_name is not None:
            d = np.array(res.deflections, dtype=np.result_type(res.deflections, tau))
            d[res.controls.names.index(self.control_name)] = tau[i]
            kw["deflections"] = d
        if self.motion is not None:
            kw["steady_motion"] = self.motion
        return res.with_inputs(**kw) if kw else res

    def full(self, state: _State, lam: float):
        return self.at(state.tau).static_residual(state.beam, lam)

    def residual_fn(self, state: _State, lam: float):
        R, scale = self.full(state, lam)
        return R[self.rows], scale

    def jacobian(self, state: _State, lam: float):
        J = self.at(state.tau).static_jacobian(state.beam, lam).tocsr()[self.rows][:, self.cols]
        if not self.n_tau:
            return J.tocsc()
        extra = np.zeros((self.rows.size, self.n_tau))
        for j in range(self.n_tau):
            if self.path_trimmed and j == 0:
                extra[:, j] = self._path_column(state.beam, state.tau, lam)[self.rows]
                continue
            tau = state.tau.astype(complex)
            tau[j] += 1j * H
            R, _ = self.at(tau).static_residual(state.beam, lam)
            extra[:, j] = R[self.rows].imag / H
        return sp.hstack((J, sp.csr_matrix(extra))).tocsc()

    def _path_column(self, beam_state, tau, lam: float) -> np.ndarray:
        """d R / d gamma: the residual is linear in gravity, so the residual with the derivative of
        the turned gravity less the residual with none (real gravity: the compiled kernels read it
        as real)."""
        rate = _path_gravity_rate(self.g0, self.path_angle(tau))
        R1, _ = self.at(tau, gravity=rate).static_residual(beam_state, lam)
        R0, _ = self.at(tau, gravity=np.zeros(3)).static_residual(beam_state, lam)
        return np.asarray(R1 - R0)

    def update(self, state: _State, d: np.ndarray) -> _State:
        full = np.zeros(self.residual.n_dof)
        full[self.cols] = d[: self.cols.size]
        return _State(self.move(state.beam, full), state.tau + d[self.cols.size:])

    def increment_norm(self, d: np.ndarray) -> float:
        full = np.zeros(self.residual.n_dof)
        full[self.cols] = d[: self.cols.size]
        size = self.residual.increment_norm(full)
        if self.path_trimmed:
            size = max(size, abs(float(d[self.cols.size])))  # the path angle, rad
        if self.control_name is not None:
            size = max(size, abs(float(d[-1])))  # a deflection, rad
        return size

    def problem(self) -> Problem:
        return Problem(self.residual_fn, self.jacobian, self.update, self.increment_norm)

    # ---- the aircraft as a rigid body
    def rigid_state(self, alpha) -> BeamState:
        """The undeformed structure pitched nose-up by ``alpha`` (rad, complex-safe) about the
        reference point."""
        beam = self.residual.beam
        c = beam.X0[self.ref_node]
        ca, sa = np.cos(alpha), np.sin(alpha)
        r = beam.X0 - c
        x = np.stack((c[0] + ca * r[:, 0] + sa * r[:, 2], c[1] + r[:, 1] + 0 * ca,
                      c[2] - sa * r[:, 0] + ca * r[:, 2]), axis=-1)
        q = np.zeros((beam.n_node, 4), dtype=np.result_type(alpha, float))
        q[:, 0] = np.cos(0.5 * alpha)
        q[:, 2] = np.sin(0.5 * alpha)
        return BeamState(x, q, np.zeros(len(self.residual.topology.hinges)))

    def totals(self, state: BeamState, tau, lam: float = 1.0, gravity=None) -> np.ndarray:
        """Force and moment (about the reference point) of every load on the structure in
        ``state``, (6,): the sum of the nodal residuals, whose internal parts cancel (``gravity``:
        the vector in place of the path's)."""
        R, _ = self.at(tau, gravity).static_residual(state, lam)
        r_n = self.residual.topology.expand(np.asarray(R), state.p)  # nodal rows (held nodes: none)
        r = state.x - state.x[self.ref_node]
        F = -r_n[:, :3].sum(axis=0)
        M = -(r_n[:, 3:] + np.cross(r, r_n[:, :3])).sum(axis=0)
        return np.concatenate((F, M))

    def _rigid_rows(self) -> list[int]:
        return [4] + ([0] if self.thrust_name is not None or self.path_trimmed else []) + \
            ([2] if self.control_name is not None else [])

    def rigid_equations(self, alpha, tau, lam: float = 1.0, gravity=None) -> np.ndarray:
        """The trim equations of the rigid aircraft at attitude ``alpha``: pitching moment, and the
        forces along x (with a trimmed thrust or path angle) and z (with a trim control)."""
        return self.totals(self.rigid_state(alpha), tau, lam, gravity)[self._rigid_rows()]

    def rigid_trim(self, lam: float = 1.0, *, tol: float = 1e-12, max_iterations: int = 30):
        """(alpha, tau, converged, iterations) of the rigid aircraft: lift = weight, pitching moment
        zero, thrust = drag (or the path's angle balancing the drag), by Newton on the attitude
        and the trim variables."""
        def eqs(z):
            return self.rigid_equations(z[0], z[1:], lam)

        z = np.zeros(1 + self.n_tau)
        scale = max(float(np.abs(self.totals(self.rigid_state(0.0), z[1:], lam)).max()), 1e-30)
        for it in range(1, max_iterations + 1):
            f = eqs(z)
            if np.abs(f).max() <= tol * scale:
                return z[0], z[1:], True, it - 1
            J = np.empty((z.size, z.size))
            for j in range(z.size):
                if self.path_trimmed and j == 1:  # linear in gravity (see _path_column)
                    rate = _path_gravity_rate(self.g0, float(z[1]))
                    J[:, j] = (self.rigid_equations(z[0], z[1:], lam, rate)
                               - self.rigid_equations(z[0], z[1:], lam, np.zeros(3))).real
                    continue
                zc = z.astype(complex)
                zc[j] += 1j * H
                J[:, j] = eqs(zc).imag / H
            try:
                dz = np.linalg.solve(J, -f.real)
            except np.linalg.LinAlgError:
                return z[0], z[1:], False, it
            z = z + dz
        return z[0], z[1:], bool(np.abs(eqs(z)).max() <= tol * scale), max_iterations


def _trim_control(case: Case) -> str | None:
    if case.body is not None and case.body.trim_control is not None:
        return case.body.trim_control
    return "elevator" if "elevator" in case.control_names() else None


def trim(case: Case, *, speed: float | None = None, load_factor: float = 1.0, rigid: bool = False,
         rigid_factor: float = RIGID_FACTOR, initial: TrimResult | None = None,
         solver: Solver | None = None) -> TrimResult:
    """Trim the free aircraft of ``case`` at ``speed`` (default: ``flight.speed``) in level flight
    (``load_factor`` 1) or a steady pull-up; ``rigid``: the aircraft made rigid.  ``initial`` (a
    trim of the same aircraft, e.g. at a neighbouring speed) starts Newton there.
    Non-convergence is reported on the result, not raised."""
    from flexwing.analysis.static import check_speed, static_residual

    U = case.flight.speed if speed is None else check_speed(speed)
    if not U > 0:
        raise InputError("speed", "trim needs a flight speed > 0", value=U)
    if not (np.isfinite(load_factor) and load_factor > 0):
        raise InputError("load_factor", "must be a number > 0", value=load_factor)
    if rigid and not (np.isfinite(rigid_factor) and rigid_factor >= 1):
        raise InputError("rigid_factor", "the stiffness factor of the aircraft made rigid must be a finite "
                         "number >= 1", value=rigid_factor)
    if initial is not None and not isinstance(initial, TrimResult):
        raise InputError("initial", f"must be a TrimResult (a trim of the same aircraft), got "
                         f"{type(initial).__name__}", value=repr(initial)[:80])
    work = case.stiffened(rigid_factor) if rigid else case
    if case.flight.density <= 0:
        raise InputError("flight.density", "trim needs air: a density > 0", value=case.flight.density)
    beam = initial.beam if initial is not None and initial.rigid == rigid and _same_aircraft(initial.case, work) \
        else None
    residual = static_residual(work, speed=U, beam=beam)
    options = solver or work.solver
    system = _TrimSystem(residual, work, load_factor=load_factor, speed=U, update=options.update)
    if rigid:  # the rigid aircraft: the undeformed structure pitched, three equations
        alpha, tau, ok, it = system.rigid_trim()
        f = system.rigid_equations(alpha, tau)
        rep = NewtonReport(ok, it, float(np.linalg.norm(f)), 1.0 if ok else 0.0, 1,
                           "converged" if ok else f"Newton on the rigid aircraft's trim did not converge "
                           f"(equations {np.abs(f).max():.3e} after {it} iterations)")
        return _result(system, _State(system.rigid_state(alpha), tau), rep, case=work, speed=U,
                       load_factor=load_factor, rigid=rigid)
    problem = system.problem()
    start = None
    if initial is not None and initial.converged and beam is not None:
        tau = []
        if system.thrust_name is not None:
            tau.append(initial.thrust[system.thrust_name])
        elif system.path_trimmed:
            tau.append(np.deg2rad(initial.path_angle_deg))
        if system.control_name is not None:
            tau.append(np.deg2rad(initial.controls[system.control_name]))
        start = _State(initial.state, np.array(tau, float))
        state, rep = solve_with_load_stepping(problem, start, options, start=1.0)
        if not rep.converged:
            start = None
    if start is None:
        # the rigid aircraft's trim: an exact start (every load level is the same trim)
        alpha, tau, ok, _ = system.rigid_trim()
        start = _State(system.rigid_state(alpha), tau) if ok else _State(residual.reference_state(),
                                                                         np.zeros(system.n_tau))
        state, rep = solve_with_load_stepping(problem, start, options, start=1.0)
        if not rep.converged:
            state, rep = solve_with_load_stepping(problem, start, options)
    return _result(system, state, rep, case=work, speed=U, load_factor=load_factor, rigid=rigid)


def _beyond_the_model(alpha_deg: float, controls: dict, trim_control: str | None, path_deg: float = 0.0) -> str:
    """What puts a solution of the trim equations outside the model's range ("" if nothing)."""
    from flexwing.system.controls import MAX_DEFLECTION_DEG

    if not abs(alpha_deg) < 90.0:
        return f"an attitude of {alpha_deg:.4g} deg (a forward flight has |alpha| < 90 deg)"
    if not abs(path_deg) < 90.0:
        return f"a flight path angle of {path_deg:.4g} deg (a path within 90 deg of the horizontal)"
    if trim_control is not None and not abs(controls.get(trim_control, 0.0)) <= MAX_DEFLECTION_DEG:
        return (f"the {trim_control} at {controls[trim_control]:.4g} deg "
                f"(a control deflects within +-{MAX_DEFLECTION_DEG:g} deg)")
    return ""


def _result(system: _TrimSystem, state: _State, rep, *, case, speed, load_factor, rigid) -> TrimResult:
    from flexwing.structure.rotations import rotvec_from_quat

    op = system.at(state.tau)
    # what the whole aircraft is not balanced by (for a converged flexible trim: the reactions the
    # held reference point would need; for the rigid aircraft: its net force and moment)
    react = np.asarray(system.totals(state.beam, state.tau)).real
    names = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")
    imbalance = {k: float(v) for k, v in zip(names, react)}
    pitch = float(rotvec_from_quat(np.asarray(state.beam.p[system.ref_node]).real)[1])
    thrust = {}
    if op.thrust is not None:
        thrust = {n: float(np.real(v)) for n, v in zip(op.thrust.names, op.thrust_values)}
    controls = {}
    if op.controls is not None:
        controls = {n: float(np.rad2deg(np.real(v))) for n, v in zip(op.controls.names, op.deflections)}
    elif case.controls:
        controls = {n: float(next(c.deflection_deg for c in case.controls if c.name == n))
                    for n in case.control_names()}
    strips = op.strips.quantities(state.beam, op.control_increments()) if op.strips is not None else None
    eq = StaticResult(case=case, beam=op.beam, state=state.beam, speed=speed, converged=rep.converged,
                      iterations=rep.iterations, residual_norm=rep.residual_norm, load_level=rep.load_level,
                      message=rep.message, strips=strips)
    trimmed = ("alpha",) + tuple(n for n in (system.thrust_name, "path_angle" if system.path_trimmed else None,
                                             system.control_name) if n is not None)
    alpha_deg = float(case.flight.root_aoa_deg + np.rad2deg(pitch))
    path_deg = float(np.rad2deg(system.path_angle(state.tau))) if system.path_trimmed \
        else float(case.flight.path_angle_deg)
    converged = rep.converged
    message = rep.message if rep.converged else f"trim did not converge: {rep.message}"
    beyond = _beyond_the_model(alpha_deg, controls, system.control_name, path_deg)
    if converged and beyond:
        converged = False
        message = f"no trim within the model's range: the solution of the trim equations has {beyond}"
    return TrimResult(case=case, speed=speed, load_factor=float(load_factor), rigid=rigid, converged=converged,
                      iterations=rep.iterations, residual_norm=rep.residual_norm, message=message,
                      alpha_deg=alpha_deg, thrust=thrust,
                      controls=controls, equilibrium=eq, imbalance=imbalance, trimmed=trimmed,
                      pitch_rate=system.pitch_rate, path_angle_deg=path_deg)


def _same_aircraft(a: Case, b: Case) -> bool:
    from dataclasses import replace

    def key(c):
        return replace(c, source="", flight=replace(c.flight, speed=0.0))

    return a is b or key(a) == key(b)


def trim_path(case: Case, speeds, *, load_factor: float = 1.0, rigid: bool = False, progress=None,
              **options) -> list[TrimResult]:
    """Trims over ``speeds`` by continuation: each trim starts the next (a failure restarts from
    the undeformed aircraft)."""
    from flexwing.analysis.static import check_speeds

    path = check_speeds(speeds)
    out: list[TrimResult] = []
    prev = None
    for U in path:
        res = trim(case, speed=float(U), load_factor=load_factor, rigid=rigid, initial=prev, **options)
        if not res.converged and prev is not None:
            res = trim(case, speed=float(U), load_factor=load_factor, rigid=rigid, **options)
        out.append(res)
        prev = res if res.converged else prev
        if progress is not None:
            progress(res)
    return out
