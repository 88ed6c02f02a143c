"""The pieces of the reproduction: each computes what it needs (through :class:`Analyses`), writes
its tables (CSV) and figures (PNG + SVG) and returns what the report says about them.

A piece is ``run(ctx) -> None``; it calls ``ctx.table(stem, rows, caption)``,
``ctx.figure(fig, stem, caption)`` and ``ctx.note(text)``.  The order of :data:`PIECES` is the
order of the run and of the report.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from flexwing.studies.reproduce import figures as F
from flexwing.studies.reproduce import paper
from flexwing.studies.reproduce.analyses import FLUTTER_CASE, POLAR
from flexwing.studies.reproduce.tables import pct


@dataclass(frozen=True)
class Piece:
    name: str
    title: str
    run: Callable
    always: bool = False  # re-run even when resuming (cheap pieces derived from others' files)


STORE_LABEL = "with store at the tip"
MARGIN_FROM = 10.0  # m/s: the flutter margin of the twist branch is looked for from this speed up


def _f(v):
    return None if v is None or not math.isfinite(float(v)) else float(v)


# ---- Table 1 ----------------------------------------------------------------------------------
def table1(ctx):
    A = ctx.analyses
    rows = []
    for store, role in ((False, "no_store"), (True, "store")):
        m_grav = A.modes(role)
        m_und = A.modes(role, undeformed=True)
        for label, kind, order in paper.TABLE1_MODES:
            ours = _freq(m_grav, kind, order)
            und = _freq(m_und, kind, order)
            pm = paper.TABLE1[(store, "model")].get((kind, order))
            pe = paper.TABLE1[(store, "experiment")].get((kind, order))
            rows.append({
                "configuration": STORE_LABEL if store else "without store",
                "mode": label, "kind": kind, "order": order,
                "paper_model_hz": pm, "paper_experiment_hz": pe,
                "paper_percent": paper.TABLE1_PERCENT[store].get((kind, order)),
                "flexwing_hz": ours, "diff_model_pct": pct(ours, pm), "diff_experiment_pct": pct(ours, pe),
                "flexwing_undeformed_hz": und,
            })
    ctx.table("table1_frequencies", rows,
              "Table 1: the five lowest natural frequencies without and with the tip store. flexwing: modes about "
              "the static equilibrium under gravity (wing and store weight) at U = 0, as the paper's NL model; "
              "the undeformed-wing values are given for comparison. Δ = (flexwing − paper)/paper.")
    ctx.result("modes", A.modes("store"), A.case("store"),
               "the modes of Table 1 with the tip store, about the equilibrium under gravity")
    ctx.note("Table 1 uses the shipped cases tang_dowell and tang_dowell_store (centre of mass on the elastic "
             "axis; the store's rotary inertias read as documented in the case file).")


def _freq(modal, kind, order):
    try:
        return float(modal.first(kind, order).frequency_hz)
    except KeyError:
        return None


# ---- Figs. 3-5 --------------------------------------------------------------------------------
def fig03(ctx):
    from flexwing.aero.polar import load_polar

    polar = load_polar(POLAR)
    s = polar.summary()
    ctx.figure(F.fig_polar(polar), "fig03_static_polar",
               f"Fig. 3: static lift C_L^st, attached line, fully separated lift C_L^fs and separation point f^st of "
               f"the shipped {POLAR} polar (α0 = {s['alpha0_deg']:.2f}°, C_Lα = {s['CLa_per_rad']:.3f}/rad). "
               "The shaded band is the range of the tabulated data; outside it the polar is extended.")
    rows = [{"quantity": "zero-lift angle alpha0", "value": s["alpha0_deg"], "unit": "deg"},
            {"quantity": "lift slope CLa", "value": s["CLa_per_rad"], "unit": "1/rad"},
            {"quantity": "CD0", "value": s["CD0"], "unit": "-"},
            {"quantity": "CM0 (about c/4)", "value": s["CM0"], "unit": "-"},
            {"quantity": "stall angle", "value": s["alpha_stall_deg"], "unit": "deg"},
            {"quantity": "CL max", "value": s["cl_max"], "unit": "-"}]
    ctx.table("fig03_polar_quantities", rows, f"Quantities identified from the {POLAR} polar (Fig. 3).")


def fig04(ctx):
    runs = ctx.analyses.pitch_loops()
    from flexwing.analysis.section import loop_area

    ctx.figure(F.fig_pitch_loops(runs), "fig04_pitch_loops",
               "Fig. 4: lift, drag and moment loops of the NACA 6315 section in harmonic pitch α_m ± 4°, k = 0.1, "
               "α_m = 3, 12, 21° (Risø dynamic stall, T_u = 1 s, τ_p = 1.7, τ_f = 3).")
    rows = []
    for m, r in runs.items():
        lc = r.last_cycle()
        rows.append({"mean_deg": m, "cl_min": float(lc.cl.min()), "cl_max": float(lc.cl.max()),
                     "cl_loop_area_rad": loop_area(r, "cl"), "cd_max": float(lc.cd.max()),
                     "cm_min": float(lc.cm.min())})
    ctx.table("fig04_loops", rows, "Fig. 4, per mean angle: extremes over the last cycle and the signed area of "
                                   "the lift loop (> 0 counter-clockwise). The paper gives no numbers.")


def fig05(ctx):
    runs = ctx.analyses.mexican_hat()
    ctx.figure(F.fig_mexican_hat(runs), "fig05_mexican_hat",
               "Fig. 5: Mexican-hat pitch input (mean 3, 12, 21°, +4°, t_w = 15 s, t_0 = 100 s) and the unsteady "
               "coefficients, each divided by its steady value at t = 0.")
    rows = []
    for m, r in runs.items():
        k = int(np.argmax(r.cl))
        rows.append({"mean_deg": m, "cl_steady": float(r.cl[0]), "cl_peak": float(r.cl[k]),
                     "t_cl_peak_s": float(r.t[k]), "t_alpha_peak_s": float(r.t[int(np.argmax(r.alpha_deg))])})
    ctx.table("fig05_mexican_hat", rows, "Fig. 5: steady and peak lift; the paper notes the lift peaks before the "
                                         "angle does (t_cl_peak < t_alpha_peak).")


# ---- Figs. 6-8 --------------------------------------------------------------------------------
def fig06(ctx):
    A = ctx.analyses
    paths = {aoa: A.path("naca0012", root_aoa_deg=aoa) for aoa in paper.FIG6_ROOT_AOA_DEG}
    ctx.figure(F.fig_paths_naca0012(paths), "fig06_paths_naca0012",
               "Fig. 6: tip flap displacement (a, c) and tip twist (b, d) versus airspeed, NACA 0012 with the tip "
               "store, root angle of attack 1° (a, b) and 2.2° (c, d). The paper's curves carry no printed values.")
    rows = []
    for i, U in enumerate(A.settings.path_speeds):
        row = {"speed_m_s": U}
        for aoa, path in paths.items():
            r = path[i]
            tag = f"{aoa:g}".replace(".", "p")
            row[f"tip_uz_root{tag}deg_m"] = float(r.tip_displacement[2]) if r.converged else None
            row[f"tip_twist_root{tag}deg_deg"] = r.tip_twist_deg if r.converged else None
        rows.append(row)
    ctx.table("fig06_paths_naca0012", rows, "Fig. 6 data: tip flap displacement u_z (m, up) and tip twist (deg, "
                                            "nose-up) along the equilibrium paths.")
    _not_converged(ctx, paths)


def _not_converged(ctx, paths):
    for lab, path in paths.items():
        bad = [r.speed for r in path if not r.converged]
        if bad:
            ctx.note(f"path {lab}: no equilibrium at {', '.join(f'{u:g}' for u in bad)} m/s")


def fig07ab(ctx):
    A = ctx.analyses
    lin = A.path(FLUTTER_CASE, linear_structure=True)
    nl = A.path(FLUTTER_CASE)
    Uh = paper.HARDENING_SPEED
    rows = []
    for i, U in enumerate(A.settings.path_speeds):
        a, b = lin[i], nl[i]
        rows.append({"speed_m_s": U,
                     "tip_uz_linear_m": float(a.tip_displacement[2]) if a.converged else None,
                     "tip_twist_linear_deg": a.tip_twist_deg if a.converged else None,
                     "tip_uz_nonlinear_m": float(b.tip_displacement[2]) if b.converged else None,
                     "tip_twist_nonlinear_deg": b.tip_twist_deg if b.converged else None})
    diffs, hard = {}, []
    at = [r for r in rows if abs(r["speed_m_s"] - Uh) < 1e-9]
    for q, key, unit in (("uz", "tip_uz", "m"), ("twist", "tip_twist", "deg")):
        if at and at[0][f"{key}_linear_{unit}"] is not None and at[0][f"{key}_nonlinear_{unit}"] is not None:
            lv, nv = at[0][f"{key}_linear_{unit}"], at[0][f"{key}_nonlinear_{unit}"]
            diffs[q] = pct(lv, nv)
            hard.append({"quantity": f"tip {'flap displacement' if q == 'uz' else 'twist'} at {Uh:g} m/s",
                         "unit": unit, "linear": lv, "nonlinear": nv,
                         "flexwing_difference_pct": diffs[q], "paper_difference_pct": paper.HARDENING.value,
                         "source": paper.HARDENING.source})
    ctx.figure(F.fig_paths_naca6315(lin, nl, diffs), "fig07ab_paths_naca6315",
               "Fig. 7a-b: tip flap displacement and tip twist versus airspeed, NACA 6315, root angle 0°, tip store, "
               "linear against nonlinear structural model. The paper states the two differ by about 17 % at "
               "35 m/s, the nonlinear one stiffer; the box gives flexwing's (linear − nonlinear)/nonlinear.")
    ctx.table("fig07ab_paths_naca6315", rows, "Fig. 7a-b data: tip flap displacement u_z (m) and tip twist (deg), "
                                              "linear and nonlinear structure.")
    if hard:
        ctx.table("fig07ab_hardening", hard, "Linear against nonlinear structure at 35 m/s: (linear − "
                                             "nonlinear)/nonlinear, flexwing and the paper's ‘about 17 %’.")
    _not_converged(ctx, {"linear structure": lin, "nonlinear structure": nl})
    ctx.result("static_path", nl, A.case(FLUTTER_CASE), "the nonlinear equilibrium path of Fig. 7a-b")


def fig07c(ctx):
    A = ctx.analyses
    nl = A.flutter("nonlinear")
    modal = A.modes_along_path()
    ctx.figure(F.fig_frequencies_vs_speed(nl, modal), "fig07c_frequencies_vs_speed",
               "Fig. 7c: lowest flapping, lagging and twisting frequencies versus airspeed, divided by their value "
               "at the lowest speed: imaginary parts of the aeroelastic eigenvalues about the nonlinear static "
               "equilibrium (solid) and in vacuo modes about the same equilibria (dashed).")
    rows = []
    for i, U in enumerate(nl.speeds):
        row = {"speed_m_s": float(U)}
        for kind in ("flap", "lag", "twist"):
            j = F.branch_index(nl, kind, 1)
            row[f"{kind}1_aeroelastic_hz"] = float(nl.frequency_hz[i, j]) if j is not None else None
        rows.append(row)
    ctx.table("fig07c_frequencies_vs_speed", rows, "Fig. 7c data: aeroelastic frequencies (Hz) of the tracked "
                                                   "branches about the nonlinear equilibrium.")
    rows = [{"speed_m_s": U, **{f"{k}1_in_vacuo_hz": _freq(m, k, 1) for k in ("flap", "lag", "twist")}}
            for U, m in modal]
    ctx.table("fig07c_in_vacuo", rows, "Fig. 7c data: in vacuo frequencies (Hz) about the nonlinear equilibrium.")


def fig07d(ctx):
    A = ctx.analyses
    sweep = A.store_sweep()
    base = A.modes("no_store")
    ctx.figure(F.fig_frequencies_vs_store(sweep, base), "fig07d_frequencies_vs_store",
               "Fig. 7d: lowest flapping, lagging and twisting frequencies versus the store's span position at "
               "U = 0, divided by those of the wing without store. Open diamonds: the paper's Table 1 ratio (store "
               "at the tip, NL model); crosses: the experiment's.")
    rows = []
    for eta, m in sweep:
        row = {"store_eta": eta}
        for kind in ("flap", "lag", "twist"):
            f = _freq(m, kind, 1)
            row[f"{kind}1_hz"] = f
            row[f"{kind}1_ratio"] = None if f is None else f / base.first(kind, 1).frequency_hz
        rows.append(row)
    ctx.table("fig07d_frequencies_vs_store", rows, "Fig. 7d data: frequencies (Hz) and their ratio to the wing "
                                                   "without store.")


def fig08(ctx):
    A = ctx.analyses
    path = A.path(FLUTTER_CASE)
    picked = [r for U in paper.WING3D_SPEEDS for r in path if abs(r.speed - U) < 1e-9 and r.converged]
    ctx.figure(F.fig_wing3d(picked), "fig08_wing3d",
               "Fig. 8: the deformed wing (NACA 6315, tip store, root 0°, gravity on) at 10, 20 and 30 m/s, drawn to "
               "true scale over the undeformed wing (grey).")
    rows = [{"speed_m_s": r.speed, "tip_ux_m": float(r.tip_displacement[0]), "tip_uy_m": float(r.tip_displacement[1]),
             "tip_uz_m": float(r.tip_displacement[2]), "tip_twist_deg": r.tip_twist_deg} for r in picked]
    ctx.table("fig08_tip_positions", rows, "Fig. 8 data: tip displacement (m; x aft, y span, z up) and twist (deg).")
    if picked:
        ctx.result("static", picked[-1], A.case(FLUTTER_CASE),
                   f"the equilibrium of Fig. 8 at {picked[-1].speed:g} m/s, with its strips")


# ---- flutter ----------------------------------------------------------------------------------
def _flutter_row(res, approach, u0=None, pub=None):
    fs = res.flutter_speed
    j = F.branch_index(res, "twist", 1)
    zmin = Umin = None
    above = res.speeds >= MARGIN_FROM
    if j is not None and above.any():  # the twist branch's margin: how close it comes to flutter
        z = np.where(above, res.damping_ratio[:, j], np.inf)
        k = int(np.argmin(z))
        zmin, Umin = float(z[k]), float(res.speeds[k])
    return {"approach": approach, "u0_m_s": u0, "paper_flutter_m_s": pub, "flexwing_flutter_m_s": _f(fs),
            "diff_pct": pct(fs, pub), "flexwing_frequency_hz": _f(res.flutter_frequency_hz),
            "flexwing_mode": res.flutter_mode, "flexwing_divergence_m_s": _f(res.divergence_speed),
            "twist1_min_damping_ratio": zmin, "twist1_min_damping_speed_m_s": Umin, "eigenvectors": None}


def flutter(ctx):
    A = ctx.analyses
    rows, results = [], {}
    for ap in ("linear", "self-weight", "nonlinear"):
        res = A.flutter(ap)
        results[ap] = res
        row = _flutter_row(res, ap, pub=paper.FLUTTER_SPEED[ap].value)
        row["eigenvectors"] = A.basis_note(ap)
        rows.append(row)
        for m in res.messages:
            ctx.note(f"{ap}: {m}")
    for u0 in paper.ROOT_LOCUS_U0:
        res = A.flutter("incremental", u0)
        row = _flutter_row(res, "incremental", u0=u0)
        row["eigenvectors"] = A.basis_note("incremental")
        rows.append(row)
    U = A.settings.flutter_speeds
    ctx.table("flutter_speeds", rows,
              f"Flutter speeds of the four approaches (NACA 6315, tip store, root 0°, Risø aerodynamics linearised; "
              f"sweep {U[0]:g}–{U[-1]:g} m/s, crossings refined to {A.settings.flutter_tolerance:g} m/s). The paper "
              "prints no number for the incremental approach (its Fig. 9d is a curve). Δ = (flexwing − paper)/paper. "
              f"The last columns give the lowest damping ratio of the first twist branch on the sweep grid from "
              f"{MARGIN_FROM:g} m/s up (at lower speeds the twist mode, without structural damping, has almost none "
              "of either kind) and where it occurs; negative: unstable there.")
    fs = {ap: results[ap].flutter_speed for ap in results}
    ratio_rows = []
    for (a, b), pub in paper.FLUTTER_RATIOS.items():
        ours = pct(fs[a], fs[b]) if fs[a] is not None and fs[b] is not None else None
        ratio_rows.append({"quantity": f"{a} flutter speed above the {b} one", "unit": "%", "paper": pub.value,
                           "flexwing": ours, "source": pub.source})
    ctx.table("flutter_ratios", ratio_rows, "How much the nonlinear flutter speed exceeds the others (%).")
    ctx.result("flutter", results["linear"], A.case(FLUTTER_CASE),
               "the linear approach's eigenvalues versus speed, with its flutter mode")
    ctx.figure(F.fig_vg(results), "flutter_vg",
               "Frequencies and damping ratios of the tracked branches versus airspeed for the linear, self-weight "
               "and nonlinear approaches; the computed flutter point is a red star, the paper's flutter speed a grey "
               "dashed line.")


def _locus_sweeps(A):
    out = {"linear model": A.flutter("linear")}
    for u0 in paper.ROOT_LOCUS_U0:
        out[f"U0 = {u0:g} m/s"] = A.flutter("incremental", u0)
    return out


def fig09abc(ctx):
    A = ctx.analyses
    sweeps = _locus_sweeps(A)
    ctx.figure(F.fig_root_loci(sweeps), "fig09ab_root_loci",
               "Fig. 9a-b: paths of the lowest flapping (a) and twisting (b) eigenvalues as the speed grows, for the "
               "linear model and the incremental approach about the equilibria at U0 = 10, 20, 30 m/s.")
    ctx.figure(F.fig_growth_vs_speed(sweeps), "fig09c_growth_vs_speed",
               "Fig. 9c: real parts of the lowest flapping, lagging and twisting eigenvalues versus airspeed; the "
               "grey band is the flutter region.")
    rows = []
    for label, res in sweeps.items():
        for kind in ("flap", "lag", "twist"):
            j = F.branch_index(res, kind, 1)
            if j is None:
                continue
            for U, s in zip(res.speeds, res.branches[:, j]):
                rows.append({"sweep": label, "mode": f"{kind} 1", "speed_m_s": float(U),
                             "re_per_s": float(s.real), "im_over_2pi_hz": float(s.imag / (2 * np.pi))})
    ctx.table("fig09abc_eigenvalues", rows, "Fig. 9a-c data: eigenvalues s of the lowest flapping, lagging and "
                                            "twisting branches.")


def fig09d(ctx):
    A = ctx.analyses
    rows = []
    for u0 in A.settings.u0_grid:
        res = A.flutter("incremental", u0)
        fs = _f(res.flutter_speed)
        rows.append({"u0_m_s": u0, "flexwing_flutter_m_s": fs, "flexwing_frequency_hz": _f(res.flutter_frequency_hz),
                     "flexwing_mode": res.flutter_mode,
                     "crossing_below_u0": None if fs is None else ("yes" if fs < u0 else "no")})
    ours = {ap: A.flutter(ap).flutter_speed for ap in ("linear", "self-weight", "nonlinear")}
    ctx.figure(F.fig_flutter_vs_u0(rows, ours), "fig09d_flutter_vs_u0",
               "Fig. 9d: flutter speed of the incremental approach (equilibrium frozen at U0, aerodynamics following "
               "U) versus U0, with the three other approaches' flutter speeds, flexwing (solid) and the paper "
               "(dashed: 32.5, 33.8, 40.1 m/s).")
    ctx.table("fig09d_flutter_vs_u0", rows, "Fig. 9d data: incremental flutter speed versus the prestress speed U0.")


def fig10(ctx):
    A = ctx.analyses
    res = A.flutter("nonlinear")
    note = ""
    if res.flutter_speed is None:
        for ap in ("self-weight", "linear"):
            if A.flutter(ap).flutter_speed is not None:
                U = A.settings.flutter_speeds
                note = (f"the nonlinear approach finds no flutter in {U[0]:g}–{U[-1]:g} m/s (paper: "
                        f"{paper.FLUTTER_SPEED['nonlinear'].value:g} m/s); shown: the {ap} approach's flutter point")
                ctx.note(note)
                res = A.flutter(ap)
                break
    if res.flutter_speed is None:
        raise RuntimeError("no approach finds flutter in the sweep: nothing to draw for Fig. 10")
    from flexwing.analysis.static import solve_static

    static = solve_static(A.case(FLUTTER_CASE), speed=res.flutter_speed)
    if not static.converged:
        raise RuntimeError(f"no static equilibrium at the flutter speed {res.flutter_speed:.4g} m/s: {static.message}")
    about = "the same equilibrium" if res.approach == "nonlinear" else (
        "the equilibrium under weight alone (U = 0)" if res.approach == "self-weight" else "the undeformed wing")
    ctx.figure(F.fig_flutter_mode(res, static, note), "fig10_flutter_mode",
               f"Fig. 10: (a) the static aeroelastic equilibrium at the flutter speed of the {res.approach} approach "
               f"and (b) the flutter mode (the real part of the complex eigenvector, scaled for drawing) on {about}, "
               "the configuration that approach linearises about; (c, d) the mode's flap and twist along the span.")
    phi = np.asarray(res.flutter_vector).reshape(-1, 6)
    tip = phi[-1] / phi[-1, 2] if abs(phi[-1, 2]) > 0 else phi[-1]
    rows = [{"approach": res.approach, "flexwing_flutter_m_s": res.flutter_speed,
             "flexwing_frequency_hz": res.flutter_frequency_hz, "flexwing_mode": res.flutter_mode,
             "tip_twist_per_tip_uz_rad_m_abs": float(abs(tip[4])),
             "tip_twist_per_tip_uz_phase_deg": float(np.degrees(np.angle(tip[4])))}]
    ctx.table("fig10_flutter_mode", rows, "Fig. 10 data: the flutter point drawn and the tip twist per unit tip flap "
                                          "displacement of the flutter eigenvector (magnitude rad/m, phase).")


# ---- post-flutter limit cycles: the branch by continuation, checked by time marching -----------
#: the issue's tolerances of a stable cycle against time marching
CHECK_AMPLITUDE_PCT = 1.0
CHECK_FREQUENCY_PCT = 0.5


def _mid(c):
    """The run's amplitude over the three periods about its middle (deg)."""
    t, a = np.asarray(c["envelope_t"]), np.asarray(c["envelope_twist_deg"])
    if a.size < 3:
        return None
    k = int(np.argmin(np.abs(t - 0.5 * t[-1])))
    return float(np.max(a[max(0, k - 1):k + 2]))


