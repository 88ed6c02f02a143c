"""``flexwing simulate`` (nonlinear time marching) and ``flexwing lco`` (bifurcation diagram by time
marching, or the branch of limit cycles by continuation with ``--continuation``)."""

from __future__ import annotations

import math
import re
from pathlib import Path

from flexwing.analysis.model_range import warn_if_outside
from flexwing.commands._common import (
    DURATION, MAX_STEPS, SPEED, SPEED_POSITIVE, TIME_STEP, Bounds, Interval, add_case_argument, add_number, add_range,
    case_heading, load_case_arg, print_json, print_table, span_text,
)
from flexwing.commands._output import check_outputs, note, save_result
from flexwing.commands._progress import LOG_NAME, command_progress
from flexwing.errors import ConvergenceError, InputError

GUSTS = ("one-minus-cosine", "sharp-edged", "harmonic")
PITCH = ("harmonic", "mexican-hat")
MODELS = ("steady", "quasi-steady", "wagner", "riso")
TIME = Bounds(0.0, 1e5, unit="s")
GUST_VELOCITY = Bounds(-50.0, 50.0, unit="m/s")
LENGTH = Bounds(0.0, 1e5, low_open=True, unit="m")
PITCH_DEG = Bounds(-90.0, 90.0, unit="deg")
#: largest perturbation of each kind: (bound, what it is relative to)
PERTURBATION_LIMITS = {"tip-velocity": (100.0, "m/s"), "tip-twist-deg": (90.0, "deg")}
ORBITS = Bounds(1, 1000, integer=True)
STEPS_PER_PERIOD = Bounds(16, 1024, integer=True)
ARC_STEP_DEG = Bounds(0.0, 30.0, low_open=True, unit="deg")
#: the schemes of :data:`flexwing.analysis.transient.SCHEMES` (named here to keep the analyses out
#: of the command line's start-up), the default first
SCHEMES = ("generalised-alpha", "energy-momentum")
#: options of the time-marching sweep and of the continuation, with their defaults
MARCHING_OPTIONS = {"t_end": 3.0, "dt": 1e-3, "direction": "up-down", "window": 0.4}
CONTINUATION_OPTIONS = {"max_orbits": 20, "steps_per_period": 48, "first_step_deg": 0.5, "max_step_deg": 6.0}
PERTURB_HELP = ("initial perturbation: tip-velocity=M/S (|v| <= 100), tip-displacement=M (|d| <= the span), "
                "tip-twist-deg=DEG (|angle| <= 90), mode=INDEX:AMPLITUDE_M (amplitude <= the span); repeatable")


