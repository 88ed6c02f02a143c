"""3-D views of the wing: deformed configurations, mode shapes and animations.

The wing is drawn from the beam state as its elastic (reference) line, one chord line per
node from the leading edge, at ``-elastic_axis * chord`` along the section's chordwise axis
e1, to the trailing edge, at ``(1 - elastic_axis) * chord``, a ribbon surface between
consecutive chords, and the stores as markers.  The section frame of node i is
``R(p_i) E_e`` (the nodal rotation applied to the reference frame of its inboard element).
Axes are drawn to true scale (equal lengths in x, y and z) unless ``true_scale=False``.

Mode shapes are drawn as the equilibrium moved by a scaled mode shape through the exponential
map of the nodal spins (the same update the solvers use), so large amplitudes stay rigid-section
motions.  Animations are GIFs (Pillow) or, when ffmpeg is installed, MP4 files.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from flexwing.errors import InputError
from flexwing.io.atomic import replacing
from flexwing.plot.common import (
    axes, benchmark, check_amplitude, check_file, finish, mode_label, new_figure, require,
)

__all__ = ["animate_flutter_mode", "animate_mode", "animate_states", "animate_history", "plot_flutter_mode", "plot_mode", "plot_modes",
           "plot_wing", "section_lines"]

_DEFORMED = "tab:blue"
_REFERENCE = "0.6"
_STORE = "tab:red"


# ---- geometry ----------------------------------------------------------------------------------


def _node_element(beam) -> np.ndarray:
    """The element whose section each node shows: the one before it along its member."""
    e = np.empty(beam.n_node, int)
    for m in beam.members:
        els = np.asarray(m.elements, int)
        e[np.asarray(m.nodes, int)] = np.concatenate((els[:1], els))
    return e


def section_lines(beam, state, *, scale: float = 1.0):
    """(elastic line, leading edges, trailing edges, section frames) per node, (n_node, 3) in m; the
    section a node shows is that of the element before it along its member.

    ``scale`` magnifies displacements and rotations about the reference configuration (1: true).
    """
    from flexwing.structure.rotations import quat_from_rotvec, quat_to_matrix, rotvec_from_quat

    x = np.asarray(state.x, float).real
    p = np.asarray(state.p, float).real
    if scale != 1.0:
        x = beam.X0 + scale * (x - beam.X0)
        p = quat_from_rotvec(scale * rotvec_from_quat(p))
    e = _node_element(beam)
    F = quat_to_matrix(p) @ beam.node_frames
    e1 = F[:, :, 0]
    c, ea = beam.chord[e], beam.elastic_axis[e]
    le = x - (ea * c)[:, None] * e1
    te = x + ((1.0 - ea) * c)[:, None] * e1
    return x, le, te, F


def _corners(beam, state, *, scale: float = 1.0) -> np.ndarray:
    """Leading and trailing edges at both ends of every element (see
    :func:`flexwing.structure.mesh.section_corners`), displacements magnified by ``scale``."""
    from flexwing.structure.mesh import section_corners
    from flexwing.structure.rotations import quat_from_rotvec, quat_to_matrix, rotvec_from_quat

    x = np.asarray(state.x, float).real
    p = np.asarray(state.p, float).real
    if scale != 1.0:
        x = beam.X0 + scale * (x - beam.X0)
        p = quat_from_rotvec(scale * rotvec_from_quat(p))
    return section_corners(beam, x, quat_to_matrix(p))


def _store_points(beam, state, case, *, scale: float = 1.0) -> np.ndarray:
    x, _, _, F = section_lines(beam, state, scale=scale)
    pts = []
    for k, i in enumerate(np.asarray(beam.store_node, int)):
        off = np.zeros(3)
        if case is not None and k < len(case.stores):
            a, b = case.stores[k].offset
            off = a * F[i][:, 0] + b * F[i][:, 2]
        pts.append(x[i] + off)
    return np.array(pts).reshape(-1, 3)


def _draw(ax, beam, state, *, case=None, colour=_DEFORMED, alpha=0.45, label=None, ribbon=True, chords=True,
          store=True, scale=1.0, linewidth=1.8, zorder=2):
    """Draw one configuration; returns every point drawn (for the limits)."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    x, _, _, _ = section_lines(beam, state, scale=scale)
    corners = _corners(beam, state, scale=scale)  # (n_elem, 4, 3): LE a, TE a, LE b, TE b
    for k, m in enumerate(beam.members):  # each member's elastic line, root to tip
        line = x[np.asarray(m.nodes, int)]
        ax.plot(line[:, 0], line[:, 1], line[:, 2], color=colour, lw=linewidth, label=label if k == 0 else None,
                zorder=zorder)
    if chords:
        soft = min(1.0, alpha + 0.3)
        for e in range(corners.shape[0]):
            for i, j, lw in ((0, 1, 0.7), (0, 2, 0.8), (1, 3, 0.8)):  # chord at the first end, LE, TE
                a, b = corners[e, i], corners[e, j]
                ax.plot([a[0], b[0]], [a[1], b[1]], [a[2], b[2]], color=colour, lw=lw, alpha=soft)
        for m in beam.members:  # the chord at each member's tip
            a, b = corners[int(m.elements[-1]), 2], corners[int(m.elements[-1]), 3]
            ax.plot([a[0], b[0]], [a[1], b[1]], [a[2], b[2]], color=colour, lw=0.7, alpha=soft)
    if ribbon:
        quads = [[c[0], c[2], c[3], c[1]] for c in corners]
        ax.add_collection3d(Poly3DCollection(quads, facecolor=colour, edgecolor="none", alpha=alpha))
    pts = [x, corners.reshape(-1, 3)]
    if store and len(beam.store_node):
        s = _store_points(beam, state, case, scale=scale)
        ax.scatter(s[:, 0], s[:, 1], s[:, 2], color=_STORE, marker="o", s=40, depthshade=False, zorder=5,
                   label="store" if label is not None else None)
        pts.append(s)
    return np.concatenate(pts)


