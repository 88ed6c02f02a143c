"""Initial perturbations and time-dependent excitations of a transient run.

- **Perturbations** of the initial state (added to the static aeroelastic equilibrium):
  a velocity or displacement field in the shape of the first flap mode scaled to a given tip
  value, a tip twist in the shape of the first twist mode, or any natural mode with a given
  amplitude (largest nodal translation, m).
- **Gusts**: vertical air velocity w_g(s) that travels with the flow: a point at x (global,
  chordwise aft) sees the gust at penetration s = D(t) - D(t_start) - (x - x0), D(t) the
  distance the air has travelled (the integral of the flight speed, ramps included), so
  each strip meets it at its own time.  One-minus-cosine: w = w0/2 (1 - cos(2 pi s / L)) for
  0 <= s <= L (L the whole gust length); sharp-edged: w = w0 for s >= 0.
- **Prescribed root pitch**: a rotation theta(t) of the clamped root about the spanwise (y) axis,
  nose-up positive, on top of the case's root angle of attack: harmonic, Mexican hat
  (seed Fig. 5: theta = d_alpha psi((t - t0)/tw), psi(tau) = (1 - tau^2) exp(-tau^2/2)), or
  tabulated from a CSV file (time in s, angle in deg; cubic spline).
- **Speed ramps**: the flight speed goes linearly from the run's speed to ``final_speed``
  over ``[start, start + duration]``.

Every function of position is analytic (complex-step safe): branches on real parts only.
"""

from __future__ import annotations

import csv
import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from enum import Enum
from pathlib import Path
from typing import Callable, Sequence

import numpy as np
import scipy.linalg as sla

from flexwing.errors import ConvergenceError, InputError
from flexwing.structure.beam import BeamState
from flexwing.structure.mesh import BeamModel
from flexwing.structure.rotations import matvec, quat_from_rotvec, quat_mul


# ---- perturbations ---------------------------------------------------------------------------
class PerturbationKind(Enum):
    TIP_VELOCITY = "tip-velocity"  # m/s at the tip, first flap mode shape
    TIP_DISPLACEMENT = "tip-displacement"  # m at the tip, first flap mode shape
    TIP_TWIST = "tip-twist-deg"  # deg at the tip, first twist mode shape
    MODE = "mode"  # amplitude (m, largest translation) of natural mode ``mode`` (1-based)


@dataclass(frozen=True)
class Perturbation:
    """An initial perturbation; see :class:`PerturbationKind`.  ``mode`` is 1-based (frequency order)."""

    kind: PerturbationKind
    amplitude: float
    mode: int = 1

    def __post_init__(self):
        if not isinstance(self.kind, PerturbationKind):
            object.__setattr__(self, "kind", parse_kind(self.kind))
        if not math.isfinite(self.amplitude):
            raise InputError("perturbation", f"amplitude must be finite, got {self.amplitude}")
        if self.mode < 1:
            raise InputError("perturbation", f"mode numbers start at 1, got {self.mode}")

    @staticmethod
    def parse(text: str) -> "Perturbation":
        """``tip-velocity=0.1``, ``tip-displacement=0.01``, ``tip-twist-deg=0.5``, ``mode=2:0.005``."""
        key, sep, value = text.partition("=")
        if not sep:
            raise InputError("--perturb", f"cannot read {text!r}", value=text,
                             hint="write KIND=VALUE, KIND one of " + ", ".join(k.value for k in PerturbationKind))
        kind = parse_kind(key.strip(), "--perturb")
        mode = 1
        try:
            if kind is PerturbationKind.MODE:
                m, _, a = value.partition(":")
                if not a:
                    raise ValueError
                mode, amp = int(m), float(a)
            else:
                amp = float(value)
        except ValueError:
            hint = "mode=INDEX:AMPLITUDE, e.g. mode=2:0.005" if kind is PerturbationKind.MODE else "a number"
            raise InputError("--perturb", f"cannot read the value in {text!r}", value=text, hint=hint) from None
        return Perturbation(kind, amp, mode)


def parse_kind(text, key: str = "perturbation") -> PerturbationKind:
    for k in PerturbationKind:
        if text == k.value or text == k.name or text == k:
            return k
    raise InputError(key, f"unknown perturbation {text!r}", value=text,
                     hint="one of " + ", ".join(k.value for k in PerturbationKind))


