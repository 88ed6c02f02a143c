"""After the warm-up (flexwing.analysis.warm_up, what an install's first command starts in the
background), the shipped cases' commands find every compiled kernel they call in numba's cache:
none compiles in the user's command.  A kernel or signature the warm-up does not reach would be
compiled inside the first command that meets it, seconds of a command that otherwise takes one
(the first 20-element static solve compiled Newton at rest in one call, 4 s, before the warm-up
took a 20-element wing).  In a cache of its own, so that no other test can have filled it."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

pytest.importorskip("numba")

COMMANDS = [
    ["modes", "tang_dowell_store"],
    ["static", "tang_dowell_store", "--speed", "20"],
    ["flutter", "tang_dowell_store", "--speeds", "10:20:3"],
    ["simulate", "tang_dowell_store", "--speed", "20", "--t-end", "0.01"],
    ["flutter", "goland", "--speeds", "100:200:3"],
    ["static", "pazy", "--speeds", "10:30:3"],
    ["flutter", "pazy", "--speeds", "30:50:3"],
    ["flutter", "pazy", "--speeds", "30:50:3", "--set", "aero.induced=none"],
    ["trim", "hale"],
]


@pytest.mark.slow
def test_no_command_on_the_shipped_cases_compiles_after_the_warm_up(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"), FLEXWING_KERNELS="numba", MPLBACKEND="Agg")
    env.pop("NUMBA_DEBUG_CACHE", None)
    subprocess.run([sys.executable, "-m", "flexwing.analysis.warm_up"], env=env, check=True, cwd=tmp_path,
                   capture_output=True, timeout=600)
    env["NUMBA_DEBUG_CACHE"] = "1"
    for argv in COMMANDS:
        run = subprocess.run([sys.executable, "-m", "flexwing", *argv], env=env, cwd=tmp_path, capture_output=True,
                             text=True, timeout=300)
        assert run.returncode == 0, (argv, run.stderr[-2000:])
        saved = [line for line in (run.stdout + run.stderr).splitlines() if "data saved" in line]
        loaded = [line for line in (run.stdout + run.stderr).splitlines() if "data loaded" in line]
        assert loaded, argv  # the compiled code ran
        assert not saved, (argv, saved)
