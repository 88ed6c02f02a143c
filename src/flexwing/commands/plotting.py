"""``flexwing plot RESULT [--kind KIND] [--out FILE]``: draw a saved result again.

RESULT is a NAME.nc written by --out (or any of its sibling files).  The kinds a result
can be drawn as depend on what it holds; the first listed is the default:

- static equilibrium:         deformed, spanwise, vtk
- equilibrium path:           path, deformed, spanwise, vtk
- modes:                      modes, mode, animation, vtk
- flutter / modes vs U:       vg, root-locus, flutter-mode, animation, vtk
- store sweep:                store-sweep
- flutter versus U0:          flutter-u0
- time history:               history, animation (--every N keeps one step in N), vtk
- limit cycles (lco):         bifurcation
- limit-cycle branch:         branch (lco --continuation)
- gust frequency response:    bode, psd (with turbulence)
- tuned gusts:                tuned-gust
- parameter sweep:            sweep
- section run:                loops (periodic runs) or section-history
- polar:                      polar

Without --out the figure goes beside the result as NAME_KIND.png (.gif for an animation;
for vtk NAME.vtu, or NAME.pvd and the folder NAME_vtu/ for a series, to open in ParaView).
The path written is printed.
"""

from __future__ import annotations

from pathlib import Path

from flexwing.commands._common import Bounds, add_number, check_figure_path
from flexwing.errors import InputError

KINDS = {
    "static": ("deformed", "spanwise", "vtk"),
    "static_path": ("path", "deformed", "spanwise", "vtk"),
    "modes": ("modes", "mode", "animation", "vtk"),
    "flutter": ("vg", "root-locus", "flutter-mode", "animation", "vtk"),
    "store_sweep": ("store-sweep",),
    "flutter_u0": ("flutter-u0",),
    "time_history": ("history", "animation", "vtk"),
    "bifurcation": ("bifurcation",),
    "lco_branch": ("branch",),
    "gust_response": ("bode", "psd"),
    "tuned_gust": ("tuned-gust",),
    "sweep": ("sweep",),
    "section": ("loops", "section-history"),
    "polar": ("polar",),
}
ALL_KINDS = tuple(dict.fromkeys(k for ks in KINDS.values() for k in ks))
#: what each result kind is, in words (for messages)
KIND_NAMES = {"static": "static equilibrium", "static_path": "equilibrium path", "modes": "modes",
              "flutter": "flutter (or modes versus speed)", "store_sweep": "store sweep",
              "flutter_u0": "flutter versus U0", "time_history": "time history", "bifurcation": "limit cycles",
              "lco_branch": "limit-cycle branch",
              "gust_response": "gust response", "tuned_gust": "tuned gusts", "sweep": "parameter sweep",
              "section": "section run", "polar": "polar"}
FIGURES = (".png", ".svg", ".pdf")
ANIMATIONS = (".gif", ".mp4")


def register(sub) -> None:
    p = sub.add_parser("plot", help="draw a saved result (NAME.nc written by --out), or write it for ParaView",
                       description=__doc__.split("\n\n", 1)[1], formatter_class=_raw())
    p.add_argument("result", metavar="RESULT", help="result file NAME.nc (or NAME.json / NAME.csv beside it)")
    p.add_argument("--kind", choices=ALL_KINDS, help="what to draw (default: the first kind of the result)")
    p.add_argument("--out", metavar="FILE", help="image file (.png, .svg or .pdf; .gif/.mp4 for an animation; "
                                                 ".vtu or .pvd for vtk)")
    p.add_argument("--svg", action="store_true", help="also write an SVG beside the PNG")
    p.add_argument("--mode", default=None, help="mode number from 1, or a label such as 'twist 1' (mode, animation)")
    p.add_argument("--modes", help="comma list of modes for --kind modes (default: the first six)")
    add_number(p, "--scale", bounds=Bounds(0.0, 1e6, low_open=True), default=None,
               help="deformed, animation of a time history: displacement magnification (default 1)")
    p.add_argument("--damping", choices=("ratio", "growth"), default=None,
                   help="vg: damping ratio or growth rate Re s (default ratio)")
    p.add_argument("--normalise", action="store_true", help="vg: frequencies relative to the first speed")
    p.add_argument("--branches", help="vg / root-locus: comma list of branch labels ('flap 1,twist 1')")
    add_number(p, "--frames", bounds=Bounds(2, 1000, integer=True), default=None,
               help="animation of a mode or a flutter mode: frames per cycle (default 24)")
    add_number(p, "--fps", bounds=Bounds(1, 120, integer=True), default=None,
               help="animation: frames per second (default 12)")
    add_number(p, "--every", bounds=Bounds(1, 10_000_000, integer=True), default=None,
               help="time history (animation, vtk): one frame per N recorded steps (default 1; vtk: at most 200 frames)")
    p.set_defaults(func=run_plot)


