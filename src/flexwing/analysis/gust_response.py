"""Gust frequency response about an equilibrium, and the response to continuous turbulence.

The linearised aeroelastic system of the flutter analysis (:mod:`flexwing.system.linear`),
now with the gust as an input:

    B y' = A y + F w,      w_e(t) = w_hat exp(i omega (t - x_e / U))

``w_e`` is the vertical gust velocity at strip e's three-quarter chord, at the chordwise
station ``x_e`` of the equilibrium: a sine wave frozen in the air and carried past the wing at
the airspeed U (uniform along the span: one-dimensional turbulence, as the certification
gust analyses assume).  ``F`` is the derivative of the same residual with respect to the strip
gusts, by complex step.  For each frequency

    y_hat = (i omega B - A)^-1 F phi(omega),   phi_e = exp(-i omega x_e / U)

and an output (a linear functional of the structural part) is ``H(omega) = c . y_hat``: per
1 m/s of gust amplitude.  The gust enters each strip as an angle of attack at its
three-quarter chord, so its lift builds up through the model's circulatory lag states
(Wagner's function in Jones' form, or the Risø model's), not Küssner's function.

For continuous turbulence of one-sided velocity spectrum Phi_w(omega) (von Kármán or Dryden,
scale L and rms sigma_w), an output's rms is  sigma_y = (int |H|^2 Phi_w domega)^1/2  from 0 to the
top of the frequency grid, its ratio to sigma_w is A-bar, and Rice's characteristic frequency
is N0 = (int omega^2 |H|^2 Phi_w / int |H|^2 Phi_w)^1/2 / 2 pi (EASA CS-25.341(b); Hoblit,
*Gust Loads on Aircraft*, 1988).  The share of sigma_w^2 below the top frequency is reported.

Discrete one-minus-cosine gusts (:func:`tuned_gust`) march the same linear system exactly
through gusts of a range of lengths, for the critical ("tuned") gust of CS-25.341(a).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
from scipy.integrate import trapezoid

from flexwing.errors import InputError, is_number
from flexwing.results.gust import OUTPUTS, DiscreteGust, GustResponse, TunedGust, Turbulence
from flexwing.model import Case

TURBULENCE = ("von-karman", "dryden")
#: damping ratio below which a mode counts as undamped (its turbulence response is unbounded)
UNDAMPED = 1e-6


def _check_speed(speed) -> None:
    if not (is_number(speed) and np.isfinite(speed) and speed > 0):
        raise InputError("speed", f"a gust response needs a speed > 0 (m/s), got {speed!r}", value=speed)

def gust_spectrum(kind: str, omega, *, speed: float, sigma: float, scale: float) -> np.ndarray:
    """One-sided spectrum (m^2/s^2 per rad/s) of the vertical gust velocity met at ``speed``.

    von Kármán:  Phi(omega) = sigma^2 L/(pi U) (1 + 8/3 (1.339 L omega/U)^2) / (1 + (1.339 L omega/U)^2)^(11/6)
    Dryden:      Phi(omega) = sigma^2 L/(pi U) (1 + 3 (L omega/U)^2) / (1 + (L omega/U)^2)^2
    Both integrate to sigma^2 over 0 <= omega < infinity."""
    if kind not in TURBULENCE:
        raise InputError("turbulence", f"unknown turbulence spectrum {kind!r}", value=kind,
                         hint="allowed: " + ", ".join(TURBULENCE))
    for name, v in (("sigma", sigma), ("scale", scale), ("speed", speed)):
        if not (is_number(v) and np.isfinite(v) and v > 0):
            raise InputError(name, f"must be a finite number > 0, got {v!r}", value=v)
    x = scale * np.asarray(omega, float) / speed
    base = sigma**2 * scale / (np.pi * speed)
    if kind == "von-karman":
        a = (1.339 * x) ** 2
        return base * (1.0 + 8.0 / 3.0 * a) / (1.0 + a) ** (11.0 / 6.0)
    return base * (1.0 + 3.0 * x * x) / (1.0 + x * x) ** 2


def _output_rows(residual, state) -> dict[str, np.ndarray]:
    """Each output as a row over the unknowns (the tip of the first member, its root element)."""
    from flexwing.numerics import H
    from flexwing.structure.beam import kinematics
    from flexwing.structure.rotations import quat_to_matrix

    beam = residual.beam
    n = residual.n_dof
    rows = {k: np.zeros(n) for k in OUTPUTS}
    T = residual.transformation(state)  # nodal increments of unit increments of the unknowns
    tip = beam.tip_node
    rows["tip_uz"] = T[6 * tip + 2].real
    span_axis = (quat_to_matrix(np.asarray(state.p[tip]).real) @ beam.node_frames[tip])[:, 1]
    rows["tip_twist"] = np.rad2deg(span_axis) @ T[6 * tip + 3:6 * tip + 6].real
    # stress resultants of the first member's root element, per unit increment of each unknown
    e = int(beam.members[0].elements[0])
    k = kinematics(beam, residual.perturbed(state, 1j * H * np.eye(n)))
    strain = np.concatenate((k.Gamma[:, e, :].imag, k.kappa[:, e, :].imag), axis=1) / H  # (n dof, 6 strain)
    resultants = beam.C[e] @ strain.T  # (6 resultant, n dof)
    for name, i in (("root_flap_moment", 3), ("root_torque", 4), ("root_lag_moment", 5)):
        rows[name] = resultants[i]
    return rows


def gust_response(
    case: Case,
    *,
    speed: float,
    frequencies_hz=None,
    approach: str = "nonlinear",
    u0: float | None = None,
    model: str | None = None,
    n_basis: int | None = 30,
    turbulence: str | None = None,
    sigma: float = 1.0,
    scale: float = 762.0,
) -> GustResponse:
    """Frequency response of the wing at ``speed`` to a vertical sine gust, per 1 m/s.

    ``frequencies_hz``: the grid (Hz, increasing, from 0 or above); by default 401 points from 0
    to 1.5 times the sixth lowest aeroelastic frequency (:func:`auto_top_frequency`).

    The linearisation is that of :func:`flexwing.analysis.flutter.flutter_sweep` for
    ``approach`` (``nonlinear``: about the static aeroelastic equilibrium at this speed).  With
    ``turbulence`` (``von-karman`` or ``dryden``, rms ``sigma`` m/s, scale ``scale`` m) the
    rms responses, A-bar and N0 are integrated from 0 to the top of ``frequencies_hz`` (on a grid
    refined at low frequency and across the resonances)."""
    _check_speed(speed)
    f = None if frequencies_hz is None else np.asarray(frequencies_hz, float)
    if f is not None and (f.ndim != 1 or f.size < 2 or np.any(np.diff(f) <= 0) or f[0] < 0
                          or not np.all(np.isfinite(f))):
        got = f.tolist() if f.ndim == 1 else f
        raise InputError("frequencies", f"need at least two increasing, finite frequencies >= 0 (Hz), got {got}",
                         value=got)
    if turbulence is not None:
        gust_spectrum(turbulence, 0.0, speed=speed, sigma=sigma, scale=scale)  # validates the arguments
    system = linear_gust_system(case, speed=speed, approach=approach, u0=u0, model=model, n_basis=n_basis)
    poles = system.poles
    if f is None:
        f = np.linspace(0.0, auto_top_frequency(poles), 401)
    omega = 2 * np.pi * f
    Hmat = system.respond(omega)
    turb = None
    if turbulence is not None:
        zeta = -poles.real / np.maximum(np.abs(poles), 1e-300)
        undamped = (poles.imag > 0) & (poles.imag <= omega[-1]) & (zeta < UNDAMPED)
        if np.any(undamped):
            s0 = poles[undamped][0]
            raise InputError("turbulence", f"a mode at {s0.imag / (2 * np.pi):.4g} Hz has no damping (damping "
                             f"ratio {zeta[undamped][0]:.2g}) at {speed:g} m/s: its response to turbulence is "
                             "unbounded", value=turbulence,
                             hint="give the case structural damping (damping.ratios, or flap_ratio / lag_ratio / "
                                  "twist_ratio), or end the frequency grid below that mode")
        w_int = _integration_grid(omega, poles, speed / scale)
        H_int = system.respond(w_int)
        turb = _turbulence({k: H_int[i] for i, k in enumerate(OUTPUTS)}, w_int, turbulence, speed, sigma,
                           scale, {k: Hmat[i] for i, k in enumerate(OUTPUTS)}, omega)
    H = {k: Hmat[i] for i, k in enumerate(OUTPUTS)}
    order = np.argsort(-poles.real)
    return GustResponse(case, float(speed), approach, model or case.aero.model, f, H, poles[order],
                        system.equilibrium, turb)


@dataclass(frozen=True, eq=False)
class LinearGustSystem:
    """``B y' = A y + F w`` about an equilibrium, with the outputs ``Cout`` (on the structural
    coordinates) and the strips' three-quarter-chord stations ``x34`` (m)."""

    lin: object  # flexwing.system.linear.LinearSystem
    F: np.ndarray  # (n, n_strip)
    Cout: np.ndarray  # (n_out, n_free)
    x34: np.ndarray  # (n_strip,)
    speed: float
    poles: np.ndarray  # eigenvalues (rad/s)
    equilibrium: object | None

    def respond(self, omegas, *, chunk: int = 128) -> np.ndarray:
        """Outputs (n_out, n_omega) per 1 m/s of sine gust: a direct solve at each frequency,
        ``chunk`` frequencies at a time in one batched LAPACK call, on one BLAS thread (a batch of
        small solves runs ten times slower on two threads of a shared two-core machine)."""
        from flexwing.numerics import blas_threads

        with blas_threads(1):
            return self._respond(np.asarray(omegas, float), chunk)

    def _respond(self, omegas: np.ndarray, chunk: int) -> np.ndarray:
        lin, nf = self.lin, self.lin.n_free
        out = np.empty((self.Cout.shape[0], omegas.size), complex)
        for lo in range(0, omegas.size, chunk):
            w = omegas[lo:lo + chunk]
            Z = 1j * w[:, None, None] * lin.B[None] - lin.A[None]
            # equilibrated (rows, then columns): a stiff wing's blocks differ by many decades
            r = 1.0 / np.max(np.abs(Z), axis=2)
            Z = Z * r[:, :, None]
            c = 1.0 / np.max(np.abs(Z), axis=1)
            Z = Z * c[:, None, :]
            rhs = r * (np.exp(-1j * w[:, None] * self.x34[None, :] / self.speed) @ self.F.T)
            u = np.linalg.solve(Z, rhs[..., None])[..., 0] * c
            out[:, lo:lo + chunk] = self.Cout @ u[:, :nf].T
        return out


