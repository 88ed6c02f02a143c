"""Bifurcation diagrams by brute force: the limit-cycle amplitude versus speed from time marching.

:func:`bifurcation_sweep` marches the nonlinear wing (:func:`flexwing.analysis.transient.simulate`)
at a sequence of speeds, up the range and back down, each run starting from the previous run's
final state, so that sub-critical branches and hysteresis show; the end of each record is
classified by :func:`flexwing.results.limit_cycle.detect_limit_cycle`.  With a folder every run is
written as it goes and the sweep resumes where it stopped: ``sweep_inputs.json`` holds a digest of
what the sweep is (the case, the speeds and directions, the time marching's options), and a
resume with other inputs is refused, so that no run of another sweep is taken for one of this.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import replace
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from flexwing.analysis.transient import simulate
from flexwing.errors import InputError
from flexwing.io.history import HistoryWriter, load_history, write_json
from flexwing.results.limit_cycle import BifurcationPoint, BifurcationResult

__all__ = ["bifurcation_sweep"]


def bifurcation_sweep(case, speeds: Sequence[float], *, t_end: float, dt: float = 1e-3, model: str | None = None,
                      perturbation="tip-velocity=0.05", start_perturbation=None,
                      directions: Sequence[str] = ("up", "down"),
                      window: float = 0.4, keep_histories: bool = False,
                      progress: Callable[[BifurcationPoint], None] | None = None, out=None, resume: bool = False,
                      **simulate_options) -> BifurcationResult:
    """LCO amplitude versus speed, up then down; each run starts from the previous final state.

    The first run starts from the static equilibrium; ``perturbation`` is added to the start of
    every run (keep it small: it only has to wake an instability).  A run that fails (no
    convergence: divergence or an unbounded response) is reported and the next speed starts
    again from its static equilibrium.  ``start_perturbation`` (default: ``perturbation``)
    replaces ``perturbation`` for the runs that start from the static equilibrium: a large one
    there reaches a weakly growing branch in a fraction of the time.

    With ``out`` (a folder) every run is written as it goes into its own sub-folder
    (:mod:`flexwing.io.history`) and ``bifurcation.json`` is rewritten (atomically) after each
    finished run; ``resume=True`` reloads the finished runs, continues an interrupted one and
    computes the rest, giving the same numbers as an uninterrupted sweep.
    """
    speeds = np.asarray(speeds, float)
    if speeds.ndim != 1 or speeds.size < 1 or np.any(speeds <= 0):
        raise InputError("speeds", "need one or more positive speeds", value=speeds.tolist())
    for d in directions:
        if d not in ("up", "down"):
            raise InputError("directions", f"unknown direction {d!r}", hint="up, down")
    up_speeds = np.sort(speeds)
    if out is not None:
        _check_inputs(Path(out), resume, case, dict(
            speeds=up_speeds.tolist(), directions=list(directions), t_end=t_end, dt=dt, model=model,
            perturbation=repr(perturbation), start_perturbation=repr(start_perturbation), window=window,
            options={k: repr(v) for k, v in sorted(simulate_options.items())}))
    points_of = {"up": [], "down": []}
    hists = []
    prev = None
    for d in directions:
        seq = up_speeds if d == "up" else up_speeds[::-1]
        if d == "down" and "up" in directions and seq.size > 1:
            seq = seq[1:]  # the top speed was the up sweep's last run
        for U in seq:
            k = len(points_of["up"]) + len(points_of["down"])  # runs so far: names the run's folder
            run_dir = None if out is None else Path(out) / f"{k:02d}_{d}_{U:g}"
            if run_dir is not None and resume and (run_dir / "summary.json").exists():
                h = load_history(run_dir)  # finished before the interruption
            else:
                writer = None if run_dir is None else HistoryWriter(run_dir)
                kick = perturbation if prev is not None or start_perturbation is None else start_perturbation
                h = simulate(case, speed=float(U), t_end=t_end, dt=dt, model=model, perturbation=kick,
                             initial=prev, writer=writer, resume=resume, **simulate_options)
            lc = h.limit_cycle(window=window)
            p = BifurcationPoint(float(U), d, lc, h.converged, h.message)
            points_of[d].append(p)
            if keep_histories:
                hists.append(h)
            prev = h if h.converged else None
            if out is not None:
                write_json(Path(out) / "bifurcation.json",
                           BifurcationResult(tuple(points_of["up"]), tuple(points_of["down"])).as_dict())
            if progress is not None:
                progress(p)
    return BifurcationResult(tuple(points_of["up"]), tuple(points_of["down"]), tuple(hists))


INPUTS = "sweep_inputs.json"


def _check_inputs(folder: Path, resume: bool, case, inputs: dict) -> None:
    """Write (or, resuming, compare) the digest of what the sweep in ``folder`` is."""
    h = hashlib.sha256(repr(replace(case, source="")).encode())
    h.update(json.dumps(inputs, sort_keys=True).encode())
    doc = {"digest": h.hexdigest(), "speeds": inputs["speeds"], "directions": inputs["directions"]}
    path = folder / INPUTS
    if resume and path.exists():
        try:
            old = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            old = {}
        if old.get("digest") != doc["digest"]:
            raise InputError("--resume", f"the folder {str(folder)!r} holds a limit-cycle sweep of other inputs "
                             f"(speeds {old.get('speeds')}, directions {old.get('directions')}; or another case or "
                             "time-marching options)", value=str(folder),
                             hint="resume with exactly the arguments of the interrupted sweep, or another --out")
        return
    folder.mkdir(parents=True, exist_ok=True)
    write_json(path, doc)
