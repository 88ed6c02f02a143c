"""Generalised-α time integration on the rotation group, monolithic with first-order lag states.

The wing is a second-order system on G = (R^3 x SO(3))^n (nodal positions and rotations) and the
aerodynamic lag states X are first order.  One step from t_n to t_{n+1} = t_n + h follows the
Lie-group generalised-α scheme of Arnold & Brüls (2007) and Brüls & Cardona (2010), written with
spatial (right-trivialised) velocities, the convention of :meth:`BeamState.updated`:

    Lambda_{n+1} = exp(hat(h Dq)) Lambda_n,   x_{n+1} = x_n + h Dq        (per node)
    Dq      = v_n + (1/2 - beta) h a_n + beta h a_{n+1}
    v_{n+1} = v_n + (1 - gamma) h a_n + gamma h a_{n+1}
    (1 - alpha_m) a_{n+1} + alpha_m a_n = (1 - alpha_f) vdot_{n+1} + alpha_f vdot_n

with ``v = [velocity, spatial angular velocity]``, ``vdot`` its true time derivative and ``a`` the
pseudo-acceleration of the α-method.  The equations of motion hold exactly at t_{n+1} (not at
α-averaged points).  The lag states use the same recurrence as the velocities, which is the
α-method for first-order systems:

    X_{n+1} = X_n + h [(1 - gamma) b_n + gamma b_{n+1}]
    (1 - alpha_m) b_{n+1} + alpha_m b_n = (1 - alpha_f) Xdot_{n+1} + alpha_f Xdot_n

Parameters from the spectral radius at infinity rho_inf (Chung & Hulbert 1993):
alpha_m = (2 rho - 1)/(rho + 1), alpha_f = rho/(rho + 1), gamma = 1/2 + alpha_f - alpha_m,
beta = (gamma + 1/2)^2 / 4.  Second order for any rho_inf in [0, 1].  rho_inf = 1 has no
numerical dissipation but leaves the method's parasitic root on the unit circle, where the stiff
axial and shear modes of a nearly inextensible beam grow nonlinearly; use rho_inf < 1 (0.95
conserves the energy of the low modes to 4e-4 over 100 periods).  For a lag state with
h lambda -> -inf the spectral radius tends to rho_inf (1/3 at rho_inf = 0): docs/time-marching.md.

The unknowns of a step are z = [y, X_{n+1}], y coordinates of the configuration at t_{n+1}
(see :class:`GeneralisedAlpha`).  The residual is an analytic function of z (the exponential map
included), so its Jacobian — the iteration matrix, tangent operator of the exponential map
included — is taken exactly by complex step with column colouring.  Newton reuses the factorised
iteration matrix across steps (modified Newton) and refreshes it when convergence slows; a step
that fails is split in two halves, recursively (``max_cutbacks`` levels), so results stay on the
fixed grid.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, replace
from typing import Any, Protocol

import numpy as np

from flexwing.numerics import H, ColouredPattern, block_diagonal, cs_jacobian
from flexwing.solvers.modified_newton import (CONVERGED, CUT, NAN_CORRECTION, NAN_RESIDUAL, NEW_TANGENT,
                                              decision)
from flexwing.structure.beam import BeamState


@dataclass(frozen=True)
class IntegratorOptions:
    """Time integration and Newton options.

    ``rho_inf``: spectral radius at infinite step (1 = no numerical dissipation, unstable for a
    stiff nonlinear beam; keep it below 1).  ``tolerance``: Newton stops when the weighted
    correction (translations over the span, rotations in rad, lag states times their weight) or
    the error it leaves is below it.  ``refresh_after``: iterations with a reused tangent after
    which it is recomputed if more than two further iterations would be needed (it is also
    recomputed when an iteration stalls); ``reuse_tangent=False`` recomputes it at every
    iteration (full Newton).  ``max_cutbacks``: levels of halving of a failing step.
    """

    rho_inf: float = 0.9
    tolerance: float = 1e-8
    max_iterations: int = 12
    refresh_after: int = 4
    max_cutbacks: int = 6
    reuse_tangent: bool = True

    def __post_init__(self):
        from flexwing.errors import InputError, is_number, whole_number

        if not (is_number(self.rho_inf) and 0.0 <= self.rho_inf <= 1.0):
            raise InputError("rho_inf", f"must be a number in [0, 1], got {self.rho_inf!r}", value=self.rho_inf)
        if not (is_number(self.tolerance) and math.isfinite(self.tolerance) and self.tolerance > 0):
            raise InputError("tolerance", f"must be a finite number > 0, got {self.tolerance!r}", value=self.tolerance)
        for name, least in (("max_iterations", 1), ("refresh_after", 1), ("max_cutbacks", 0)):
            whole_number(getattr(self, name), name, least)

    @property
    def alpha_m(self) -> float:
        r = self.rho_inf
        return (2 * r - 1) / (r + 1)

    @property
    def alpha_f(self) -> float:
        r = self.rho_inf
        return r / (r + 1)

    @property
    def gamma(self) -> float:
        return 0.5 + self.alpha_f - self.alpha_m

    @property
    def beta(self) -> float:
        return 0.25 * (self.gamma + 0.5) ** 2


@dataclass(frozen=True, eq=False)
class StepState:
    """Everything the scheme carries from one step to the next: the configuration (every node,
    and the hinge angles) and the rates of the unknowns."""

    t: float
    x: np.ndarray  # (n_node, 3) positions
    p: np.ndarray  # (n_node, 4) rotation quaternions relative to the reference
    v: np.ndarray  # (n_dof,) generalised velocities [velocity, spatial angular velocity] per free node, hinge rates
    vdot: np.ndarray  # (n_dof,) true accelerations
    a: np.ndarray  # (n_dof,) pseudo-accelerations of the α-method
    X: np.ndarray  # (n_strip, n_s) lag states
    Xdot: np.ndarray  # (n_strip, n_s)
    b: np.ndarray  # (n_strip, n_s) pseudo-derivatives of the lag states
    chart: np.ndarray | None = None  # the chart's own memory of the configuration (beam: element strains)
    phi: np.ndarray = None  # (n_hinge,) hinge angles

    FIELDS = ("x", "p", "phi", "v", "vdot", "a", "X", "Xdot", "b")

    def __post_init__(self):
        if self.phi is None:
            object.__setattr__(self, "phi", np.zeros(0))

    @property
    def beam_state(self) -> BeamState:
        return BeamState(self.x, self.p, self.phi)

    def arrays(self) -> dict[str, np.ndarray]:
        out = {k: getattr(self, k) for k in self.FIELDS}
        out["t"] = np.array(self.t)
        if self.chart is not None:
            out["chart"] = self.chart
        return out

    @staticmethod
    def from_arrays(d) -> "StepState":
        return StepState(t=float(d["t"]), chart=np.array(d["chart"]) if "chart" in d else None,
                         **{k: np.array(d[k]) for k in StepState.FIELDS if k in d})


class DynamicSystem(Protocol):
    """What the integrator needs of a model (see :class:`flexwing.system.dynamics.Dynamics`)."""

    n_free: int  # unknowns of the configuration
    X_shape: tuple[int, int]
    pattern: ColouredPattern  # sparsity of [r_s; r_X] w.r.t. [h Dq, X]
    damping: np.ndarray | None  # (n_free, n_free) linear viscous damping on the generalised velocities
    weights: np.ndarray  # (n_free + n_X,) scale of each unknown for the convergence test

    def configuration(self, s: "StepState", y, t1: float, *, chart: bool = True):
        """(BeamState at t1, h Dq) from the step's unknowns y (strain chart, or nodal increments)."""

    def chart_coordinates(self, s: "StepState", dq) -> np.ndarray:
        """The chart's y of the increments ``dq``."""

    def chart_memory(self, y) -> np.ndarray:
        """What the chart keeps of an accepted configuration."""

    def to_body(self, s: "StepState", r) -> np.ndarray:
        """Residual rows in the chart's frames."""

    def jacobian_to_body(self, s: "StepState", J) -> np.ndarray:
        """The same for the rows of a matrix."""

    def clamp_state(self, t: float):
        """(positions, quaternions) of the clamped nodes at t."""

    def evaluate(self, t, state: BeamState, v, vdot, X, Xdot, diagnostics: bool = False):
        """(r_s (n_free,), r_X (n_X,), diagnostics or None), without the linear damping."""


