"""``flexwing flutter``: eigenvalues versus speed, flutter and divergence by the four approaches."""

from __future__ import annotations

from flexwing.commands._common import add_case_argument, load_case_arg, parse_range, print_json, print_table, progress
from flexwing.errors import ConvergenceError, InputError


def register(sub) -> None:
    p = sub.add_parser("flutter", help="flutter and divergence speeds (linearised eigenvalues along a speed sweep)")
    add_case_argument(p)
    p.add_argument("--approach", default="nonlinear", choices=["linear", "self-weight", "nonlinear", "incremental"],
                   help="prestress of the linearisation (default nonlinear)")
    p.add_argument("--u0", type=float, help="prestress speed (m/s) of the incremental approach")
    p.add_argument("--speeds", default="5:60:111", help="speed sweep start:stop:count (m/s), default 5:60:111")
    p.add_argument("--model", choices=["steady", "quasi-steady", "wagner", "riso"],
                   help="aerodynamic model of the linearisation (default: the case's [aero] model)")
    p.add_argument("--modes", type=int, default=8, help="number of modes to track (default 8)")
    p.add_argument("--tolerance", type=float, default=0.01, help="speed tolerance of the refinement (m/s)")
    p.add_argument("--json", action="store_true")
    p.add_argument("--out", help="write the result files into this folder")
    p.add_argument("--plot", metavar="FILE.png", help="V-g / V-f plot and root locus")
    p.set_defaults(func=run_flutter)


def flutter_document(res) -> dict:
    return {
        "approach": res.approach,
        "u0": res.u0,
        "flutter_speed": res.flutter_speed,
        "flutter_frequency_hz": res.flutter_frequency_hz,
        "flutter_mode": res.flutter_mode,
        "divergence_speed": res.divergence_speed,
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


def run_flutter(args) -> int:
    from flexwing.analysis.flutter import flutter_sweep

    case = load_case_arg(args.case)
    speeds = parse_range(args.speeds, "--speeds", minimum=0.0)
    if args.approach == "incremental" and args.u0 is None:
        raise InputError("--u0", "the incremental approach needs the prestress speed", hint="e.g. --u0 20")
    if args.u0 is not None and args.u0 < 0:
        raise InputError("--u0", f"must be >= 0, got {args.u0}", value=args.u0)
    if args.tolerance <= 0:
        raise InputError("--tolerance", f"must be > 0, got {args.tolerance}", value=args.tolerance)
    with progress(len(speeds), f"flutter ({args.approach})", enabled=not args.json) as advance:
        res = flutter_sweep(case, speeds, approach=args.approach, u0=args.u0, model=args.model,
                            n_modes=args.modes, tolerance=args.tolerance, progress=lambda p: advance())
    doc = flutter_document(res)
    if args.out:
        from flexwing.io.results import write_result

        write_result(args.out, "flutter", doc, result=res, case=case)
    if args.plot:
        from flexwing.plot.flutter import plot_vg

        plot_vg(res, file=args.plot, case=case)
    if args.json:
        print_json(doc)
    else:
        title = f"{case.title or args.case}: flutter, approach {args.approach}"
        if args.u0 is not None:
            title += f" (U0 = {args.u0:g} m/s)"
        print(title)
        fs = "none in the range" if res.flutter_speed is None else f"{res.flutter_speed:.2f} m/s"
        print(f"  flutter speed      {fs}")
        if res.flutter_speed is not None:
            print(f"  flutter frequency  {res.flutter_frequency_hz:.3f} Hz ({res.flutter_mode} mode)")
        ds = "none in the range" if res.divergence_speed is None else f"{res.divergence_speed:.2f} m/s"
        print(f"  divergence speed   {ds}")
        for m in res.messages:
            print(f"  note: {m}")
    if res.failed_speeds and res.flutter_speed is None:
        raise ConvergenceError(f"the sweep stopped at {res.failed_speeds[0]:g} m/s: {res.messages[0]}")
    return 0
