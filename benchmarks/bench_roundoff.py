"""How much of ``flexwing reproduce`` survives a change of round-off size: the tables of one run
against those of runs whose every static equilibrium is moved by about one unit in the last place
(``SIZE`` m or rad on each unknown, random, after Newton has converged), table by table.

    python benchmarks/run.py roundoff                       # the quick settings (three runs, 1.5 min)
    FLEXWING_BENCH_FULL=1 python benchmarks/run.py roundoff # the full runs docs/validation.md is made of (5 min)

A change that is meant to leave the physics as it is but changes the arithmetic (another order of
a sum, compiled code in place of numpy, another factorisation) moves the equilibria by that much.
Each row is one table of the run: the largest relative change of any of its numbers, and where.
A table whose numbers move by more than the contract's 1e-8 here cannot keep them to 1e-8 under
any such change; only the same arithmetic, bit for bit, does.  Numbers found by an iteration to a
tolerance (a crossing refined to 0.01 m/s, a corrector's 1e-5 rad, the steps a continuation
takes) move by up to that tolerance; differences of close numbers (the difference and percent
columns) move most, relative to themselves.
"""

from __future__ import annotations

import csv
import os
import tempfile
from pathlib import Path

import numpy as np

#: the size of the move of each unknown of a converged equilibrium (m or rad): one unit in the
#: last place of a coordinate of about 1 m is 2.2e-16
SIZE = 2e-16
#: the random moves tried, each a run of its own (the table keeps the largest change over them:
#: where a continuation's steps land depends on the draw)
SEEDS = (7, 8)


def _run(folder: Path, quick: bool, seed: int | None):
    """One run of reproduce into ``folder``, its static equilibria moved by the draw ``seed``
    (none: as they are)."""
    import flexwing.analysis.static as static
    import flexwing.analysis.trim as trim
    import flexwing.solvers.newton as newton
    from flexwing.studies.reproduce import reproduce

    original = newton.solve_with_load_stepping
    rng = np.random.default_rng(seed)

    def moved(problem, state0, options, *, start=0.0):
        state, report = original(problem, state0, options, start=start)
        if report.converged:
            n = np.asarray(problem.residual(state, 1.0)[0]).shape
            state = problem.update(state, SIZE * rng.standard_normal(n))
        return state, report

    patched = [(m, "solve_with_load_stepping") for m in (newton, static, trim)]
    saved = [getattr(m, a) for m, a in patched]
    try:
        if seed is not None:
            for m, a in patched:
                setattr(m, a, moved)
        return reproduce(str(folder), quick=quick)
    finally:
        for (m, a), f in zip(patched, saved):
            setattr(m, a, f)


def _numbers(path: Path):
    """({(row, column): float}, row labels) of a CSV table: every number, by its place (a row's
    label, its first cell, may itself be a number that moves)."""
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    out, labels = {}, []
    for i, r in enumerate(rows[1:]):
        labels.append(r[0] if r else "")
        for head, cell in zip(rows[0], r):
            try:
                out[(i, head)] = float(cell)
            except ValueError:
                pass
    return out, labels


def _difference(head: str) -> bool:
    """A column of differences between close numbers (flexwing against a reference, in % or not)."""
    return "diff" in head or "difference" in head or head.endswith("_pct")


def compare(a_dir: Path, b_dir: Path):
    """Rows (table, worst relative change, where) of the tables of two runs."""
    rows = []
    for fa in sorted((a_dir / "tables").glob("*.csv")):
        fb = b_dir / "tables" / fa.name
        if not fb.exists():
            rows.append(dict(benchmark=fa.stem, value=float("nan"), unit="relative", goal="<= 1e-8",
                             note="missing in the second run"))
            continue
        (na, labels), (nb, _) = _numbers(fa), _numbers(fb)
        scale = {}  # each column's largest number: a value of round-off size beside it (a twist at
        for (_, head), x in na.items():  # rest) is measured against 1e-6 of it, not against itself
            if np.isfinite(x):
                scale[head] = max(scale.get(head, 0.0), abs(x))
        worst, where, worst_plain = 0.0, "", 0.0
        for k, x in na.items():
            y = nb.get(k)
            if y is None or x == y or not (np.isfinite(x) and np.isfinite(y)):
                continue
            d = abs(x - y) / max(abs(x), abs(y), 1e-6 * scale[k[1]])
            if d > worst:
                worst, where = d, f"{k[1]} of {labels[k[0]][:40]}"
            if not _difference(k[1]):
                worst_plain = max(worst_plain, d)
        rows.append(dict(benchmark=fa.stem, value=worst, unit="relative", goal="<= 1e-8",
                         note=(f"worst: {where}; without the difference columns {worst_plain:.2g}" if worst else
                               "bit for bit")))
    return rows


def main():
    quick = not os.environ.get("FLEXWING_BENCH_FULL")
    with tempfile.TemporaryDirectory() as tmp:
        ref = Path(tmp) / "as-is"
        _run(ref, quick, None)
        worst = {}
        for seed in SEEDS:
            moved = Path(tmp) / f"moved-{seed}"
            _run(moved, quick, seed)
            for r in compare(ref, moved):
                k = r["benchmark"]
                if k not in worst or r["value"] > worst[k]["value"] or not np.isfinite(r["value"]):
                    worst[k] = dict(r, note=f"{r['note']} (draw {seed})" if r["value"] else r["note"])
    label = "quick" if quick else "full"
    return [dict(r, benchmark=f"{label}: {k}") for k, r in worst.items()]


if __name__ == "__main__":
    from run import _table

    _table(main())
