"""Shared plotting helpers: figures without a GUI, saving, labels and published reference values.

matplotlib is imported inside the functions only (``import flexwing`` stays fast).  A figure
made here is a plain :class:`matplotlib.figure.Figure` on the Agg canvas, so nothing depends on
a display or on pyplot's global state; when pyplot is already in use (a notebook, an
interactive session) the figure is made through pyplot instead, so that it shows as usual.

Every plot function of :mod:`flexwing.plot` has the form ``f(result, *, ax=None, file=None,
**options)`` and returns its Axes (a Figure for multi-panel plots); ``file`` saves a PNG (or an
SVG or a PDF when the name ends in ``.svg`` or ``.pdf``; ``svg=True`` writes both); any other
suffix is refused before anything is drawn (:func:`check_file`), and a missing folder of
``file`` is created, as every file flexwing writes (:mod:`flexwing.io.atomic`).

Reference values (:func:`benchmark`) are those published for the shipped benchmark wings,
recognised from their structural data (not from their titles): the seed paper's Table 1 and
flutter speeds for the Tang & Dowell wing, Patil-Hodges-Cesnik and Goland flutter speeds.
"""

from __future__ import annotations

import math
import numbers
import sys
from os import PathLike
from pathlib import Path

from flexwing.errors import InputError
from flexwing.io.atomic import replacing

SEED = "Arena, Lacarbonara & Marzocca 2011"

#: Tang & Dowell wing: seed Table 1 (Hz), model and experiment, by (kind, order)
TANG_DOWELL_TABLE1 = {
    False: {"model": {("flap", 1): 3.682, ("flap", 2): 23.019, ("flap", 3): 64.411, ("lag", 1): 24.110, ("twist", 1): 120.109},
            "experiment": {("flap", 1): 3.675, ("flap", 2): 23.03, ("flap", 3): 64.50, ("lag", 1): 24.39, ("twist", 1): 119.5}},
    True: {"model": {("flap", 1): 2.316, ("flap", 2): 18.096, ("flap", 3): 54.769, ("lag", 1): 14.362, ("twist", 1): 23.833},
           "experiment": {("flap", 1): 2.625, ("flap", 2): 17.88, ("lag", 1): 14.13, ("twist", 1): 22.88}},
}
#: seed §V flutter speeds (m/s), NACA 6315 surface, store at the tip, by approach
TANG_DOWELL_FLUTTER = {"linear": 32.5, "self-weight": 33.8, "nonlinear": 40.1}

_TD = dict(span=0.4508, chord=0.0508, GJ=0.9539, EI_flap=0.4186, EI_lag=18.44, mass=0.2351)
_PATIL = dict(span=16.0, chord=1.0, GJ=1.0e4, EI_flap=2.0e4, EI_lag=4.0e6, mass=0.75)
_GOLAND = dict(span=6.096, chord=1.8288, GJ=0.987581e6, EI_flap=9.77221e6, mass=35.71)


def _matches(case, ref: dict, rtol: float = 2e-3) -> bool:
    if not case.is_single_wing:
        return False
    secs = case.wing.sections
    if len(secs) != 1:
        return False
    s = secs[0]
    for k, v in ref.items():
        got = case.wing.span if k == "span" else getattr(s, k)
        if got is None or abs(float(got) - v) > rtol * abs(v):
            return False
    return True


def benchmark(case) -> dict | None:
    """Published reference values for a case that is one of the benchmark wings, else None.

    Keys (each optional): ``name``, ``citation``, ``frequencies_hz`` and ``experiment_hz``
    (dicts by (kind, order)), ``flutter_speed`` (dict by approach, m/s), ``flutter_frequency_hz``,
    ``divergence_speed`` (m/s), ``note``.
    """
    if case is None:
        return None
    if _matches(case, _TD):
        stores = case.stores
        at_tip = len(stores) == 1 and abs(stores[0].eta - 1.0) < 1e-9 and abs(stores[0].mass - 0.0417) < 1e-4
        if stores and not at_tip:
            return None
        t = TANG_DOWELL_TABLE1[at_tip]
        out = {"name": "Tang & Dowell wing" + (" with tip store" if at_tip else ""),
               "citation": f"{SEED}, Table 1", "frequencies_hz": t["model"], "experiment_hz": t["experiment"]}
        if at_tip and "6315" in str(case.aero.airfoil) and abs(case.flight.root_aoa_deg) < 1e-9:
            out["flutter_speed"] = dict(TANG_DOWELL_FLUTTER)
            out["flutter_citation"] = f"{SEED}, §V"
        return out
    if _matches(case, _PATIL) and not case.stores:
        return {"name": "Patil-Hodges-Cesnik HALE wing", "citation": "Patil, Hodges & Cesnik 2001 (undeformed wing)",
                "flutter_speed": {"linear": 32.21}, "flutter_frequency_hz": 22.61 / (2 * math.pi),
                "divergence_speed": {"linear": 37.29}}
    if _matches(case, _GOLAND) and not case.stores and abs(case.flight.density - 1.225) < 1e-3:
        return {"name": "Goland wing", "citation": "Goland 1945, strip theory at 1.225 kg/m³",
                "flutter_speed": {"linear": 137.2, "self-weight": 137.2, "nonlinear": 137.2},
                "flutter_frequency_hz": 70.7 / (2 * math.pi)}
    return None


