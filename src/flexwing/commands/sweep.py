"""``flexwing sweep``: one analysis over a grid of case-file values, on local cores or a Dask cluster."""

from __future__ import annotations

import sys
import warnings
from contextlib import ExitStack

import numpy as np

from flexwing.commands._common import (
    COUNT, DURATION, SPEED, TIME_STEP, Bounds, add_case_argument, add_number, add_range, case_heading, load_case_arg,
    parse_range, print_json, print_table, require_clamped,
)
from flexwing.commands._output import check_outputs, save_result
from flexwing.commands._progress import command_progress
from flexwing.errors import ConvergenceError, InputError

ANALYSES = ("modes", "static", "flutter", "simulate")


def register(sub) -> None:
    p = sub.add_parser("sweep", help="an analysis over a grid of case values (store position, stiffness, ...)",
                       description="Run an analysis at every point of a grid of case-file values; the points run "
                                   "in parallel on the local cores or on a Dask cluster.")
    add_case_argument(p)
    p.add_argument("--vary", action="append", metavar="KEY=SPEC", required=True,
                   help="a case key and its values: start:stop:count (both ends included) or a comma list, "
                        "e.g. store.0.eta=0.25:1:16; several --vary make a full grid")
    p.add_argument("--zip", action="store_true", help="pair the --vary lists (same lengths) instead of a full grid")
    p.add_argument("--analysis", required=True, choices=ANALYSES, help="what to compute at each point")
    a = p.add_argument_group("analysis options")
    add_number(a, "--n", bounds=COUNT, help="modes: number of modes (default 6)")
    a.add_argument("--undeformed", action="store_true", help="modes: about the undeformed wing")
    add_number(a, "--speed", bounds=SPEED,
               help="static: airspeed (m/s; default each case's flight.speed); simulate: airspeed")
    a.add_argument("--linear-structure", action="store_true", help="static: small-displacement structure")
    add_range(a, "--speeds", bounds=SPEED, min_count=2, increasing=True, help="flutter: speed sweep (m/s)")
    a.add_argument("--approach", choices=["linear", "self-weight", "nonlinear", "incremental"],
                   help="flutter: prestress of the linearisation (default nonlinear)")
    add_number(a, "--u0", bounds=SPEED, help="flutter: prestress speed (m/s) of the incremental approach")
    add_number(a, "--modes", bounds=COUNT, help="flutter: number of modes to track (default 8)")
    add_number(a, "--tolerance", bounds=Bounds(0.0, 10.0, low_open=True, unit="m/s"),
               help="flutter: speed tolerance (m/s, default 0.01)")
    add_number(a, "--t-end", bounds=DURATION, help="simulate: duration (s)")
    add_number(a, "--dt", bounds=TIME_STEP, help="simulate: time step (s), at most --t-end")
    a.add_argument("--perturb", action="append", metavar="KIND=VALUE",
                   help="simulate: initial perturbation, e.g. tip-velocity=0.1 (repeatable)")
    w = p.add_mutually_exclusive_group()
    add_number(w, "--workers", bounds=Bounds(1, 1024, integer=True),
               help="local worker processes (default: all cores; 1 = no parallelism)")
    w.add_argument("--scheduler", metavar="ADDRESS", help="a running Dask scheduler, e.g. tcp://host:8786")
    p.add_argument("--out", metavar="DIR", help="keep every finished point in this folder, and the result files "
                                                "(sweep.nc, sweep.csv, sweep.json, sweep.case.toml)")
    p.add_argument("--resume", action="store_true", help="finish the sweep in --out, reusing its finished points")
    p.add_argument("--json", action="store_true", help="print one JSON document")
    p.set_defaults(func=run_sweep)


def parse_vary(items: list[str]) -> dict[str, list]:
    """``KEY=SPEC`` strings to {key: values}; SPEC is numeric (``parse_range``) or a list of names."""
    vary = {}
    for item in items:
        key, sep, spec = item.partition("=")
        key, spec = key.strip(), spec.strip()
        if spec.startswith("["):
            raise InputError("--vary", f"{key}: a key whose value is a list cannot be varied (SPEC is split at its "
                             f"commas), got {spec!r}", value=item,
                             hint="vary one of its entries (e.g. damping.ratios.0=0.01,0.02), or run each list")
        if not sep or not key or not spec:
            raise InputError("--vary", f"cannot read {item!r}", value=item,
                             hint="write KEY=SPEC, e.g. store.0.eta=0.25:1:16 or section.GJ=0.8,0.9,1.0")
        if key in vary:
            raise InputError("--vary", f"{key} is varied twice", value=item)
        try:
            values = parse_range(spec, key).tolist()
            if not any(c in spec for c in ".eEnN"):  # integers as written (wing.elements=6,8)
                values = [int(v) for v in values] if all(float(v).is_integer() for v in values) else values
        except InputError:
            if ":" in spec:
                raise
            values = [v.strip() for v in spec.split(",") if v.strip()]  # names, e.g. aero.model=steady,riso
            values = [{"true": True, "false": False}.get(v, v) for v in values]  # switches: ...=false,true
        vary[key] = values
    return vary


