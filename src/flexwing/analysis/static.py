"""Static equilibrium of the structure: gravity, stores, point loads and, when the case flies
(speed > 0), steady aerodynamic strip loads on the deformed members.

The one residual (:mod:`flexwing.system.residual`) at rest, solved by Newton with automatic
load stepping (:mod:`flexwing.solvers.newton`); the load factor scales every load together
(gravity, point loads and dynamic pressure).
"""

from __future__ import annotations

from flexwing.model import Case, Solver
from flexwing.results import StaticResult
from flexwing.results.static import StripQuantities
from flexwing.solvers.newton import Problem, solve_with_load_stepping
from flexwing.system.residual import Residual


def static_residual(case: Case, *, speed: float | None = None, linear_structure: bool = False,
                    aerodynamics: bool = True, gravity: bool = True, beam=None, model: str = "steady") -> Residual:
    """The residual of the static problem at ``speed`` (default: the case's flight speed); the
    strips use the static polar (the ``steady`` model) as the seed's static paths do, or ``model``."""
    U = case.flight.speed if speed is None else float(speed)
    aero = None
    if aerodynamics and U > 0 and case.flight.density > 0:
        from flexwing.aero.strips import make_aero_model
        from flexwing.structure.mesh import build_beam

        beam = beam if beam is not None else build_beam(case)
        aero, _ = make_aero_model(case, model, beam)
    return Residual(case, beam, speed=U, model=aero, gravity=gravity, linear_structure=linear_structure)


def newton_problem(residual: Residual, update: str = "nodal") -> Problem:
    """The residual at rest as Newton's problem (residual, tangent, update, correction size); the
    corrections move the structure by :meth:`Residual.update` (``"nodal"``) or
    :meth:`Residual.strain_update` (``"strain"``), the case's ``[solver] update``."""
    return Problem(residual.static_residual, residual.static_jacobian, residual.corrector(update),
                   residual.increment_norm, residual.fused_newton if update == "nodal" else None)


def solve_static(
    case: Case,
    *,
    speed: float | None = None,
    linear_structure: bool = False,
    aerodynamics: bool = True,
    gravity: bool = True,
    initial=None,
    solver: Solver | None = None,
) -> StaticResult:
    """Solve the static (aero)elastic equilibrium of ``case``.

    ``initial`` (a previous :class:`StaticResult` on a mesh of the same size, e.g. at another
    speed or another value of a case key) starts Newton at full load from that state —
    continuation along a path.  Non-convergence is
    reported on the result (``converged``, ``load_level``, ``message``), not raised.
    """
    U = case.flight.speed if speed is None else check_speed(speed)
    if case.is_free:
        from flexwing.errors import InputError

        raise InputError("case", "a free aircraft has no static equilibrium of its own (held nowhere, it drifts as "
                         "a rigid body)", hint="flexwing.trim for its steady flight, flexwing.stability_sweep for "
                         "its modes about trim, solve_modes for its modes in vacuo")
    if initial is not None and not isinstance(initial, StaticResult):
        from flexwing.errors import InputError

        raise InputError("initial", f"must be a StaticResult (an earlier solve), got {type(initial).__name__}",
                         value=repr(initial)[:80])
    beam = initial.beam if initial is not None and _same_structure(initial.case, case) else None
    system = static_residual(case, speed=U, linear_structure=linear_structure, aerodynamics=aerodynamics,
                             gravity=gravity, beam=beam)
    options = solver or case.solver
    problem = newton_problem(system, options.update)
    if (initial is not None and initial.converged and initial.linear_structure == linear_structure
            and initial.state.x.shape == (system.beam.n_node, 3)):
        state, rep = solve_with_load_stepping(problem, initial.state, options, start=1.0)
        if not rep.converged:  # fall back to a full load-stepped solve from the reference
            state, rep = solve_with_load_stepping(problem, system.reference_state(), options)
    else:
        state, rep = solve_with_load_stepping(problem, system.reference_state(), options)
    strips = None if system.strips is None else _strip_quantities(system, state)
    return StaticResult(
        case=case, beam=system.beam, state=state, speed=U, converged=rep.converged,
        iterations=rep.iterations, residual_norm=rep.residual_norm, load_level=rep.load_level,
        message=rep.message, linear_structure=linear_structure, strips=strips,
    )


def _strip_quantities(system: Residual, state) -> StripQuantities:
    """The strips' quantities at the equilibrium ``state``, computed when first read (a path's or a
    sweep's equilibria are many, their strips seldom read), by the kernels in use now."""
    from contextlib import nullcontext

    from flexwing import compiled

    now = compiled.in_use()

    def compute():
        # the process-wide switch only when it differs (other threads read it)
        with nullcontext() if compiled.in_use() == now else compiled.use_compiled(now):
            return system.strips.quantities(system.aero_state(state))

    return StripQuantities(compute)


def check_speed(speed, key: str = "speed") -> float:
    """A flight speed given as an argument: a finite number >= 0 (m/s), else an InputError (the
    case file's ``flight.speed`` is checked so; an argument bypasses that check)."""
    import math

    from flexwing.errors import InputError

    if isinstance(speed, bool):
        raise InputError(key, "must be a number (m/s)", value=speed)
    try:
        U = float(speed)
    except (TypeError, ValueError):
        raise InputError(key, "must be a number (m/s)", value=repr(speed)) from None
    if not (math.isfinite(U) and U >= 0):
        raise InputError(key, "must be a finite number >= 0 (m/s)", value=U)
    return U


def check_speeds(speeds, key: str = "speeds"):
    """The speeds of a path given as an argument: a sequence of one or more finite numbers >= 0
    (m/s), as a float array; else an InputError naming ``key``."""
    import numpy as np

    from flexwing.errors import InputError

    try:
        path = np.asarray(speeds, float)
    except (TypeError, ValueError):
        raise InputError(key, "must be a sequence of numbers (m/s)", value=repr(speeds)) from None
    if path.ndim != 1 or path.size < 1:
        raise InputError(key, "must be a sequence of one or more speeds (m/s)", value=path.tolist())
    for U in path:
        check_speed(U, key)
    return path


def _same_structure(a: Case, b: Case) -> bool:
    """Whether two cases differ at most in their flight speed (the mesh of one serves the other)."""
    from dataclasses import replace

    def key(c):
        return replace(c, source="", flight=replace(c.flight, speed=0.0))

    return a is b or key(a) == key(b)


def static_path(case: Case, speeds, *, linear_structure: bool = False, progress=None) -> list[StaticResult]:
    """Equilibrium path over ``speeds`` by continuation: each solution starts the next.

    A speed whose continuation step fails is retried in smaller speed increments
    from the last converged point (cut-back), then from the reference.
    """
    import numpy as np

    path = check_speeds(speeds)
    results: list[StaticResult] = []
    prev = None
    for U in path:
        res = None
        if prev is not None and prev.converged:
            res = solve_static(case, speed=U, linear_structure=linear_structure, initial=prev)
            if not res.converged:  # cut back: intermediate speeds between prev and U
                mid = prev
                for Ui in np.linspace(prev.speed, U, 5)[1:]:
                    mid = solve_static(case, speed=Ui, linear_structure=linear_structure, initial=mid)
                    if not mid.converged:
                        break
                res = mid if mid.converged and abs(mid.speed - U) < 1e-12 else res
        if res is None:
            res = solve_static(case, speed=U, linear_structure=linear_structure)
        results.append(res)
        prev = res if res.converged else prev
        if progress is not None:
            progress(res)
    return results
