"""The BLAS thread pools: fixed through the environment before numpy loads them (the command line),
or limited afterwards with threadpoolctl (flexwing.numerics.blas_threads)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from flexwing.threads import PINNED, THREAD_VARIABLES, pin_blas_threads, thread_count

_REPORT = (
    "import json, sys\n"
    "from flexwing.threads import pin_blas_threads\n"
    "pinned = pin_blas_threads(1)\n"
    "import numpy, scipy.linalg\n"
    "from threadpoolctl import threadpool_info\n"
    "print(json.dumps([pinned, [p['num_threads'] for p in threadpool_info() if p['user_api'] == 'blas']]))\n"
)


def _clean_env(**extra):
    env = {k: v for k, v in os.environ.items() if k not in THREAD_VARIABLES + (PINNED, "FLEXWING_BLAS_THREADS")}
    env.update(extra)
    return env


def _pools(env):
    out = subprocess.run([sys.executable, "-c", _REPORT], env=env, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_pinned_before_numpy_every_blas_pool_starts_with_one_thread():
    # without the variables OpenBLAS would start one thread per core; every BLAS library loaded
    # (numpy's and scipy's own) must report the one thread it was started with
    pinned, threads = _pools(_clean_env())
    assert pinned is True
    assert threads and all(n == 1 for n in threads), threads


def test_the_environment_variable_overrides_the_count_and_children_inherit_it():
    code = ("import os\nfrom flexwing.threads import pin_blas_threads\npin_blas_threads(1)\n"
            "print(os.environ['OPENBLAS_NUM_THREADS'], os.environ['FLEXWING_BLAS_PINNED'])\n")
    out = subprocess.run([sys.executable, "-c", code], env=_clean_env(FLEXWING_BLAS_THREADS="3"),
                         capture_output=True, text=True, check=True).stdout.split()
    assert out == ["3", "3"]


def test_after_numpy_is_loaded_nothing_is_pinned(monkeypatch):
    assert "numpy" in sys.modules  # the test process has loaded it
    monkeypatch.delenv(PINNED, raising=False)
    assert pin_blas_threads(1) is False
    assert PINNED not in os.environ


def test_blas_threads_has_nothing_to_do_for_pools_started_with_that_count(monkeypatch):
    import contextlib

    from flexwing.numerics import blas_threads

    monkeypatch.setenv(PINNED, "1")
    monkeypatch.delenv("FLEXWING_BLAS_THREADS", raising=False)
    assert isinstance(blas_threads(1), contextlib.nullcontext)
    limiter = blas_threads(2)  # another count: threadpoolctl limits the pools
    assert not isinstance(limiter, contextlib.nullcontext)
    with limiter:
        pass


def test_blas_threads_limits_the_pools_and_gives_them_back_each_time(monkeypatch):
    """The pools are found once (threadpoolctl's controller is kept); every limit still reaches them
    all and every exit restores what they had."""
    from threadpoolctl import threadpool_info

    from flexwing.numerics import blas_threads

    monkeypatch.delenv(PINNED, raising=False)
    monkeypatch.delenv("FLEXWING_BLAS_THREADS", raising=False)
    before = [p["num_threads"] for p in threadpool_info() if p["user_api"] == "blas"]
    assert before
    for _ in range(2):
        with blas_threads(1):
            assert all(p["num_threads"] == 1 for p in threadpool_info() if p["user_api"] == "blas")
        assert [p["num_threads"] for p in threadpool_info() if p["user_api"] == "blas"] == before


@pytest.mark.parametrize("value", ["abc", "0", "-2", "1.5"])
def test_a_thread_count_that_is_not_a_whole_number_is_an_input_error(value):
    from flexwing.errors import InputError

    with pytest.raises(InputError, match="FLEXWING_BLAS_THREADS"):
        thread_count(value)


def test_the_command_line_names_a_bad_thread_count_with_exit_code_2():
    run = subprocess.run([sys.executable, "-m", "flexwing", "check", "tang_dowell"], capture_output=True, text=True,
                         env=_clean_env(FLEXWING_BLAS_THREADS="many"))
    assert run.returncode == 2
    assert "FLEXWING_BLAS_THREADS" in run.stderr and "'many'" in run.stderr
    assert "Traceback" not in run.stderr
