"""``flexwing flutter``: eigenvalues versus speed, flutter and divergence by the four approaches."""

from __future__ import annotations

import numpy as np

from flexwing.analysis.model_range import warn_if_outside
from flexwing.commands._common import (
    COUNT, SPEED, Bounds, add_case_argument, add_number, add_range, case_heading, check_theodorsen, load_case_arg,
    print_json, print_table, require_clamped, require_free, span_text,
)
from flexwing.commands._output import check_outputs, save_result, save_unfinished
from flexwing.commands._progress import command_progress, keeps_nothing
from flexwing.errors import ConvergenceError, InputError

#: speed tolerance of the flutter refinement (m/s)
TOLERANCE = Bounds(0.0, 10.0, low_open=True, unit="m/s")


def register(sub) -> None:
    p = sub.add_parser("flutter", help="flutter and divergence speeds (linearised eigenvalues along a speed sweep)")
    add_case_argument(p)
    p.add_argument("--approach", default=None, choices=["linear", "self-weight", "nonlinear", "incremental"],
                   help="prestress of the linearisation (default nonlinear; not with --about trim)")
    add_range(p, "--u0", bounds=SPEED, help="prestress speed U0 (m/s) of the incremental approach; several give the "
                                            "flutter speed versus U0 (seed Fig. 9d)")
    add_range(p, "--speeds", bounds=SPEED, min_count=2, increasing=True, default="5:60:111",
              help="speed sweep (m/s), default 5:60:111")
    p.add_argument("--about", choices=["equilibrium", "trim"], default="equilibrium",
                   help="trim: a free aircraft, linearised about its trim at each speed (rigid-body modes "
                        "included and named); default: about the static equilibrium of the approach")
    p.add_argument("--rigid", action="store_true", help="with --about trim: the aircraft made rigid")
    p.add_argument("--model", choices=["steady", "quasi-steady", "wagner", "riso"],
                   help="aerodynamic model of the linearisation (default: the case's [aero] model)")
    p.add_argument("--theodorsen", action="store_true",
                   help="exact Theodorsen lift deficiency C(k) instead of the model's Jones approximation "
                        "(p-k method; wagner and riso models)")
    add_number(p, "--modes", bounds=COUNT, default=8, help="number of modes to track (default 8)")
    add_number(p, "--tolerance", bounds=TOLERANCE, default=0.01, help="speed tolerance of the refinement (m/s), default 0.01")
    p.add_argument("--json", action="store_true")
    p.add_argument("--out", help="write the result files into this folder")
    p.add_argument("--plot", metavar="FILE.png",
                   help="V-g / V-f plot (and FILE_root_locus.png); with several U0, flutter speed versus U0 "
                        "(.png, .svg or .pdf)")
    p.set_defaults(func=run_flutter)


def flutter_document(res) -> dict:
    return {
        "approach": res.approach,
        "u0": res.u0,
        "lift_deficiency": res.lift_deficiency,
        "method": "p-k" if res.lift_deficiency != "jones" else "state-space",
        "flutter_speed": res.flutter_speed,
        "flutter_frequency_hz": res.flutter_frequency_hz,
        "flutter_mode": res.flutter_mode,
        "divergence_speed": res.divergence_speed,
        "crossings": [c.as_dict() for c in res.crossings],
        "modes": [{"kind": k, "order": o} for k, o in zip(res.branch_kinds, res.branch_orders)],
        "sweep": [
            {"speed": float(U),
             "eigenvalues": [[float(v.real), float(v.imag)] for v in res.branches[i]],
             "frequency_hz": res.frequency_hz[i], "damping_ratio": res.damping_ratio[i]}
            for i, U in enumerate(res.speeds)
        ],
        "failed_speeds": list(res.failed_speeds),
        "messages": list(res.messages),
    }


