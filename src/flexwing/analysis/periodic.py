"""Limit cycles of the wing by continuation: from the Hopf point of the flutter analysis along the
branch of periodic orbits, with their Floquet stability, folds, period doublings and tori.

1. **Hopf point.**  The flutter analysis (``flutter_sweep(approach="nonlinear")``, for the speed;
   a sweep of the same linearisation over the parameter's range otherwise) brackets the first
   crossing of the imaginary axis; it is then refined on the model the period map integrates —
   all nodal degrees of freedom, about the time model's own static equilibrium, with the case's
   structural damping — by the secant method on sigma = Re s of the critical eigenvalue
   s = sigma + i omega.  Its eigenvector phi (in the period map's coordinates: configuration,
   v = s dq, a = s^2 dq, X, b = s dX) and omega start the branch
   (:func:`flexwing.solvers.periodic.hopf_start`).
2. **Orbits.**  Shooting on the discrete period map of the time integrator
   (:mod:`flexwing.analysis.period_map`), pseudo-arclength continuation with a chord corrector
   (:mod:`flexwing.solvers.continuation`): one monodromy matrix per orbit, which gives the next
   step's tangent and corrector matrix and the orbit's Floquet multipliers.
3. **Measures.**  Amplitudes are half the peak-to-peak excursion over the orbit of the tip flap
   displacement (m) and the tip twist (deg), as :func:`flexwing.results.limit_cycle.detect_limit_cycle`
   measures them on a time history (here from the N samples by trigonometric interpolation);
   frequency 1/T; ``floquet_max`` the largest non-trivial |mu|.  The Hopf point is supercritical
   when the orbits grow on the side of the parameter where the equilibrium flutters.

The continuation norm weighs each coordinate by its natural scale (span, rad, the flutter
frequency for rates), normalised so that near the Hopf point an arclength step is the growth of
the tip's rotation amplitude in rad; the parameter counts relative to its Hopf value.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import replace
from pathlib import Path
from typing import Callable

import numpy as np
import scipy.linalg as sla

from flexwing.analysis.period_map import SPEED, PeriodMapOptions, WingPeriodMap
from flexwing.errors import ConvergenceError, InputError, whole_number
from flexwing.numerics import blas_threads
from flexwing.results.limit_cycle_branch import (  # noqa: F401  (branch_document: part of this module's API)
    END_NAMES, END_REASONS, HopfPoint, LimitCycleBranch, Orbit, branch_document,
)
from flexwing.solvers.continuation import BRANCH_POINT, FOLD, ContinuationOptions, EvaluationFailure, Point, follow
from flexwing.solvers.periodic import NEIMARK_SACKER, PERIOD_DOUBLING, OrbitData, PeriodicOrbits, hopf_kind, hopf_start

#: the special points a branch may stop at (``stop_at``)
STOP_KINDS = (FOLD, BRANCH_POINT, PERIOD_DOUBLING, NEIMARK_SACKER)
#: weight of the pseudo-accelerations a in the continuation norm, relative to their natural scale:
#: their stiff (axial, shear) components carry the integrator's Newton error amplified by the
#: stiff frequencies squared, which must stay below the corrector tolerance
ACCELERATION_WEIGHT = 1e-4


# ---- the Hopf point -----------------------------------------------------------------------------
def _eigen(pm: WingPeriodMap, lam: float):
    """Eigenvalues and eigenvectors [dq, dv, dX] of the linearisation on the unknowns at lam
    (oscillatory, with a structural part), and the number of unknowns."""
    from flexwing.system.linear import linearise

    ws = pm.system(lam)
    lin = linearise(ws.residual, ws.equilibrium, damping=ws.dynamics.damping)
    nf = lin.n_free
    A = lin.A.copy()
    A[nf:2 * nf] = sla.solve(lin.M, A[nf:2 * nf], assume_a="pos")
    w, V = sla.eig(A, overwrite_a=True, check_finite=False)
    structural = np.linalg.norm(V[:nf], axis=0) > 1e-6 * np.linalg.norm(V, axis=0)
    keep = np.isfinite(w) & (w.imag > 1e-6 * np.maximum(np.abs(w), 1.0)) & structural
    return w[keep], V[:, keep], nf


def _critical(pm, lam, near: complex | None):
    w, V, nf = _eigen(pm, lam)
    if w.size == 0:
        raise ConvergenceError(f"no oscillatory mode at {pm.parameter} = {lam:g}")
    i = int(np.argmax(w.real)) if near is None else int(np.argmin(np.abs(w - near)))
    return complex(w[i]), V[:, i], nf


def _bracket(pm: WingPeriodMap, case, lo: float, hi: float, model, n: int):
    """(lam below, lam above, frequency guess, flutter_sweep's speed and frequency) of the first flutter."""
    if pm.parameter == SPEED:
        from flexwing.analysis.flutter import flutter_sweep

        fl = flutter_sweep(case, np.linspace(lo, hi, n), approach="nonlinear", model=model)
        if fl.flutter_speed is None:
            raise ConvergenceError(f"no flutter between {lo:g} and {hi:g} m/s (flutter analysis, nonlinear "
                                   "approach): no Hopf point to start the limit cycles from")
        U, f = fl.flutter_speed, fl.flutter_frequency_hz
        d = max(0.02, 2e-3 * U)
        return max(lo, U - d), min(hi, U + d), 2 * math.pi * f, U, f
    grid = np.linspace(lo, hi, n)
    prev = None
    for lam in grid:
        w, _, _ = _eigen(pm, lam)
        g = float(w.real.max()) if w.size else -math.inf
        if prev is not None and prev[1] <= 0.0 < g:
            return prev[0], float(lam), float(w.imag[np.argmax(w.real)]), None, None
        prev = (float(lam), g)
    raise ConvergenceError(f"no oscillatory mode turns unstable for {pm.parameter} in [{lo:g}, {hi:g}]")


def find_hopf(pm: WingPeriodMap, case, bounds: tuple[float, float], *, model=None, points: int = 13,
              tolerance: float = 1e-7) -> HopfPoint:
    """The first Hopf point in ``bounds`` (module docstring), to ``tolerance`` relative in lam."""
    lo, hi = bounds
    a, b, omega0, U_f, f_f = _bracket(pm, case, lo, hi, model, points)
    sa, _, _ = _critical(pm, a, 1j * omega0)
    sb, _, _ = _critical(pm, b, sa)
    if not sa.real <= 0.0 < sb.real:  # widen once: the bracket of the modal flutter analysis
        a, b = max(lo, a - 5 * (b - a)), min(hi, b + 5 * (b - a))
        sa, _, _ = _critical(pm, a, sa)
        sb, _, _ = _critical(pm, b, sa)
        if not sa.real <= 0.0 < sb.real:
            raise ConvergenceError(f"the critical mode does not cross between {pm.parameter} = {a:g} and {b:g} "
                                   f"(growth {sa.real:.3g} and {sb.real:.3g} 1/s)")
    fa, fb = sa.real, sb.real
    side = 0
    lam, s = b, sb
    for _ in range(60):
        lam = (a * fb - b * fa) / (fb - fa)
        s, _, _ = _critical(pm, lam, s)
        if abs(s.real) < 1e-12 or (b - a) < tolerance * max(abs(lam), 1.0):
            break
        if s.real > 0:
            b, fb = lam, s.real
            if side == -1:
                fa *= 0.5
            side = -1
        else:
            a, fa = lam, s.real
            if side == 1:
                fb *= 0.5
            side = 1
        if min(abs(lam - a), abs(lam - b)) < 0.5 * tolerance * max(abs(lam), 1.0):
            break
    d = 1e-3 * max(abs(lam), 1.0)  # sigma(lam) carries the static solver's noise (about 1e-5 1/s)
    sp, _, _ = _critical(pm, lam + d, s)
    sm, _, _ = _critical(pm, lam - d, s)
    slope = (sp.real - sm.real) / (2 * d)
    lam = lam - s.real / slope  # one Newton step on sigma(lam) = 0
    s, y, nf = _critical(pm, lam, s)
    ws = pm.system(lam)
    return HopfPoint(pm.parameter, float(lam), ws.speed, s.imag / (2 * math.pi), s, slope, y, U_f, f_f)


def _to_coordinates(pm: WingPeriodMap, u_eq: np.ndarray, s: complex, y: np.ndarray, nf: int) -> np.ndarray:
    """An eigenvector [dq, dv, dX] of the first-order system in the period map's coordinates."""
    dq, dv, dX = y[:nf], y[nf:2 * nf], y[2 * nf:]
    uq = np.linalg.solve(pm._chart_tangent(u_eq[pm.sl["q"]]), dq)
    return np.concatenate((uq, dv, s * dv, dX, s * dX))


# ---- the branch ---------------------------------------------------------------------------------
def _orbit(pm: WingPeriodMap, p: Point) -> Orbit:
    d: OrbitData = p.data
    sm = d.summary
    fq = d.floquet
    mu = fq.multipliers[:8] if fq is not None else np.zeros(0, complex)
    speed = pm.system(p.lam).speed if pm.parameter != SPEED else p.lam
    return Orbit(float(p.lam), float(speed), sm["amplitude_flap"], sm["amplitude_twist_deg"], sm["frequency_hz"],
                 bool(fq.stable) if fq is not None else False, fq.max_modulus if fq is not None else math.nan,
                 np.array(mu), fq.trivial if fq is not None else complex(math.nan), sm["mean_flap"],
                 sm["mean_twist_deg"], sm.get("min_separation", math.nan), p.special, np.array(p.u), p.iterations)


def lco_continuation(case, *, speeds: tuple[float, float] | None = None, parameter: str = SPEED,
                     model: str | None = None, steps_per_period: int = 48, max_orbits: int = 20,
                     first_step_deg: float = 0.5, max_step_deg: float = 6.0, refine: bool = True,
                     tolerance: float = 1e-5, options: PeriodMapOptions | None = None,
                     gravity: bool = True, damping: bool = True, hopf_points: int = 13,
                     stop_at: tuple[str, ...] = (PERIOD_DOUBLING, NEIMARK_SACKER),
                     out: str | Path | None = None, resume: bool = False,
                     progress: Callable[[Orbit], None] | None = None) -> LimitCycleBranch:
    """The branch of limit cycles born at the first Hopf point of ``case`` in ``speeds``.

    ``speeds``: (low, high), the range of the continuation parameter (m/s for the speed) where
    the flutter analysis looks for the Hopf point and that the branch may not leave; default
    5 to 60 m/s for the speed.  ``parameter``: any case key (as ``--set`` takes them) instead of
    the speed.  ``steps_per_period``: time steps of the period map (h = T/N).  ``max_orbits``:
    orbits to compute at most.  ``first_step_deg``, ``max_step_deg``: the first and largest
    arclength steps, in degrees of tip rotation amplitude (module docstring).  ``refine``:
    locate folds, period doublings and tori exactly (extra orbits).  ``stop_at``: the special
    points that end the branch (by default a period doubling and a torus: beyond them the
    periodic orbit no longer describes the motion nearby).  ``tolerance``: of the
    shooting corrector (weighted norm, in rad of tip rotation).  ``progress(orbit)``: called
    for every orbit.  ``out``: a folder the branch is written to as it grows (``branch.json``,
    the document of :func:`branch_document`, and ``continuation.npz``); ``resume=True``
    continues the branch found there.
    """
    t0 = (time.perf_counter(), time.process_time())
    if speeds is None:
        if parameter != SPEED:
            raise InputError("speeds", f"the range of {parameter} is needed", hint="speeds=(low, high)")
        speeds = (5.0, 60.0)
    try:
        lo, hi = (float(v) for v in speeds)
    except (TypeError, ValueError):
        raise InputError("speeds", "must be the two ends (low, high) of the range", value=repr(speeds)) from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise InputError("speeds", f"need low < high, got {speeds}", value=speeds)
    if parameter == SPEED and lo <= 0:
        raise InputError("speeds", f"speeds must be > 0, got {speeds}", value=speeds)
    whole_number(max_orbits, "max_orbits")
    whole_number(hopf_points, "hopf_points", 2)  # the points of the first bracket of the Hopf speed
    if isinstance(stop_at, str):
        raise InputError("stop_at", f"must be a sequence of special points, got the text {stop_at!r}",
                         value=stop_at, hint=f"e.g. ({stop_at!r},)")
    unknown = [k for k in stop_at if k not in STOP_KINDS]
    if unknown:
        raise InputError("stop_at", f"unknown special point {unknown[0]!r}", value=list(stop_at),
                         hint="allowed: " + ", ".join(STOP_KINDS))
    for name, v in (("first_step_deg", first_step_deg), ("max_step_deg", max_step_deg), ("tolerance", tolerance)):
        if not (math.isfinite(v) and v > 0):
            raise InputError(name, f"must be > 0, got {v}", value=v)
    opt = replace(options or PeriodMapOptions(), steps=int(steps_per_period))
    with blas_threads(1):
        return _continue(case, lo, hi, parameter, model, opt, max_orbits, first_step_deg, max_step_deg, refine,
                         tolerance, gravity, damping, hopf_points, tuple(stop_at), out, resume, progress, t0)


def _continue(case, lo, hi, parameter, model, opt, max_orbits, first_step_deg, max_step_deg, refine, tolerance,
              gravity, damping, hopf_points, stop_at, out, resume, progress, t0):
    pm = WingPeriodMap(case, parameter=parameter, model=model, options=opt, gravity=gravity, damping=damping)
    folder = Path(out) if out is not None else None
    saved = _load(folder, case, parameter, opt, (lo, hi)) if (folder is not None and resume) else None
    if saved is not None:
        hopf, orbits, last = saved
    else:
        hopf = find_hopf(pm, case, (lo, hi), model=model, points=hopf_points)
        orbits, last = [], None
    hopf, start, ref, T_h, period_weight = _setup(pm, case, hopf)
    if last is not None:
        ref = (last.u[:-1], last.data.rate)
    problem = PeriodicOrbits(pm, reference=ref, period_weight=period_weight,
                             min_amplitude=0.2 * math.radians(first_step_deg), max_period=5.0 * T_h)
    copt = ContinuationOptions(step=math.radians(first_step_deg), min_step=1e-3 * math.radians(first_step_deg),
                               max_step=math.radians(max_step_deg), max_points=max_orbits + 1, tolerance=tolerance,
                               max_iterations=10, target_iterations=5, chord=True, refine=refine,
                               refine_tolerance=1e-2, max_refine=2, bounds=(lo, hi),
                               lam_weight=1.0 / max(abs(hopf.value), 1e-12) ** 2,
                               stop_at=stop_at, max_angle_deg=60.0)
    state = {"orbits": list(orbits), "hopf": hopf, "points": []}

    def on_point(p: Point):
        if not p.regular:  # the Hopf point itself
            return
        o = _orbit(pm, p)
        state["orbits"].append(o)
        state["points"].append(p)
        if len(state["orbits"]) == 2 and state["hopf"].kind == "unknown":
            state["hopf"] = _classified(state["hopf"], state["orbits"])
        if folder is not None:
            _save(folder, case, parameter, opt, (lo, hi), state["hopf"], state["orbits"], p, "running", "")
        if progress is not None:
            progress(o)

    if last is None:
        branch = follow(problem, start, options=copt, progress=on_point)
    else:
        copt = replace(copt, max_points=max(1, max_orbits - len(orbits) + 1))
        branch = follow(problem, last, options=copt, points=[last], progress=on_point)
    for sp in branch.special:  # special points not refined (branch points): on the orbit after them
        for j, p in enumerate(state["points"]):
            if p is sp.point and state["orbits"][j].special is None:
                state["orbits"][j] = replace(state["orbits"][j], special=sp.kind)
    hopf = state["hopf"]
    if hopf.kind == "unknown" and len(state["orbits"]) >= 1:
        hopf = _classified(hopf, state["orbits"])
    end = END_NAMES.get(branch.end, branch.end)
    msg = _end_message(end, branch.message, pm)
    stats = dict(pm.statistics, seconds=time.perf_counter() - t0[0], cpu_seconds=time.process_time() - t0[1],
                 evaluations=problem.evaluations, jacobians=problem.jacobians)
    res = LimitCycleBranch(case, parameter, hopf, tuple(state["orbits"]), end, msg, opt.steps, stats)
    if folder is not None:
        last_p = state["points"][-1] if state["points"] else None
        _save(folder, case, parameter, opt, (lo, hi), hopf, state["orbits"], last_p, end, msg)
    return res


def _setup(pm: WingPeriodMap, case, hopf: HopfPoint):
    """Coordinates, norm and start of a branch from its Hopf point: (hopf with its eigenvector in
    coordinates, start point, first phase reference, Hopf period, weight of the period)."""
    u_eq = pm.set_base(hopf.value)
    s = hopf.eigenvalue
    phi = hopf.vector if hopf.vector.size == pm.size else None
    if phi is None:  # the eigenvector in coordinates
        _, y, nf = _critical(pm, hopf.value, s)
        phi = _to_coordinates(pm, u_eq, s, y, nf)
        hopf = replace(hopf, vector=phi)
    T_h = 2 * math.pi / s.imag
    period_weight = 1.0 / T_h ** 2
    pm.set_scales(case.length_scale, s.imag)
    pm.weights[pm.sl["a"]] *= ACCELERATION_WEIGHT
    first, _ = hopf_start(u_eq, hopf.value, s.imag, phi, weights=pm.weights, period_weight=period_weight)
    shape = first.tangent[:-2]
    pm.weights *= pm.amplitude_of_shape(shape) ** 2 / float(np.sum(pm.weights * shape * shape))
    start, ref = hopf_start(u_eq, hopf.value, s.imag, phi, weights=pm.weights, period_weight=period_weight)
    return hopf, start, ref, T_h, period_weight


def orbit_at(result: LimitCycleBranch, value: float, *, index: int | None = None, model: str | None = None,
             tolerance: float = 1e-6) -> Orbit:
    """The orbit of the branch at exactly ``value`` of the parameter (m/s for the speed), by
    shooting at that value from orbit ``index`` (default: the orbit nearest in the parameter; give
    the index to choose, e.g., the unstable orbit at a speed where two coexist)."""
    from flexwing.solvers.continuation import solve_at

    if not result.orbits:
        raise InputError("result", "the branch has no orbit")
    if index is None:
        index = int(np.argmin([abs(o.value - value) for o in result.orbits]))
    o = result.orbits[index]
    with blas_threads(1):
        pm = WingPeriodMap(result.case, parameter=result.parameter, model=model,
                           options=PeriodMapOptions(steps=result.steps_per_period))
        hopf, _, _, T_h, period_weight = _setup(pm, result.case, result.hopf)
        x0 = np.array(o.state[:-1])
        problem = PeriodicOrbits(pm, reference=(x0, pm.flow(x0, o.state[-1], o.value, sensitivities=False).rate),
                                 period_weight=period_weight)
        opt = ContinuationOptions(tolerance=tolerance, max_iterations=12, chord=True,
                                  lam_weight=1.0 / max(abs(hopf.value), 1e-12) ** 2)
        try:
            p = solve_at(problem, np.array(o.state), float(value), options=opt)
        except EvaluationFailure as exc:
            raise ConvergenceError(f"no orbit found at {result.parameter} = {value:g} from the orbit at "
                                   f"{o.value:g}: {exc.message}") from None
        return _orbit(pm, p)


def _classified(hopf: HopfPoint, orbits) -> HopfPoint:
    first = [o for o in orbits[:2]]
    kind, c_rad = hopf_kind(hopf.value, [o.value for o in first], [o.amplitude_twist_deg for o in first],
                            hopf.growth_slope)
    return replace(hopf, kind=kind, curvature=c_rad)


def _end_message(end: str, message: str, pm: WingPeriodMap) -> str:
    why = END_REASONS.get(end, end)
    return f"{why}: {message}"


# ---- the branch on disk (written as it grows, resumable) ----------------------------------------
def _fingerprint(case, parameter, opt, bounds) -> str:
    import hashlib

    h = hashlib.sha256()
    h.update(repr(replace(case, source="")).encode())
    h.update(json.dumps([parameter, repr(opt), list(bounds)]).encode())
    return h.hexdigest()


def _save(folder: Path, case, parameter, opt, bounds, hopf, orbits, last: Point | None, end, message):
    from flexwing.io.atomic import replacing
    from flexwing.io.history import write_json

    folder.mkdir(parents=True, exist_ok=True)
    doc = branch_document(LimitCycleBranch(case, parameter, hopf, tuple(orbits), end, message, opt.steps))
    write_json(folder / "branch.json", doc)
    arrays = {"fingerprint": np.array(_fingerprint(case, parameter, opt, bounds)),
              "hopf": np.array(json.dumps(_hopf_fields(hopf))), "hopf_vector": hopf.vector,
              "orbits": np.array(json.dumps([_orbit_fields(o) for o in orbits])),
              "states": np.array([o.state for o in orbits]) if orbits else np.zeros((0, 0))}
    if last is not None:
        arrays.update(last_u=last.u, last_lam=np.array(last.lam), last_tangent=last.tangent,
                      last_step=np.array(last.step), last_next_step=np.array(last.next_step), last_rate=last.data.rate)
    with replacing(folder / "continuation.npz", suffix=".npz") as tmp:
        np.savez(tmp, **arrays)


def _hopf_fields(h: HopfPoint) -> dict:
    return {"parameter": h.parameter, "value": h.value, "speed": h.speed, "frequency_hz": h.frequency_hz,
            "eigenvalue": [h.eigenvalue.real, h.eigenvalue.imag], "growth_slope": h.growth_slope,
            "flutter_speed": h.flutter_speed, "flutter_frequency_hz": h.flutter_frequency_hz, "kind": h.kind,
            "curvature": h.curvature}


def _orbit_fields(o: Orbit) -> dict:
    return {"value": o.value, "speed": o.speed, "amplitude_flap": o.amplitude_flap,
            "amplitude_twist_deg": o.amplitude_twist_deg, "frequency_hz": o.frequency_hz, "stable": o.stable,
            "floquet_max": o.floquet_max, "multipliers": [[m.real, m.imag] for m in o.multipliers],
            "trivial_multiplier": [o.trivial_multiplier.real, o.trivial_multiplier.imag], "mean_flap": o.mean_flap,
            "mean_twist_deg": o.mean_twist_deg, "min_separation": o.min_separation, "special": o.special}


def _load(folder: Path, case, parameter, opt, bounds):
    path = folder / "continuation.npz"
    if not path.exists():
        return None
    with np.load(path) as d:
        if str(d["fingerprint"]) != _fingerprint(case, parameter, opt, bounds):
            raise InputError("--resume", f"the branch in {folder} was computed for other inputs",
                             hint="use another --out folder, or drop --resume")
        if "last_u" not in d:
            return None
        hf = json.loads(str(d["hopf"]))
        hopf = HopfPoint(hf["parameter"], hf["value"], hf["speed"], hf["frequency_hz"], complex(*hf["eigenvalue"]),
                         hf["growth_slope"], np.array(d["hopf_vector"]), hf["flutter_speed"],
                         hf["flutter_frequency_hz"], hf["kind"], hf["curvature"])
        states = np.array(d["states"])
        orbits = []
        for k, of in enumerate(json.loads(str(d["orbits"]))):
            orbits.append(Orbit(of["value"], of["speed"], of["amplitude_flap"], of["amplitude_twist_deg"],
                                of["frequency_hz"], of["stable"], of["floquet_max"],
                                np.array([complex(*m) for m in of["multipliers"]]),
                                complex(*of["trivial_multiplier"]), of["mean_flap"], of["mean_twist_deg"],
                                of["min_separation"], of["special"], states[k]))
        rate = np.array(d["last_rate"])
        last = Point(np.array(d["last_u"]), float(d["last_lam"]), np.array(d["last_tangent"]),
                     step=float(d["last_step"]), data=OrbitData(float(d["last_u"][-1]), rate, math.nan),
                     next_step=float(d["last_next_step"]))
    return hopf, orbits, last


# ---- from an orbit to time marching -------------------------------------------------------------
def orbit_start(result: LimitCycleBranch, index: int, *, scale: float = 1.0, model: str | None = None):
    """(case at the orbit's parameter, the integrator's StepState at the orbit's start, period T).

    ``scale`` multiplies the orbit's deviation from the equilibrium at its parameter (start
    configuration, velocities, pseudo-accelerations, lag states): 1 starts on the orbit, slightly
    below or above 1 just inside or outside it (to check an unstable orbit)."""
    o = result.orbits[index]
    pm = WingPeriodMap(result.case, parameter=result.parameter, model=model,
                       options=PeriodMapOptions(steps=result.steps_per_period))
    pm.set_base(result.hopf.value)
    ws = pm.system(o.value)
    u_eq = pm.equilibrium_coordinates(ws)
    u = u_eq + scale * (o.state[:-1] - u_eq) if scale != 1.0 else o.state[:-1]
    return ws.case, pm.state(u, ws), float(o.state[-1])


def march_orbit(result: LimitCycleBranch, index: int, *, t_end: float, dt: float | None = None, scale: float = 1.0,
                model: str | None = None, **simulate_options):
    """Time marching (:func:`flexwing.analysis.transient.simulate`) from orbit ``index`` of the
    branch (``scale`` as :func:`orbit_start`), by default with the orbit's own step T/N.

    The run continues the orbit's start state as ``simulate`` continues an earlier history: its
    structural damping is taken about the static equilibrium at that speed, as in the period
    map, and its accelerations restart consistent with the equations of motion."""
    from flexwing.analysis.transient import TimeHistory, simulate
    from flexwing.structure.mesh import build_beam

    case, s, T = orbit_start(result, index, scale=scale, model=model)
    beam = build_beam(case)
    empty = np.zeros((0,))
    seed = TimeHistory(t=empty, positions=empty, rotations=empty, velocities=empty, aero_states=empty, cl=empty,
                       cd=empty, cm=empty, alpha=empty, root_loads=empty, iterations=empty, reference_positions=beam.X0,
                       frames=beam.node_frames, span=case.length_scale, speed=case.flight.speed, model=model or "",
                       converged=True, final_state=s, beam=beam, tip_node=beam.tip_node)
    return simulate(case, speed=case.flight.speed, t_end=t_end, dt=T / result.steps_per_period if dt is None else dt,
                    model=model, initial=seed, **simulate_options)
