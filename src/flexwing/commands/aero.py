"""``flexwing polar`` and ``flexwing section``: a polar's derived quantities; 2-D section runs."""

from __future__ import annotations

import math

import numpy as np

from flexwing.commands._common import (
    DURATION, SPEED_POSITIVE, TIME_STEP, Bounds, MAX_COUNT, MAX_STEPS, add_number, print_json, print_table,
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
               help=f"table step over the data range (default 1); at most {MAX_COUNT:,} angles")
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
    # the defaults of the motions' options are filled in by _motion_options (None: not given, so that
    # an option the chosen motion does not read is refused even when it is given its default value)
    add_number(s, "--mean-deg", bounds=ANGLE, default=None,
               help="mean (or initial) angle, deg (default 0; not with --series)")
    add_number(s, "--amplitude-deg", bounds=ANGLE, default=None,
               help="amplitude (or step), deg (default 4; not with --series); |mean| + |amplitude| at most 180")
    add_number(s, "--k", bounds=Bounds(0.0, 10.0, low_open=True), default=None,
               help="reduced frequency omega b/U of the harmonic pitch (the default motion; default 0.1)")
    add_number(s, "--cycles", bounds=Bounds(1, 1000, integer=True), default=None, help="harmonic cycles (default 6)")
    add_number(s, "--tw", bounds=DURATION, default=None, help="Mexican-hat width, s (default 15)")
    add_number(s, "--t0", bounds=TIME, default=None, help="Mexican-hat centre (default 100 s) or ramp start (0)")
    add_number(s, "--duration", bounds=DURATION, default=None, help="ramp duration, s (default 10 T_u)")
    add_number(s, "--t-end", bounds=DURATION, default=None,
               help="end time of the --mexican-hat, --step and --ramp runs, s; after --t0")
    s.add_argument("--model", default="riso", choices=("steady", "quasi-steady", "wagner", "riso"),
                   help="aerodynamic model (default riso)")
    s.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="model constant (A1, A2, b1, b2, tau_p, tau_f, pitch_rate_moment), a finite number; repeatable")
    add_number(s, "--pivot", bounds=Bounds(-1.0, 2.0), default=0.25, help="chord fraction of the pitch axis (default 0.25)")
    add_number(s, "--half-chord", bounds=Bounds(0.0, 100.0, low_open=True, unit="m"), default=0.5,
               help="half chord b, m (default 0.5)")
    add_number(s, "--speed", bounds=SPEED_POSITIVE, default=None, help="speed U, m/s (default b/(1 s): T_u = 1 s)")
    add_number(s, "--steps-per-cycle", bounds=Bounds(8, 100_000, integer=True), default=None,
               help=f"time steps per cycle of the harmonic pitch (default 360); cycles x steps per cycle "
                    f"at most {MAX_STEPS:,}")
    add_number(s, "--dt", bounds=TIME_STEP, default=None,
               help="time step, s (non-periodic motions; default T_u/20)")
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
    _check_polar_step(args.step_deg, lo, hi)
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


def _check_polar_step(step: float, lo: float, hi: float) -> None:
    """The table's angles lo, lo + step, ... up to hi: at most MAX_COUNT of them (counted before
    any array is made)."""
    count = math.ceil((hi + 1e-9 - lo) / step)
    if count > MAX_COUNT:
        smallest = (hi - lo) / (MAX_COUNT - 1)
        digits = 10 ** (math.floor(math.log10(smallest)) - 3)
        smallest = math.ceil(smallest / digits) * digits  # rounded up: the value shown is allowed
        raise InputError("--step-deg", f"a step of {step:g} deg gives {count:,} angles over the data range "
                         f"{lo:g} to {hi:g} deg, more than {MAX_COUNT:,}", value=step,
                         hint=f"the smallest step for this range is {smallest:.4g} deg")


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
            raise InputError(f"--set {name.strip()}", f"value must be a number, got {value.strip()!r}",
                             value=value) from None
        if not np.isfinite(out[name.strip()]):
            raise InputError(f"--set {name.strip()}", f"value must be finite, got {value.strip()}", value=value)
    _check_constants(out, {n.partition("=")[0].strip(): n.partition("=")[2].strip() for n in items})
    return out


def _check_constants(constants: dict, given: dict) -> None:
    """The model constants of --set checked before any work, the error naming ``--set NAME`` (the
    model's own check names ``aero.NAME``; its message gives the value)."""
    from flexwing.aero.models import make_constants

    try:
        make_constants(**constants)
    except InputError as exc:
        name = exc.key.removeprefix("aero.")
        if name == "A1" and "A1" not in given and "A2" in given:
            name = "A2"  # A1 + A2 < 1: name the one that was given
        key = f"--set {name}" if name in given else exc.key
        raise InputError(key, exc.message, value=given.get(name, exc.value), hint=exc.hint) from None


