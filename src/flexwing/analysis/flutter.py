"""Frequencies and damping versus airspeed, flutter and divergence, by the seed's four approaches.

One function, one argument for the approach (seed §V):

- ``linear``       no prestress: the undeformed wing, gravity off, aerodynamics linearised
                   about it;
- ``self-weight``  prestress from the weight of wing and stores only (equilibrium at U = 0);
- ``nonlinear``    the nonlinear static aeroelastic equilibrium at each speed, then the
                   eigenvalues about it;
- ``incremental``  the equilibrium frozen at a speed U0; only the aerodynamics follow U.

Modes are followed across speeds by eigenvector correlation (MAC of the structural
part, assignment by the Hungarian method), not by sorting frequencies.  With
``lift_deficiency="theodorsen"`` the eigenvalues are those of the p-k method with the exact
Theodorsen function in place of the models' Jones approximation (:mod:`flexwing.analysis.pk`).
Flutter is the first crossing of the imaginary axis by an oscillatory branch, divergence that
of a real eigenvalue; each crossing is refined by the Illinois (regula falsi)
method to the requested speed tolerance.  Every crossing of an oscillatory branch along the sweep
is listed too (``crossings``: the onset and the offset of a hump mode, each with its branch and
frequency), refined the same way after flutter and divergence.
"""

from __future__ import annotations

import threading
from typing import Callable

import numpy as np

from flexwing.analysis.modal import nodal_shapes
from flexwing.analysis.static import solve_static
from flexwing.errors import ConvergenceError, InputError, is_number, whole_number
from flexwing.results.flutter import REAL_TOL, Crossing, FlutterResult, SpeedPoint
from flexwing.model import Case
from flexwing.numerics import linear_assignment
from flexwing.solvers.eigen import Eigen, state_space_eigen
from flexwing.structure.beam import BeamState
from flexwing.structure.mesh import build_beam
from flexwing.structure.modes import label_modes
from flexwing.system.damping import kind_labeller, structural_damping
from flexwing.system.linear import linearise, natural_modes
from flexwing.system.residual import Residual

APPROACHES = ("linear", "self-weight", "nonlinear", "incremental")
GROWTH_TOL = 1e-7  # damping ratio below -GROWTH_TOL counts as unstable


