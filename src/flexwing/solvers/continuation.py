"""Pseudo-arclength continuation of F(u, lam) = 0 for any problem (Keller 1977).

Symbols:

- ``u`` (n,) the unknowns, ``lam`` the parameter, ``F(u, lam)`` (n,) the residual, ``F_u``
  (n, n) and ``F_lam`` (n,) its derivatives;
- ``W`` the weights of the inner product ``<a, b> = sum_i w_i a_i b_i + w_lam a_lam b_lam``
  (the problem's scales: ``problem.weights`` and ``ContinuationOptions.lam_weight``); every
  norm below is ``||a|| = <a, a>^(1/2)``;
- ``t = (t_u, t_lam)`` the unit tangent of the branch, ``ds`` the arclength step.

Predictor:  ``(u, lam)^0 = (u_k, lam_k) + ds t_k``.  Corrector, Newton on the bordered system

    [ F_u        F_lam       ] [ du   ]     [ F(u, lam)                   ]
    [ (W t_u)^T  w_lam t_lam ] [ dlam ] = - [ <t_k, (u, lam) - (u, lam)^0> ]

(the new point lies on the hyperplane through the predictor normal to t_k); with ``chord`` the
matrix of the last point is kept (one factorisation per step) and improved by Broyden's
rank-one updates of its inverse (Broyden 1965; Kelley 1995, ch. 7), and it is rebuilt at the
iterate only when the iteration stalls; otherwise it is rebuilt at every iteration.  It stops
when the correction, or the error it leaves for a linearly converging iteration,
rate/(1 - rate) times it, is below ``tolerance``.
Tangent at the new point: ``[F_u F_lam; (W t_k)^T] t = [0; 1]``, ``t <- t / ||t||``, so that
``<t_k, t> > 0`` (the branch keeps its direction through folds).

Special points between two consecutive points (Allgower & Georg 1990, ch. 8; Kuznetsov 2004,
ch. 10):

- **fold** (limit point in lam): ``t_lam`` changes sign;
- **branch point**: the sign of ``det [F_u F_lam; (W t)^T]`` changes while ``t_lam`` does not
  (reported, not followed: the determinant is ``<t, c>`` with ``c`` the cofactor vector, which
  passes through zero only where ``[F_u F_lam]`` loses rank);
- the zero of any test function of the problem (``problem.tests(point)``: e.g. a Floquet
  multiplier through -1).

Each is refined, when asked, by the Illinois (modified regula falsi) method on the arclength
from the first of the two points: a corrector from that point's predictor with the trial step,
the test function at the result.  Step control: the step grows by ``grow`` after a corrector
that needed fewer than ``target_iterations`` iterations, shrinks by ``shrink`` after one that
needed more, and is halved and retried when the corrector fails or the tangent turns by more
than ``max_angle_deg``; below ``min_step`` the branch ends (``solver-failure``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any, Callable, Protocol

import numpy as np
import scipy.linalg as sla

from flexwing.errors import InputError

FOLD = "fold"
BRANCH_POINT = "branch-point"

#: end reasons of a branch that the continuation itself gives (a problem adds its own)
ENDS = ("max-points", "parameter-bound", "solver-failure")


@dataclass(frozen=True)
class ContinuationOptions:
    """Step control, corrector and refinement options (see the module docstring).

    ``step``, ``min_step``, ``max_step``: arclength steps in the problem's weighted norm.
    ``tolerance``: of the corrector, on the weighted correction.  ``bounds``: the parameter
    interval; the branch ends at the first point outside it.  ``refine_tolerance``: a special
    point is refined until its arclength bracket is below this fraction of the step it lies in.
    ``stop_at``: kinds of special points that end the branch there.  ``chord``: the corrector
    keeps the matrix of the last point, improved by Broyden's updates (``broyden``) and
    recomputed at the iterate after two iterations that shrink the correction by less than half.
    """

    step: float = 0.01
    min_step: float = 1e-6
    max_step: float = 0.1
    max_points: int = 100
    tolerance: float = 1e-9
    max_iterations: int = 10
    target_iterations: int = 4
    grow: float = 1.5
    shrink: float = 0.5
    max_angle_deg: float = 25.0
    chord: bool = False
    broyden: bool = True
    refine: bool = True
    refine_tolerance: float = 1e-6
    max_refine: int = 25
    bounds: tuple[float, float] = (-math.inf, math.inf)
    lam_weight: float = 1.0
    stop_at: tuple[str, ...] = ()

    def __post_init__(self):
        for name in ("step", "min_step", "max_step", "tolerance", "lam_weight", "refine_tolerance"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise InputError(name, f"must be a finite number > 0, got {v!r}", value=v)
        if not self.min_step <= self.step <= self.max_step:
            raise InputError("step", f"must lie in [min_step, max_step] = [{self.min_step:g}, {self.max_step:g}], "
                             f"got {self.step:g}", value=self.step)
        for name in ("max_points", "max_iterations", "target_iterations"):
            if getattr(self, name) < 1:
                raise InputError(name, f"must be >= 1, got {getattr(self, name)}", value=getattr(self, name))
        if not (self.grow >= 1.0 and 0.0 < self.shrink < 1.0):
            raise InputError("grow", "need grow >= 1 and 0 < shrink < 1", value=(self.grow, self.shrink))
        lo, hi = self.bounds
        if not lo < hi:
            raise InputError("bounds", f"need lower < upper, got {self.bounds}", value=self.bounds)


@dataclass(frozen=True, eq=False)
class Evaluation:
    """A problem's residual at (u, lam); with the Jacobian when asked; ``data``: its own extras."""

    F: np.ndarray
    F_u: np.ndarray | None = None
    F_lam: np.ndarray | None = None
    data: Any = None