def _limits(ax, pts: np.ndarray, *, true_scale: bool = True, span: float | None = None):
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    rng = hi - lo
    floor = 0.1 * (span if span else max(rng.max(), 1e-9))
    rng = np.maximum(rng, floor)
    mid = 0.5 * (lo + hi)
    lo, hi = mid - 0.55 * rng, mid + 0.55 * rng
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    if true_scale:
        ax.set_box_aspect(tuple(hi - lo), zoom=1.0)
    else:
        ax.set_box_aspect((1, 2, 1), zoom=0.95)


#: an axis drawn shorter than this fraction of the longest one gets no tick labels (its range is in its
#: label instead); up to twice that, two ticks
_SHORT_AXIS = 0.12


def _labels(ax):
    """Axis labels and ticks that do not run into each other: the number of ticks follows the
    length of each axis as drawn (true scale makes the chordwise and vertical ones short); an
    axis too short for two readable ticks has its range written in its label."""
    from matplotlib.ticker import FormatStrFormatter, MaxNLocator, NullFormatter

    box = np.asarray(ax.get_box_aspect(), float)
    frac = box / box.max() if box.max() > 0 else np.ones(3)
    names = ("x, aft (m)", "y, span (m)", "z, up (m)")
    for k, (axis, name, lim, setter) in enumerate(zip((ax.xaxis, ax.yaxis, ax.zaxis), names,
                                                      (ax.get_xlim(), ax.get_ylim(), ax.get_zlim()),
                                                      (ax.set_xlabel, ax.set_ylabel, ax.set_zlabel))):
        if frac[k] < _SHORT_AXIS:
            axis.set_major_locator(MaxNLocator(1))
            axis.set_major_formatter(NullFormatter())
            setter(f"{name.split(' (')[0]}: {lim[0]:.2g} to {lim[1]:.2g} m", labelpad=-6, fontsize=7)
            continue
        n = 2 if frac[k] < 2 * _SHORT_AXIS else (3 if frac[k] < 0.5 else 5)
        axis.set_major_locator(MaxNLocator(n, min_n_ticks=2))
        axis.set_major_formatter(FormatStrFormatter("%.3g"))
        setter(name, labelpad=26 if k == 1 else 4, fontsize=8)
    ax.tick_params(labelsize=7, pad=0)