def check_rows(checks) -> list[dict]:
    """The table of the time-marching checks: each run's amplitudes, frequency, the growth of its
    deviation from the cycle against the Floquet multiplier's, and the outcome."""
    rows = []
    for c in checks:
        A, T, mu = c["orbit_amplitude_twist_deg"], 1.0 / c["orbit_frequency_hz"], c["orbit_floquet_max"]
        first, mid, last = c["first_amplitude_twist_deg"], _mid(c), c["last_amplitude_twist_deg"]
        from_amp, t_from = (mid, 0.5 * c["reached_t_s"]) if c["check"] == "from the equilibrium" else (first, 1.5 * T)
        dev = None
        if c["check"] != "on the stable cycle" and from_amp is not None and last is not None and abs(from_amp - A) > 0:
            dev = (last - A) / (from_amp - A)
        flo = mu ** ((c["reached_t_s"] - 1.5 * T - t_from) / T) if c["check"] != "on the stable cycle" else None
        da = pct(c["marching_amplitude_twist_deg"], A)
        df = pct(c["marching_frequency_hz"], c["orbit_frequency_hz"])
        if not c["converged"]:
            outcome = "runs away" if c["expect"] == "away outwards" else f"stopped: {c['message']}"
        elif c["expect"] == "stays":
            ok = da is not None and abs(da) <= CHECK_AMPLITUDE_PCT and df is not None and abs(df) <= CHECK_FREQUENCY_PCT
            outcome = "stays on the cycle" if ok else "leaves the cycle"
        elif c["expect"] == "towards the stable cycle":
            outcome = "approaches the cycle" if dev is not None and 0 <= dev < 1 else "does not approach the cycle"
        else:
            inwards = last is not None and first is not None and last < first
            outcome = "moves away inwards" if inwards else "moves away outwards"
        rows.append({"check": c["check"], "speed_m_s": c["speed_m_s"], "start": c["start"], "t_end_s": c["t_end_s"],
                     "cycle_amplitude_twist_deg": A, "start_amplitude_twist_deg": first,
                     "middle_amplitude_twist_deg": mid, "end_amplitude_twist_deg": last,
                     "marching_amplitude_twist_deg": c["marching_amplitude_twist_deg"], "diff_amplitude_pct": da,
                     "cycle_frequency_hz": c["orbit_frequency_hz"], "marching_frequency_hz": c["marching_frequency_hz"],
                     "diff_frequency_pct": df, "floquet_max": mu, "deviation_growth": dev, "floquet_growth": flo,
                     "outcome": outcome})
    return rows