# ---- figures ----------------------------------------------------------------------------------


def new_figure(figsize=(6.4, 4.8), **kwargs):
    """A figure on the Agg canvas (through pyplot only when pyplot is already in use)."""
    if "matplotlib.pyplot" in sys.modules:
        import matplotlib.pyplot as plt

        return plt.figure(figsize=figsize, **kwargs)
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, **kwargs)
    FigureCanvasAgg(fig)
    return fig


def axes(ax=None, *, figsize=(6.4, 4.8), projection=None):
    """(figure, axes): the given axes, or a new figure with one axes."""
    if ax is not None:
        return ax.figure, ax
    fig = new_figure(figsize=figsize, layout="constrained")
    return fig, fig.add_subplot(1, 1, 1, projection=projection)


#: the figure formats (matplotlib writes them all without extra software; the command line's --plot)
FIGURE_SUFFIXES = (".png", ".svg", ".pdf")


def check_file(file, key: str = "file") -> None:
    """``file`` is None or the name of a figure: ``.png``, ``.svg`` or ``.pdf`` (the command
    line's ``--plot`` formats), or no suffix for a PNG.  Checked before anything is drawn."""
    if file is None:
        return
    if not isinstance(file, (str, PathLike)) or not str(file).strip():
        raise InputError(key, f"need a file name, got {file!r}", value=file, hint="e.g. figure.png")
    suffix = Path(file).suffix.lower()
    if suffix and suffix not in FIGURE_SUFFIXES:
        raise InputError(key, f"cannot write a figure as {suffix}", value=str(file),
                         hint="give a file name ending in " + ", ".join(FIGURE_SUFFIXES))


def require(result, attributes, what: str, key: str = "result", hint: str | None = None) -> None:
    """``result`` must have ``attributes`` (a result of the kind ``what``), else an InputError."""
    missing = [a for a in attributes if not hasattr(result, a)]
    if missing:
        raise InputError(key, f"need {what}, got {type(result).__name__} (it has no {missing[0]!r})",
                         value=type(result).__name__, hint=hint)


def check_amplitude(amplitude, key: str = "amplitude") -> None:
    """A drawing amplitude: None (automatic) or a finite number."""
    if amplitude is not None and not (isinstance(amplitude, numbers.Real) and not isinstance(amplitude, bool)
                                      and math.isfinite(amplitude)):
        raise InputError(key, f"must be a finite number (or None for automatic), got {amplitude!r}", value=amplitude)


def save(fig, file, *, svg: bool = False, dpi: int = 150) -> list[Path]:
    """Save ``fig`` to ``file`` (PNG, or SVG by its suffix; ``svg=True`` also writes an SVG
    beside the PNG), each through a temporary file renamed into place, without dates: the same
    figure gives the same bytes.  Returns the paths."""
    if file is None:
        return []
    check_file(file)
    import matplotlib

    path = Path(file)
    targets = [path]
    if svg and path.suffix.lower() != ".svg":
        targets.append(path.with_suffix(".svg"))
    written = []
    for p in targets:
        fmt = (p.suffix.lstrip(".") or "png").lower()
        metadata = {"Software": None} if fmt == "png" else ({"Date": None} if fmt == "svg" else None)
        with replacing(p) as tmp, matplotlib.rc_context({"svg.hashsalt": "flexwing"}):
            fig.savefig(tmp, format=fmt, dpi=dpi, metadata=metadata)  # fixed SVG ids: same figure, same bytes
        written.append(p)
    return written


def finish(fig, file, *, svg: bool = False, dpi: int = 150, created: bool = True) -> None:
    """Save when asked; a pyplot figure created here and saved to a file is then closed."""
    if file is None:
        return
    save(fig, file, svg=svg, dpi=dpi)
    if created and "matplotlib.pyplot" in sys.modules:
        import matplotlib.pyplot as plt

        if plt.fignum_exists(getattr(fig, "number", -1)):
            plt.close(fig)


def mode_label(kind: str, order: int) -> str:
    return f"{kind} {order}"


def branch_colours(n: int):
    """``n`` distinct colours (tab10, then tab20)."""
    import matplotlib

    cmap = matplotlib.colormaps["tab10" if n <= 10 else "tab20"]
    return [cmap(i % cmap.N) for i in range(n)]


def reference_style() -> dict:
    """Line style of published reference values."""
    return {"color": "0.35", "linestyle": "--", "linewidth": 1.0}