def register(sub) -> None:
    p = sub.add_parser("simulate", help="nonlinear time marching from the static aeroelastic equilibrium")
    add_case_argument(p)
    add_number(p, "--speed", bounds=SPEED, help="airspeed (m/s); default: the case's flight.speed")
    add_number(p, "--t-end", bounds=DURATION, required=True,
               help="end time (s); the run ends at the first step at or after it")
    add_number(p, "--dt", bounds=TIME_STEP, default=1e-3, help="time step (s), default 1e-3, at most --t-end")
    p.add_argument("--model", choices=MODELS, help="aerodynamic model; default: the case's")
    p.add_argument("--perturb", action="append", default=[], metavar="KIND=VALUE", help=PERTURB_HELP)
    p.add_argument("--gust", choices=GUSTS, help="vertical gust travelling with the flow")
    p.add_argument("--control", action="append", default=[], metavar="NAME=INPUT",
                   help="a control input added to the trim of a free aircraft (or to the case's deflection): "
                        "NAME=step:AMP_DEG[:START_S], NAME=doublet:AMP_DEG:DURATION_S[:START_S] or "
                        "NAME=table:FILE.csv (time s, deflection deg); repeat for several controls")
    add_number(p, "--gust-amplitude", bounds=GUST_VELOCITY, default=None,
               help="gust velocity w0 (m/s, up), default 1; with --gust")
    add_number(p, "--gust-length", bounds=LENGTH, default=None,
               help="one-minus-cosine gust length, or the harmonic gust's wavelength (m), default 5; with --gust "
                    "one-minus-cosine or harmonic")
    add_number(p, "--gust-start", bounds=TIME, default=None,
               help="time (s) the gust front passes x = 0, default 0, before --t-end; with --gust")
    p.add_argument("--pitch", metavar="harmonic|mexican-hat|FILE.csv",
                   help="prescribed root pitch: harmonic, mexican-hat, or a CSV of (time s, angle deg; with the "
                        "case's root angle at most 90 deg)")
    add_number(p, "--pitch-amplitude-deg", bounds=PITCH_DEG, default=None,
               help="root pitch amplitude (deg), default 4; with the case's root angle at most 90 deg; with --pitch "
                    "harmonic or mexican-hat")
    add_number(p, "--pitch-frequency-hz", bounds=Bounds(0.0, 1000.0, low_open=True, unit="Hz"), default=None,
               help="harmonic pitch frequency (Hz), default 1; with --pitch harmonic")
    add_number(p, "--pitch-center", bounds=TIME, default=None,
               help="Mexican hat centre t0 (s), default t_end/2; with --pitch mexican-hat")
    add_number(p, "--pitch-width", bounds=DURATION, default=None,
               help="Mexican hat width tw (s), default t_end/13; with --pitch mexican-hat")
    add_number(p, "--ramp-to", bounds=SPEED, help="speed ramp: final speed (m/s); with --ramp-time")
    add_number(p, "--ramp-time", bounds=DURATION, help="speed ramp duration (s); with --ramp-to")
    add_number(p, "--ramp-start", bounds=TIME, default=None,
               help="speed ramp start (s), default 0, before --t-end; with --ramp-to and --ramp-time")
    add_number(p, "--rho-inf", bounds=Bounds(0.0, 1.0), default=None,
               help="numerical dissipation of the generalised-alpha scheme: spectral radius at infinity")
    p.add_argument("--scheme", choices=SCHEMES, default=SCHEMES[0],
                   help="time integration: generalised-alpha (default; numerical dissipation by --rho-inf) or "
                        "energy-momentum (no dissipation; a free structure keeps its momentum and energy to the "
                        "Newton tolerance; docs/time-marching.md)")
    add_number(p, "--record-every", bounds=Bounds(1, 1_000_000, integer=True), default=1,
               help="keep every k-th step (default 1)")
    p.add_argument("--json", action="store_true", help="print one JSON document")
    p.add_argument("--out", help="write the time history into this folder as it goes (resumable); at the end "
                                 "simulate.nc, simulate.csv (channels), simulate.pvd (VTK series)")
    p.add_argument("--resume", action="store_true",
                   help="finish an interrupted run found in --out (refused if the folder holds something else; "
                        "a missing or empty folder: a new run, said on stderr)")
    p.add_argument("--plot", metavar="FILE.png", help="draw the tip motion and root loads versus time (.png, .svg, .pdf)")
    p.set_defaults(func=run_simulate)

    q = sub.add_parser("lco", help="limit-cycle amplitude versus speed, sweeping up and down (bifurcation diagram), "
                                   "or the branch of limit cycles by continuation (--continuation)")
    add_case_argument(q)
    add_range(q, "--speeds", bounds=SPEED_POSITIVE, max_count=200, interval=True,
              help="speeds (m/s) of the runs; with --continuation the range of the Hopf search and of the branch "
                   "(A:B, or its least and greatest values, e.g. 28:31 or 28,31; default 5:60)")
    add_number(q, "--t-end", bounds=DURATION, default=None, help="simulated time per speed (s), default 3")
    add_number(q, "--dt", bounds=TIME_STEP, default=None, help="time step (s), default 1e-3, at most --t-end")
    q.add_argument("--model", choices=MODELS, help="aerodynamic model; default: the case's")
    q.add_argument("--perturb", action="append", default=[], metavar="KIND=VALUE",
                   help="perturbation added to the start of every run (default tip-twist-deg=1); " + PERTURB_HELP[21:])
    q.add_argument("--perturb-start", action="append", default=[], metavar="KIND=VALUE",
                   help="perturbation instead of --perturb for a run that starts from the static equilibrium "
                        "(the first, or the next after a failed run); default: --perturb")
    q.add_argument("--direction", choices=("up-down", "up", "down"), default=None,
                   help="sweep up then down (default), or one way")
    add_number(q, "--window", bounds=Bounds(0.0, 1.0, low_open=True), default=None,
               help="fraction of each run analysed (at its end), default 0.4")
    c = q.add_argument_group("continuation (with --continuation; docs/limit-cycles.md)")
    c.add_argument("--continuation", action="store_true",
                   help="follow the branch of limit cycles from the Hopf point (stable and unstable cycles, folds, "
                        "Floquet multipliers) by shooting on the time integrator, instead of marching in time")
    add_number(c, "--max-orbits", bounds=ORBITS, default=None, help="orbits to compute at most, default 20")
    add_number(c, "--steps-per-period", bounds=STEPS_PER_PERIOD, default=None,
               help="time steps over a period of the orbit, default 48")
    add_number(c, "--first-step-deg", bounds=ARC_STEP_DEG, default=None,
               help="first arclength step, in degrees of tip rotation amplitude, default 0.5")
    add_number(c, "--max-step-deg", bounds=ARC_STEP_DEG, default=None,
               help="largest arclength step (deg of tip rotation), default 6, at least --first-step-deg")
    c.add_argument("--marching", metavar="RESULT.nc",
                   help="with --plot: the limit cycles of a time-marching run (bifurcation.nc of 'flexwing lco "
                        "--out') drawn on top of the branch")
    q.add_argument("--json", action="store_true")
    q.add_argument("--plot", metavar="FILE.png", help="draw the bifurcation diagram (.png, .svg, .pdf)")
    q.add_argument("--out", help="write every run (as it goes) and bifurcation.nc/.csv/.json into this folder; with "
                                 "--continuation the branch as it grows (branch.json, continuation.npz) and "
                                 "lco_branch.nc/.csv/.json")
    q.add_argument("--resume", action="store_true", help="finish an interrupted sweep (or branch) in --out, keeping "
                                                         "finished runs (orbits); refused if the folder holds "
                                                         "something else; a missing or empty folder: a new sweep "
                                                         "(branch), said on stderr")
    q.set_defaults(func=run_lco)


