"""The reproduction's figures: functions of analysis results returning a matplotlib Figure.

They reuse the plot functions of :mod:`flexwing.plot` where one fits (polar, section loops and
histories, 3-D wing, flutter mode, V-g) and draw the overlays the paper's figures need (several
prestress speeds on one root locus, linear against nonlinear structure) here.  Every axis
carries its quantity and unit; the paper's numbers are drawn in grey (dashed lines, open
diamonds) wherever it prints one.  Panel letters follow the paper's figures.
"""

from __future__ import annotations

import numpy as np

from flexwing.plot.common import branch_colours, new_figure, reference_style
from flexwing.studies.reproduce import paper

GREY = reference_style()


def _fig(w, h):
    return new_figure(figsize=(w, h), layout="constrained")


def _panel(ax, letter: str, text: str = ""):
    ax.set_title(f"({letter}) {text}".strip(), fontsize=9, loc="left")


def branch_index(result, kind: str, order: int = 1):
    """Index of the tracked branch labelled (kind, order), oscillatory, or None."""
    osc = np.abs(result.branches.imag).min(axis=0) > 0 if result.branches.size else []
    for j, (k, o) in enumerate(zip(result.branch_kinds, result.branch_orders)):
        if k == kind and o == order and osc[j]:
            return j
    return None


# ---- aerodynamics (Figs. 3-5) ---------------------------------------------------------------------
def fig_polar(polar):
    from flexwing.plot.aero import plot_polar

    fig = _fig(7.0, 4.8)
    ax = fig.add_subplot(1, 1, 1)
    plot_polar(polar, ax, quantity="separation", alpha_range_deg=(-30.0, 30.0))
    ax.set_xlabel("angle of attack α (deg)")
    ax.set_ylabel("lift coefficient $C_L$ (–), separation point $f^{st}$ (–)")
    fig.suptitle("Fig. 3: static lift, fully separated lift $C_L^{fs}$ and separation point $f^{st}$ "
                 f"({polar.name})", fontsize=10)
    return fig


def fig_pitch_loops(runs: dict):
    from flexwing.plot.aero import plot_section_loops

    fig = _fig(13.0, 4.3)
    axs = fig.subplots(1, 3)
    names = {"cl": "lift $C_L$ (–)", "cd": "drag $C_D$ (–)", "cm": "moment $C_M$ about c/4 (–)"}
    for ax, (coef, lab), letter in zip(axs, names.items(), "abc"):
        for m, r in runs.items():
            plot_section_loops(r, ax, coefficient=coef, label=f"α(t) = {m:g}° ± {paper.SECTION_INPUTS['amplitude_deg']:g}°")
        ax.set_xlabel("pitch angle α (deg)")
        ax.set_ylabel(lab)
        _panel(ax, letter)
        handles, labels = ax.get_legend_handles_labels()
        uniq = dict(zip(labels, handles))  # the static polar is drawn once per run: listed once
        ax.legend(uniq.values(), uniq.keys(), fontsize=7, frameon=False)
    fig.suptitle(f"Fig. 4: dynamic loops, harmonic pitch, k = {paper.SECTION_INPUTS['k']:g} (last cycle; "
                 "dashed: static polar; arrows: direction)", fontsize=10)
    return fig


def fig_mexican_hat(runs: dict):
    from flexwing.plot.aero import plot_section_history, plot_section_input

    fig = _fig(11.0, 7.0)
    axs = fig.subplots(2, 2).ravel()
    for m, r in runs.items():
        lab = f"α$_m$ = {m:g}°"
        plot_section_input(r, axs[0], normalize=True, label=lab)
        for ax, coef in zip(axs[1:], ("cl", "cd", "cm")):
            plot_section_history(r, ax, coefficient=coef, normalize=True, label=lab)
    ylabels = ("input α(t) / α(0) (–)", "$C_L(t)/C_L^{st}$ (–)", "$C_D(t)/C_D^{st}$ (–)", "$C_M(t)/C_M^{st}$ (–)")
    for ax, yl, letter, txt in zip(axs, ylabels, "abcd", ("pitch input", "lift", "drag", "moment")):
        ax.set_xlabel("time t (s)")
        ax.set_ylabel(yl)
        _panel(ax, letter, txt)
        ax.legend(fontsize=7, frameon=False)
    p = paper.SECTION_INPUTS
    fig.suptitle(f"Fig. 5: Mexican-hat pitch input (±{p['amplitude_deg']:g}°, t$_w$ = {p['tw']:g} s, "
                 f"t$_0$ = {p['t0']:g} s, T$_u$ = {p['T_u']:g} s) and the normalised coefficients", fontsize=10)
    return fig


