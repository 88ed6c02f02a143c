"""The Pazy wing against its wind-tunnel tests and UM/NAST: strip theory, tip loss and the lifting line.

Not a figure of the seed paper: the benchmark of the Third Aeroelastic Prediction Workshop's
large-deflection group for very flexible wings, shipped as the case ``pazy`` (its header gives the
beam model's sources).  Computed here with each of the three spanwise treatments of the strips:
``strip`` (two-dimensional strips), ``tip-loss`` (Riso & Cesnik's exponential factor, its tau from
their table at the root angle and the speed) and ``lifting-line`` (the induced angles of the
lifting line on the deformed wing, the case's own setting).

Reference numbers (transcribed with their sources; percentages of the semispan L = 0.549843728 m):

- [A] UM-A2SRL/AePW3-LDWG (GitHub, commit 396710a): ground vibration test (Avin et al., AIAA J.
  2022, doi 10.2514/1.J060621) and UM/NAST frequencies of the wing with skin, undeformed
  (01_2022_SciTech_Riso_Cesnik/01_Modal_Undeformed/frequencies.xlsx); the static aeroelastic
  tests at root angle 5 deg (Avin et al., Fig. 33 as redistributed in
  03_2023_JA_Riso_Cesnik/04_Static_Aeroelastic/03_Experimental/static_aeroelastic_sweep_aoa5_skin1_disp_exp.txt:
  tip vertical displacement of the half-chord point; ..._aoa5_skin1_rot_exp.txt: tip twist) and
  UM/NAST's, with the tip-loss factor
  ("JA", .../02_Beam/static_aeroelastic_sweep_aoa5_skin1_disp.txt, _rot.txt) and with spanwise lift slopes
  ("JFS", 04_2023_JFS_Riso_Cesnik/01_Static_Aeroelastic/02_Sweeps/static_aeroelastic_aoa5_UM_NAST_sweep.txt),
  both without weight; the flutter tests' onset frequency (Beam_vs_Tests.xlsx) and UM/NAST's
  hump-mode boundaries (03_2023_JA_Riso_Cesnik/06_Flutter_Deformed/01_Beam/, tip loss; JFS:
  04_2023_JFS_Riso_Cesnik/04_Flutter_Deformed/, spanwise slopes), skin on, no trailing-edge mass,
  no weight.
- [B] luizpancini/AeroBeams.jl, docs/src/literate/PazyWingFlutterPitchRange.md: the flutter tests'
  onset and offset speeds at 5 deg as typed in from Drachinsky et al., AIAA J. 2022
  (doi 10.2514/1.J061717); "up": speed raised, "down": lowered from above the band.
- [A] the wind-off static tests of the wing with skin (Avin et al., as redistributed in
  03_2023_JA_Riso_Cesnik/03_Static_Structural/05_Experimental_Bending/ and 06_Experimental_Torsion/;
  the wing horizontal, the weight flapwise, the sweeps start from zero): a mass hung at the tip's
  mid-chord (bending: tip u_z) or 0.08 m behind its trailing edge (torsion: tip twist); and
  UM/NAST's for the same loads with the weight's own offset subtracted
  (03_Beam_Bending/static_bending_sweep_skin1_disp.txt, 04_Beam_Torsion/static_torsion_sweep_skin1_rot.txt).
"""

from __future__ import annotations

import math

import numpy as np

#: semispan the sources' percentages refer to (the beam's length, as AeroBeams divides by it)
SEMISPAN = 0.549843728
HALF_CHORD_FROM_AXIS = (0.5 - 0.44) * 0.0989  # m: the measured point, aft of the 44 % reference axis
ROOT_DEG = 5.0

# ---- [A] frequencies (Hz), wing with skin, undeformed: (label, kind, order, GVT, UM/NAST) --------------
FREQUENCIES = (
    ("OOP1", "flap", 1, 4.26, 4.1906337911068),
    ("OOP2", "flap", 2, 28.5, 28.4932410767668),
    ("T1", "twist", 1, 42.0, 41.8789275017143),
    ("OOP3", "flap", 3, 81.5, 83.0645861673193),
    ("IP1", "lag", 1, 60.7, 105.891903791132),
)