def _legend(ax, **kwargs):
    """One entry per label, the store last."""
    handles, labels = ax.get_legend_handles_labels()
    uniq = dict(zip(labels, handles))
    if "store" in uniq:
        uniq["store"] = uniq.pop("store")
    ax.legend(uniq.values(), uniq.keys(), loc="upper left", fontsize=kwargs.get("fontsize", 8), frameon=False)


def _span(beam) -> float:
    return float(np.sum(beam.L0))


def _reference_state(beam):
    from flexwing.structure.beam import BeamState

    return BeamState.reference(beam)


# ---- deformed wing -----------------------------------------------------------------------------


def plot_wing(result, *, ax=None, file=None, reference: bool = True, ribbon: bool = True, chords: bool = True,
              scale: float = 1.0, view=(18, -32), true_scale: bool = True, title: str | None = None,
              colours=None, beam=None, case=None, svg: bool = False, figsize=(8.0, 4.8)):
    """The deformed wing of a static result (or of each result of a list: seed Fig. 8), or of
    any beam state (``BeamState``, with ``beam=``; e.g. a step of a time history).

    ``reference`` draws the undeformed wing in grey; ``scale`` magnifies displacements and
    rotations (noted in the title when not 1).  Returns the 3-D Axes.
    """
    check_file(file)
    results = list(result) if isinstance(result, (list, tuple)) else [result]
    if not results:
        raise InputError("result", "nothing to draw")
    results = [_as_result(r, beam, case) for r in results]
    created = ax is None
    fig, ax = axes(ax, figsize=figsize, projection="3d")
    beam = results[0].beam
    case = getattr(results[0], "case", None)
    pts = []
    if reference:
        pts.append(_draw(ax, beam, _reference_state(beam), case=case, colour=_REFERENCE, alpha=0.18,
                         label="reference (undeformed)", store=False, linewidth=1.0, zorder=1))
    if colours is None:
        import matplotlib

        cmap = matplotlib.colormaps["viridis"]
        colours = [_DEFORMED] if len(results) == 1 else [cmap(0.1 + 0.8 * k / (len(results) - 1)) for k in range(len(results))]
    for k, (r, col) in enumerate(zip(results, colours)):
        lab = ("deformed" if np.isnan(r.speed) else f"U = {r.speed:g} m/s") + ("" if r.converged else " (not converged)")
        pts.append(_draw(ax, r.beam, r.state, case=case, colour=col, label=lab, ribbon=ribbon, chords=chords,
                         store=True, scale=scale, alpha=0.45 if len(results) == 1 else 0.3))
    _limits(ax, np.concatenate(pts), true_scale=true_scale, span=_span(beam))
    _labels(ax)
    ax.view_init(*view)
    _legend(ax)
    if title is None:
        name = (case.title if case is not None and case.title else "wing")
        if len(results) == 1:
            r = results[0]
            ux, uy, uz = r.tip_displacement
            at = "" if np.isnan(r.speed) else f": U = {r.speed:g} m/s"
            title = f"{name}{at}\ntip displacement uz = {1e3 * uz:.4g} mm, tip twist = {r.tip_twist_deg:.3g}°"
        else:
            title = f"{name}: static equilibria"
        if scale != 1.0:
            title += f"  (displacements ×{scale:g})"
    ax.set_title(title, fontsize=10)
    finish(fig, file, svg=svg, created=created)
    return ax


def _as_result(r, beam, case):
    """A static result for a bare beam state (speed unknown: NaN)."""
    if hasattr(r, "beam") and hasattr(r, "state"):
        return r
    if not (hasattr(r, "x") and hasattr(r, "p")):
        raise InputError("result", f"cannot draw a {type(r).__name__}: give a static result or a beam state")
    if beam is None:
        raise InputError("beam", "a bare beam state needs its mesh: pass beam=")
    from flexwing.results import StaticResult

    return StaticResult(case=case, beam=beam, state=r, speed=float("nan"), converged=True, iterations=0,
                        residual_norm=float("nan"), load_level=1.0)


