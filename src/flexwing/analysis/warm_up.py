"""Compile every kernel of :mod:`flexwing.compiled` into numba's disk cache.

``python -m flexwing.analysis.warm_up [--background]``: statics at rest and in the air, modes, flutter and a few time
steps of a Risø, a Wagner (flat plate) and a steady case, with the compiled kernels on, so that every
kernel meets the arguments it will meet (real and complex); then the marker that says the cache is
warm.  :func:`flexwing.compiled.start_warm_up` runs it in the background at low priority (and it
removes the lock that start took), :func:`flexwing.compiled.compile_now` runs it and waits.  It
drives the analyses, so it lives above them."""

from __future__ import annotations

import os
import sys

from flexwing import compiled


def warm_up() -> None:
    """Compile the kernels for every argument kind they meet, then write the cache's marker."""
    import numpy as np

    from flexwing.analysis.flutter import flutter_sweep
    from flexwing.analysis.static import solve_static
    from flexwing.analysis.transient import simulate
    from flexwing.io.case_file import load_case, set_case_value

    with compiled.use_compiled(True):
        # 20 elements: a banded tangent, so Newton at rest in one call (smaller ones go to SuperLU)
        for name, elements in (("tang_dowell_store", 20), ("goland", 4)):
            case = set_case_value(load_case(name), "wing.elements", elements)
            U = 20.0 if name != "goland" else 100.0
            solve_static(case, speed=0.0)  # the structure's fused tangent at rest
            dict(solve_static(case, speed=U).strips)  # its strips read, as the static command prints them
            flutter_sweep(case, np.array([U, 1.1 * U]), approach="nonlinear")
            simulate(case, speed=U, t_end=0.003, dt=1e-3, perturbation="tip-velocity=0.1")
        # a tabulated polar in a steady strip model and in Wagner's, and the lifting line
        pazy = load_case("pazy")
        dict(solve_static(pazy, speed=30.0).strips)
        flutter_sweep(pazy, np.array([30.0, 33.0]), approach="nonlinear")
    marker = compiled._marker()
    marker.parent.mkdir(parents=True, exist_ok=True)
    for old in marker.parent.glob("flexwing-kernels-*.ok"):  # of earlier sources
        old.unlink(missing_ok=True)
    marker.write_text("compiled\n")


if __name__ == "__main__":
    background = sys.argv[1:] == ["--background"]
    if background:
        try:
            os.nice(10)
        except OSError:
            pass
    try:
        warm_up()
    finally:
        if background:  # the lock start_warm_up took
            try:
                compiled._marker().with_suffix(".lock").unlink()
            except OSError:
                pass
