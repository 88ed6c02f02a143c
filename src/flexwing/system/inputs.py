"""Time-dependent inputs of the residual: the flow (speed ramps, gusts) and a prescribed root pitch.

- **Gusts**: vertical air velocity w_g(s) that travels with the flow: a point at x (global,
  chordwise aft) sees the gust at penetration s = D(t) - D(t_start) - (x - x0), D(t) the
  distance the air has travelled (the integral of the flight speed, ramps included), so
  each strip meets it at its own time.  One-minus-cosine: w = w0/2 (1 - cos(2 pi s / L)) for
  0 <= s <= L (L the whole gust length); sharp-edged: w = w0 for s >= 0; harmonic.
- **Prescribed root pitch**: a rotation theta(t) of the clamps about the spanwise (y) axis through
  the pitch centre (the first clamp), nose-up positive, on top of the case's root angle of attack:
  harmonic, Mexican hat (seed Fig. 5: theta = d_alpha psi((t - t0)/tw),
  psi(tau) = (1 - tau^2) exp(-tau^2/2)), or tabulated from a CSV file (time in s, angle in deg;
  cubic spline).
- **Speed ramps**: the flight speed goes linearly from the run's speed to ``final_speed``
  over ``[start, start + duration]``.

Every function of position is analytic (complex-step safe): branches on real parts only.
"""

from __future__ import annotations

import csv
import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from flexwing.errors import InputError, finite_number, is_number


# ---- gusts -----------------------------------------------------------------------------------
def _check_gust(amplitude: float, start: float = 0.0, x0: float = 0.0, **lengths: float) -> None:
    """A gust's amplitude, start (s) and front station x0 (m) must be finite and its lengths (m)
    finite and > 0."""
    for name, value in lengths.items():
        if not (is_number(value) and value > 0 and math.isfinite(value)):
            raise InputError(f"gust.{name}", f"must be > 0, got {value}", value=value)
    if not (is_number(amplitude) and math.isfinite(amplitude)):
        raise InputError("gust.amplitude", "must be finite", value=amplitude)
    finite_number(start, "gust.start", "s: the time the front passes x0")
    finite_number(x0, "gust.x0", "m: the chordwise station of the front at the start")


@dataclass(frozen=True)
class OneMinusCosineGust:
    """Vertical gust w0/2 (1 - cos(2 pi s/L)), 0 <= s <= L; s the penetration (m)."""

    amplitude: float  # w0, m/s, positive up
    length: float  # L, m (the whole gust; the gradient distance is L/2)
    start: float = 0.0  # s: time at which the gust front passes x = x0
    x0: float = 0.0  # m: global chordwise station of the front at ``start``

    def __post_init__(self):
        _check_gust(self.amplitude, self.start, self.x0, length=self.length)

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
        _check_gust(self.amplitude, self.start, self.x0)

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
        _check_gust(self.amplitude, self.start, self.x0, wavelength=self.wavelength)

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
        if not (is_number(self.duration) and self.duration > 0 and math.isfinite(self.duration)):
            raise InputError("ramp.duration", f"must be > 0 and finite, got {self.duration}", value=self.duration)
        if not (is_number(self.final_speed) and self.final_speed > 0 and math.isfinite(self.final_speed)):
            raise InputError("ramp.final_speed", f"must be > 0 and finite, got {self.final_speed}",
                             value=self.final_speed)
        finite_number(self.start, "ramp.start", "s")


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

    def __post_init__(self):
        finite_number(self.amplitude_deg, "pitch.amplitude_deg", "deg")
        finite_number(self.frequency_hz, "pitch.frequency_hz", "Hz")
        finite_number(self.phase_deg, "pitch.phase_deg", "deg")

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
        finite_number(self.amplitude_deg, "pitch.amplitude_deg", "deg")
        finite_number(self.center, "pitch.center", "s")
        if not (is_number(self.width) and self.width > 0 and math.isfinite(self.width)):
            raise InputError("pitch.width", f"must be > 0 and finite, got {self.width}", value=self.width)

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
    #: the file it was read from, for messages: not part of what the pitch is (its repr, which a
    #: run's fingerprint reads, is the same however the file's path is spelled)
    source: str = field(default="", repr=False, compare=False)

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
