"""``flexwing static`` and ``flexwing modes``: equilibria, paths and frequencies."""

from __future__ import annotations

import numpy as np

from flexwing.analysis.model_range import warn_if_outside
from flexwing.commands._common import (
    COUNT, SPAN_FRACTION, SPEED, add_case_argument, add_number, add_range, case_heading, check_theodorsen,
    load_case_arg, print_json, print_table, require_clamped, require_free, span_text,
)
from flexwing.commands._output import check_outputs, note, save_result, save_unfinished
from flexwing.commands._progress import command_progress, keeps_nothing
from flexwing.errors import ConvergenceError, InputError


def register(sub) -> None:
    p = sub.add_parser("static", help="static (aero)elastic equilibrium, or a path over speeds")
    add_case_argument(p)
    add_number(p, "--speed", bounds=SPEED, help="airspeed (m/s); default: the case's flight.speed")
    add_range(p, "--speeds", bounds=SPEED, help="equilibrium path over speeds (m/s)")
    p.add_argument("--linear-structure", action="store_true", help="small-displacement structural model")
    p.add_argument("--tip", metavar="MEMBER", help="the member whose end (eta = 1) is reported as the tip "
                                                  "(default: the first member)")
    p.add_argument("--json", action="store_true", help="print one JSON document")
    p.add_argument("--out", help="write the result files into this folder")
    p.add_argument("--plot", metavar="FILE.png", help="draw the deformed wing or the path (.png, .svg or .pdf)")
    p.set_defaults(func=run_static)

    m = sub.add_parser("modes", help="natural modes about the equilibrium; or frequencies versus speed")
    add_case_argument(m)
    add_number(m, "--n", bounds=COUNT, default=10, help="number of modes (default 10)")
    m.add_argument("--undeformed", action="store_true", help="about the undeformed wing (no prestress)")
    m.add_argument("--about", choices=["equilibrium", "trim"], default="equilibrium",
                   help="trim: the eigenvalues of the free aircraft about its trim at --speed (or over --speeds), "
                        "flight-dynamic modes named (default: natural modes about the static equilibrium)")
    add_number(m, "--speed", bounds=SPEED, help="with --about trim: the airspeed (m/s); default: flight.speed")
    m.add_argument("--rigid", action="store_true", help="with --about trim: the aircraft made rigid")
    add_range(m, "--speeds", bounds=SPEED, increasing=True,
              help="aeroelastic frequencies and damping versus speed (m/s; at least two), or with --about trim the "
                   "trims' modes at each speed")
    add_range(m, "--store-eta", bounds=SPAN_FRACTION, help="frequencies versus the position of store 0 (span fraction)")
    m.add_argument("--theodorsen", action="store_true",
                   help="with --speeds: exact Theodorsen C(k) instead of the model's Jones approximation (p-k)")
    m.add_argument("--json", action="store_true")
    m.add_argument("--out", help="write the result files into this folder")
    m.add_argument("--plot", metavar="FILE.png", help="draw the modes, or frequencies (and damping) versus speed")
    m.set_defaults(func=run_modes)


def tip_member(case, name: str | None) -> str | None:
    """The member named by ``--tip`` (None: the first), checked against the case."""
    if name is None:
        return None
    names = [m.name for m in case.members]
    if name not in names:
        from flexwing.io.schema import did_you_mean

        raise InputError("--tip", f"{name!r} names no member of the case", value=name,
                         hint=did_you_mean(name, names) or "members: " + ", ".join(names))
    return name


def _tip(res, member: str | None) -> tuple[np.ndarray, np.ndarray, float]:
    """(position, displacement, twist in deg) of the end (eta = 1) of ``member`` (None: the first)."""
    if member is None:
        return res.tip_position, res.tip_displacement, res.tip_twist_deg
    shape = res.member(member)
    node = int(res.beam.member(member).nodes[-1])
    return res.positions[node], shape.tip_displacement, shape.tip_twist_deg


