"""``flexwing gust``: frequency response to a vertical sine gust, and rms responses in turbulence."""

from __future__ import annotations

import numpy as np

from flexwing.commands._common import (
    SPEED, SPEED_POSITIVE, Bounds, add_case_argument, add_number, add_range, case_heading, load_case_arg, print_json,
    print_table, require_clamped,
)
from flexwing.commands._output import check_outputs, save_result
from flexwing.commands._progress import command_progress
from flexwing.errors import InputError


def register(sub) -> None:
    p = sub.add_parser("gust", help="gust frequency response about the equilibrium; rms responses in turbulence")
    add_case_argument(p)
    add_number(p, "--speed", bounds=SPEED_POSITIVE, help="airspeed (m/s); default: the case's flight.speed")
    add_range(p, "--frequencies", bounds=Bounds(0.0, 1e4, unit="Hz"), min_count=2, increasing=True,
              help="frequency grid (Hz), increasing; default 401 points from 0 to 1.5 times the sixth lowest "
                   "aeroelastic frequency")
    p.add_argument("--approach", default="nonlinear", choices=["linear", "self-weight", "nonlinear", "incremental"],
                   help="equilibrium of the linearisation, as for flutter (default nonlinear)")
    add_number(p, "--u0", bounds=SPEED, help="prestress speed U0 (m/s) of the incremental approach")
    p.add_argument("--model", choices=["steady", "quasi-steady", "wagner", "riso"],
                   help="aerodynamic model (default: the case's [aero] model)")
    p.add_argument("--turbulence", choices=["von-karman", "dryden"],
                   help="continuous turbulence spectrum: rms responses, A-bar and N0")
    add_number(p, "--sigma", bounds=Bounds(0.0, 50.0, low_open=True, unit="m/s"), default=None,
               help="with --turbulence: rms vertical gust velocity (m/s), default 1")
    add_number(p, "--scale", bounds=Bounds(0.0, 1e5, low_open=True, unit="m"), default=None,
               help="with --turbulence: turbulence scale length L (m), default 762")
    add_range(p, "--tuned-gust", metavar="H0:H1:N", bounds=Bounds(0.0, 1e4, low_open=True, unit="m"), max_count=500,
              help="one-minus-cosine gusts of gradients H (m, half the gust length) instead of the "
                   "frequency response: peak responses and the critical gradient (CS-25.341(a) search)")
    add_number(p, "--gust-velocity", bounds=Bounds(-50.0, 50.0, unit="m/s"), default=None,
               help="with --tuned-gust: one-minus-cosine gust velocity w0 (m/s), default 1; with --cs25-profile "
                    "the reference velocity, scaled by (H / 106.68 m)^(1/6)")
    p.add_argument("--cs25-profile", action="store_true",
                   help="with --tuned-gust: scale the gust velocity with its gradient as CS-25")
    p.add_argument("--json", action="store_true")
    p.add_argument("--out", help="write the result files (gust.nc, gust.csv, gust.json, gust.case.toml; "
                                 "tuned_gust.* with --tuned-gust) into this folder")
    p.add_argument("--plot", metavar="FILE.png", help="Bode plot (and FILE_psd.png with --turbulence); "
                                                      ".png, .svg or .pdf")
    p.set_defaults(func=run_gust)


def gust_document(res) -> dict:
    from flexwing.results.gust import OUTPUTS

    f = res.frequencies_hz
    outputs = {}
    for name, (unit, description) in OUTPUTS.items():
        mag = res.magnitude(name)
        k = int(np.argmax(mag))
        outputs[name] = {"unit": unit, "description": description, "magnitude": mag, "phase_deg": res.phase_deg(name),
                         "peak": float(mag[k]), "peak_frequency_hz": float(f[k])}
    t = res.turbulence
    turb = None if t is None else {"kind": t.kind, "sigma": t.sigma, "scale": t.scale,
                                   "variance_fraction": t.variance_fraction, "rms": t.rms, "a_bar": t.a_bar,
                                   "n0_hz": t.n0_hz}
    poles = res.poles[res.poles.imag >= 0]
    return {"speed": res.speed, "approach": res.approach, "model": res.model, "frequency_hz": f,
            "outputs": outputs, "turbulence": turb,
            "poles": [[float(s.real), float(s.imag)] for s in poles[:12]]}


def tuned_document(res) -> dict:
    from flexwing.results.gust import OUTPUTS

    outputs = {name: {"unit": unit.split("/(")[0], "description": description, "peak": res.peaks(name),
                      "trough": res.troughs(name), "critical_gradient_m": res.critical[name]}
               for name, (unit, description) in OUTPUTS.items()}
    return {"speed": res.speed, "approach": res.approach, "model": res.model,
            "tuned_gust": {"gradient_m": res.gradients, "gust_velocity": [g.amplitude for g in res.gusts],
                           "outputs": outputs}}


def _options_that_apply(args) -> None:
    """Refuse an option given that the chosen analysis does not read (exit code 2)."""
    given = [("--u0", args.u0, "--approach incremental", args.approach == "incremental"),
             ("--sigma", args.sigma, "--turbulence", args.turbulence is not None),
             ("--scale", args.scale, "--turbulence", args.turbulence is not None),
             ("--gust-velocity", args.gust_velocity, "--tuned-gust", args.tuned_gust is not None),
             ("--cs25-profile", args.cs25_profile or None, "--tuned-gust", args.tuned_gust is not None)]
    for flag, value, needs, ok in given:
        if value is not None and not ok:
            raise InputError(flag, f"applies only with {needs}", value=value,
                             hint=f"add {needs}, or leave {flag} out")


