"""Two-dimensional section runs: a rigid airfoil with a prescribed pitch/plunge motion.

Kinematics (seed Eq. 6, small angles): pitch theta(t) about the axis at chord fraction
``pivot``, plunge h(t) positive downward at that axis::

    alpha_34 = theta + (h_dot + d_34 theta_dot) / U,   d_34 = (0.75 - pivot) c,   c = 2 b
    theta_geo = theta

Two ways to integrate the model states:

``method="filter"`` (default): for a prescribed motion the Risø model is a cascade of linear
first-order filters with static nonlinearities between them (x1, x2 from alpha_34; x3 from
CL_p(alpha_E); x4 from f_st(alpha_F(x3))).  Each filter is advanced by its exact discretisation
for an input varying linearly over a step (first-order hold)::

    x_{n+1} = E x_n + g [(1 - beta) u_{n+1} + (beta - E) u_n],  E = exp(-dt/tau),
    beta = (1 - E) tau / dt

which is exact for the x1, x2 filters and second-order accurate for x3, x4; the whole history
is computed vectorised in time (``scipy.signal.lfilter``).

``method="kernel"``: the model's own ``state_derivative`` integrated by an adaptive Runge-Kutta
method (the per-step kernel the wing uses), for cross-checks.

Times are in seconds; with the default speed U = b / (1 s), T_u = b/U = 1 s as in the seed, so
the seed's times (tw = 15 s, t0 = 100 s) and non-dimensional times coincide.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.signal import lfilter

from flexwing.aero.models import AeroModel, Wagner, RisoDynamicStall, StripInput, make_model
from flexwing.aero.polar import builtin_names, load_polar
from flexwing.errors import InputError, is_number
from flexwing.results.section import SectionResult


# ---------------------------------------------------------------------------------------------
# prescribed motions: evaluate(t, T_u) -> (theta, theta_dot, h_dot / U), radians and rad/s
# ---------------------------------------------------------------------------------------------
def _finite(key: str, value, what: str = "") -> None:
    """``value`` must be a finite real number (``what`` says what it is, for the message)."""
    if not (is_number(value) and math.isfinite(value)):
        raise InputError(key, f"{what + ' ' if what else ''}must be a finite number, got {value!r}", value=value)


def _end_time(value) -> None:
    """An explicit end time ``t_end`` (s): None (the motion's default) or finite and > 0."""
    if value is not None and not (is_number(value) and math.isfinite(value) and value > 0):
        raise InputError("t_end", f"the end time must be a finite number of seconds > 0 (or None for the "
                         f"default), got {value!r}", value=value)


@dataclass(frozen=True)
class HarmonicPitch:
    """theta = mean + amplitude sin(omega t), reduced frequency k = omega b / U."""

    mean_deg: float
    amplitude_deg: float
    k: float
    cycles: int = 6

    def __post_init__(self):
        _finite("mean_deg", self.mean_deg, "the mean angle (deg)")
        _finite("amplitude_deg", self.amplitude_deg, "the amplitude (deg)")
        if not (is_number(self.k) and math.isfinite(self.k) and self.k > 0):
            raise InputError("k", f"the reduced frequency must be a finite number > 0, got {self.k!r}", value=self.k)
        if not (is_number(self.cycles) and math.isfinite(self.cycles) and float(self.cycles).is_integer()):
            raise InputError("cycles", f"a whole number of cycles, got {self.cycles!r}", value=self.cycles)
        if int(self.cycles) < 1:
            raise InputError("cycles", "at least one cycle", value=self.cycles)

    def omega(self, T_u):
        return self.k / T_u

    def period(self, T_u):
        return 2.0 * math.pi / self.omega(T_u)

    def duration(self, T_u):
        return int(self.cycles) * self.period(T_u)

    def evaluate(self, t, T_u):
        w = self.omega(T_u)
        amp = math.radians(self.amplitude_deg)
        theta = math.radians(self.mean_deg) + amp * np.sin(w * t)
        return theta, amp * w * np.cos(w * t), np.zeros_like(theta)

    def initial(self, T_u):
        return self.evaluate(np.zeros(1), T_u)


@dataclass(frozen=True)
class HarmonicPlunge(HarmonicPitch):
    """Plunge at fixed pitch ``mean_deg`` whose downwash h_dot/U = amplitude sin(omega t)."""

    def evaluate(self, t, T_u):
        w = self.omega(T_u)
        theta = np.full(np.shape(t), math.radians(self.mean_deg))
        return theta, np.zeros_like(theta), math.radians(self.amplitude_deg) * np.sin(w * t)


@dataclass(frozen=True)
class MexicanHat:
    """The seed's Fig. 5 input: theta = mean + amplitude psi((t - t0)/tw), psi = (1 - s^2) e^(-s^2/2)."""

    mean_deg: float
    amplitude_deg: float
    tw: float = 15.0
    t0: float = 100.0
    t_end: float | None = None

    def __post_init__(self):
        _finite("mean_deg", self.mean_deg, "the mean angle (deg)")
        _finite("amplitude_deg", self.amplitude_deg, "the amplitude (deg)")
        if not (is_number(self.tw) and math.isfinite(self.tw) and self.tw > 0):
            raise InputError("tw", f"the width tw must be a finite number > 0 (s), got {self.tw!r}", value=self.tw)
        _finite("t0", self.t0, "the centre t0 (s)")
        _end_time(self.t_end)

    period = None

    def duration(self, T_u):
        return self.t_end if self.t_end is not None else 2.0 * self.t0

    def evaluate(self, t, T_u):
        s = (np.asarray(t, dtype=float) - self.t0) / self.tw
        g = np.exp(-0.5 * s * s)
        amp = math.radians(self.amplitude_deg)
        theta = math.radians(self.mean_deg) + amp * (1.0 - s * s) * g
        theta_dot = amp * (s ** 3 - 3.0 * s) * g / self.tw
        return theta, theta_dot, np.zeros_like(theta)

    def initial(self, T_u):
        return self.evaluate(np.zeros(1), T_u)


@dataclass(frozen=True)
class StepPitch:
    """theta jumps from ``initial_deg`` (steady before t = 0) to ``final_deg`` at t = 0."""

    initial_deg: float
    final_deg: float
    t_end: float | None = None  # default 60 T_u

    period = None

    def __post_init__(self):
        _finite("initial_deg", self.initial_deg, "the initial angle (deg)")
        _finite("final_deg", self.final_deg, "the final angle (deg)")
        _end_time(self.t_end)

    def duration(self, T_u):
        return self.t_end if self.t_end is not None else 60.0 * T_u

    def evaluate(self, t, T_u):
        theta = np.full(np.shape(t), math.radians(self.final_deg))
        return theta, np.zeros_like(theta), np.zeros_like(theta)

    def initial(self, T_u):
        theta = np.full(1, math.radians(self.initial_deg))
        return theta, np.zeros(1), np.zeros(1)


@dataclass(frozen=True)
class RampPitch:
    """theta rises linearly from ``initial_deg`` to ``final_deg`` over ``duration_s`` from ``t_start``."""

    initial_deg: float
    final_deg: float
    duration_s: float
    t_start: float = 0.0
    t_end: float | None = None  # default: ramp end + 60 T_u

    period = None

    def __post_init__(self):
        _finite("initial_deg", self.initial_deg, "the initial angle (deg)")
        _finite("final_deg", self.final_deg, "the final angle (deg)")
        if not (is_number(self.duration_s) and math.isfinite(self.duration_s) and self.duration_s > 0):
            raise InputError("duration", f"the ramp duration must be a finite number > 0 (s), got {self.duration_s!r}",
                             value=self.duration_s)
        _finite("t_start", self.t_start, "the ramp's start (s)")
        _end_time(self.t_end)

    def duration(self, T_u):
        return self.t_end if self.t_end is not None else self.t_start + self.duration_s + 60.0 * T_u

    def evaluate(self, t, T_u):
        t = np.asarray(t, dtype=float)
        a0, a1 = math.radians(self.initial_deg), math.radians(self.final_deg)
        s = np.clip((t - self.t_start) / self.duration_s, 0.0, 1.0)
        on = (t >= self.t_start) & (t < self.t_start + self.duration_s)
        return a0 + (a1 - a0) * s, np.where(on, (a1 - a0) / self.duration_s, 0.0), np.zeros_like(t)

    def initial(self, T_u):
        return self.evaluate(np.zeros(1) + min(0.0, self.t_start - 1.0), T_u)


#: the largest pitch angle of a series, deg (the harmonic and other motions' |mean| + |amplitude|
#: are held to the same on the command line)
MAX_SERIES_DEG = 180.0


@dataclass(frozen=True)
class PitchSeries:
    """A pitch time series (t in s, alpha in deg), interpolated by monotone cubic (PCHIP)."""

    t: tuple
    alpha_deg: tuple
    source: str = ""

    period = None

    def __post_init__(self):
        t = np.asarray(self.t, dtype=float)
        key = self.source or "series"
        if t.size < 2:
            raise InputError(key, f"a pitch series needs at least two times, got {t.size}", value=t.size)
        if np.any(np.diff(t) <= 0) or not np.all(np.isfinite(t)):
            raise InputError(key, "times must be finite and increase strictly")
        if len(self.alpha_deg) != t.size:
            raise InputError(key, "t and alpha_deg differ in length")
        alpha = np.asarray(self.alpha_deg, dtype=float)
        bad = np.nonzero(~(np.abs(alpha) <= MAX_SERIES_DEG))[0]
        if bad.size:
            i = int(bad[0])
            raise InputError(key, f"alpha_deg = {alpha[i]:g} at t = {t[i]:g} s (value {i + 1}): the pitch angle "
                             f"must be finite, between -{MAX_SERIES_DEG:g} and {MAX_SERIES_DEG:g} deg",
                             value=alpha[i])

    @classmethod
    def from_csv(cls, path) -> "PitchSeries":
        from flexwing.aero.polar_io import read_columns

        cf = read_columns(path)
        tkey = next((n for n in cf.names if n in ("t", "time", "ts", "times")), None)
        akey = next((n for n in cf.names if n in ("alphadeg", "alpha", "thetadeg", "theta", "pitchdeg")), None)
        if tkey is None or akey is None:
            raise InputError(f"{cf.path}:{cf.header_line}", "need columns 't' (s) and 'alpha_deg'",
                             value=", ".join(cf.names))
        t, alpha = cf.columns[tkey], cf.columns[akey]
        if t.size < 2:
            last = cf.lines[-1] if len(cf.lines) else cf.header_line
            raise InputError(f"{cf.path}:{last}", f"{t.size} data row{'' if t.size == 1 else 's'}: a pitch series "
                             "needs at least two rows (t, alpha_deg)", value=t.size)
        bad = np.nonzero(np.diff(t) <= 0)[0]
        if bad.size:
            raise InputError(f"{cf.path}:{cf.lines[bad[0] + 1]}", "time must increase strictly", value=t[bad[0] + 1])
        bad = np.nonzero(np.abs(alpha) > MAX_SERIES_DEG)[0]
        if bad.size:
            i = int(bad[0])
            label = cf.labels[cf.names.index(akey)] if cf.labels else akey
            raise InputError(f"{cf.path}:{cf.lines[i]}", f"{label} = {alpha[i]:g} at t = {t[i]:g} s: the pitch angle "
                             f"must lie between -{MAX_SERIES_DEG:g} and {MAX_SERIES_DEG:g} deg", value=alpha[i])
        return cls(tuple(t), tuple(alpha), cf.path)

    def _spline(self):
        from scipy.interpolate import PchipInterpolator

        return PchipInterpolator(np.asarray(self.t), np.radians(np.asarray(self.alpha_deg)))

    def duration(self, T_u):
        return float(self.t[-1] - self.t[0])

    def evaluate(self, t, T_u):
        sp = self._spline()
        tt = np.clip(np.asarray(t, dtype=float) + self.t[0], self.t[0], self.t[-1])
        return sp(tt), sp.derivative()(tt), np.zeros_like(tt)

    def initial(self, T_u):
        return self.evaluate(np.zeros(1), T_u)


def loop_area(result: SectionResult, coefficient: str = "cl") -> float:
    """Signed area of the loop C(alpha) over the last cycle (rad): > 0 counter-clockwise."""
    r = result.last_cycle()
    x, y = np.radians(r.alpha_deg), getattr(r, coefficient)
    return 0.5 * float(np.sum(x[:-1] * y[1:] - x[1:] * y[:-1]) + (x[-1] * y[0] - x[0] * y[-1]))


# ---------------------------------------------------------------------------------------------
# driver
# ---------------------------------------------------------------------------------------------
def first_order_hold(u, gain, tau, dt, x0):
    """Exact discrete response of dx/dt = (gain u - x)/tau to u linear between samples."""
    E = math.exp(-dt / tau)
    beta = (1.0 - E) * tau / dt
    b0, b1 = gain * (1.0 - beta), gain * (beta - E)
    u = np.asarray(u, dtype=float)
    y, _ = lfilter([b0, b1], [1.0, -E], u, zi=[x0 - b0 * u[0]])
    return y


def _inputs(motion, t, T_u, U, b, pivot):
    theta, theta_dot, plunge = motion.evaluate(t, T_u)
    d34 = (0.75 - pivot) * 2.0 * b
    alpha_34 = theta + plunge + d34 * theta_dot / U
    n = np.size(t)
    return StripInput(U=np.full(n, U), b=np.full(n, b), alpha_34=np.asarray(alpha_34, dtype=float),
                      theta_dot=np.asarray(theta_dot, dtype=float), theta_geo=np.asarray(theta, dtype=float)), theta


def _initial_input(motion, T_u, U, b, pivot):
    theta, theta_dot, plunge = motion.initial(T_u)
    d34 = (0.75 - pivot) * 2.0 * b
    return StripInput(U=np.full(1, U), b=np.full(1, b), alpha_34=theta + plunge + d34 * theta_dot / U,
                      theta_dot=theta_dot, theta_geo=theta)


def _filter_states(model: AeroModel, inp: StripInput, x0, dt, T_u):
    c = model.constants
    a34 = inp.alpha_34
    x = np.empty((a34.size, model.n_states))
    x[:, 0] = first_order_hold(a34, c.A1, T_u / c.b1, dt, x0[0])
    x[:, 1] = first_order_hold(a34, c.A2, T_u / c.b2, dt, x0[1])
    if model.n_states == 2:
        return x
    p = model.polar
    aE = a34 * (1.0 - c.A1 - c.A2) + x[:, 0] + x[:, 1]
    CL_p = p.CLa * (aE - p.alpha0) + math.pi * T_u * inp.theta_dot
    x[:, 2] = first_order_hold(CL_p, 1.0, c.tau_p * T_u, dt, x0[2])
    x[:, 3] = first_order_hold(p.f_st(x[:, 2] / p.CLa + p.alpha0), 1.0, c.tau_f * T_u, dt, x0[3])
    return x


def _kernel_states(model: AeroModel, motion, t, x0, T_u, U, b, pivot, rtol):
    from scipy.integrate import solve_ivp

    def rhs(tt, xx):
        inp, _ = _inputs(motion, np.array([tt]), T_u, U, b, pivot)
        return model.state_derivative(xx[None, :], inp)[0]

    sol = solve_ivp(rhs, (t[0], t[-1]), x0, method="DOP853", t_eval=t, rtol=rtol, atol=rtol * 1e-2,
                    max_step=0.25 * T_u)
    if not sol.success:  # pragma: no cover - prescribed smooth inputs
        raise RuntimeError(sol.message)
    return sol.y.T


#: samples of one run at most (as the command line's time-marching runs)
MAX_SAMPLES = 10_000_000


def run_section(airfoil, motion, *, model: str = "riso", constants: dict | None = None,
                pivot: float = 0.25, half_chord: float = 0.5, speed: float | None = None,
                steps_per_cycle: int = 360, dt: float | None = None, method: str = "filter",
                rtol: float = 1e-9) -> SectionResult:
    """Run a section with a prescribed motion and return its :class:`SectionResult`.

    ``airfoil``: built-in name, polar path or :class:`~flexwing.aero.polar.Polar`; ``motion``: one
    of :class:`HarmonicPitch`, :class:`HarmonicPlunge`, :class:`MexicanHat`, :class:`StepPitch`,
    :class:`RampPitch`, :class:`PitchSeries`; ``pivot``: chord fraction of the pitch axis;
    ``speed``: default b / (1 s) so that T_u = 1 s; ``steps_per_cycle`` (periodic motions) or
    ``dt`` (s) set the time step (default T_u / 20 for non-periodic motions)."""
    if not all(callable(getattr(motion, name, None)) for name in ("evaluate", "duration", "initial")):
        raise InputError("motion", f"not a prescribed motion: {motion!r}", value=motion,
                         hint="HarmonicPitch, HarmonicPlunge, MexicanHat, StepPitch, RampPitch or PitchSeries")
    if not (is_number(half_chord) and math.isfinite(half_chord) and half_chord > 0):
        raise InputError("half_chord", f"must be a finite number > 0 (m), got {half_chord!r}", value=half_chord)
    if speed is not None and not (is_number(speed) and math.isfinite(speed) and speed > 0):
        raise InputError("speed", f"must be a finite number > 0 (m/s), got {speed!r}", value=speed,
                         hint="or None for b / (1 s), so that T_u = 1 s")
    U = half_chord / 1.0 if speed is None else float(speed)
    if not (is_number(pivot) and -1.0 <= pivot <= 2.0):
        raise InputError("pivot", "chord fraction of the pitch axis, e.g. 0.25", value=pivot)
    if not (isinstance(method, str) and method in ("filter", "kernel")):
        raise InputError("method", "'filter' or 'kernel'", value=method)
    if not (is_number(rtol) and math.isfinite(rtol) and rtol > 0):
        raise InputError("rtol", f"the kernel integration's relative tolerance must be a finite number > 0, "
                         f"got {rtol!r}", value=rtol, hint="e.g. 1e-9")
    if dt is not None and not (is_number(dt) and math.isfinite(dt) and dt > 0):
        raise InputError("dt", f"the time step must be a finite number > 0 (s), got {dt!r}", value=dt,
                         hint="or None for the default")
    T_u = half_chord / U
    if not (T_u > 0 and math.isfinite(T_u)):  # b / U under- or overflows
        raise InputError("speed", f"the time unit b / U = {half_chord:g} m / {U:g} m/s is not a positive finite "
                         "number of seconds", value=speed)
    period = motion.period(T_u) if callable(getattr(motion, "period", None)) else None
    if period is not None and not (period > 0 and math.isfinite(period)):
        raise InputError("k", f"the motion's period {period:g} s (b / U = {T_u:g} s) must be a finite number > 0",
                         value=getattr(motion, "k", None))
    if dt is None and period is not None and not (is_number(steps_per_cycle) and math.isfinite(steps_per_cycle)
                                                  and float(steps_per_cycle).is_integer()):
        raise InputError("steps_per_cycle", f"a whole number of steps, at least 8, got {steps_per_cycle!r}",
                         value=steps_per_cycle)
    t_end = motion.duration(T_u)
    if not (is_number(t_end) and math.isfinite(t_end) and t_end >= 0):
        if isinstance(motion, MexicanHat) and motion.t_end is None:
            raise InputError("t0", f"the Mexican hat centred at t0 = {motion.t0:g} s makes a run of 2 t0 = "
                             f"{t_end:g} s", value=motion.t0, hint="give t0 > 0, or t_end")
        raise InputError("t_end", f"the motion's duration must be a finite number of seconds >= 0, got {t_end!r}",
                         value=t_end)
    polar = load_polar(airfoil)
    aero = make_model(model, polar, **(constants or {}))
    dt_given = dt is not None
    if dt is None:
        if period is not None:
            if int(steps_per_cycle) < 8:
                raise InputError("steps_per_cycle", "at least 8", value=steps_per_cycle)
            dt = period / int(steps_per_cycle)
        else:
            dt = T_u / 20.0
    if not dt > 0:
        raise InputError("dt", "must be positive", value=dt)
    if t_end / dt > MAX_SAMPLES:  # the inputs and states are held at every sample
        raise InputError("dt" if dt_given else "steps_per_cycle",
                         f"{t_end / dt:.3g} time steps is too many (at most {MAX_SAMPLES:,})",
                         value=dt if dt_given else steps_per_cycle, hint="a longer step, or a shorter motion")
    n = int(round(t_end / dt)) + 1
    t = np.arange(n) * dt
    inp, theta = _inputs(motion, t, T_u, U, half_chord, pivot)
    x0 = aero.steady_state(_initial_input(motion, T_u, U, half_chord, pivot))[0]
    if aero.n_states == 0:
        x = np.zeros((n, 0))
    elif method == "filter":
        x = _filter_states(aero, inp, x0, dt, T_u)
    else:
        x = _kernel_states(aero, motion, t, x0, T_u, U, half_chord, pivot, rtol)
    CL, CD, CM = aero.coefficients(x, inp)
    if isinstance(aero, (Wagner, RisoDynamicStall)):
        c = aero.constants
        aE = inp.alpha_34 * (1.0 - c.A1 - c.A2) + x[:, 0] + x[:, 1]
    else:
        aE = inp.alpha_34
    k = getattr(motion, "k", None) if period is not None else None
    return SectionResult(t=t, alpha_deg=np.degrees(theta), alpha_34_deg=np.degrees(inp.alpha_34),
                         alpha_E_deg=np.degrees(aE), cl=np.asarray(CL), cd=np.asarray(CD), cm=np.asarray(CM),
                         states=x, model=aero.name, airfoil=polar.name if polar.name in builtin_names() else polar.source,
                         T_u=T_u, speed=U, half_chord=half_chord, pivot=pivot, period=period,
                         reduced_frequency=k, constants=dict(constants or {}))


def load_series(path) -> PitchSeries:
    """A :class:`PitchSeries` from a CSV with columns ``t`` (s) and ``alpha_deg``."""
    return PitchSeries.from_csv(Path(path))
