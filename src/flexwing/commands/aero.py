"""``flexwing polar`` and ``flexwing section``: a polar's derived quantities; 2-D section runs."""

from __future__ import annotations


import numpy as np

from flexwing.commands._common import (
    DURATION, SPEED_POSITIVE, TIME_STEP, Bounds, MAX_STEPS, add_number, print_json, print_table,
)
from flexwing.commands._output import check_outputs, save_result
from flexwing.errors import InputError

ANGLE = Bounds(-180.0, 180.0, unit="deg")
TIME = Bounds(0.0, 1e5, unit="s")


def register(sub) -> None:
    p = sub.add_parser("polar", help="a polar's Risø quantities (alpha0, CLa, CD0, CM0, f_st, CL_fs, x_st)")
    p.add_argument("airfoil", metavar="AIRFOIL", help="built-in name (naca0012, naca0012_re5e6, naca0018, naca6315, "
                                                      "flat_plate) or the path of a polar file")
    p.add_argument("--json", action="store_true", help="print one JSON document")
    p.add_argument("--plot", metavar="FILE.png", help="draw the polar and its separation quantities (.png, .svg, .pdf)")
    p.add_argument("--out", help="write the result files (polar.nc, polar.csv, polar.json) into this folder")
    add_number(p, "--step-deg", bounds=Bounds(0.0, 90.0, low_open=True, unit="deg"), default=1.0,
               help="table step over the data range (default 1)")
    p.set_defaults(func=run_polar)

    s = sub.add_parser("section", help="2-D airfoil section with a prescribed pitch motion")
    s.add_argument("airfoil", metavar="AIRFOIL", help="built-in name or the path of a polar file")
    kind = s.add_mutually_exclusive_group()
    kind.add_argument("--mexican-hat", action="store_true",
                      help="alpha = mean + amplitude (1 - s^2) exp(-s^2/2), s = (t - t0)/tw (seed Fig. 5)")
    kind.add_argument("--step", action="store_true", help="alpha steps from mean to mean + amplitude at t = 0")
    kind.add_argument("--ramp", action="store_true",
                      help="alpha rises from mean to mean + amplitude over --duration from --t0")
    kind.add_argument("--series", metavar="FILE.csv", help="pitch time series: columns t (s), alpha_deg")
    add_number(s, "--mean-deg", bounds=ANGLE, default=0.0, help="mean (or initial) angle, deg")
    add_number(s, "--amplitude-deg", bounds=ANGLE, default=4.0,
               help="amplitude (or step), deg (default 4); |mean| + |amplitude| at most 180")
    add_number(s, "--k", bounds=Bounds(0.0, 10.0, low_open=True), default=None,
               help="reduced frequency omega b/U of the harmonic pitch (the default motion; default 0.1)")
    add_number(s, "--cycles", bounds=Bounds(1, 1000, integer=True), default=6, help="harmonic cycles (default 6)")
    add_number(s, "--tw", bounds=DURATION, default=15.0, help="Mexican-hat width, s (default 15)")
    add_number(s, "--t0", bounds=TIME, default=None, help="Mexican-hat centre (default 100 s) or ramp start (0)")
    add_number(s, "--duration", bounds=DURATION, default=None, help="ramp duration, s (default 10 T_u)")
    add_number(s, "--t-end", bounds=DURATION, default=None, help="end time of non-periodic runs, s")
    s.add_argument("--model", default="riso", choices=("steady", "quasi-steady", "wagner", "riso"),
                   help="aerodynamic model (default riso)")
    s.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="model constant (A1, A2, b1, b2, tau_p, tau_f, pitch_rate_moment), a finite number; repeatable")
    add_number(s, "--pivot", bounds=Bounds(-1.0, 2.0), default=0.25, help="chord fraction of the pitch axis (default 0.25)")
    add_number(s, "--half-chord", bounds=Bounds(0.0, 100.0, low_open=True, unit="m"), default=0.5,
               help="half chord b, m (default 0.5)")
    add_number(s, "--speed", bounds=SPEED_POSITIVE, default=None, help="speed U, m/s (default b/(1 s): T_u = 1 s)")
    add_number(s, "--steps-per-cycle", bounds=Bounds(8, 100_000, integer=True), default=360,
               help="time steps per cycle (default 360)")
    add_number(s, "--dt", bounds=TIME_STEP, default=None, help="time step, s (non-periodic; default T_u/20)")
    s.add_argument("--json", action="store_true",
                   help="print {t, alpha_deg, cl, cd, cm} for the last cycle (whole run if not periodic)")
    s.add_argument("--plot", metavar="FILE.png", help="loops over the static polar, or time histories (.png, .svg, .pdf)")
    s.add_argument("--out", help="write the result files (section.nc, section.csv (channels), section.json) "
                                 "into this folder")
    s.set_defaults(func=run_section_command)