# ---- [A] static aeroelastic, root 5 deg: speed (m/s) -> tip u_z (% of L): test, UM/NAST JA, JFS ----------
STATIC_5DEG = {
    5.0: (3.68763059222364e-01, 2.47939075345932e-01, 2.51322006616734e-01),
    10.0: (1.41003178737017e+00, 1.01115913429226e+00, 1.01334632793905e+00),
    15.0: (2.65505451882225e+00, 2.32359694874222e+00, 2.31027208354288e+00),
    20.0: (4.33154417812454e+00, 4.22695051006313e+00, 4.18182639912039e+00),
    25.0: (6.15613578225047e+00, 6.77022226518324e+00, 6.68198567862425e+00),
    30.0: (9.19298241657405e+00, 1.00057115768529e+01, 9.87452287579062e+00),
    35.0: (1.22131300537643e+01, 1.39794967709501e+01, 1.38233960988909e+01),
    40.0: (1.61490609271472e+01, 1.87154787038758e+01, 1.85752886952212e+01),
    45.0: (2.18981249485310e+01, 2.41888603403054e+01, 2.41308618035217e+01),
    50.0: (2.90284867629806e+01, 3.02915285827005e+01, 3.04100019145214e+01),
    55.0: (3.31215830323411e+01, 3.67926296675722e+01, 3.72241693059262e+01),
}

# ---- [A] the same, tip twist (deg, nose up): test (..._aoa5_skin1_rot_exp.txt), UM/NAST JA (..._rot.txt),
# JFS (the sweep's fifth column); the twist from the tip's leading- and trailing-edge heights ----------------
STATIC_5DEG_TWIST = {
    20.0: (1.37164016681217e-01, 2.67480995945100e-01, 2.54432019999410e-01),
    25.0: (4.19853600296583e-01, 4.30954693603749e-01, 4.06012519703564e-01),
    30.0: (6.86033383998833e-01, 6.42390788717227e-01, 5.98989406933183e-01),
    35.0: (9.96223712544607e-01, 9.08089813456101e-01, 8.36758739738548e-01),
    40.0: (1.17243194787045e+00, 1.23456006649879e+00, 1.12144082750700e+00),
    45.0: (1.81193783624754e+00, 1.62701690868781e+00, 1.45206967901298e+00),
    50.0: (1.72615499114236e+00, 2.08676507996835e+00, 1.82246300574817e+00),
}

# ---- flutter at 5 deg: the hump mode's boundaries (m/s) and frequencies (Hz) ---------------------------
FLUTTER_5DEG_TEST = {"onset_up": 43.0, "offset_up": 51.0, "onset_down": 48.0, "offset_down": 36.0,
                     "onset_up_hz": 29.9, "onset_down_hz": 26.7}  # speeds [B], frequencies [A]
FLUTTER_5DEG_UM_NAST = {"onset": 41.4443178827304, "offset": 47.2323516639264,  # tip loss [A]
                        "onset_hz": 31.0975, "offset_hz": 27.7625}
FLUTTER_5DEG_UM_NAST_JFS = {"onset": 43.1374, "offset": 46.6971}  # spanwise lift slopes [A]

# ---- [A] wind-off static tests, skin on: tip mass (kg) -> tip u_z (% of L) or tip twist (deg) -------------
BENDING_TEST = {0.2: -4.25187475570635, 0.4: -8.42160495948527, 0.6: -12.4873662285368, 0.8: -16.4541902955621,
                1.0: -21.1515249535288, 1.2: -24.4657999748370, 1.4: -28.4851844304387, 1.6: -31.8348028272257,
                1.8: -34.9030079324648, 2.0: -37.7336910048982, 2.2: -40.3940226449214, 2.4: -43.5865054855490,
                2.6: -45.8957676789213, 2.8: -48.0685668565087, 3.0: -50.0869585257868}