class _Evaluator:
    """Equilibrium + eigenvalues at a speed, for one approach (with caching/continuation)."""

    def __init__(self, case: Case, approach: str, u0: float | None, model_name: str | None, n_modes: int,
                 n_basis: int | None = 30, lift_deficiency: "str | Callable" = "jones"):
        from flexwing.analysis.pk import LIFT_DEFICIENCIES, require_lag_states, theodorsen

        if callable(lift_deficiency):  # a user's C(k): p-k method with it
            self._deficiency = lift_deficiency
        elif lift_deficiency in LIFT_DEFICIENCIES:
            self._deficiency = theodorsen if lift_deficiency == "theodorsen" else None
        else:
            raise InputError("lift_deficiency", f"unknown lift deficiency {lift_deficiency!r}", value=lift_deficiency,
                             hint=f"allowed: {', '.join(LIFT_DEFICIENCIES)}, or a function C(k)")
        if approach not in APPROACHES:
            raise InputError("approach", f"unknown approach {approach!r}", value=approach,
                             hint=f"allowed: {', '.join(APPROACHES)}")
        if approach == "incremental" and u0 is None:
            raise InputError("u0", "the incremental approach needs the prestress speed U0", hint="e.g. --u0 20")
        if u0 is not None and not (is_number(u0) and np.isfinite(u0) and u0 >= 0):
            raise InputError("u0", "the prestress speed U0 must be a finite number >= 0 (m/s)", value=u0)
        if case.is_free:
            raise InputError("case", "a free aircraft has no static equilibrium of its own to analyse about "
                             "(held nowhere, it drifts as a rigid body)",
                             hint="flexwing.stability_sweep analyses it about its trim")
        from flexwing.aero.strips import make_aero_model

        self.case = case
        self.approach = approach
        self.u0 = u0
        self.beam = build_beam(case)
        self.model, _ = make_aero_model(case, model_name, self.beam)
        if self._deficiency is not None:
            require_lag_states(self.model)
        self.n_modes = n_modes
        self.n_basis = n_basis
        self.gravity = approach != "linear"
        self._frozen = None
        self._last_eq = None
        self._damping_cache = {}
        self._cache_lock = threading.Lock()
        self._first_key = None  # id of the first equilibrium found

    def equilibrium(self, U: float):
        if self.approach == "linear":
            return None
        if self.approach == "self-weight":
            if self._frozen is None:
                self._frozen = self._solve(0.0, None)
            return self._frozen
        if self.approach == "incremental":
            if self._frozen is None:
                self._frozen = self._solve(self.u0, None)
            return self._frozen
        eq = self._solve(U, self._last_eq)
        if self._first_key is None:
            self._first_key = id(eq)
        self._last_eq = eq
        return eq

    def _solve(self, U, initial):
        eq = solve_static(self.case, speed=U, initial=initial)
        if not eq.converged and initial is not None:
            eq = solve_static(self.case, speed=U)
        if not eq.converged:
            raise ConvergenceError(
                f"static aeroelastic equilibrium at U = {U:.4g} m/s did not converge ({eq.message}); "
                "the speed may be past divergence", result=eq)
        return eq

    def structure_about(self, eq):
        """(state, K, M, basis, omega^2, C, modes) of the structure about an equilibrium (cached).

        The basis is the ``n_basis`` lowest in vacuo modes about this very equilibrium: a
        basis kept from another equilibrium would not be inextensible in the new shape, and
        the (nearly rigid) axial stiffness would leak into it.  Without ``n_basis``,
        everything is on the unknowns themselves."""
        key = id(eq)
        state = BeamState.reference(self.beam) if eq is None else eq.state
        # the entry of the first equilibrium (the sweep's first speed, whose modes name the
        # branches) and the latest one; the dict is replaced under the lock, never changed (the
        # speeds' threads share it)
        cache = self._damping_cache
        entry = cache.get(key)
        if entry is not None and eq is not None and entry[0] is not state:  # an id a freed equilibrium left
            entry = None
        if entry is None:  # the same configuration as a cached one: the same modes, bit for bit
            entry = next((e for e in cache.values() if _same_state(e[0], state)), None)
        if entry is None:
            vacuo = Residual(self.case, self.beam, gravity=self.gravity)
            M = vacuo.mass_matrix(state)
            w2, Phi = natural_modes(vacuo, state, self.n_basis or vacuo.n_dof, M=M)
            K = vacuo.static_jacobian(state).toarray() if self.case.damping.rayleigh_stiffness else None
            C = structural_damping(self.case, K, M, (w2, Phi), labels=kind_labeller(vacuo, state))
            if self.n_basis:  # modal coordinates: Phi is mass-normalised
                C = None if C is None else Phi.T @ C @ Phi
                entry = (state, K, M, Phi, w2, C, Phi)
            else:
                entry = (state, K, M, None, w2, C, Phi)
        with self._cache_lock:
            kept = {k: e for k, e in self._damping_cache.items() if k == self._first_key and k != key}
            self._damping_cache = {**kept, key: entry}
        return entry

    def operator(self, U: float) -> Residual:
        """The residual with the air at ``U``."""
        return Residual(self.case, self.beam, speed=U, model=self.model, gravity=self.gravity)

    def at(self, U: float) -> SpeedPoint:
        return self.point(U, self.equilibrium(U))

    def point(self, U: float, eq) -> SpeedPoint:
        """The eigenvalues at ``U`` about the equilibrium ``eq`` (of :meth:`equilibrium`).  It reads
        the evaluator and changes nothing but the modes' cache, so the speeds of a sweep can run in
        threads once their equilibria are known."""
        state, K, M, P, w2, C, _ = self.structure_about(eq)
        op = self.operator(U)
        if P is None:
            lin = linearise(op, state, damping=C, M=M)
        else:
            lin = linearise(op, state, basis=P, M=M, damping_reduced=C)
        e = state_space_eigen(lin, U)
        if self._deficiency is not None:
            from flexwing.analysis.pk import pk_eigen

            # the tracked modes and as many again, so that branches can be matched among them
            e = pk_eigen(lin, self.model, e, function=self._deficiency, n_modes=2 * self.n_modes + 2)
        return SpeedPoint(U, e, eq)

    # ---- which eigenvalues are followed, and their names
    def start_branches(self, eigen: Eigen, n_modes: int) -> np.ndarray:
        """Indices of the eigenvalues followed over the speeds: the ``n_modes`` lowest oscillatory
        ones and the two lowest real ones."""
        osc = np.flatnonzero(_oscillatory(eigen.values))[:n_modes]
        real = np.flatnonzero(~_oscillatory(eigen.values))
        return np.concatenate((osc, real[:2])) if real.size else osc

    def branch_labels(self, point: SpeedPoint, vecs_first: np.ndarray):
        return _branch_labels(self, point, vecs_first)

    #: a real eigenvalue crossing to the right half plane is divergence (not for a free aircraft)
    divergence = True


