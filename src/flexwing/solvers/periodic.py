"""Periodic orbits of an autonomous system by shooting: phase condition, Floquet multipliers,
bifurcation test functions, the start at a Hopf point, and their continuation.

The system is given by its flow over a time T (a :class:`FlowMap`): for a state x (n,), a
period T and a parameter lam,

    Phi(x, T, lam)   the state reached after T from x,
    M = dPhi/dx      (the monodromy matrix at a periodic orbit),  Phi_T = dPhi/dT,  Phi_lam = dPhi/dlam,
    f(x)             the vector field dx/dt at x (for the phase condition).

**Shooting.**  The unknowns u = (x, T) of an orbit solve (Keller 1977; Seydel 2010, ch. 7)

    Phi(x, T, lam) - x = 0                               n equations: periodicity
    <x - x_ref, f_ref> / ||f_ref|| = 0                   the phase condition

with ``<a, b> = sum w_i a_i b_i`` (the flow map's ``weights``) and (x_ref, f_ref) the start and
velocity of the previous orbit on the branch: of all the points of the new orbit its start is
the one on the hyperplane through x_ref normal to the old orbit's velocity.  Jacobian

    F_u = [[M - I, Phi_T], [(W f_ref)^T / ||f_ref||, 0]],   F_lam = [Phi_lam; 0]

**Floquet multipliers** mu_i: the eigenvalues of M at the orbit.  One of them (the trivial
one, along f) is 1 for an exact flow; it is removed by deflation, the eigenvalues of
(I - f c^T / c^T f) M with c = W f being 0 in its place and the other mu_i unchanged (for a
flow map that is itself a discretisation, M f = f only to the order of the scheme and the
trivial multiplier ``<f, M f> / <f, f>`` is reported as a check).  The orbit is stable when
every non-trivial |mu_i| < 1.  Test functions whose zeros, on a branch, are the bifurcations of
periodic orbits (Kuznetsov 2004, ch. 10.3):

    period doubling   psi_PD = 1 + min mu over the real mu < 0        (a real mu through -1)
    Neimark-Sacker    psi_NS = max |mu| - 1 over the complex mu      (a complex pair through the
                      unit circle: a torus is born)

(both continuous where it matters: a pair of real multipliers that meet and leave the real axis
inside the unit circle changes neither sign)

and a fold (cyclic saddle-node: a real mu through +1) is a fold of the continuation, where the
parameter component of the branch's tangent changes sign (:mod:`flexwing.solvers.continuation`).

**Hopf start.**  At a Hopf point lam_H the equilibrium x_e has a pair of eigenvalues +-i omega
with eigenvector phi; the orbits born there are x(t) ~ x_e + eps Re(phi e^(i omega t)), T ~ 2 pi/omega.
The branch starts at (x_e, 2 pi/omega, lam_H) with the tangent (Re phi, 0, 0), phi's phase chosen
so that Re phi and Im phi are orthogonal, and the phase condition <x - x_e, Im phi> = 0: the
first corrector finds the orbit of amplitude ds along Re phi at its own lam and T.  The Hopf
point is supercritical when the orbits bend towards the side of lam where the equilibrium is
unstable (then, with every other eigenvalue stable, they are stable), subcritical otherwise:
lam - lam_H ~ c A^2 with sign(c dsigma/dlam) > 0 for a supercritical one, sigma = Re of the
critical eigenvalue (the sign of the first Lyapunov coefficient is -sign(c dsigma/dlam)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, Callable, Protocol

import numpy as np
import scipy.linalg as sla

from flexwing.errors import InputError
from flexwing.solvers.continuation import Evaluation, EvaluationFailure, Point

PERIOD_DOUBLING = "period-doubling"
NEIMARK_SACKER = "neimark-sacker"
SUPERCRITICAL, SUBCRITICAL = "supercritical", "subcritical"

#: a non-trivial multiplier with |mu| above 1 + STABILITY_TOL makes the orbit unstable
STABILITY_TOL = 1e-7


@dataclass(frozen=True, eq=False)
class Flow:
    """The flow from x over T: end state, vector field at x and, when asked, the sensitivities.

    ``amplitude``: a size of the orbit in the problem's own measure (for stopping when the
    branch shrinks back to an equilibrium); ``summary``: anything else the problem reports."""

    end: np.ndarray
    rate: np.ndarray
    monodromy: np.ndarray | None = None
    d_period: np.ndarray | None = None
    d_parameter: np.ndarray | None = None
    amplitude: float = math.nan
    summary: Any = None


class FlowMap(Protocol):
    """An autonomous system's flow with its sensitivities (``weights``: scales, optional)."""

    size: int

    def flow(self, x: np.ndarray, T: float, lam: float, *, sensitivities: bool) -> Flow: ...


