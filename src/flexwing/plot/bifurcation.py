"""Bifurcation diagram of a branch of limit cycles (:func:`flexwing.analysis.periodic.lco_continuation`).

Limit-cycle amplitude (tip twist, half peak-to-peak, by default) against the continuation
parameter: stable orbits solid, unstable dashed, the equilibrium at zero amplitude (stable solid,
unstable dashed beyond the Hopf point), folds (cyclic saddle-nodes), period doublings, tori
(Neimark-Sacker) and branch points marked, and optionally the limit cycles that time marching
found (``flexwing lco``, :func:`flexwing.studies.bifurcation.bifurcation_sweep`) on top: filled markers
for the sweep up, open ones for the sweep down, a cross where the run found no settled cycle.
"""

from __future__ import annotations

import math

from flexwing.errors import InputError
from flexwing.plot.common import axes, check_file, finish

QUANTITIES = {"amplitude_twist_deg": ("tip twist amplitude (deg)", 1.0),
              "amplitude_flap": ("tip flap amplitude (mm)", 1e3)}
MARKERS = {"fold": ("o", "fold"), "period-doubling": ("s", "period doubling"), "neimark-sacker": ("D", "torus"),
           "branch-point": ("^", "branch point")}


def _runs(orbits):
    """Consecutive orbits of equal stability, each run extended to the first orbit of the next."""
    runs, start = [], 0
    for i in range(1, len(orbits) + 1):
        if i == len(orbits) or orbits[i].stable != orbits[start].stable:
            runs.append((orbits[start].stable, orbits[start:min(i + 1, len(orbits))]))
            start = i
    return runs


def _marching_points(marching):
    """[(speed, amplitude_twist_deg, amplitude_flap, detected, direction)] from a BifurcationResult,
    its ``as_dict()`` document, or a sequence of (speed, amplitude_twist_deg) pairs."""
    out = []
    if hasattr(marching, "points"):
        for p in marching.points:
            out.append((p.speed, p.lco.amplitude_twist_deg, p.lco.amplitude_flap, bool(p.lco.detected), p.direction))
    elif isinstance(marching, dict):
        for d in ("up", "down"):
            for p in marching.get(d, ()):
                out.append((p["speed"], p.get("amplitude_twist_deg"), p.get("amplitude_flap"),
                            bool(p.get("detected")), d))
    else:
        for row in marching:
            s, a = row[0], row[1]
            out.append((float(s), float(a), math.nan, True, None))
    return out


def plot_branch(result, ax=None, marching=None, *, quantity: str = "amplitude_twist_deg", file=None,
                svg: bool = False, title: str | None = None):
    """Draw the branch of ``result`` (a :class:`~flexwing.results.limit_cycle_branch.LimitCycleBranch`);
    ``marching``: time-marching limit cycles to draw on top.  Returns the Axes."""
    if quantity not in QUANTITIES:
        raise InputError("quantity", f"unknown quantity {quantity!r}", value=quantity, hint=", ".join(QUANTITIES))
    check_file(file)
    label, scale = QUANTITIES[quantity]
    fig, ax_ = axes(ax)
    created = ax is None
    h = result.hopf
    speed_axis = result.parameter == "flight.speed"
    x_of = (lambda o: o.speed) if speed_axis else (lambda o: o.value)
    x_h = h.speed if speed_axis else h.value
    orbits = list(result.orbits)
    colour = "C0"
    # the equilibrium: unstable on the side where the critical mode grows
    xs = [x_of(o) for o in orbits] + [x_h]
    lo, hi = min(xs), max(xs)
    pad = 0.05 * (hi - lo or abs(x_h) or 1.0)
    grows_up = (h.growth_slope or 1.0) > 0
    stable_side, unstable_side = ((lo - pad, x_h), (x_h, hi + pad)) if grows_up else ((x_h, hi + pad), (lo - pad, x_h))
    ax_.plot(stable_side, (0, 0), color="0.3", linewidth=1.2, label="equilibrium")
    ax_.plot(unstable_side, (0, 0), color="0.3", linewidth=1.2, linestyle="--")
    ax_.plot([x_h], [0.0], marker="*", markersize=10, color="C3", linestyle="none",
             label=f"Hopf ({h.kind}), {x_h:.4g}")
    if orbits:
        first = orbits[0]
        ax_.plot([x_h, x_of(first)], [0.0, scale * getattr(first, quantity)], color=colour,
                 linestyle="-" if first.stable else "--", linewidth=1.6)
    labelled = set()
    for stable, run in _runs(orbits):
        lab = ("stable" if stable else "unstable") + " limit cycles"
        ax_.plot([x_of(o) for o in run], [scale * getattr(o, quantity) for o in run], color=colour,
                 linestyle="-" if stable else "--", linewidth=1.6, label=None if lab in labelled else lab)
        labelled.add(lab)
    for o in orbits:
        if o.special in MARKERS:
            m, lab = MARKERS[o.special]
            ax_.plot([x_of(o)], [scale * getattr(o, quantity)], marker=m, markersize=7, markerfacecolor="white",
                     markeredgecolor="k", linestyle="none", label=None if lab in labelled else lab, zorder=5)
            labelled.add(lab)
    if marching is not None:
        for s, a_tw, a_fl, detected, direction in _marching_points(marching):
            a = a_tw if quantity == "amplitude_twist_deg" else a_fl
            if a is None or not math.isfinite(a):
                continue
            if detected:
                face = "white" if direction == "down" else "C1"
                lab = "time marching" + (f" ({direction})" if direction else "")
                ax_.plot([s], [scale * a], marker="o", markersize=6, markerfacecolor=face, markeredgecolor="C1",
                         linestyle="none", label=None if lab in labelled else lab, zorder=6)
            else:
                lab = "time marching: no settled cycle"
                ax_.plot([s], [scale * a], marker="x", markersize=6, color="C1", linestyle="none",
                         label=None if lab in labelled else lab, zorder=6)
            labelled.add(lab)
    ax_.set_xlabel("speed (m/s)" if speed_axis else result.parameter)
    ax_.set_ylabel(label)
    ax_.set_ylim(bottom=min(0.0, ax_.get_ylim()[0]))
    ax_.grid(True, alpha=0.3)
    ax_.legend(fontsize="small", loc="best")
    name = getattr(result.case, "title", "") or ""
    ax_.set_title(title if title is not None else f"{name}\nlimit cycles (the branch ends: {result.end})",
                  fontsize="medium")
    finish(fig, file, svg=svg, created=created)
    return ax_
