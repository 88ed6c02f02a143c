"""The speed figures of the compiled kernels, each beside the anchor it is judged by.

    python benchmarks/run.py speed                                  # these figures
    python benchmarks/run.py speed --baseline ../old-checkout/src   # and the same figures of another
                                                                    # source tree, with the speed-ups

- time marching: Tang & Dowell wing with its tip store, 20 elements, Risø, gravity, modal damping,
  dt = 1 ms, 25 m/s, from the static equilibrium with a 0.1 m/s tip-velocity perturbation: steps
  per second between the first and the last of 500 steps (anchor: OpenFAST BeamDyn, Fortran, 11
  nodes, 1500-2000 steps/s on these machines);
- static solve of the Géradin-Cardona cantilever (L = 10 m, 20 elements, 600 kN tip load; anchor:
  BeamDyn 1.2 ms);
- static solve + 10 modes of the Tang & Dowell wing with its store, 20 elements (also with the
  BLAS pools held at one thread by the benchmark, so that two trees compare like for like);
- each of these two also with ``[solver] update = "strain"`` (Newton's corrections along the
  element strains; a tree without the key leaves the row out);
- a 60-speed nonlinear flutter sweep of the Tang & Dowell wing with its store, 20 elements,
  5-60 m/s, in the process;
- whole processes: ``flexwing static tang_dowell_store`` (anchor: the BeamDyn driver, 0.22 s), with
  the case file remembered from an earlier run and validated anew (``FLEXWING_CASE_CACHE=0``), and
  ``flexwing simulate tang_dowell_store --speed 25 --t-end 1``.

Each figure is the median of several repeats, with the spread (the smallest and the largest)
beside it, in CPU time (of this process, or of the command's process): the machine is shared,
and CPU time depends much less than wall time on what else runs beside; the ratios mean most
when both trees run in the same run.  The flutter sweep's first figure is its wall time: it runs
its speeds in threads, whose CPU times add up (the next two rows give its CPU time with them, and
with one thread).
``FLEXWING_BENCH_COLD=1`` adds the first call after an install (empty compiled-code cache).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time

import numpy as np


def _stats(times):
    return float(np.median(times)), float(np.min(times)), float(np.max(times))


def _repeat(fn, n):
    """CPU times (s) of n calls: of this process, or of the child processes a call waits for
    (the machine is shared: the CPU time of a run depends little on what else runs beside it)."""
    import resource

    out = []
    for _ in range(n):
        c0 = time.process_time() + resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime \
            + resource.getrusage(resource.RUSAGE_CHILDREN).ru_stime
        fn()
        c1 = time.process_time() + resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime \
            + resource.getrusage(resource.RUSAGE_CHILDREN).ru_stime
        out.append(c1 - c0)
    return out


def _wall(fn, n):
    """Wall times (s) of n calls: for work that runs in threads, where CPU time adds theirs up."""
    out = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return out


def _row(name, times, unit, anchor, scale=1.0, note=""):
    med, lo, hi = _stats(np.asarray(times) * scale)
    return dict(benchmark=name, value=med, spread=f"{lo:.3g}-{hi:.3g}", unit=unit, anchor=anchor, note=note)


def _process(args, n, **extra_env):
    """CPU times of n runs of a command, as from a user's shell: the kernels' choice left to the
    command, and Python's bytecode cache used (an installed package has it; a shell with
    PYTHONDONTWRITEBYTECODE set would recompile the source of every module at each start, about
    0.1 s); one run first, untimed, writes that cache, and remembers the validated case file
    (flexwing.io.case_file.cache), as every run after a file's first does."""
    cmd = [sys.executable, *args] if args[0] == "-c" else [sys.executable, "-m", "flexwing", *args]
    env = {k: v for k, v in os.environ.items() if not k.startswith("FLEXWING_KERNELS")
           and k not in ("PYTHONDONTWRITEBYTECODE", "FLEXWING_BLAS_PINNED", "FLEXWING_CASE_CACHE")}
    env.update(extra_env)
    subprocess.run(cmd, check=True, capture_output=True, env=env)
    return _repeat(lambda: subprocess.run(cmd, check=True, capture_output=True, env=env), n)