def parse_perturbations(items, key: str, case):
    """``--perturb`` items as :class:`~flexwing.analysis.excitation.Perturbation`, each finite and
    within its limit (a displacement or a mode amplitude at most the span), each kind (each mode)
    once."""
    from flexwing.analysis.excitation import Perturbation, PerturbationKind

    out = []
    seen = {}
    span = float(case.length_scale)
    for text in items:
        try:
            pert = Perturbation.parse(text)
        except InputError as exc:
            raise InputError(key, exc.message, value=text, hint=exc.hint) from None
        limit, unit = PERTURBATION_LIMITS.get(pert.kind.value, (span, "m, the span" if case.is_single_wing else "m, the length of the structure"))
        if abs(pert.amplitude) > limit:
            raise InputError(key, f"{text!r}: the amplitude must be at most {limit:g} ({unit}) in magnitude",
                             value=text)
        mode = pert.kind is PerturbationKind.MODE
        what = f"mode {pert.mode}" if mode else pert.kind.value
        ident = (pert.kind, pert.mode if mode else None)
        if ident in seen:
            raise InputError(key, f"{what} is given twice: {seen[ident]!r} and {text!r}", value=text,
                             hint=f"give each {'mode' if mode else 'kind'} once")
        seen[ident] = text
        out.append(pert)
    return out


# ---- --resume: the folder holds what it is to finish ------------------------------------------
#: the folder of a run of a bifurcation sweep (:func:`flexwing.studies.bifurcation.bifurcation_sweep`)
_SWEEP_RUN = re.compile(r"^\d{2}_(up|down)_")


def _holds_simulate_run(folder: Path) -> bool:
    return (folder / "run.json").is_file()  # written when a run starts (flexwing.io.history)


def _holds_lco_sweep(folder: Path) -> bool:
    return (folder / "bifurcation.json").is_file() or (folder / "sweep_inputs.json").is_file() or any(
        p.is_dir() and _SWEEP_RUN.match(p.name) and (p / "run.json").is_file() for p in folder.iterdir())


def _holds_lco_branch(folder: Path) -> bool:
    return (folder / "continuation.npz").is_file() or (folder / "branch.json").is_file()


def _check_resume(args, what: str, holds) -> None:
    """With ``--resume``: ``--out`` holds an interrupted ``what`` of this command (``holds(folder)``),
    or nothing (a missing or empty folder: a new ``what``, said on stderr); a folder that holds
    anything else (another command's result) is refused, before anything is written into it."""
    if not args.resume:
        return
    folder = Path(args.out)
    if folder.is_dir() and holds(folder):
        return
    if folder.exists() and not folder.is_dir():
        return  # check_outputs says so
    entries = sorted(p.name for p in folder.iterdir() if not p.name.startswith(".") and p.name != LOG_NAME) \
        if folder.is_dir() else []
    if entries:
        shown = ", ".join(entries[:6]) + (f" and {len(entries) - 6} more" if len(entries) > 6 else "")
        raise InputError("--resume", f"{args.out!r} holds no interrupted {what} of 'flexwing {args.command}' to "
                         f"finish, but other files ({shown}), which are not overwritten", value=args.out,
                         hint="give the folder of the interrupted run, or a new --out folder without --resume")
    note(args, f"--resume: {args.out!r} holds no interrupted {what}; starting a new {what} there")