@dataclass(frozen=True, eq=False)
class Floquet:
    """Non-trivial Floquet multipliers (sorted by decreasing modulus) and the trivial one."""

    multipliers: np.ndarray
    trivial: complex

    @property
    def max_modulus(self) -> float:
        return float(np.max(np.abs(self.multipliers), initial=0.0))

    @property
    def stable(self) -> bool:
        return self.max_modulus < 1.0 + STABILITY_TOL

    @property
    def unstable_count(self) -> int:
        return int(np.count_nonzero(np.abs(self.multipliers) > 1.0 + STABILITY_TOL))

    def period_doubling(self) -> float:
        """1 + mu for the most negative real multiplier (1 without one): through 0 where a real
        multiplier crosses -1."""
        mu = self.multipliers
        real = np.abs(mu.imag) <= 1e-9 * np.maximum(np.abs(mu), 1.0)
        neg = mu.real[real & (mu.real < 0.0)]
        return float(1.0 + neg.min()) if neg.size else 1.0

    def neimark_sacker(self) -> float:
        """|mu| - 1 for the complex pair of largest modulus (-1 without one): through 0 where a
        complex pair crosses the unit circle (two real multipliers meeting inside it change the
        largest pair, not the sign)."""
        mu = self.multipliers
        pairs = mu[mu.imag > 1e-9 * np.maximum(np.abs(mu), 1.0)]
        return float(np.abs(pairs).max() - 1.0) if pairs.size else -1.0


def floquet(M: np.ndarray, f: np.ndarray, weights: np.ndarray | None = None) -> Floquet:
    """Floquet multipliers of the monodromy M with the trivial one (along f) deflated."""
    n = M.shape[0]
    w = np.ones(n) if weights is None else np.asarray(weights, float)
    ff = float(np.sum(w * f * f))
    if not ff > 0.0:  # no velocity (an equilibrium): nothing to deflate
        mu = sla.eigvals(M, check_finite=False)
        return Floquet(mu[np.argsort(-np.abs(mu), kind="stable")], complex(math.nan))
    c = w * f
    trivial = complex(float(c @ (M @ f)) / ff)
    P = M - np.outer(f, c @ M) / ff  # (I - f c^T / c^T f) M
    mu = sla.eigvals(P, check_finite=False)
    mu = np.delete(mu, int(np.argmin(np.abs(mu))))  # the deflated trivial multiplier (now 0)
    return Floquet(mu[np.argsort(-np.abs(mu), kind="stable")], trivial)


@dataclass(frozen=True, eq=False)
class OrbitData:
    """What a branch point knows of its orbit (``Point.data`` of a periodic-orbit branch)."""

    period: float
    rate: np.ndarray  # f at the orbit's start
    amplitude: float
    floquet: Floquet | None = None
    summary: Any = None

    @property
    def stable(self) -> bool | None:
        return None if self.floquet is None else self.floquet.stable