# ---- modes -------------------------------------------------------------------------------------


def _modal_beam_state(result, beam=None, case=None):
    """(beam, equilibrium state, case) of a modal result."""
    require(result, ("modes",), "a modal result (modes)")
    eq = getattr(result, "equilibrium", None)
    beam = beam or getattr(result, "beam", None) or (eq.beam if eq is not None else None)
    case = case or (eq.case if eq is not None else None)
    if beam is None and case is not None:
        from flexwing.structure.mesh import build_beam

        beam = build_beam(case)
    if beam is None:
        raise InputError("beam", "modes about the undeformed wing carry no mesh: pass beam= or case=")
    state = eq.state if eq is not None and eq.beam is beam else _reference_state(beam)
    return beam, state, case


def mode_amplitude(beam, shape: np.ndarray, *, fraction: float = 0.15, max_rotation: float = 0.7) -> float:
    """A drawing amplitude for a mode shape: the largest translation ``fraction`` of the span,
    or the largest rotation ``max_rotation`` rad, whichever is smaller."""
    t = np.abs(shape[:, :3]).max()
    r = np.abs(shape[:, 3:]).max()
    a = [fraction * _span(beam) / t] if t > 0 else []
    if r > 0:
        a.append(max_rotation / r)
    return float(min(a)) if a else 0.0


def _moved(state, shape, amplitude):
    return state.updated(amplitude * np.asarray(shape, float))


def _pick(result, mode):
    modes = result.modes
    if isinstance(mode, str):  # "flap 1" / "flap1"
        text = mode.replace("_", " ").strip()
        kind = text.rstrip("0123456789 ").strip()
        order = int(text[len(kind):].strip() or 1)
        for m in modes:
            if m.kind == kind and m.order == order:
                return m
        labels = ", ".join(f"{m.kind} {m.order}" for m in modes)
        raise InputError("mode", f"no mode {mode!r} among the {len(modes)} computed", value=mode,
                         hint=f"a number from 1 to {len(modes)}, or one of: {labels}")
    k = int(mode)
    if not 1 <= k <= len(modes):
        raise InputError("mode", f"mode {k} is not among the {len(modes)} computed (numbered from 1)", value=k)
    return modes[k - 1]


def _mode_title(m, ref) -> str:
    t = f"{mode_label(m.kind, m.order)}: {m.frequency_hz:.4g} Hz"
    if ref:
        seed = ref.get("frequencies_hz", {}).get((m.kind, m.order))
        exp = ref.get("experiment_hz", {}).get((m.kind, m.order))
        bits = ([f"seed {seed:g}"] if seed else []) + ([f"exp. {exp:g}"] if exp else [])
        if bits:
            t += "\n(" + ", ".join(bits) + " Hz)"
    return t


def plot_mode(result, mode=1, *, ax=None, file=None, beam=None, case=None, amplitude: float | None = None,
              both_sides: bool = True, view=(18, -32), true_scale: bool = True, svg: bool = False, figsize=(6, 5)):
    """One mode shape: the equilibrium (grey) and it moved by +/- the scaled mode shape.

    ``mode`` is a number from 1 or a label such as ``"twist 1"``.  Returns the 3-D Axes.
    """
    check_amplitude(amplitude)
    check_file(file)
    beam, state, case = _modal_beam_state(result, beam, case)
    m = _pick(result, mode)
    a = mode_amplitude(beam, m.shape) if amplitude is None else float(amplitude)
    created = ax is None
    fig, ax = axes(ax, figsize=figsize, projection="3d")
    about = "equilibrium" if getattr(result, "equilibrium", None) is not None else "undeformed"
    pts = [_draw(ax, beam, state, case=case, colour=_REFERENCE, alpha=0.2, label=about, store=False, linewidth=1.0)]
    pts.append(_draw(ax, beam, _moved(state, m.shape, a), case=case, colour=_DEFORMED, label="+ mode", alpha=0.45))
    if both_sides:
        pts.append(_draw(ax, beam, _moved(state, m.shape, -a), case=case, colour="tab:orange", label="− mode",
                         alpha=0.25, chords=False, store=False))
    _limits(ax, np.concatenate(pts), true_scale=true_scale, span=_span(beam))
    _labels(ax)
    ax.view_init(*view)
    ax.set_title(_mode_title(m, benchmark(case)), fontsize=9)
    finish(fig, file, svg=svg, created=created)
    return ax