def linear_gust_system(case: Case, *, speed: float, approach: str = "nonlinear", u0: float | None = None,
                       model: str | None = None, n_basis: int | None = 30) -> LinearGustSystem:
    """The linearised system with the strip gusts as inputs, about the ``approach``'s equilibrium;
    an unstable wing (past flutter or divergence) is an error."""
    from flexwing.analysis.flutter import GROWTH_TOL, _Evaluator
    from flexwing.numerics import blas_threads
    from flexwing.solvers.eigen import state_space_eigen
    from flexwing.system.linear import gust_input, linearise

    _check_speed(speed)
    if case.flight.density <= 0:
        raise InputError("flight.density", "a gust response needs air (density > 0)", value=case.flight.density)
    with blas_threads(1):
        ev = _Evaluator(case, approach, u0, model, n_modes=8, n_basis=n_basis)
        eq = ev.equilibrium(float(speed))
        state, _, M, P, _, C, _ = ev.structure_about(eq)
        op = ev.operator(float(speed))
        lin = linearise(op, state, basis=P, M=M, damping_reduced=C) if P is not None else \
            linearise(op, state, damping=C, M=M)
        e = state_space_eigen(lin, float(speed))
        unstable = e.values.real > GROWTH_TOL * np.maximum(np.abs(e.values), 1.0)
        if np.any(unstable):
            worst = e.values[unstable][np.argmax(e.values[unstable].real)]
            raise InputError("speed", f"the wing is unstable at {speed:g} m/s (eigenvalue {worst.real:.4g} "
                             f"{worst.imag:+.4g}i 1/s): past flutter or divergence no steady response exists",
                             value=speed, hint="choose a speed below the flutter and divergence speeds")
        F = gust_input(op, state, lin)
        x34 = op.strips.stations(state)
        rows = _output_rows(op, state)
        Cout = np.array([rows[k] for k in OUTPUTS])
        if lin.basis is not None:
            Cout = Cout @ lin.basis
    return LinearGustSystem(lin, F, Cout, x34, float(speed), e.values, eq)


