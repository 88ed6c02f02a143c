"""Aeroelastic stability plots: frequency and damping versus speed (V-g), root locus, and
frequencies versus store position.

The eigenvalues are s = sigma + i omega (1/s, rad/s) of the linearised aeroelastic system;
frequency f = |omega| / 2 pi, damping ratio zeta = -sigma / |s| (flutter where an oscillatory
branch's zeta crosses zero, divergence where a real eigenvalue turns positive).  For the
benchmark wings the published flutter speed of the same approach is drawn as a grey dashed
line (seed §V for the Tang & Dowell wing: 32.5, 33.8 and 40.1 m/s).
"""

from __future__ import annotations

import numpy as np

from flexwing.errors import InputError
from flexwing.plot.common import (
    axes, benchmark, branch_colours, check_file, finish, new_figure, reference_style, require,
)

__all__ = ["plot_flutter_u0", "plot_root_locus", "plot_store_sweep", "plot_vg"]


#: what the V-g and root-locus plots read of a flutter result
_FLUTTER = ("speeds", "branches", "frequency_hz", "damping_ratio", "oscillatory", "branch_labels", "flutter_speed")


def _case_of(result, case=None):
    if case is not None:
        return case
    case = getattr(result, "case", None)
    if case is not None:
        return case
    for eq in [getattr(result, "flutter_equilibrium", None)] + [p.equilibrium for p in getattr(result, "points", ())]:
        if eq is not None and getattr(eq, "case", None) is not None:
            return eq.case
    return None


def flutter_branch(result) -> int | None:
    """Index of the branch that goes unstable at the flutter speed (None without flutter)."""
    if result.flutter_speed is None:
        return None
    zeta = result.damping_ratio
    osc = result.oscillatory
    cands = []
    for j in range(zeta.shape[1]):
        if not osc[j]:
            continue
        neg = np.flatnonzero(zeta[:, j] < 0)
        if neg.size and neg[0] > 0:
            cands.append((abs(result.speeds[neg[0]] - result.flutter_speed), result.branch_kinds[j] != result.flutter_mode, j))
    if cands:
        return min(cands)[2]
    return int(np.nanargmin(np.where(osc, zeta[-1], np.inf)))


def _select(result, branches, n_branches: int, include_real: bool) -> list[int]:
    labels = result.branch_labels()
    osc = result.oscillatory
    if branches is not None:
        if isinstance(branches, (str, int, np.integer)) or not hasattr(branches, "__iter__"):
            raise InputError("branches", f"need a list of branch labels or indices, got {branches!r}", value=branches,
                             hint="e.g. branches=['twist 1'] or branches=[0, 2]")
        out = []
        for b in branches:
            if isinstance(b, str):
                if b not in labels:
                    raise InputError("branches", f"no branch {b!r}", hint="branches: " + ", ".join(labels))
                out.append(labels.index(b))
            elif isinstance(b, (int, np.integer)) and not isinstance(b, bool) and 0 <= b < len(labels):
                out.append(int(b))
            else:
                raise InputError("branches", f"no branch {b!r}: a label or an index from 0 to {len(labels) - 1}",
                                 value=b, hint="branches: " + ", ".join(labels))
        return out
    f0 = result.frequency_hz[0]
    order = [j for j in np.argsort(f0, kind="stable") if osc[j]][:n_branches]
    fb = flutter_branch(result)
    if fb is not None and fb not in order:
        order.append(fb)
    if include_real:
        order += [j for j in range(len(osc)) if not osc[j]]
    return sorted(order, key=lambda j: (not osc[j], f0[j]))