#: the options that apply to some kinds only: option -> (where, applies(kind, result kind))
_ONLY_FOR = {
    "mode": ("--mode", "mode, or animation of modes",
             lambda k, r: k == "mode" or (k == "animation" and r == "modes")),
    "modes": ("--modes", "modes", lambda k, r: k == "modes"),
    "scale": ("--scale", "deformed, or animation of a time history",
              lambda k, r: k == "deformed" or (k == "animation" and r == "time_history")),
    "damping": ("--damping", "vg", lambda k, r: k == "vg"),
    "normalise": ("--normalise", "vg", lambda k, r: k == "vg"),
    "branches": ("--branches", "vg, root-locus", lambda k, r: k in ("vg", "root-locus")),
    "frames": ("--frames", "animation of modes or of a flutter mode",
               lambda k, r: k == "animation" and r in ("modes", "flutter")),
    "fps": ("--fps", "animation", lambda k, r: k == "animation"),
    "every": ("--every", "animation or vtk of a time history",
              lambda k, r: r == "time_history" and k in ("animation", "vtk")),
    "svg": ("--svg", "a figure (not an animation, vtk, a section run or a polar)",
            lambda k, r: k not in ("animation", "vtk", "loops", "section-history", "polar")),
}


def _options_that_apply(args, kind: str, rkind: str) -> None:
    """Refuse an option given that this kind of drawing does not read (exit code 2)."""
    for attr, (flag, where, applies) in _ONLY_FOR.items():
        value = getattr(args, attr, None)
        if value not in (None, False) and not applies(kind, rkind):
            raise InputError(flag, f"does not apply to --kind {kind} of a {KIND_NAMES[rkind]} result",
                             value=value, hint=f"it applies to: {where}")


def _raw():
    import argparse

    return argparse.RawDescriptionHelpFormatter


def _mode_arg(text: str, key: str = "--mode"):
    text = text.strip()
    if not text:
        raise InputError(key, "an empty mode", value=text, hint="a number from 1, or a label such as 'twist 1'")
    return int(text) if text.isdigit() else text


def _list(text):
    if text is None:
        return None
    items = text.split(",")
    if not text.strip() or any(not t.strip() for t in items):
        raise InputError("--modes", f"an empty item in {text!r}", value=text,
                         hint="a comma list of numbers from 1 or labels, e.g. 1,2,'twist 1'")
    return [_mode_arg(t, "--modes") for t in items]


def _target(args, src: Path, kind: str, rkind: str, result) -> Path:
    """The file to write, its suffix checked against the kind (and its folder writable)."""
    if kind == "vtk":
        series = rkind in ("static_path", "time_history")
        default = ".pvd" if series else ".vtu"
        out = Path(args.out) if args.out else src.with_name(src.stem + default)
        if out.suffix.lower() != default:
            what = "a series (an index .pvd and a folder of .vtu files)" if series else "one .vtu file"
            raise InputError("--out", f"a {KIND_NAMES[rkind]} is written for ParaView as {what}, not "
                             f"{out.suffix or 'a file without a suffix'}", value=str(out), hint=f"name it ...{default}")
        return check_figure_path(out, "--out", suffixes=(default,))
    anim = kind == "animation"
    out = Path(args.out) if args.out else src.with_name(f"{src.stem}_{kind}" + (".gif" if anim else ".png"))
    suffixes = ANIMATIONS if anim else FIGURES
    if out.suffix.lower() not in suffixes:
        what = "an animation" if anim else "a figure"
        raise InputError("--out", f"{what} is written as {', '.join(suffixes)}, not {out.suffix or 'no suffix'}",
                         value=str(out))
    return check_figure_path(out, "--out", suffixes=suffixes)


def run_plot(args) -> int:
    from flexwing.io.results import beam_from_dataset, case_from_dataset, dataset_to_result, load_dataset, result_file

    ds = load_dataset(args.result)
    rkind = ds.attrs["result_kind"]
    if rkind not in KINDS:
        raise InputError("RESULT", f"a {rkind} result has no plot",
                         hint="results that plot: " + ", ".join(KIND_NAMES[k] for k in KINDS))
    if args.kind is not None and args.kind not in KINDS[rkind]:
        raise InputError("--kind", f"a {KIND_NAMES[rkind]} result cannot be drawn as {args.kind!r}",
                         value=args.kind, hint="allowed: " + ", ".join(KINDS[rkind]))
    src = result_file(args.result)
    result = dataset_to_result(ds)
    kind = args.kind or KINDS[rkind][0]
    if args.kind is None and rkind == "section" and not result.periodic:
        kind = "section-history"
    _options_that_apply(args, kind, rkind)
    out = _target(args, src, kind, rkind, result)
    case = case_from_dataset(ds)
    beam = beam_from_dataset(ds, case) if "reference_position" in ds else None
    if kind == "vtk":
        from flexwing.io.vtk import write_result_vtk

        written = write_result_vtk(out.parent, out.stem, result, case=case, every=args.every)
        if not written:
            raise InputError("--kind", f"this {KIND_NAMES[rkind]} result has no configuration to write",
                             hint="a flutter result needs a flutter point")
        print(written[0])
        return 0
    _draw(kind, rkind, result, out, args, case=case, beam=beam, ds=ds)
    print(out)
    return 0


