"""Parameter sweeps: each output against the first varied case key.

With one varied key every output is a line (a vector output one line per component; a modes
sweep one line per mode kind and order, e.g. "flap 1"); with two keys there is one line per
value of the second key (up to eight); further keys are held at their first value (said in the
title).  Failed points are gaps, marked by a cross on the axis.
"""

from __future__ import annotations

import numpy as np

from flexwing.errors import InputError
from flexwing.plot.common import branch_colours, check_file, finish, new_figure

__all__ = ["plot_sweep"]

MAX_LINES = 8


def _numeric(values) -> bool:
    return all(isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))
               for v in values)


def _panels(result):
    """[(title, unit, [(label, array over the grid)])] of the numeric outputs."""
    from flexwing.io.results.sweep import OUTPUT_UNITS

    out = []
    if "kind" in result.outputs and "frequency_hz" in result.outputs:
        pairs = sorted({(str(k), int(o)) for k, o in zip(result.outputs["kind"].ravel(), result.outputs["order"].ravel())
                        if k}, key=lambda p: np.nanmedian(result.frequency_of(*p)))
        out.append(("natural frequency", "Hz", [(f"{k} {o}", result.frequency_of(k, o)) for k, o in pairs]))
        return out
    for o in result.output_specs:
        if o.kind != "float":
            continue
        arr = np.asarray(result.outputs[o.name], float)
        lines = [(c, arr[..., j]) for j, c in enumerate(o.columns)] if o.axis else [(o.columns[0], arr)]
        out.append((o.name.replace("_", " "), OUTPUT_UNITS.get(o.name, ""), lines))
    return out


def plot_sweep(result, *, file=None, case=None, svg: bool = False, title: str | None = None):
    """The outputs of a :class:`~flexwing.studies.sweep.SweepResult` against its first varied key.
    Returns the Figure."""
    check_file(file)
    panels = _panels(result)
    if not panels:
        raise InputError("result", f"a {result.analysis.get('name', '')} sweep has no numeric output to draw")
    keys = list(result.keys)
    zipped = tuple(result.dims) == ("point",)
    xkey = keys[0]
    xvals = list(result.coords[xkey])
    x = np.asarray(xvals, float) if _numeric(xvals) else np.arange(len(xvals), dtype=float)
    fig = new_figure(figsize=(7.5, 2.6 * len(panels) + 1.0), layout="constrained")
    axs = np.atleast_1d(fig.subplots(len(panels), 1, sharex=True))
    held = []
    for ax, (name, unit, lines) in zip(axs, panels):
        curves = []
        for label, arr in lines:
            a = np.asarray(arr, float)
            if zipped or a.ndim == 1:
                curves.append((label, a.reshape(-1)))
                continue
            second = keys[1]
            for j, v in enumerate(list(result.coords[second])[:MAX_LINES]):
                sub = a[(slice(None), j) + (0,) * (a.ndim - 2)]
                curves.append((f"{label}, {second} = {v:g}" if isinstance(v, float) else f"{label}, {second} = {v}", sub))
            held = keys[2:]
        for (label, y), col in zip(curves, branch_colours(len(curves))):
            ax.plot(x, y, "o-", ms=3, color=col, label=label)
        failed = np.asarray(result.failed)
        fx = x[failed.reshape(len(x), -1).any(axis=1)] if failed.size else []
        if len(fx):
            ax.plot(fx, [0.0] * len(fx), "x", color="tab:red", transform=ax.get_xaxis_transform(), clip_on=False,
                    label="failed point")
        ax.set_ylabel(f"{name} ({unit})" if unit else name, fontsize=8)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, frameon=False, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    if not _numeric(xvals):
        axs[-1].set_xticks(x, [str(v) for v in xvals])
    axs[-1].set_xlabel(xkey)
    if title is None:
        name = case.title if case is not None and case.title else (result.title or "wing")
        title = f"{name}: {result.analysis.get('name', '')} sweep"
        if held:
            title += " (" + ", ".join(f"{k} = {result.coords[k][0]}" for k in held) + ")"
    fig.suptitle(title, fontsize=10)
    finish(fig, file, svg=svg)
    return fig