def _check_steps(args) -> None:
    """``--dt`` within ``--t-end`` and a number of steps that can be run."""
    if args.dt > args.t_end:
        raise InputError("--dt", f"the time step {args.dt:g} s is longer than --t-end {args.t_end:g} s", value=args.dt,
                         hint="give a step at most the duration, e.g. --dt 1e-3")
    steps = math.ceil(args.t_end / args.dt - 1e-9)
    if steps > MAX_STEPS:
        raise InputError("--dt", f"{args.t_end:g} s in steps of {args.dt:g} s is {steps:,} steps, more than "
                         f"{MAX_STEPS:,}", value=args.dt, hint="take a longer step or a shorter run")


# ---- simulate ----------------------------------------------------------------------------------
#: options of an excitation: (attribute, default, what it belongs to, whether that is given); an
#: option given without its excitation would be ignored, so it is refused
EXCITATION_OPTIONS = (
    ("gust_amplitude", 1.0, "--gust", lambda a: a.gust is not None),
    ("gust_length", 5.0, "--gust one-minus-cosine or harmonic", lambda a: a.gust in ("one-minus-cosine", "harmonic")),
    ("gust_start", 0.0, "--gust", lambda a: a.gust is not None),
    ("pitch_amplitude_deg", 4.0, "--pitch harmonic or mexican-hat", lambda a: a.pitch in PITCH),
    ("pitch_frequency_hz", 1.0, "--pitch harmonic", lambda a: a.pitch == "harmonic"),
    ("pitch_center", None, "--pitch mexican-hat", lambda a: a.pitch == "mexican-hat"),
    ("pitch_width", None, "--pitch mexican-hat", lambda a: a.pitch == "mexican-hat"),
    ("ramp_start", 0.0, "a speed ramp (--ramp-to and --ramp-time)", lambda a: a.ramp_to is not None),
)


def _excitation_options(args) -> None:
    """Refuse an excitation's option without its excitation, a ramp with one of its two ends, and
    an excitation that starts at or after the end of the run; then the options' defaults."""
    for flag, other in (("--ramp-to", "--ramp-time"), ("--ramp-time", "--ramp-to")):
        value = getattr(args, flag[2:].replace("-", "_"))
        if value is not None and getattr(args, other[2:].replace("-", "_")) is None:
            raise InputError(flag, f"{value:g} is given without {other}: a speed ramp needs both", value=value,
                             hint=f"add {other}, or leave out {flag}")
    for key, default, owner, given in EXCITATION_OPTIONS:
        value = getattr(args, key)
        if value is None:
            setattr(args, key, default)
            continue
        if given(args):
            continue
        if key.startswith("gust"):
            now = f"--gust is {args.gust}" if args.gust else "no --gust is given"
            hint = "leave it out" + ("" if args.gust else " or add --gust " + ", ".join(GUSTS[:-1]) + " or "
                                     + GUSTS[-1])
        elif key.startswith("pitch"):
            now = f"--pitch is {args.pitch!r}" if args.pitch else "no --pitch is given"
            hint = "leave it out" + ("" if args.pitch else f" or add {owner}")
        else:
            now, hint = "no --ramp-to and --ramp-time are given", "leave it out or add --ramp-to and --ramp-time"
        raise InputError(_flag(key), f"{value:g} is an option of {owner} only, and {now}: it would be ignored",
                         value=value, hint=hint)
    for key, given in (("gust_start", args.gust is not None), ("ramp_start", args.ramp_to is not None)):
        if given and getattr(args, key) >= args.t_end:
            what = "the gust" if key == "gust_start" else "the speed ramp"
            raise InputError(_flag(key), f"{getattr(args, key):g} s is at or after the end of the run, --t-end "
                             f"{args.t_end:g} s: {what} would never start", value=getattr(args, key),
                             hint=f"give a start before {args.t_end:g} s, or a longer --t-end")


def _check_pitch_series(pitch, source: str, case) -> None:
    """The angles of a pitch table, on top of the case's root angle, within 90 deg (as
    --pitch-amplitude-deg is)."""
    root = float(case.flight.root_aoa_deg)
    for t, a in zip(pitch.time, pitch.angle_deg):
        if abs(a) > PITCH_DEG.high:
            raise InputError("--pitch", f"{source}: the angle {a:g} deg at t = {t:g} s is outside "
                             f"{PITCH_DEG.describe()}", value=source)
        if abs(root + a) > PITCH_DEG.high:
            raise InputError("--pitch", f"{source}: the angle {a:g} deg at t = {t:g} s on top of the root angle "
                             f"{root:g} deg is {root + a:g} deg, more than 90 deg in magnitude", value=source)


