"""Static aeroelastic results: equilibrium paths over speed (seed Figs. 6-7) and spanwise distributions.

Sign conventions: global z up, so a wing bending down under its weight has a negative tip
``uz``; twist is the nose-up elastic rotation of the section about its own spanwise axis.
"""

from __future__ import annotations

import numpy as np

from flexwing.errors import InputError
from flexwing.plot.common import branch_colours, check_file, finish, new_figure

__all__ = ["plot_path", "plot_spanwise"]


_STATIC = ("speed", "converged", "tip_displacement", "tip_twist_deg", "linear_structure")


def _path_list(v, where: str) -> list:
    """The equilibria of one path: a list (or tuple) of static results."""
    try:
        if isinstance(v, (str, bytes)) or hasattr(v, "speed"):  # one result, not a path of them
            raise TypeError
        v = list(v)
    except TypeError:
        raise InputError("path", f"{where}need a list of StaticResult (an equilibrium path of static_path), got a "
                         f"{type(v).__name__}", value=type(v).__name__,
                         hint="plot_path([result]) for one equilibrium; plot_spanwise or plot_wing draw one") from None
    for r in v:
        if not all(hasattr(r, a) for a in _STATIC):
            raise InputError("path", f"{where}need StaticResult equilibria, got a {type(r).__name__}",
                             value=type(r).__name__)
    return v


def _series(path) -> dict:
    """{label: [StaticResult, ...]} from a list of results or a mapping of labelled lists."""
    if isinstance(path, dict):
        out = {str(k): _path_list(v, f"{k!r}: ") for k, v in path.items()}
    else:
        path = _path_list(path, "")
        lab = "linear structure" if path and path[0].linear_structure else "nonlinear structure"
        out = {lab: path}
    if not out or not all(out.values()):
        empty = next((k for k, v in out.items() if not v), None)
        raise InputError("path", "no equilibrium to draw" + (f" in {empty!r}" if empty and len(out) > 1 else ""))
    return out


def plot_path(path, *, ax=None, file=None, quantities=("tip_uz", "tip_twist_deg"), svg: bool = False,
              title: str | None = None, figsize=None):
    """Tip displacement and tip twist versus airspeed along an equilibrium path.

    ``path`` is the list of :class:`~flexwing.results.StaticResult` of ``static_path`` or a
    ``{label: path}`` mapping to overlay several (e.g. linear and nonlinear structure: seed
    Fig. 7a-b).  ``quantities`` picks panels among ``tip_ux``, ``tip_uy``, ``tip_uz`` (m) and
    ``tip_twist_deg``.  Points that did not converge are drawn as crosses and not joined.
    ``ax`` may be a sequence of Axes, one per quantity.  Returns the Figure.
    """
    check_file(file)
    series = _series(path)
    names = {"tip_ux": ("tip displacement $u_x$ (m)", 0), "tip_uy": ("tip displacement $u_y$ (m)", 1),
             "tip_uz": ("tip displacement $u_z$ (m)", 2), "tip_twist_deg": ("tip twist (deg, nose-up)", None)}
    if isinstance(quantities, str) or not len(quantities):
        raise InputError("quantities", f"need a sequence of one or more quantities, got {quantities!r}",
                         value=quantities, hint="choose among " + ", ".join(names))
    for q in quantities:
        if q not in names:
            raise InputError("quantities", f"unknown quantity {q!r}", hint="choose among " + ", ".join(names))
    created = ax is None
    if ax is None:
        fig = new_figure(figsize=figsize or (5.0 * len(quantities), 4.0), layout="constrained")
        axs = [fig.add_subplot(1, len(quantities), k + 1) for k in range(len(quantities))]
    else:
        axs = list(np.atleast_1d(ax))
        fig = axs[0].figure
    colours = branch_colours(len(series))
    case = None
    for (label, results), col in zip(series.items(), colours):
        case = case or getattr(results[0], "case", None)
        U = np.array([r.speed for r in results])
        ok = np.array([r.converged for r in results])
        for a, q in zip(axs, quantities):
            _, comp = names[q]
            y = np.array([r.tip_twist_deg if comp is None else r.tip_displacement[comp] for r in results])
            yy = np.where(ok, y, np.nan)
            a.plot(U, yy, "o-", color=col, ms=3.5, lw=1.5, label=label)
            if np.any(~ok):
                a.plot(U[~ok], y[~ok], "x", color=col, ms=7, label=f"{label}: not converged")
    for a, q in zip(axs, quantities):
        a.set_xlabel("airspeed U (m/s)")
        a.set_ylabel(names[q][0])
        a.grid(True, alpha=0.3)
        a.axhline(0.0, color="0.5", lw=0.6)
    axs[0].legend(fontsize=8, frameon=False)
    if title is None:
        name = case.title if case is not None and case.title else "wing"
        aoa = f", root angle of attack {case.flight.root_aoa_deg:g}°" if case is not None else ""
        title = f"{name}: static equilibrium path{aoa}"
    fig.suptitle(title, fontsize=10)
    finish(fig, file, svg=svg, created=created)
    return fig