# ---- gusts -----------------------------------------------------------------------------------
def _check_gust(amplitude: float, **lengths: float) -> None:
    """A gust's amplitude must be finite and its lengths (m) finite and > 0."""
    for name, value in lengths.items():
        if not (value > 0 and math.isfinite(value)):
            raise InputError(f"gust.{name}", f"must be > 0, got {value}", value=value)
    if not math.isfinite(amplitude):
        raise InputError("gust.amplitude", "must be finite", value=amplitude)


@dataclass(frozen=True)
class OneMinusCosineGust:
    """Vertical gust w0/2 (1 - cos(2 pi s/L)), 0 <= s <= L; s the penetration (m)."""

    amplitude: float  # w0, m/s, positive up
    length: float  # L, m (the whole gust; the gradient distance is L/2)
    start: float = 0.0  # s: time at which the gust front passes x = x0
    x0: float = 0.0  # m: global chordwise station of the front at ``start``

    def __post_init__(self):
        _check_gust(self.amplitude, length=self.length)

    def vertical(self, s):
        s = np.asarray(s)
        inside = (s.real >= 0.0) & (s.real <= self.length)
        w = 0.5 * self.amplitude * (1.0 - np.cos(2.0 * np.pi * s / self.length))
        return np.where(inside, w, 0.0 * s)

    def active(self, s_max: float, s_min: float) -> bool:
        return s_max >= 0.0 and s_min <= self.length


@dataclass(frozen=True)
class SharpEdgedGust:
    """Vertical step gust w0 for s >= 0."""

    amplitude: float
    start: float = 0.0
    x0: float = 0.0

    def __post_init__(self):
        _check_gust(self.amplitude)

    def vertical(self, s):
        s = np.asarray(s)
        return np.where(s.real >= 0.0, self.amplitude + 0.0 * s, 0.0 * s)

    def active(self, s_max: float, s_min: float) -> bool:
        return s_max >= 0.0


@dataclass(frozen=True)
class HarmonicGust:
    """Vertical sine gust w0 sin(2 pi s / wavelength) for s >= 0 (it starts at its front); met at
    the airspeed U, its frequency is U / wavelength."""

    amplitude: float
    wavelength: float  # m
    start: float = 0.0
    x0: float = 0.0

    def __post_init__(self):
        _check_gust(self.amplitude, wavelength=self.wavelength)

    def vertical(self, s):
        s = np.asarray(s)
        return np.where(s.real >= 0.0, self.amplitude * np.sin(2.0 * np.pi * s / self.wavelength), 0.0 * s)

    def active(self, s_max: float, s_min: float) -> bool:
        return s_max >= 0.0


Gust = OneMinusCosineGust | SharpEdgedGust | HarmonicGust


@dataclass(frozen=True)
class SpeedRamp:
    """Flight speed from the run's speed to ``final_speed``, linearly over [start, start + duration]."""

    final_speed: float
    duration: float
    start: float = 0.0

    def __post_init__(self):
        if not self.duration > 0:
            raise InputError("ramp.duration", f"must be > 0, got {self.duration}", value=self.duration)
        if not self.final_speed > 0:
            raise InputError("ramp.final_speed", f"must be > 0, got {self.final_speed}", value=self.final_speed)


# ---- root pitch ------------------------------------------------------------------------------
class RootPitch(ABC):
    """A prescribed pitch history theta(t) (rad) of the clamped root, with its derivatives."""

    @abstractmethod
    def angle(self, t: float) -> float:
        """theta (rad)."""

    @abstractmethod
    def rate(self, t: float) -> float:
        """d theta / dt (rad/s)."""

    @abstractmethod
    def acceleration(self, t: float) -> float:
        """d^2 theta / dt^2 (rad/s^2)."""


@dataclass(frozen=True)
class HarmonicPitch(RootPitch):
    """theta = A sin(2 pi f t + phase)."""

    amplitude_deg: float
    frequency_hz: float
    phase_deg: float = 0.0

    def _w(self):
        return 2 * math.pi * self.frequency_hz, math.radians(self.amplitude_deg), math.radians(self.phase_deg)

    def angle(self, t):
        w, A, ph = self._w()
        return A * math.sin(w * t + ph)

    def rate(self, t):
        w, A, ph = self._w()
        return A * w * math.cos(w * t + ph)

    def acceleration(self, t):
        w, A, ph = self._w()
        return -A * w * w * math.sin(w * t + ph)