#: the motions of ``flexwing section`` and the options each reads, with the options' defaults
HARMONIC, HAT, STEP, RAMP, SERIES = "the harmonic pitch (the default motion)", "--mexican-hat", "--step", \
    "--ramp", "--series"
MOTION_OPTIONS = {
    # option: (what it is, default, the motions that read it)
    "mean_deg": ("the mean (or initial) angle", 0.0, (HARMONIC, HAT, STEP, RAMP)),
    "amplitude_deg": ("the amplitude (or step)", 4.0, (HARMONIC, HAT, STEP, RAMP)),
    "k": ("the reduced frequency", 0.1, (HARMONIC,)),
    "cycles": ("the number of cycles", 6, (HARMONIC,)),
    "steps_per_cycle": ("the steps per cycle", 360, (HARMONIC,)),
    "tw": ("the Mexican-hat width", 15.0, (HAT,)),
    "t0": ("the Mexican-hat centre or ramp start", None, (HAT, RAMP)),
    "duration": ("the ramp duration", None, (RAMP,)),
    "t_end": ("the end time of the run", None, (HAT, STEP, RAMP)),
    "dt": ("the time step", None, (HAT, STEP, RAMP, SERIES)),
}


def _motion_name(args) -> str:
    chosen = [name for name, on in ((HAT, args.mexican_hat), (STEP, args.step), (RAMP, args.ramp),
                                    (SERIES, args.series)) if on]
    return chosen[0] if chosen else HARMONIC


def _motion_options(args) -> None:
    """Refuse an option the chosen motion does not read (it would be ignored), then fill in the
    defaults of those it does."""
    motion = _motion_name(args)
    for dest, (what, default, motions) in MOTION_OPTIONS.items():
        value = getattr(args, dest)
        if value is not None and motion not in motions:
            opt = "--" + dest.replace("_", "-")
            hint = "the harmonic pitch's time step is period / --steps-per-cycle" if dest == "dt" else None
            allowed = ", ".join(motions[:-1]) + " or " + motions[-1] if len(motions) > 1 else motions[0]
            raise InputError(opt, f"{what} (given {value:g}) applies only to {allowed}, not to {motion}",
                             value=value, hint=hint)
        if value is None and default is not None:
            setattr(args, dest, default)


def _motion(args):
    from flexwing.analysis.section import HarmonicPitch, MexicanHat, PitchSeries, RampPitch, StepPitch

    T_u = args.half_chord / (args.speed if args.speed else args.half_chord)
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
    return HarmonicPitch(args.mean_deg, args.amplitude_deg, args.k, cycles=args.cycles)


def _check_section_steps(args, motion) -> None:
    """A run of at most MAX_STEPS steps; a non-periodic run's time step within its duration, and
    its motion starting before its end."""
    T_u = args.half_chord / (args.speed if args.speed else args.half_chord)
    if getattr(motion, "period", None) is not None and callable(motion.period):
        steps = int(args.cycles) * int(args.steps_per_cycle)
        if steps > MAX_STEPS:
            raise InputError("--steps-per-cycle", f"--cycles {args.cycles} x --steps-per-cycle {args.steps_per_cycle} "
                             f"= {steps:,} steps, more than {MAX_STEPS:,}", value=args.steps_per_cycle,
                             hint="fewer cycles or fewer steps per cycle")
        return
    t_end = motion.duration(T_u)
    end = f"--t-end {args.t_end:g} s" if args.t_end is not None else f"the run's end, {t_end:g} s"
    if args.mexican_hat and args.t_end is None and not t_end > 0:
        raise InputError("--t0", f"the Mexican hat centred at --t0 {motion.t0:g} s makes a run of 2 t0 = {t_end:g} s",
                         value=motion.t0, hint="give t0 > 0, or --t-end")
    if args.mexican_hat and motion.t0 >= t_end:
        centre = f"--t0 {motion.t0:g} s" if args.t0 is not None else f"{motion.t0:g} s (the default of --t0)"
        raise InputError("--t0" if args.t0 is not None else "--t-end",
                         f"the Mexican hat's centre {centre} must lie before {end}", value=motion.t0,
                         hint="an earlier --t0 or a later --t-end")
    if args.ramp and motion.t_start >= t_end:
        raise InputError("--t0", f"the ramp's start --t0 {motion.t_start:g} s must lie before {end}",
                         value=motion.t_start, hint="an earlier --t0 or a later --t-end")
    dt = args.dt if args.dt is not None else T_u / 20.0
    if dt > t_end:
        raise InputError("--dt", f"the time step {dt:g} s is longer than the run ({t_end:g} s)", value=dt)
    if t_end / dt > MAX_STEPS:
        raise InputError("--dt", f"{t_end:g} s in steps of {dt:g} s is more than {MAX_STEPS:,} steps", value=dt)


def run_section_command(args) -> int:
    from flexwing.analysis.section import loop_area, run_section

    _motion_options(args)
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