class StepFailure(Exception):
    """A step did not converge even after all cut-backs."""

    def __init__(self, t: float, h: float, residual: float, reason: str):
        self.t, self.h, self.residual, self.reason = t, h, residual, reason
        super().__init__(f"t = {t:.6g} s, step {h:.3g} s: {reason} (residual {residual:.3e})")


@dataclass
class Statistics:
    steps: int = 0
    substeps: int = 0
    iterations: int = 0
    tangents: int = 0
    cutbacks: int = 0

    def arrays(self) -> dict:
        return {k: np.array(getattr(self, k)) for k in ("steps", "substeps", "iterations", "tangents", "cutbacks")}


class _Tangent:
    """A factorised (dense) iteration matrix, the step size it belongs to and the chart's Jacobian T."""

    def __init__(self, J: np.ndarray, h: float, T: np.ndarray | None = None):
        self.J = J
        self.h = h
        self.T = T
        import scipy.linalg as sla

        self._lu = sla.lu_factor(J, check_finite=False)
        lu, piv = self._lu
        self._lapack = None
        getrs, = sla.get_lapack_funcs(("getrs",), (lu,))

        def solve(r):
            # LAPACK's getrs on the factors, as scipy.linalg.lu_solve calls it (the same solution
            # to the last bit) without that wrapper's checks, a fifth of a small step's time
            r = np.asarray(r)
            if r.dtype != lu.dtype or r.shape[:1] != lu.shape[:1] or not r.size:
                return sla.lu_solve(self._lu, r, check_finite=False)
            x, info = getrs(lu, piv, r, trans=0, overwrite_b=False)
            if info != 0:
                raise ValueError(f"illegal value in argument {-info} of getrs")
            return x

        self.solve = solve

    def lapack_factors(self):
        """(LU column-major, pivots 1-based int32): the factors as LAPACK's getrs takes them, for
        compiled code that solves with them (made when first asked)."""
        if self._lapack is None:
            lu, piv = self._lu
            self._lapack = (np.asfortranarray(lu), (piv + 1).astype(np.int32))
        return self._lapack