def _reference_lines(axs, result, case, *, label_on=0):
    ref = benchmark(case)
    if not ref:
        return
    style = reference_style()
    Uf = ref.get("flutter_speed", {}).get(result.approach)
    if Uf is not None:
        for k, a in enumerate(axs):
            a.axvline(Uf, **style, label=(f"published flutter ({result.approach}): {Uf:g} m/s" if k == label_on else None))
    fr = ref.get("flutter_frequency_hz")
    if Uf is not None and fr is not None:
        axs[0].plot([Uf], [fr], "D", mfc="none", mec="0.35", ms=7, label=f"published flutter frequency {fr:.4g} Hz")
    Ud = ref.get("divergence_speed", {}).get(result.approach)
    if Ud is not None:
        for k, a in enumerate(axs):
            a.axvline(Ud, color="0.35", linestyle=":", lw=1.0,
                      label=(f"published divergence: {Ud:g} m/s" if k == label_on else None))


def _damping_limits(result, sel, damping):
    y = result.damping_ratio[:, sel] if damping == "ratio" else result.branches[:, sel].real
    y = y[np.isfinite(y)]
    if not y.size:
        return None
    lo, hi = float(y.min()), float(y.max())
    if damping == "ratio":
        return min(-0.02, 1.3 * lo), min(1.05 * hi, max(0.25, 4 * abs(lo)))
    span = max(hi - lo, 1e-12)
    return min(lo, 0.0) - 0.1 * span, max(hi, 0.0) + 0.1 * span


def _mark_clipped(ax, U, curves, lo: float, hi: float) -> int:
    """A triangle at the edge of the axis where a curve leaves it (and where it starts outside),
    in the curve's colour, so that a branch beyond the clipped range does not vanish silently.
    Returns the number of marks."""
    n = 0
    for y, col in curves:
        y = np.asarray(y, float)
        for side, edge, marker in ((y > hi, hi, "^"), (y < lo, lo, "v")):
            enter = np.flatnonzero(side & ~np.concatenate(([False], side[:-1])))
            for k in enter:
                ax.plot([U[k]], [edge], marker, color=col, ms=7, clip_on=False, zorder=5)
                n += 1
    return n