BENDING_UM_NAST = {1.0: -20.0095, 2.0: -35.4441, 3.0: -46.2444}
TORSION_TEST = {0.2: 1.04349621049534, 0.4: 2.05849221412426, 0.6: 2.99511264887054, 0.8: 3.94598318705003,
                1.0: 4.83564305366415, 1.2: 5.60579637103159, 1.4: 6.26875004666287, 1.8: 7.40325259953847,
                2.0: 8.00564333557860, 2.2: 8.41015195348943, 2.4: 8.76575680734538, 2.6: 9.02387799907871,
                2.8: 9.21852145733685}
TORSION_UM_NAST = {1.0: 5.389, 2.0: 9.171, 3.0: 11.459}
TORSION_ARM_BEHIND_TE = 0.08  # m, with the skin on
REFERENCE_AXIS = 0.44  # of the chord from the leading edge
CHORD = 0.0989  # m

METHODS = ("strip", "tip-loss", "lifting-line")
LABELS = {"strip": "strip theory", "tip-loss": "tip loss (Riso & Cesnik)", "lifting-line": "lifting line"}


def case_for(method: str, root_deg: float = ROOT_DEG, *, speed: float = 43.0, elements: int | None = None,
             gravity: bool = True):
    """The shipped Pazy case with one of :data:`METHODS` (tip loss: tau of Riso & Cesnik at the root
    angle and ``speed``), at ``root_deg``, in the tunnel (weight along the span) or without weight."""
    from flexwing.aero.tip_loss import riso_cesnik_tau
    from flexwing.io.case_file import load_case, set_case_values

    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    sets = [("flight.root_aoa_deg", float(root_deg))]
    if method != "lifting-line":
        sets.append(("aero.induced", "none"))
    if method == "tip-loss":
        sets += [("aero.tip_loss", "exponential"), ("aero.tip_loss_tau", riso_cesnik_tau(root_deg, speed))]
    if elements is not None:
        sets.append(("wing.elements", int(elements)))
    if not gravity:
        sets.append(("flight.gravity", 0.0))
    return set_case_values(load_case("pazy"), sets)


def _tip_chord_axis(res):
    """(tip node, its chord axis e1 (aft) in the reference, and as turned in ``res``)."""
    from flexwing.structure.rotations import quat_to_matrix

    n = res.beam.tip_node
    e1_ref = res.beam.node_frames[n][:, 0]
    return n, e1_ref, quat_to_matrix(np.asarray(res.state.p[n]).real) @ e1_ref


def tip_uz_percent(res) -> float:
    """Vertical displacement of the tip's half-chord point (% of the semispan), as measured."""
    n, e1_ref, e1 = _tip_chord_axis(res)
    uz = res.state.x[n, 2] - res.beam.X0[n, 2] + HALF_CHORD_FROM_AXIS * (e1[2] - e1_ref[2])
    return float(100.0 * uz / SEMISPAN)


def tip_twist_deg(res) -> float:
    """Tip twist (deg, trailing edge down positive): the tip chord's rotation out of its plane."""
    _, e1_ref, e1 = _tip_chord_axis(res)
    return float(np.degrees(np.arcsin(e1_ref[2] - e1[2])))


