"""``flexwing trim``: steady level flight (or a pull-up) of a free aircraft, or its climb or glide."""

from __future__ import annotations

import numpy as np

from flexwing.commands._common import (
    SPEED_POSITIVE, Bounds, add_case_argument, add_number, add_range, case_heading, load_case_arg, print_json,
    print_table, require_free, span_text,
)
from flexwing.commands._output import check_outputs, save_result
from flexwing.commands._progress import command_progress
from flexwing.errors import ConvergenceError, InputError

#: load factors of a steady pull-up (n = 1: level flight)
LOAD_FACTOR = Bounds(0.0, 10.0, low_open=True)


def register(sub) -> None:
    p = sub.add_parser("trim", help="steady level flight (or a pull-up) of a free aircraft: attitude, thrust, "
                                    "control; without a thrust to trim, its climb or glide")
    add_case_argument(p)
    add_number(p, "--speed", bounds=SPEED_POSITIVE, help="airspeed (m/s); default: the case's flight.speed")
    add_range(p, "--speeds", bounds=SPEED_POSITIVE, help="trims over speeds (m/s)")
    add_number(p, "--load-factor", bounds=LOAD_FACTOR, default=1.0,
               help="load factor n of a steady pull-up (default 1: level flight)")
    p.add_argument("--rigid", action="store_true", help="the aircraft made rigid (for comparison)")
    p.add_argument("--json", action="store_true", help="print one JSON document")
    p.add_argument("--out", help="write the result files into this folder")
    p.add_argument("--plot", metavar="FILE.png", help="draw the trimmed aircraft (.png, .svg or .pdf)")
    p.set_defaults(func=run_trim)


def trim_document(res) -> dict:
    """The ``trim --json`` document of one trim."""
    ref = res.state.p[res.beam.topology.roots[0]] if res.beam.topology.roots.size else None
    return {
        "converged": res.converged,
        "speed": res.speed,
        "load_factor": res.load_factor,
        "rigid": res.rigid,
        "alpha_deg": res.alpha_deg,
        "path_angle_deg": res.path_angle_deg,
        "glide_ratio": res.glide_ratio,
        "sink_rate": res.sink_rate,
        "thrust": dict(res.thrust),
        "controls": dict(res.controls),
        "pitch_rate": res.pitch_rate,
        "imbalance": dict(res.imbalance),
        "iterations": res.iterations,
        "message": res.message,
        "members": _members(res, ref),
    }


def _members(res, ref_quat) -> list[dict]:
    """Each member's shape relative to the body: displacements in global axes, twist about the
    deformed span axis less the body's pitch (the elastic twist)."""
    out = []
    for m in res.members:
        out.append({"name": m.name, "eta": m.eta, "displacement": m.displacement,
                    "twist_deg": np.asarray(m.twist_deg) - (res.alpha_deg - res.case.flight.root_aoa_deg)})
    return out