def auto_top_frequency(poles: np.ndarray, n: int = 6) -> float:
    """1.5 times the ``n``-th lowest oscillatory frequency (Hz) among ``poles`` (rad/s)."""
    w = np.sort(poles.imag[poles.imag > 1e-6 * np.maximum(np.abs(poles), 1.0)])  # one of each pair
    if w.size == 0:
        return 10.0
    return float(1.5 * w[min(n, w.size) - 1] / (2 * np.pi))


def _integration_grid(omega: np.ndarray, poles: np.ndarray, u_over_l: float) -> np.ndarray:
    """Frequencies (rad/s) for the turbulence integrals, from 0 to the grid's top: the user's
    grid, a geometric grid down to where the gust spectrum is flat (1e-3 U/L) and a fine
    comb across every resonance peak in range (half-power width 2 |Re s|)."""
    top = omega[-1]
    parts = [omega, [0.0], np.geomspace(1e-3 * u_over_l, top, 400)]
    for s in poles:
        if 0 < abs(s.imag) <= top:
            parts.append(abs(s.imag) + abs(s.real) * np.linspace(-8.0, 8.0, 33))
    w = np.unique(np.concatenate(parts))
    return w[(w >= 0) & (w <= top)]


def _turbulence(H: dict, omega: np.ndarray, kind: str, speed: float, sigma: float, scale: float,
                H_grid: dict, omega_grid: np.ndarray) -> Turbulence:
    phi = gust_spectrum(kind, omega, speed=speed, sigma=sigma, scale=scale)
    phi_grid = gust_spectrum(kind, omega_grid, speed=speed, sigma=sigma, scale=scale)
    covered = float(trapezoid(phi, omega)) / sigma**2
    rms, a_bar, n0, psd = {}, {}, {}, {}
    for k, h in H.items():
        s = np.abs(h) ** 2 * phi
        var = float(trapezoid(s, omega))
        rms[k] = float(np.sqrt(var))
        a_bar[k] = rms[k] / sigma
        n0[k] = float(np.sqrt(trapezoid(omega**2 * s, omega) / var) / (2 * np.pi)) if var > 0 else 0.0
        psd[k] = 2 * np.pi * np.abs(H_grid[k]) ** 2 * phi_grid  # per Hz, on the user's grid
    return Turbulence(kind, float(sigma), float(scale), covered, rms, a_bar, n0, psd)


