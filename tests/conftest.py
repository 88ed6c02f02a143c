"""Shared helpers for the test suite: small case factories built from the data model."""

from __future__ import annotations

import os
import pathlib
import sys

import pytest

# The suite computes as the command line does, with one BLAS thread (flexwing.numerics.blas_threads),
# and so do the processes it starts: the analyses factor and solve many small dense matrices, for
# which extra threads only add synchronisation; on two shared cores a gust response's batch of
# 140 x 140 complex solves takes ten times longer with two threads (2.6 s against 0.28 s).
os.environ.setdefault("OPENBLAS_NUM_THREADS", os.environ.get("FLEXWING_BLAS_THREADS", "1"))

sys.path.insert(0, str(pathlib.Path(__file__).parent))

# Validated case files are remembered between processes (flexwing.io.case_file.cache); the suite
# keeps its own, so that a run starts from none and leaves the user's alone (the workers inherit it).
if "FLEXWING_CACHE_DIR" not in os.environ:
    import tempfile

    os.environ["FLEXWING_CACHE_DIR"] = tempfile.mkdtemp(prefix="flexwing-test-cache-")


def pytest_configure(config):
    """On a fresh checkout the compiled kernels are not in numba's cache yet: compile them once,
    before any test runs (about 1 min), so that the suite runs the code users run after their first
    command, instead of the numpy reference beside a background compilation competing for the CPU.
    ``FLEXWING_KERNELS=numpy`` runs the suite on the reference instead."""
    from flexwing import compiled

    compiled.compile_now()


from factories import tang_dowell  # noqa: E402


@pytest.fixture(scope="session", autouse=True)
def _one_blas_thread():
    from flexwing.numerics import blas_threads

    with blas_threads(1):
        yield


@pytest.fixture
def td_case():
    return tang_dowell()