# ---- static paths (Figs. 6-8) ---------------------------------------------------------------------
def _path_xy(path, quantity):
    U = np.array([r.speed for r in path])
    ok = np.array([r.converged for r in path])
    if quantity == "uz":
        y = np.array([r.tip_displacement[2] for r in path])
    else:
        y = np.array([r.tip_twist_deg for r in path])
    return U, np.where(ok, y, np.nan)


def fig_paths_naca0012(paths: dict):
    fig = _fig(10.0, 7.5)
    axs = fig.subplots(2, 2)
    for row, (aoa, path) in enumerate(paths.items()):
        for col, (q, ylab) in enumerate((("uz", "tip flap displacement $u_z$ (m)"),
                                         ("twist", "tip twist θ (deg, nose-up)"))):
            ax = axs[row, col]
            U, y = _path_xy(path, q)
            ax.plot(U, y, "o-", ms=3, lw=1.5, color="tab:blue", label=f"flexwing, root α$_W$ = {aoa:g}°")
            ax.axhline(0.0, color="0.5", lw=0.6)
            ax.set_xlabel("airspeed U (m/s)")
            ax.set_ylabel(ylab)
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=8, frameon=False)
            _panel(ax, "abcd"[2 * row + col], f"root angle of attack {aoa:g}°")
    fig.suptitle("Fig. 6: static aeroelastic equilibrium paths, NACA 0012, tip store, gravity on "
                 "(the paper's curves are not tabulated)", fontsize=10)
    return fig


def fig_paths_naca6315(linear, nonlinear, differences: dict):
    fig = _fig(11.0, 4.5)
    axs = fig.subplots(1, 2)
    Uh = paper.HARDENING_SPEED
    for ax, (q, ylab), letter in zip(axs, (("uz", "tip flap displacement $u_z$ (m)"),
                                           ("twist", "tip twist θ (deg, nose-up)")), "ab"):
        for path, lab, col in ((linear, "linear wing model", "tab:orange"), (nonlinear, "nonlinear wing model", "tab:blue")):
            U, y = _path_xy(path, q)
            ax.plot(U, y, "o-", ms=3, lw=1.5, color=col, label=lab)
        ax.axvline(Uh, **GREY)
        d = differences.get(q)
        txt = (f"paper: ≈{paper.HARDENING.value:g} % at {Uh:g} m/s\n"
               f"flexwing: {d:+.1f} %" if d is not None else "flexwing: –") + "\n(linear − nonlinear)/nonlinear"
        ax.text(0.03, 0.97, txt, transform=ax.transAxes, va="top", fontsize=8,
                bbox=dict(boxstyle="round", fc="white", ec="0.7"))
        ax.axhline(0.0, color="0.5", lw=0.6)
        ax.set_xlabel("airspeed U (m/s)")
        ax.set_ylabel(ylab)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, frameon=False, loc="center left")
        _panel(ax, letter)
    fig.suptitle("Fig. 7a-b: equilibrium paths, NACA 6315, root angle of attack 0°, tip store, gravity on", fontsize=10)
    return fig