class GeneralisedAlpha:
    """The step, Newton and cut-back logic over a :class:`DynamicSystem`.

    Newton's unknowns are z = [y, X_{n+1}]: y the system's chart of the configuration at t_{n+1}
    (for the beam, the rotation increments and the element strains, :mod:`flexwing.system.dynamics`),
    chosen so that the stiff directions of the problem do not turn with the configuration; a reused
    iteration matrix then stays good over many steps.  The iteration matrix is J_node T with J_node
    the (coloured, complex-step) Jacobian in the increments h Dq and T = d(h Dq)/dy.
    """

    def __init__(self, system: DynamicSystem, options: IntegratorOptions | None = None):
        self.sys = system
        self.opt = options or IntegratorOptions()
        self.nf = system.n_free
        self.nX = int(np.prod(system.X_shape)) if system.X_shape[1] else 0
        self.n = self.nf + self.nX
        self.tangent: _Tangent | None = None
        self.stale = False  # the tangent was computed at another step
        self.stats = Statistics()

    # ---- kinematic relations of the scheme (complex-safe; z may carry leading batch axes) -------
    def _unpack(self, s: StepState, z: np.ndarray, h: float, t1: float, node: bool = False):
        o = self.opt
        be, ga, am, af = o.beta, o.gamma, o.alpha_m, o.alpha_f
        batch = z.shape[:-1]
        state, dq = self.sys.configuration(s, z[..., : self.nf], t1, chart=not node)
        a1 = (dq / h - s.v - (0.5 - be) * h * s.a) / (be * h)
        v1 = s.v + h * ((1.0 - ga) * s.a + ga * a1)
        vd1 = ((1.0 - am) * a1 + am * s.a - af * s.vdot) / (1.0 - af)
        X1 = z[..., self.nf:].reshape(batch + s.X.shape)
        b1 = ((X1 - s.X) / h - (1.0 - ga) * s.b) / ga
        Xd1 = ((1.0 - am) * b1 + am * s.b - af * s.Xdot) / (1.0 - af)
        return state, v1, vd1, a1, X1, Xd1, b1

    def _fused(self, s: StepState, z: np.ndarray, h: float, forces: bool = True):
        """The system's fused compiled step (residual, state parts, diagnostics), or None; without
        ``forces`` the state parts only."""
        fused = getattr(self.sys, "fused_step", None)
        if fused is None:
            return None
        return fused(s, z, h, self._scheme()[0], forces)

    def residual(self, s: StepState, z: np.ndarray, h: float, diagnostics: bool = False, node: bool = False):
        if not node:
            out = self._fused(s, z, h)
            if out is not None:
                return out[0], out[2]
        t1 = s.t + h
        state, v1, vd1, _, X1, Xd1, _ = self._unpack(s, z, h, t1, node)
        r_s, r_X, diag = self.sys.evaluate(t1, state, v1, vd1, X1, Xd1, diagnostics)
        C = self.sys.damping
        if C is not None:
            r_s = r_s + np.einsum("ij,...j->...i", C, v1)
        if not node:  # force and moment rows in the chart's frames
            r_s = self.sys.to_body(s, r_s)
        return np.concatenate((r_s, r_X), axis=-1), diag

    def _jacobian(self, s: StepState, z: np.ndarray, h: float) -> _Tangent:
        t1 = s.t + h
        y = z[: self.nf]
        _, dq = self.sys.configuration(s, y, t1)
        D = (1j * H) * np.eye(self.nf)
        T = (self.sys.configuration(s, y + D, t1)[1].reshape(self.nf, -1).imag / H).T
        zq = np.concatenate((dq.reshape(-1).real, z[self.nf:]))
        J = cs_jacobian(lambda D: self.residual(s, zq + D, h, node=True)[0], self.sys.pattern, batched=True)
        J = J.toarray()
        C = self.sys.damping
        if C is not None:
            o = self.opt
            Cs = C * (o.gamma / (o.beta * h))  # d v_{n+1} / d(h Dq) = gamma / (beta h)
            J[:, : self.nf][: self.nf] += Cs
        J[:, : self.nf] = J[:, : self.nf] @ T
        J = self.sys.jacobian_to_body(s, J)
        self.stats.tangents += 1
        return _Tangent(J, h, T)

    def predictor(self, s: StepState, h: float) -> np.ndarray:
        """z with a_{n+1} = a_n and b_{n+1} = b_n, in the chart's coordinates (for the beam the
        predicted rotations with the element strains of t_n)."""
        dq = h * s.v + 0.5 * h * h * s.a
        y = self.sys.chart_coordinates(s, dq)
        X1 = s.X + h * s.b
        return np.concatenate((y, X1.reshape(-1)))

    def _norm(self, dz: np.ndarray) -> float:
        """Size of a correction in increments (translations over the length, rotations, states)."""
        if self.tangent is not None and self.tangent.T is not None:
            dz = np.concatenate((self.tangent.T @ dz[: self.nf], dz[self.nf:]))
        return float(np.max(np.abs(dz) * self.sys.weights, initial=0.0))

    # ---- one step --------------------------------------------------------------------------
    def unknowns_towards(self, s: StepState, target: StepState) -> np.ndarray:
        """Newton's unknowns z of the step from ``s`` that reach the configuration and lag states
        of ``target``: a predictor taken from a neighbouring trajectory (the previous pass over a
        periodic orbit) instead of the extrapolation of :meth:`predictor`."""
        from flexwing.structure.rotations import quat_conj, quat_mul, rotvec_from_quat

        free = self.sys.topology.free
        dq = np.concatenate((target.x[free] - s.x[free],
                             rotvec_from_quat(quat_mul(target.p[free], quat_conj(s.p[free])))), axis=1).reshape(-1)
        dq = np.concatenate((dq, np.asarray(target.phi, float) - np.asarray(s.phi, float)))
        # the chart's coordinates of those increments, with the target's own element strains
        memory = target.chart
        if memory is None:
            memory = self.sys.chart_memory(self.sys.chart_coordinates(target, np.zeros_like(dq)))
        y = self.sys.chart_coordinates(replace(s, chart=memory), dq)
        return np.concatenate((y, target.X.reshape(-1)))

    def use_tangent(self, tangent: "_Tangent", h: float) -> None:
        """Take an iteration matrix that this integrator (or one of the same system at a nearby
        parameter) computed at another step for the next step of size ``h`` (a pass over a
        periodic orbit reuses the matrix of the same phase of the previous pass).  It counts as
        stale: an iteration that stalls refreshes it."""
        if tangent.h != h:
            tangent = copy.copy(tangent)
            tangent.h = h
        self.tangent, self.stale = tangent, True

    def try_step(self, s: StepState, h: float):
        """Newton on one step. Returns (StepState, diagnostics, iterations) or raises StepFailure."""
        return self.try_step_from(s, h, self.predictor(s, h))

    def try_step_from(self, s: StepState, h: float, z: np.ndarray):
        """Newton on one step from the unknowns ``z`` (:meth:`predictor` or :meth:`unknowns_towards`);
        when to stop, refresh the tangent or cut the step: :func:`flexwing.solvers.modified_newton.decision`."""
        o = self.opt
        if self.tangent is None or self.tangent.h != h or not o.reuse_tangent:
            self.tangent = self._jacobian(s, z, h)
            self.stale = False
        fresh = not self.stale
        e_prev = -1.0  # none yet
        norm_r = np.inf
        tries = 0
        it = 0
        compiled = self._compiled_iterations(s, z, h)
        while compiled is not None and it < o.max_iterations:  # the whole loop in one compiled call
            what, z, it, norm_r, done, diag, parts = compiled(z, self.tangent, it, tries, e_prev, fresh)
            self.stats.iterations += done
            if what == CONVERGED:
                self.stats.substeps += 1
                return self._accept(s, z, h, parts), diag, it
            if what == NAN_RESIDUAL:
                raise StepFailure(s.t, h, norm_r, "NaN or Inf in the residual")
            if what == NAN_CORRECTION:
                raise StepFailure(s.t, h, norm_r, "NaN or Inf in the Newton correction")
            if what != NEW_TANGENT:  # cut the step, or the iteration limit
                break
            self.tangent = self._jacobian(s, z, h)
            fresh, tries, e_prev = True, 0, -1.0
        while compiled is None and it < o.max_iterations:
            it += 1
            r, diag = self.residual(s, z, h, diagnostics=True)
            norm_r = float(np.linalg.norm(r))
            if not np.isfinite(norm_r):
                raise StepFailure(s.t, h, norm_r, "NaN or Inf in the residual")
            dz = -self.tangent.solve(r)
            e = self._norm(dz)
            if not np.isfinite(e):
                raise StepFailure(s.t, h, norm_r, "NaN or Inf in the Newton correction")
            z = z + dz
            self.stats.iterations += 1
            tries += 1
            what = decision(e, e_prev, tries, fresh, o.tolerance, o.refresh_after)
            if what == CONVERGED:
                self.stats.substeps += 1
                return self._accepted(s, z, h, diag) + (it,)
            e_prev = e
            if not o.reuse_tangent:
                self.tangent = self._jacobian(s, z, h)
            elif what == CUT:
                break
            elif what == NEW_TANGENT:
                self.tangent = self._jacobian(s, z, h)
                fresh, tries, e_prev = True, 0, -1.0
        raise StepFailure(s.t, h, norm_r, f"Newton did not converge in {o.max_iterations} iterations")

    def _compiled_iterations(self, s: StepState, z: np.ndarray, h: float):
        """The system's compiled loop of Newton's iterations of this step (``fused_iterations``), or
        None: where it has none, or this integrator evaluates another residual, or recomputes the
        tangent at every iteration."""
        o = self.opt
        if (not o.reuse_tangent or self.tangent.T is None or type(self).residual is not GeneralisedAlpha.residual
                or type(self)._accepted is not GeneralisedAlpha._accepted):
            return None
        fused = getattr(self.sys, "fused_iterations", None)
        if fused is None:
            return None
        coef, control = self._scheme()
        return fused(s, z, h, coef, control, self.sys.weights)

    def _scheme(self):
        """(beta, gamma, alpha_m, alpha_f) and (tolerance, most iterations, refresh after) of the
        options, as the compiled kernels take them (made once per options)."""
        o = self.opt
        got = self.__dict__.get("_scheme_of")
        if got is None or got[0] is not o:
            got = self._scheme_of = (o, np.array([o.beta, o.gamma, o.alpha_m, o.alpha_f]),
                                     np.array([o.tolerance, float(o.max_iterations), float(o.refresh_after)]))
        return got[1], got[2]

    def _accepted(self, s: StepState, z: np.ndarray, h: float, diag):
        """(StepState at t_{n+1}, its diagnostics) of the converged unknowns ``z``: those of the
        last residual evaluation, of the iterate the final correction started from."""
        return self._accept(s, z, h), diag

    def _accept(self, s: StepState, z: np.ndarray, h: float, parts=None) -> StepState:
        """The state at t_{n+1} of the converged unknowns ``z``; ``parts``: its configuration and
        rates (x, p, v1, vd1, a1, X1, Xd1, b1) where the compiled loop gave them."""
        if parts is None:
            out = self._fused(s, z, h, forces=False)  # the configuration and rates of z (its forces are not needed)
            parts = None if out is None else out[1]
        if parts is not None:
            x, p, v1, vd1, a1, X1, Xd1, b1 = parts
            phi = np.array(s.phi, float)
        else:
            state, v1, vd1, a1, X1, Xd1, b1 = self._unpack(s, z, h, s.t + h)
            x, p, phi = state.x, state.p, np.array(state.phi, float)
        p = p / np.linalg.norm(p, axis=1)[:, None]
        self.stale = True
        memory = self.sys.chart_memory(z[: self.nf])
        return StepState(s.t + h, x, p, v1, vd1, a1, X1, Xd1, b1, memory, phi)

    def advance(self, s: StepState, h: float, t_target: float | None = None, _depth: int = 0):
        """One nominal step of size h (split into halves as needed). Returns (state, diag, iterations)."""
        try:
            out = self.try_step(s, h)
        except StepFailure as exc:
            if _depth >= self.opt.max_cutbacks:
                raise
            self.stats.cutbacks += 1
            self.tangent = None  # the halves need their own iteration matrix
            mid, _, it1 = self.advance(s, 0.5 * h, _depth=_depth + 1)
            end, diag, it2 = self.advance(mid, 0.5 * h, _depth=_depth + 1)
            out = (end, diag, it1 + it2)
            del exc
        if _depth == 0:
            self.stats.steps += 1
            if t_target is not None:  # keep the nominal grid exact (no accumulated round-off in t)
                out = (replace(out[0], t=float(t_target)), out[1], out[2])
        return out

    # ---- start -----------------------------------------------------------------------------
    def initial_state(self, t0: float, state: BeamState, v: np.ndarray, X: np.ndarray, mass) -> StepState:
        """Consistent start: vdot_0 from the equations of motion, Xdot_0 from the lag equations.

        ``mass`` is the mass matrix of the unknowns at ``state``, or (n_free_nodes, 6, 6) nodal blocks
        when it is block diagonal: the residual is linear in vdot with that matrix, so
        vdot_0 = -M^-1 r(vdot = 0).
        """
        xc, pc = self.sys.clamp_state(t0)
        fixed = self.sys.topology.fixed
        x = np.array(state.x, float)
        p = np.array(state.p, float)
        x[fixed], p[fixed] = xc, pc
        phi = np.array(state.phi, float)
        v = np.array(v, float)
        X = np.array(X, float)
        vd = np.zeros_like(v)
        r_s, r_X, _ = self.sys.evaluate(t0, BeamState(x, p, phi), v, vd, X, np.zeros_like(X), False)
        C = self.sys.damping
        if C is not None:
            r_s = r_s + C @ v
        try:
            if mass.ndim == 3:
                vd = -np.linalg.solve(mass, r_s.reshape(-1, 6)[..., None])[..., 0].reshape(-1)
            else:
                vd = -np.linalg.solve(mass, r_s)
        except np.linalg.LinAlgError:  # nodes without mass: their rates are algebraic, start them at rest
            M = block_diagonal(mass) if mass.ndim == 3 else mass
            vd = -np.linalg.lstsq(M, r_s, rcond=1e-12)[0]
        Xd = -r_X.reshape(X.shape)
        return StepState(float(t0), x, p, v, vd, vd.copy(), X, Xd, Xd.copy(), None, phi)

    # ---- checkpoints (bit-identical resume) ---------------------------------------------
    def cache_arrays(self) -> dict[str, Any]:
        out = {"stale": np.array(self.stale)}
        out.update({"stat_" + k: v for k, v in self.stats.arrays().items()})
        if self.tangent is not None:
            out["tangent_h"] = np.array(self.tangent.h)
            if self.tangent.T is not None:
                out["tangent_T"] = self.tangent.T
            out["tangent_dense"] = self.tangent.J
        return out

    def restore_cache(self, d) -> None:
        self.stale = bool(d["stale"])
        self.stats = Statistics(**{k: int(d["stat_" + k]) for k in ("steps", "substeps", "iterations", "tangents", "cutbacks")})
        self.tangent = None
        if "tangent_h" in d:
            self.tangent = _Tangent(np.array(d["tangent_dense"]), float(d["tangent_h"]),
                                    np.array(d["tangent_T"]) if "tangent_T" in d else None)