def plot_vg(result, *, ax=None, file=None, branches=None, n_branches: int = 6, damping: str = "ratio",
            normalise: bool = False, log_frequency: bool = False, damping_limits=None, reference: bool = True,
            case=None, svg: bool = False, title: str | None = None, figsize=(8.5, 7.0)):
    """Frequencies (top) and damping (bottom) of the tracked branches versus airspeed.

    ``damping="ratio"`` draws zeta, ``"growth"`` the real part sigma (1/s, seed Fig. 9c) and
    includes the real branches; the damping axis is clipped around the oscillatory branches
    near zero, to show the crossing (``damping_limits=(lo, hi)`` sets it).  ``normalise`` divides each frequency by its value at the first
    speed (seed Fig. 7c).  ``branches`` picks branches by label (``"twist 1"``) or index;
    by default the ``n_branches`` lowest oscillatory ones and the flutter branch.  The computed
    flutter and divergence speeds are marked, and the published ones for a benchmark wing.
    ``ax`` may be a pair of Axes.  Returns the Figure.
    """
    require(result, _FLUTTER, "a flutter result (flutter_sweep)")
    check_file(file)
    if damping not in ("ratio", "growth"):
        raise InputError("damping", f"must be 'ratio' or 'growth', got {damping!r}")
    sel = _select(result, branches, n_branches, include_real=damping == "growth")
    case = _case_of(result, case)
    created = ax is None
    if ax is None:
        fig = new_figure(figsize=figsize, layout="constrained")
        axs = fig.subplots(2, 1, sharex=True)
    else:
        axs = list(ax)
        fig = axs[0].figure
    U = result.speeds
    labels = result.branch_labels()
    osc = result.oscillatory
    colours = branch_colours(len(sel))
    fb = flutter_branch(result)
    for j, col in zip(sel, colours):
        lw = 2.4 if j == fb else 1.4
        style = "-" if osc[j] else "--"
        if osc[j]:
            f = result.frequency_hz[:, j]
            if normalise:
                f = f / f[0] if f[0] else f
            axs[0].plot(U, f, style, marker=".", color=col, lw=lw, ms=4, label=labels[j])
        y = result.damping_ratio[:, j] if damping == "ratio" else result.branches[:, j].real
        axs[1].plot(U, y, style, marker=".", color=col, lw=lw, ms=4, label=labels[j] if not osc[j] else None)
    axs[1].axhline(0.0, color="k", lw=0.8)
    if result.flutter_speed is not None:
        for a in axs:
            a.axvline(result.flutter_speed, color="tab:red", lw=1.2)
        f = result.flutter_frequency_hz
        if not normalise and f is not None:
            axs[0].plot([result.flutter_speed], [f], "*", color="tab:red", ms=12,
                        label=f"flutter: {result.flutter_speed:.4g} m/s, {f:.4g} Hz ({result.flutter_mode})")
        axs[1].plot([result.flutter_speed], [0.0], "*", color="tab:red", ms=12)
    if result.divergence_speed is not None:
        for k, a in enumerate(axs):
            a.axvline(result.divergence_speed, color="tab:purple", lw=1.2,
                      label=f"divergence: {result.divergence_speed:.4g} m/s" if k == 0 else None)
    if result.failed_speeds:
        for a in axs:
            a.axvspan(result.failed_speeds[0], max(U.max(), result.failed_speeds[-1]), color="0.85", alpha=0.5, lw=0)
        axs[1].text(result.failed_speeds[0], axs[1].get_ylim()[1], " no equilibrium", va="top", fontsize=8)
    if reference:
        _reference_lines(axs, result, case)
    axs[0].set_ylabel("frequency / frequency at first speed" if normalise else "frequency (Hz)")
    if log_frequency:
        axs[0].set_yscale("log")
    axs[1].set_ylabel("damping ratio ζ = −Re s/|s|" if damping == "ratio" else "growth rate Re s (1/s)")
    axs[1].set_xlabel("airspeed U (m/s)")
    for a in axs:
        a.grid(True, alpha=0.3)
    if damping_limits is None:
        damping_limits = _damping_limits(result, [j for j in sel if osc[j]], damping)
    if damping_limits is not None:
        axs[1].set_ylim(*damping_limits)
        curves = [(result.damping_ratio[:, j] if damping == "ratio" else result.branches[:, j].real, col)
                  for j, col in zip(sel, colours)]
        if _mark_clipped(axs[1], U, curves, *axs[1].get_ylim()):
            axs[0].plot([], [], "^", color="0.3", ls="none", label="▲ ▼ where a branch leaves the damping axis")
    axs[0].legend(fontsize=7, frameon=False, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    if damping == "growth" and any(not osc[j] for j in sel):
        axs[1].legend(fontsize=7, frameon=False, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    if title is None:
        name = case.title if case is not None and case.title else "wing"
        extra = f", U0 = {result.u0:g} m/s" if result.u0 is not None else ""
        title = f"{name}: {result.approach} approach{extra}"
    fig.suptitle(title, fontsize=10)
    finish(fig, file, svg=svg, created=created)
    return fig


def plot_root_locus(result, *, ax=None, file=None, branches=None, n_branches: int = 4, all_eigenvalues: bool = True,
                    reference: bool = True, case=None, svg: bool = False, title: str | None = None, figsize=(7.0, 5.5)):
    """Eigenvalue paths in the complex plane as the speed grows (seed Fig. 9a-b):
    Re s (1/s) against Im s / 2 pi (Hz), points coloured by airspeed; the flutter point is a
    star.  ``all_eigenvalues`` adds every computed eigenvalue in grey.  Returns the Axes."""
    import matplotlib

    require(result, _FLUTTER, "a flutter result (flutter_sweep)")
    check_file(file)
    sel = _select(result, branches, n_branches, include_real=False)
    case = _case_of(result, case)
    created = ax is None
    fig, ax = axes(ax, figsize=figsize)
    U = result.speeds
    labels = result.branch_labels()
    cmap = matplotlib.colormaps["viridis"]
    norm = matplotlib.colors.Normalize(U.min(), U.max() if U.max() > U.min() else U.min() + 1)
    fmax = 0.0
    for j, col in zip(sel, branch_colours(len(sel))):
        s = result.branches[:, j]
        f = s.imag / (2 * np.pi)
        fmax = max(fmax, np.nanmax(np.abs(f)))
        ax.plot(s.real, f, "-", color=col, lw=1.2, label=labels[j])
        ax.scatter(s.real, f, c=U, cmap=cmap, norm=norm, s=14, zorder=3, edgecolors="none")
        ax.annotate("", xy=(s.real[-1], f[-1]), xytext=(s.real[-2], f[-2]),
                    arrowprops=dict(arrowstyle="->", color=col, lw=1.2)) if len(U) > 1 else None
    if all_eigenvalues:
        vals = np.concatenate([p.eigen.values for p in result.points]) if result.points else np.zeros(0)
        keep = np.abs(vals.imag) / (2 * np.pi) <= 1.1 * fmax
        ax.scatter(vals.real[keep], vals.imag[keep] / (2 * np.pi), s=4, color="0.75", zorder=1, label="all eigenvalues")
    if result.flutter_speed is not None and result.flutter_frequency_hz is not None:
        ax.plot([0.0], [result.flutter_frequency_hz], "*", color="tab:red", ms=13, zorder=4,
                label=f"flutter {result.flutter_speed:.4g} m/s, {result.flutter_frequency_hz:.4g} Hz")
    ref = benchmark(case) if reference else None
    if ref and ref.get("flutter_frequency_hz") and result.approach in ref.get("flutter_speed", {}):
        ax.plot([0.0], [ref["flutter_frequency_hz"]], "D", mfc="none", mec="0.35", ms=8,
                label=f"published flutter frequency {ref['flutter_frequency_hz']:.4g} Hz")
    ax.axvline(0.0, color="k", lw=0.8)
    ax.set_ylim(0.0, 1.1 * fmax if fmax > 0 else 1.0)
    xs = result.branches[:, sel].real
    lo, hi = np.nanmin(xs), np.nanmax(xs)
    pad = 0.08 * max(hi - lo, 1e-9)
    ax.set_xlim(min(lo, 0.0) - pad, max(hi, 0.0) + pad)
    ax.set_xlabel("Re s (1/s)   ← stable | unstable →")
    ax.set_ylabel("Im s / 2π (Hz)")
    ax.grid(True, alpha=0.3)
    sm = matplotlib.cm.ScalarMappable(cmap=cmap, norm=norm)
    fig.colorbar(sm, ax=ax, label="airspeed U (m/s)")
    ax.legend(fontsize=7, frameon=False, loc="upper left")
    if title is None:
        name = case.title if case is not None and case.title else "wing"
        title = f"{name}: root locus, {result.approach} approach"
    ax.set_title(title, fontsize=10)
    finish(fig, file, svg=svg, created=created)
    return ax


def plot_store_sweep(doc, *, ax=None, file=None, kinds=None, log: bool = True, reference: bool = True, case=None,
                     svg: bool = False, title: str | None = None, figsize=(8.5, 5.0)):
    """Natural frequencies versus the span position of the store (seed Fig. 7d, in Hz).

    ``doc`` is ``{"store_sweep": [{"store_eta", "modes": [{"frequency_hz", "kind", "order"}]}]}``
    (``flexwing modes --store-eta``).  One line per (kind, order); for the Tang & Dowell wing the
    seed's Table 1 values with the store at the tip are drawn at eta = 1.  Returns the Axes.
    """
    rows = doc.get("store_sweep") if isinstance(doc, dict) else None
    if not rows:
        raise InputError("doc", "not a store sweep document (no 'store_sweep' rows)")
    check_file(file)
    created = ax is None
    fig, ax = axes(ax, figsize=figsize)
    lines: dict[tuple[str, int], list[tuple[float, float]]] = {}
    for r in rows:
        for m in r["modes"]:
            if kinds is None or m["kind"] in kinds:
                lines.setdefault((m["kind"], int(m["order"])), []).append((float(r["store_eta"]), float(m["frequency_hz"])))
    marker = {"flap": "o", "lag": "s", "twist": "^", "axial": "v"}
    keys = sorted(lines, key=lambda k: min(f for _, f in lines[k]))
    colours = dict(zip(keys, branch_colours(len(keys))))
    for key in keys:
        pts = np.array(sorted(lines[key]))
        ax.plot(pts[:, 0], pts[:, 1], "-", marker=marker.get(key[0], "o"), ms=4, color=colours[key], label=f"{key[0]} {key[1]}")
    ref = benchmark(case) if reference else None
    if ref and "tip store" in ref.get("name", ""):
        first = True
        for key, f in ref["frequencies_hz"].items():
            if key in colours:
                ax.plot([1.0], [f], "D", mfc="none", mec="0.2", ms=8, label="seed Table 1 (store at tip)" if first else None)
                first = False
        first = True
        for key, f in ref.get("experiment_hz", {}).items():
            if key in colours:
                ax.plot([1.0], [f], "x", color="0.2", ms=8, label="experiment, Tang & Dowell" if first else None)
                first = False
    if log:
        ax.set_yscale("log")
    ax.set_xlabel("store position, span fraction η")
    ax.set_ylabel("natural frequency (Hz)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, frameon=False, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    if title is None:
        name = case.title if case is not None and case.title else "wing"
        title = f"{name}: frequencies versus store position"
    ax.set_title(title, fontsize=10)
    finish(fig, file, svg=svg, created=created)
    return ax


def plot_flutter_u0(doc, *, ax=None, file=None, case=None, svg: bool = False, title: str | None = None,
                    figsize=(6.0, 4.2)):
    """Flutter speed versus the prestress speed U0 of the incremental approach (seed Fig. 9d).

    ``doc`` is ``{"u0_sweep": [{"u0", "flutter_speed", ...}]}`` (``flexwing flutter --approach
    incremental --u0 A:B:N``); for the Tang & Dowell wing the seed's flutter speeds of the other
    approaches are drawn as horizontal lines.  Returns the Axes."""
    rows = doc.get("u0_sweep") if isinstance(doc, dict) else None
    if not rows:
        raise InputError("doc", "not a flutter-versus-U0 document (no 'u0_sweep' rows)")
    check_file(file)
    created = ax is None
    fig, ax = axes(ax, figsize=figsize)
    u0 = [r["u0"] for r in rows]
    uf = [np.nan if r["flutter_speed"] is None else r["flutter_speed"] for r in rows]
    ax.plot(u0, uf, "o-", label="flexwing, incremental approach")
    none = [u for u, f in zip(u0, uf) if np.isnan(f)]
    if none:
        ax.plot(none, [0.0] * len(none), "x", color="0.4", transform=ax.get_xaxis_transform(), clip_on=False,
                label="no flutter in the range (or no equilibrium)")
    ref = benchmark(case) or {}
    flutter_ref = ref.get("flutter_speed", {}) if isinstance(ref, dict) else {}
    for name, style in (("nonlinear", ":"), ("self-weight", "--"), ("linear", "-.")):
        if name in flutter_ref:
            ax.axhline(flutter_ref[name], ls=style, color="0.4", lw=1, label=f"seed, {name}: {flutter_ref[name]:g} m/s")
    ax.set_xlabel("prestress speed U0 (m/s)")
    ax.set_ylabel("flutter speed (m/s)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    if title is None:
        title = (case.title if case is not None and case.title else "wing") + ": flutter speed versus U0"
    ax.set_title(title, fontsize=10)
    finish(fig, file, svg=svg, created=created)
    return ax