def plot_spanwise(result, *, ax=None, file=None, svg: bool = False, title: str | None = None, figsize=None):
    """Spanwise distributions of one equilibrium or of each along a path: vertical and
    chordwise displacement, elastic twist and, when the wing flies, the strips' angle of
    attack and lift coefficient.  ``ax``: a sequence of Axes, one per panel.  Returns the Figure."""
    check_file(file)
    results = list(result) if isinstance(result, (list, tuple)) else [result]
    if not results:
        raise InputError("result", "nothing to draw")
    with_strips = any(r.strips is not None for r in results)
    panels = [("uz", "displacement $u_z$ (m)"), ("ux", "displacement $u_x$, aft (m)"), ("twist", "elastic twist (deg)")]
    if with_strips:
        panels += [("alpha", "strip angle of attack (deg)"), ("cl", "strip lift coefficient $C_L$")]
    created = ax is None
    if ax is None:
        ncols = 3 if len(panels) > 3 else len(panels)
        nrows = -(-len(panels) // ncols)
        fig = new_figure(figsize=figsize or (4.3 * ncols, 3.3 * nrows + 0.3), layout="constrained")
        axs = [fig.add_subplot(nrows, ncols, k + 1) for k in range(len(panels))]
    else:
        axs = list(np.atleast_1d(ax))
        if len(axs) < len(panels):
            raise InputError("ax", f"need {len(panels)} Axes, one per panel, got {len(axs)}")
        fig = axs[0].figure
    import matplotlib

    cmap = matplotlib.colormaps["viridis"]
    speeds = np.array([r.speed for r in results])
    norm = matplotlib.colors.Normalize(speeds.min(), max(speeds.max(), speeds.min() + 1e-9))
    for k, r in enumerate(results):
        col = "tab:blue" if len(results) == 1 else cmap(0.9 * norm(r.speed))
        span = float(np.sum(r.beam.L0))
        s = r.beam.eta * span
        lab = f"U = {r.speed:g} m/s"
        d = r.displacements
        data = {"uz": (s, d[:, 2]), "ux": (s, d[:, 0]), "twist": (s, np.rad2deg(r.twist))}
        if r.strips is not None:
            ss = np.asarray(r.strips["eta"]) * span
            data["alpha"] = (ss, r.strips.get("alpha_deg"))
            data["cl"] = (ss, r.strips.get("cl"))
        for a, (key, _) in zip(axs, panels):
            if key in data and data[key][1] is not None:
                a.plot(data[key][0], data[key][1], ".-", color=col, lw=1.3, ms=3, label=lab)
    for a, (_, ylabel) in zip(axs, panels):
        a.set_xlabel("span position s (m)")
        a.set_ylabel(ylabel)
        a.grid(True, alpha=0.3)
    if len(results) <= 8:
        axs[0].legend(fontsize=8, frameon=False)
    else:
        trimmed = matplotlib.colors.ListedColormap(cmap(np.linspace(0.0, 0.9, 256)))
        sm = matplotlib.cm.ScalarMappable(cmap=trimmed, norm=norm)
        fig.colorbar(sm, ax=axs, label="airspeed U (m/s)", shrink=0.8)
    case = getattr(results[0], "case", None)
    if title is None:
        title = (case.title if case is not None and case.title else "wing") + ": spanwise distributions"
    fig.suptitle(title, fontsize=10)
    finish(fig, file, svg=svg, created=created)
    return fig


def plot_trim_path(path, *, file=None, reference=None, svg: bool = False, title: str | None = None):
    """Trim over speeds: the angle of attack, the trimmed controls and the thrust versus airspeed.

    ``path`` is the list of :class:`~flexwing.results.trim.TrimResult` of ``trim_path`` or a
    ``{label: path}`` mapping (flexible and rigid); ``reference`` an optional ``{label: (speeds,
    alpha_deg)}`` of published points drawn as markers.  Returns the Figure."""
    check_file(file)
    series = path if isinstance(path, dict) else {"": path}
    first = next(iter(series.values()))
    controls = [n for n in first[0].controls if any(n in r.trimmed for r in first)]
    thrusts = list(first[0].thrust)
    panels = ["alpha"] + (["controls"] if controls else []) + (["thrust"] if thrusts else [])
    fig = new_figure(figsize=(4.6 * len(panels), 3.8), layout="constrained")
    axs = [fig.add_subplot(1, len(panels), k + 1) for k in range(len(panels))]
    colours = branch_colours(len(series))
    for (label, results), col in zip(series.items(), colours):
        U = np.array([r.speed for r in results])
        ok = np.array([r.converged for r in results])
        name = label or None
        axs[0].plot(U[ok], [r.alpha_deg for r, k in zip(results, ok) if k], "-o", ms=3, color=col, label=name)
        k = 1
        if controls:
            for c in controls:
                axs[k].plot(U[ok], [r.controls[c] for r, g in zip(results, ok) if g], "-o", ms=3, color=col,
                            label=f"{c} {label}".strip())
            k += 1
        if thrusts:
            for t in thrusts:
                axs[k].plot(U[ok], [r.thrust[t] for r, g in zip(results, ok) if g], "-o", ms=3, color=col,
                            label=f"{t} {label}".strip())
    for label, (u, a) in (reference or {}).items():
        axs[0].plot(u, a, "ks", ms=4, mfc="none", label=label)
    axs[0].set_ylabel("angle of attack (deg)")
    if controls:
        axs[1].set_ylabel("control deflection (deg)")
    if thrusts:
        axs[-1].set_ylabel("thrust (N)")
    for a in axs:
        a.set_xlabel("airspeed (m/s)")
        a.grid(True, alpha=0.3)
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=8, frameon=False)
    case = getattr(first[0], "case", None)
    fig.suptitle(title or f"{getattr(case, 'title', '') or 'aircraft'}: trim", fontsize=11)
    finish(fig, file, svg=svg)
    return fig