def run_trim(args) -> int:
    from flexwing.analysis.trim import trim, trim_path

    if args.speeds is not None and args.speed is not None:
        raise InputError("--speed", "give either --speed or --speeds, not both")
    check_outputs(args)
    case = load_case_arg(args)
    require_free(case, args, option=None)
    if args.load_factor != 1.0 and case.flight.path_angle_deg:
        raise InputError("--load-factor", "a pull-up is trimmed on a level path: flight.path_angle_deg is "
                         f"{case.flight.path_angle_deg:g} deg", value=args.load_factor,
                         hint="leave --load-factor out for the straight climb or descent, or set the path angle to 0")
    heading = case_heading(case, args) + (" (rigid)" if args.rigid else "")
    if args.speeds is not None:
        progress = command_progress(args, "trim", out=args.out)
        with progress.stage("trim", len(args.speeds), "speeds") as stage:
            path = trim_path(case, args.speeds, load_factor=args.load_factor, rigid=args.rigid,
                             progress=lambda r: stage.advance(note=f"{r.speed:g} m/s"))
        doc = {"path": [trim_document(r) for r in path]}
        save_result(args, "trim_path", doc, result=path, case=case)
        if args.plot:
            from flexwing.plot.static import plot_trim_path

            plot_trim_path(path, file=args.plot)
        if args.json:
            print_json(doc)
        else:
            names = list(path[0].thrust) + list(path[0].controls)
            glide = "path_angle" in path[0].trimmed or bool(path[0].path_angle_deg)
            print_table(["U (m/s)", "converged", "alpha (deg)"] + (["path (deg)", "L/D", "sink (m/s)"] if glide else [])
                        + [f"{n} ({'N' if n in path[0].thrust else 'deg'})" for n in names],
                        [[r.speed, r.converged, r.alpha_deg]
                         + ([r.path_angle_deg, r.glide_ratio, r.sink_rate] if glide else [])
                         + [r.thrust.get(n, r.controls.get(n)) for n in names] for r in path],
                        title=f"{heading}: trim over {span_text(args.speeds, 'm/s')}"
                              + (f", load factor {args.load_factor:g}" if args.load_factor != 1 else ""))
        failed = [r.speed for r in path if not r.converged]
        if failed:
            raise ConvergenceError(f"trim did not converge at {len(failed)} speed(s): "
                                   f"{', '.join(f'{u:g}' for u in failed)} m/s; the converged points were reported")
        return 0
    res = trim(case, speed=args.speed, load_factor=args.load_factor, rigid=args.rigid)
    doc = trim_document(res)
    save_result(args, "trim", doc, result=res, case=case)
    if args.plot and res.converged:
        from flexwing.plot.wing3d import plot_wing

        plot_wing(res.equilibrium, file=args.plot, case=case)
    if args.json:
        print_json(doc)
    else:
        print(f"{heading}: trim, {_flight_text(res)} at U = {res.speed:g} m/s")
        print(f"  converged: {res.converged} in {res.iterations} iterations")
        print(f"  angle of attack  {res.alpha_deg:.4f} deg")
        if "path_angle" in res.trimmed or res.path_angle_deg:
            how = "trimmed: no thrust to trim" if "path_angle" in res.trimmed else "given: flight.path_angle_deg"
            print(f"  flight path      {res.path_angle_deg:.4f} deg  ({how})")
            if res.glide_ratio is not None and "path_angle" in res.trimmed:
                print(f"  glide ratio      {res.glide_ratio:.4g}  (sink rate {res.sink_rate:.4g} m/s)")
            elif res.path_angle_deg > 0:
                print(f"  climb rate       {-res.sink_rate:.4g} m/s")
            else:
                print(f"  sink rate        {res.sink_rate:.4g} m/s")
        for n, v in res.thrust.items():
            print(f"  thrust {n:<9} {v:.4g} N")
        for n, v in res.controls.items():
            print(f"  {n:<16} {v:.4f} deg" + ("  (trimmed)" if n in res.trimmed else ""))
        loose = {k: v for k, v in res.imbalance.items() if k != "My" and abs(v) > 1e-6 * max(1.0, _weight(res))}
        for k, v in loose.items():
            print(f"  unbalanced {k}    {v:.4g} {'N' if k.startswith('F') else 'N m'} (no trim variable for it)")
    if not res.converged:
        raise ConvergenceError(f"trim at U = {res.speed:g} m/s: {res.message}", result=res)
    return 0


def _flight_text(res) -> str:
    if res.load_factor != 1:
        return f"pull-up at n = {res.load_factor:g}"
    if "path_angle" not in res.trimmed and not res.path_angle_deg:
        return "level flight"
    if res.path_angle_deg < 0:
        return "glide" if "path_angle" in res.trimmed else "descent"
    return "climb"


def _weight(res) -> float:
    return float(res.beam.mass.sum() * res.case.flight.gravity)