@dataclass(frozen=True, eq=False)
class Point:
    """A solution on the branch with its unit tangent (n + 1,) and what the problem said of it."""

    u: np.ndarray
    lam: float
    tangent: np.ndarray
    step: float = 0.0  # arclength from the point before
    iterations: int = 0
    data: Any = None
    tests: dict = field(default_factory=dict)
    special: str | None = None  # the kind, for a refined special point
    det_sign: float = 0.0
    regular: bool = True  # False for a start where the equations are singular (a Hopf point)
    next_step: float = 0.0  # the step the continuation takes from this point (for a resume)


@dataclass(frozen=True, eq=False)
class SpecialPoint:
    kind: str
    point: Point
    index: int  # its index in Branch.points
    refined: bool


@dataclass(frozen=True, eq=False)
class Branch:
    """The points in order (special points included), the special points, and why it ended."""

    points: tuple[Point, ...]
    special: tuple[SpecialPoint, ...]
    end: str
    message: str

    @property
    def parameter(self) -> np.ndarray:
        return np.array([p.lam for p in self.points])


class ContinuationProblem(Protocol):
    """What :func:`follow` needs of a problem; the attributes after ``evaluate`` are optional.

    ``weights`` (n,): of the inner product (default ones).  ``anchor(point, evaluation)``: the
    point becomes the reference of the equations (e.g. a phase condition) before the branch
    steps on from it; returns the point's evaluation in the re-anchored equations.
    ``tests(point)``: test functions {name: value} whose sign changes mark special points.
    ``stop(point)``: (kind, message) to end the branch at that point, or None.
    """

    def evaluate(self, u: np.ndarray, lam: float, *, jacobian: bool) -> Evaluation: ...


class EvaluationFailure(Exception):
    """Raised by a problem whose residual cannot be evaluated there (the corrector then fails and
    the step is cut); the continuation raises it itself for NaN, Inf or a singular matrix."""

    def __init__(self, message: str):
        super().__init__(message)
        self.message = message