def _excitation(args):
    from flexwing.system.inputs import (
        HarmonicGust, HarmonicPitch, MexicanHatPitch, OneMinusCosineGust, SharpEdgedGust, SpeedRamp, TabulatedPitch,
    )

    gusts = []
    if args.gust == "one-minus-cosine":
        gusts.append(OneMinusCosineGust(args.gust_amplitude, args.gust_length, start=args.gust_start))
    elif args.gust == "sharp-edged":
        gusts.append(SharpEdgedGust(args.gust_amplitude, start=args.gust_start))
    elif args.gust == "harmonic":
        gusts.append(HarmonicGust(args.gust_amplitude, args.gust_length, start=args.gust_start))
    pitch = None
    if args.pitch == "harmonic":
        if not args.pitch_frequency_hz > 0:
            raise InputError("--pitch-frequency-hz", f"must be > 0, got {args.pitch_frequency_hz}")
        pitch = HarmonicPitch(args.pitch_amplitude_deg, args.pitch_frequency_hz)
    elif args.pitch == "mexican-hat":
        center = args.pitch_center if args.pitch_center is not None else 0.5 * args.t_end
        width = args.pitch_width if args.pitch_width is not None else args.t_end / 13.0
        pitch = MexicanHatPitch(args.pitch_amplitude_deg, center, width)
    elif args.pitch:
        try:
            pitch = TabulatedPitch.from_csv(args.pitch)
        except InputError as exc:
            if exc.key == "--pitch":  # names it already
                raise InputError("--pitch", exc.message, value=exc.value,
                                 hint=f"{', '.join(PITCH)} or a CSV file of (time s, angle deg)") from None
            raise InputError("--pitch", f"{exc}", value=args.pitch, hint=exc.hint) from None
    ramp = None
    if args.ramp_to is not None:
        ramp = SpeedRamp(args.ramp_to, args.ramp_time, start=args.ramp_start)
    return gusts, pitch, ramp


def _options(args):
    from flexwing.solvers.integrator import IntegratorOptions

    if args.rho_inf is not None and args.scheme != SCHEMES[0]:
        raise InputError("--rho-inf", f"sets the dissipation of the generalised-alpha scheme; the {args.scheme} "
                         "scheme has none", value=args.rho_inf)
    return IntegratorOptions() if args.rho_inf is None else IntegratorOptions(rho_inf=args.rho_inf)


def simulate_document(hist, free: bool = False) -> dict:
    """The ``--json`` document (keys fixed); a free aircraft's adds its ``flight_path`` (m,
    relative to the still air) and ``attitude_deg`` (roll, pitch, yaw) at every recorded time."""
    lc = hist.limit_cycle().as_dict()
    doc = {
        "t": hist.t,
        "tip_displacement": hist.tip_displacement,
        "tip_twist_deg": hist.tip_twist_deg,
        "lco": {k: lc[k] for k in ("detected", "amplitude_flap", "amplitude_twist_deg", "frequency_hz",
                                   "periodic", "growth_rate")},
        "converged": bool(hist.converged),
    }
    if free:
        doc["flight_path"] = hist.flight_path
        doc["attitude_deg"] = hist.attitude_deg
    return doc


def run_simulate(args) -> int:
    from flexwing.analysis.transient import simulate

    _check_steps(args)
    if args.resume and not args.out:
        raise InputError("--resume", "needs --out DIR (the folder of the interrupted run)")
    _excitation_options(args)
    _check_resume(args, "run", _holds_simulate_run)
    check_outputs(args)
    case = load_case_arg(args)
    perturbations = parse_perturbations(args.perturb, "--perturb", case)
    if args.pitch in PITCH and abs(case.flight.root_aoa_deg) + abs(args.pitch_amplitude_deg) > 90.0:
        raise InputError("--pitch-amplitude-deg", f"the root angle {case.flight.root_aoa_deg:g} deg plus the pitch "
                         f"amplitude {args.pitch_amplitude_deg:g} deg is more than 90 deg", value=args.pitch_amplitude_deg)
    _check_flow(args, case)
    gusts, pitch, ramp = _excitation(args)
    if pitch is not None and args.pitch not in PITCH:
        _check_pitch_series(pitch, args.pitch, case)
    controls = _controls(args.control, case, args.t_end)
    options = _options(args)
    writer = None
    if args.out:
        from flexwing.io.history import HistoryWriter

        writer = HistoryWriter(args.out)
    n_steps = max(1, int(math.ceil(args.t_end / args.dt - 1e-9)))
    progress = command_progress(args, "simulate", out=args.out)
    try:
        with progress.stage("time marching", n_steps, "steps") as stage:

            def advance(step, t):  # ``step`` counts from the run's start: a resumed run's earlier steps
                stage.skip(step - 1 - stage.done)  # are counted as done before (not in the time estimate)
                stage.advance(note=f"t = {t:.4g} s")

            hist = simulate(case, speed=args.speed, t_end=args.t_end, dt=args.dt, model=args.model,
                            perturbation=perturbations, gusts=gusts, root_pitch=pitch, speed_ramp=ramp,
                            options=options, record_every=args.record_every, progress=advance, writer=writer,
                            resume=args.resume, controls=controls, scheme=args.scheme)
            if stage.done == 0 and args.resume and hist.converged:
                stage.skip(n_steps)  # a finished run resumed: nothing was left to do
    except KeyboardInterrupt:
        if args.out:  # the steps written so far, as result files marked unfinished
            from flexwing.io.history import load_history

            try:
                part = load_history(args.out)
            except InputError:
                part = None
            if part is not None:
                save_result(args, "simulate", simulate_document(part, case.is_free), result=part, case=case)
        raise
    warn_if_outside(hist, where="during the run")
    doc = simulate_document(hist, case.is_free)
    save_result(args, "simulate", doc, result=hist, case=case)
    if args.plot:
        from flexwing.plot.history import plot_history

        plot_history(hist, file=args.plot, case=case)
    if args.json:
        print_json(doc)
    else:
        _print_summary(case, args, hist)
    if not hist.converged:
        raise ConvergenceError(hist.message)
    return 0


