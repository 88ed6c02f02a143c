"""The one residual of every analysis, over a structure made of members.

For the unknowns q (the DOF map of :mod:`flexwing.structure.topology`: six per free node, one
per hinge), their rates v, vdot (generalised velocities: nodal velocities and spatial angular
velocities, hinge rates) and the lag states X of the strips::

    R   = T(q)^T [ f_int(q) + f_in(q, v, vdot) + M_a(q) vdot - lam f_loads(q) - lam f_aero(q, v, X, t) ]
          + k_h phi + c_h phi_dot + C_s v
    R_X = Xdot - G(q, v, X, t)

- ``f_int``  internal forces of the geometrically exact beam (:func:`~flexwing.structure.beam.internal_forces`),
  or ``K0 u`` for the linear structural model;
- ``f_in``   inertia of the lumped nodal rigid bodies with gravity folded in (mass m, first moment S,
  inertia J about the node, current and spatial):
  force ``m (a - lam g) + alpha x S + omega x (omega x S)``, moment ``S x (a - lam g) + J alpha + omega x (J omega)``
  (or of consistent elements, :mod:`flexwing.structure.inertia`);
- ``M_a``    the flat plate's apparent mass (``aero.apparent_mass``);
- ``f_loads`` the prescribed point loads (dead or follower) and the thrusts (:mod:`flexwing.system.aircraft`),
  ``f_aero`` the strips, with the increments of deflected control surfaces (:mod:`flexwing.aero.controls`);
- ``k_h, c_h`` hinge springs and dashpots, ``C_s`` the structural damping (modal or Rayleigh);
- ``lam``    the load factor of the static solver (1 in dynamics).

Statics sets the rates to zero (``v = vdot = None``): then ``f_in = -lam m g`` and the lag states are
at their steady values; a steady rigid-body rotation (a pull-up, ``steady_motion``) gives every node
its velocity and centripetal acceleration instead.  The stability, flutter and gust analyses linearise it
(:mod:`flexwing.system.linear`), time marching integrates it (:mod:`flexwing.solvers.integrator`).
Clamped nodes follow their prescribed motion (at rest, or a root pitch about the pitch centre).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from flexwing import compiled
from flexwing.model import Case
from flexwing.numerics import ColouredPattern, block_diagonal, cs_jacobian
from flexwing.structure.beam import (BeamState, external_forces, inertia_forces, internal_forces, mass_matrix_blocks,
                                    nodal_inertia, weight_offset_moments)
from flexwing.structure.mesh import BeamModel, build_beam
from flexwing.structure.rotations import cross, matvec, quat_from_rotvec, quat_mul


@dataclass(frozen=True, eq=False)
class LinearBeamState(BeamState):
    """State of the linear structural model: rotations kept as additive rotation vectors."""

    theta: np.ndarray = None

    @staticmethod
    def reference(beam: BeamModel) -> "LinearBeamState":
        theta = np.zeros((beam.n_node, 3))
        return LinearBeamState(beam.X0.copy(), quat_from_rotvec(theta), np.zeros(len(beam.topology.hinges)), theta)

    def perturbed(self, delta, dphi=None):
        th = self.theta + delta[..., 3:]
        phi = self.phi if dphi is None else self.phi + dphi
        return LinearBeamState(self.x + delta[..., :3], quat_from_rotvec(th), phi, th)

    def updated(self, delta):
        return self.perturbed(delta)


class Residual:
    """R(q, v, vdot, X, Xdot, t; U, inputs) of a case (see the module docstring).

    ``model`` is the strips' aerodynamic model (None: no aerodynamics); ``flow`` the free stream
    and gusts in time (:class:`flexwing.system.inputs.Flow`, default: steady at ``speed``);
    ``root_pitch`` a prescribed pitch of the clamps (:class:`flexwing.system.inputs.RootPitch`),
    ``pitch_offset`` its angle at t = 0 already built into the reference; ``damping`` the
    structural damping matrix on the unknowns.
    """

    def __init__(self, case: Case, beam: BeamModel | None = None, *, speed: float = 0.0, model=None,
                 gravity: bool = True, point_loads: bool = True, linear_structure: bool = False,
                 damping: np.ndarray | None = None, flow=None, root_pitch=None, pitch_offset: float = 0.0):
        from flexwing.system.inputs import Flow

        self.case = case
        self.beam = beam if beam is not None else build_beam(case)
        self.topology = self.beam.topology
        self.n_dof = self.topology.n_dof
        self.speed = float(speed)
        self.gravity_on = bool(gravity)
        self.g = np.array(self.beam.gravity, float) if gravity else np.zeros(3)
        self.point_loads = bool(point_loads) and bool(self.beam.load_node.size)
        self.linear = bool(linear_structure)
        self.damping = damping
        self.flow = flow if flow is not None else Flow(self.speed)
        self.root_pitch = root_pitch
        self.pitch_offset = float(pitch_offset)
        self.model = model
        self.dead_load = None  # an extra prescribed nodal load (n_node, 6), scaled with the others
        self.strips = None
        self.controls = None
        if model is not None and self.speed > 0 and case.flight.density > 0:
            from flexwing.aero.strips import StripTheory

            self.strips = StripTheory(case, self.beam, model, speed=self.speed)
            if case.controls:
                from flexwing.aero.controls import ControlSurfaces

                self.controls = ControlSurfaces(case, self.beam, self.strips, model)
        self.deflections = self.controls.defaults if self.controls is not None else np.zeros(0)
        self.control_input = None  # t -> deflection increments (rad) of the controls, in time
        self.thrust = None
        if case.thrusts:
            from flexwing.system.aircraft import ThrustForces

            self.thrust = ThrustForces(case, self.beam)
        self.thrust_values = self.thrust.defaults if self.thrust is not None else np.zeros(0)
        self.steady_motion = None  # (omega, a_ref, centre): a steady rigid rotation at rest (pull-up)
        n_s = self.model.n_states if self.strips is not None else 0
        self.X_shape = (self.strips.n_strips if self.strips is not None else self.beam.n_elem, n_s)
        self._K0 = None
        if self.linear:
            self._K0 = _nodal_jacobian(self.beam, lambda s: internal_forces(self.beam, s), BeamState.reference(self.beam))
            e2 = self.beam.section_frames[:, :, 1]
            axis = np.zeros((self.beam.n_node, 3))
            count = np.zeros(self.beam.n_node)
            for side in (0, 1):
                np.add.at(axis, self.beam.conn[:, side], e2)
                np.add.at(count, self.beam.conn[:, side], 1.0)
            axis /= count[:, None]
            self._span_axis = axis / np.linalg.norm(axis, axis=1)[:, None]

    def with_dead_load(self, load: np.ndarray) -> "Residual":
        """This residual with an extra dead nodal load (n_node, 6) among the prescribed loads."""
        import copy

        out = copy.copy(self)
        out.dead_load = np.asarray(load, float)
        return out

    def with_inputs(self, *, deflections=None, thrust=None, control_input=None, steady_motion=None,
                    gravity=None) -> "Residual":
        """This residual with other control deflections (rad, in the order of the case's controls),
        thrust magnitudes (N, per thrust name), a control input in time or a steady rotation; any
        may be complex (complex-step tangents with respect to them).  ``gravity`` (m/s^2, (3,),
        real) replaces the gravity vector (a path that climbs or descends turns it in the frame of
        the flight, :func:`flexwing.model.aircraft.path_gravity`); the residual is linear in it."""
        import copy

        out = copy.copy(self)
        if deflections is not None:
            out.deflections = np.asarray(deflections)
        if thrust is not None:
            out.thrust_values = np.asarray(thrust)
        if control_input is not None:
            out.control_input = control_input
        if steady_motion is not None:
            out.steady_motion = steady_motion
        if gravity is not None:
            out.g = np.array(gravity, float) if self.gravity_on else np.zeros(3)
        return out

    def control_increments(self, t: float = 0.0):
        """The strips' (alpha, CM, CD) increments of the controls at ``t`` (None without controls)."""
        if self.controls is None or not self.controls.n:
            return None
        delta = self.deflections
        if self.control_input is not None:
            delta = delta + np.asarray(self.control_input(t))
        return self.controls.increments(delta)

    def _thrust_loads(self, state):
        return self.thrust.loads(state, self.thrust_values) if self.thrust is not None else None

    def _steady_rates(self, state):
        """Nodal rates (velocity, acceleration), each (n_node, 6), of the steady rotation."""
        w, a0, c = self.steady_motion
        w = np.asarray(w, float)
        r = state.x - np.asarray(c, float)
        wr = cross(np.broadcast_to(w, r.shape), r)
        v_n = np.concatenate((wr, np.broadcast_to(w, r.shape)), axis=-1)
        acc = np.asarray(a0, float) + cross(np.broadcast_to(w, r.shape), wr)
        vd_n = np.concatenate((acc, np.zeros(r.shape, dtype=acc.dtype)), axis=-1)
        return v_n, vd_n

    # ---- states --------------------------------------------------------------------------------
    @property
    def n_states(self) -> int:
        return self.X_shape[1]

    @property
    def n_aero(self) -> int:
        return int(np.prod(self.X_shape)) if self.X_shape[1] else 0

    def reference_state(self) -> BeamState:
        return (LinearBeamState if self.linear else BeamState).reference(self.beam)

    def perturbed(self, state: BeamState, d: np.ndarray) -> BeamState:
        """``state`` moved by the (complex-step) perturbation ``d`` (..., n_dof) of the unknowns."""
        dphi = d[..., 6 * self.topology.n_free_nodes:] if self.topology.hinges else None
        return state.perturbed(self.topology.expand(d, state.p), dphi)

    def update(self, state: BeamState, d: np.ndarray) -> BeamState:
        """``state`` moved by a finite increment ``d`` of the unknowns (hinges kept exact)."""
        topo = self.topology
        if self.linear:
            return state.perturbed(topo.expand(d, state.p), d[6 * topo.n_free_nodes:] if topo.hinges else None)
        if topo.is_chain:
            return state.updated(topo.expand(d))
        F = topo.n_free_nodes
        D = d[: 6 * F].reshape(F, 6)
        x, p = np.array(state.x), np.array(state.p)
        x[topo.free] += D[:, :3]
        q = quat_mul(quat_from_rotvec(D[:, 3:]), p[topo.free])
        p[topo.free] = q / np.linalg.norm(q, axis=1)[:, None]
        phi = np.array(state.phi, float)
        if topo.hinges:
            phi = phi + d[6 * F:]
            x[topo.hinge_slaves] = x[topo.hinge_masters]
            p[topo.hinge_slaves] = topo.slave_rotations(p[topo.hinge_masters], phi)
        return BeamState(x, p, phi)

    def strain_update(self, state: BeamState, d: np.ndarray) -> BeamState:
        """``state`` moved by a finite increment ``d`` of the unknowns along the strain chart.

        Rotations turn by exp(spin) and hinges by their angle, as in :meth:`update`; positions are
        rebuilt from the roots of the spanning tree (:mod:`flexwing.structure.topology`) element
        after element, ``x_2 = x_1 + L0 Lambda_m (Gamma + e2)``, with each element's force strains
        Gamma changed by their first variation in ``d`` (a free root of the tree, a structure flying
        free, moves by its own increment).  To first order this is the step of :meth:`update`; the
        difference is that a finite rotation does not stretch or shear the elements.  :meth:`update`
        adds O(|spin|^2) stretch and shear, which the nearly rigid axial and shear springs turn into
        forces far above the loads: Newton at rest then wanders before it converges (17 iterations
        against 9 on the Geradin-Cardona cantilever), and an eigenvector of amplitude 1e-4 rad
        applied as an initial condition would start with axial accelerations of 1e4 m/s^2.  The
        linear structural model has no strains to keep: :meth:`update`."""
        if self.linear:
            return self.update(state, d)
        from flexwing.numerics import H
        from flexwing.structure.beam import chain_positions, element_frames, kinematics, with_positions

        topo, beam = self.topology, self.beam
        d = np.asarray(d, float)
        G = kinematics(beam, state).Gamma + kinematics(beam, self.perturbed(state, 1j * H * d)).Gamma.imag / H
        F = topo.n_free_nodes
        spins = d.copy()
        spins[: 6 * F].reshape(F, 6)[:, :3] = 0.0
        rotated = self.update(state, spins)
        Lm = element_frames(beam, rotated).Lambda_m
        x = np.array(rotated.x)
        rows = self._rooted_rows
        if rows.size:  # free roots of the tree: their own increment
            x[topo.free[rows]] = state.x[topo.free[rows]] + d[: 6 * F].reshape(F, 6)[rows, :3]
        return with_positions(rotated, chain_positions(beam, x, Lm, G))

    def corrector(self, update: str):
        """How a Newton correction moves a state: :meth:`update` for ``"nodal"``, :meth:`strain_update`
        for ``"strain"`` (the case's ``[solver] update``)."""
        if update == "strain":
            return self.strain_update
        if update == "nodal":
            return self.update
        from flexwing.errors import InputError

        raise InputError("solver.update", 'must be "nodal" or "strain"', value=update)

    @cached_property
    def _rooted_rows(self) -> np.ndarray:
        """Rows (in the free nodes) of the free nodes that are roots of the spanning tree."""
        return np.flatnonzero(np.isin(self.topology.free, self.topology.roots))

    def increment_norm(self, d: np.ndarray) -> float:
        """Size of a correction: translations over the structure's length, rotations in rad."""
        F = self.topology.n_free_nodes
        D = d[: 6 * F].reshape(-1, 6)
        rot = max(np.abs(D[:, 3:]).max(initial=0.0), np.abs(d[6 * F:]).max(initial=0.0))
        return float(max(np.abs(D[:, :3]).max(initial=0.0) / self.case.length_scale, rot))

    # ---- kinematics of the clamps and hinges -----------------------------------------------------
    def clamp_motion(self, t: float):
        """(positions, quaternions, nodal rates, nodal accelerations) of the clamped nodes at ``t``."""
        fixed = self.topology.fixed
        X0 = self.beam.X0[fixed]
        n = fixed.size
        if self.root_pitch is None:
            p = np.zeros((n, 4))
            p[:, 0] = 1.0
            return X0, p, np.zeros((n, 6)), np.zeros((n, 6))
        rp = self.root_pitch
        th = rp.angle(t) - self.pitch_offset
        rate, acc = rp.rate(t), rp.acceleration(t)
        q = quat_from_rotvec(np.array([0.0, th, 0.0]))
        r0 = X0 - self.beam.pitch_center
        if np.any(r0):
            from flexwing.structure.rotations import rotation_about

            r = r0 @ rotation_about([0.0, 1.0, 0.0], th).T
        else:
            r = r0
        w = np.array([0.0, rate, 0.0])
        al = np.array([0.0, acc, 0.0])
        x = self.beam.pitch_center + r
        v = np.concatenate((cross(w, r), np.broadcast_to(w, r.shape)), axis=-1)
        a = np.concatenate((cross(al, r) + cross(w, cross(w, r)), np.broadcast_to(al, r.shape)), axis=-1)
        return x, np.broadcast_to(q, (n, 4)).copy(), v, a

    def nodal_rates(self, state: BeamState, v: np.ndarray, vdot: np.ndarray, t: float):
        """Nodal velocities and accelerations (..., n_node, 6) of generalised rates (..., n_dof),
        the clamps' prescribed motion and the hinged nodes' ``omega_m x a phi_dot`` included."""
        topo = self.topology
        v_n = topo.expand(v, state.p)
        vd_n = topo.expand(vdot, state.p)
        if topo.hinges:
            a = topo.current_axes(state.p)
            rate = v[..., topo.hinge_dofs]
            vd_n[..., topo.hinge_slaves, 3:] += cross(v_n[..., topo.hinge_masters, 3:], a * rate[..., None])
        if self.root_pitch is not None:
            _, _, vc, ac = self.clamp_motion(t)
            v_n[..., topo.fixed, :] = vc
            vd_n[..., topo.fixed, :] = ac
        return v_n, vd_n

    # ---- forces ----------------------------------------------------------------------------------
    def internal(self, state: BeamState) -> np.ndarray:
        if not self.linear:
            return internal_forces(self.beam, state)
        u = np.concatenate((state.x - self.beam.X0, state.theta), axis=-1)
        u = u.reshape(u.shape[:-2] + (-1,))
        return (u @ self._K0.T).reshape(u.shape[:-1] + (-1, 6))

    def inertia(self, state: BeamState, v_n, vd_n) -> np.ndarray:
        """Nodal inertia forces minus gravity (..., n_node, 6) at nodal rates ``v_n, vd_n``."""
        if self.beam.consistent is not None:  # consistent elements (numpy only)
            from flexwing.structure.inertia import consistent_inertia_forces

            return consistent_inertia_forces(self.beam.consistent, state.p, self.g, v_n, vd_n)
        if compiled.kernels("structure") is not None:
            return inertia_forces(self.beam, state, self.g, v_n, vd_n)
        S, J = nodal_inertia(self.beam, state)
        w = v_n[..., 3:]
        acc = vd_n[..., :3] - self.g
        al = vd_n[..., 3:]
        F = self.beam.mass[:, None] * acc + cross(al, S) + cross(w, cross(w, S))
        M = cross(S, acc) + matvec(J, al) + cross(w, matvec(J, w))
        moved = weight_offset_moments(self.beam, state.p, self.g)  # the weight acts on beam.S
        if moved is not None:
            M = M + moved
        return np.concatenate((F, M), axis=-1)

    def aero_state(self, state: BeamState) -> BeamState:
        """The configuration the air sees.  With the linear structural model (small displacements)
        the loads act on the undeformed structure, whose sections turn only by the elastic twist
        (the component of the rotation vector along the span axis)."""
        if not self.linear:
            return state
        tau = np.einsum("...ni,ni->...n", state.theta, self._span_axis)
        p = quat_from_rotvec(tau[..., None] * self._span_axis)
        return BeamState(np.broadcast_to(self.beam.X0, state.x.shape), p)

    def evaluate(self, state: BeamState, v=None, vdot=None, X=None, Xdot=None, *, t: float = 0.0,
                 load_factor: float = 1.0, gust=None, damping: bool = True, diagnostics: bool = False):
        """(R (..., n_dof), R_X (..., n_X), extras).

        At rest (``v`` and ``vdot`` None) the lag states are steady (``X`` may override them) and
        ``extras["scale"]`` is the size of the forces (the static solver's convergence scale).
        ``gust`` overrides the flow's air-velocity increment (a function of position).  ``damping``:
        add ``C_s v``.  With ``diagnostics``, ``extras`` also holds the strip coefficients, angles and
        the load on the first clamp."""
        topo = self.topology
        lam = load_factor
        moving = v is not None or vdot is not None
        batch = state.x.shape[:-2]
        f_int = self.internal(state)
        if moving:
            zeros = None
            if v is None or vdot is None:
                zeros = np.zeros(batch + (self.n_dof,), dtype=np.result_type(state.x, v if v is not None else vdot))
            v = zeros if v is None else v
            vdot = zeros if vdot is None else vdot
            v_n, vd_n = self.nodal_rates(state, v, vdot, t)
            r_n = f_int + self.inertia(state, v_n, vd_n)
            if self.strips is not None and self.strips.apparent_mass:
                r_n = r_n + np.einsum("...nij,...nj->...ni", self.strips.apparent_mass_blocks(state), vd_n)
            if self.point_loads:
                r_n = r_n - external_forces(self.beam, state, gravity_scale=0.0)
            if self.dead_load is not None:
                r_n = r_n - self.dead_load
            thrust = self._thrust_loads(state)
            if thrust is not None:
                r_n = r_n - thrust
            applied = None
        else:
            applied = external_forces(self.beam, state, gravity_scale=lam if self.gravity_on else 0.0,
                                      load_scale=0.0, g=self.g)
            if self.point_loads:
                applied = applied + external_forces(self.beam, state, gravity_scale=0.0, load_scale=lam)
            thrust = self._thrust_loads(state)
            if thrust is not None:
                applied = applied + lam * thrust
            if self.steady_motion is not None:  # the inertia of a steady rotation, gravity apart
                v_n, vd_n = self._steady_rates(state)
                zero = np.zeros_like(vd_n)
                applied = applied - lam * (self.inertia(state, v_n, vd_n) - self.inertia(state, zero, zero))
        r_X = np.zeros(batch + (0,), dtype=f_int.dtype)
        coeffs = kin = None
        if self.strips is not None:
            air = gust if gust is not None else self.flow.increment(t)
            n_s = self.X_shape[1]
            ctrl = self.control_increments(t)
            if moving:
                f, dX, coeffs, kin = self.strips.evaluate(state, v_n[..., :3], v_n[..., 3:], X if n_s else None, gust=air,
                                                          controls=ctrl)
                r_n = r_n - f
            else:
                vs = self._steady_rates(state)[0] if self.steady_motion is not None else None
                f, dX, coeffs, kin = self.strips.evaluate(self.aero_state(state), None if vs is None else vs[..., :3],
                                                          None if vs is None else vs[..., 3:], X=X if n_s else None,
                                                          gust=air, controls=ctrl)
                f = lam * f if lam != 1.0 else f
                if self.dead_load is not None:  # the extra loads of the structure at rest: air, then dead
                    f = f + lam * self.dead_load
                applied = applied + f
            if n_s:
                if Xdot is None:
                    r_X = -dX.reshape(batch + (-1,))
                else:
                    r_X = (Xdot - dX).reshape(batch + (-1,))
        if not moving:
            if self.dead_load is not None and self.strips is None:
                applied = applied + lam * self.dead_load
            r_n = f_int - applied
        R = topo.reduce(r_n, state.p)
        if topo.hinges:
            k = np.array([h.stiffness for h in topo.hinges])
            R[..., topo.hinge_dofs] += k * state.phi
            if moving:
                c = np.array([h.damping for h in topo.hinges])
                R[..., topo.hinge_dofs] += c * v[..., topo.hinge_dofs]
        if damping and moving and self.damping is not None:
            R = R + np.einsum("ij,...j->...i", self.damping, v)
        extras = {}
        if not moving:
            extras["scale"] = float(max(np.linalg.norm(topo.reduce(applied, state.p).real),
                                        np.linalg.norm(topo.reduce(f_int, state.p).real))) if not batch else None
        if diagnostics:
            n_strip = self.X_shape[0]
            zero = np.zeros(n_strip)
            clamp = int(topo.fixed[0]) if topo.fixed.size else 0
            extras.update({
                "root_load": -np.asarray(r_n[..., clamp, :]).real,
                "cl": np.asarray(coeffs[0]).real if coeffs else zero,
                "cd": np.asarray(coeffs[1]).real if coeffs else zero,
                "cm": np.asarray(coeffs[2]).real if coeffs else zero,
                "alpha": np.asarray(kin.inp.alpha_34).real.reshape(batch + (-1,)) if kin is not None else zero,
            })
        return R, r_X, extras

    def static_residual(self, state: BeamState, lam: float = 1.0):
        """(R, force scale) at rest: what the static solver drives to zero (by one compiled call,
        :meth:`_fused_static_forces`, where it serves)."""
        forces = self._fused_static_forces(state, lam)
        if forces is None:
            R, _, extras = self.evaluate(state, load_factor=lam)
            return R, extras["scale"]
        f_int, applied = forces
        topo = self.topology
        R = topo.reduce(f_int - applied, state.p)
        scale = float(max(np.linalg.norm(topo.reduce(applied, state.p).real),
                          np.linalg.norm(topo.reduce(f_int, state.p).real)))
        return R, scale

    def steady_states(self, state: BeamState) -> np.ndarray:
        """Lag states (n_strip, n_s) at rest in ``state``."""
        if self.strips is None or self.X_shape[1] == 0:
            return np.zeros(self.X_shape)
        return self.strips.steady_states(state, self.control_increments())

    # ---- tangents and matrices ---------------------------------------------------------------------
    def static_jacobian(self, state: BeamState, lam: float = 1.0):
        """Exact tangent dR/dq at rest (complex step, coloured), sparse."""
        from flexwing.system.sparsity import coupled_structural_pattern, structural_pattern

        def fun(D):  # a batch of perturbations, one per colour
            return self.evaluate(self.perturbed(state, D), load_factor=lam)[0]

        if self.coupled_strips:  # the lifting line: every strip depends on every strip
            return cs_jacobian(fun, coupled_structural_pattern(self.topology, self.strips.elements), batched=True)
        pattern = structural_pattern(self.topology)
        fused = self._fused_static_tangent(state, lam, pattern)
        if fused is not None:
            return fused
        return cs_jacobian(fun, pattern, batched=True)

    def _fused_static(self, state: BeamState):
        """The compiled kernels of the fused evaluations at rest where they serve this residual in
        ``state``: :meth:`_fused_kernels`, strips with the static polar of a tabulated airfoil,
        without lifting line, tip loss, controls or gust, one strip per element in element order,
        and a real state; None elsewhere."""
        if np.iscomplexobj(state.x) or np.iscomplexobj(state.p) or state.x.ndim != 2:
            return None
        air = self.__dict__.get("_fused_air")  # whether the strips allow it (kept: they do not change)
        if air is None:
            strips = self.strips
            air = self._fused_air = not (strips is not None and (
                strips.lifting_line is not None or strips._factor is not None or self.controls is not None
                or type(strips.model).__name__ != "Steady" or strips.model.polar.analytic
                or self.flow.increment(0.0) is not None or np.any(np.diff(strips.elements) <= 0)))
        return self._fused_kernels() if air else None  # (the kernels' choice may change: asked each time)

    def _fused_static_forces(self, state: BeamState, lam: float):
        """(internal forces, applied loads) (n_node, 6) at rest by one compiled call
        (:func:`flexwing.system.kernels.static_forces`), bit for bit those of :meth:`evaluate`,
        where :meth:`_fused_static` serves; None elsewhere."""
        SK = self._fused_static(state)
        if SK is None:
            return None
        f_int, applied, _ = self._at_rest(SK, state, lam)
        return f_int, applied

    def _at_rest(self, SK, state: BeamState, lam: float, columns: tuple | None = None):
        """:func:`flexwing.system.kernels.at_rest`: the forces, or with ``columns`` = (indptr, rows)
        of the tangent's compressed columns its values."""
        from flexwing.numerics import H

        indptr, rows = columns if columns is not None else (np.zeros(0, np.int32),) * 2
        return SK.at_rest(np.ascontiguousarray(state.x, float), np.ascontiguousarray(state.p, float),
                          *self._rest_arguments(lam), columns is not None, H, indptr, rows)

    def _rest_arguments(self, lam: float) -> tuple:
        """The arguments the fused kernels at rest share after (x, p), at the load level ``lam``:
        the structure, the weight, the strips (their loads scaled by ``lam`` where it is not 1)
        and the dead point loads (scaled by ``lam``)."""
        return (*self._fused_beam_data(), *self._weight(lam), *self._fused_strip_data(), float(lam), lam != 1.0,
                *self._fused_loads(), float(lam), bool(self.point_loads and lam != 0.0))

    def _fused_loads(self) -> tuple:
        """The dead point loads of the fused kernels (node, force, moment; kept on the beam model)."""
        beam = self.beam
        loads = beam.__dict__.get("_fused_loads")
        if loads is None:
            loads = (np.ascontiguousarray(beam.load_node, np.int64),
                     np.ascontiguousarray(np.reshape(beam.load_force, (-1, 3)), float),
                     np.ascontiguousarray(np.reshape(beam.load_moment, (-1, 3)), float))
            object.__setattr__(beam, "_fused_loads", loads)
        return loads

    def fused_newton(self, state: BeamState, lam: float, options):
        """Newton at rest at the load level ``lam`` in one compiled call
        (:func:`flexwing.system.kernels.newton_at_rest`): the iterations of
        :func:`flexwing.solvers.newton.newton_iterations` with the fused residual and tangent,
        LAPACK's banded solve and the nodal update, the same states to the last bit. (state,
        converged, iterations, residual norm), or None where it does not serve: where the fused
        kernels do not, where the tangent is not banded, and on a machine where the compiled update
        does not give numpy's numbers (:func:`_update_agrees`, asked once)."""
        SK = self._fused_static(state)
        if SK is None or not _update_agrees():
            return None
        band = self._fused_band()
        if band is None:
            return None
        from flexwing.numerics import H
        from flexwing.solvers.newton import INCREMENT_TOL, MAX_STEP

        x, p = np.array(state.x, float), np.array(state.p, float)
        ok, it, norm = SK.newton_at_rest(
            x, p, *self._rest_arguments(lam), H, *band, bool(self.topology.is_chain), float(options.tolerance),
            int(options.max_iterations), float(self.case.length_scale), float(MAX_STEP), float(INCREMENT_TOL))
        return BeamState(x, p, state.phi), bool(ok), int(it), float(norm)

    def _fused_band(self):
        """(indptr, rows, place of each tangent value in LAPACK's column-major band storage, kl, ku,
        the quaternion product's table) of :func:`flexwing.system.kernels.newton_at_rest` (kept on
        the residual); None where the tangent is not banded (SuperLU's) or tridiagonal (gtsv's),
        the solvers :func:`flexwing.solvers.newton.sparse_solve` takes there."""
        got = self.__dict__.get("_fused_band_data")
        if got is None:
            from flexwing.solvers.newton import band_layout
            from flexwing.structure.rotations import _QUAT_MUL
            from flexwing.system.sparsity import structural_pattern

            pattern = structural_pattern(self.topology)
            _, row, indptr, _ = pattern.csc_layout
            band = band_layout(pattern.shape, indptr, row)
            got = ()
            if band is not None and not band[0] == band[1] == 1:
                kl, ku, at = band
                n, ld = pattern.shape[0], 2 * kl + ku + 1
                at = np.asarray(at, np.int64)
                column_major = (at % n) * ld + at // n  # (row r, column c) of the (ld, n) storage
                got = (indptr, row.astype(np.int32), column_major, int(kl), int(ku),
                       np.ascontiguousarray(_QUAT_MUL[0]))
            self._fused_band_data = got
        return got or None

    def _fused_static_tangent(self, state: BeamState, lam: float, pattern: ColouredPattern):
        """The coloured complex-step tangent at rest in one compiled call
        (:func:`flexwing.system.kernels.static_tangent`), bit for bit the same matrix, where
        :meth:`_fused_static` serves; None elsewhere."""
        SK = self._fused_static(state)
        if SK is None:
            return None
        import scipy.sparse as sp

        _, row, indptr, _ = pattern.csc_layout
        rows = row.astype(np.int32)
        _, _, values = self._at_rest(SK, state, lam, (indptr, rows))
        return sp.csc_matrix((values, rows, indptr), shape=pattern.shape)

    def perturbed_rows(self, states: BeamState, load_factor: float = 1.0) -> np.ndarray:
        """Im R / H (B, n_dof) at rest of a batch of complex-step states (directional derivatives):
        by :func:`flexwing.system.kernels.perturbed_rows` where it serves the residual (the
        structure in vacuo, :meth:`_fused_kernels`), bit for bit the rows of :meth:`evaluate`; by
        :meth:`evaluate` elsewhere."""
        from flexwing.numerics import H

        SK = self._fused_kernels() if self.strips is None else None
        if SK is None or states.x.ndim != 3 or not np.iscomplexobj(states.x) or not np.iscomplexobj(states.p):
            return self.evaluate(states, load_factor=load_factor)[0].imag / H
        from flexwing.structure.beam import element_frames

        f = element_frames(self.beam, states)
        free, _, n1, n2, _, _, _, L0, C, S0, mass = self._fused_beam_data()
        dt = np.complex128
        return SK.perturbed_rows(np.ascontiguousarray(states.x, dt), np.ascontiguousarray(states.p, dt),
                                 np.ascontiguousarray(f.Lambda_1, dt), np.ascontiguousarray(f.Lambda_m, dt),
                                 np.ascontiguousarray(f.psi, dt), free, n1, n2, L0, C, S0, mass,
                                 *self._weight(load_factor), H)

    def _fused_kernels(self):
        """The compiled kernels of :mod:`flexwing.system.kernels` where the fused evaluations at
        rest serve this residual's structure: internal forces, the weight of lumped bodies and dead
        point loads (whose tangent is zero) on a structure without hinges; None elsewhere (the
        numpy reference, the linear model, consistent inertia, follower and other loads)."""
        beam = self.beam
        if (self.linear or self.topology.hinges or beam.consistent is not None or self.thrust is not None
                or self.steady_motion is not None or self.dead_load is not None
                or (self.point_loads and np.any(beam.load_follower))):
            return None
        return compiled.kernels("system")

    def _weight(self, load_factor: float) -> tuple:
        """(g, on): the gravity the static residual applies at ``load_factor``, and whether any."""
        scale = load_factor if self.gravity_on else 0.0
        on = bool(scale != 0.0 and np.any(self.g))
        return (np.asarray(scale * self.g, float) if on else np.zeros(3)), on

    def _fused_beam_data(self) -> tuple:
        """The structure's arrays of the fused kernels (kept on the beam model): (free nodes, each
        node's place among them, element ends n1 and n2, for each node the elements that end at it
        (pointers and list, ascending: the order of the sums), element frames, lengths, stiffness,
        the weight's first moments, masses)."""
        beam, topo = self.beam, self.topology
        data = beam.__dict__.get("_fused_beam_data")
        if data is None:
            from flexwing.structure.beam import _inertia_arrays, _kernel_ends

            n1, n2, Eq, L0, C = _kernel_ends(beam)
            ends = np.concatenate((n1, n2))
            ids = np.concatenate((np.arange(n1.size), np.arange(n2.size)))
            elem = ids[np.lexsort((ids, ends))]  # by node, each node's elements ascending
            ptr = np.zeros(beam.n_node + 1, np.int64)
            np.cumsum(np.bincount(ends, minlength=beam.n_node), out=ptr[1:])
            index = np.full(beam.n_node, -1, np.int64)
            index[topo.free] = np.arange(topo.free.size)
            data = (np.ascontiguousarray(topo.free, np.int64), index, n1, n2, ptr, np.ascontiguousarray(elem, np.int64),
                    Eq, L0, C, np.ascontiguousarray(beam.S, float), _inertia_arrays(beam)[2])
            object.__setattr__(beam, "_fused_beam_data", data)
        return data

    def _fused_strip_data(self) -> tuple:
        """The strips' arrays of :func:`flexwing.system.kernels.static_tangent` (placeholders of
        the right types for a residual without strips), kept on the residual."""
        got = self.__dict__.get("_fused_strips")
        if got is None:
            from flexwing.aero import kernels as A

            strips = self.strips
            of = np.full(self.beam.n_elem, -1, np.int64)
            if strips is None:
                one = np.zeros(1)
                got = (of, one, one, one, one, one, one, 0.0, 0.0) + A.dummy_curve() + A.dummy_curve() + (np.zeros(8),)
            else:
                arrays = A._strip_arrays(strips)
                of[arrays["elem"]] = np.arange(arrays["elem"].size)
                lift, static, mc = A.steady_arrays(strips.model)
                got = (of, arrays["sign"], arrays["a34"], arrays["a_ac"], arrays["chord"], arrays["L0"],
                       np.ascontiguousarray(strips.b, float), float(strips.speed), float(strips.rho)) \
                    + tuple(lift) + tuple(static) + (mc,)
            self._fused_strips = got
        return got

    @property
    def coupled_strips(self) -> bool:
        """Whether the strips' loads are coupled (the lifting line): the tangents' patterns grow."""
        return self.strips is not None and self.strips.coupled

    def mass_matrix(self, state: BeamState) -> np.ndarray:
        """Mass matrix on the unknowns (dense): T^T M_n T of the nodal rigid-body blocks, or of the
        nodal mass matrix of consistent elements (:mod:`flexwing.structure.inertia`)."""
        if self.beam.consistent is not None:
            from flexwing.structure.inertia import consistent_mass_matrix

            Mn = consistent_mass_matrix(self.beam.consistent, state.p)
            if not self.topology.hinges:
                rows = (6 * self.topology.free[:, None] + np.arange(6)).reshape(-1)
                return Mn[np.ix_(rows, rows)]
            T = self.transformation(state)
            return T.T @ Mn @ T
        return self._on_unknowns(mass_matrix_blocks(self.beam, state), state)

    def added_mass_matrix(self, state: BeamState) -> np.ndarray:
        """The flat plate's apparent mass on the unknowns (zero without ``aero.apparent_mass``)."""
        if self.strips is None or not self.strips.apparent_mass:
            return np.zeros((self.n_dof, self.n_dof))
        return self._on_unknowns(self.strips.apparent_mass_blocks(state), state)

    def _on_unknowns(self, blocks: np.ndarray, state: BeamState) -> np.ndarray:
        """T^T blockdiag(blocks) T of nodal 6x6 blocks."""
        topo = self.topology
        if not topo.hinges:
            return block_diagonal(blocks[topo.free])
        T = self.transformation(state)
        Mn = block_diagonal(blocks)
        return T.T @ Mn @ T

    def transformation(self, state: BeamState) -> np.ndarray:
        """T (6 n_node, n_dof): nodal increments of unit increments of the unknowns."""
        eye = np.eye(self.n_dof)
        return self.topology.expand(eye, state.p).reshape(self.n_dof, -1).T


_AGREES: list = []  # the answer of _update_agrees, once per process


def _update_agrees() -> bool:
    """Whether the compiled update of Newton at rest (:func:`flexwing.system.kernels.quat_update`,
    and the norms by BLAS's dot) gives numpy's numbers to the last bit on this machine: it copies
    the order in which numpy's ``einsum`` and BLAS take their sums, so it is checked on
    three-dimensional increments of every kind (series and closed forms, both in one array, one
    node and several) and on norms of several lengths before it is used; asked once a process."""
    if not _AGREES:
        SK = compiled.kernels("system")
        ok = SK is not None
        if ok:
            from flexwing.structure.rotations import _QUAT_MUL

            rng = np.random.default_rng(20261218)
            table = np.ascontiguousarray(_QUAT_MUL[0])
            for n in (1, 2, 3, 7, 21, 64):
                for size in (1e-3, 0.3, 2.0, None):
                    D = rng.standard_normal((n, 6))
                    D[:, 3:] *= rng.choice([1e-3, 1.0], (n, 1)) if size is None else size
                    p = quat_from_rotvec(rng.standard_normal((n, 3)))
                    q = quat_mul(quat_from_rotvec(D[:, 3:]), p)
                    v = rng.standard_normal(6 * n)
                    got, norm = SK.update_probe(D, p, table, v)
                    ok &= np.array_equal(got, q / np.linalg.norm(q, axis=1)[:, None]) and norm == np.linalg.norm(v)
        _AGREES.append(bool(ok))
    return _AGREES[0]


def _nodal_jacobian(beam: BeamModel, forces, state: BeamState) -> np.ndarray:
    """Jacobian (6 n_node, 6 n_node) of nodal forces with respect to every node's increment."""
    from flexwing.system.sparsity import nodal_pattern

    def fun(D):
        f = forces(state.perturbed(D.reshape(D.shape[:-1] + (-1, 6))))
        return f.reshape(f.shape[:-2] + (-1,))

    return cs_jacobian(fun, nodal_pattern(beam.topology), batched=True)


def coloured(pattern) -> ColouredPattern:
    return ColouredPattern.from_pattern(pattern)