def _draw(kind, rkind, result, out, args, *, case, beam, ds) -> None:
    from flexwing.plot import flutter as fl
    from flexwing.plot import static as st
    from flexwing.plot import wing3d as w3

    svg = args.svg
    if kind == "deformed":
        res = result
        if rkind == "static_path":
            ok = [r for r in result if r.converged]
            step = max(1, -(-len(ok) // 6))
            res = ok[::step] if ok else result
        w3.plot_wing(res, file=out, scale=args.scale or 1.0, svg=svg)
    elif kind == "spanwise":
        st.plot_spanwise(result, file=out, svg=svg)
    elif kind == "path":
        st.plot_path(result, file=out, svg=svg)
    elif kind in ("modes", "mode") or (kind == "animation" and rkind == "modes"):
        flag = "--modes" if kind == "modes" else "--mode"
        mode = _mode_arg("1" if args.mode is None else args.mode)
        try:
            if kind == "modes":
                w3.plot_modes(result, modes=_list(args.modes), file=out, beam=beam, case=case, svg=svg)
            elif kind == "mode":
                w3.plot_mode(result, mode, file=out, beam=beam, case=case, svg=svg)
            else:
                w3.animate_mode(result, mode, file=out, beam=beam, case=case, frames=args.frames or 24,
                                fps=args.fps or 12)
        except InputError as exc:
            if exc.key not in ("mode", "modes"):
                raise
            raise InputError(flag, exc.message, value=exc.value, hint=exc.hint) from None
    elif kind == "animation" and rkind == "time_history":
        w3.animate_history(result, file=out, beam=beam, case=case, every=args.every or 1, fps=args.fps or 12,
                           scale=args.scale or 1.0)
    elif kind == "animation":
        w3.animate_flutter_mode(result, file=out, beam=beam, case=case, frames=args.frames or 24, fps=args.fps or 12)
    elif kind == "vg":
        branches = [b.strip() for b in args.branches.split(",")] if args.branches else None
        fl.plot_vg(result, file=out, case=case, damping=args.damping or "ratio", normalise=args.normalise,
                   branches=branches, svg=svg)
    elif kind == "root-locus":
        branches = [b.strip() for b in args.branches.split(",")] if args.branches else None
        fl.plot_root_locus(result, file=out, case=case, branches=branches, svg=svg)
    elif kind == "flutter-mode":
        w3.plot_flutter_mode(result, file=out, beam=beam, case=case, svg=svg)
    elif kind == "store-sweep":
        fl.plot_store_sweep(result, file=out, case=case, svg=svg)
    elif kind == "flutter-u0":
        fl.plot_flutter_u0(result, file=out, case=case, svg=svg)
    elif kind == "history":
        from flexwing.plot.history import plot_history

        plot_history(result, file=out, case=case, svg=svg)
    elif kind == "bifurcation":
        from flexwing.plot.history import plot_bifurcation

        plot_bifurcation(result, file=out, case=case, svg=svg)
    elif kind == "branch":
        from flexwing.plot.bifurcation import plot_branch

        plot_branch(result, file=out, svg=svg)
    elif kind in ("bode", "psd", "tuned-gust"):
        from flexwing.plot import gust

        if kind == "psd" and result.turbulence is None:
            raise InputError("--kind", "this gust response was computed without turbulence: it has no spectrum",
                             hint="run flexwing gust with --turbulence von-karman (or dryden)")
        draw = {"bode": gust.plot_gust_response, "psd": gust.plot_gust_psd, "tuned-gust": gust.plot_tuned_gust}[kind]
        draw(result, file=out, case=case, svg=svg)
    elif kind == "sweep":
        from flexwing.plot.sweep import plot_sweep

        plot_sweep(result, file=out, case=case, svg=svg)
    elif kind in ("loops", "section-history"):
        from flexwing.io.results.aero import section_polar
        from flexwing.plot.aero import save_section_figure

        if kind == "loops" and not result.periodic:
            raise InputError("--kind", "a section run that is not periodic has no loops", hint="--kind section-history")
        save_section_figure(result, out, kind="loops" if kind == "loops" else "history", polar=section_polar(ds))
    elif kind == "polar":
        from flexwing.plot.aero import save_polar_figure

        save_polar_figure(result, out)
    else:  # pragma: no cover - KINDS and this table agree
        raise InputError("--kind", f"unknown kind {kind!r}")