def main():
    from flexwing.analysis.flutter import flutter_sweep
    from flexwing.analysis.modal import solve_modes
    from flexwing.analysis.static import solve_static
    from flexwing.analysis.transient import simulate
    from flexwing.io.case_file import load_case, set_case_value
    from flexwing.model import Flight, Member, PointLoad, Section, clamped_wing

    rows = []
    case = set_case_value(load_case("tang_dowell_store"), "wing.elements", 20)

    # time marching
    simulate(case, speed=25.0, t_end=0.01, dt=1e-3)  # caches and compiled code loaded
    rates = []
    for _ in range(3):
        marks = []
        simulate(case, speed=25.0, t_end=0.5, dt=1e-3, perturbation="tip-velocity=0.1",
                 progress=lambda step, t: marks.append(time.process_time()))
        rates.append((len(marks) - 1) / (marks[-1] - marks[0]))
    med, lo, hi = _stats(rates)
    rows.append(dict(benchmark="time marching, TD + store, 20 el., Riso", value=med, spread=f"{lo:.4g}-{hi:.4g}",
                     unit="steps/s", anchor="BeamDyn 1500-2000 steps/s", note="500 steps, dt = 1 ms"))

    # Geradin-Cardona static
    sec = Section(chord=0.1, EA=693.0e6, GA_chord=231.0e6, GA_flap=231.0e6, GJ=1.0e6, EI_flap=1.0e6,
                  EI_lag=1.0e6, mass=1.0, inertia_twist=1.0)
    gc = clamped_wing(Member("wing", reference_line=((0, 0, 0), (0, 10.0, 0)), elements=20, sections=(sec,)),
                      loads=(PointLoad(eta=1.0, force=(0.0, 0.0, 600e3)),), flight=Flight(gravity=0.0))
    eq = solve_static(gc)
    rows.append(_row("static, Geradin-Cardona cantilever, 20 el., 600 kN", _repeat(lambda: solve_static(gc), 15),
                     "ms", "BeamDyn 1.2 ms", 1e3, f"{eq.iterations} Newton iterations"))
    strain = _with_strain_update(gc)
    if strain is not None:  # (older trees have one update only)
        eq_s = solve_static(strain)
        rows.append(dict(_row("  Geradin-Cardona, [solver] update = strain", _repeat(lambda: solve_static(strain), 15),
                              "ms", "BeamDyn 1.2 ms", 1e3, f"{eq_s.iterations} Newton iterations"),
                         compare_to="static, Geradin-Cardona cantilever, 20 el., 600 kN"))

    # static + 10 modes
    def static_modes():
        e = solve_static(case)
        solve_modes(case, n=10, about=e)

    static_modes()
    rows.append(_row("static + 10 modes, TD + store, 20 el.", _repeat(static_modes, 9), "ms", "", 1e3))
    # like for like: the BLAS pools held at one thread by the benchmark itself, whatever the tree
    # does (a tree that runs its small eigenproblems on two threads can be slowed by their
    # synchronisation far more than by its own code on a shared machine)
    from threadpoolctl import threadpool_limits

    with threadpool_limits(1):
        static_modes()
        rows.append(_row("  the same, both trees on one BLAS thread", _repeat(static_modes, 15), "ms", "", 1e3))
    strain = _with_strain_update(case)
    if strain is not None:
        def static_modes_strain():
            e = solve_static(strain)
            solve_modes(strain, n=10, about=e)

        static_modes_strain()
        rows.append(dict(_row("  static + 10 modes, [solver] update = strain", _repeat(static_modes_strain, 9), "ms",
                              "", 1e3), compare_to="static + 10 modes, TD + store, 20 el."))

    # flutter sweep: the speeds' eigenvalues run in threads (FLEXWING_THREADS, at most the two
    # cores), so its figure is the wall time a user waits, beside the CPU time of all its threads
    # and the CPU time with one thread (a tree that has no threads runs one whatever the variable)
    U = np.linspace(5.0, 60.0, 60)
    fl = flutter_sweep(case, U, approach="nonlinear")
    fs = "none" if fl.flutter_speed is None else f"flutter at {fl.flutter_speed:.3f} m/s"
    sweep = lambda: flutter_sweep(case, U, approach="nonlinear")  # noqa: E731
    rows.append(_row("60-speed nonlinear flutter sweep, TD + store, 20 el.", _wall(sweep, 7), "s",
                     "goal < 0.5 s", 1.0, f"wall time; {fs}"))
    rows.append(_row("  the same, CPU time of its threads", _repeat(sweep, 5), "s", "", 1.0))
    threads = os.environ.get("FLEXWING_THREADS")
    os.environ["FLEXWING_THREADS"] = "1"
    try:
        sweep()
        rows.append(_row("  the same, one thread", _repeat(sweep, 5), "s", "", 1.0, "FLEXWING_THREADS=1, CPU time"))
    finally:
        if threads is None:
            os.environ.pop("FLEXWING_THREADS")
        else:
            os.environ["FLEXWING_THREADS"] = threads

    rows += _accuracy_rows()

    # whole processes
    rows.append(_row("process: flexwing static tang_dowell_store", _process(["static", "tang_dowell_store", "--json"], 5),
                     "s", "BeamDyn driver 0.22 s"))
    rows.append(_row("  the same, the case file validated (a first reading)",
                     _process(["static", "tang_dowell_store", "--json"], 5, FLEXWING_CASE_CACHE="0"), "s",
                     "BeamDyn driver 0.22 s", note="FLEXWING_CASE_CACHE=0"))
    rows.append(_row("process: flexwing simulate tang_dowell_store, 1 s at 25 m/s",
                     _process(["simulate", "tang_dowell_store", "--speed", "25", "--t-end", "1", "--json"], 3),
                     "s", ""))
    rows.append(_row("process: python -c 'import flexwing'", _process(["-c", "import flexwing"], 5), "s", ""))
    import importlib.util

    if os.environ.get("FLEXWING_BENCH_COLD") and importlib.util.find_spec("flexwing.compiled"):
        with tempfile.TemporaryDirectory() as cache:
            env = {**os.environ, "NUMBA_CACHE_DIR": cache, "FLEXWING_NO_WARM_UP": "1"}
            cmd = [sys.executable, "-m", "flexwing", "simulate", "tang_dowell_store", "--speed", "25", "--t-end",
                   "1", "--json"]
            t0 = time.perf_counter()
            subprocess.run(cmd, check=True, capture_output=True, env={**env, "FLEXWING_KERNELS": "numba"})
            t_cold = time.perf_counter() - t0
            t0 = time.perf_counter()
            subprocess.run(cmd, check=True, capture_output=True, env=env)
            t_auto = time.perf_counter() - t0
        rows.append(dict(benchmark="  the same, first call after an install, compiling", value=t_cold, spread="",
                         unit="s", anchor="", note="FLEXWING_KERNELS=numba, empty cache"))
        rows.append(dict(benchmark="  the same, first call after an install, default", value=t_auto, spread="",
                         unit="s", anchor="", note="numpy code while the cache is filled"))
    return rows


