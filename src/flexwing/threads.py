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


def thread_count(value) -> int:
    """``value`` (``FLEXWING_BLAS_THREADS`` or an argument) as a positive number of threads."""
    try:
        n = int(value)
    except (TypeError, ValueError):
        n = 0
    if n < 1:
        from flexwing.errors import InputError

        raise InputError("FLEXWING_BLAS_THREADS", f"{value!r} is not a number of threads", value=value,
                         hint="a whole number >= 1")
    return n