def wind_off(masses, test: str = "bending") -> list:
    """(tip u_z (% of L), tip twist (deg)) of the wing held horizontal without air (root angle 0,
    the weight flapwise) under a mass at the tip, for each of ``masses`` (kg): hung at the tip's
    mid-chord (``bending``) or :data:`TORSION_ARM_BEHIND_TE` behind its trailing edge
    (``torsion``); what the wing's own weight does is subtracted, as the sources do."""
    from dataclasses import replace

    from flexwing.analysis.static import solve_static
    from flexwing.io.case_file import load_case, set_case_values
    from flexwing.model.case import Store

    if test not in ("bending", "torsion"):
        raise ValueError(f"test must be 'bending' or 'torsion', got {test!r}")
    base = set_case_values(load_case("pazy"), [("flight.root_aoa_deg", 0.0),
                                               ("flight.gravity_direction", [0.0, 0.0, -1.0])])
    arm = HALF_CHORD_FROM_AXIS if test == "bending" else (1.0 - REFERENCE_AXIS) * CHORD + TORSION_ARM_BEHIND_TE
    own = solve_static(base, speed=0.0)
    u0, t0 = tip_uz_percent(own), tip_twist_deg(own)
    out = []
    for m in masses:
        res = solve_static(replace(base, stores=tuple(base.stores) + (Store(eta=1.0, mass=float(m), offset=(arm, 0.0)),)),
                           speed=0.0)
        out.append((tip_uz_percent(res) - u0, tip_twist_deg(res) - t0) if res.converged else None)
    return out


def static_path(method: str, speeds, root_deg: float = ROOT_DEG, quantity: str = "uz", **options) -> list:
    """Tip u_z (% of L), or with ``quantity="twist"`` the tip twist (deg), along ``speeds``
    (continuation; the tip loss's tau follows the speed)."""
    from flexwing.analysis.static import solve_static

    read = {"uz": tip_uz_percent, "twist": tip_twist_deg}
    if quantity not in read:
        raise ValueError(f"quantity must be one of {sorted(read)}, got {quantity!r}")
    out, prev = [], None
    for U in speeds:
        res = solve_static(case_for(method, root_deg, speed=U, **options), speed=float(U), initial=prev)
        out.append(read[quantity](res) if res.converged else None)
        prev = res if res.converged else prev
    return out


def hump(method: str, speeds, root_deg: float = ROOT_DEG, **options) -> dict:
    """The first oscillatory branch's onset and offset (speed m/s, frequency Hz) along ``speeds``,
    about the nonlinear equilibria.  With tip loss, tau is taken at each boundary's own speed (one
    fixed-point step from the tau at 45 m/s)."""
    from flexwing.analysis.flutter import flutter_sweep

    def sweep(speed_for_tau):
        fl = flutter_sweep(case_for(method, root_deg, speed=speed_for_tau, **options), speeds,
                           approach="nonlinear", n_modes=5)
        on = next((c for c in fl.crossings if c.kind == "onset"), None)
        off = next((c for c in fl.crossings if c.kind == "offset" and on is not None and c.branch == on.branch
                    and c.speed > on.speed), None)
        return on, off

    on, off = sweep(45.0)
    if method == "tip-loss" and on is not None:
        on = sweep(on.speed)[0] or on
        if off is not None:
            off = sweep(off.speed)[1] or off
    nan = float("nan")
    return {"onset": on.speed if on else nan, "onset_hz": on.frequency_hz if on else nan,
            "offset": off.speed if off else nan, "offset_hz": off.frequency_hz if off else nan,
            "mode": on.mode if on else ""}


def frequencies(gravity: bool) -> dict:
    """(kind, order) -> Hz of the undeformed wing (in the tunnel's weight, or without)."""
    from flexwing.analysis.modal import solve_modes

    res = solve_modes(case_for("lifting-line", gravity=gravity), n=6, undeformed=not gravity)
    out = {}
    for label, kind, order, _, _ in FREQUENCIES:
        try:
            out[(kind, order)] = float(res.first(kind, order).frequency_hz)
        except KeyError:
            out[(kind, order)] = float("nan")
    return out


def pct(ours, ref):
    if ours is None or ref is None or not (math.isfinite(ours) and math.isfinite(ref)) or not ref:
        return None
    return 100.0 * (ours - ref) / ref


# ---- the reproduction piece ------------------------------------------------------------------------
ROOT_ANGLES = (3.0, 5.0, 7.0)  # deg: the root angles of the flutter tests
STATIC_SPEEDS = {False: tuple(sorted(STATIC_5DEG)), True: (20.0, 30.0, 40.0, 50.0)}  # full, quick
HUMP_SPEEDS = {False: tuple(np.arange(30.0, 62.6, 2.5)), True: tuple(np.arange(35.0, 55.1, 2.5))}
STRIP_FLUTTER_SPEEDS = {False: tuple(np.arange(30.0, 90.1, 3.0)), True: tuple(np.arange(30.0, 90.1, 6.0))}


