"""Speed and memory of the nonlinear time marching (not a test): prints a table against the goals.

    python benchmarks/bench_transient.py

The seed configuration: Tang & Dowell wing with tip store, 20 elements (120 structural unknowns
plus 80 Risø lag states, solved monolithically), riso aerodynamics, gravity and modal damping,
dt = 1 ms, from the static equilibrium at 25 m/s with a 0.1 m/s tip-velocity perturbation.

- marching rate: steps per second between the first and the last step (goal >= 500 on one core),
  in wall time and per CPU second of the process (the two differ when other processes share
  the cores);
- 1 s of simulated flight: wall time of the whole ``simulate`` call, set-up included (static
  equilibrium, modes for the perturbation, damping matrix, first tangent) (goal < 2 s);
- peak memory: the process's maximum resident set size (goal < 300 MB);
- Newton iterations and tangent evaluations per step (modified Newton reusing the factorised
  iteration matrix);
- the same wing marched by the energy-momentum scheme (no dissipation, numpy residual), for scale.

Timings are the best of three runs (the least disturbed by other processes).
"""

from __future__ import annotations

import os
import resource
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "src"))

from flexwing.analysis.transient import simulate  # noqa: E402
from flexwing.io.case_file import load_case, shipped_cases  # noqa: E402


def one_run(case, *, speed=25.0, t_end=1.0, dt=1e-3, perturbation="tip-velocity=0.1", scheme="generalised-alpha"):
    marks, cpu = [], []

    def progress(step, t):
        marks.append(time.perf_counter())
        cpu.append(time.process_time())

    t0 = time.perf_counter()
    h = simulate(case, speed=speed, t_end=t_end, dt=dt, perturbation=perturbation, progress=progress, scheme=scheme)
    wall = time.perf_counter() - t0
    rate = (len(marks) - 1) / (marks[-1] - marks[0])
    cpu_rate = (len(cpu) - 1) / (cpu[-1] - cpu[0])
    return h, wall, rate, marks[0] - t0, cpu_rate


def main():
    case = load_case(shipped_cases()["tang_dowell_store"])
    simulate(case, speed=25.0, t_end=0.01, dt=1e-3)  # imports and caches warm
    runs = [one_run(case) for _ in range(3)]
    h = runs[0][0]
    wall = min(r[1] for r in runs)
    rate = max(r[2] for r in runs)
    setup = min(r[3] for r in runs)
    cpu_rate = max(r[4] for r in runs)
    st = h.statistics
    rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    big = one_run(load_case(shipped_cases()["tang_dowell_naca0012"]), speed=38.0, t_end=0.5,
                  perturbation="tip-twist-deg=8")
    # the same wing with NACA 0012 at the root and NACA 6315 at the tip: a blended polar per strip
    from flexwing.io.case_file import set_case_value

    mixed = set_case_value(set_case_value(case, "aero.airfoil", "naca0012"), "wing.elements", 20)
    sec = mixed.wing.sections[0]
    from dataclasses import replace

    mixed = replace(mixed, members=(replace(mixed.wing, sections=(replace(sec, eta=0.0, airfoil="naca0012"),
                                                              replace(sec, eta=1.0, airfoil="naca6315"))),))
    spanwise = one_run(mixed, t_end=0.3)
    em = one_run(case, t_end=0.2, scheme="energy-momentum")
    rows = [
        {"name": "marching rate, TD store, 20 el., riso", "value": rate, "unit": "steps/s", "goal": ">= 500"},
        {"name": "  the same per CPU second of this process", "value": cpu_rate, "unit": "steps/s", "goal": "",
         "note": "what one free core gives"},
        {"name": "1 s simulated at dt = 1 ms (whole call)", "value": wall, "unit": "s", "goal": "< 2"},
        {"name": "  of which set-up before the first step", "value": setup, "unit": "s", "goal": ""},
        {"name": "peak memory (max RSS)", "value": rss_mb, "unit": "MB", "goal": "< 300"},
        {"name": "Newton iterations per step", "value": st["iterations"] / st["steps"], "unit": "", "goal": ""},
        {"name": "tangents per 1000 steps", "value": 1000.0 * st["tangents"] / st["steps"], "unit": "", "goal": ""},
        {"name": "marching rate, large twist (8 deg, 38 m/s, NACA 0012)", "value": big[2], "unit": "steps/s",
         "goal": "", "note": f"{big[0].statistics['iterations'] / big[0].statistics['steps']:.2f} it/step"},
        {"name": "marching rate, airfoil blended along the span (20 polars)", "value": spanwise[2],
         "unit": "steps/s", "goal": "", "note": f"{rate / spanwise[2]:.1f} x slower than one polar"},
        {"name": "marching rate, energy-momentum scheme (numpy), TD store", "value": em[2], "unit": "steps/s",
         "goal": "", "note": f"{rate / em[2]:.0f} x slower than generalised-alpha"},
    ]
    return rows


if __name__ == "__main__":
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from run import table_on_one_thread  # the table printer of benchmarks/run.py

    table_on_one_thread(main())