def lco_branch(ctx):
    A = ctx.analyses
    s = A.settings
    role = s.lco_case
    title = A.case(role).title or role
    res = A.limit_cycle_branch()
    checks = A.marching_checks()
    h, folds = res.hopf, res.folds
    nl = A.flutter("nonlinear", role=role)
    ctx.figure(F.fig_lco_branch(res, checks), "lco_branch",
               f"Post-flutter limit cycles of the {title} (the sub-critical behaviour near the flutter boundary that "
               "the paper announces; the seed's NACA 6315 configuration does not flutter about its nonlinear "
               "equilibrium in the range, this wing's twist mode does): (a) periodic orbits of the full nonlinear "
               "model (Risø dynamic stall) followed by pseudo-arclength continuation from the Hopf point, "
               f"{res.steps_per_period} time steps per period, each orbit's stability from its Floquet multipliers: "
               "stable solid, unstable dashed, the fold (cyclic saddle-node) marked; the circles are where the "
               "time-marching checks end. (b) The checks, tip twist amplitude per period: started on the stable "
               f"cycle ({s.lco_t_end:g} s), from the static equilibrium plus {s.lco_start_perturbation} "
               f"({s.lco_start_t_end:g} s) and from just inside and just outside an unstable cycle "
               f"({s.lco_threshold_t_end:g} s), every run at a step of {s.lco_dt:g} s. Between the stable and the "
               "unstable cycle a disturbance dies back onto the stable one; beyond the unstable one it grows; above "
               "the fold there is no cycle near the equilibrium. docs/limit-cycles.md.")
    ctx.note("the nonlinear approach " + (f"flutters at {nl.flutter_speed:.2f} m/s" if nl.flutter_speed is not None
             else f"finds no flutter in {s.flutter_speeds[0]:g}–{s.flutter_speeds[-1]:g} m/s") + f" for the {title}")
    rows = [{"quantity": "Hopf point (continuation)", "unit": "m/s", "value": h.speed,
             "frequency_hz": h.frequency_hz, "amplitude_twist_deg": 0.0, "note": h.kind},
            {"quantity": "flutter speed, nonlinear approach", "unit": "m/s", "value": _f(nl.flutter_speed),
             "frequency_hz": _f(nl.flutter_frequency_hz), "amplitude_twist_deg": None,
             "note": f"flutter_sweep, crossing refined to {s.flutter_tolerance:g} m/s"}]
    for f in folds:
        rows.append({"quantity": "fold: the fastest stable cycle", "unit": "m/s", "value": f.speed,
                     "frequency_hz": f.frequency_hz, "amplitude_twist_deg": f.amplitude_twist_deg,
                     "note": "stable below, unstable above in amplitude"})
    if not folds:
        ctx.note(f"the branch has no fold within {len(res.orbits)} orbits (it ends: {res.end})")
    ctx.table("lco_branch_points", rows,
              f"The branch's special points: the Hopf point against the flutter analysis of the same wing "
              f"(nonlinear approach) and the fold; the branch ends: {res.end} ({res.message}).")
    ctx.table("lco_branch", [{"speed_m_s": o.speed, "amplitude_flap_m": o.amplitude_flap,
                              "amplitude_twist_deg": o.amplitude_twist_deg, "frequency_hz": o.frequency_hz,
                              "stable": o.stable, "floquet_max": o.floquet_max, "special": o.special or "",
                              "min_separation": _f(o.min_separation)} for o in res.orbits],
              "Every orbit of the branch in the order followed: amplitudes (max − min)/2 at the tip, frequency 1/T, "
              "the largest non-trivial Floquet multiplier modulus (stable below 1) and the least Risø separation "
              "point f'' over the strips and the cycle (1: attached).")
    rows = check_rows(checks)
    for r in rows:
        if r["outcome"] in ("leaves the cycle", "does not approach the cycle") or r["outcome"].startswith("stopped"):
            ctx.note(f"time-marching check '{r['check']}' at {r['speed_m_s']:.4g} m/s: {r['outcome']}")
    ctx.table("lco_branch_vs_marching", rows,
              f"Time marching of the full model (step {s.lco_dt:g} s) against the branch: amplitudes of the tip "
              "twist over the first, the middle and the last three periods of each run, and over its second half "
              "with its frequency (flexwing.results.limit_cycle), against the cycle by continuation (orbit_at at "
              f"the speed); Δ = (marching − continuation)/continuation, a stable cycle within "
              f"{CHECK_AMPLITUDE_PCT:g} % and {CHECK_FREQUENCY_PCT:g} %. deviation_growth: the run's distance "
              "from the cycle's amplitude at its end over that at its start (from the equilibrium: at its middle); "
              "floquet_growth: floquet_max to the power of the periods between (the linear prediction: below 1 "
              "the cycle attracts, above 1 it repels).")
    ctx.result("lco_branch", res, A.case(role), "the branch of limit cycles by continuation")