def fig_frequencies_vs_speed(nl_result, modal_path):
    fig = _fig(7.5, 5.0)
    ax = fig.add_subplot(1, 1, 1)
    targets = (("twist", 1, "twisting mode", "tab:red"), ("lag", 1, "lagging mode", "tab:green"),
               ("flap", 1, "flapping mode", "tab:blue"))
    for kind, order, lab, col in targets:
        j = branch_index(nl_result, kind, order)
        if j is not None:
            f = nl_result.frequency_hz[:, j]
            ax.plot(nl_result.speeds, f / f[0], "-", color=col, lw=1.6, label=f"{lab}: aeroelastic eigenvalue")
        U, fr = [], []
        for Ui, m in modal_path:
            try:
                fr.append(m.first(kind, order).frequency_hz)
                U.append(Ui)
            except KeyError:
                pass
        if fr:
            fr = np.array(fr)
            ax.plot(U, fr / fr[0], "o--", color=col, ms=4, lw=0.9, label=f"{lab}: in vacuo about the equilibrium")
    ax.axhline(1.0, color="0.5", lw=0.6)
    ax.set_xlabel("airspeed U (m/s)")
    ax.set_ylabel("frequency ratio ω$_I$ / ω$_I^0$ (–)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, frameon=False)
    ax.set_title("Fig. 7c: lowest frequencies about the nonlinear static equilibrium, NACA 6315, tip store\n"
                 "(ω$_I^0$: value at the lowest speed of the sweep)", fontsize=9)
    return fig


def fig_frequencies_vs_store(sweep, no_store_modes):
    fig = _fig(7.5, 5.0)
    ax = fig.add_subplot(1, 1, 1)
    targets = (("twist", 1, "twisting mode", "tab:red"), ("lag", 1, "lagging mode", "tab:green"),
               ("flap", 1, "flapping mode", "tab:blue"))
    for k, (kind, order, lab, col) in enumerate(targets):
        f0 = no_store_modes.first(kind, order).frequency_hz
        eta = np.array([e for e, _ in sweep])
        f = np.array([m.first(kind, order).frequency_hz for _, m in sweep])
        ax.plot(eta, f / f0, "o-", color=col, ms=4, lw=1.5, label=f"{lab} (flexwing)")
        pm = paper.TABLE1[(True, "model")].get((kind, order)), paper.TABLE1[(False, "model")].get((kind, order))
        if None not in pm:
            ax.plot([1.0], [pm[0] / pm[1]], "D", mfc="none", mec=col, ms=9,
                    label="paper Table 1, NL model (store at tip)" if k == 0 else None)
        pe = paper.TABLE1[(True, "experiment")].get((kind, order)), paper.TABLE1[(False, "experiment")].get((kind, order))
        if None not in pe:
            ax.plot([1.0], [pe[0] / pe[1]], "x", color=col, ms=9, mew=1.5,
                    label="experiment in Table 1 (store at tip)" if k == 0 else None)
    ax.set_xlabel("store position $x_s$/l (–)")
    ax.set_ylabel("frequency ratio ω$_I$ / ω$_I^0$ (–)")
    ax.set_ylim(bottom=0.0)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, frameon=False, loc="lower left")
    ax.set_title("Fig. 7d: frequencies versus store position at U = 0 (gravity on)\n"
                 "(ω$_I^0$: the wing without store)", fontsize=9)
    return fig


def fig_wing3d(results):
    """The three equilibria in one true-scale 3-D view (a), with their elastic line (b) and twist (c)."""
    import matplotlib

    from flexwing.plot.wing3d import plot_wing

    fig = _fig(11.0, 8.0)
    gs = fig.add_gridspec(2, 2, height_ratios=(1.25, 1.0))
    ax = fig.add_subplot(gs[0, :], projection="3d")
    cmap = matplotlib.colormaps["viridis"]
    cols = [cmap(0.1 + 0.8 * k / max(1, len(results) - 1)) for k in range(len(results))]
    plot_wing(results, ax=ax, colours=cols, title="(a) deformed wing over the undeformed one (grey), true scale")
    axz, axt = fig.add_subplot(gs[1, 0]), fig.add_subplot(gs[1, 1])
    for r, col in zip(results, cols):
        y = r.positions[:, 1]
        axz.plot(y, r.displacements[:, 2], "-", color=col, lw=1.6, label=f"U = {r.speed:g} m/s")
        axt.plot(y, np.rad2deg(r.twist), "-", color=col, lw=1.6, label=f"U = {r.speed:g} m/s")
    axz.set_ylabel("flap displacement $u_z$ (m)")
    axt.set_ylabel("elastic twist θ (deg, nose-up)")
    for a, letter in ((axz, "b"), (axt, "c")):
        a.set_xlabel("span position y (m)")
        a.axhline(0.0, color="0.5", lw=0.6)
        a.grid(True, alpha=0.3)
        a.legend(fontsize=8, frameon=False)
        _panel(a, letter)
    fig.suptitle("Fig. 8: static aeroelastic equilibria at " + ", ".join(f"{r.speed:g}" for r in results)
                 + " m/s, NACA 6315, tip store, root 0°, gravity on", fontsize=10)
    return fig


