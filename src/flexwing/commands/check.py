"""``flexwing check CASE [--json]``: validate a case file and print a short summary.

Exit code 0 when the case is valid (warnings are printed to stderr), 2 when it is not (the
error names every offending key).  An airfoil given as a file is read as a polar.  With ``--json`` the summary, or the list of problems, is
printed to stdout as JSON.
"""

from __future__ import annotations

import json
import sys
import warnings
from dataclasses import asdict
from pathlib import Path

from flexwing.commands._common import add_case_argument, load_case_arg
from flexwing.errors import InputError


def register(subparsers) -> None:
    p = subparsers.add_parser("check", help="validate a case file and print a summary",
                              description="Validate a case file (TOML) and print a short summary of it.")
    add_case_argument(p)
    p.add_argument("--json", action="store_true", help="print the summary (or the problems) as JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from flexwing.io.case_file import CaseError, CaseWarning

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", CaseWarning)
        try:
            case = load_case_arg(args)
        except InputError as exc:
            if args.json:
                problems = exc.problems if isinstance(exc, CaseError) else ()
                listed = [{"key": p.key, "line": p.line, "message": p.message, "hint": p.hint} for p in problems]
                print(json.dumps({"valid": False, "case": str(args.case), "problems": listed or
                                  [{"key": exc.key, "line": None, "message": str(exc), "hint": exc.hint}]}, indent=2))
            raise
        _check_polar_file(case)
    found = [w.message for w in caught if issubclass(w.category, CaseWarning)]
    for w in caught:
        if not issubclass(w.category, CaseWarning):
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    for message in found:
        print(f"flexwing check: warning: {message}", file=sys.stderr)
    summary = summarise(case)
    if args.json:
        summary = {"valid": True, "case": str(args.case)} | summary | {
            "warnings": [{"key": m.key, "message": str(m)} for m in found]}
        print(json.dumps(summary, indent=2))
    else:
        print(format_summary(summary, str(args.case), len(found)))
    return 0


def _check_polar_file(case) -> None:
    """Read an airfoil polar given as a file, so that a file that is not a polar fails here; with
    airfoils at the stations, build the strips' blended polars too."""
    from flexwing.io.schema import BUILTIN_AIRFOILS

    if any(m.airfoil is not None or any(s.airfoil is not None for s in m.sections) for m in case.members):
        from flexwing.aero.strips import make_aero_model

        make_aero_model(case)
    if case.aero.airfoil in BUILTIN_AIRFOILS:
        return
    try:
        from flexwing.aero.polar import load_polar
    except ImportError:  # the polar library is not part of this build
        return
    try:
        load_polar(case.aero.airfoil)
    except InputError as exc:
        raise InputError("aero.airfoil", f"{case.aero.airfoil} is not a readable polar: {exc}") from None


def _sections(sections) -> list[dict]:
    return [{"eta": s.eta, "chord": s.chord, "GJ": s.GJ, "EI_flap": s.EI_flap, "EI_lag": s.EI_lag, "mass": s.mass,
             "twist_deg": s.twist_deg, "airfoil": s.airfoil, "stiffness_matrix": s.stiffness is not None}
            for s in sections]


def _inertia_text(member: dict) -> str:
    """``, lumped-corrected inertia`` where a member's inertia is not the default."""
    return "" if member.get("inertia", "lumped") == "lumped" else f", {member['inertia']} inertia"


def summarise(case) -> dict:
    """The facts ``check`` reports about a valid case, as plain data.  Every case lists its
    ``members``, ``joints`` and ``clamps``; a one-wing case also gives its wing's ``span``,
    ``reference_line``, ``elements`` and ``sections`` at the top level."""
    members = [{"name": m.name, "span": m.span, "reference_line": [list(p) for p in m.reference_line],
                "straight": len(m.reference_line) == 2, "elements": m.elements, "aero": m.aero,
                "airfoil": m.airfoil, "inertia": m.inertia, "sections": _sections(m.sections)} for m in case.members]
    out = {"title": case.title}
    if len(case.members) == 1:
        w = members[0]
        out |= {k: w[k] for k in ("span", "reference_line", "straight", "elements", "sections")}
    out |= {
        "members": members,
        "joints": [{"at": [str(j.a), str(j.b)], "kind": j.kind.value, "axis": list(j.axis), "stiffness": j.stiffness,
                    "damping": j.damping} for j in case.joints],
        "clamps": [str(c.at) for c in case.clamps],
        "stores": [asdict(s) for s in case.stores],
        "loads": [asdict(ld) for ld in case.loads],
        "flight": asdict(case.flight),
        "damping": asdict(case.damping),
        "aero": {"airfoil": case.aero.airfoil, "model": case.aero.model, "constants": dict(case.aero.constants),
                 "apparent_mass": case.aero.apparent_mass, "induced": case.aero.induced, "mirror": case.aero.mirror,
                 "tip_loss": case.aero.tip_loss, "tip_loss_tau": case.aero.tip_loss_tau,
                 "tip_loss_table": [list(r) for r in case.aero.tip_loss_table]},
        "solver": asdict(case.solver),
    }
    if case.is_free or case.controls or case.thrusts:
        out |= _aircraft(case)
    return out


def _aircraft(case) -> dict:
    """A free aircraft's mass properties (undeformed, the case's root angle of attack), body,
    controls and thrusts."""
    from flexwing.structure.mesh import build_beam
    from flexwing.system.aircraft import mass_properties

    beam = build_beam(case)
    mp = mass_properties(beam)
    out = {"mass_properties": mp.as_dict() | {"reference": str(case.reference_point)}}
    if case.body is not None:
        out["body"] = {"reference": str(case.reference_point), "trim_control": case.body.trim_control}
    out["controls"] = [{"name": c.name, "member": c.member, "eta": list(c.eta), "hinge": c.hinge, "gain": c.gain,
                        "cl_delta": c.increments[0], "cm_delta": c.increments[1], "cd_delta": c.increments[2],
                        "deflection_deg": c.deflection_deg} for c in case.controls]
    out["thrusts"] = [{"name": th.name, "at": str(th.at), "direction": list(th.direction), "follower": th.follower,
                       "magnitude": th.magnitude} for th in case.thrusts]
    return out


def _g(x) -> str:
    return f"{x:g}"


def _direction(f: dict) -> str:
    d = list(f.get("gravity_direction", (0.0, 0.0, -1.0)))
    return "" if d == [0.0, 0.0, -1.0] or not f["gravity"] else " along [" + ", ".join(_g(x) for x in d) + "]"


def _three_dimensional(a: dict) -> str:
    if a.get("induced", "none") != "none":
        return ", lifting line" + ("" if a.get("mirror", True) else " (no mirror plane)")
    if a.get("tip_loss", "none") == "exponential":
        return f", tip loss (exponential, tau {_g(a['tip_loss_tau'])})"
    if a.get("tip_loss_table"):
        return f", tip loss (table of {len(a['tip_loss_table'])} rows)"
    return ""


def _section_text(secs: list[dict], airfoil: str) -> str:
    first = secs[0]
    if len(secs) == 1:
        sec = "uniform"
    else:
        sec = f"{len(secs)} stations (eta " + ", ".join(_g(x["eta"]) for x in secs) + "), root"
    sec += (f": chord {_g(first['chord'])} m, GJ {_g(first['GJ'])}, EI_flap {_g(first['EI_flap'])}, "
            f"EI_lag {_g(first['EI_lag'])} N m^2, {_g(first['mass'])} kg/m")
    if any(x["stiffness_matrix"] for x in secs):
        sec += ", full stiffness matrix"
    if any(x["airfoil"] for x in secs):
        sec += ", airfoils " + " / ".join(Path(x["airfoil"] or airfoil).stem for x in secs)
    twists = [x["twist_deg"] for x in secs]
    if any(twists):
        sec += (f", built-in twist {_g(twists[0])} deg" if len(secs) == 1 else
                ", built-in twist " + " / ".join(_g(t) for t in twists) + " deg")
    return sec


def format_summary(s: dict, name: str, n_warnings: int) -> str:
    multi = len(s["members"]) > 1
    stores = "; ".join(f"{_g(st['mass'])} kg at " + (f"{st['member'] or s['members'][0]['name']}:" if multi else "eta ")
                       + _g(st['eta']) for st in s["stores"]) or "none"
    loads = "; ".join(f"{'follower' if ld['follower'] else 'fixed'} F={list(ld['force'])} N "
                      f"M={list(ld['moment'])} N m at eta {_g(ld['eta'])}" for ld in s["loads"]) or "none"
    f, d, a = s["flight"], s["damping"], s["aero"]
    damping = []
    if d["ratios"]:
        damping.append("ratios " + ", ".join(_g(z) for z in d["ratios"]))
    kinds = [(k, d.get(f"{k}_ratio")) for k in ("flap", "lag", "twist")]
    if any(z is not None for _, z in kinds):
        damping.append("by kind " + ", ".join(f"{k} {_g(z or 0.0)}" for k, z in kinds)
                       + f" (lowest {d['kind_modes']} modes)")
    if d["rayleigh_mass"] or d["rayleigh_stiffness"]:
        damping.append(f"Rayleigh {_g(d['rayleigh_mass'])} 1/s, {_g(d['rayleigh_stiffness'])} s")
    constants = ", ".join(f"{k} {_g(v)}" for k, v in a["constants"].items())
    rows = []
    for m in s["members"]:
        shape = f"{'straight' if m['straight'] else str(len(m['reference_line']) - 1) + ' segments'}"
        if len(s["members"]) == 1:
            rows += [("wing", f"{shape}, span {_g(m['span'])} m, {m['elements']} elements" + _inertia_text(m)),
                     ("sections", _section_text(m["sections"], m["airfoil"] or s["aero"]["airfoil"]))]
            continue
        first, last = m["reference_line"][0], m["reference_line"][-1]
        where = f"from ({', '.join(_g(x) for x in first)}) to ({', '.join(_g(x) for x in last)}) m"
        rows += [(f"member {m['name']}", f"{shape}, length {_g(m['span'])} m {where}, {m['elements']} elements"
                  + _inertia_text(m) + ("" if m["aero"] else ", no strips")),
                 ("", "sections " + _section_text(m["sections"], m["airfoil"] or s["aero"]["airfoil"]))]
    if len(s["members"]) > 1 or s["joints"] or s["clamps"] != [f"{s['members'][0]['name']}:0.0"]:
        def joint(j):
            text = f"{j['at'][0]} - {j['at'][1]} {j['kind']}"
            if j["kind"] == "hinge":
                text += (f" about [{', '.join(_g(x) for x in j['axis'])}], spring {_g(j['stiffness'])} N m/rad"
                         + (f", dashpot {_g(j['damping'])} N m s/rad" if j["damping"] else ""))
            return text

        rows.append(("joints", f"{len(s['joints'])}: " + "; ".join(joint(j) for j in s["joints"])
                     if s["joints"] else "none"))
        rows.append(("clamps", ", ".join(s["clamps"]) or f"none: free flight ([body], reference "
                                                          f"{s.get('body', {}).get('reference', '')})"))
    if "mass_properties" in s:
        mp = s["mass_properties"]
        I = mp["inertia"]
        rows.append(("mass", f"{_g(mp['mass'])} kg, centre of gravity ({', '.join(f'{x:.4g}' for x in mp['cg'])}) m"))
        rows.append(("inertia", "about the centre of gravity, Ixx Iyy Izz " + " ".join(f"{I[k][k]:.5g}" for k in range(3))
                     + f", Ixz {I[0][2]:.4g}, Ixy {I[0][1]:.4g}, Iyz {I[1][2]:.4g} kg m^2"))
        for c in s.get("controls", []):
            rows.append(("control", f"{c['name']} on {c['member']} eta {_g(c['eta'][0])}-{_g(c['eta'][1])}, hinge "
                                    f"{_g(c['hinge'])} c, gain {_g(c['gain'])}, dCL/dd {c['cl_delta']:.4g}, "
                                    f"dCM/dd {c['cm_delta']:.4g}, dCD/d|d| {c['cd_delta']:.4g} per rad"))
        for th in s.get("thrusts", []):
            mag = "trimmed" if th["magnitude"] is None else f"{_g(th['magnitude'])} N"
            rows.append(("thrust", f"{th['name']} at {th['at']} along [{', '.join(_g(x) for x in th['direction'])}]"
                                   f"{' (follower)' if th['follower'] else ''}, {mag}"))
    rows += [
        ("stores", f"{len(s['stores'])}: {stores}" if s["stores"] else stores),
        ("loads", f"{len(s['loads'])}: {loads}" if s["loads"] else loads),
        ("flight", f"speed {_g(f['speed'])} m/s, density {_g(f['density'])} kg/m^3, root AoA "
                   f"{_g(f['root_aoa_deg'])} deg, gravity {_g(f['gravity']) + ' m/s^2' if f['gravity'] else 'off'}"
                   + _direction(f)),
        ("aero", f"{a['airfoil']}, {a['model']}" + (f" ({constants})" if constants else "")
         + (", apparent mass" if a.get("apparent_mass") else "") + _three_dimensional(a)),
        ("damping", "; ".join(damping) or "none"),
    ]
    lines = [s["title"] or "(untitled case)", f"  {'file':<9} {name}"]
    width = max(9, *(len(k) for k, _ in rows))
    lines += [f"  {k:<{width}} {v}" for k, v in rows]
    lines.append(f"valid ({n_warnings} warning{'s' if n_warnings != 1 else ''})" if n_warnings else "valid")
    return "\n".join(lines)
