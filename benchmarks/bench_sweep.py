"""Sweep benchmark: speed-up of 2 local workers over the serial loop for a 40-point flutter
sweep, and the cost each task adds on each backend.

The sweep: the Tang & Dowell wing with its tip store (10 elements), flutter by the linear
approach over 5-50 m/s (23 speeds, refined to 0.01 m/s), on an 8 x 5 grid of store position x
store mass.  Goal (issue): speed-up >= 1.8 on 2 workers.

Per-task overhead = (wall time x workers - time inside the tasks) / tasks, for 200 tiny tasks
(one mode of a 4-element wing, about a millisecond each) on an already running backend: what a
point costs beyond its own computation (serialisation, scheduling, transfer, bookkeeping).

    python benchmarks/bench_sweep.py        (or python benchmarks/run.py sweep)
"""

from __future__ import annotations

import time

import numpy as np

WORKERS = 2


def _timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def _same(res, serial) -> str:
    same = all(np.array_equal(res.outputs[k], serial.outputs[k], equal_nan=True)
               for k in ("flutter_speed", "flutter_frequency_hz", "divergence_speed"))
    return "" if same else "; NOT the serial numbers"


def _overhead(res, wall: float, workers: int) -> float:
    return (wall * workers - np.nansum(res.seconds)) / res.size


def _flutter_grid():
    from flexwing.analysis.sweep import Flutter
    from flexwing.io.case_file import load_case, set_case_value

    case = set_case_value(load_case("tang_dowell_store"), "wing.elements", 10)
    vary = {"store.0.eta": np.linspace(0.3, 1.0, 8).tolist(), "store.0.mass": np.linspace(0.02, 0.06, 5).tolist()}
    return case, vary, Flutter(speeds=np.linspace(5.0, 50.0, 23).tolist(), approach="linear")


def _serial_single_threaded() -> float:
    """Wall time of the serial sweep in a fresh process whose BLAS has one thread."""
    import json
    import os
    import subprocess
    import sys

    from flexwing.analysis.sweep import SINGLE_THREADED

    out = subprocess.run([sys.executable, __file__, "--serial"], env={**os.environ, **SINGLE_THREADED},
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out.splitlines()[-1])["wall"]


def main():
    import flexwing.analysis.sweep as S
    from flexwing.analysis.sweep import Modes, sweep
    from flexwing.io.case_file import set_case_value

    case, vary, flutter = _flutter_grid()
    tiny_case = set_case_value(case, "wing.elements", 4)
    tiny_vary = {"section.GJ": np.linspace(0.8, 1.2, 200).tolist()}
    tiny = Modes(n=1, undeformed=True)
    rows = []

    t_plain, serial = _timed(lambda: sweep(case, vary, flutter, workers=1))
    n_found = int(np.isfinite(serial.outputs["flutter_speed"]).sum())
    rows.append(dict(benchmark="40-point flutter sweep, serial in this process", value=t_plain, unit="s", goal="",
                     note=f"BLAS threads as this process has them; flutter found at {n_found} of 40 points"))
    t_serial = _serial_single_threaded()
    rows.append(dict(benchmark="same, serial, one BLAS thread (as each worker has)", value=t_serial, unit="s",
                     goal="", note="the baseline of the speed-ups below"))
    t_tiny_serial, tiny_serial = _timed(lambda: sweep(tiny_case, tiny_vary, tiny, workers=1))
    serial_overhead = _overhead(tiny_serial, t_tiny_serial, 1)

    if S.has_dask():
        from distributed import Client, LocalCluster

        t_dask, res = _timed(lambda: sweep(case, vary, flutter, workers=WORKERS))
        rows.append(dict(benchmark=f"same on {WORKERS} local Dask workers, cluster start included", value=t_dask,
                         unit="s", goal="", note=f"speed-up {t_serial / t_dask:.2f}{_same(res, serial)}"))
        t_start, cluster = _timed(lambda: LocalCluster(n_workers=WORKERS, threads_per_worker=1, processes=True,
                                                       host="127.0.0.1", dashboard_address=None))
        with cluster, Client(cluster) as client:
            sweep(tiny_case, {"section.GJ": [1.0, 1.1]}, tiny, client=client)  # workers warm (imports)
            t_run, res = _timed(lambda: sweep(case, vary, flutter, client=client))
            rows.append(dict(benchmark=f"same on a running {WORKERS}-worker LocalCluster", value=t_run, unit="s",
                             goal=">= 1.8x serial", note=f"speed-up {t_serial / t_run:.2f}{_same(res, serial)}"))
            rows.append(dict(benchmark="LocalCluster start", value=t_start, unit="s", goal="", note=""))
            t_tiny, res = _timed(lambda: sweep(tiny_case, tiny_vary, tiny, client=client))
            rows.append(dict(benchmark="per-task overhead, Dask LocalCluster",
                             value=1e3 * _overhead(res, t_tiny, WORKERS), unit="ms", goal="",
                             note=f"{res.size} tasks of {1e3 * np.nanmean(res.seconds):.2f} ms"))
    else:
        rows.append(dict(benchmark="Dask", value=float("nan"), unit="", goal="",
                         note="not installed: pip install 'flexwing[cluster]'"))

    real = S.has_dask
    S.has_dask = lambda: False  # the fallback without Dask
    try:
        t_pool, res = _timed(lambda: sweep(case, vary, flutter, workers=WORKERS))
    finally:
        S.has_dask = real
    rows.append(dict(benchmark=f"same on {WORKERS} local processes (no Dask), start included", value=t_pool, unit="s",
                     goal="", note=f"speed-up {t_serial / t_pool:.2f}{_same(res, serial)}"))
    with S._process_pool(WORKERS) as pool:
        list(pool.map(abs, range(WORKERS)))  # processes started
        sweep(tiny_case, {"section.GJ": [1.0, 1.1]}, tiny, client=pool)
        t_tiny, res = _timed(lambda: sweep(tiny_case, tiny_vary, tiny, client=pool))
    rows.append(dict(benchmark="per-task overhead, process pool", value=1e3 * _overhead(res, t_tiny, WORKERS),
                     unit="ms", goal="", note=f"{res.size} tasks of {1e3 * np.nanmean(res.seconds):.2f} ms"))
    rows.append(dict(benchmark="per-task overhead, serial (bookkeeping only)", value=1e3 * serial_overhead, unit="ms",
                     goal="", note="grid, validation, result assembly"))
    return rows


if __name__ == "__main__":
    import sys
    from pathlib import Path

    if sys.argv[1:] == ["--serial"]:
        import json

        from flexwing.analysis.sweep import sweep

        case, vary, flutter = _flutter_grid()
        wall, _ = _timed(lambda: sweep(case, vary, flutter, workers=1))
        print(json.dumps({"wall": wall}))
        raise SystemExit(0)

    sys.path.insert(0, str(Path(__file__).parent))
    from run import _table

    _table(main())