def plot_modes(result, *, modes=None, n: int = 6, file=None, beam=None, case=None, ncols: int = 3,
               view=(18, -32), true_scale: bool = True, svg: bool = False, title: str | None = None):
    """A grid of mode shapes (the first ``n``, or the numbers/labels in ``modes``).  Returns the Figure.

    Titles give each mode's frequency and, for a benchmark wing, the published values (seed
    Table 1 for the Tang & Dowell wing).
    """
    check_file(file)
    beam, state, case = _modal_beam_state(result, beam, case)
    picks = list(modes) if modes is not None else list(range(1, min(n, len(result.modes)) + 1))
    if not picks:
        raise InputError("modes", "no mode to draw")
    ncols = max(1, min(ncols, len(picks)))
    nrows = -(-len(picks) // ncols)
    fig = new_figure(figsize=(4.4 * ncols, 3.1 * nrows + 0.5), layout="constrained")
    for k, mode in enumerate(picks):
        ax = fig.add_subplot(nrows, ncols, k + 1, projection="3d")
        plot_mode(result, mode, ax=ax, beam=beam, case=case, view=view, true_scale=true_scale)
        if k:
            ax.get_legend() and ax.get_legend().remove()
        else:
            ax.legend(loc="upper left", fontsize=7, frameon=False)
    if title is None:
        eq = getattr(result, "equilibrium", None)
        about = "undeformed wing" if eq is None else f"equilibrium at U = {eq.speed:g} m/s"
        name = case.title if case is not None and case.title else "wing"
        title = f"{name}: modes about the {about}"
    fig.suptitle(title, fontsize=11)
    finish(fig, file, svg=svg)
    return fig


def _flutter_shape(result, beam=None, case=None):
    """(beam, equilibrium state at flutter, case, complex nodal shape with max translation 1)."""
    require(result, ("flutter_vector", "flutter_equilibrium", "flutter_speed", "approach"),
            "a flutter result (flutter_sweep)")
    if result.flutter_vector is None:
        raise InputError("result", "no flutter point in this result (no crossing in the speed range)")
    eq = result.flutter_equilibrium
    beam = beam or (eq.beam if eq is not None else None)
    case = case or (eq.case if eq is not None else None)
    if beam is None:
        if case is None:
            raise InputError("beam", "the flutter result carries no mesh (linear approach): pass beam= or case=")
        from flexwing.structure.mesh import build_beam

        beam = build_beam(case)
    state = eq.state if eq is not None else _reference_state(beam)
    vec = np.asarray(result.flutter_vector, complex)
    n_dof = beam.topology.n_dof
    vec = np.concatenate((vec, np.zeros(max(0, n_dof - vec.size), complex)))[:n_dof]
    phi = beam.topology.expand(vec, np.asarray(state.p).real)  # nodal shape, clamps and hinges included
    return beam, state, case, _normalise_complex(phi)


def plot_flutter_mode(result, *, ax=None, file=None, beam=None, case=None, phase_deg: float = 0.0,
                      amplitude: float | None = None, view=(18, -32), svg: bool = False, figsize=(7, 5.5)):
    """The equilibrium at the flutter speed and the flutter eigenvector on it (seed Fig. 10).

    The shape drawn is ``Re(phi e^{i phase})``.  Returns the 3-D Axes.
    """
    check_amplitude(amplitude)
    check_file(file)
    beam, state, case, phi = _flutter_shape(result, beam, case)
    shape = (phi * np.exp(1j * np.deg2rad(phase_deg))).real
    a = mode_amplitude(beam, shape) if amplitude is None else amplitude
    created = ax is None
    fig, ax = axes(ax, figsize=figsize, projection="3d")
    pts = [_draw(ax, beam, _reference_state(beam), colour=_REFERENCE, alpha=0.15, label="reference (undeformed)",
                 store=False, linewidth=1.0)]
    if result.flutter_equilibrium is not None:
        eq = result.flutter_equilibrium
        pts.append(_draw(ax, beam, state, case=case, colour="tab:green", alpha=0.3, label=f"equilibrium at {eq.speed:.4g} m/s"))
    pts.append(_draw(ax, beam, _moved(state, shape, a), case=case, colour=_DEFORMED, alpha=0.45,
                     label=f"flutter mode (phase {phase_deg:g}°)"))
    _limits(ax, np.concatenate(pts), span=_span(beam))
    _labels(ax)
    ax.view_init(*view)
    _legend(ax)
    ax.set_title(f"flutter ({result.approach}): {result.flutter_speed:.4g} m/s, {result.flutter_frequency_hz:.4g} Hz, "
                 f"{result.flutter_mode or ''} branch", fontsize=10)
    finish(fig, file, svg=svg, created=created)
    return ax


def _normalise_complex(phi: np.ndarray) -> np.ndarray:
    """Complex shape scaled so that its largest translation is 1 and real."""
    t = phi[:, :3].reshape(-1)
    k = int(np.argmax(np.abs(t))) if np.any(t) else int(np.argmax(np.abs(phi.reshape(-1))))
    ref = (t if np.any(t) else phi.reshape(-1))[k]
    return phi / ref


# ---- animations --------------------------------------------------------------------------------


def _writer(path: Path, fps: int):
    from matplotlib import animation

    suffix = path.suffix.lower()
    if suffix == ".gif":
        return animation.PillowWriter(fps=fps)
    if suffix == ".mp4":
        if not animation.writers.is_available("ffmpeg"):
            raise InputError(str(path), "writing MP4 needs ffmpeg, which is not installed", hint="write a .gif instead")
        return animation.FFMpegWriter(fps=fps)
    raise InputError(str(path), "an animation is written as .gif (or .mp4 when ffmpeg is installed)")


def animate_states(beam, states, *, file, times=None, case=None, fps: int = 15, scale: float = 1.0,
                   reference: bool = True, title: str | None = None, view=(18, -32), true_scale: bool = True,
                   dpi: int = 90, figsize=(8.0, 4.4)) -> Path:
    """An animation of a sequence of configurations (a time history or a mode cycle).

    ``states`` is a sequence of beam states, or a pair of arrays ``(positions (n_t, n_node, 3),
    rotations (n_t, n_node, 4))`` (nodal rotation quaternions relative to the reference, scalar
    first).  ``times`` (s) labels the frames.  Returns the file written.
    """
    from flexwing.structure.beam import BeamState

    if isinstance(states, tuple) and len(states) == 2 and np.ndim(states[0]) == 3:
        X, P = np.asarray(states[0], float), np.asarray(states[1], float)
        states = [BeamState(x, p) for x, p in zip(X, P)]
    states = list(states)
    if not states:
        raise InputError("states", "no configuration to animate")
    path = Path(file)
    writer = _writer(path, fps)
    fig = new_figure(figsize=figsize)
    ax = fig.add_subplot(1, 1, 1, projection="3d")
    # fixed limits over the whole sequence
    allpts = []
    for s in states[:: max(1, len(states) // 40)] + [states[-1]]:
        allpts.append(np.concatenate((np.asarray(s.x, float).real, _corners(beam, s, scale=scale).reshape(-1, 3))))
    allpts.append(beam.X0)
    allpts = np.concatenate(allpts)
    ref = _reference_state(beam)

    def draw(k):
        ax.cla()
        if reference:
            _draw(ax, beam, ref, colour=_REFERENCE, alpha=0.15, store=False, linewidth=1.0)
        _draw(ax, beam, states[k], case=case, colour=_DEFORMED, alpha=0.45, scale=scale)
        _limits(ax, allpts, true_scale=true_scale, span=_span(beam))
        _labels(ax)
        ax.view_init(*view)
        head = title or (case.title if case is not None and case.title else "wing")
        stamp = f"t = {times[k]:.3f} s" if times is not None else f"frame {k + 1}/{len(states)}"
        ax.set_title(f"{head}\n{stamp}" + (f"  (displacements ×{scale:g})" if scale != 1 else ""), fontsize=9)

    with replacing(path, suffix=path.suffix) as tmp, writer.saving(fig, tmp, dpi):  # format from the suffix
        for k in range(len(states)):
            draw(k)
            writer.grab_frame()
    return path


def animate_mode(result, mode=1, *, file, beam=None, case=None, frames: int = 24, fps: int = 12,
                 amplitude: float | None = None, **options) -> Path:
    """One cycle of a mode shape about its equilibrium, as an animation.  Returns the file."""
    check_amplitude(amplitude)
    beam, state, case = _modal_beam_state(result, beam, case)
    m = _pick(result, mode)
    a = mode_amplitude(beam, m.shape) if amplitude is None else float(amplitude)
    phases = np.linspace(0.0, 2 * np.pi, frames, endpoint=False)
    states = [_moved(state, m.shape, a * np.sin(ph)) for ph in phases]
    title = options.pop("title", None) or _mode_title(m, benchmark(case)).replace("\n", " ")
    return animate_states(beam, states, file=file, case=case, fps=fps, title=title, **options)


def animate_flutter_mode(result, *, file, beam=None, case=None, frames: int = 24, fps: int = 12,
                         amplitude: float | None = None, **options) -> Path:
    """One cycle of the flutter mode, Re(phi e^{i omega t}), about the equilibrium at flutter."""
    check_amplitude(amplitude)
    beam, state, case, phi = _flutter_shape(result, beam, case)
    a = mode_amplitude(beam, phi.real if np.any(phi.real) else phi.imag) if amplitude is None else float(amplitude)
    phases = np.linspace(0.0, 2 * np.pi, frames, endpoint=False)
    states = [_moved(state, (phi * np.exp(1j * ph)).real, a) for ph in phases]
    title = options.pop("title", None) or (f"flutter mode ({result.approach}): {result.flutter_speed:.4g} m/s, "
                                           f"{result.flutter_frequency_hz:.4g} Hz")
    return animate_states(beam, states, file=file, case=case, fps=fps, title=title, **options)


def animate_history(history, *, file, beam=None, case=None, every: int = 1, **options) -> Path:
    """Animation of a time history: any object with ``beam`` (or give ``beam=``), times ``t``
    or ``times`` (s), and either ``states`` or nodal ``positions`` (n_t, n_node, 3) with
    ``rotations`` (n_t, n_node, 4) quaternions.  ``every`` keeps one frame in so many."""
    beam = beam or getattr(history, "beam", None)
    if beam is None:
        raise InputError("beam", "the time history carries no mesh: pass beam=")
    case = case or getattr(history, "case", None)
    times = next((getattr(history, n) for n in ("times", "t", "time") if getattr(history, n, None) is not None), None)
    if getattr(history, "states", None) is not None:
        states = list(history.states)
    else:
        X = next((getattr(history, n) for n in ("positions", "x") if getattr(history, n, None) is not None), None)
        P = next((getattr(history, n) for n in ("rotations", "p", "quaternions") if getattr(history, n, None) is not None), None)
        if X is None or P is None:
            raise InputError("history", "needs states, or positions and rotations (quaternions)")
        from flexwing.structure.beam import BeamState

        states = [BeamState(x, p) for x, p in zip(np.asarray(X), np.asarray(P))]
    sel = slice(None, None, max(1, int(every)))
    t = None if times is None else np.asarray(times)[sel]
    return animate_states(beam, states[sel], file=file, times=t, case=case, **options)