# ---- discrete (one-minus-cosine) gusts, tuned over their length ------------------------------------
#: CS-25.341(a): the design gust velocity grows as (H / 350 ft)^(1/6), H the gust gradient
CS25_REFERENCE_GRADIENT = 106.68  # m (350 ft)
#: the largest gust gradient H (m), as the command line's ``--tuned-gust`` allows
MAX_GRADIENT = 1e4
#: the most time samples of one gust's march (the command line's cap on the steps of a run,
#: ``flexwing.commands._common.MAX_STEPS``): its inputs and states are held at every sample
MAX_SAMPLES = 10_000_000


def _gust_times(h: float, U: float, f_top: float, tail: float) -> tuple[float, int]:
    """(dt, number of samples) of the march through a gust of gradient ``h``: the gust, then
    ``tail`` seconds (the last strip's delay and the settling periods)."""
    duration = 2 * h / U
    dt = min(duration / 200.0, 1.0 / (10.0 * f_top))
    return dt, int(np.ceil((duration + tail + dt) / dt))


def _gradient_range(U: float, f_top: float, tail: float) -> tuple[float, float]:
    """The smallest and largest gradients H (m) whose march takes at most MAX_SAMPLES samples
    (rounded inwards to three digits)."""
    dt_top = 1.0 / (10.0 * f_top)
    h_max = min(MAX_GRADIENT, 0.5 * U * ((MAX_SAMPLES - 2) * dt_top - tail))
    h_min = 100.0 * U * tail / (MAX_SAMPLES - 202)  # dt = H / (100 U) below 10 U / f_top
    def rounded(x: float, direction) -> float:  # three significant digits, towards the inside
        step = 10.0 ** (np.floor(np.log10(x)) - 2)
        return float(direction(x / step) * step)

    return rounded(h_min, np.ceil), rounded(h_max, np.floor)