def analysis_from_args(args):
    from flexwing.studies.sweep import analysis_named

    options = {"n": args.n, "undeformed": args.undeformed or None, "speed": args.speed,
               "linear_structure": args.linear_structure or None, "approach": args.approach, "u0": args.u0,
               "n_modes": args.modes, "tolerance": args.tolerance, "t_end": args.t_end, "dt": args.dt,
               "perturbation": args.perturb}
    if args.speeds is not None:
        options["speeds"] = args.speeds.tolist()
    if args.u0 is not None and args.approach != "incremental":
        raise InputError("--u0", "applies only with --approach incremental", value=args.u0,
                         hint="add --approach incremental, or leave --u0 out")
    if args.t_end is not None and args.dt is not None and args.dt > args.t_end:
        raise InputError("--dt", f"the time step {args.dt:g} s is longer than --t-end {args.t_end:g} s", value=args.dt)
    return analysis_named(args.analysis, **{k: v for k, v in options.items() if v is not None})


def run_sweep(args) -> int:
    from flexwing.studies.sweep import sweep

    analysis = analysis_from_args(args)
    check_outputs(args)
    case = load_case_arg(args)
    if args.perturb:
        from flexwing.commands.transient import parse_perturbations

        parse_perturbations(args.perturb, "--perturb", case)  # finite and within its limit, before any point runs
    vary = parse_vary(args.vary)
    if args.analysis in ("static", "flutter"):
        require_clamped(case, args, f"a {args.analysis} sweep", "--analysis simulate flies the free aircraft")
    if args.speed is not None and "flight.speed" in vary:  # the option would take the swept key's place
        raise InputError("--speed", "the sweep varies flight.speed: --speed would replace it at every point",
                         value=args.speed, hint="leave --speed out")
    progress = command_progress(args, "sweep", out=args.out)
    with ExitStack() as stack:
        stage = []

        def on_progress(status):
            if status.record is None:  # the start
                earlier = f", {status.reused} done earlier" if status.reused else ""
                progress.say(f"{_points(status.total)}{earlier}, {status.to_compute} to compute {status.where}")
                stage.append(stack.enter_context(progress.stage(f"{analysis.name} sweep", status.to_compute, "points")))
            else:
                values = ", ".join(f"{k} = {v:g}" if isinstance(v, float) else f"{k} = {v}"
                                   for k, v in _point(vary, args.zip, status.record.index).items())
                stage[0].advance(note=values)

        result = sweep(case, vary, analysis, zip=args.zip, workers=args.workers, scheduler=args.scheduler,
                       out=args.out, resume=args.resume, progress=on_progress)
    save_result(args, "sweep", result.to_document(), result=result, case=case)
    if args.json:
        print_json(result.to_document())
    else:
        title = f"{case_heading(case, args)}: {analysis.name} sweep, {_points(result.size)}"
        if result.reused.any():
            title += f" ({int(result.reused.sum())} from the earlier run)"
        print_table(*table(result), title=title)
    if args.out and not args.json:
        print(f"results in {args.out}/sweep.nc, sweep.csv and sweep.json", file=sys.stderr)
    for keys in result.unchanged_keys():
        text = (f"no output changes with {' and '.join(keys)} (every converged point gives the same numbers to the "
                f"last bit): the {analysis.name} analysis may not read {'them' if len(keys) > 1 else 'it'}")
        warnings.warn(text, UserWarning, stacklevel=1)  # on stderr, also with --json
        progress.say(f"warning: {text}", to_stream=False)  # and in the log
    if result.failed.any():
        bad = np.flatnonzero(result.failed.ravel())
        first = result.point_values(int(bad[0]))
        where = ", ".join(f"{k} = {v:g}" if isinstance(v, float) else f"{k} = {v}" for k, v in first.items())
        raise ConvergenceError(f"{bad.size} of {_points(result.size)} failed (first at {where}: "
                               f"{result.messages.ravel()[bad[0]]}); the other points were reported")
    return 0


def _point(vary: dict, zipped: bool, flat: int) -> dict:
    """The varied values of the point of flat index ``flat`` (for progress notes)."""
    keys = list(vary)
    if zipped:
        return {k: vary[k][flat] for k in keys}
    idx = np.unravel_index(flat, tuple(len(v) for v in vary.values()))
    return {k: vary[k][i] for k, i in zip(keys, idx)}


def _points(n: int) -> str:
    return f"{n} point" + ("" if n == 1 else "s")


def table(result) -> tuple[list[str], list[list]]:
    """Headers and rows for the terminal: the varied values, then the outputs (a modes sweep's
    frequencies with their kinds, "2.302 flap1"), and a note for failed points."""
    heads = list(result.keys)
    names = [o.name for o in result.output_specs]
    modes = {"frequency_hz", "kind", "order"} <= set(names)
    if modes:
        n = result.outputs["frequency_hz"].shape[-1]
        heads += [f"mode {j + 1} (Hz)" for j in range(n)]
    else:
        heads += result.columns
    heads.append("note")
    rows = []
    for flat in range(result.size):
        idx = np.unravel_index(flat, result.shape)
        row = list(result.point_values(flat).values())
        if modes:
            f, k, o = (result.outputs[x][idx] for x in ("frequency_hz", "kind", "order"))
            row += [f"{fj:.5g} {kj}{oj}" if kj else "-" for fj, kj, oj in zip(f, k, o)]
        else:
            for spec in result.output_specs:
                v = result.outputs[spec.name][idx]
                row += list(v) if spec.axis else [v]
        note = f"failed: {result.messages[idx]}" if result.failed[idx] else result.messages[idx]
        row.append(note if len(note) <= 72 else note[:71] + "…")
        rows.append(row)
    return heads, rows