def static_document(res, tip: str | None = None) -> dict:
    """The ``static --json`` document; ``tip``: the member whose end is reported as ``tip``."""
    position, displacement, twist = _tip(res, tip)
    doc = {
        "converged": res.converged,
        "iterations": res.iterations,
        "residual_norm": res.residual_norm,
        "load_level": res.load_level,
        "message": res.message,
        "speed": res.speed,
        "linear_structure": res.linear_structure,
        "tip": {
            "position": position,
            "displacement": displacement,
            "twist_deg": twist,
        },
        "nodes": {
            "eta": res.beam.eta,
            "position": res.positions,
            "displacement": res.displacements,
            "twist_deg": np.rad2deg(res.twist),
        },
        "members": [{"name": m.name, "eta": m.eta, "displacement": m.displacement, "twist_deg": m.twist_deg}
                    for m in res.members],
    }
    if tip is not None:
        doc["tip_member"] = tip
    if res.strips is not None:
        doc["strips"] = res.strips
    return doc


def _path_document(path, tip: str | None = None) -> dict:
    """The ``static --speeds --json`` document of the equilibria ``path``."""
    rows = []
    for r in path:
        _, d, tw = _tip(r, tip)
        rows.append({"speed": r.speed, "converged": r.converged, "tip_displacement": d, "tip_twist_deg": tw,
                     "iterations": r.iterations})
    doc = {"path": rows}
    if tip is not None:
        doc["tip_member"] = tip
    return doc


def _not_converged(res, where: str = "") -> ConvergenceError:
    U = f" at U = {res.speed:g} m/s" if res.speed else ""
    import math

    if not math.isfinite(res.residual_norm):  # an overflow, not a hard equilibrium
        hint = "the residual is not finite (an overflow): a value of the case may lie far outside a physical range"
    elif res.speed:
        hint = "the speed may be past divergence, or the structure too soft for its loads"
    else:
        hint = ("the load may be too large for the structure, or for the load steps allowed ([solver] adaptive, "
                "max_cutbacks)")
    return ConvergenceError(
        f"static equilibrium{U} did not converge{where}: reached load level {res.load_level:.4g}, "
        f"residual {res.residual_norm:.3e} ({res.message}); likely cause: {hint}", result=res)


def run_static(args) -> int:
    from flexwing.analysis.static import solve_static, static_path

    if args.speeds is not None and args.speed is not None:
        raise InputError("--speed", "give either --speed or --speeds, not both")
    check_outputs(args)
    case = load_case_arg(args)
    require_clamped(case, args, "a static equilibrium", "flexwing trim finds its equilibrium in flight")
    tip = tip_member(case, args.tip)
    heading = case_heading(case, args) + (" (linear structure)" if args.linear_structure else "")
    tip_word = "tip" if tip is None else f"{tip} tip"
    if args.speeds is not None:
        speeds = args.speeds
        progress = command_progress(args, "static", out=args.out)
        done = []  # each equilibrium as it is found: an interrupt keeps them

        def found(r):
            done.append(r)
            stage.advance(note=f"{r.speed:g} m/s")

        try:
            with progress.stage("equilibrium path", len(speeds), "speeds") as stage:
                path = static_path(case, speeds, linear_structure=args.linear_structure, progress=found)
        except KeyboardInterrupt:  # the speeds done, as a path marked unfinished
            save_unfinished(args, "static_path", _path_document(done, tip), done=len(done), total=len(speeds),
                            unit="speeds", result=list(done), case=case)
            raise
        doc = _path_document(path, tip)
        warn_if_outside(path, where="on the path")
        save_result(args, "static_path", doc, result=path, case=case)
        if args.plot:
            from flexwing.plot.static import plot_path

            plot_path(path, file=args.plot)
        if args.json:
            print_json(doc)
        else:
            print_table(["U (m/s)", "converged", "ux (m)", "uy (m)", "uz (m)", f"{tip_word} twist (deg)"],
                        [[row["speed"], row["converged"], *row["tip_displacement"], row["tip_twist_deg"]]
                         for row in doc["path"]],
                        title=f"{heading}: static path over {span_text(speeds, 'm/s')} ({len(speeds)} speeds)")
        failed = [r.speed for r in path if not r.converged]
        if failed:
            raise ConvergenceError(f"the equilibrium did not converge at {len(failed)} speed(s): "
                                   f"{', '.join(f'{u:g}' for u in failed)} m/s (the speed may be past divergence); "
                                   "the converged points were reported")
        return 0
    res = solve_static(case, speed=args.speed, linear_structure=args.linear_structure)
    doc = static_document(res, tip)
    if res.converged:
        warn_if_outside(res)
    save_result(args, "static", doc, result=res, case=case)
    if args.plot and res.converged:
        from flexwing.plot.wing3d import plot_wing

        plot_wing(res, file=args.plot, case=case)
    if args.json:
        print_json(doc)
    else:
        print(f"{heading}: static equilibrium at U = {res.speed:g} m/s")
        print(f"  converged: {res.converged} in {res.iterations} iterations, residual {res.residual_norm:.2e}")
        (x, y, z), (ux, uy, uz), twist = _tip(res, tip)
        label = "" if tip is None else f" of {tip}"
        print(f"  tip position{label}     ({x:.6g}, {y:.6g}, {z:.6g}) m")
        print(f"  tip displacement{label} ({ux:.6g}, {uy:.6g}, {uz:.6g}) m")
        print(f"  tip twist{label}        {twist:.6g} deg (nose-up)")
        if len(res.beam.members) > 1:
            for m in res.members:
                ux, uy, uz = m.tip_displacement
                print(f"  member {m.name:<12} end displacement ({ux:.6g}, {uy:.6g}, {uz:.6g}) m, "
                      f"twist {m.tip_twist_deg:.6g} deg")
        _stall_note(res)
    if not res.converged:
        raise _not_converged(res)
    return 0


