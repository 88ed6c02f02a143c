"""Plots of polars and section runs: functions(result, ax=None) -> Axes.

matplotlib is imported inside the functions, so importing flexwing stays light.
"""

from __future__ import annotations

import math

import numpy as np

from flexwing.errors import InputError
from flexwing.plot.common import check_file, require

_LABEL = {"cl": "$C_L$", "cd": "$C_D$", "cm": "$C_M$"}
_POLAR = ("cl", "cd", "cm", "cl_fs", "f_st", "CLa", "alpha0", "data_range", "analytic", "name")
_SECTION = ("t", "alpha_deg", "cl", "cd", "cm", "airfoil", "last_cycle")


def _polar(polar, key: str = "polar") -> None:
    require(polar, _POLAR, "a Polar", key=key,
            hint="flexwing.aero.polar.load_polar(name or file), e.g. load_polar('naca0012')")


#: the other time series of a section run that can be drawn as a ``coefficient`` (not over a polar)
_CHANNELS = ("alpha_34_deg", "alpha_E_deg")


def _coefficient(coefficient, polar: bool) -> None:
    allowed = tuple(_LABEL) + (() if polar else _CHANNELS)
    if not (isinstance(coefficient, str) and coefficient in allowed):
        raise InputError("coefficient", f"must be {', '.join(repr(a) for a in allowed[:-1])} or {allowed[-1]!r}, "
                         f"not {coefficient!r}", value=coefficient)


def _axes(ax):
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots()
    return ax


