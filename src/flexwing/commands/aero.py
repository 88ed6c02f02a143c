"""``flexwing polar`` and ``flexwing section``: a polar's derived quantities; 2-D section runs."""

from __future__ import annotations


import numpy as np

from flexwing.commands._common import print_json, print_table
from flexwing.errors import InputError


def register(sub) -> None:
    p = sub.add_parser("polar", help="a polar's Risø quantities (alpha0, CLa, CD0, CM0, f_st, CL_fs, x_st)")
    p.add_argument("airfoil", metavar="AIRFOIL", help="built-in name (naca0012, naca0012_re5e6, naca6315, "
                                                      "flat_plate) or the path of a polar file")
    p.add_argument("--json", action="store_true", help="print one JSON document")
    p.add_argument("--plot", metavar="FILE.png", help="draw the polar and its separation quantities")
    p.add_argument("--step-deg", type=float, default=1.0, help="table step over the data range (default 1)")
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
    s.add_argument("--mean-deg", type=float, default=0.0, help="mean (or initial) angle, deg")
    s.add_argument("--amplitude-deg", type=float, default=4.0, help="amplitude (or step), deg (default 4)")
    s.add_argument("--k", type=float, default=None, help="reduced frequency omega b/U of the harmonic "
                                                         "pitch (the default motion; default 0.1)")
    s.add_argument("--cycles", type=int, default=6, help="harmonic cycles (default 6)")
    s.add_argument("--tw", type=float, default=15.0, help="Mexican-hat width, s (default 15)")
    s.add_argument("--t0", type=float, default=None, help="Mexican-hat centre (default 100 s) or ramp start (0)")
    s.add_argument("--duration", type=float, default=None, help="ramp duration, s (default 10 T_u)")
    s.add_argument("--t-end", type=float, default=None, help="end time of non-periodic runs, s")
    s.add_argument("--model", default="riso", help="steady, quasi-steady, wagner or riso (default riso)")
    s.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="model constant (A1, A2, b1, b2, tau_p, tau_f, pitch_rate_moment); repeatable")
    s.add_argument("--pivot", type=float, default=0.25, help="chord fraction of the pitch axis (default 0.25)")
    s.add_argument("--half-chord", type=float, default=0.5, help="half chord b, m (default 0.5)")
    s.add_argument("--speed", type=float, default=None, help="speed U, m/s (default b/(1 s): T_u = 1 s)")
    s.add_argument("--steps-per-cycle", type=int, default=360, help="time steps per cycle (default 360)")
    s.add_argument("--dt", type=float, default=None, help="time step, s (non-periodic; default T_u/20)")
    s.add_argument("--json", action="store_true",
                   help="print {t, alpha_deg, cl, cd, cm} for the last cycle (whole run if not periodic)")
    s.add_argument("--plot", metavar="FILE.png", help="loops over the static polar, or time histories")
    s.set_defaults(func=run_section_command)


# ---------------------------------------------------------------------------------------------
def run_polar(args) -> int:
    from flexwing.aero.polar import load_polar

    polar = load_polar(args.airfoil)
    if not args.step_deg > 0:
        raise InputError("--step-deg", "must be positive", value=args.step_deg)
    doc = polar.summary()
    lo, hi = doc["data_range_deg"] or (-20.0, 20.0)
    a_deg = np.arange(lo, hi + 1e-9, args.step_deg)
    a = np.radians(a_deg)
    table = {"alpha_deg": a_deg, "cl": polar.cl(a), "cd": polar.cd(a), "cm": polar.cm(a),
             "f_st": polar.f_st(a), "cl_fs": polar.cl_fs(a)}
    f = np.linspace(0.0, 1.0, 11)
    doc["x_st"] = {"f": f, "x_st": polar.x_st(f)}
    doc["table"] = table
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


def run_section_command(args) -> int:
    from flexwing.analysis.section import loop_area, run_section

    if args.speed is not None and not args.speed > 0:
        raise InputError("--speed", "must be positive", value=args.speed)
    if not args.half_chord > 0:
        raise InputError("--half-chord", "must be positive", value=args.half_chord)
    motion = _motion(args)
    res = run_section(args.airfoil, motion, model=args.model, constants=_parse_sets(args.set), pivot=args.pivot,
                      half_chord=args.half_chord, speed=args.speed, steps_per_cycle=args.steps_per_cycle,
                      dt=args.dt)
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