def _stall_note(res) -> None:
    """Say so when strips are in separated flow: the equilibrium may lie past divergence."""
    if not res.strips:
        return
    sep = np.asarray(res.strips["f_st"]) < 0.99
    if sep.any():
        a = np.abs(np.asarray(res.strips["alpha_deg"]))
        print(f"  note: {int(sep.sum())} of {sep.size} strips in separated flow (|alpha| up to {a.max():.3g} deg); "
              "an equilibrium in stall may lie past the divergence speed")


def modes_document(res) -> dict:
    return {"modes": [{"frequency_hz": m.frequency_hz, "kind": m.kind, "order": m.order,
                       "energy_fractions": m.energy_fractions} for m in res.modes],
            "undeformed": res.undeformed}


def run_modes(args) -> int:
    from flexwing.analysis.modal import solve_modes

    if args.theodorsen and args.speeds is None:
        raise InputError("--theodorsen", "the lift deficiency belongs to the aeroelastic modes versus speed",
                         hint="add --speeds start:stop:count")
    if args.speeds is not None and args.store_eta is not None:
        raise InputError("--store-eta", "give either --speeds or --store-eta, not both")
    check_outputs(args)
    if args.about != "trim" and (args.speed is not None or args.rigid):
        raise InputError("--speed" if args.speed is not None else "--rigid", "belongs to --about trim",
                         hint="add --about trim (a free aircraft)")
    case = load_case_arg(args)
    if args.about == "trim":
        return _modes_about_trim(args, case)
    if args.speeds is not None:
        return _modes_versus_speed(args, case)
    if args.store_eta is not None:
        return _modes_versus_store(args, case)
    res = solve_modes(case, n=args.n, undeformed=args.undeformed)
    if len(res.modes) < args.n:
        note(args, f"--n {args.n}: the model has {len(res.modes)} modes; all of them are given")
    warn_if_outside(res, where="at the equilibrium")
    doc = modes_document(res)
    save_result(args, "modes", doc, result=res, case=case)
    if args.plot:
        from flexwing.plot.wing3d import plot_modes

        plot_modes(res, file=args.plot, case=case)
    if args.json:
        print_json(doc)
    else:
        about = "undeformed wing" if args.undeformed else "static equilibrium"
        if case.is_free:
            about = "undeformed structure (free: its six rigid-body motions first)"
        print_table(["#", "frequency (Hz)", "kind", "order"],
                    [[i + 1, m.frequency_hz, m.kind, m.order] for i, m in enumerate(res.modes)],
                    title=f"{case_heading(case, args)}: natural modes about the {about}")
    return 0