def _flutter_about_trim(args, case, speeds) -> int:
    from flexwing.analysis.flight import stability_sweep

    progress = command_progress(args, "flutter", out=args.out)
    with progress.stage("stability about trim", len(speeds), "speeds",
                        lost=keeps_nothing("a sweep about trim")) as stage:
        res = stability_sweep(case, speeds, model=args.model, n_modes=args.modes, rigid=args.rigid,
                              tolerance=args.tolerance, progress=lambda p: stage.advance(note=f"{p.speed:g} m/s"))
    doc = flutter_document(res)
    doc["approach"] = "trim"
    doc["rigid"] = bool(args.rigid)
    doc["trim"] = [{"speed": tr.speed, "alpha_deg": tr.alpha_deg, "path_angle_deg": tr.path_angle_deg,
                    "thrust": tr.thrust, "controls": tr.controls} for tr in res.trims]
    doc["unstable"] = _instabilities(res)
    if not _save_and_show(args, doc, res, case):
        swept = span_text(res.speeds, "m/s")
        print(f"{case_heading(case, args)}: stability about trim" + (" (rigid)" if args.rigid else ""))
        print(f"  speeds             {swept} ({len(res.speeds)} speeds)")
        fs = f"none in {swept}" if res.flutter_speed is None else f"{res.flutter_speed:.2f} m/s"
        print(f"  first oscillatory instability  {fs}"
              + (f" ({res.flutter_mode}, {res.flutter_frequency_hz:.3f} Hz)" if res.flutter_speed is not None else ""))
        for u in doc["unstable"]:
            print(f"  unstable: {u['mode']} from {u['speed']:g} m/s" + (f" to {u['until']:g} m/s" if u["until"] else ""))
        for m in res.messages:
            print(f"  note: {m}")
    if res.failed_speeds and res.flutter_speed is None:
        raise ConvergenceError(f"the sweep stopped at {res.failed_speeds[0]:g} m/s: {res.messages[0]}")
    return 0


def _save_and_show(args, doc: dict, res, case) -> bool:
    """The --out files, the --plot figure and, with --json, the document; True if it was printed."""
    save_result(args, "flutter", doc, result=res, case=case)
    if args.plot:
        _plot_sweep(res, args.plot, case)
    if args.json:
        print_json(doc)
    return bool(args.json)


def _plot_sweep(res, file, case) -> None:
    """The V-g / V-f plot in ``file`` and the root locus beside it (FILE_root_locus.png)."""
    from pathlib import Path

    from flexwing.plot.flutter import plot_root_locus, plot_vg

    plot_vg(res, file=file, case=case)
    p = Path(file)
    plot_root_locus(res, file=p.with_name(p.stem + "_root_locus" + p.suffix), case=case)


def _instabilities(res) -> list[dict]:
    """Every tracked branch that is unstable somewhere on the sweep: where it starts and stops."""
    out = []
    for j, (k, o) in enumerate(zip(res.branch_kinds, res.branch_orders)):
        unstable = res.branches[:, j].real > 1e-7 * np.abs(res.branches[:, j])
        if not unstable.any():
            continue
        i0 = int(np.argmax(unstable))
        rest = np.flatnonzero(~unstable[i0:])
        until = float(res.speeds[i0 + rest[0]]) if rest.size else None
        name = f"{k} {o}" if k in ("flap", "lag", "twist", "axial", "hinge", "rigid") else k
        out.append({"mode": name, "speed": float(res.speeds[i0]), "until": until})
    return out


def run_flutter(args) -> int:
    from flexwing.analysis.flutter import flutter_sweep

    speeds, u0s = args.speeds, args.u0
    approach_given, args.approach = args.approach, args.approach or "nonlinear"
    if args.approach == "incremental" and u0s is None:
        raise InputError("--u0", "the incremental approach needs the prestress speed", hint="e.g. --u0 20")
    if u0s is not None and args.approach != "incremental":
        raise InputError("--u0", f"U0 belongs to the incremental approach, not {args.approach!r}",
                         hint="add --approach incremental")
    check_outputs(args)
    if args.about == "trim":
        if u0s is not None or args.theodorsen:
            raise InputError("--u0" if u0s is not None else "--theodorsen", "does not go with --about trim")
        if approach_given is not None:
            raise InputError("--approach", "does not go with --about trim: the eigenvalues are those about each "
                             "speed's trim in flight", value=args.approach, hint="leave --approach out")
        case = load_case_arg(args)
        require_free(case, args)
        return _flutter_about_trim(args, case, speeds)
    if args.rigid:
        raise InputError("--rigid", "belongs to --about trim", hint="add --about trim (a free aircraft)")
    case = load_case_arg(args)
    require_clamped(case, args, "a flutter sweep about the static equilibrium",
                    "flutter --about trim sweeps the free aircraft about its trim")
    check_theodorsen(args, case)
    if u0s is not None and u0s.size > 1:
        return _flutter_versus_u0(args, case, speeds, u0s)
    u0 = None if u0s is None else float(u0s[0])
    progress = command_progress(args, "flutter", out=args.out)
    with progress.stage(f"flutter ({args.approach})", len(speeds), "speeds",
                        lost=keeps_nothing("a flutter sweep")) as stage:
        res = flutter_sweep(case, speeds, approach=args.approach, u0=u0, model=args.model,
                            n_modes=args.modes, tolerance=args.tolerance,
                            progress=lambda p: stage.advance(note=f"{p.speed:g} m/s"),
                            lift_deficiency="theodorsen" if args.theodorsen else "jones")
    warn_if_outside(res, where="at an equilibrium of the sweep")
    doc = flutter_document(res)
    if not _save_and_show(args, doc, res, case):
        title = f"{case_heading(case, args)}: flutter, approach {args.approach}"
        if u0 is not None:
            title += f" (U0 = {u0:g} m/s)"
        if res.lift_deficiency != "jones":
            title += ", exact Theodorsen C(k) (p-k)"
        print(title)
        swept = span_text(speeds, "m/s")
        print(f"  speeds             {swept} ({len(speeds)} speeds)")
        fs = f"none in {swept}" if res.flutter_speed is None else f"{res.flutter_speed:.2f} m/s"
        print(f"  flutter speed      {fs}")
        if res.flutter_speed is not None:
            print(f"  flutter frequency  {res.flutter_frequency_hz:.3f} Hz ({res.flutter_mode} mode)")
        ds = f"none in {swept}" if res.divergence_speed is None else f"{res.divergence_speed:.2f} m/s"
        print(f"  divergence speed   {ds}")
        if len(res.crossings) > 1 or any(c.kind == "offset" for c in res.crossings):
            for c in res.crossings:
                print(f"  {c.kind:<7} {c.speed:7.2f} m/s  {c.frequency_hz:8.3f} Hz  branch {c.branch} ({c.mode} {c.order})")
        for m in res.messages:
            print(f"  note: {m}")
    if res.failed_speeds and res.flutter_speed is None:
        raise ConvergenceError(f"the sweep stopped at {res.failed_speeds[0]:g} m/s: {res.messages[0]}")
    return 0


