"""Speed of the limit-cycle continuation (not a test): prints a table against the goals.

    python benchmarks/bench_continuation.py

The Tang & Dowell wing with tip store (``tang_dowell_naca0012``: 20 elements, Risø dynamic stall,
gravity and modal damping; 520 unknowns per orbit plus the period), from the Hopf point that the
flutter analysis finds between 20 and 31 m/s along its branch of limit cycles, 20 orbits (the
stable part, its fold at 30.54 m/s and on along the unstable part), 48 time steps per period.

- the whole branch: wall time of the ``lco_continuation`` call, Hopf search included (goal < 60 s
  on 2 cores), and the CPU time of this process (what one free core gives: the call runs on
  one thread);
- per orbit: CPU seconds, shooting corrector passes (one integration of the period each) and
  monodromy matrices (one per orbit, more where the corrector stalled or a fold was refined);
- one pass over the period, and one with its monodromy matrix.
"""

from __future__ import annotations

import os
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "src"))

from flexwing.analysis.periodic import lco_continuation  # noqa: E402
from flexwing.io.case_file import load_case, shipped_cases  # noqa: E402


def main():
    case = load_case(shipped_cases()["tang_dowell_naca0012"])
    wall, cpu = time.perf_counter(), time.process_time()
    res = lco_continuation(case, speeds=(20.0, 31.0), max_orbits=20)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    st = res.statistics
    n = len(res.orbits)
    # one pass over the period and one with the monodromy, at the last orbit
    from flexwing.analysis.periodic import _setup
    from flexwing.analysis.period_map import PeriodMapOptions, WingPeriodMap

    pm = WingPeriodMap(case, options=PeriodMapOptions(steps=res.steps_per_period))
    _setup(pm, case, res.hopf)
    o = res.orbits[-1]
    pm.flow(o.state[:-1], o.state[-1], o.value, sensitivities=False)  # systems and tangents warm
    t = time.process_time()
    pm.flow(o.state[:-1] * (1 + 1e-9), o.state[-1], o.value, sensitivities=False)
    one_pass = time.process_time() - t
    t = time.process_time()
    pm.flow(o.state[:-1] * (1 + 2e-9), o.state[-1], o.value, sensitivities=True)
    one_jac = time.process_time() - t
    fold = res.folds[0] if res.folds else None
    rows = [
        {"name": "Tang & Dowell branch, 20 orbits (whole call)", "value": wall, "unit": "s", "goal": "< 60",
         "note": f"Hopf {res.hopf.speed:.4f} m/s ({res.hopf.kind}); ends: {res.end}"},
        {"name": "  the same in CPU time of this process", "value": cpu, "unit": "s", "goal": "",
         "note": "what one free core gives"},
        {"name": "  CPU per orbit", "value": cpu / max(n, 1), "unit": "s", "goal": ""},
        {"name": "  corrector passes per orbit", "value": (st["evaluations"] - st["jacobians"]) / max(n, 1),
         "unit": "", "goal": ""},
        {"name": "  monodromy matrices per orbit", "value": st["jacobians"] / max(n, 1), "unit": "", "goal": ""},
        {"name": "one pass over the period (48 steps)", "value": one_pass, "unit": "s", "goal": "",
         "note": "guided by the previous pass"},
        {"name": "one pass with its monodromy (520 x 520)", "value": one_jac, "unit": "s", "goal": ""},
    ]
    if fold is not None:
        rows.append({"name": "fold (cyclic saddle-node)", "value": fold.speed, "unit": "m/s", "goal": "",
                     "note": f"tip twist {fold.amplitude_twist_deg:.2f} deg"})
    return rows


if __name__ == "__main__":
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from run import table_on_one_thread  # the table printer of benchmarks/run.py

    table_on_one_thread(main())