@dataclass(frozen=True)
class MexicanHatPitch(RootPitch):
    """theta = d_alpha psi((t - t0)/tw), psi(tau) = (1 - tau^2) exp(-tau^2/2) (seed Fig. 5)."""

    amplitude_deg: float = 4.0
    center: float = 100.0  # t0, s
    width: float = 15.0  # tw, s

    def __post_init__(self):
        if not self.width > 0:
            raise InputError("pitch.width", f"must be > 0, got {self.width}", value=self.width)

    def _tau(self, t):
        return (t - self.center) / self.width, math.radians(self.amplitude_deg)

    def angle(self, t):
        s, A = self._tau(t)
        return A * (1 - s * s) * math.exp(-0.5 * s * s)

    def rate(self, t):
        s, A = self._tau(t)
        return A * (s**3 - 3 * s) * math.exp(-0.5 * s * s) / self.width

    def acceleration(self, t):
        s, A = self._tau(t)
        return A * (-(s**4) + 6 * s * s - 3) * math.exp(-0.5 * s * s) / self.width**2


@dataclass(frozen=True)
class TabulatedPitch(RootPitch):
    """theta(t) through the points (time s, angle deg) by a cubic spline (constant outside)."""

    time: tuple[float, ...]
    angle_deg: tuple[float, ...]
    source: str = ""

    def __post_init__(self):
        t = np.asarray(self.time, float)
        a = np.asarray(self.angle_deg, float)
        where = self.source or "pitch table"
        if t.ndim != 1 or t.size < 2 or t.shape != a.shape:
            raise InputError(where, "need at least two (time, angle) rows")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(a))):
            raise InputError(where, "non-finite value in the table")
        if np.any(np.diff(t) <= 0):
            raise InputError(where, "times must increase strictly")
        from scipy.interpolate import CubicSpline

        object.__setattr__(self, "_spline", CubicSpline(t, np.radians(a), bc_type="natural"))

    @staticmethod
    def from_csv(path) -> "TabulatedPitch":
        p = Path(path)
        if not p.exists():
            raise InputError("--pitch", f"no pitch file {str(p)!r}", value=str(p))
        rows = []
        with p.open(newline="") as fh:
            for k, row in enumerate(csv.reader(fh), start=1):
                cells = [c.strip() for c in row if c.strip()]
                if not cells or cells[0].startswith("#"):
                    continue
                try:
                    rows.append((float(cells[0]), float(cells[1])))
                except (ValueError, IndexError):
                    if rows:  # a header is allowed only before the data
                        raise InputError(f"{p}:{k}", f"cannot read a (time, angle_deg) row from {row!r}") from None
        if not rows:
            raise InputError(str(p), "no (time, angle_deg) rows found")
        t, a = zip(*rows)
        return TabulatedPitch(tuple(t), tuple(a), source=str(p))

    def _eval(self, t, nu):
        t0, t1 = self.time[0], self.time[-1]
        if t <= t0 or t >= t1:
            return float(self._spline(min(max(t, t0), t1))) if nu == 0 else 0.0
        return float(self._spline(t, nu))

    def angle(self, t):
        return self._eval(t, 0)

    def rate(self, t):
        return self._eval(t, 1)

    def acceleration(self, t):
        return self._eval(t, 2)