# ---- summary ----------------------------------------------------------------------------------
def summary(ctx):
    rows = []
    t1 = ctx.read_table("table1_frequencies")
    for r in t1 or []:
        for col, what in (("paper_model_hz", "paper NL model"), ("paper_experiment_hz", "experiment")):
            if r[col] is not None:
                rows.append({"quantity": f"{r['mode']}, {r['configuration']} (vs {what})", "unit": "Hz",
                             "paper": r[col], "flexwing": r["flexwing_hz"],
                             "difference": None if r["flexwing_hz"] is None else r["flexwing_hz"] - r[col],
                             "diff_pct": pct(r["flexwing_hz"], r[col]),
                             "source": paper.table1(r["configuration"] == STORE_LABEL,
                                                    "model" if col == "paper_model_hz" else "experiment",
                                                    r["kind"], int(r["order"])).source})
    for r in ctx.read_table("flutter_speeds") or []:
        if r["paper_flutter_m_s"] is not None:
            ours = r["flexwing_flutter_m_s"]
            rows.append({"quantity": f"flutter speed, {r['approach']} approach", "unit": "m/s",
                         "paper": r["paper_flutter_m_s"], "flexwing": ours,
                         "difference": None if ours is None else ours - r["paper_flutter_m_s"],
                         "diff_pct": pct(ours, r["paper_flutter_m_s"]),
                         "source": paper.FLUTTER_SPEED[r["approach"]].source})
    for r in ctx.read_table("flutter_ratios") or []:
        rows.append({"quantity": r["quantity"], "unit": "%", "paper": r["paper"], "flexwing": r["flexwing"],
                     "difference": None if r["flexwing"] is None else r["flexwing"] - r["paper"], "diff_pct": None,
                     "source": r["source"]})
    for r in ctx.read_table("fig07ab_hardening") or []:
        rows.append({"quantity": f"linear vs nonlinear structure, {r['quantity']}", "unit": "%",
                     "paper": r["paper_difference_pct"], "flexwing": r["flexwing_difference_pct"],
                     "difference": None if r["flexwing_difference_pct"] is None
                     else r["flexwing_difference_pct"] - r["paper_difference_pct"], "diff_pct": None,
                     "source": r["source"]})
    ctx.table("paper_vs_flexwing", rows,
              "Every number the paper prints next to flexwing's. difference = flexwing − paper (in the unit); Δ (%) "
              "relative to the paper (not given for quantities that are themselves percentages).")