def stability_document(res) -> dict:
    """The document of the eigenvalues about trim over speeds (``modes --about trim``)."""
    return {"about": "trim", "sweep": [
        {"speed": float(U), "alpha_deg": float(res.trims[i].alpha_deg) if res.trims else None,
         "path_angle_deg": float(res.trims[i].path_angle_deg) if res.trims else None, "modes": [
            {"name": res.branch_kinds[j], "order": res.branch_orders[j],
             "eigenvalue": [float(res.branches[i, j].real), float(res.branches[i, j].imag)],
             "frequency_hz": float(res.frequency_hz[i, j]), "damping_ratio": float(res.damping_ratio[i, j])}
            for j in range(res.branches.shape[1])]}
        for i, U in enumerate(res.speeds)]}


def _modes_about_trim(args, case) -> int:
    from flexwing.analysis.flight import stability_sweep

    require_free(case, args)
    if args.undeformed or args.store_eta is not None or args.theodorsen:
        key = "--undeformed" if args.undeformed else "--store-eta" if args.store_eta is not None else "--theodorsen"
        raise InputError(key, "does not go with --about trim")
    if args.speed is not None and args.speeds is not None:
        raise InputError("--speed", "give either --speed or --speeds, not both")
    speeds = args.speeds if args.speeds is not None else np.array([args.speed if args.speed is not None
                                                                    else case.flight.speed], float)
    if np.any(speeds <= 0):
        raise InputError("--speed", "trim needs a speed > 0", value=float(speeds.min()))
    progress = command_progress(args, "modes", out=args.out)
    with progress.stage("stability about trim", len(speeds), "speeds",
                        lost=keeps_nothing("a sweep about trim")) as stage:
        res = stability_sweep(case, speeds, n_modes=args.n, rigid=args.rigid, refine=False,
                              progress=lambda p: stage.advance(note=f"{p.speed:g} m/s"))
    doc = stability_document(res)
    save_result(args, "modes_trim", doc, result=res, case=case)
    if args.plot:
        from flexwing.plot.flutter import plot_root_locus

        plot_root_locus(res, file=args.plot, case=case)
    if args.json:
        print_json(doc)
    elif len(res.speeds) == 1:
        tr = res.trims[0]
        print_table(["#", "mode", "eigenvalue (1/s)", "frequency (Hz)", "damping ratio"],
                    [[j + 1, f"{k} {o}" if k in ("flap", "lag", "twist", "axial", "hinge") else k,
                      f"{v.real:+.5g} {v.imag:+.5g}i", abs(v.imag) / (2 * np.pi), -v.real / max(abs(v), 1e-300)]
                     for j, (k, o, v) in enumerate(zip(res.branch_kinds, res.branch_orders, res.branches[0]))],
                    title=f"{case_heading(case, args)}: modes about trim at U = {res.speeds[0]:g} m/s "
                          f"(alpha {tr.alpha_deg:.3f} deg" + (f", {'glide' if tr.path_angle_deg < 0 else 'climb'} "
                                                                f"{tr.path_angle_deg:.3f} deg" if tr.path_angle_deg
                                                                else "") + ")" + (", rigid" if args.rigid else ""))
    else:
        heads = ["U (m/s)"] + [f"{k}{o if k in ('flap', 'lag', 'twist') else ''} f(Hz)/zeta"
                               for k, o in zip(res.branch_kinds, res.branch_orders)]
        rows = [[U] + [f"{res.frequency_hz[i, j]:.4g}/{res.damping_ratio[i, j]:.3g}" for j in range(res.branches.shape[1])]
                for i, U in enumerate(res.speeds)]
        print_table(heads, rows, title=f"{case_heading(case, args)}: modes about trim versus speed")
    if res.failed_speeds:
        raise ConvergenceError(f"stopped at {res.failed_speeds[0]:g} m/s: {res.messages[0]}")
    return 0