def _controls(items, case, t_end: float) -> dict:
    """``--control`` items as {name: input}, each name a control of the case (checked before its
    input is read), once, and a step or doublet that starts before ``t_end``."""
    from flexwing.system.controls import parse_control

    out = {}
    names = case.control_names()
    for item in items:
        name, sep, _ = item.partition("=")
        if sep and name.strip() and name.strip() not in names:
            has = ("the case has " + ", ".join(repr(n) for n in names)) if names else \
                "the case has no controls (no [[control]] surface)"
            raise InputError("--control", f"{item!r}: {name.strip()!r} is not a control of the case; {has}",
                             value=item)
        name, inp = parse_control(item)
        if name in out:
            raise InputError("--control", f"{item!r}: {name!r} is given twice", value=item,
                             hint="give each control once")
        start = getattr(inp, "start", None)
        if start is not None and start >= t_end:
            raise InputError("--control", f"{item!r}: the start {start:g} s is at or after the end of the run, "
                             f"--t-end {t_end:g} s: the input would never act", value=item,
                             hint=f"give a start before {t_end:g} s, or a longer --t-end")
        out[name] = inp
    return out


def _check_flow(args, case) -> None:
    """A gust or a speed ramp needs air moving past the wing: a speed and a density > 0."""
    if args.gust is None and args.ramp_to is None:
        return
    speed = case.flight.speed if args.speed is None else args.speed
    flag = "--gust" if args.gust is not None else "--ramp-to"
    value = args.gust if args.gust is not None else args.ramp_to
    if not speed > 0:
        raise InputError(flag, f"{value}: a gust or a speed ramp needs a speed > 0, and the run's speed is "
                         f"{speed:g} m/s", value=value,
                         hint="give a --speed > 0" + ("" if args.speed is not None else
                                                            f" (the case's flight.speed is {speed:g})"))
    if not case.flight.density > 0:
        raise InputError(flag, f"{value}: a gust or a speed ramp needs air, and the case's flight.density is "
                         f"{case.flight.density:g}", value=value, hint="--set flight.density=1.225")


def _print_summary(case, args, hist) -> None:
    lc = hist.limit_cycle()
    tip = hist.tip_displacement
    print(f"{case_heading(case, args)}: time marching at U = {hist.speed:g} m/s, {hist.model} aerodynamics, "
          f"dt = {args.dt:g} s, to t = {args.t_end:g} s")
    st = hist.statistics
    print(f"  reached t = {hist.t[-1]:.6g} s in {st.get('steps', hist.n_steps)} steps "
          f"({st.get('iterations', 0)} Newton iterations, {st.get('tangents', 0)} tangents, "
          f"{st.get('cutbacks', 0)} cut-backs); converged: {hist.converged}")
    print(f"  tip displacement at the end ({tip[-1, 0]:.6g}, {tip[-1, 1]:.6g}, {tip[-1, 2]:.6g}) m, "
          f"twist {hist.tip_twist_deg[-1]:.6g} deg")
    if case.is_free:
        path, att = hist.flight_path, hist.attitude_deg
        d = path[-1] - path[0]
        print(f"  flight path: {-d[0]:.6g} m forward, {d[1]:.6g} m sideways, {d[2]:+.6g} m height; attitude at "
              f"the end roll {att[-1, 0]:.4g}, pitch {att[-1, 1]:.4g}, yaw {att[-1, 2]:.4g} deg "
              f"(pitch from {att[:, 1].min():.4g} to {att[:, 1].max():.4g} deg)")
    rows = [["state", lc.state], ["periodic", lc.periodic], ["cycles analysed", lc.cycles],
            ["flap amplitude (m)", lc.amplitude_flap], ["twist amplitude (deg)", lc.amplitude_twist_deg],
            ["frequency (Hz)", lc.frequency_hz], ["envelope growth rate (1/s)", lc.growth_rate]]
    print_table(["limit cycle", "value"], rows)