# ---------------------------------------------------------------------------------------------
def run_polar(args) -> int:
    from flexwing.aero.polar import load_polar

    check_outputs(args)
    polar = load_polar(args.airfoil)
    doc = polar.summary()
    lo, hi = doc["data_range_deg"] or (-20.0, 20.0)
    a_deg = np.arange(lo, hi + 1e-9, args.step_deg)
    a = np.radians(a_deg)
    table = {"alpha_deg": a_deg, "cl": polar.cl(a), "cd": polar.cd(a), "cm": polar.cm(a),
             "f_st": polar.f_st(a), "cl_fs": polar.cl_fs(a)}
    f = np.linspace(0.0, 1.0, 11)
    doc["x_st"] = {"f": f, "x_st": polar.x_st(f)}
    doc["table"] = table
    save_result(args, "polar", doc, result=polar)
    if args.plot:
        from flexwing.plot.aero import save_polar_figure

        save_polar_figure(polar, args.plot)
    if args.json:
        print_json(doc)
        return 0
    print(f"{polar.name}  ({polar.source})")
    for line in polar.provenance:
        print(f"  # {line}")
    rows = [("alpha0", doc["alpha0_deg"], "deg"), ("CLa", doc["CLa_per_rad"], "1/rad"),
            ("CLa", doc["CLa_per_deg"], "1/deg"), ("CD0", doc["CD0"], "-"), ("CM0", doc["CM0"], "-"),
            ("alpha of cl_max", doc["alpha_stall_deg"], "deg"), ("cl_max", doc["cl_max"], "-"),
            ("separation onset (f_st < 1)", doc["separation_onset_deg"], "deg")]
    print_table(("quantity", "value", "unit"), rows)
    print()
    print_table(("alpha_deg", "cl", "cd", "cm", "f_st", "cl_fs"),
                list(zip(*(np.asarray(v).round(6) for v in table.values()))))
    print()
    print_table(("f", "x_st"), list(zip(f.round(2), polar.x_st(f).round(6))))
    if args.plot:
        print(f"plot: {args.plot}")
    return 0


def _parse_sets(items) -> dict:
    out = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep or not name.strip():
            raise InputError("--set", f"expected NAME=VALUE, got {item!r}", value=item,
                             hint="e.g. --set tau_f=3.0")
        try:
            out[name.strip()] = float(value)
        except ValueError:
            raise InputError(f"--set {name.strip()}", "value must be a number", value=value) from None
        if not np.isfinite(out[name.strip()]):
            raise InputError(f"--set {name.strip()}", "value must be finite", value=value)
    return out


def _motion(args):
    from flexwing.analysis.section import HarmonicPitch, MexicanHat, PitchSeries, RampPitch, StepPitch

    T_u = args.half_chord / (args.speed if args.speed else args.half_chord)
    others = args.mexican_hat or args.step or args.ramp or args.series
    if args.k is not None and others:
        raise InputError("--k", "the reduced frequency belongs to the harmonic pitch motion only")
    if args.mexican_hat:
        return MexicanHat(args.mean_deg, args.amplitude_deg, tw=args.tw,
                          t0=100.0 if args.t0 is None else args.t0, t_end=args.t_end)
    if args.step:
        return StepPitch(args.mean_deg, args.mean_deg + args.amplitude_deg, t_end=args.t_end)
    if args.ramp:
        duration = args.duration if args.duration is not None else 10.0 * T_u
        return RampPitch(args.mean_deg, args.mean_deg + args.amplitude_deg, duration,
                         t_start=0.0 if args.t0 is None else args.t0, t_end=args.t_end)
    if args.series:
        return PitchSeries.from_csv(args.series)
    return HarmonicPitch(args.mean_deg, args.amplitude_deg, 0.1 if args.k is None else args.k, cycles=args.cycles)


def _check_section_steps(args, motion) -> None:
    """A non-periodic run's time step within its duration, and not too many steps."""
    T_u = args.half_chord / (args.speed if args.speed else args.half_chord)
    if getattr(motion, "period", None) is not None and callable(motion.period):
        return
    t_end = motion.duration(T_u)
    dt = args.dt if args.dt is not None else T_u / 20.0
    if dt > t_end:
        raise InputError("--dt", f"the time step {dt:g} s is longer than the run ({t_end:g} s)", value=dt)
    if t_end / dt > MAX_STEPS:
        raise InputError("--dt", f"{t_end:g} s in steps of {dt:g} s is more than {MAX_STEPS:,} steps", value=dt)


def run_section_command(args) -> int:
    from flexwing.analysis.section import loop_area, run_section

    if abs(args.mean_deg) + abs(args.amplitude_deg) > 180.0:
        raise InputError("--amplitude-deg", f"the motion would reach {abs(args.mean_deg) + abs(args.amplitude_deg):g} deg "
                         "from zero: |mean| + |amplitude| must be at most 180 deg", value=args.amplitude_deg)
    check_outputs(args)
    constants = _parse_sets(args.set)
    motion = _motion(args)
    _check_section_steps(args, motion)
    res = run_section(args.airfoil, motion, model=args.model, constants=constants, pivot=args.pivot,
                      half_chord=args.half_chord, speed=args.speed, steps_per_cycle=args.steps_per_cycle,
                      dt=args.dt)
    save_result(args, "section", res.last_cycle().to_dict(), result=res)
    if args.plot:
        from flexwing.plot.aero import save_section_figure

        save_section_figure(res, args.plot)
    out = res.last_cycle()
    if args.json:
        print_json(out.to_dict())
        return 0
    what = (f"harmonic pitch {args.mean_deg:g} +- {args.amplitude_deg:g} deg, k = {res.reduced_frequency:g}"
            if res.periodic else type(motion).__name__)
    print(f"section {res.airfoil}, model {res.model}, {what}; T_u = b/U = {res.T_u:g} s, pivot {res.pivot:g} c")
    rows = []
    for name in ("cl", "cd", "cm"):
        y = getattr(out, name)
        i, j = int(np.argmin(y)), int(np.argmax(y))
        row = [name, float(y[i]), float(out.alpha_deg[i]), float(y[j]), float(out.alpha_deg[j])]
        if res.periodic:
            row.append(loop_area(res, name))
        rows.append(row)
    headers = ["coefficient", "min", "at alpha_deg", "max", "at alpha_deg"]
    if res.periodic:
        headers.append("loop area (>0 counter-clockwise)")
    print_table(headers, rows, title="last cycle" if res.periodic else "whole run")
    if args.plot:
        print(f"plot: {args.plot}")
    return 0