def _modes_versus_speed(args, case) -> int:
    from flexwing.analysis.flutter import modes_sweep

    speeds = args.speeds
    require_clamped(case, args, "a sweep of the frequencies versus speed about the static equilibrium",
                    "modes --about trim --speeds ... gives them about the trim in flight")
    check_theodorsen(args, case)
    if len(speeds) < 2:  # (one speed is a natural-modes run: --speed with --about trim, or --set flight.speed)
        raise InputError("--speeds", f"frequencies versus speed need at least two speeds, got {len(speeds)}",
                         value=",".join(f"{u:g}" for u in speeds), hint="e.g. --speeds 10:30:5")
    progress = command_progress(args, "modes", out=args.out)
    with progress.stage("modes versus speed", len(speeds), "speeds",
                        lost=keeps_nothing("a sweep of the modes")) as stage:
        res = modes_sweep(case, speeds, n_modes=args.n, progress=lambda p: stage.advance(note=f"{p.speed:g} m/s"),
                          lift_deficiency="theodorsen" if args.theodorsen else "jones")
    warn_if_outside(res, where="at an equilibrium of the sweep")
    osc, labels = res.oscillatory, res.branch_labels()

    def entry(i, j):
        e = {"frequency_hz": float(res.frequency_hz[i, j]), "damping_ratio": float(res.damping_ratio[i, j]),
             "kind": res.branch_kinds[j], "order": res.branch_orders[j], "label": labels[j]}
        if not osc[j]:  # a real root followed beside the modes: its rate is what it has
            e["real"] = True
            e["rate"] = float(res.branches[i, j].real)
        return e

    doc = {"lift_deficiency": res.lift_deficiency, "sweep": [
        {"speed": float(U), "modes": [entry(i, j) for j in range(res.branches.shape[1])]}
        for i, U in enumerate(res.speeds)]}
    save_result(args, "modes_speed", doc, result=res, case=case)
    if args.plot:
        from flexwing.plot.flutter import plot_vg

        plot_vg(res, file=args.plot, case=case)
    if args.json:
        print_json(doc)
    else:
        heads = ["U (m/s)"] + [f"{lab} f(Hz)/zeta" if osc[j] else f"{lab} s (1/s)" for j, lab in enumerate(labels)]
        rows = [[U] + [f"{res.frequency_hz[i, j]:.4g}/{res.damping_ratio[i, j]:.3g}" if osc[j]
                       else f"{res.branches[i, j].real:.4g}" for j in range(res.branches.shape[1])]
                for i, U in enumerate(res.speeds)]
        print_table(heads, rows, title=f"{case_heading(case, args)}: frequencies and damping versus speed, "
                                       f"{span_text(speeds, 'm/s')}")
    if res.failed_speeds:
        raise ConvergenceError(f"stopped at {res.failed_speeds[0]:g} m/s: {res.messages[0]}")
    return 0


def _modes_versus_store(args, case) -> int:
    from flexwing.analysis.modal import solve_modes
    from flexwing.io.case_file import set_case_value

    if not case.stores:
        raise InputError("--store-eta", "the case has no store to move", hint="add a [[store]] table")
    etas = args.store_eta
    rows = []
    progress = command_progress(args, "modes", out=args.out)
    try:
        with progress.stage("modes versus store position", len(etas), "positions") as stage:
            for eta in etas:
                c = set_case_value(case, "store.0.eta", float(eta))
                res = solve_modes(c, n=args.n, undeformed=args.undeformed)
                warn_if_outside(res, where=f"with the store at eta {eta:g}")
                rows.append({"store_eta": float(eta), "modes": modes_document(res)["modes"]})
                stage.advance(note=f"eta {eta:g}")
    except KeyboardInterrupt:  # the positions done, marked unfinished
        save_unfinished(args, "modes_store", {"store_sweep": list(rows)}, done=len(rows), total=len(etas),
                        unit="positions", case=case)
        raise
    doc = {"store_sweep": rows}
    save_result(args, "modes_store", doc, result=None, case=case)
    if args.plot:
        from flexwing.plot.flutter import plot_store_sweep

        plot_store_sweep(doc, file=args.plot, case=case)
    if args.json:
        print_json(doc)
    else:
        n = min(len(r["modes"]) for r in rows)
        heads = ["store eta"] + [f"f{j + 1} (Hz)" for j in range(n)]
        print_table(heads, [[r["store_eta"]] + [f"{m['frequency_hz']:.4g} {m['kind'][0]}{m['order']}" for m in r["modes"][:n]]
                            for r in rows], title=f"{case_heading(case, args)}: frequencies versus store position")
    return 0