# ---- the air seen by the wing ----------------------------------------------------------------
class Flow:
    """Free-stream speed history and gusts: the air-velocity increment field at a time.

    ``increment(t)`` returns None (no increment) or a function of the strips' 3/4-chord
    positions (n, 3) giving the air velocity to add to the free stream ``U0 e_x``.
    """

    def __init__(self, speed: float, gusts: Sequence = (), ramp: SpeedRamp | None = None):
        self.U0 = float(speed)
        self.gusts = tuple(gusts)
        self.ramp = ramp

    def speed(self, t: float) -> float:
        r = self.ramp
        if r is None or t <= r.start:
            return self.U0
        u = min((t - r.start) / r.duration, 1.0)
        return self.U0 + u * (r.final_speed - self.U0)

    def distance(self, t: float) -> float:
        """Integral of the speed from 0 to t (m)."""
        r = self.ramp
        if r is None or t <= r.start:
            return self.U0 * t
        d = self.U0 * r.start
        tau = min(t - r.start, r.duration)
        d += self.U0 * tau + 0.5 * (r.final_speed - self.U0) * tau * tau / r.duration
        if t > r.start + r.duration:
            d += r.final_speed * (t - r.start - r.duration)
        return d

    def increment(self, t: float) -> Callable | None:
        dU = self.speed(t) - self.U0
        active = []
        for g in self.gusts:
            if t < g.start:
                continue
            front = g.x0 + self.distance(t) - self.distance(g.start)
            active.append((g, front))
        if dU == 0.0 and not active:
            return None

        def air(pos):
            out = np.zeros(pos.shape, dtype=np.result_type(pos, float))
            if dU:
                out[..., 0] += dU
            for g, front in active:
                out[..., 2] += g.vertical(front - pos[..., 0])
            return out

        return air


# ---- applying perturbations to a state ----------------------------------------------------------
def strain_consistent(beam: BeamModel, state: BeamState, delta: np.ndarray) -> BeamState:
    """``state`` moved by a small nodal perturbation ``delta`` (n_node, 6) = [dx, spin].

    Rotations turn by exp(spin); positions are rebuilt from the root with the element strains
    changed only to first order in ``delta``.  ``state.updated(delta)`` would add O(|spin|^2)
    stretch and shear, which the nearly rigid axial and shear springs turn into large forces
    (an eigenvector of amplitude 1e-4 rad then starts with axial accelerations of 1e4 m/s^2).
    """
    from flexwing.numerics import H
    from flexwing.structure.beam import E2, kinematics

    delta = np.asarray(delta, float)
    G = kinematics(beam, state).Gamma + kinematics(beam, state.perturbed(1j * H * delta)).Gamma.imag / H
    p = quat_mul(quat_from_rotvec(delta[:, 3:]), state.p)
    p /= np.linalg.norm(p, axis=1)[:, None]
    Lm = kinematics(beam, BeamState(state.x, p)).Lambda_m
    x = np.empty_like(state.x)
    x[0] = state.x[0] + delta[0, :3]
    x[1:] = x[0] + np.cumsum(beam.L0[:, None] * matvec(Lm, G + E2), axis=0)
    return BeamState(x, p)


def natural_modes(beam, state, K, M, n=12):
    """Lowest natural modes of (K, M): (frequencies Hz, shapes (n_node, 6), kinds).  Each shape is
    scaled so that its largest generalised displacement, max(|translation|, span x |rotation|),
    is 1 (a twist mode has next to no translation)."""
    from flexwing.analysis.modal import label_modes

    span = float(np.ptp(beam.X0, axis=0).max()) or 1.0

    n = min(n, K.shape[0])
    w2, V = sla.eigh(0.5 * (K + K.T), M, subset_by_index=[0, n - 1])
    shapes = []
    for j in range(V.shape[1]):
        phi = np.zeros((beam.n_node, 6))
        phi[1:] = V[:, j].reshape(-1, 6)
        scale = max(np.abs(phi[:, :3]).max(), span * np.abs(phi[:, 3:]).max())
        shapes.append(phi / scale)
    kinds, _, _ = label_modes(None, shapes, beam, state)
    return np.sqrt(np.maximum(w2, 0)) / (2 * np.pi), shapes, kinds


def held_start(case, beam, state, F, lam, aero_loads, gravity, preload=None):
    """The static equilibrium under the run's loads plus the dead load lam F (n_node, 6), and
    ``preload`` (a dead load, n_node x 6) if given."""
    from flexwing.analysis.newton import _Problem, solve_with_load_stepping
    from flexwing.analysis.system import StructuralSystem

    dead = lam * F if preload is None else lam * F + preload

    def extra(s):
        return dead if aero_loads is None else aero_loads(s) + dead

    system = StructuralSystem(case, beam=beam, extra_loads=extra, gravity=gravity)
    problem = _Problem(system.residual, system.jacobian, system.update, system.increment_norm)
    out, rep = solve_with_load_stepping(problem, state, case.solver, start=1.0)
    if not rep.converged:
        out, rep = solve_with_load_stepping(problem, state, case.solver)
    if not rep.converged:
        raise InputError("perturbation", f"the wing cannot be held at this perturbation ({rep.message})",
                         hint="give a smaller amplitude")
    return BeamState(np.array(out.x, float), np.array(out.p, float))