class PeriodicOrbits:
    """Periodic orbits of ``flow_map`` as a continuation problem: u = (x, T) (module docstring).

    ``reference``: (x_ref, f_ref) of the first phase condition.  ``period_weight``: weight of T
    in the inner product (default 1 / T_ref^2 with T_ref the first guess's period).  The branch
    stops (``stop``) when the orbit shrinks below ``min_amplitude`` (in the flow map's own
    measure: the branch has come back to an equilibrium, a Hopf point) or its period passes
    ``max_period`` (a homoclinic orbit is near)."""

    def __init__(self, flow_map: FlowMap, *, reference: tuple[np.ndarray, np.ndarray], period_weight: float,
                 min_amplitude: float = 0.0, max_period: float = math.inf):
        self.map = flow_map
        n = flow_map.size
        w = getattr(flow_map, "weights", None)
        self.w_x = np.ones(n) if w is None else np.asarray(w, float)
        if not (period_weight > 0 and math.isfinite(period_weight)):
            raise InputError("period_weight", f"must be > 0, got {period_weight}", value=period_weight)
        self.weights = np.concatenate((self.w_x, [period_weight]))
        self.min_amplitude = float(min_amplitude)
        self.max_period = float(max_period)
        self.x_ref, self.f_ref = (np.array(a, float) for a in reference)
        self.evaluations = 0
        self.jacobians = 0

    def _phase_row(self) -> np.ndarray:
        c = self.w_x * self.f_ref
        return c / math.sqrt(float(np.sum(c * self.f_ref)))

    def evaluate(self, u, lam, *, jacobian: bool) -> Evaluation:
        n = self.map.size
        x, T = u[:n], float(u[n])
        if not T > 0:
            raise EvaluationFailure(f"the period went to {T:.3g}")
        fl = self.map.flow(x, T, lam, sensitivities=jacobian)
        row = self._phase_row()
        F = np.concatenate((fl.end - x, [row @ (x - self.x_ref)]))
        self.evaluations += 1
        if not jacobian:
            return Evaluation(F, data=OrbitData(T, fl.rate, fl.amplitude, None, fl.summary))
        self.jacobians += 1
        F_u = np.zeros((n + 1, n + 1))
        F_u[:n, :n] = fl.monodromy
        F_u[np.arange(n), np.arange(n)] -= 1.0
        F_u[:n, n] = fl.d_period
        F_u[n, :n] = row
        F_lam = np.concatenate((fl.d_parameter, [0.0]))
        fq = floquet(fl.monodromy, fl.rate, self.w_x)
        return Evaluation(F, F_u, F_lam, OrbitData(T, fl.rate, fl.amplitude, fq, fl.summary))

    def anchor(self, point: Point, ev: Evaluation) -> Evaluation:
        """The phase condition now refers to this orbit: its start and velocity."""
        n = self.map.size
        rate = point.data.rate if point.data is not None else None
        if rate is None or not np.any(rate):
            return ev
        self.x_ref, self.f_ref = np.array(point.u[:n]), np.array(rate)
        F = ev.F.copy()
        F[n] = 0.0
        F_u = ev.F_u.copy()
        F_u[n, :n] = self._phase_row()
        return replace(ev, F=F, F_u=F_u)

    def tests(self, point: Point) -> dict[str, float]:
        fq = point.data.floquet if point.data is not None else None
        if fq is None:
            return {}
        return {PERIOD_DOUBLING: fq.period_doubling(), NEIMARK_SACKER: fq.neimark_sacker()}

    def stop(self, point: Point):
        d = point.data
        if d is None:
            return None
        if d.amplitude < self.min_amplitude:
            return "hopf", (f"the orbits shrink to the equilibrium at lam = {point.lam:.6g} "
                            f"(amplitude {d.amplitude:.3g}): the branch ends at a Hopf point")
        if d.period > self.max_period:
            return "period-unbounded", (f"the period grows past {self.max_period:.4g} at lam = {point.lam:.6g} "
                                        "(a homoclinic orbit is near)")
        return None


def hopf_start(x_e: np.ndarray, lam_h: float, omega: float, phi: np.ndarray, *, weights: np.ndarray | None = None,
               period_weight: float = 1.0) -> tuple[Point, tuple[np.ndarray, np.ndarray]]:
    """The start of the branch of orbits born at a Hopf point and its first phase reference.

    ``phi`` (n,) complex: eigenvector of the eigenvalue i ``omega`` (rad/s, > 0) of the
    linearisation about the equilibrium ``x_e`` at ``lam_h``, in the flow map's coordinates.
    Returns (start point, (x_ref, f_ref)); the start is not ``regular`` (the shooting equations
    are singular at the equilibrium), so the continuation evaluates its first Jacobian at the
    predictor."""
    phi = np.asarray(phi, complex)
    x_e = np.asarray(x_e, float)
    if phi.shape != x_e.shape:
        raise InputError("phi", f"needs the shape of the state {x_e.shape}, got {phi.shape}")
    if not (omega > 0 and math.isfinite(omega)):
        raise InputError("omega", f"must be > 0, got {omega}", value=omega)
    w = np.ones(x_e.size) if weights is None else np.asarray(weights, float)
    # phase of phi: Re phi and Im phi orthogonal, Re phi the longer (phi e^(i th) for the th
    # that makes <Re, Im> = 0: tan 2 th = 2 <a, b> / (<a, a> - <b, b>) with a - i b ... )
    a, b = phi.real, phi.imag
    aa, bb, ab = (float(np.sum(w * p * q)) for p, q in ((a, a), (b, b), (a, b)))
    th = 0.5 * math.atan2(-2.0 * ab, aa - bb)
    phi = phi * np.exp(1j * th)
    re, im = phi.real, phi.imag
    nre = math.sqrt(float(np.sum(w * re * re)))
    if not nre > 0:
        raise InputError("phi", "the eigenvector is zero")
    t = np.concatenate((re / nre, [0.0, 0.0]))
    norm = math.sqrt(float(np.sum(np.concatenate((w, [period_weight, 1.0])) * t * t)))
    start = Point(np.concatenate((x_e, [2.0 * math.pi / omega])), float(lam_h), t / norm, regular=False)
    return start, (x_e.copy(), -omega * im)


