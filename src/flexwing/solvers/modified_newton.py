"""When the modified Newton iteration of a time step stops: the one rule of
:meth:`flexwing.solvers.integrator.GeneralisedAlpha.try_step_from`.

Plain Python on numbers only, so that the integrator's own loop and the compiled loop of a whole
step (:func:`flexwing.system.kernels.step_newton`, which compiles this very function) decide alike.
"""

from __future__ import annotations

import math

#: a correction this many times the tolerance that no longer shrinks is taken as converged
FLOOR_FACTOR = 10.0

#: what to do after a correction
CONVERGED, ITERATE, NEW_TANGENT, CUT = 0, 1, 2, 3
#: and why a compiled loop of iterations stopped otherwise
NAN_RESIDUAL, NAN_CORRECTION, LIMIT = 4, 5, 6


def decision(e: float, e_prev: float, tries: int, fresh: bool, tolerance: float, refresh_after: int) -> int:
    """After a correction of weighted size ``e`` (``e_prev`` the one before with this tangent, or
    a negative number for none; ``tries`` corrections with it; ``fresh``: it was computed at this
    step), one of:

    - ``CONVERGED``: the correction, or the error left after it, rate/(1 - rate) e for a linearly
      converging (modified) Newton, is below the tolerance; or the iteration stalled just above
      it, at the round-off floor of the stiff axial and shear forces (about 1e-9 of the span for
      a nearly inextensible beam);
    - ``NEW_TANGENT``: a new tangent costs about as much as ten iterations: take one when the
      iteration stalls (rate above 1/2), or when after ``refresh_after`` tries more than two
      more would be needed;
    - ``CUT``: a tangent of this very step that does not contract: cut the step;
    - ``ITERATE``: go on.
    """
    rate = e / e_prev if e_prev > 0 else -1.0  # negative: no rate yet
    slow = rate > 0.5
    if (e <= tolerance or (0.0 <= rate < 0.5 and rate / (1.0 - rate) * e <= tolerance)
            or (slow and e <= FLOOR_FACTOR * tolerance)):
        return CONVERGED
    late = (tries >= refresh_after and rate >= 0.0
            and math.log(tolerance / e) / math.log(max(rate, 1e-300)) > 2.0)
    if slow or late:
        if fresh and slow and tries >= 3:
            return CUT
        return NEW_TANGENT
    return ITERATE