# ---- flutter (Figs. 9-10) -------------------------------------------------------------------------
def _sweeps_styles(sweeps: dict):
    cols = branch_colours(len(sweeps))
    return list(zip(sweeps.items(), cols))


def fig_root_loci(sweeps: dict):
    """``sweeps`` = {label: FlutterResult} (linear model, U0 = 10, 20, 30)."""
    fig = _fig(12.0, 5.0)
    axs = fig.subplots(1, 2)
    for ax, (kind, name), letter in zip(axs, (("flap", "lowest flapping mode"), ("twist", "lowest twisting mode")), "ab"):
        for (label, res), col in _sweeps_styles(sweeps):
            j = branch_index(res, kind, 1)
            if j is None:
                continue
            s = res.branches[:, j]
            ax.plot(s.real, s.imag / (2 * np.pi), "o-", ms=2.5, lw=1.2, color=col, label=label)
            ax.annotate("", xy=(s.real[-1], s.imag[-1] / (2 * np.pi)), xytext=(s.real[-2], s.imag[-2] / (2 * np.pi)),
                        arrowprops=dict(arrowstyle="->", color=col))
            if res.flutter_speed is not None and res.flutter_mode == kind:
                ax.plot([0.0], [res.flutter_frequency_hz], "*", color=col, ms=11)
        ax.axvline(0.0, color="k", lw=0.8)
        ax.set_xlabel("real part Re s (1/s)   ← stable | unstable →")
        ax.set_ylabel("imaginary part Im s / 2π (Hz)")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, frameon=False)
        _panel(ax, letter, name)
    U = next(iter(sweeps.values())).speeds
    fig.suptitle(f"Fig. 9a-b: eigenvalue paths as U grows from {U[0]:g} to {U[-1]:g} m/s (arrows), equilibrium "
                 "frozen at U0; stars: flutter", fontsize=10)
    return fig


def fig_growth_vs_speed(sweeps: dict):
    from matplotlib.lines import Line2D

    fig = _fig(8.0, 5.2)
    ax = fig.add_subplot(1, 1, 1)
    styles = {"flap": "-", "lag": ":", "twist": "--"}
    lo = 0.0
    sweep_handles = []
    for (label, res), col in _sweeps_styles(sweeps):
        for kind in ("flap", "lag", "twist"):
            j = branch_index(res, kind, 1)
            if j is None:
                continue
            y = res.branches[:, j].real
            lo = min(lo, float(np.nanmin(y)))
            ax.plot(res.speeds, y, styles[kind], color=col, lw=1.4)
        sweep_handles.append(Line2D([], [], color=col, lw=2, label=label))
    ax.axhline(0.0, color="k", lw=0.8)
    hi = max(0.5, -0.2 * lo)
    span = ax.axhspan(0.0, hi, color="0.88", zorder=0, label="flutter region (Re s > 0)")
    ref = paper.FLUTTER_SPEED["linear"].value
    refline = ax.axvline(ref, **GREY, label=f"paper, linear model: {ref:g} m/s")
    ax.set_ylim(max(lo * 1.05, -40.0), hi)
    ax.set_xlabel("airspeed U (m/s)")
    ax.set_ylabel("real part of the eigenvalue Re s (1/s)")
    ax.grid(True, alpha=0.3)
    mode_handles = [Line2D([], [], color="0.2", ls=ls, lw=1.4, label=f"{k} 1") for k, ls in styles.items()]
    first = ax.legend(handles=sweep_handles + [span, refline], fontsize=7, frameon=False, loc="lower left")
    ax.add_artist(first)
    ax.legend(handles=mode_handles, fontsize=7, frameon=False, loc="lower center", title="mode", title_fontsize=7)
    ax.set_title("Fig. 9c: growth rate of the lowest flapping, lagging and twisting modes", fontsize=9)
    return fig