def hopf_kind(lam_h: float, lams, amplitudes, dsigma_dlam: float) -> tuple[str, float]:
    """(kind, c): lam - lam_H = c A^2 fitted to the first orbits of the branch (A their
    amplitudes), supercritical when c dsigma/dlam > 0 (module docstring)."""
    lams = np.asarray(lams, float)
    A2 = np.asarray(amplitudes, float) ** 2
    if lams.size == 0 or not np.all(np.isfinite(A2)) or not np.any(A2 > 0):
        return "unknown", math.nan
    if lams.size >= 2:  # lam - lam_H = c A^2 + d A^4
        c = float(np.linalg.lstsq(np.stack((A2, A2 * A2), axis=1), lams - lam_h, rcond=None)[0][0])
    else:
        c = float((lams[0] - lam_h) / A2[0])
    if c == 0.0 or not math.isfinite(c) or dsigma_dlam == 0.0:
        return "degenerate", c
    return (SUPERCRITICAL if c * dsigma_dlam > 0 else SUBCRITICAL), c


# ---- an ODE's flow with its variational equations (small systems, test fixtures) --------------
class ODEFlow:
    """The flow map of x' = f(x, lam) by scipy's DOP853 with the variational equations.

    ``f(x, lam)``, ``jacobian(x, lam)`` (n, n) and ``d_parameter(x, lam)`` (n,) (df/dlam);
    ``amplitude(t, X)``: the orbit's size from K samples X (K, n) over one period (default
    half the largest peak-to-peak excursion of a component)."""

    def __init__(self, f: Callable, jacobian: Callable, d_parameter: Callable, *, size: int,
                 weights: np.ndarray | None = None, rtol: float = 1e-12, atol: float = 1e-13,
                 amplitude: Callable | None = None, samples: int = 256):
        self.f, self.jac, self.f_lam = f, jacobian, d_parameter
        self.size = int(size)
        self.weights = None if weights is None else np.asarray(weights, float)
        self.rtol, self.atol = rtol, atol
        self.amplitude_of = amplitude or (lambda t, X: 0.5 * float(np.max(np.ptp(X, axis=0))))
        self.samples = samples

    def flow(self, x, T, lam, *, sensitivities: bool) -> Flow:
        from scipy.integrate import solve_ivp

        n = self.size
        x = np.asarray(x, float)
        if not sensitivities:
            sol = solve_ivp(lambda t, y: self.f(y, lam), (0.0, T), x, method="DOP853", rtol=self.rtol,
                            atol=self.atol, dense_output=True)
            end = sol.y[:, -1]
        else:
            def rhs(t, y):
                xs = y[:n]
                J = self.jac(xs, lam)
                Y = y[n:n + n * n].reshape(n, n)
                z = y[n + n * n:]
                return np.concatenate((self.f(xs, lam), (J @ Y).reshape(-1), J @ z + self.f_lam(xs, lam)))

            y0 = np.concatenate((x, np.eye(n).reshape(-1), np.zeros(n)))
            sol = solve_ivp(rhs, (0.0, T), y0, method="DOP853", rtol=self.rtol, atol=self.atol, dense_output=True)
            end = sol.y[:n, -1]
        if not sol.success:
            raise EvaluationFailure(f"the integration failed: {sol.message}")
        ts = np.linspace(0.0, T, self.samples, endpoint=False)
        X = sol.sol(ts)[:n].T
        amp = self.amplitude_of(ts, X)
        if not sensitivities:
            return Flow(end, self.f(x, lam), amplitude=amp, summary=X)
        yT = sol.y[:, -1]
        M = yT[n:n + n * n].reshape(n, n)
        return Flow(end, self.f(x, lam), M, self.f(end, lam), yT[n + n * n:], amplitude=amp, summary=X)