class _Bordered:
    """The factorised bordered matrix [F_u F_lam; (W t)^T] and the sign of its determinant."""

    def __init__(self, ev: Evaluation, row: np.ndarray):
        n = ev.F.size
        B = np.empty((n + 1, n + 1))
        B[:n, :n] = ev.F_u
        B[:n, n] = ev.F_lam
        B[n] = row
        if not np.all(np.isfinite(B)):
            raise EvaluationFailure("NaN or Inf in the Jacobian")
        self.lu = sla.lu_factor(B, check_finite=False)
        piv = self.lu[1]
        d = np.diag(self.lu[0])
        if np.any(d == 0.0):
            raise EvaluationFailure("singular bordered Jacobian")
        swaps = np.count_nonzero(piv != np.arange(n + 1))
        self.det_sign = float(np.prod(np.sign(d)) * (-1.0) ** swaps)

    def solve(self, b: np.ndarray) -> np.ndarray:
        return sla.lu_solve(self.lu, b, check_finite=False)

    def solve_T(self, b: np.ndarray) -> np.ndarray:
        return sla.lu_solve(self.lu, b, trans=1, check_finite=False)


class _Walker:
    """The state and the elementary operations of one continuation run."""

    def __init__(self, problem, options: ContinuationOptions):
        self.p = problem
        self.opt = options
        self.w = None

    def weights(self, n: int) -> np.ndarray:
        if self.w is None:
            w = getattr(self.p, "weights", None)
            w = np.ones(n) if w is None else np.asarray(w, float)
            if w.shape != (n,) or np.any(~np.isfinite(w)) or np.any(w <= 0):
                raise InputError("weights", f"need {n} finite positive weights", value=None)
            self.w = np.concatenate((w, [self.opt.lam_weight]))
        return self.w

    def dot(self, a, b) -> float:
        return float(np.sum(self.w * a * b))

    def norm(self, a) -> float:
        return math.sqrt(self.dot(a, a))

    def evaluate(self, u, lam, jacobian: bool) -> Evaluation:
        try:
            ev = self.p.evaluate(u, lam, jacobian=jacobian)
        except EvaluationFailure:
            raise
        except FloatingPointError as exc:
            raise EvaluationFailure(f"floating-point error: {exc}") from None
        if not np.all(np.isfinite(ev.F)):
            raise EvaluationFailure("NaN or Inf in the residual")
        if jacobian and (ev.F_u is None or ev.F_lam is None):
            raise InputError("problem", "evaluate(jacobian=True) must return F_u and F_lam")
        return ev

    def tangent(self, ev: Evaluation, t_prev: np.ndarray) -> tuple[np.ndarray, float]:
        """Unit tangent oriented along ``t_prev``, and the sign of det [F_u F_lam; (W t)^T]."""
        n = ev.F.size
        B = _Bordered(ev, self.w * t_prev)
        rhs = np.zeros(n + 1)
        rhs[n] = 1.0
        t = B.solve(rhs)
        return t / self.norm(t), B.det_sign

    def correct(self, u_p, lam_p, t, jac: Evaluation | None):
        """Corrector from the predictor (u_p, lam_p) on the hyperplane normal to t.

        Newton, or with ``chord`` the matrix of ``jac`` improved by Broyden's rank-one updates
        (``broyden``) and refreshed at the iterate when the iteration stalls.  Returns
        (u, lam, iterations); raises EvaluationFailure."""
        o = self.opt
        u, lam = np.array(u_p, float), float(lam_p)
        B = _Bordered(jac, self.w * t) if jac is not None else None
        updates: list[tuple[np.ndarray, np.ndarray]] = []  # H = B^-1 + sum a b^T (Broyden, inverse form)
        e_prev = None
        slow = grew = refreshes = 0
        r_prev = d_prev = None
        e = math.inf

        def H(r):
            x = B.solve(r)
            for a, b in updates:
                x = x + a * float(b @ r)
            return x

        def HT(r):
            x = B.solve_T(r)
            for a, b in reversed(updates):
                x = x + b * float(a @ r)
            return x

        for it in range(1, o.max_iterations + 1):
            fresh = B is None or not o.chord or slow >= 2
            ev = self.evaluate(u, lam, fresh)
            g = self.dot(t, np.concatenate((u - u_p, [lam - lam_p])))
            r = np.concatenate((ev.F, [g]))
            if fresh:
                if B is not None:
                    refreshes += 1
                B = _Bordered(ev, self.w * t)
                updates, slow, e_prev, grew = [], 0, None, 0
            elif o.broyden and r_prev is not None:
                y = r - r_prev
                Hy = H(y)
                den = float(d_prev @ Hy)
                if den != 0.0 and math.isfinite(den):
                    updates.append(((d_prev - Hy) / den, HT(d_prev)))
            d = -H(r)
            if not np.all(np.isfinite(d)):
                raise EvaluationFailure("NaN or Inf in the Newton correction")
            u = u + d[:-1]
            lam = lam + float(d[-1])
            e = self.norm(d)
            rate = e / e_prev if e_prev else None
            if e <= o.tolerance or (rate is not None and rate < 0.5 and rate / (1.0 - rate) * e <= o.tolerance):
                return u, lam, it
            if rate is not None and rate > 0.5:
                slow += 1
                grew = grew + 1 if rate >= 1.0 else grew
                if grew >= 2 and (refreshes > 0 or not o.chord):
                    raise EvaluationFailure(f"the corrector diverges (correction {e:.3g} after {it} iterations)")
            else:
                slow = 0
            r_prev, d_prev, e_prev = r, d, e
        raise EvaluationFailure(f"the corrector did not converge in {o.max_iterations} iterations (correction {e:.3g})")

    def solve_point(self, P: Point, t: np.ndarray, jac: Evaluation, ds: float) -> tuple[Point, Evaluation]:
        """The point at arclength ``ds`` from P along t, with its Jacobian and tangent."""
        u_p = P.u + ds * t[:-1]
        lam_p = P.lam + ds * t[-1]
        u, lam, its = self.correct(u_p, lam_p, t, jac)
        ev = self.evaluate(u, lam, True)
        tn, sign = self.tangent(ev, t)
        pt = Point(u, lam, tn, step=ds, iterations=its, data=ev.data, det_sign=sign)
        tests = getattr(self.p, "tests", None)
        if tests is not None:
            pt = replace(pt, tests=dict(tests(pt)))
        return pt, ev