def _flutter_versus_u0(args, case, speeds, u0s) -> int:
    """Incremental approach for several prestress speeds U0 (seed Fig. 9d)."""
    from flexwing.analysis.flutter import flutter_sweep

    rows = []
    progress = command_progress(args, "flutter", out=args.out)
    lift = "theodorsen" if args.theodorsen else "jones"
    try:
        with progress.stage("flutter versus U0", len(u0s), "prestress speeds") as stage:
            for u0 in u0s:
                sp = speeds[speeds >= u0] if np.any(speeds >= u0) else speeds
                if sp.size < 2:
                    sp = speeds
                try:
                    res = flutter_sweep(case, sp, approach="incremental", u0=float(u0), model=args.model,
                                        n_modes=args.modes, tolerance=args.tolerance,
                                        lift_deficiency=lift)
                    warn_if_outside(res, where=f"at the prestress of U0 = {u0:g} m/s")
                    rows.append({"u0": float(u0), "flutter_speed": res.flutter_speed,
                                 "flutter_frequency_hz": res.flutter_frequency_hz, "flutter_mode": res.flutter_mode,
                                 "divergence_speed": res.divergence_speed, "converged": True})
                except ConvergenceError as exc:  # the prestress at this U0 could not be found: keep going
                    rows.append({"u0": float(u0), "flutter_speed": None, "flutter_frequency_hz": None,
                                 "flutter_mode": None, "divergence_speed": None, "converged": False,
                                 "message": str(exc)})
                stage.advance(note=f"U0 = {u0:g} m/s")
    except KeyboardInterrupt:  # the prestress speeds done, marked unfinished
        doc = {"approach": "incremental", "lift_deficiency": lift, "u0_sweep": list(rows)}
        save_unfinished(args, "flutter_u0", doc, done=len(rows), total=len(u0s), unit="prestress speeds", case=case)
        raise
    doc = {"approach": "incremental", "lift_deficiency": lift, "u0_sweep": rows}
    save_result(args, "flutter_u0", doc, case=case)
    if args.plot:
        from flexwing.plot.flutter import plot_flutter_u0

        plot_flutter_u0(doc, file=args.plot, case=case)
    if args.json:
        print_json(doc)
    else:
        print_table(["U0 (m/s)", "flutter speed (m/s)", "frequency (Hz)", "mode"],
                    [[r["u0"], r["flutter_speed"], r["flutter_frequency_hz"], r["flutter_mode"]] for r in rows],
                    title=f"{case_heading(case, args)}: flutter speed versus the prestress speed U0, "
                          f"speeds {span_text(speeds, 'm/s')} (- : none in the range)")
    failed = [r["u0"] for r in rows if not r["converged"]]
    if failed:
        raise ConvergenceError(f"no prestressed equilibrium at U0 = {', '.join(f'{u:g}' for u in failed)} m/s "
                               "(past divergence?); the other points were reported")
    return 0