class _Tracker:
    """The branches followed over a sweep, taken point by point in speed order as the sweep
    delivers them (so that the tracking runs while the later speeds are still being computed):
    the ``n_modes`` lowest oscillatory modes of the first speed (:meth:`_Evaluator.start_branches`),
    each continued by :func:`_match`, and their kinds and orders (:meth:`_Evaluator.branch_labels`)."""

    def __init__(self, ev: "_Evaluator", n_modes: int):
        self.ev, self.n_modes = ev, n_modes
        self.branches: list[np.ndarray] = []
        self.kinds = self.orders = None
        self._vals = self._vecs = None

    def add(self, pt: SpeedPoint) -> None:
        if self._vals is None:
            start = self.ev.start_branches(pt.eigen, self.n_modes)
            vals, vecs = pt.eigen.values[start], pt.eigen.vectors[:, start]
            self.kinds, self.orders = self.ev.branch_labels(pt, vecs)
        else:
            idx = _match(self._vals, self._vecs, pt.eigen)
            vals, vecs = pt.eigen.values[idx], pt.eigen.vectors[:, idx]
        self._vals, self._vecs = vals, vecs
        self.branches.append(vals)


def _mac(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Modal assurance criterion between columns of a and b (complex)."""
    num = np.abs(a.conj().T @ b) ** 2
    den = np.outer(np.sum(np.abs(a) ** 2, axis=0), np.sum(np.abs(b) ** 2, axis=0))
    return num / np.maximum(den, 1e-300)


def _match(prev_vals, prev_vecs, eig: Eigen):
    """Indices into ``eig`` continuing each previous branch (MAC + eigenvalue proximity)."""
    mac = _mac(prev_vecs, eig.vectors)
    scale = np.maximum(np.abs(prev_vals)[:, None], 1.0)
    dist = np.abs(prev_vals[:, None] - eig.values[None, :]) / scale
    cost = (1.0 - mac) + 0.1 * np.minimum(dist, 10.0)
    # an oscillatory branch continues as an oscillatory eigenvalue, a real one as a real one
    cost = cost + 10.0 * (_oscillatory(prev_vals)[:, None] != _oscillatory(eig.values)[None, :])
    r, c = _assignment(cost)
    out = np.empty(len(prev_vals), int)
    out[r] = c
    return out


def _assignment(cost):
    """:func:`flexwing.numerics.linear_assignment`, its search compiled when the compiled kernels
    are in use (:func:`flexwing.solvers.kernels.assignment_columns`: the same steps, the same
    assignment)."""
    from flexwing import compiled

    k = compiled.kernels("solvers")
    return linear_assignment(cost, None if k is None else k.assignment_columns)


def _oscillatory(vals):
    return np.abs(vals.imag) > REAL_TOL * np.maximum(np.abs(vals), 1.0)


def check_sweep_speeds(speeds, key: str = "speeds", *, first_zero: bool = True, minimum: int = 2) -> np.ndarray:
    """The speeds of a sweep as a float array: at least ``minimum``, finite, increasing, and > 0
    (the first may be 0 with ``first_zero``); else an InputError naming ``key``."""
    try:
        u = np.asarray(speeds, float)
    except (TypeError, ValueError):
        raise InputError(key, "must be a sequence of numbers (m/s)", value=repr(speeds)) from None
    if u.ndim != 1 or u.size < minimum:
        raise InputError(key, f"need at least {minimum} increasing speed{'s' if minimum > 1 else ''}, "
                         f"got {u.tolist()}", value=u.tolist())
    if not np.all(np.isfinite(u)) or np.any(np.diff(u) <= 0):
        raise InputError(key, f"need finite, increasing speeds, got {u.tolist()}", value=u.tolist())
    if u[0] < 0 or (u[0] == 0 and not first_zero):
        raise InputError(key, f"need speeds {'>= 0' if first_zero else '> 0'}, got {u.tolist()}", value=u.tolist())
    return u


def check_sweep_options(case: Case, n_modes, n_basis, tolerance) -> None:
    """The tracked modes (a whole number >= 1), the modal basis (None, or as many modes as are
    tracked and as the case's damping ratios need) and the refinement tolerance (finite, > 0, m/s)."""
    whole_number(n_modes, "n_modes")
    if n_basis is not None:
        whole_number(n_basis, "n_basis")
        d = case.damping
        damped = (d.kind_modes if d.by_kind else len(d.ratios)) if (d.ratios or d.by_kind) else 0
        need = max(int(n_modes), damped)
        if n_basis < need:
            raise InputError("n_basis", f"a basis of {n_basis} modes is smaller than the {need} modes "
                             + ("tracked" if need == n_modes else "the case's [damping] ratios damp"),
                             value=n_basis, hint=f"n_basis >= {need}, or None (every unknown)")
    if not (is_number(tolerance) and np.isfinite(tolerance) and tolerance > 0):
        raise InputError("tolerance", "the refinement tolerance of a crossing must be a finite number > 0 (m/s)",
                         value=tolerance)


def flutter_sweep(
    case: Case,
    speeds,
    *,
    approach: str = "nonlinear",
    u0: float | None = None,
    model: str | None = None,
    n_modes: int = 8,
    n_basis: int | None = 30,
    tolerance: float = 0.01,
    refine: bool = True,
    progress: Callable[[SpeedPoint], None] | None = None,
    lift_deficiency: "str | Callable" = "jones",
) -> FlutterResult:
    """Eigenvalues along ``speeds`` (m/s), flutter and divergence speeds, by ``approach``.

    ``lift_deficiency``: ``"jones"`` (the aerodynamic model's own lag states, state-space
    eigenvalues), ``"theodorsen"`` (exact Theodorsen function, p-k method; ``wagner`` and
    ``riso`` models) or a function C(k) of the reduced frequency (p-k method with it)."""
    speeds = check_sweep_speeds(speeds)
    check_sweep_options(case, n_modes, n_basis, tolerance)
    if speeds[0] <= 0:
        speeds = speeds.copy()
        speeds[0] = max(1e-3, 1e-3 * speeds[1])  # the strip model needs U > 0
    from flexwing.numerics import blas_threads

    with blas_threads(1):
        return _flutter_sweep(case, speeds, approach, u0, model, n_modes, n_basis, tolerance, refine, progress,
                              lift_deficiency)


def _flutter_sweep(case, speeds, approach, u0, model, n_modes, n_basis, tolerance, refine, progress,
                   lift_deficiency="jones", evaluator=None):
    ev = evaluator if evaluator is not None else _Evaluator(case, approach, u0, model, n_modes, n_basis,
                                                            lift_deficiency)
    tracker = _Tracker(ev, n_modes)

    def taken(pt: SpeedPoint):
        tracker.add(pt)
        if progress is not None:
            progress(pt)

    points, failed, messages = _sweep_points(ev, speeds, taken)
    if not points:
        raise ConvergenceError(messages[0] if messages else "no speed could be analysed")
    branches = np.array(tracker.branches)
    kinds, orders = tracker.kinds, tracker.orders

    # ---- crossings
    flutter = divergence = None
    flutter_f = flutter_kind = None
    fl_eq = fl_vec = None
    sig = branches.real
    oscillatory_branch = np.array([_oscillatory(branches[:, j]).all() for j in range(branches.shape[1])])
    crossing = []
    for j in range(branches.shape[1]):
        # unstable: damping ratio below -GROWTH_TOL (an undamped mode, e.g. lag without drag or
        # structural damping, sits at zero within round-off and must not count)
        pos = np.flatnonzero(sig[:, j] > GROWTH_TOL * np.abs(branches[:, j]))
        if pos.size and pos[0] > 0:
            crossing.append((pos[0], j))
        elif pos.size and oscillatory_branch[j]:  # no crossing to find: it starts beyond one
            messages.append(f"the {kinds[j]} {orders[j]} branch is unstable already at the first speed, "
                            f"{points[0].speed:.4g} m/s: a flutter speed may lie below the sweep (start it lower)")
    # divergence: any real eigenvalue with Re > 0 (not necessarily among tracked branches)
    div_idx = None
    for i, pt in enumerate(points if ev.divergence else ()):
        v = pt.eigen.values
        if np.any((~_oscillatory(v)) & (v.real > GROWTH_TOL * np.maximum(np.abs(v), 1.0))):
            div_idx = i
            break
    if div_idx == 0:
        messages.append(f"a real eigenvalue is unstable already at the first speed, {points[0].speed:.4g} m/s: "
                        "a divergence speed may lie below the sweep (start it lower)")

    def refine_crossing(i, fun):
        lo, hi = points[i - 1].speed, points[i].speed
        flo, fhi = fun(points[i - 1]), fun(points[i])
        side = 0
        while hi - lo > tolerance:
            U = (lo * fhi - hi * flo) / (fhi - flo) if fhi != flo else 0.5 * (lo + hi)
            U = float(np.clip(U, lo + 0.1 * tolerance, hi - 0.1 * tolerance))
            fm = fun(ev.at(U))
            if fm > 0:
                hi, fhi = U, fm
                if side == -1:
                    flo *= 0.5
                side = -1
            else:
                lo, flo = U, fm
                if side == 1:
                    fhi *= 0.5
                side = 1
        return lo, hi

    if crossing:
        crossing.sort()
        i, j = crossing[0]
        if oscillatory_branch[j] or _oscillatory(branches[i, j:j + 1])[0]:
            ref_val = branches[i - 1, j]
            ref_vec = None
            prev_pt = points[i - 1]
            k = _match(np.array([ref_val]), _vec_of(prev_pt.eigen, ref_val)[:, None], prev_pt.eigen)[0]
            ref_vec = prev_pt.eigen.vectors[:, [k]]

            def growth(pt, ref_vec=ref_vec, ref_val=ref_val):
                kk = _match(np.array([ref_val]), ref_vec, pt.eigen)[0]
                return float(pt.eigen.values[kk].real)

            if refine:
                lo, hi = refine_crossing(i, growth)
                ptf = ev.at(hi)
            else:
                lo = hi = points[i].speed
                ptf = points[i]
            kk = _match(np.array([ref_val]), ref_vec, ptf.eigen)[0]
            flutter = float(hi if not refine else 0.5 * (lo + hi))
            flutter_f = float(abs(ptf.eigen.values[kk].imag) / (2 * np.pi))
            flutter_kind = kinds[j]
            fl_eq = ptf.equilibrium
            fl_vec = ptf.eigen.vectors[:, kk]
    if div_idx is not None and div_idx > 0:

        def real_growth(pt):
            v = pt.eigen.values
            r = v.real[~_oscillatory(v)]
            return float(r.max()) if r.size else -1.0

        if refine:
            lo, hi = refine_crossing(div_idx, real_growth)
            divergence = float(0.5 * (lo + hi))
        else:
            divergence = float(points[div_idx].speed)
    elif failed and approach == "nonlinear":
        messages.append(f"static equilibrium lost at {failed[0]:.4g} m/s (divergence or limit point)")

    # ---- every crossing of an oscillatory branch (after flutter and divergence, which they leave as
    # they were): onset where the branch turns unstable, offset where it is stable again
    crossings = []
    first = crossing[0] if crossing and flutter is not None else None
    for j in range(branches.shape[1]):
        unstable = sig[:, j] > GROWTH_TOL * np.abs(branches[:, j])
        for i in np.flatnonzero(unstable[1:] != unstable[:-1]) + 1:
            if not (oscillatory_branch[j] or _oscillatory(branches[i, j:j + 1])[0]):
                continue
            kind = "onset" if unstable[i] else "offset"
            if first == (i, j) and refine:
                crossings.append(Crossing(flutter, flutter_f, kinds[j], kind, j + 1, orders[j], refine))
                continue
            sign = 1.0 if kind == "onset" else -1.0
            ref_val = branches[i - 1, j]
            prev_pt = points[i - 1]
            k = _match(np.array([ref_val]), _vec_of(prev_pt.eigen, ref_val)[:, None], prev_pt.eigen)[0]
            ref_vec = prev_pt.eigen.vectors[:, [k]]

            def rate(pt, ref_vec=ref_vec, ref_val=ref_val, sign=sign):
                kk = _match(np.array([ref_val]), ref_vec, pt.eigen)[0]
                return sign * float(pt.eigen.values[kk].real)

            def frequency(pt, ref_vec=ref_vec, ref_val=ref_val):
                kk = _match(np.array([ref_val]), ref_vec, pt.eigen)[0]
                return float(abs(pt.eigen.values[kk].imag) / (2 * np.pi))

            if refine:
                lo, hi = refine_crossing(i, rate)
                crossings.append(Crossing(float(0.5 * (lo + hi)), frequency(ev.at(hi)), kinds[j], kind, j + 1,
                                          orders[j], True))
            else:  # linear in the growth rate between the two speeds
                a, b = points[i - 1], points[i]
                ra, rb = rate(a), rate(b)
                w = ra / (ra - rb) if rb != ra else 0.5
                crossings.append(Crossing(float(a.speed + w * (b.speed - a.speed)),
                                          float((1 - w) * frequency(a) + w * frequency(b)), kinds[j], kind, j + 1,
                                          orders[j], False))
    crossings.sort(key=lambda c: (c.speed, c.branch))

    return FlutterResult(
        approach=approach, u0=u0, points=tuple(points), branches=branches,
        branch_kinds=tuple(kinds), branch_orders=tuple(orders),
        flutter_speed=flutter, flutter_frequency_hz=flutter_f, flutter_mode=flutter_kind,
        divergence_speed=divergence, flutter_equilibrium=fl_eq, flutter_vector=fl_vec,
        failed_speeds=tuple(failed), messages=tuple(messages),
        lift_deficiency=lift_deficiency if isinstance(lift_deficiency, str) else "custom",
        crossings=tuple(crossings),
    )


def _sweep_points(ev, speeds, progress):
    """The sweep's points in speed order, up to the first speed that does not converge:
    (points, failed speeds, messages).

    The equilibria follow each other (each starts from the last), so they are solved in order; an
    evaluator whose :meth:`_Evaluator.at` is :meth:`_Evaluator.point` at :meth:`_Evaluator.equilibrium`
    then has the eigenvalues of each speed computed in a thread of their own while the next
    equilibria are solved (:func:`flexwing.threads.analysis_threads`).  Each speed's numbers are
    those of the one-thread loop, bit for bit: the same operations on the same arrays."""
    from flexwing.threads import analysis_threads

    points: list[SpeedPoint] = []
    failed: list[float] = []
    messages: list[str] = []

    def stop(U, exc):
        failed.append(float(U))
        messages.append(str(exc))

    threads = analysis_threads() if type(ev).at is _Evaluator.at else 1
    if threads == 1 or len(speeds) < 2:
        for U in speeds:
            try:
                pt = ev.at(U)
            except ConvergenceError as exc:
                stop(U, exc)
                break  # past this speed the continuation has nothing to stand on
            points.append(pt)
            if progress is not None:
                progress(pt)
        return points, failed, messages

    from concurrent.futures import ThreadPoolExecutor

    eqs, futures = [], []
    ended = None  # (speed, exception) of the first equilibrium that could not be found

    def take(i) -> bool:  # the i-th point, in order; False once the sweep ends there
        try:
            pt = futures[i].result()
        except ConvergenceError as exc:
            stop(speeds[i], exc)
            ev._last_eq = eqs[i]  # where the one-thread loop leaves the continuation
            return False
        points.append(pt)
        if progress is not None:
            progress(pt)
        return True

    pool = ThreadPoolExecutor(threads, thread_name_prefix="flexwing-speed")
    try:
        going = True
        for U in speeds:
            try:
                eq = ev.equilibrium(U)
            except Exception as exc:  # raised, or reported, in its turn after the points before it
                ended = (U, exc)
                break
            eqs.append(eq)
            futures.append(pool.submit(ev.point, U, eq))
            while going and len(points) < len(futures) and futures[len(points)].done():
                going = take(len(points))
            if not going:
                break
        while going and len(points) < len(futures):
            going = take(len(points))
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    if going and ended is not None:
        if not isinstance(ended[1], ConvergenceError):
            raise ended[1]
        stop(*ended)
    return points, failed, messages


def _branch_labels(ev: "_Evaluator", point: SpeedPoint, vecs_first: np.ndarray):
    """Kind and order of each branch: those of the in vacuo mode (about the same equilibrium)
    its eigenvector correlates with best at the first speed."""
    state, K, M, _, w2, _, Phi = ev.structure_about(point.equilibrium)
    n = min(Phi.shape[1], max(3 * vecs_first.shape[1], 12))
    shapes, dphi = nodal_shapes(ev.operator(point.speed), state, Phi[:, :n])
    kinds, orders, _ = label_modes(shapes, ev.beam, state, dphi)
    mac = _mac(vecs_first, Phi[:, :n].astype(complex))
    best = np.argmax(mac, axis=1)
    return [kinds[b] for b in best], [orders[b] for b in best]


def _vec_of(eig: Eigen, value: complex) -> np.ndarray:
    return eig.vectors[:, int(np.argmin(np.abs(eig.values - value)))]


def modes_sweep(case: Case, speeds, *, model: str | None = None, n_modes: int = 8,
                approach: str = "nonlinear", progress=None,
                lift_deficiency: "str | Callable" = "jones") -> FlutterResult:
    """Frequencies and damping of the tracked modes versus speed (seed Fig. 7c), no refinement."""
    return flutter_sweep(case, speeds, approach=approach, model=model, n_modes=n_modes,
                         refine=False, progress=progress, lift_deficiency=lift_deficiency)


def _same_state(a: BeamState, b: BeamState) -> bool:
    """Whether two configurations are equal to the last bit (an equilibrium that did not move)."""
    return (a.x.shape == b.x.shape and np.array_equal(a.x, b.x) and np.array_equal(a.p, b.p)
            and np.array_equal(np.asarray(a.phi), np.asarray(b.phi)))