def run_gust(args) -> int:
    from flexwing.analysis.gust_response import OUTPUTS, gust_response

    if args.approach == "incremental" and args.u0 is None:
        raise InputError("--u0", "the incremental approach needs the prestress speed", hint="e.g. --u0 20")
    _options_that_apply(args)
    freqs = args.frequencies
    if args.tuned_gust is not None and (args.turbulence is not None or freqs is not None):
        raise InputError("--tuned-gust", "a discrete-gust search takes no --turbulence or --frequencies",
                         hint="run the frequency response and the discrete gusts separately")
    check_outputs(args)
    case = load_case_arg(args)
    require_clamped(case, args, "the gust response about the static equilibrium",
                    "flexwing simulate --gust flies the free aircraft through a gust")
    speed = case.flight.speed if args.speed is None else args.speed
    if not speed > 0:
        raise InputError("--speed", f"a gust response needs a speed > 0 (m/s), got {speed:g}", value=speed,
                         hint="give --speed or set flight.speed in the case")
    if args.tuned_gust is not None:
        return _run_tuned(args, case, speed)
    progress = command_progress(args, "gust", out=args.out)
    with progress.stage("gust frequency response", None):
        res = gust_response(case, speed=speed, frequencies_hz=freqs, approach=args.approach, u0=args.u0,
                            model=args.model, turbulence=args.turbulence,
                            sigma=1.0 if args.sigma is None else args.sigma,
                            scale=762.0 if args.scale is None else args.scale)
    doc = gust_document(res)
    save_result(args, "gust", doc, result=res, case=case)
    if args.plot:
        from pathlib import Path

        from flexwing.plot.gust import plot_gust_psd, plot_gust_response

        plot_gust_response(res, file=args.plot, case=case)
        if res.turbulence is not None:
            p = Path(args.plot)
            plot_gust_psd(res, file=p.with_name(p.stem + "_psd" + p.suffix), case=case)
    if args.json:
        print_json(doc)
        return 0
    f = res.frequencies_hz
    title = (f"{case_heading(case, args)}: gust response at U = {speed:g} m/s ({args.approach} equilibrium, "
             f"{res.model}), per 1 m/s of vertical gust, {f[0]:g}-{f[-1]:g} Hz")
    rows = []
    t = res.turbulence
    for name, (unit, _) in OUTPUTS.items():
        o = doc["outputs"][name]
        row = [name, unit, float(np.abs(res.H[name][0])), o["peak"], o["peak_frequency_hz"]]
        if t is not None:
            row += [t.rms[name], t.n0_hz[name]]
        rows.append(row)
    head = ["output", "unit", f"|H| at {f[0]:g} Hz", "peak |H|", "at (Hz)"]
    if t is not None:
        head += [f"rms (sigma {t.sigma:g} m/s)", "N0 (Hz)"]
    print_table(head, rows, title=title)
    if t is not None:
        print(f"  turbulence: {t.kind}, L = {t.scale:g} m; the grid holds {100 * t.variance_fraction:.1f} % "
              "of the gust variance")
    return 0


def _run_tuned(args, case, speed) -> int:
    from flexwing.analysis.gust_response import OUTPUTS, tuned_gust

    H = args.tuned_gust
    if args.gust_velocity == 0.0:  # (its range is -50..50 m/s; a gust of nothing has no peaks)
        raise InputError("--gust-velocity", "must be nonzero, got 0", value=args.gust_velocity,
                         hint="e.g. --gust-velocity 1 (m/s)")
    progress = command_progress(args, "gust", out=args.out)
    with progress.stage("tuned one-minus-cosine gusts", None):
        res = tuned_gust(case, speed=speed, gradients_m=H,
                         amplitude=1.0 if args.gust_velocity is None else args.gust_velocity,
                         cs25_profile=args.cs25_profile, approach=args.approach, u0=args.u0, model=args.model)
    doc = tuned_document(res)
    save_result(args, "tuned_gust", doc, result=res, case=case)
    if args.plot:
        from flexwing.plot.gust import plot_tuned_gust

        plot_tuned_gust(res, file=args.plot, case=case)
    if args.json:
        print_json(doc)
        return 0
    rows = []
    for g in res.gusts:
        rows.append([g.gradient, g.amplitude] + [v for k in ("tip_uz", "tip_twist", "root_flap_moment", "root_torque")
                                                 for v in (g.peak[k], g.trough[k])])
    head = ["H (m)", "w0 (m/s)"] + [f"{k} {side} ({OUTPUTS[k][0].split('/(')[0]})"
                                    for k in ("tip_uz", "tip_twist", "root_flap_moment", "root_torque")
                                    for side in ("max", "min")]
    print_table(head, rows, title=f"{case_heading(case, args)}: one-minus-cosine gusts at U = {speed:g} m/s "
                                  f"({args.approach} equilibrium, {res.model}), increments about the equilibrium")
    print("  critical gradient: " + ", ".join(f"{k} {res.critical[k]:g} m" for k in OUTPUTS))
    return 0