def piece(ctx) -> None:
    """Frequencies, the static path at 5 deg and the hump mode's boundaries at 3, 5 and 7 deg, with
    strip theory, tip loss and the lifting line, beside the tests and UM/NAST."""
    quick = bool(ctx.analyses.settings.quick)
    rows = []
    free, tunnel = frequencies(False), frequencies(True)
    for label, kind, order, gvt, nast in FREQUENCIES:
        f0, f1 = free[(kind, order)], tunnel[(kind, order)]
        rows.append({"mode": f"{label} ({kind} {order})", "gvt_hz": gvt, "um_nast_hz": nast, "flexwing_no_weight_hz": f0,
                     "flexwing_in_the_tunnel_hz": f1, "diff_um_nast_pct": pct(f0, nast), "diff_gvt_pct": pct(f1, gvt)})
    ctx.table("pazy_frequencies", rows,
              "Pazy wing, skin on, undeformed: ground vibration test (Avin et al. 2022) and UM/NAST's beam model "
              "(Riso & Cesnik) beside flexwing's, without weight (as UM/NAST) and about the equilibrium under the "
              "tunnel's weight along the span (compressed), against the test. The test's IP1 (60.7 Hz) is the "
              "in-plane mode that no beam model finds below 100 Hz.")

    speeds = STATIC_SPEEDS[quick]
    paths = {m: static_path(m, speeds) for m in METHODS}
    rows = []
    for i, U in enumerate(speeds):
        test, ja, jfs = STATIC_5DEG[U]
        rows.append({"speed_m_s": U, "test_pct": test, "um_nast_tip_loss_pct": ja, "um_nast_spanwise_slopes_pct": jfs,
                     "strip_theory_pct": paths["strip"][i], "tip_loss_pct": paths["tip-loss"][i],
                     "lifting_line_pct": paths["lifting-line"][i],
                     "lifting_line_vs_test_pct": pct(paths["lifting-line"][i], test),
                     "tip_loss_vs_test_pct": pct(paths["tip-loss"][i], test)})
    ctx.table("pazy_static_5deg", rows,
              "Pazy wing at root angle 5°: vertical displacement of the tip's half-chord point, % of the semispan, "
              "against the speed. Test: Avin et al. 2022; UM/NAST (no weight): tip loss, spanwise lift slopes. "
              "flexwing: 15 strips, the tunnel's weight along the span; Δ relative to the test.")

    humps = {}
    for root in (ROOT_DEG,) if quick else ROOT_ANGLES:
        for m in ("tip-loss", "lifting-line"):
            humps[(root, m)] = hump(m, np.asarray(HUMP_SPEEDS[quick]), root)
        humps[(root, "strip")] = hump("strip", np.asarray(STRIP_FLUTTER_SPEEDS[quick]), root)
    rows = []
    refs = {"onset": (FLUTTER_5DEG_TEST["onset_up"], FLUTTER_5DEG_UM_NAST["onset"]),
            "onset_hz": (FLUTTER_5DEG_TEST["onset_up_hz"], FLUTTER_5DEG_UM_NAST["onset_hz"]),
            "offset": (FLUTTER_5DEG_TEST["offset_up"], FLUTTER_5DEG_UM_NAST["offset"]),
            "offset_hz": (None, FLUTTER_5DEG_UM_NAST["offset_hz"])}
    names = {"onset": ("flutter onset", "m/s"), "onset_hz": ("frequency at onset", "Hz"),
             "offset": ("flutter offset", "m/s"), "offset_hz": ("frequency at offset", "Hz")}
    for root in sorted({r for r, _ in humps}):
        for key, (what, unit) in names.items():
            test, nast = refs[key] if root == ROOT_DEG else (None, None)
            ll, tl, st = (humps[(root, m)][key] for m in ("lifting-line", "tip-loss", "strip"))
            rows.append({"root_angle_deg": root, "quantity": what, "unit": unit, "test": test, "um_nast": nast,
                         "strip_theory": st, "tip_loss": tl, "lifting_line": ll,
                         "lifting_line_vs_test_pct": pct(ll, test), "tip_loss_vs_test_pct": pct(tl, test)})
    ctx.table("pazy_flutter", rows,
              "Pazy wing: the hump mode (first torsion, coupled with the second bending) about the nonlinear "
              "equilibria, its onset and offset as the speed rises. Test at 5° (speed raised): Drachinsky et al. "
              "2022; UM/NAST (tip loss, no weight): Riso & Cesnik. Strip theory finds no hump: its first crossing "
              "is a flap-dominated mode near 75 m/s (listed as its onset).")
    ctx.figure(figure(speeds, paths, humps), "pazy_comparison",
               "Pazy wing: (a) static tip displacement at 5° against the test and UM/NAST; (b) the hump mode's "
               "onset and offset against the root angle, with the test's and UM/NAST's at 5°.")
    ctx.note("The Pazy comparison uses the shipped case pazy (UM/NAST's beam model with skin, 15 elements); tip "
             "loss takes Riso & Cesnik's tau at the root angle and the speed of each point.")


