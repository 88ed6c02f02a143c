"""Run every benchmark (benchmarks/bench_*.py) and print their tables.

    python benchmarks/run.py            # all
    python benchmarks/run.py structure  # those whose name contains 'structure'
    python benchmarks/run.py speed --baseline OLD/src   # each figure also of the source tree OLD/src
                                                        # (another checkout), and the speed-up

With ``--baseline`` every selected module runs in fresh processes, alternately on this tree and
on the baseline's (the same benchmark file, the baseline's package on the path), ``ROUNDS`` times
each (the figure is the median over the rounds), after the compiled kernels of either tree have
been put in its cache (a cold cache would make its first round run the numpy code), and
the table gains the baseline's figure and the ratio (how many times faster this tree is: the
baseline's time over this one's, or this rate over the baseline's for a unit per second).

Each bench module has ``main() -> list[dict]`` returning rows (name, value, unit, goal,
note); timings are the best of several repeats, and ratios are measured in the same run.
When several modules are selected each runs in a fresh process, so that one module's memory,
caches and threads do not show in another's figures (peak memory is the process's).
"""

from __future__ import annotations

import importlib.util
import os
import sys
from pathlib import Path


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    here = Path(__file__).parent
    files = sorted(here.glob("bench_*.py"))
    baseline = None
    if "--baseline" in argv:
        i = argv.index("--baseline")
        baseline = str(Path(argv[i + 1]).resolve())
        del argv[i:i + 2]
    if "--json" in argv:  # one module, its rows as JSON on the last line (for --baseline)
        argv.remove("--json")
        import json

        f = [f for f in files if f.stem in argv][0]
        rows = _load(f).main() or []
        print(json.dumps(rows, default=float))
        return 0
    if argv:
        files = [f for f in files if f.stem in argv] or [f for f in files if any(a in f.stem for a in argv)]
    if baseline is not None:
        for f in files:
            _compare(f, baseline)
        return 0
    if len(files) > 1:
        import subprocess

        worst = 0
        for f in files:
            worst = max(worst, subprocess.run([sys.executable, __file__, f.stem]).returncode)
        return worst
    for f in files:
        mod = _load(f)
        print(f"\n== {f.stem} ==")
        rows = mod.main()
        if rows:
            _table(rows)
    return 0


def _load(f):
    spec = importlib.util.spec_from_file_location(f.stem, f)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _rows_of(f, src: str | None):
    """The rows of bench module ``f`` run in a fresh process (on the source tree ``src``, if given)."""
    import json
    import os
    import subprocess

    env = dict(os.environ)
    if src is not None:
        env["PYTHONPATH"] = src + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    out = subprocess.run([sys.executable, __file__, f.stem, "--json"], env=env, check=True, capture_output=True,
                         text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


ROUNDS = 2


def _median_rows(runs, key):
    """The rows of the first run with each value the median over the runs (spread: all runs)."""
    import statistics

    out = []
    for r in runs[0]:
        vals = [v for run in runs for x in run if key(x) == key(r) and isinstance(v := x.get("value"), (int, float))]
        r = dict(r)
        if vals and isinstance(r.get("value"), (int, float)):
            r["value"] = statistics.median(vals)
            if len(runs) > 1:
                r["spread"] = " / ".join(str(x.get("spread", "")) for run in runs for x in run if key(x) == key(r))
        out.append(r)
    return out


def _warm(src: str) -> None:
    """Compile the kernels of the source tree ``src`` into its cache first, if it has compiled
    kernels and they are not there yet: otherwise its first round would run the numpy code (the
    default choice while the cache is cold) and the comparison would not be of like with like."""
    import os
    import subprocess

    env = dict(os.environ, PYTHONPATH=src + (os.pathsep + os.environ["PYTHONPATH"] if os.environ.get("PYTHONPATH")
                                             else ""))
    code = ("import importlib.util, sys\n"
            "if importlib.util.find_spec('flexwing.compiled') is None or importlib.util.find_spec('numba') is None:\n"
            "    sys.exit(0)\n"
            "from flexwing import compiled\n"
            "sys.exit(0 if compiled.warm() else 3)\n")
    if subprocess.run([sys.executable, "-c", code], env=env, capture_output=True).returncode == 3:  # cold
        subprocess.run([sys.executable, "-m", "flexwing.analysis.warm_up"], env=dict(env, FLEXWING_KERNELS="numba"),
                       check=True, capture_output=True)


def _compare(f, baseline: str) -> None:
    """Module ``f`` on this tree and on ``baseline``, alternately, with the speed-up of each figure."""
    here = str(Path(__file__).resolve().parent.parent / "src")
    key = lambda r: r.get("benchmark", r.get("name"))  # noqa: E731
    for src in (here, baseline):
        _warm(src)
    runs_new, runs_old = [], []
    for _ in range(ROUNDS):  # alternately, so that both see the same load on the machine
        runs_new.append(_rows_of(f, here))
        runs_old.append(_rows_of(f, baseline))
    new, old = _median_rows(runs_new, key), _median_rows(runs_old, key)
    before = {key(r): r for r in old}
    rows = []
    for r in new:
        # a row may name the baseline's row it is measured against (another way to the same result)
        b = before.get(r.get("compare_to", key(r)))
        r = {k: v for k, v in r.items() if k != "compare_to"}
        if b is not None and isinstance(b.get("value"), (int, float)) and isinstance(r.get("value"), (int, float)):
            r["before"] = float(b["value"])
            r["before spread"] = b.get("spread", "")
            rate = "/s" in str(r.get("unit", ""))
            timed = rate or str(r.get("unit", "")) in ("s", "ms", "us")  # an error in % is no speed
            if timed and r["value"] and b["value"]:
                r["speed-up"] = f"{(r['value'] / b['value'] if rate else b['value'] / r['value']):.2f}x"
        rows.append(r)
    print(f"\n== {f.stem} (baseline: {baseline}) ==")
    _table(rows)


def _table(rows):
    rows = [{k: v for k, v in r.items() if k != "compare_to"} for r in rows]
    heads = []
    for r in rows:  # the columns each bench returns, in order of first appearance
        heads += [k for k in r if k not in heads]
    cells = [heads] + [[str(r.get(h, "")) if not isinstance(r.get(h), float) else f"{r[h]:.4g}" for h in heads]
                       for r in rows]
    w = [max(len(c[i]) for c in cells) for i in range(len(heads))]
    for k, c in enumerate(cells):
        print("  ".join(x.ljust(wi) for x, wi in zip(c, w)))
        if k == 0:
            print("  ".join("-" * wi for wi in w))


def table_on_one_thread(rows):
    """The table, then the machine it ran on (for the benches that pin BLAS to one thread)."""
    import numpy as np

    _table(rows)
    print(f"\npython {sys.version.split()[0]}, numpy {np.__version__}, BLAS one thread; "
          f"{os.cpu_count()} cores visible, load average {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    raise SystemExit(main())