# ---- lco ---------------------------------------------------------------------------------------
def _flag(name: str) -> str:
    return "--" + name.replace("_", "-")


def _options_of_the_other_mode(args) -> None:
    """Options of the time-marching sweep refused with --continuation and the other way round
    (given but not used would be a silent surprise); then the defaults of the mode's options."""
    if args.continuation:
        other = dict.fromkeys(MARCHING_OPTIONS) | {"perturb": [], "perturb_start": []}
        used, mode = CONTINUATION_OPTIONS, "the time-marching sweep (without --continuation)"
    else:
        other = dict.fromkeys(CONTINUATION_OPTIONS) | {"marching": None}
        used, mode = MARCHING_OPTIONS, "--continuation"
    for key, empty in other.items():
        if getattr(args, key) != empty:
            raise InputError(_flag(key), f"is an option of {mode} only", value=getattr(args, key),
                             hint="leave it out" + ("" if args.continuation else " or add --continuation"))
    for key, default in used.items():
        if getattr(args, key) is None:
            setattr(args, key, default)


def run_lco(args) -> int:
    from flexwing.studies.bifurcation import bifurcation_sweep

    _options_of_the_other_mode(args)
    if args.continuation:
        return run_lco_continuation(args)
    if args.speeds is None:
        raise InputError("--speeds", "the speeds of the runs are needed", hint="e.g. --speeds 28:31:7")
    if isinstance(args.speeds, Interval):
        raise InputError("--speeds", "A:B is the range of a branch (with --continuation); the runs need their speeds",
                         value=list(map(float, args.speeds)), hint="write start:stop:count or a comma list, "
                                                                   "e.g. --speeds 28:31:7")
    _check_steps(args)
    if args.resume and not args.out:
        raise InputError("--resume", "needs the folder of the interrupted sweep", hint="add --out DIR")
    _check_resume(args, "sweep", _holds_lco_sweep)
    check_outputs(args)
    case = load_case_arg(args)
    speeds = args.speeds
    perturb = parse_perturbations(args.perturb or ["tip-twist-deg=1"], "--perturb", case)
    start = parse_perturbations(args.perturb_start, "--perturb-start", case) or None
    directions = {"up-down": ("up", "down"), "up": ("up",), "down": ("down",)}[args.direction]
    total = len(speeds) * len(directions) - (1 if len(directions) == 2 and len(speeds) > 1 else 0)
    progress = command_progress(args, "lco", out=args.out)
    try:
        with progress.stage("bifurcation sweep", total, "runs") as stage:
            res = bifurcation_sweep(case, speeds, t_end=args.t_end, dt=args.dt, model=args.model, perturbation=perturb,
                                    start_perturbation=start, directions=directions, window=args.window,
                                    progress=lambda p: stage.advance(note=f"{p.speed:g} m/s {p.direction}: "
                                                                          f"{p.lco.state}"),
                                    out=args.out, resume=args.resume)
    except KeyboardInterrupt:
        _save_runs(args, case)
        raise
    doc = res.as_dict()
    save_result(args, "bifurcation", doc, result=res, case=case)
    _save_runs(args, case)
    if args.plot:
        from flexwing.plot.history import plot_bifurcation

        plot_bifurcation(res, file=args.plot, case=case)
    if args.json:
        print_json(doc)
    else:
        rows = [[p.speed, p.direction, p.lco.state, p.lco.amplitude_flap, p.lco.amplitude_twist_deg,
                 p.lco.frequency_hz, p.lco.growth_rate, p.converged] for p in res.points]
        print_table(["U (m/s)", "sweep", "state", "flap amp (m)", "twist amp (deg)", "f (Hz)", "growth (1/s)",
                     "converged"], rows, title=f"{case_heading(case, args)}: limit cycles versus speed, "
                                                f"{span_text(speeds, 'm/s')}, {args.t_end:g} s per run")
    failed = [p for p in res.points if not p.converged]
    if failed:
        raise ConvergenceError(f"{len(failed)} run(s) did not converge (first at U = {failed[0].speed:g} m/s: "
                               f"{failed[0].message}); the other points were reported")
    return 0


