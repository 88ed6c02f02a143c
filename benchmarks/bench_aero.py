"""Speed of the aerodynamics (not a test): prints a table of measured figures against goals.

    python benchmarks/bench_aero.py

- riso kernel: strip-steps per second for 1, 100 and 10 000 strips, one strip-step being one
  evaluation of ``state_derivative`` and ``coefficients`` for a strip (what an explicit integrator
  or one Newton residual needs per stage); goal >= 5 million at 10 000 strips on one core;
- a single seed Fig. 4 loop (naca6315, 12 +- 4 deg, k = 0.1, 6 cycles, 360 steps a cycle) with
  ``run_section`` (filter cascade); goal < 50 ms;
- single-section cost per time step: that run's time over its steps (goal <= 6 us, OpenFAST's
  compiled driver), and the per-step kernel with one strip for comparison.
"""

from __future__ import annotations

import math
import os
import sys
import time

import numpy as np

os.environ.setdefault("OMP_NUM_THREADS", "1")
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "src"))

from flexwing.aero.models import StripInput, make_model  # noqa: E402
from flexwing.aero.polar import load_polar  # noqa: E402
from flexwing.analysis.section import HarmonicPitch, run_section  # noqa: E402


def timings(fn, *, min_calls=50, min_time=0.5):
    """(minimum, median) time per call (s) over single calls; the minimum is the figure least
    disturbed by other processes (as timeit recommends), the median shows the spread."""
    fn()
    out = []
    t_end = time.perf_counter() + min_time
    while len(out) < min_calls or time.perf_counter() < t_end:
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return min(out), float(np.median(out))


def kernel_rate(n_strips):
    model = make_model("riso", "naca6315")
    rng = np.random.default_rng(0)
    a = np.radians(rng.uniform(-5.0, 25.0, n_strips))
    inp = StripInput(U=rng.uniform(20, 40, n_strips), b=np.full(n_strips, 0.25), alpha_34=a,
                     theta_dot=rng.uniform(-1, 1, n_strips), theta_geo=a)
    x = model.steady_state(inp)

    def step():
        model.state_derivative(x, inp)
        model.coefficients(x, inp)

    t, t_med = timings(step)
    return n_strips / t, t, t_med


def main():
    rows = []
    for n in (1, 100, 10_000):
        rate, t, t_med = kernel_rate(n)
        goal = ">= 5e6 /s" if n == 10_000 else ""
        rows.append((f"riso kernel, {n} strips", f"{rate:.3g} strip-steps/s",
                     f"{t * 1e6:.1f} us/step (median {t_med * 1e6:.1f})", goal))
    load_polar("naca6315")  # cached polar, as in a run of many sections
    motion = HarmonicPitch(12.0, 4.0, 0.1, cycles=6)
    t_loop, t_loop_med = timings(lambda: run_section("naca6315", motion, model="riso"))
    n_steps = 6 * 360
    rows.append(("Fig. 4 loop, 6 cycles x 360 steps", f"{t_loop * 1e3:.2f} ms", f"(median {t_loop_med * 1e3:.2f})",
                 "< 50 ms"))
    rows.append(("single section, per step (filter cascade)", f"{t_loop / n_steps * 1e6:.2f} us", "", "<= 6 us"))
    _, t1, t1_med = kernel_rate(1)
    rows.append(("single section, per step (kernel, 1 strip)", f"{t1 * 1e6:.1f} us", f"(median {t1_med * 1e6:.1f})",
                 "(numpy call overhead)"))
    widths = [max(len(r[i]) for r in rows) for i in range(4)]
    head = ("case", "measured", "", "goal")
    print("  ".join(h.ljust(w) for h, w in zip(head, widths)))
    print("  ".join("-" * w for w in widths))
    for r in rows:
        print("  ".join(c.ljust(w) for c, w in zip(r, widths)))
    print(f"\npython {sys.version.split()[0]}, numpy {np.__version__}, one thread; "
          f"{math.floor(os.cpu_count() or 1)} cores visible")


if __name__ == "__main__":
    main()