def _with_strain_update(case):
    """``case`` with ``[solver] update = "strain"``, or None in a tree without that key."""
    from dataclasses import fields, replace

    if "update" not in {f.name for f in fields(case.solver)}:
        return None
    return replace(case, solver=replace(case.solver, update="strain"))


def _accuracy_rows():
    """The third flap mode of the Tang & Dowell wing without store at 20 elements, by inertia,
    against the element's own converged limit (Richardson from 80 and 160 lumped elements), and
    the time of 10 modes with it (a tree without an inertia kind leaves its row out)."""
    from flexwing.analysis.modal import solve_modes
    from flexwing.errors import FlexwingError
    from flexwing.io.case_file import load_case, set_case_value

    base = load_case("tang_dowell")

    def flap3(n, kind="lumped"):
        case = set_case_value(base, "wing.elements", n)
        if kind != "lumped":  # (older trees have no inertia key: lumped is all they know)
            case = set_case_value(case, "wing.inertia", kind)
        return case, solve_modes(case, n=8, undeformed=True).first("flap", 3).frequency_hz

    limit = (4 * flap3(160)[1] - flap3(80)[1]) / 3
    rows = []
    for kind in ("lumped", "lumped-corrected"):
        try:
            case, f = flap3(20, kind)
        except FlexwingError:  # a tree without this inertia
            continue
        times = _repeat(lambda: solve_modes(case, n=10, undeformed=True), 9)
        rows.append(dict(benchmark=f"third flap mode, TD without store, 20 el., {kind}: error",
                         value=100 * (f / limit - 1), spread="", unit="%", anchor="target within 0.1 %",
                         note=f"{f:.4f} Hz against {limit:.4f} Hz"))
        rows.append(_row(f"  10 modes with {kind} inertia", times, "ms", "", 1e3))
    return rows


if __name__ == "__main__":
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from run import _table

    _table(main())