def _save_runs(args, case) -> None:
    """Each finished run of a bifurcation sweep's folder as result files (``history.nc``, its
    channel table and its VTK series) beside its chunks."""
    if not args.out:
        return
    from pathlib import Path

    from flexwing.io import vtk as vtk_io
    from flexwing.io.history import load_history

    def written_after(path, summary):
        return path.exists() and path.stat().st_mtime_ns >= summary.stat().st_mtime_ns

    for run in sorted(Path(args.out).iterdir()):
        summary, nc, pvd = run / "summary.json", run / "history.nc", run / "history.pvd"
        if not (run.is_dir() and summary.exists()):
            continue
        # written after the run finished, the VTK series too (its index, history.pvd, comes last): a
        # resumed sweep keeps its finished runs as they are, and completes one whose files were cut short
        if written_after(nc, summary) and (not vtk_io.available() or written_after(pvd, summary)):
            continue
        save_result(args, "history", None, result=load_history(run), case=case, folder=run)


# ---- lco --continuation --------------------------------------------------------------------------
def _continuation_inputs(args):
    """The speed range and the time-marching cycles to draw, checked before any work."""
    speeds = None
    if args.speeds is not None:
        lo, hi = float(min(args.speeds)), float(max(args.speeds))
        if not lo < hi:
            raise InputError("--speeds", "with --continuation, the range of the branch: two different speeds",
                             value=list(map(float, args.speeds)), hint="e.g. --speeds 28:31")
        speeds = (lo, hi)
    if args.max_step_deg < args.first_step_deg:
        raise InputError("--max-step-deg", f"is smaller than --first-step-deg {args.first_step_deg:g}",
                         value=args.max_step_deg)
    if args.model in ("steady", "quasi-steady"):
        raise InputError("--model", "limit cycles by continuation need an aerodynamic model with lag states",
                         value=args.model, hint="wagner or riso")
    marching = None
    if args.marching is not None:
        if not args.plot:
            raise InputError("--marching", "is drawn on the figure of --plot", hint="add --plot FILE.png")
        from flexwing.io.results import read_result

        marching = read_result(args.marching)
        if type(marching).__name__ != "BifurcationResult":
            raise InputError("--marching", "is not the result of a time-marching sweep (bifurcation.nc of "
                             "'flexwing lco --out')", value=args.marching)
    return speeds, marching


def run_lco_continuation(args) -> int:
    """``flexwing lco CASE --continuation``: the branch of limit cycles from the Hopf point."""
    from flexwing.analysis.periodic import lco_continuation
    from flexwing.results.limit_cycle_branch import branch_document

    if args.resume and not args.out:
        raise InputError("--resume", "needs the folder of the interrupted branch", hint="add --out DIR")
    _check_resume(args, "branch", _holds_lco_branch)
    check_outputs(args)
    speeds, marching = _continuation_inputs(args)
    case = load_case_arg(args)
    progress = command_progress(args, "lco", out=args.out)
    with progress.stage("limit-cycle branch", args.max_orbits, "orbits") as stage:
        res = lco_continuation(case, speeds=speeds, model=args.model, steps_per_period=args.steps_per_period,
                               max_orbits=args.max_orbits, first_step_deg=args.first_step_deg,
                               max_step_deg=args.max_step_deg, out=args.out, resume=args.resume,
                               progress=lambda o: stage.advance(
                                   note=f"{o.speed:.5g} m/s, {o.amplitude_twist_deg:.3g} deg, "
                                        f"{'stable' if o.stable else 'unstable'}" + (f", {o.special}" if o.special
                                                                                     else "")))
    doc = branch_document(res)
    save_result(args, "lco_branch", doc, result=res, case=case, vtk=False)
    if args.plot:
        from flexwing.plot.bifurcation import plot_branch

        plot_branch(res, marching=marching, file=args.plot)
    if args.json:
        print_json(doc)
    else:
        h = res.hopf
        flutter = f" (flutter analysis: {h.flutter_speed:.6g} m/s)" if h.flutter_speed is not None else ""
        print(f"Hopf point: {h.speed:.6g} m/s, {h.frequency_hz:.5g} Hz, {h.kind}{flutter}")
        rows = [[o.speed, o.amplitude_flap, o.amplitude_twist_deg, o.frequency_hz, o.stable, o.floquet_max,
                 o.special or ""] for o in res.orbits]
        print_table(["U (m/s)", "flap amp (m)", "twist amp (deg)", "f (Hz)", "stable", "max |Floquet|", "special"],
                    rows, title=f"{case_heading(case, args)}: limit cycles by continuation, "
                                f"{res.steps_per_period} steps per period")
        print(f"the branch ends: {res.end} ({res.message})")
    if res.end == "solver-failure" and not res.orbits:
        raise ConvergenceError(f"no limit cycle computed: {res.message}")
    return 0
