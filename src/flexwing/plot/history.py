"""Time histories and limit cycles: tip motion and root loads versus time, and the bifurcation
diagram (limit-cycle amplitude versus speed, swept up and down)."""

from __future__ import annotations

import numpy as np

from flexwing.errors import InputError
from flexwing.plot.common import check_file, finish, new_figure, require

__all__ = ["plot_bifurcation", "plot_history"]


def plot_history(hist, *, file=None, loads: bool = True, case=None, svg: bool = False, title: str | None = None):
    """Tip flap displacement and twist versus time (and the root bending moment and torque with
    ``loads``); the end of the run is marked when it stopped short.  Returns the Figure."""
    require(hist, ("t", "tip_displacement", "tip_twist_deg", "converged", "speed", "model")
            + (("root_loads",) if loads else ()), "a time history (simulate)", key="hist")
    check_file(file)
    t = np.asarray(hist.t)
    panels = [("tip flap displacement uz (m)", hist.tip_displacement[:, 2]),
              ("tip twist (deg, nose-up)", hist.tip_twist_deg)]
    if loads:
        panels += [("root moment Mx (N m)", hist.root_loads[:, 3]), ("root torque My (N m)", hist.root_loads[:, 4])]
    fig = new_figure(figsize=(7.5, 1.9 * len(panels) + 0.8), layout="constrained")
    axs = fig.subplots(len(panels), 1, sharex=True)
    for ax, (label, y) in zip(np.atleast_1d(axs), panels):
        ax.plot(t, y, lw=1.0)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(True, alpha=0.3)
        ax.tick_params(labelsize=8)
        if not hist.converged:
            ax.axvline(t[-1], color="tab:red", lw=1.0, ls="--")
    np.atleast_1d(axs)[-1].set_xlabel("t (s)")
    if title is None:
        name = case.title if case is not None and case.title else "wing"
        title = f"{name}: U = {hist.speed:g} m/s, {hist.model}"
        if not hist.converged:
            title += f"\nstopped at t = {t[-1]:.4g} s: {hist.message[:90]}"
    fig.suptitle(title, fontsize=9)
    finish(fig, file, svg=svg)
    return fig


def plot_bifurcation(res, *, ax=None, file=None, case=None, svg: bool = False, title: str | None = None):
    """Limit-cycle tip twist amplitude versus speed: up sweep filled, down sweep open; a run that
    did not reach its end is a red cross at zero.  Returns the Axes."""
    from flexwing.plot.common import axes

    require(res, ("points", "up", "down"), "a bifurcation sweep (bifurcation_sweep)", key="res")
    if not res.points:
        raise InputError("result", "no run to draw")
    check_file(file)
    created = ax is None
    fig, ax = axes(ax, figsize=(6.4, 4.4))
    for pts, style, label in ((res.up, "o-", "speed up"), (res.down, "s--", "speed down")):
        if not pts:
            continue
        U = [p.speed for p in pts]
        A = [np.nan if not p.converged else p.lco.amplitude_twist_deg if p.lco.detected else 0.0 for p in pts]
        ax.plot(U, A, style, mfc="none" if "down" in label else None, label=label)
    bad = [p.speed for p in res.points if not p.converged]
    if bad:
        ax.plot(bad, [0.0] * len(bad), "x", color="tab:red", ms=9, label="run stopped (no convergence)")
    ax.set_xlabel("airspeed U (m/s)")
    ax.set_ylabel("LCO tip twist amplitude (deg)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    if title is None:
        title = (case.title if case is not None and case.title else "wing") + ": limit cycles versus speed"
    ax.set_title(title, fontsize=10)
    finish(fig, file, svg=svg, created=created)
    return ax