def _crossings(a: Point, b: Point) -> list[str]:
    """Kinds of special points between two consecutive points."""
    out = []
    if a.regular and b.regular:  # a singular start (a Hopf point) has no tests
        fold = a.tangent[-1] * b.tangent[-1] < 0.0
        if fold:
            out.append(FOLD)
        elif a.det_sign * b.det_sign < 0.0:
            out.append(BRANCH_POINT)
        for k, va in a.tests.items():
            vb = b.tests.get(k)
            if vb is not None and math.isfinite(va) and math.isfinite(vb) and va * vb < 0.0:
                out.append(k)
    return out


def _test_value(kind: str, pt: Point) -> float:
    if kind == FOLD:
        return float(pt.tangent[-1])
    if kind == BRANCH_POINT:
        return pt.det_sign
    return float(pt.tests.get(kind, math.nan))


def follow(problem, start: Point, *, options: ContinuationOptions | None = None,
           start_evaluation: Evaluation | None = None, direction: float = 1.0,
           points: tuple[Point, ...] | list[Point] = (),
           progress: Callable[[Point], None] | None = None) -> Branch:
    """Follow the branch of ``problem`` from ``start`` (see the module docstring).

    ``start``: a point with ``u`` and ``lam``; with a ``tangent`` it is taken as given (a start
    that is not ``regular`` — e.g. a Hopf point, where the periodic orbits shrink to the
    equilibrium — has its first corrector's Jacobian evaluated at the predictor and no tests);
    without one (``tangent`` of size 0) the tangent is computed there and oriented so that
    ``direction * t_lam > 0``.  ``start_evaluation``: the start's evaluation with the Jacobian,
    if known.  ``points``: the branch so far (for a resumed run; ``start`` is its last point).
    ``progress(point)`` is called for every point that joins the branch.
    """
    o = options or ContinuationOptions()
    W = _Walker(problem, o)
    u0 = np.array(start.u, float)
    W.weights(u0.size)
    anchor = getattr(problem, "anchor", None)
    stop = getattr(problem, "stop", None)
    pts: list[Point] = list(points)
    special: list[SpecialPoint] = []
    ev = start_evaluation
    P = start
    try:
        if P.tangent is None or np.size(P.tangent) == 0:
            ev = ev if ev is not None and ev.F_u is not None else W.evaluate(u0, start.lam, True)
            guess = np.zeros(u0.size + 1)
            guess[-1] = 1.0 if direction >= 0 else -1.0
            t, sign = W.tangent(ev, guess)
            if abs(t[-1]) < 1e-12:  # the parameter does not move: any orientation
                t = t * (1.0 if direction >= 0 else -1.0)
            P = replace(P, u=u0, tangent=t, data=ev.data, det_sign=sign)
            tests = getattr(problem, "tests", None)
            if tests is not None:
                P = replace(P, tests=dict(tests(P)))
        elif ev is None and P.regular:  # a resumed point: its Jacobian (and data) again
            ev = W.evaluate(u0, P.lam, True)
            P = replace(P, u=u0, data=ev.data)
            tests = getattr(problem, "tests", None)
            if tests is not None:
                P = replace(P, tests=dict(tests(P)))
    except EvaluationFailure as exc:
        return Branch(tuple(pts), (), "solver-failure", f"at the start: {exc.message}")
    if not pts or pts[-1] is not start:
        pts.append(P)
        if progress is not None:
            progress(P)

    def anchored(P, ev):
        if anchor is None or ev is None:
            return P, ev
        ev2 = anchor(P, ev)
        if ev2 is None:
            return P, ev
        t, sign = W.tangent(ev2, P.tangent)
        return replace(P, tangent=t, det_sign=sign), ev2

    try:
        P, ev = anchored(P, ev)
    except EvaluationFailure as exc:
        return Branch(tuple(pts), (), "solver-failure", f"at the start: {exc.message}")
    pts[-1] = P
    ds = min(max(P.next_step if points and P.next_step > 0 else o.step, o.min_step), o.max_step)
    cos_max = math.cos(math.radians(o.max_angle_deg))
    end, message = "max-points", f"{o.max_points} points computed"
    while len(pts) < o.max_points:
        try:
            Q, evQ = W.solve_point(P, P.tangent, ev, ds)
            turn = W.dot(P.tangent, Q.tangent)
            if P.regular and turn < cos_max and ds > o.min_step:
                angle = math.degrees(math.acos(max(-1.0, min(1.0, turn))))
                raise EvaluationFailure(f"the tangent turned by {angle:.0f} deg")
        except EvaluationFailure as exc:
            ds *= o.shrink
            if ds < o.min_step:
                end = "solver-failure"
                message = (f"the corrector failed with the smallest step ({o.min_step:g}) from "
                           f"lam = {P.lam:.6g}: {exc.message}")
                break
            continue
        new_specials = []
        for kind in _crossings(P, Q):
            sp = _refine(W, kind, P, ev, Q, evQ) if o.refine and kind != BRANCH_POINT else None
            new_specials.append((kind, sp))
        new_specials.sort(key=lambda ks: ks[1].step if ks[1] is not None else math.inf)
        ending = None
        for kind, sp in new_specials:
            if sp is not None:
                pts.append(sp)
                special.append(SpecialPoint(kind, sp, len(pts) - 1, True))
                if progress is not None:
                    progress(sp)
            else:
                special.append(SpecialPoint(kind, Q, len(pts), False))
            if kind in o.stop_at:
                ending = special[-1]
                break
        if ending is not None and ending.refined:  # the branch ends at the refined point
            end, message = ending.kind, f"{ending.kind} at lam = {ending.point.lam:.6g}"
            break
        ds_next = ds
        if Q.iterations < o.target_iterations:
            ds_next = min(ds * o.grow, o.max_step)
        elif Q.iterations > o.target_iterations:
            ds_next = max(ds * o.shrink, o.min_step)
        Q = replace(Q, next_step=ds_next)
        pts.append(Q)
        if ending is not None:
            end, message = ending.kind, f"{ending.kind} between lam = {P.lam:.6g} and {Q.lam:.6g}"
            if progress is not None:
                progress(Q)
            break
        if progress is not None:
            progress(Q)
        lo, hi = o.bounds
        if not lo <= Q.lam <= hi:
            end, message = "parameter-bound", f"the parameter left [{lo:g}, {hi:g}] at {Q.lam:.6g}"
            break
        if stop is not None:
            why = stop(Q)
            if why is not None:
                end, message = why
                break
        try:
            P, ev = anchored(Q, evQ)
        except EvaluationFailure as exc:
            end, message = "solver-failure", f"at lam = {Q.lam:.6g}: {exc.message}"
            break
        pts[-1] = P
        ds = ds_next
    return Branch(tuple(pts), tuple(special), end, message)


