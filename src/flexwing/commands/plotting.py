"""``flexwing plot RESULT [--kind KIND] [--out FILE]``: draw a saved result again.

RESULT is a NAME.nc written by --out (or any of its sibling files).  The kinds a result
can be drawn as depend on what it holds; the first listed is the default:

- static equilibrium:   deformed, spanwise
- equilibrium path:     path, deformed, spanwise
- modes:                modes, mode, animation
- flutter / modes vs U: vg, root-locus, flutter-mode, animation
- store sweep:          store-sweep
- time history:         animation (--every N keeps one recorded step in N)

Without --out the figure goes beside the result as NAME_KIND.png (.gif for an animation).
The path written is printed.
"""

from __future__ import annotations

from pathlib import Path

from flexwing.errors import InputError

KINDS = {
    "static": ("deformed", "spanwise"),
    "static_path": ("path", "deformed", "spanwise"),
    "modes": ("modes", "mode", "animation"),
    "flutter": ("vg", "root-locus", "flutter-mode", "animation"),
    "store_sweep": ("store-sweep",),
    "time_history": ("animation",),
}
ALL_KINDS = tuple(dict.fromkeys(k for ks in KINDS.values() for k in ks))


def register(sub) -> None:
    p = sub.add_parser("plot", help="draw a saved result (NAME.nc written by --out)",
                       description=__doc__.split("\n\n", 1)[1], formatter_class=_raw())
    p.add_argument("result", metavar="RESULT", help="result file NAME.nc (or NAME.json / NAME.csv beside it)")
    p.add_argument("--kind", choices=ALL_KINDS, help="what to draw (default: the first kind of the result)")
    p.add_argument("--out", metavar="FILE", help="image file (.png or .svg; .gif/.mp4 for an animation)")
    p.add_argument("--svg", action="store_true", help="also write an SVG beside the PNG")
    p.add_argument("--mode", default="1", help="mode number from 1, or a label such as 'twist 1' (mode, animation)")
    p.add_argument("--modes", help="comma list of modes for --kind modes (default: the first six)")
    p.add_argument("--scale", type=float, default=1.0, help="displacement magnification of 3-D views (default 1)")
    p.add_argument("--damping", choices=("ratio", "growth"), default="ratio",
                   help="vg: damping ratio or growth rate Re s (default ratio)")
    p.add_argument("--normalise", action="store_true", help="vg: frequencies relative to the first speed")
    p.add_argument("--branches", help="vg / root-locus: comma list of branch labels ('flap 1,twist 1')")
    p.add_argument("--frames", type=int, default=24, help="animation: frames per cycle (default 24)")
    p.add_argument("--fps", type=int, default=12, help="animation: frames per second (default 12)")
    p.add_argument("--every", type=int, default=1, help="time-history animation: one frame per N recorded steps")
    p.set_defaults(func=run_plot)


def _raw():
    import argparse

    return argparse.RawDescriptionHelpFormatter


def _mode_arg(text: str):
    text = text.strip()
    return int(text) if text.isdigit() else text


def _list(text):
    return None if not text else [_mode_arg(t) for t in text.split(",") if t.strip()]


def run_plot(args) -> int:
    from flexwing.io.results import beam_from_dataset, case_from_dataset, dataset_to_result, load_dataset, result_file

    ds = load_dataset(args.result)
    rkind = ds.attrs["result_kind"]
    if rkind not in KINDS:
        raise InputError("RESULT", f"a {rkind} result has no plot", hint="results that plot: " + ", ".join(KINDS))
    kind = args.kind or KINDS[rkind][0]
    if kind not in KINDS[rkind]:
        raise InputError("--kind", f"a {rkind.replace('_', ' ')} result cannot be drawn as {kind!r}",
                         value=kind, hint="allowed: " + ", ".join(KINDS[rkind]))
    if args.frames < 2 or args.fps < 1 or args.every < 1:
        raise InputError("--frames", "need at least 2 frames, 1 frame per second and --every >= 1")
    result = dataset_to_result(ds)
    case = case_from_dataset(ds)
    beam = beam_from_dataset(ds, case) if "reference_position" in ds else None
    anim = kind == "animation"
    src = result_file(args.result)
    out = Path(args.out) if args.out else src.with_name(f"{src.stem}_{kind}" + (".gif" if anim else ".png"))
    if anim and out.suffix.lower() not in (".gif", ".mp4"):
        raise InputError("--out", f"an animation is written as .gif (or .mp4), not {out.suffix or 'no suffix'}",
                         value=str(out))
    if not anim and out.suffix.lower() not in (".png", ".svg"):
        raise InputError("--out", f"a figure is written as .png or .svg, not {out.suffix or 'no suffix'}", value=str(out))
    _draw(kind, rkind, result, out, args, case=case, beam=beam)
    print(out)
    return 0


def _draw(kind, rkind, result, out, args, *, case, beam) -> None:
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
        w3.plot_wing(res, file=out, scale=args.scale, svg=svg)
    elif kind == "spanwise":
        st.plot_spanwise(result, file=out, svg=svg)
    elif kind == "path":
        st.plot_path(result, file=out, svg=svg)
    elif kind == "modes":
        w3.plot_modes(result, modes=_list(args.modes), file=out, beam=beam, case=case, svg=svg)
    elif kind == "mode":
        w3.plot_mode(result, _mode_arg(args.mode), file=out, beam=beam, case=case, svg=svg)
    elif kind == "animation" and rkind == "modes":
        w3.animate_mode(result, _mode_arg(args.mode), file=out, beam=beam, case=case, frames=args.frames, fps=args.fps)
    elif kind == "animation" and rkind == "time_history":
        w3.animate_history(result, file=out, beam=beam, case=case, every=args.every, fps=args.fps, scale=args.scale)
    elif kind == "animation":
        w3.animate_flutter_mode(result, file=out, beam=beam, case=case, frames=args.frames, fps=args.fps)
    elif kind == "vg":
        branches = [b.strip() for b in args.branches.split(",")] if args.branches else None
        fl.plot_vg(result, file=out, case=case, damping=args.damping, normalise=args.normalise, branches=branches, svg=svg)
    elif kind == "root-locus":
        branches = [b.strip() for b in args.branches.split(",")] if args.branches else None
        fl.plot_root_locus(result, file=out, case=case, branches=branches, svg=svg)
    elif kind == "flutter-mode":
        w3.plot_flutter_mode(result, file=out, beam=beam, case=case, svg=svg)
    elif kind == "store-sweep":
        fl.plot_store_sweep(result, file=out, case=case, svg=svg)
    else:  # pragma: no cover - KINDS and this table agree
        raise InputError("--kind", f"unknown kind {kind!r}")
