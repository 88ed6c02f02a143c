"""The BLAS thread pools, fixed before numpy loads them (nothing here imports numpy)."""

from __future__ import annotations

#: set (to the thread count) by :func:`pin_blas_threads` when the BLAS libraries started with it
PINNED = "FLEXWING_BLAS_PINNED"
THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "OMP_NUM_THREADS", "BLIS_NUM_THREADS")


def pin_blas_threads(n: int = 1) -> bool:
    """Start the BLAS libraries with ``n`` threads (``FLEXWING_BLAS_THREADS`` overrides), through
    their environment variables, if none is loaded yet; the child processes inherit it.  The
    command line calls it first: the thread pools are then never started (their threads spin on a
    shared machine) and :func:`flexwing.numerics.blas_threads` has nothing left to do (it would
    load threadpoolctl and scipy.linalg to find them).  Returns whether it could (numpy not
    imported yet)."""
    import os
    import sys

    if "numpy" in sys.modules:
        return False
    n = str(thread_count(os.environ.get("FLEXWING_BLAS_THREADS", n)))
    for name in THREAD_VARIABLES:
        os.environ[name] = n
    os.environ[PINNED] = n
    return True


def thread_count(value, name: str = "FLEXWING_BLAS_THREADS") -> int:
    """``value`` (the environment variable ``name`` or an argument) as a positive number of threads."""
    try:
        n = int(value)
    except (TypeError, ValueError):
        n = 0
    if n < 1:
        from flexwing.errors import InputError

        raise InputError(name, f"{value!r} is not a number of threads", value=value, hint="a whole number >= 1")
    return n


#: the number of threads an analysis spreads its independent points over (see :func:`analysis_threads`)
ANALYSIS_THREADS = "FLEXWING_THREADS"


def analysis_threads() -> int:
    """How many threads a flutter sweep spreads its speeds over: ``FLEXWING_THREADS`` if set, else
    the cores this process may run on, at most two (the count it is measured with; a machine with
    more cores may gain from more, set here).  The eigen solves and the compiled kernels release the
    interpreter's lock; the rest of a speed's work, about a quarter of it, holds it.  A sweep's
    worker processes are started with one (each is one core's worth of work)."""
    import os

    value = os.environ.get(ANALYSIS_THREADS)
    if value is not None:
        return thread_count(value, ANALYSIS_THREADS)
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        cores = os.cpu_count() or 1
    return max(1, min(2, cores))