def tuned_gust(
    case: Case,
    *,
    speed: float,
    gradients_m,
    amplitude: float = 1.0,
    cs25_profile: bool = False,
    approach: str = "nonlinear",
    u0: float | None = None,
    model: str | None = None,
    n_basis: int | None = 30,
    settle_periods: float = 3.0,
) -> TunedGust:
    """Peak linear responses to one-minus-cosine gusts of gradients ``gradients_m`` (H, m; the
    gust is 2H long), the search for the critical ("tuned") gust of CS-25.341(a).

    Each gust ``w0/2 (1 - cos(pi s/H))`` is carried past the wing at ``speed`` and the linear
    system of :func:`linear_gust_system` is marched exactly (matrix exponential, inputs linear
    between samples: :func:`scipy.signal.lsim`) through the gust and ``settle_periods`` periods of
    the lowest mode after it.  ``amplitude`` is w0 (m/s); with ``cs25_profile`` it is the
    reference velocity, scaled by (H / 106.68 m)^(1/6) for each gradient."""
    from scipy.signal import lsim

    try:
        H = np.asarray(gradients_m, float)
    except (TypeError, ValueError):
        raise InputError("gradients_m", f"need one or more finite gust gradients H > 0 (m), got {gradients_m!r}",
                         value=gradients_m) from None
    if H.ndim != 1 or H.size < 1 or not np.all(np.isfinite(H)) or np.any(H <= 0):
        raise InputError("gradients_m", "need one or more finite gust gradients H > 0 (m)",
                         value=H.tolist() if H.ndim == 1 else H)
    if np.any(H > MAX_GRADIENT):
        h = float(H[np.argmax(H > MAX_GRADIENT)])
        raise InputError("gradients_m", f"a gust gradient of {h:g} m is longer than {MAX_GRADIENT:g} m, the "
                         "largest allowed (as on the command line, --tuned-gust)", value=h,
                         hint="the CS-25.341(a) gradients are 9 to 107 m")
    if not (is_number(amplitude) and np.isfinite(amplitude) and amplitude != 0):
        raise InputError("amplitude", f"the gust velocity must be finite and nonzero, got {amplitude!r}",
                         value=amplitude)
    if not (is_number(settle_periods) and np.isfinite(settle_periods) and settle_periods > 0):
        raise InputError("settle_periods", f"must be > 0, got {settle_periods!r}", value=settle_periods)
    _check_speed(speed)
    system = linear_gust_system(case, speed=speed, approach=approach, u0=u0, model=model, n_basis=n_basis)
    lin, nf = system.lin, system.lin.n_free
    A = sla.solve(lin.B, lin.A)
    Bu = sla.solve(lin.B, system.F)
    C = np.zeros((system.Cout.shape[0], A.shape[0]))
    C[:, :nf] = system.Cout
    osc = system.poles.imag[system.poles.imag > 1e-6 * np.maximum(np.abs(system.poles), 1.0)]
    f1 = float(osc.min() / (2 * np.pi)) if osc.size else 1.0
    f_top = auto_top_frequency(system.poles)
    U = system.speed
    delay = (system.x34 - system.x34.min()) / U  # when each strip meets the gust front
    tail = delay.max() + settle_periods / f1
    for h in H:  # the march holds its inputs and states at every sample: bound their number first
        n = _gust_times(h, U, f_top, tail)[1]
        if n > MAX_SAMPLES:
            lo, hi = _gradient_range(U, f_top, tail)
            raise InputError("gradients_m", f"a gust gradient of {h:g} m at {U:g} m/s takes {n:,} time samples, more "
                             f"than {MAX_SAMPLES:,} (time step 1/10 of the top frequency {f_top:.4g} Hz, or 1/200 of "
                             f"the gust, and {settle_periods:g} periods of the lowest mode after it)", value=float(h),
                             hint=f"at {U:g} m/s the gradients allowed are {lo:g} to {hi:g} m")
    gusts = []
    for h in H:
        w0 = amplitude * (h / CS25_REFERENCE_GRADIENT) ** (1.0 / 6.0) if cs25_profile else amplitude
        duration = 2 * h / U
        dt = min(duration / 200.0, 1.0 / (10.0 * f_top))
        t = np.arange(0.0, duration + delay.max() + settle_periods / f1 + dt, dt)
        s = U * (t[:, None] - delay[None, :])  # penetration at each strip
        u = np.where((s >= 0) & (s <= 2 * h), 0.5 * w0 * (1.0 - np.cos(np.pi * s / h)), 0.0)
        _, y, _ = lsim((A, Bu, C, np.zeros((C.shape[0], Bu.shape[1]))), u, t)
        y = y.T  # (n_out, n_t)
        out = {k: y[i] for i, k in enumerate(OUTPUTS)}
        gusts.append(DiscreteGust(float(h), float(w0), t, out, {k: float(v.max()) for k, v in out.items()},
                                  {k: float(v.min()) for k, v in out.items()}))
    critical = {}
    for k in OUTPUTS:
        extreme = [max(abs(g.peak[k]), abs(g.trough[k])) for g in gusts]
        critical[k] = gusts[int(np.argmax(extreme))].gradient
    return TunedGust(case, U, approach, model or case.aero.model, tuple(gusts), critical, system.equilibrium)