def solve_at(problem, u: np.ndarray, lam: float, *, options: ContinuationOptions | None = None) -> Point:
    """The solution at the fixed parameter ``lam`` from the guess ``u`` (the corrector on the
    hyperplane lam = const), with its evaluation's data and tangent; raises EvaluationFailure."""
    o = options or ContinuationOptions()
    W = _Walker(problem, o)
    u = np.array(u, float)
    W.weights(u.size)
    t = np.zeros(u.size + 1)
    t[-1] = 1.0 / math.sqrt(W.w[-1])
    u, lam, its = W.correct(u, float(lam), t, None)
    ev = W.evaluate(u, lam, True)
    tn, sign = W.tangent(ev, t)
    pt = Point(u, lam, tn, iterations=its, data=ev.data, det_sign=sign)
    tests = getattr(problem, "tests", None)
    return replace(pt, tests=dict(tests(pt))) if tests is not None else pt


def _refine(W: _Walker, kind: str, P: Point, evP: Evaluation, Q: Point, evQ: Evaluation | None = None) -> Point | None:
    """The special point of ``kind`` between P and Q (Illinois on the arclength from P; a chord
    corrector uses the Jacobian of the nearer of the two points)."""
    o = W.opt
    lo, hi = 0.0, Q.step
    f_lo, f_hi = _test_value(kind, P), _test_value(kind, Q)
    best = None
    side = 0
    for _ in range(o.max_refine):
        if hi - lo <= o.refine_tolerance * Q.step:
            break
        s = (lo * f_hi - hi * f_lo) / (f_hi - f_lo) if f_hi != f_lo else 0.5 * (lo + hi)
        s = min(max(s, lo + 0.01 * (hi - lo)), hi - 0.01 * (hi - lo))
        try:
            R, _ = W.solve_point(P, P.tangent, evQ if evQ is not None and s > 0.5 * Q.step else evP, s)
        except EvaluationFailure:
            return best
        f = _test_value(kind, R)
        if not math.isfinite(f):
            return best
        best = replace(R, special=kind)
        if f == 0.0:
            break
        if f * f_lo > 0:
            lo, f_lo = s, f
            if side == 1:
                f_hi *= 0.5
            side = 1
        else:
            hi, f_hi = s, f
            if side == -1:
                f_lo *= 0.5
            side = -1
    return best
