"""Flutter benchmark: a 60-speed `nonlinear` flutter sweep of the Goland and the Tang & Dowell
(with store) wings, 20 elements, in-process and as a whole `flexwing flutter` process.

Goal (issue): under 2 s each for the whole process on one core.  The same sweeps with the exact
Theodorsen function (p-k method) are timed beside them, as a ratio to the state-space sweep.  Timings are the best of a
few repeats; the machine is shared, so read them with a grain of salt.  A gust frequency
response (one equilibrium, 401 frequencies) is timed last.
"""

from __future__ import annotations

import subprocess
import sys
import time

import numpy as np


def best(fn, repeat=3):
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return min(out)


def main():
    from flexwing.analysis.flutter import flutter_sweep
    from flexwing.io.case_file import load_case, set_case_value, shipped_cases

    rows = []
    for name, speeds in (("goland", "60:180:60"), ("tang_dowell_store", "5:60:60")):
        case = set_case_value(load_case(shipped_cases()[name]), "wing.elements", 20)
        a, b, n = speeds.split(":")
        U = np.linspace(float(a), float(b), int(n))
        res = flutter_sweep(case, U, approach="nonlinear")
        t = best(lambda: flutter_sweep(case, U, approach="nonlinear"))
        fs = "none" if res.flutter_speed is None else f"{res.flutter_speed:.2f} m/s"
        rows.append(dict(benchmark=f"{name}: 60-speed nonlinear flutter sweep (in-process)", value=t, unit="s",
                         goal="< 2 s", note=f"flutter {fs}"))
        tp = best(lambda: subprocess.run([sys.executable, "-m", "flexwing", "flutter", name, "--approach",
                                          "nonlinear", "--speeds", speeds, "--json"],
                                         check=True, capture_output=True), 2)
        rows.append(dict(benchmark=f"{name}: whole `flexwing flutter` process", value=tp, unit="s", goal="< 2 s",
                         note=f"{case.wing.elements} elements"))
        rp = flutter_sweep(case, U, approach="nonlinear", lift_deficiency="theodorsen")
        tk = best(lambda: flutter_sweep(case, U, approach="nonlinear", lift_deficiency="theodorsen"))
        fs = "none" if rp.flutter_speed is None else f"{rp.flutter_speed:.2f} m/s"
        rows.append(dict(benchmark=f"{name}: the same sweep, exact Theodorsen (p-k)", value=tk, unit="s",
                         goal="(no goal)", note=f"flutter {fs}; {tk / t:.1f} x the state-space sweep"))
    # gust frequency response: one equilibrium, 401 frequencies, rms in von Karman turbulence
    from flexwing.analysis.gust_response import gust_response

    case = load_case(shipped_cases()["tang_dowell_naca0012"])
    kw = dict(speed=20.0, frequencies_hz=np.linspace(0.0, 40.0, 401))
    tg = best(lambda: gust_response(case, **kw))
    tt = best(lambda: gust_response(case, turbulence="von-karman", scale=50.0, **kw))
    rows.append(dict(benchmark="tang_dowell_naca0012: gust response at 20 m/s, 401 frequencies", value=tg, unit="s",
                     goal="(no goal)", note=f"{1e3 * tg / 401:.2f} ms per frequency with the equilibrium"))
    rows.append(dict(benchmark="  the same with rms in von Karman turbulence", value=tt, unit="s", goal="(no goal)",
                     note=f"{tt / tg:.1f} x without (its own integration grid)"))
    return rows


if __name__ == "__main__":
    for r in main():
        print(r)
