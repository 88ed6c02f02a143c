"""The period map of the structure: N steps of the time integrator over a period, with its exact derivatives.

The orbit is a fixed point of the *discrete* map of the generalised-α scheme
(:mod:`flexwing.solvers.integrator`), N steps of h = T/N, so it is the very cycle that time
marching with that step settles on.  The scheme carries, besides the configuration q, the
velocities v and the lag states X, its pseudo-accelerations a and b: a fixed point must include
them.  The true accelerations vdot and Xdot are not part of the state: the equations of motion
hold at every step, so they are functions of (q, v, X) (found at the start as the integrator's
consistent start does).  Coordinates of a state (per free node i, per hinge j, per strip e; v
and a are the integrator's generalised rates, six per free node and one per hinge):

    u = [Gamma_i, theta_i, phi_j | v | a | X_e | b_e]

``Gamma_i`` the strains (stretch, shears) of the element that leads to node i from the clamps
(:mod:`flexwing.system.dynamics`), ``theta_i`` the rotation vector of the node relative to a base
state, p_i = exp(theta_i) p_base,i, and ``phi_j`` the hinge angles; positions are chained from the
clamps through the element chords L0 Lambda_m (Gamma + e2) (the integrator's own strain chart), so
the stiff axial and shear springs have their own coordinates and a Newton or predictor step along
the soft directions does not stretch them.

**Derivatives.**  One step from S_n solves R(z; S_n) = 0 for the increments of the unknowns
z = [Dx_i, psi_i, Dphi_j | X_(n+1)] (x_(n+1) = x_n + Dx, p_(n+1) = exp(psi) p_n,
phi_(n+1) = phi_n + Dphi).  With the recurrences of the scheme (integrator module docstring)

    a1 = (z/h - v_n - (1/2 - beta) h a_n) / (beta h),   v1 = v_n + h ((1 - gamma) a_n + gamma a1)
    vd1 = ((1 - alpha_m) a1 + alpha_m a_n - alpha_f vd_n) / (1 - alpha_f)
    b1 = ((X1 - X_n)/h - (1 - gamma) b_n) / gamma
    Xd1 = ((1 - alpha_m) b1 + alpha_m b_n - alpha_f Xd_n) / (1 - alpha_f)

and the partial derivatives of the residual at S_(n+1) — J_q (configuration: spatial spins of
the free nodes, hinge angles), J_v (structural damping C added), J_X by complex step with column
colouring, J_vd the mass matrix of the unknowns, J_Xd = I on the lag rows — a direction
(dS_n, dh, dlam) of the previous state, the step size and the parameter gives the direction of
S_(n+1) from

    A dz = -(J_q [dx_n; R(psi) dtheta_n; dphi_n] + J_v dv1^0 + J_vd dvd1^0 + J_Xd dXd1^0 + R_lam dlam)
    dtheta_(n+1) = R(psi) dtheta_n + J_l(psi) dpsi,   dx_(n+1) = dx_n + dDx,   dphi_(n+1) = dphi_n + dDphi

(the superscript 0: the recurrences without dz; A is the exact iteration matrix in increments,
one dense LU per step; R_lam by central differences of the step residual between the systems at
lam +- delta).  The step is the one the integrator took (its accepted states, whichever way it
evaluated its residual), and the coefficients are its own.  The monodromy matrix and the
derivatives with respect to T (dh = dT/N) and lam are propagated together, as the columns of one
matrix, through the N steps.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg as sla

from flexwing.errors import InputError
from flexwing.numerics import H, cs_jacobian
from flexwing.solvers.continuation import EvaluationFailure
from flexwing.solvers.integrator import GeneralisedAlpha, IntegratorOptions, StepFailure, StepState
from flexwing.solvers.periodic import Flow
from flexwing.structure.beam import BeamState, kinematics, mass_matrix_blocks
from flexwing.structure.rotations import J_l, quat_conj, quat_from_rotvec, quat_mul, quat_to_matrix, rotvec_from_quat
from flexwing.system.sparsity import stability_pattern

SPEED = "flight.speed"

#: a pass that starts within this distance (weighted norm) of the previous one takes Newton's
#: first guess at every step from the previous pass's states instead of the extrapolation
GUIDE_DISTANCE = 1e-3

#: the integrator's tolerance in a guided pass, relative to its own (see WingPeriodMap._pass)
GUIDED_TOLERANCE = 1e-3

#: scale of the lag states in the continuation norm (they are O(1) angles, lift coefficients and
#: separation points, four per strip: counted at a tenth, the structure's motion leads the norm)
LAG_STATE_SCALE = 10.0


@dataclass(frozen=True)
class PeriodMapOptions:
    """``steps``: integrator steps per period (h = T/steps, fixed along a branch).
    ``rho_inf``: the integrator's spectral radius at infinity (0.9, as ``simulate``).
    ``tolerance``: the integrator's Newton tolerance (tighter than for marching: the period map
    must be smooth well below the shooting tolerance).  ``parameter_step``: relative step of the
    central differences in the parameter."""

    steps: int = 48
    rho_inf: float = 0.9
    tolerance: float = 1e-9
    parameter_step: float = 1e-4

    def __post_init__(self):
        if self.steps < 8:
            raise InputError("steps", f"need at least 8 steps per period, got {self.steps}", value=self.steps)
        if not 0.0 <= self.rho_inf < 1.0:
            raise InputError("rho_inf", f"must be in [0, 1), got {self.rho_inf}", value=self.rho_inf)
        for name in ("tolerance", "parameter_step"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise InputError(name, f"must be > 0, got {v}", value=v)


def case_at(case, parameter: str, value: float):
    """``case`` with the continuation parameter set (the speed directly, other keys validated)."""
    if parameter == SPEED:
        return replace(case, flight=replace(case.flight, speed=float(value)))
    import warnings

    from flexwing.io.case_file import CaseWarning, set_case_value

    with warnings.catch_warnings():  # the values are the continuation's, not a user's typing
        warnings.simplefilter("ignore", CaseWarning)
        return set_case_value(case, parameter, float(value))


@dataclass(eq=False)
class WingSystem:
    """Everything at one parameter value: the case, its equilibrium and the integrator (the very
    set-up of :func:`flexwing.analysis.transient.simulate` at that speed)."""

    lam: float
    case: object
    speed: float
    beam: object
    dynamics: object  # flexwing.system.dynamics.Dynamics
    integ: GeneralisedAlpha
    equilibrium: BeamState
    X_eq: np.ndarray

    @property
    def residual(self):
        return self.dynamics.residual


class WingPeriodMap:
    """The period map in the coordinates u of the module docstring (a :class:`FlowMap`).

    ``case``: the structure, clamped (its speed is the parameter's value when ``parameter`` is the
    speed; otherwise ``parameter`` is any case key, as ``--set`` takes them, and the speed is the
    case's).  ``model``: aerodynamic model name (default the case's).  Gravity and the case's
    structural damping as in :func:`flexwing.analysis.transient.simulate`.
    """

    def __init__(self, case, *, parameter: str = SPEED, model: str | None = None,
                 options: PeriodMapOptions | None = None, gravity: bool = True, damping: bool = True):
        from flexwing.structure.mesh import build_beam

        if case.is_free:
            raise InputError("case", "limit cycles by continuation need a clamped structure (a free aircraft "
                             "flies away from any periodic orbit of its own)", hint="clamp the structure")
        self.case = case
        self.parameter = parameter
        self.model_name = model
        self.opt = options or PeriodMapOptions()
        self.gravity, self.damping = gravity, damping
        self._cache: OrderedDict[float, WingSystem] = OrderedDict()
        self.beam = build_beam(case)
        topo = self.topology = self.beam.topology
        self.F = topo.n_free_nodes
        self.nq = topo.n_dof
        self.hinged = bool(topo.hinges)
        self.base: WingSystem | None = None
        self.weights = None
        self.statistics = {"periods": 0, "linearised_periods": 0, "steps": 0, "step_failures": 0}

    # ---- systems --------------------------------------------------------------------------------
    def system(self, lam: float) -> WingSystem:
        lam = float(lam)
        got = self._cache.get(lam)
        if got is not None:
            self._cache.move_to_end(lam)
            return got
        from flexwing.analysis.transient import _prepare
        from flexwing.errors import ConvergenceError

        case = case_at(self.case, self.parameter, lam)
        U = float(case.flight.speed)
        if not (U > 0 and case.flight.density > 0):
            raise InputError(self.parameter, f"limit cycles need aerodynamics: speed {U:g} m/s, density "
                             f"{case.flight.density:g} kg/m^3 at {self.parameter} = {lam:g}", value=lam)
        opt = IntegratorOptions(rho_inf=self.opt.rho_inf, tolerance=self.opt.tolerance)
        try:
            run = _prepare(case, speed=U, dt=1.0, t_end=1.0, model=self.model_name, perturbation=None, gusts=None,
                           root_pitch=None, speed_ramp=None, initial=None, gravity=self.gravity,
                           aerodynamics=True, damping=self.damping, options=opt)
        except ConvergenceError as exc:
            raise EvaluationFailure(f"no static equilibrium at {self.parameter} = {lam:g}: {exc}") from None
        if run.beam.n_node != self.beam.n_node:
            raise InputError(self.parameter, "the continuation parameter must not change the mesh "
                             f"({run.beam.n_node} nodes at {lam:g}, {self.beam.n_node} at the start)", value=lam)
        dyn = run.system
        if dyn.X_shape[1] == 0:
            raise InputError("aero.model", "limit-cycle continuation needs an unsteady model with lag states "
                             "(wagner or riso)", value=run.model_name)
        if np.any(dyn._rooted):
            raise InputError("case", "limit cycles by continuation need every free node held through the "
                             "structure by a clamp")
        s0 = run.start
        ws = WingSystem(lam, run.case, U, run.beam, dyn, run.integ, BeamState(s0.x, s0.p, s0.phi), np.array(s0.X))
        self._cache[lam] = ws
        while len(self._cache) > 6:
            self._cache.popitem(last=False)
        return ws

    def set_base(self, lam: float) -> np.ndarray:
        """Take the equilibrium at ``lam`` as the base of the coordinates; returns its coordinates."""
        ws = self.system(lam)
        self.base = ws
        eq = ws.equilibrium
        zero = np.zeros(self.nq)
        X0 = np.zeros_like(ws.X_eq)
        self._base_state = StepState(0.0, eq.x, eq.p, zero, zero, zero, X0, X0, X0, None, eq.phi)
        self._R_base = quat_to_matrix(eq.p[self.topology.free])  # node frames of the base
        self.X_shape = ws.dynamics.X_shape
        self.nX = int(np.prod(self.X_shape))
        nq = self.nq
        self.size = 3 * nq + 2 * self.nX
        self.sl = {"q": slice(0, nq), "v": slice(nq, 2 * nq), "a": slice(2 * nq, 3 * nq),
                   "X": slice(3 * nq, 3 * nq + self.nX), "b": slice(3 * nq + self.nX, self.size)}
        res = ws.residual
        elements = res.strips.elements if res.strips is not None else np.zeros(0, int)
        self._colouring = stability_pattern(self.topology, elements, self.X_shape[1], coupled=res.coupled_strips)
        return self.equilibrium_coordinates(ws)

    def equilibrium_coordinates(self, ws: WingSystem) -> np.ndarray:
        z = np.zeros(self.nq)
        e = ws.equilibrium
        s = StepState(0.0, e.x, e.p, z, z, z, ws.X_eq, 0 * ws.X_eq, 0 * ws.X_eq, None, e.phi)
        return self.coordinates(s)

    def set_scales(self, span: float, omega: float) -> None:
        """Weights of the inner product: each coordinate over its natural scale (1 for the strains,
        rotations and hinge angles, the span for translations, the frequency omega for rates; the
        lag states at ``LAG_STATE_SCALE``)."""
        sc = np.ones(self.size)
        lin = np.ones((self.F, 6))
        lin[:, :3] = span
        lin = np.concatenate((lin.reshape(-1), np.ones(self.nq - 6 * self.F)))
        sc[self.sl["v"]] = lin * omega
        sc[self.sl["a"]] = lin * omega ** 2
        sc[self.sl["X"]] = LAG_STATE_SCALE
        sc[self.sl["b"]] = LAG_STATE_SCALE * omega
        self.weights = 1.0 / sc ** 2

    # ---- states and coordinates -------------------------------------------------------------------
    def _chart_unknowns(self, uq: np.ndarray) -> np.ndarray:
        """The integrator's chart coordinates y about the base (rotations in the base's node
        frames, hinge increments) of u's configuration part (complex-safe, batch axes allowed)."""
        F = self.F
        batch = uq.shape[:-1]
        Y = uq[..., : 6 * F].reshape(batch + (F, 6)).copy()
        Y[..., 3:] = np.einsum("nji,...nj->...ni", self._R_base, Y[..., 3:])  # spatial -> body
        out = [Y.reshape(batch + (-1,))]
        if self.hinged:
            out.append(uq[..., 6 * F:] - self._base_state.phi)
        return np.concatenate(out, axis=-1)

    def _configuration(self, uq: np.ndarray) -> BeamState:
        """The configuration of u's configuration part (complex-safe, leading batch axes allowed)."""
        dyn = self.base.dynamics
        state, _ = dyn.configuration(self._base_state, self._chart_unknowns(uq), 0.0, chart=True)
        return state

    def _chart_tangent(self, uq: np.ndarray) -> np.ndarray:
        """T = d[dx, spatial spin per free node, dphi per hinge] / d u_q, (n_dof, n_dof), by complex step."""
        n, F = self.nq, self.F
        free = self.topology.free
        st = self._configuration(uq[None, :] + (1j * H) * np.eye(n))
        dx = st.x[:, free].imag / H  # (n, F, 3)
        Jl = J_l(uq[: 6 * F].reshape(F, 6)[:, 3:])  # spatial spin = J_l(theta) dtheta
        out = np.zeros((n, n))
        nodes = out[: 6 * F].reshape(F, 6, n)
        nodes[:, :3] = np.transpose(dx, (1, 2, 0))
        cols = np.arange(6 * F).reshape(F, 6)[:, 3:]  # (F, 3)
        for i in range(F):
            nodes[i, 3:, cols[i]] = Jl[i].T
        if self.hinged:
            out[6 * F:, 6 * F:] = np.eye(n - 6 * F)
        return out

    def state(self, u: np.ndarray, ws: WingSystem) -> StepState:
        """The integrator's state at t = 0 for coordinates u, with vdot and Xdot from the equations."""
        sl = self.sl
        st = self._configuration(u[sl["q"]])
        x, p = np.array(st.x.real), np.array(st.p.real)
        phi = np.array(np.real(st.phi), float)
        state = BeamState(x, p, phi)
        v = np.array(u[sl["v"]])
        a = np.array(u[sl["a"]])
        X = u[sl["X"]].reshape(self.X_shape).copy()
        b = u[sl["b"]].reshape(self.X_shape).copy()
        vd, Xd = self._consistent(ws, state, v, X)
        chart = u[sl["q"]][: 6 * self.F].reshape(self.F, 6)[:, :3].copy()
        return StepState(0.0, x, p, v, vd, a, X, Xd, b, chart, phi)

    def _consistent(self, ws: WingSystem, state: BeamState, v, X):
        """(vdot, Xdot) that satisfy the equations of motion at (state, v, X)."""
        dyn = ws.dynamics
        r_s, r_X, _ = dyn.evaluate(0.0, state, v, np.zeros(self.nq), X, np.zeros_like(X), False)
        if dyn.damping is not None:
            r_s = r_s + dyn.damping @ v
        return -self._mass_solve(self._mass(ws, state), r_s), -r_X.reshape(X.shape)

    def _mass(self, ws: WingSystem, state: BeamState) -> np.ndarray:
        """d r_s / d vdot: the mass blocks of the free nodes (F, 6, 6), apparent mass included, or
        with hinges the mass matrix of the unknowns (n_dof, n_dof)."""
        res = ws.residual
        if self.hinged:
            return res.mass_matrix(state) + res.added_mass_matrix(state)
        blocks = mass_matrix_blocks(ws.beam, state)
        if res.strips is not None and res.strips.apparent_mass:
            blocks = blocks + res.strips.apparent_mass_blocks(state)
        return blocks[self.topology.free]

    def _mass_solve(self, M: np.ndarray, r: np.ndarray) -> np.ndarray:
        """M^-1 r for r (n_dof,) or (n_dof, k)."""
        if M.ndim == 2:
            return np.linalg.solve(M, r)
        k = r.shape[1:]
        R = r.reshape((self.F, 6) + k)
        if not k:
            R = R[..., None]
        out = np.linalg.solve(M, R)
        return out.reshape(r.shape)

    def _mass_apply(self, M: np.ndarray, r: np.ndarray) -> np.ndarray:
        """M r for r (n_dof, k)."""
        if M.ndim == 2:
            return M @ r
        return np.matmul(M, r.reshape(self.F, 6, -1)).reshape(r.shape)

    def coordinates(self, s: StepState) -> np.ndarray:
        topo = self.topology
        free = topo.free
        pb = self._base_state.p
        G = kinematics(self.beam, BeamState(s.x, s.p, s.phi)).Gamma[self.base.dynamics._parent]
        th = rotvec_from_quat(quat_mul(s.p[free], quat_conj(pb[free])))
        q = [np.concatenate((G, th), axis=1).reshape(-1)]
        if self.hinged:
            q.append(np.asarray(s.phi, float))
        return np.concatenate(q + [s.v, s.a, s.X.reshape(-1), s.b.reshape(-1)])

    # ---- the flow ----------------------------------------------------------------------------------
    def flow(self, u, T, lam, *, sensitivities: bool) -> Flow:
        if self.base is None:
            raise InputError("base", "call set_base(lam) first")
        ws = self.system(lam)
        N = self.opt.steps
        h = T / N
        u = np.asarray(u, float)
        guide = self._guide(u, T, lam)
        states = self._pass(ws, u, h, guide)
        if guide is None:
            # Newton from the scheme's extrapolation stops within its tolerance of each step's
            # solution, from a neighbouring pass much closer: the pass again, from itself, makes
            # the map the same function of (u, T, lam) whichever way a pass starts
            states = self._pass(ws, u, h, states.__getitem__)
        self._last = (u, T, states)
        end = self.coordinates(states[-1])
        u1, um = self.coordinates(states[1]), self.coordinates(states[-2])
        rate = (u1 - um) / (2.0 * h)
        summary = self.summary(ws, states[:-1], T)
        amp = max(math.radians(summary["amplitude_twist_deg"]), summary["amplitude_flap"] / self.case.length_scale)
        if not sensitivities:
            return Flow(end, rate, amplitude=amp, summary=summary)
        D = self._linearised(ws, states, h, u)
        self.statistics["linearised_periods"] += 1
        n = self.size
        return Flow(end, rate, D[:, :n], D[:, n], D[:, n + 1], amplitude=amp, summary=summary)

    def _pass(self, ws: WingSystem, u: np.ndarray, h: float, guide) -> list[StepState]:
        """The states of one pass over the period from u (Newton guided by ``guide(n)`` if given),
        each step started with the iteration matrix of the same phase of the last pass."""
        N = self.opt.steps
        integ = ws.integ
        # guided, Newton starts within about 1e-8 of each step's solution and converges at a rate
        # of about 1e-3 with the same phase's matrix: a far tighter tolerance costs an iteration at
        # most, and keeps the map smooth well below the corrector's tolerance.  (The integrator
        # counts the chart's strains like translations over the span; their error reaches the
        # loads multiplied by the axial stiffness, and the period map amplifies it.)
        tol = self.opt.tolerance if guide is None else GUIDED_TOLERANCE * self.opt.tolerance
        if integ.opt.tolerance != tol:
            integ.opt = replace(integ.opt, tolerance=tol)
        s = self.state(u, ws)
        states = [s]
        tangents = getattr(self, "_tangents", None)
        if tangents is None or len(tangents) != N:
            tangents = self._tangents = [None] * N
        for n in range(N):
            if tangents[n] is not None and integ.tangent is not tangents[n]:
                integ.use_tangent(tangents[n], h)  # the matrix of this phase in the last pass
            s = self._step(ws, s, h, None if guide is None else guide(n + 1))
            tangents[n] = integ.tangent
            states.append(s)
        self.statistics["periods"] += 1
        self.statistics["steps"] += N
        return states

    def _guide(self, u: np.ndarray, T: float, lam: float):
        """The previous pass's states (a function of the step index) when it started within
        ``GUIDE_DISTANCE`` of this one, to take Newton's first guess at every step from; or None."""
        last = getattr(self, "_last", None)
        if self.weights is None or last is None or len(last[2]) != self.opt.steps + 1:
            return None
        u0, T0, states = last
        du = u - u0
        size = math.sqrt(float(np.sum(self.weights * du * du))) + 2.0 * math.pi * abs(T - T0) / T
        return states.__getitem__ if size < GUIDE_DISTANCE else None

    def _step(self, ws: WingSystem, s: StepState, h: float, target: StepState | None = None) -> StepState:
        integ = ws.integ
        with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
            for attempt in range(2):
                try:
                    if target is not None and attempt == 0:
                        s1, _, _ = integ.try_step_from(s, h, integ.unknowns_towards(s, target))
                    else:
                        s1, _, _ = integ.try_step(s, h)
                    return replace(s1, t=0.0)  # autonomous: every step from t = 0
                except StepFailure as exc:
                    self.statistics["step_failures"] += 1
                    integ.tangent = None  # a fresh iteration matrix, once
                    last = exc
        raise EvaluationFailure(f"a time step of the period failed ({last.reason}, residual {last.residual:.3g})")

    # ---- derivatives ------------------------------------------------------------------------------
    def _partials(self, ws: WingSystem, s: StepState):
        """(J_q, J_v, J_X) sparse: the residual's derivatives at s (module docstring)."""
        dyn, res = ws.dynamics, ws.residual
        nq = self.nq
        st = s.beam_state

        def fun(D):
            k = D.shape[0]
            state = res.perturbed(st, D[:, :nq])
            v = s.v + D[:, nq:2 * nq]
            X = s.X + D[:, 2 * nq:].reshape((k,) + self.X_shape)
            vd = np.repeat(s.vdot[None], k, axis=0)
            Xd = np.repeat(s.Xdot[None], k, axis=0)
            r_s, r_X, _ = dyn.evaluate(s.t, state, v, vd, X, Xd)
            return np.concatenate((r_s, r_X), axis=-1)

        J = cs_jacobian(fun, self._colouring, batched=True).tocsr()
        return J[:, :nq], J[:, nq:2 * nq], J[:, 2 * nq:]

    @staticmethod
    def _parameter_derivative(plus: WingSystem, minus: WingSystem, s: StepState, z, h, dlam):
        """d R / d lam of the step residual at fixed (z, S_n), central differences."""
        rp, _ = plus.integ.residual(s, z, h, node=True)
        rm, _ = minus.integ.residual(s, z, h, node=True)
        return (rp - rm) / (2.0 * dlam)

    @staticmethod
    def _lift_parameter_derivative(plus: WingSystem, minus: WingSystem, s: StepState, dlam):
        """d [r_s + C v; r_X] / d lam at the state s (for the consistent start)."""
        out = []
        for ws in (plus, minus):
            r_s, r_X, _ = ws.dynamics.evaluate(s.t, s.beam_state, s.v, s.vdot, s.X, s.Xdot)
            if ws.dynamics.damping is not None:
                r_s = r_s + ws.dynamics.damping @ s.v
            out.append(np.concatenate((r_s, r_X)))
        return (out[0] - out[1]) / (2.0 * dlam)

    def _increments(self, s: StepState, s1: StepState) -> np.ndarray:
        """z of the step from s to s1: [Dx, psi per free node | Dphi per hinge] (n_dof,)."""
        free = self.topology.free
        z = np.concatenate((s1.x[free] - s.x[free], rotvec_from_quat(quat_mul(s1.p[free], quat_conj(s.p[free])))),
                           axis=1).reshape(-1)
        return np.concatenate((z, np.asarray(s1.phi, float) - np.asarray(s.phi, float)))

    def _linearised(self, ws: WingSystem, states: list[StepState], h: float, u0: np.ndarray) -> np.ndarray:
        """d u_N / d [u_0, T, lam], (size, size + 2): the columns are directions of the start,
        then of T (dh = dT/N) and of lam, propagated through the steps (module docstring)."""
        o = ws.integ.opt
        be, ga, am, af = o.beta, o.gamma, o.alpha_m, o.alpha_f
        F, nX, nq = self.F, self.nX, self.nq
        nf6 = 6 * F
        N = len(states) - 1
        n = self.size
        k = n + 2
        iT, iL = n, n + 1  # the columns of T and lam
        C = ws.dynamics.damping
        C_lr = _low_rank(C)  # modal damping over a few modes: C = L R^T, cheap to apply
        dlam = self.opt.parameter_step * max(abs(ws.lam), 1.0)
        plus, minus = self.system(ws.lam + dlam), self.system(ws.lam - dlam)
        self.system(ws.lam)  # keep the main system the most recent in the cache
        sl = self.sl
        E = np.eye(n, k)
        T0 = self._chart_tangent(u0[sl["q"]])
        Q = T0 @ E[sl["q"]]  # (n_dof, k): [dx, spatial spin] per free node, dphi per hinge
        V, Aa = E[sl["v"]].copy(), E[sl["a"]].copy()
        Xs, Bb = E[sl["X"]].copy(), E[sl["b"]].copy()
        # consistent vdot, Xdot at the start: J_q dq + (J_v + C) dv + J_vd dvd + J_X dX + J_Xd dXd + R_lam dl = 0
        s0 = states[0]
        Jq, Jv, JX = self._partials(ws, s0)
        r = Jq @ Q + Jv @ V + JX @ Xs
        if C is not None:
            r[:nq] += C @ V
        r[:, iL] += self._lift_parameter_derivative(plus, minus, s0, dlam)
        Vd = -self._mass_solve(self._mass(ws, s0.beam_state), r[:nq])
        Xd = -r[nq:]
        c1, c2 = -1.0 / (be * h), -(0.5 - be) / be
        c_v, c_vd = ga / (be * h), (1 - am) / ((1 - af) * be * h * h)
        c_Xd, c_a, c_b = (1 - am) / ((1 - af) * ga * h), 1.0 / (be * h * h), 1.0 / (ga * h)
        dh = 1.0 / N  # of the T column
        rows = np.arange(nf6).reshape(F, 6)
        blk_r = np.repeat(rows, 6, axis=1).reshape(F, 6, 6)
        blk_c = np.tile(rows, (1, 6)).reshape(F, 6, 6)
        lag = np.arange(nq, nq + nX)
        for step in range(N):
            s, s1 = states[step], states[step + 1]
            zf = self._increments(s, s1)
            psi = zf[:nf6].reshape(F, 6)[:, 3:]
            Rpsi = quat_to_matrix(quat_from_rotvec(psi))
            Jl = J_l(psi)
            a1, an = s1.a, s.a
            Xn, X1 = s.X.reshape(-1), s1.X.reshape(-1)
            # ---- the recurrences without dz (superscript 0); dh only in the T column
            da0 = c1 * V + c2 * Aa
            da0[:, iT] += dh * ((-zf / h ** 2 - (0.5 - be) * an) / (be * h) - a1 / h)
            dv0 = V + (1 - ga) * h * Aa + ga * h * da0
            dv0[:, iT] += dh * ((1 - ga) * an + ga * a1)
            dvd0 = ((1 - am) * da0 + am * Aa - af * Vd) / (1 - af)
            db0 = (-Xs / h - (1 - ga) * Bb) / ga
            db0[:, iT] -= dh * (X1 - Xn) / (ga * h * h)
            dXd0 = ((1 - am) * db0 + am * Bb - af * Xd) / (1 - af)
            # ---- partial derivatives at S_(n+1) and the iteration matrix A in [Dx, psi, Dphi | X1]
            Jq, Jv, JX = self._partials(ws, s1)
            M1 = self._mass(ws, s1.beam_state)
            Jv_d = Jv.toarray()
            if C is not None:
                Jv_d[:nq] += C
            Aq = Jq.toarray()
            Jq_n = Aq[:, :nf6].reshape(-1, F, 6)  # the spin columns of each node times J_l(psi)
            Jq_n[:, :, 3:] = np.matmul(Jq_n[:, :, 3:].transpose(1, 0, 2), Jl).transpose(1, 0, 2)
            Aq[:, :nf6] = Jq_n.reshape(-1, nf6)
            Aq += c_v * Jv_d
            if M1.ndim == 2:
                Aq[:nq] += c_vd * M1
            else:
                Aq[blk_r, blk_c] += c_vd * M1
            AX = JX.toarray()
            AX[lag, np.arange(nX)] += c_Xd
            A = np.concatenate((Aq, AX), axis=1)
            # ---- right-hand side and the step's increments dz = [dDx, dpsi, dDphi | dX1]
            Qp = Q.copy()
            Qn = Qp[:nf6].reshape(F, 6, k)
            Qn[:, 3:] = np.matmul(Rpsi, Qn[:, 3:])
            rhs = Jq @ Qp + Jv @ dv0
            if C is not None:
                rhs[:nq] += C @ dv0 if C_lr is None else C_lr[0] @ (C_lr[1].T @ dv0)
            rhs[:nq] += self._mass_apply(M1, dvd0)
            rhs[nq:] += dXd0
            rhs[:, iL] += self._parameter_derivative(plus, minus, s, np.concatenate((zf, X1)), h, dlam)
            dz = sla.lu_solve(sla.lu_factor(A, check_finite=False), -rhs, overwrite_b=True, check_finite=False)
            ddq, dX1 = dz[:nq], dz[nq:]
            # ---- the new state's directions
            Q = Qp + ddq
            Qr = Q[:nf6].reshape(F, 6, k)
            Qr[:, 3:] += np.matmul(Jl - np.eye(3), ddq[:nf6].reshape(F, 6, k)[:, 3:])
            Aa = da0 + c_a * ddq
            V = dv0 + c_v * ddq
            Vd = dvd0 + c_vd * ddq
            Bb = db0 + c_b * dX1
            Xd = dXd0 + c_Xd * dX1
            Xs = dX1
        # ---- back to coordinates at the end
        uN = self.coordinates(states[-1])
        TN = self._chart_tangent(uN[sl["q"]])
        duq = sla.solve(TN, Q, check_finite=False)
        return np.concatenate((duq, V, Aa, Xs, Bb), axis=0)

    # ---- what an orbit looks like -------------------------------------------------------------------
    def amplitude_of_shape(self, du: np.ndarray) -> float:
        """The size of a small deviation du by its tip: the largest tip rotation component (rad)."""
        Y = du[self.sl["q"]][: 6 * self.F].reshape(self.F, 6)
        row = int(np.flatnonzero(self.topology.free == self.beam.tip_node)[0]) if self.beam.tip_node in \
            self.topology.free else self.F - 1
        return float(max(abs(Y[row, 3:]).max(), 1e-300))  # rotations at the tip dominate the shapes

    def summary(self, ws: WingSystem, states: list[StepState], T: float) -> dict:
        """Amplitudes (half peak-to-peak, trigonometric interpolation of the N samples) of the tip
        flap displacement (m) and twist (deg), mean flap, the least separation f'' (Risø)."""
        from flexwing.results.history import section_twists

        beam = ws.beam
        tip = beam.tip_node
        tip_z = np.array([s.x[tip, 2] - beam.X0[tip, 2] for s in states])
        P = np.array([s.p[tip] for s in states])
        tw = np.rad2deg(section_twists(beam.node_frames[tip:tip + 1], P[:, None, :])[:, 0])
        out = {"amplitude_flap": _half_range(tip_z), "amplitude_twist_deg": _half_range(tw),
               "mean_flap": float(tip_z.mean()), "mean_twist_deg": float(tw.mean()), "frequency_hz": 1.0 / T,
               "period": T}
        if self.X_shape[1] == 4:
            out["min_separation"] = float(min(s.X[:, 3].min() for s in states))
        return out


def _low_rank(C: np.ndarray | None):
    """(L, R) with C = L R^T when the symmetric C has rank below a quarter of its size, else None."""
    if C is None:
        return None
    w, V = np.linalg.eigh(0.5 * (C + C.T))
    keep = np.abs(w) > 1e-12 * max(np.abs(w).max(), 1e-300)
    if 4 * np.count_nonzero(keep) > C.shape[0] or np.abs(C - C.T).max() > 1e-12 * np.abs(C).max():
        return None
    return V[:, keep] * w[keep], V[:, keep]


def _half_range(y: np.ndarray, refine: int = 16) -> float:
    """(max - min)/2 of a periodic signal from N samples, by trigonometric interpolation."""
    y = np.asarray(y, float)
    N = y.size
    Y = np.fft.rfft(y)
    fine = np.fft.irfft(Y, n=refine * N) * refine
    return 0.5 * float(fine.max() - fine.min())