def plot_polar(polar, ax=None, *, quantity: str = "separation", alpha_range_deg=(-30.0, 30.0), n: int = 1201):
    """The static polar.  ``quantity``: ``"cl"``, ``"cd"``, ``"cm"``, or ``"separation"`` (seed
    Fig. 3: CL_st, the attached line CLa (alpha - alpha0), CL_fs and f_st)."""
    _polar(polar)
    if not (isinstance(quantity, str) and (quantity == "separation" or quantity in _LABEL)):
        raise InputError("quantity", f"must be 'separation', 'cl', 'cd' or 'cm', not {quantity!r}", value=quantity)
    try:
        lo, hi = (float(v) for v in alpha_range_deg)
    except (TypeError, ValueError):
        lo = hi = math.nan
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise InputError("alpha_range_deg", f"need two finite angles (deg), got {alpha_range_deg!r}",
                         value=alpha_range_deg)
    if not (isinstance(n, (int, np.integer)) and not isinstance(n, bool) and n >= 2):
        raise InputError("n", f"the number of angles must be a whole number >= 2, got {n!r}", value=n)
    ax = _axes(ax)
    a_deg = np.linspace(alpha_range_deg[0], alpha_range_deg[1], n)
    a = np.radians(a_deg)
    if quantity == "separation":
        lin = polar.CLa * (a - polar.alpha0)
        ax.plot(a_deg, polar.cl(a), "k-", label="$C_L^{st}$")
        ax.plot(a_deg, np.clip(lin, -2.0, 2.0), "k:", label=r"$C_{L\alpha}(\alpha-\alpha_0)$")
        ax.plot(a_deg, polar.cl_fs(a), "b--", label="$C_L^{fs}$")
        ax.plot(a_deg, polar.f_st(a), "r-.", label="$f^{st}$")
        ax.set_ylabel("$C_L$, $f^{st}$")
    elif quantity in _LABEL:
        ax.plot(a_deg, getattr(polar, quantity)(a), "k-", label=polar.name)
        ax.set_ylabel(_LABEL[quantity])
    lo, hi = (math.degrees(v) for v in polar.data_range)
    if not polar.analytic and (lo > alpha_range_deg[0] or hi < alpha_range_deg[1]):
        ax.axvspan(max(lo, alpha_range_deg[0]), min(hi, alpha_range_deg[1]), color="0.93", zorder=0,
                   label="table range")
    ax.set_xlabel(r"$\alpha$ [deg]")
    ax.set_title(f"{polar.name}: $\\alpha_0$ = {math.degrees(polar.alpha0):.2f} deg, "
                 f"$C_{{L\\alpha}}$ = {polar.CLa:.3f}/rad", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return ax


def plot_section_loops(result, ax=None, *, coefficient: str = "cl", static: bool = True, polar=None,
                       label: str | None = None):
    """Dynamic loop C(alpha) of the last cycle over the static curve (seed Fig. 4 style)."""
    require(result, _SECTION, "a section run (run_section)")
    _coefficient(coefficient, polar=static)
    if static and polar is not None:
        _polar(polar)
    ax = _axes(ax)
    r = result.last_cycle()
    if static:
        from flexwing.aero.polar import load_polar

        polar = polar or load_polar(result.airfoil)
        lo, hi = float(np.min(result.alpha_deg)), float(np.max(result.alpha_deg))
        pad = 0.15 * (hi - lo) + 0.5
        a_deg = np.linspace(lo - pad, hi + pad, 200)
        ax.plot(a_deg, getattr(polar, coefficient)(np.radians(a_deg)), "k--", lw=0.8, label="static polar")
    mean = 0.5 * (np.max(r.alpha_deg) + np.min(r.alpha_deg))
    line, = ax.plot(r.alpha_deg, getattr(r, coefficient), "-",
                    label=label or rf"$\alpha_m$ = {mean:.0f} deg")
    # direction arrow at the mean angle on the upstroke
    step = max(1, len(r.t) // 40)
    cost = np.abs(r.alpha_deg - mean) + 1e3 * (np.gradient(r.alpha_deg) < 0)
    i = int(np.argmin(cost[:-step]))
    j = i + step
    ax.annotate("", xy=(r.alpha_deg[j], getattr(r, coefficient)[j]),
                xytext=(r.alpha_deg[i], getattr(r, coefficient)[i]),
                arrowprops=dict(arrowstyle="-|>", color=line.get_color(), lw=1.5, mutation_scale=16))
    ax.set_xlabel(r"$\alpha$ [deg]")
    ax.set_ylabel(_LABEL.get(coefficient, coefficient))
    ax.grid(True, alpha=0.3)
    _unique_legend(ax)
    return ax


def plot_section_history(result, ax=None, *, coefficient: str = "cl", normalize: bool = False,
                         label: str | None = None):
    """C(t) (seed Fig. 5 style); ``normalize`` divides by the value at t = 0 (unless that value
    is too close to zero for the ratio to mean anything)."""
    require(result, _SECTION, "a section run (run_section)")
    _coefficient(coefficient, polar=False)
    ax = _axes(ax)
    y = np.asarray(getattr(result, coefficient))
    normalize = normalize and abs(y[0]) > 0.1 * np.max(np.abs(y))
    if normalize:
        y = y / y[0]
    mean = float(result.alpha_deg[0])
    ax.plot(result.t, y, label=label or rf"$\alpha_m$ = {mean:.0f} deg")
    ax.set_xlabel("t [s]")
    ylab = _LABEL.get(coefficient, coefficient)
    ax.set_ylabel(ylab + ("(t) / " + ylab + "(0)" if normalize else ""))
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return ax


def plot_section_input(result, ax=None, *, normalize: bool = False, label: str | None = None):
    """The pitch input alpha(t) [deg] (or alpha(t)/alpha(0))."""
    require(result, _SECTION, "a section run (run_section)")
    ax = _axes(ax)
    y = result.alpha_deg / result.alpha_deg[0] if normalize else result.alpha_deg
    ax.plot(result.t, y, label=label)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(r"$\alpha(t)/\alpha(0)$" if normalize else r"$\alpha$ [deg]")
    ax.grid(True, alpha=0.3)
    return ax


def _unique_legend(ax) -> None:
    """One legend entry per label (the static polar drawn once per run is listed once)."""
    handles, labels = ax.get_legend_handles_labels()
    uniq = dict(zip(labels, handles))
    ax.legend(uniq.values(), uniq.keys(), fontsize=8)


def save_section_figure(results, path, *, kind: str = "auto", polar=None):
    """Three panels (CL, CD, CM) for one or several runs: loops for periodic runs
    (``kind="loops"``) over the static polar (``polar``, default: the run's airfoil), time
    histories otherwise (``kind="history"``).  Returns the path."""
    from flexwing.plot.common import new_figure, save

    check_file(path, key="path")
    results = list(results) if isinstance(results, (list, tuple)) else [results]
    if not results:
        raise InputError("results", "no section run to draw")
    for r in results:
        require(r, _SECTION + ("periodic",), "section runs (run_section)", key="results")
    if kind not in ("auto", "loops", "history"):
        raise InputError("kind", f"must be 'auto', 'loops' or 'history', not {kind!r}", value=kind)
    if polar is not None:
        _polar(polar)
    if kind == "auto":
        kind = "loops" if all(r.periodic for r in results) else "history"
    fig = new_figure(figsize=(13, 4), layout="constrained")
    axes = fig.subplots(1, 3)
    for ax, coef in zip(axes, ("cl", "cd", "cm")):
        for r in results:
            if kind == "loops":
                plot_section_loops(r, ax, coefficient=coef, polar=polar)
            else:
                plot_section_history(r, ax, coefficient=coef, normalize=True)
        _unique_legend(ax)
    r0 = results[0]
    fig.suptitle(f"{r0.airfoil}, model {r0.model}" +
                 (f", k = {r0.reduced_frequency:g}" if r0.reduced_frequency else ""), fontsize=10)
    save(fig, path, dpi=110)
    return path


def save_polar_figure(polar, path):
    """Four panels: the separation quantities (seed Fig. 3) and CL, CD, CM over +-180 deg."""
    from flexwing.plot.common import new_figure, save

    check_file(path, key="path")
    _polar(polar)
    fig = new_figure(figsize=(11, 8), layout="constrained")
    axes = fig.subplots(2, 2)
    plot_polar(polar, axes[0, 0], quantity="separation")
    for ax, q in zip((axes[0, 1], axes[1, 0], axes[1, 1]), ("cl", "cd", "cm")):
        plot_polar(polar, ax, quantity=q, alpha_range_deg=(-180.0, 180.0))
    save(fig, path, dpi=110)
    return path