def fig_flutter_vs_u0(rows: list[dict], ours: dict):
    """``rows``: the incremental table rows (u0_m_s, flexwing_flutter_m_s); ``ours``: {approach: speed}."""
    fig = _fig(7.5, 5.0)
    ax = fig.add_subplot(1, 1, 1)
    u0 = np.array([r["u0_m_s"] for r in rows], float)
    uc = np.array([np.nan if r["flexwing_flutter_m_s"] is None else r["flexwing_flutter_m_s"] for r in rows], float)
    ax.plot(u0, uc, "o-", color="tab:purple", lw=1.6, ms=5, label="flexwing, incremental (equilibrium at U0)")
    cols = {"linear": "tab:blue", "self-weight": "tab:green", "nonlinear": "tab:red"}
    for ap, pub in paper.FLUTTER_SPEED.items():
        ax.axhline(pub.value, color=cols[ap], ls="--", lw=1.0, alpha=0.8, label=f"paper, {ap}: {pub.value:g} m/s")
        v = ours.get(ap)
        if v is not None:
            ax.axhline(v, color=cols[ap], ls="-", lw=1.0, alpha=0.8, label=f"flexwing, {ap}: {v:.1f} m/s")
    vals = [v for v in list(uc) + [p.value for p in paper.FLUTTER_SPEED.values()] + list(ours.values())
            if v is not None and np.isfinite(v)]
    lo, hi = min(vals) - 2.0, max(vals) + 2.0
    ax.plot(u0, u0, ":", color="0.5", lw=0.8, label="U = U0 (below: unstable at U0)")
    ax.set_ylim(lo, hi)
    ax.set_xlabel("prestress speed U0 (m/s)")
    ax.set_ylabel("flutter speed U$_{cr}$ (m/s)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, frameon=False, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_title("Fig. 9d: flutter speed of the incremental approach versus the prestress speed", fontsize=9)
    return fig


def fig_flutter_mode(result, static, note: str = ""):
    """(a) ``static``: the static aeroelastic equilibrium at the flutter speed; (b) the flutter mode
    drawn on the equilibrium the approach linearised about; (c, d) its amplitude and phase."""
    from flexwing.plot.wing3d import plot_flutter_mode, plot_wing

    fig = _fig(13.0, 9.0)
    gs = fig.add_gridspec(2, 2, height_ratios=(1.3, 1.0))
    ax1 = fig.add_subplot(gs[0, 0], projection="3d")
    plot_wing(static, ax=ax1, title=f"(a) static aeroelastic configuration at the flutter speed {static.speed:.2f} m/s\n"
                                    f"tip $u_z$ = {1e3 * static.tip_displacement[2]:.1f} mm, "
                                    f"twist {static.tip_twist_deg:.2f}° (true scale)")
    ax2 = fig.add_subplot(gs[0, 1], projection="3d")
    plot_flutter_mode(result, ax=ax2)
    ax2.set_title(f"(b) flutter mode ({result.approach} approach): {result.flutter_speed:.2f} m/s, "
                  f"{result.flutter_frequency_hz:.2f} Hz, {result.flutter_mode} branch\n(amplitude arbitrary)", fontsize=9)
    # (c) the complex shape along the span: flap displacement and twist, magnitude and phase
    phi = np.zeros((len(result.flutter_vector) // 6 + 1, 6), complex)
    phi[1:] = np.asarray(result.flutter_vector).reshape(-1, 6)
    beam = static.beam
    y = beam.X0[:, 1]
    k = int(np.argmax(np.abs(phi[:, 2])))
    ref = phi[k, 2] if abs(phi[k, 2]) > 0 else 1.0
    uz, th = phi[:, 2] / ref, phi[:, 4] / ref
    ax3, ax4 = fig.add_subplot(gs[1, 0]), fig.add_subplot(gs[1, 1])
    chord = float(beam.chord[0])
    ax3.plot(y, np.abs(uz), "-", color="tab:blue", lw=1.6, label="flap displacement |$u_z$|")
    ax3.plot(y, np.abs(th) * chord, "--", color="tab:red", lw=1.6, label="twist × chord |θ| c")
    ax3.set_xlabel("span position y (m)")
    ax3.set_ylabel("mode amplitude (–, largest |$u_z$| = 1)")
    ax3.legend(fontsize=8, frameon=False)
    ax3.grid(True, alpha=0.3)
    _panel(ax3, "c", "amplitude along the span")
    big = np.abs(th) > 1e-3 * np.abs(th).max()
    ax4.plot(y[big], np.degrees(np.angle(th[big])), "--", color="tab:red", lw=1.6, label="twist θ")
    big = np.abs(uz) > 1e-3 * np.abs(uz).max()
    ax4.plot(y[big], np.degrees(np.angle(uz[big])), "-", color="tab:blue", lw=1.6, label="flap displacement $u_z$")
    ax4.set_xlabel("span position y (m)")
    ax4.set_ylabel(f"phase relative to $u_z$ at y = {y[k]:.3f} m (deg)")
    ax4.set_ylim(-180, 180)
    ax4.set_yticks(range(-180, 181, 60))
    ax4.legend(fontsize=8, frameon=False)
    ax4.grid(True, alpha=0.3)
    _panel(ax4, "d", "phase along the span")
    pub = paper.FLUTTER_SPEED.get(result.approach)
    ref_txt = f"; paper ({result.approach}): {pub.value:g} m/s" if pub else ""
    fig.suptitle(f"Fig. 10: static shape and flutter mode at the flutter speed, NACA 6315, tip store{ref_txt}"
                 + (f"\n{note}" if note else ""), fontsize=10)
    return fig


def fig_vg(results: dict):
    from flexwing.plot.flutter import plot_vg

    fig = _fig(15.0, 7.0)
    axs = fig.subplots(2, len(results), sharex=True)
    for k, (ap, res) in enumerate(results.items()):
        pair = [axs[0, k], axs[1, k]] if len(results) > 1 else list(axs)
        plot_vg(res, ax=pair, n_branches=5, reference=False, damping_limits=(-0.015, 0.045))
        if res.flutter_speed is None:
            pair[1].text(0.5, 0.92, f"no flutter in {res.speeds[0]:g}–{res.speeds[-1]:g} m/s", transform=pair[1].transAxes,
                         ha="center", fontsize=8, bbox=dict(boxstyle="round", fc="white", ec="0.7"))
        pub = paper.FLUTTER_SPEED.get(ap)
        if pub is not None:
            for a in pair:
                a.axvline(pub.value, **GREY)
        pair[0].set_title(f"{ap} approach" + (f" (paper: {pub.value:g} m/s, grey dashed)" if pub else ""), fontsize=9)
        if pair[0].get_legend() is not None and k < len(results) - 1:
            pair[0].get_legend().remove()
    fig.suptitle("Frequencies and damping ratios versus airspeed (flutter where a damping ratio crosses zero; "
                 "grey dashed: the paper's flutter speed; damping axis clipped to show the crossing)", fontsize=10)
    return fig


def fig_lco_branch(res, checks):
    """(a) The branch of limit cycles (stable solid, unstable dashed, the fold) with the amplitudes
    the time-marching checks end at; (b) the tip twist amplitude per period of each check against
    time, the cycle it is measured against dashed."""
    import matplotlib.pyplot as plt

    from flexwing.plot.bifurcation import plot_branch

    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.8), constrained_layout=True)
    pts = [(c["speed_m_s"], c["last_amplitude_twist_deg"]) for c in checks
           if c["last_amplitude_twist_deg"] is not None and c["converged"]]
    plot_branch(res, ax=a, marching=pts or None, title="(a) the branch; circles: where each time-marching run ends")
    for k, c in enumerate(checks):
        col = f"C{(k + 1) % 10}"
        if len(c["envelope_t"]):
            b.plot(c["envelope_t"], c["envelope_twist_deg"], color=col, linewidth=1.3,
                   label=f"{c['check']}, {c['speed_m_s']:.4g} m/s" + ("" if c["converged"] else " (runs away)"))
        b.axhline(c["orbit_amplitude_twist_deg"], color=col, linestyle="--", linewidth=0.8)
    b.set_xlabel("time (s)")
    b.set_ylabel("tip twist amplitude per period (deg)")
    b.set_title("(b) the time-marching checks (dashed: the cycle by continuation)", fontsize="medium")
    b.grid(True, alpha=0.3)
    b.legend(fontsize="small", loc="best")
    return fig