def apply_perturbations(perturbations, beam, state, K, M, *, about, case, aero_loads, gravity,
                        hold_current: bool = False):
    """(state displaced by the perturbations, their velocity field); modes of (K, M) at ``about``.

    A velocity perturbation is the mode shape times the amplitude.  A displacement perturbation
    is a held start: the static equilibrium under the run's loads plus a dead load in the shape
    of the mode's inertia forces (M phi), scaled so that the measured quantity (tip flap
    displacement, tip twist, largest nodal translation) equals the amplitude; the run releases
    it.  (Adding a finite mode shape to the positions directly would strain the nearly rigid
    axial and shear springs and start the stiff modes.)  With ``hold_current`` (a start that is
    not an equilibrium, e.g. the final state of a moving run) the dead load also holds ``state``
    itself, so the displacement is added to the current configuration rather than to the
    static equilibrium.
    """
    from flexwing.structure.beam import section_twist

    if not perturbations:
        return state, np.zeros((beam.n_node, 6))
    preload = None
    if hold_current and any(pt.kind is not PerturbationKind.TIP_VELOCITY and pt.amplitude != 0.0
                            for pt in perturbations):
        from flexwing.analysis.system import StructuralSystem

        system = StructuralSystem(case, beam=beam, extra_loads=aero_loads, gravity=gravity)
        preload = system.expand(system.residual(state)[0])  # the load that holds ``state`` at rest
    freqs, shapes, kinds = natural_modes(beam, about, K, M)
    vel = np.zeros((beam.n_node, 6))

    def first(kind):
        for j, k in enumerate(kinds):
            if k == kind:
                return j
        raise InputError("perturbation", f"no {kind} mode among the {len(shapes)} lowest modes")

    for pt in perturbations:
        if pt.amplitude == 0.0:
            continue
        if pt.kind is PerturbationKind.TIP_VELOCITY:
            phi = shapes[first("flap")]
            vel += pt.amplitude * phi / phi[-1, 2]
            continue
        x0, tw0 = state.x, section_twist(beam, state)
        if pt.kind is PerturbationKind.TIP_DISPLACEMENT:
            j, target = first("flap"), pt.amplitude
            measure = lambda s: s.x[-1, 2] - x0[-1, 2]  # noqa: E731
        elif pt.kind is PerturbationKind.TIP_TWIST:
            j, target = first("twist"), math.radians(pt.amplitude)
            measure = lambda s: section_twist(beam, s) - tw0  # noqa: E731
        else:
            if pt.mode > len(shapes):
                raise InputError("perturbation", f"mode {pt.mode} is beyond the {len(shapes)} computed")
            j, target = pt.mode - 1, abs(pt.amplitude)
            span = case.wing.span

            def measure(s, x0=x0, p0=state.p):
                from flexwing.structure.rotations import quat_conj, rotvec_from_quat

                rot = rotvec_from_quat(quat_mul(s.p, quat_conj(p0)))
                return float(max(np.linalg.norm(s.x - x0, axis=1).max(), span * np.linalg.norm(rot, axis=1).max()))
        phi = shapes[j]
        F = np.zeros((beam.n_node, 6))
        F[1:] = (M @ phi[1:].reshape(-1)).reshape(-1, 6) * (2 * np.pi * freqs[j]) ** 2
        lin = measure(state.updated(1e-6 * phi)) / 1e-6  # response per unit load factor (linear)
        lam = target / lin
        held = state
        for _ in range(8):  # secant-free rescaling: the response is close to linear in lam
            held = held_start(case, beam, held, F, lam, aero_loads, gravity, preload)
            m = measure(held)
            if abs(m - target) <= 1e-6 * abs(target):
                break
            lam = lam * target / m if m != 0.0 else 2.0 * lam
        if not abs(m - target) <= 1e-3 * abs(target):
            raise ConvergenceError(f"perturbation {pt.kind.value}={pt.amplitude:g} not reached: the held start "
                                   f"gives {m:.6g} (target {target:.6g}) after 8 load rescalings; give a smaller "
                                   "amplitude")
        state = held
    return state, vel