def _pazy(ctx):
    from flexwing.studies.reproduce.pazy import piece

    piece(ctx)


PIECES = (
    Piece("table1", "Table 1: natural frequencies", table1),
    Piece("fig03", "Fig. 3: static polar and separation quantities", fig03),
    Piece("fig04", "Fig. 4: harmonic pitch loops", fig04),
    Piece("fig05", "Fig. 5: Mexican-hat pitch response", fig05),
    Piece("fig06", "Fig. 6: static paths, NACA 0012", fig06),
    Piece("fig07ab", "Fig. 7a-b: static paths, linear and nonlinear structure", fig07ab),
    Piece("fig07d", "Fig. 7d: frequencies versus store position", fig07d),
    Piece("fig08", "Fig. 8: deformed wing in 3-D", fig08),
    Piece("flutter", "Flutter speeds of the four approaches", flutter),
    Piece("fig07c", "Fig. 7c: frequencies versus speed", fig07c),
    Piece("fig09abc", "Fig. 9a-c: root loci and growth rates", fig09abc),
    Piece("fig09d", "Fig. 9d: incremental flutter speed versus U0", fig09d),
    Piece("fig10", "Fig. 10: static shape and flutter mode", fig10),
    Piece("lco_branch", "Post-flutter limit cycles: the branch by continuation, checked by time marching",
          lco_branch),
    Piece("pazy", "The Pazy wing: strip theory, tip loss and the lifting line against the tests", _pazy),
    Piece("summary", "The paper's numbers beside flexwing's", summary, always=True),
)