def figure(speeds, paths, humps):
    """(a) tip u_z versus speed at 5 deg; (b) hump boundaries versus root angle."""
    from flexwing.plot.common import new_figure, reference_style

    grey = reference_style()
    fig = new_figure(figsize=(11.0, 4.4), layout="constrained")
    a, b = fig.subplots(1, 2)
    U = np.array(sorted(STATIC_5DEG))
    ref = np.array([STATIC_5DEG[u] for u in U])
    a.plot(U, ref[:, 0], "ko", label="test (Avin et al.)")
    a.plot(U, ref[:, 1], color="0.5", ls="--", label="UM/NAST, tip loss")
    a.plot(U, ref[:, 2], color="0.5", ls=":", label="UM/NAST, spanwise slopes")
    for m, style in zip(METHODS, ("C3-", "C2-", "C0-")):
        y = np.array([np.nan if v is None else v for v in paths[m]])
        a.plot(speeds, y, style, marker=".", label=f"flexwing, {LABELS[m]}")
    a.set_xlabel("airspeed U (m/s)")
    a.set_ylabel("tip u_z of the half chord (% of the semispan)")
    a.set_title("(a) static aeroelastic, root angle 5°", fontsize=9, loc="left")
    a.legend(fontsize=7)
    roots = sorted({r for r, _ in humps})
    for m, colour in (("tip-loss", "C2"), ("lifting-line", "C0")):
        on = [humps[(r, m)]["onset"] for r in roots]
        off = [humps[(r, m)]["offset"] for r in roots]
        b.plot(on, roots, color=colour, marker=">", label=f"onset, {LABELS[m]}")
        b.plot(off, roots, color=colour, marker="<", ls="--", label=f"offset, {LABELS[m]}")
    t = FLUTTER_5DEG_TEST
    b.plot([t["onset_up"], t["offset_up"]], [ROOT_DEG] * 2, "ks", mfc="none", label="test, speed raised")
    b.plot([t["onset_down"], t["offset_down"]], [ROOT_DEG] * 2, "kd", mfc="none", label="test, speed lowered")
    b.plot([FLUTTER_5DEG_UM_NAST["onset"], FLUTTER_5DEG_UM_NAST["offset"]], [ROOT_DEG] * 2, "x", color=grey.get(
        "color", "0.5"), ms=8, label="UM/NAST, tip loss")
    b.set_xlabel("airspeed U (m/s)")
    b.set_ylabel("root angle (deg)")
    b.set_title("(b) hump mode: onset and offset", fontsize=9, loc="left")
    b.legend(fontsize=7)
    return fig
