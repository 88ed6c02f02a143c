"""Unsteady strip aerodynamics: steady, quasi-steady, Wagner (indicial) and Risø dynamic stall.

Kernels vectorised over N strips.  Symbols (the seed's Eqs. 4-9; Hansen, Gaunaa & Madsen,
Risø-R-1354(EN), 2004; docs/aerodynamics.md):

``U`` relative speed, ``b`` half chord, ``T_u = b/U``; ``alpha_34`` angle at the 3/4 chord (seed
Eq. 6), ``theta_dot`` pitch rate, ``theta_geo`` geometric section angle (drag term);
``A1, A2, b1, b2`` Jones' two-lag Wagner approximation, ``tau_p, tau_f`` pressure and
boundary-layer lags in units of T_u, ``kappa_m`` (``pitch_rate_moment``) the pitch-rate moment.

States (seed Eqs. 4-5, 8), physical time::

    dx1/dt = b1/T_u (A1 alpha_34 - x1),   dx2/dt = b2/T_u (A2 alpha_34 - x2)
    alpha_E = alpha_34 (1 - A1 - A2) + x1 + x2
    CL_p = CLa (alpha_E - alpha0) + pi T_u theta_dot
    dx3/dt = (CL_p - x3) / (tau_p T_u),   alpha_F = x3/CLa + alpha0
    dx4/dt = (f_st(alpha_F) - x4) / (tau_f T_u)

Coefficients (seed Eq. 9), CM about the quarter chord, nose-up positive::

    CL = CLa (alpha_E - alpha0) x4 + CL_fs(alpha_E) (1 - x4) + pi T_u theta_dot
    CD = CD_st(alpha_E) + (theta_geo - alpha_E) CL
         + (CD_st(alpha_E) - CD0) [((1 - sqrt x4)/2)^2 - ((1 - sqrt f_st(alpha_E))/2)^2]
    CM = CM_st(alpha_E) + CL [x_st(x4) - x_st(f_st(alpha_E))] - kappa_m T_u theta_dot

Reductions: ``wagner`` is the attached-flow limit (x4 = f = 1, no x3/x4 states, CL linear);
``quasi-steady`` sets alpha_E = alpha_34 (no lag); ``steady`` uses the static polar at alpha_34.
In the drag term sqrt(f_st(alpha_E)) = 2 sqrt(r) - 1 is taken from the polar's separation map
(exact and analytic even where f_st -> 0); sqrt(x4) is continued below x4 = 1e-6 by the C1
quadratic sqrt(e) (1.5 x/e - 0.5 (x/e)^2), so its derivative stays finite at full separation
(x4 = 0) and for a slight undershoot; it differs from sqrt(x4) by less than 2e-4 there.

Every method is analytic in all its inputs (complex-step differentiable): branches depend on
real parts only.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, fields

import numpy as np

from flexwing import compiled
from flexwing.aero.polar import Polar, load_polar
from flexwing.errors import InputError

SQRT_EPS = 1e-6


@dataclass(frozen=True)
class IndicialConstants:
    """Model constants (defaults: Jones' fit of Wagner's function, NACA Report 681, 1940; the Risø
    report's time constants)."""

    A1: float = 0.165
    A2: float = 0.335
    b1: float = 0.0455
    b2: float = 0.3
    tau_p: float = 1.7
    tau_f: float = 3.0
    pitch_rate_moment: float = math.pi / 2

    def __post_init__(self):
        for f in fields(self):
            v = getattr(self, f.name)
            if not isinstance(v, (int, float)) or not math.isfinite(v):
                raise InputError(f"aero.{f.name}", f"must be a finite number, got {v!r}", value=v)
        for name in ("b1", "b2", "tau_p", "tau_f"):
            if getattr(self, name) <= 0.0:
                raise InputError(f"aero.{name}", f"must be positive, got {getattr(self, name):g}", value=getattr(self, name))
        if self.A1 < 0.0 or self.A2 < 0.0 or self.A1 + self.A2 >= 1.0:
            raise InputError("aero.A1", f"need A1 >= 0, A2 >= 0 and A1 + A2 < 1, got A1 = {self.A1:g}, A2 = {self.A2:g}",
                             value=(self.A1, self.A2),
                             hint="Jones' values are A1 = 0.165, A2 = 0.335")


CONSTANT_NAMES = tuple(f.name for f in fields(IndicialConstants))


@dataclass(frozen=True)
class StripInput:
    """Inputs of N strips, each an array of shape (N,) (real or complex).

    ``U`` relative speed (m/s, > 0), ``b`` half chord (m), ``alpha_34`` 3/4-chord angle of attack
    (rad, with plunge and pitch-rate downwash), ``theta_dot`` pitch rate (rad/s), ``theta_geo``
    geometric section angle (rad, used by the drag term)."""

    U: np.ndarray
    b: np.ndarray
    alpha_34: np.ndarray
    theta_dot: np.ndarray
    theta_geo: np.ndarray

    def __post_init__(self):
        vals = [np.asarray(getattr(self, n)) for n in ("U", "b", "alpha_34", "theta_dot", "theta_geo")]
        shape = vals[0].shape
        if any(v.shape != shape for v in vals) or len(shape) != 1:
            vals = [np.atleast_1d(v) for v in np.broadcast_arrays(*vals)]
            if vals[0].ndim != 1:
                raise InputError("StripInput", "inputs must be scalars or 1-D arrays of one length")
        for n, v in zip(("U", "b", "alpha_34", "theta_dot", "theta_geo"), vals):
            object.__setattr__(self, n, v)

    @property
    def n(self) -> int:
        return self.U.shape[0]

    @property
    def T_u(self):
        return self.b / self.U


def _dtype(*arrays):
    return np.result_type(float, *arrays)


def sqrt_reg(x, eps: float = SQRT_EPS):
    """sqrt(x) for x >= eps, its C1 quadratic continuation below (complex-safe)."""
    x = np.asarray(x)
    small = x.real < eps
    q = x / eps
    return np.where(small, math.sqrt(eps) * (1.5 * q - 0.5 * q * q), np.sqrt(np.where(small, eps, x)))


class AeroModel(ABC):
    """Base class: a strip aerodynamic model with ``n_states`` states per strip."""

    name = "model"
    n_states = 0

    def __init__(self, polar: Polar, constants: IndicialConstants | None = None):
        self.polar = polar
        self.constants = constants or IndicialConstants()

    def steady_state(self, inp: StripInput) -> np.ndarray:
        """The states (N, n_states) at which ``state_derivative`` vanishes for these inputs."""
        return np.zeros((inp.n, 0), dtype=_dtype(inp.alpha_34))

    def state_derivative(self, x, inp: StripInput) -> np.ndarray:
        """dx/dt (N, n_states) in physical time."""
        return np.zeros((inp.n, 0), dtype=_dtype(inp.alpha_34))

    @abstractmethod
    def coefficients(self, x, inp: StripInput):
        """(CL, CD, CM), each (N,)."""

    def evaluate(self, x, inp: StripInput):
        """(states, dx/dt, CL, CD, CM) in one call; ``x`` None: at the steady states."""
        K = self._kernels()
        if K is not None:
            return K.run_model(self, x, inp)
        if x is None:
            x = self.steady_state(inp)
        CL, CD, CM = self.coefficients(x, inp)
        dX = self.state_derivative(x, inp) if self.n_states else np.zeros((inp.n, 0))
        return x, dX, CL, CD, CM

    def _kernels(self):
        """The compiled kernels of :mod:`flexwing.aero.kernels` if they are in use and serve this model."""
        K = compiled.kernels("aero")
        return K if K is not None and K.supports(self) else None

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.polar.name!r})"


class Steady(AeroModel):
    """Static polar at the 3/4-chord angle: CL = CL_st(alpha_34), CD = CD_st, CM = CM_st."""

    name = "steady"

    def coefficients(self, x, inp):
        K = self._kernels()
        if K is not None:
            return K.run_steady(self, inp)
        a = inp.alpha_34
        return self.polar.cl(a), self.polar.cd(a), self.polar.cm(a)


class QuasiSteady(AeroModel):
    """Static polar at alpha_34 plus the pitch-rate terms pi T_u theta_dot (lift) and
    -kappa_m T_u theta_dot (moment); the lift is tilted by (theta_geo - alpha_34) as in Eq. 9."""

    name = "quasi-steady"

    def coefficients(self, x, inp):
        K = self._kernels()
        if K is not None:
            return K.run_steady(self, inp)
        a = inp.alpha_34
        q = inp.T_u * inp.theta_dot
        CL = self.polar.cl(a) + math.pi * q
        CD = self.polar.cd(a) + (inp.theta_geo - a) * CL
        CM = self.polar.cm(a) - self.constants.pitch_rate_moment * q
        return CL, CD, CM


class _LagStates(AeroModel):
    """Shared x1, x2 (Wagner lag) algebra."""

    def _alpha_E(self, x, inp):
        c = self.constants
        return inp.alpha_34 * (1.0 - c.A1 - c.A2) + x[:, 0] + x[:, 1]

    def _lag_rates(self, x, inp, out):
        c = self.constants
        rate = inp.U / inp.b  # 1/T_u
        out[:, 0] = c.b1 * rate * (c.A1 * inp.alpha_34 - x[:, 0])
        out[:, 1] = c.b2 * rate * (c.A2 * inp.alpha_34 - x[:, 1])


class Wagner(_LagStates):
    """Attached flow with Jones' two-lag Wagner function (seed Eqs. 4-5):
    CL = CLa (alpha_E - alpha0) + pi T_u theta_dot, CD = CD_st(alpha_E) + (theta_geo - alpha_E) CL,
    CM = CM_st(alpha_E) - kappa_m T_u theta_dot."""

    name = "wagner"
    n_states = 2

    def steady_state(self, inp):
        c = self.constants
        a = inp.alpha_34
        return np.stack([c.A1 * a, c.A2 * a], axis=1).astype(_dtype(a, inp.U, inp.b), copy=False)

    def state_derivative(self, x, inp):
        K = self._kernels()
        if K is not None:
            return K.run_model(self, x, inp, (False, True, False))[1]
        out = np.empty((inp.n, 2), dtype=_dtype(x, inp.alpha_34, inp.U, inp.b))
        self._lag_rates(x, inp, out)
        return out

    def coefficients(self, x, inp):
        K = self._kernels()
        if K is not None:
            return K.run_model(self, x, inp, (False, False, True))[2:]
        p, c = self.polar, self.constants
        aE = self._alpha_E(x, inp)
        q = inp.T_u * inp.theta_dot
        CL = p.CLa * (aE - p.alpha0) + math.pi * q
        CD = p.cd(aE) + (inp.theta_geo - aE) * CL
        CM = p.cm(aE) - c.pitch_rate_moment * q
        return CL, CD, CM


class RisoDynamicStall(_LagStates):
    """The Risø (Hansen-Gaunaa-Madsen) Beddoes-Leishman model, four states (seed Eqs. 4-9)."""

    name = "riso"
    n_states = 4

    def __init__(self, polar, constants=None):
        super().__init__(polar, constants)
        polar.require_stall(self.name)

    def steady_state(self, inp):
        K = self._kernels()
        if K is not None:
            return K.run_model(self, None, inp, (True, False, False))[0]
        p, c = self.polar, self.constants
        a = inp.alpha_34
        x3 = p.CLa * (a - p.alpha0) + math.pi * inp.T_u * inp.theta_dot
        x4 = p.f_st(x3 / p.CLa + p.alpha0)
        return np.stack([c.A1 * a, c.A2 * a, x3, x4], axis=1)

    def state_derivative(self, x, inp):
        K = self._kernels()
        if K is not None:
            return K.run_model(self, x, inp, (False, True, False))[1]
        p, c = self.polar, self.constants
        out = np.empty((inp.n, 4), dtype=_dtype(x, inp.alpha_34, inp.U, inp.b, inp.theta_dot))
        self._lag_rates(x, inp, out)
        rate = inp.U / inp.b
        aE = self._alpha_E(x, inp)
        CL_p = p.CLa * (aE - p.alpha0) + math.pi * inp.theta_dot / rate
        out[:, 2] = (CL_p - x[:, 2]) * (rate / c.tau_p)
        alpha_F = x[:, 2] / p.CLa + p.alpha0
        out[:, 3] = (p.f_st(alpha_F) - x[:, 3]) * (rate / c.tau_f)
        return out

    def coefficients(self, x, inp):
        K = self._kernels()
        if K is not None:
            return K.run_model(self, x, inp, (False, False, True))[2:]
        p, c = self.polar, self.constants
        aE = self._alpha_E(x, inp)
        f_E, CL_fs, CD_st, CM_st, sE = p.static_terms(aE)  # sE = sqrt(f_st(alpha_E)), analytic
        x4 = x[:, 3]
        q = inp.T_u * inp.theta_dot
        CL = p.CLa * (aE - p.alpha0) * x4 + CL_fs * (1.0 - x4) + math.pi * q
        s4 = sqrt_reg(x4)
        CD = (CD_st + (inp.theta_geo - aE) * CL
              + (CD_st - p.CD0) * (0.25 * (1.0 - s4) ** 2 - 0.25 * (1.0 - sE) ** 2))
        n = x4.shape[0]
        xs = p.x_st(np.concatenate([x4, f_E]))
        CM = CM_st + CL * (xs[:n] - xs[n:]) - c.pitch_rate_moment * q
        return CL, CD, CM


class SpanwiseModel(AeroModel):
    """One model per group of strips, for wings whose airfoil varies along the span.

    ``models[k]`` (one class, one set of constants, each on its own polar) serves the strips
    (elements) with ``group[e] == k``.  The strip inputs are flat batches whose strip index is
    the position modulo the number of elements (the layout of
    :class:`flexwing.aero.strips.StripTheory`)."""

    def __init__(self, models, group):
        base = models[0]
        if any(type(m) is not type(base) or m.constants != base.constants for m in models):
            raise ValueError("the models of a spanwise model must share their class and constants")
        super().__init__(base.polar, base.constants)
        self.base = base
        self.models = tuple(models)
        self.group = np.asarray(group, int)
        self._splits = {}  # batch size -> [(model, flat indices of its strips)]
        self.name = base.name
        self.n_states = base.n_states
        self.polar = StripPolars(self)

    def _split(self, n: int):
        got = self._splits.get(n)
        if got is None:
            g = self.group[np.arange(n) % self.group.size]
            got = self._splits[n] = [(m, np.flatnonzero(g == k)) for k, m in enumerate(self.models)]
        return got

    @staticmethod
    def _sub(inp: StripInput, idx) -> StripInput:
        return StripInput(U=inp.U[idx], b=inp.b[idx], alpha_34=inp.alpha_34[idx], theta_dot=inp.theta_dot[idx],
                          theta_geo=inp.theta_geo[idx])

    @staticmethod
    def _gather(n, parts):
        out = None
        for idx, val in parts:
            val = np.asarray(val)
            if out is None:
                out = np.empty((n,) + val.shape[1:], dtype=np.result_type(val, float))
            elif np.iscomplexobj(val) and not np.iscomplexobj(out):
                out = out.astype(complex)
            out[idx] = val
        return out

    def steady_state(self, inp):
        return self._gather(inp.n, [(i, m.steady_state(self._sub(inp, i))) for m, i in self._split(inp.n) if i.size])

    def state_derivative(self, x, inp):
        return self._gather(inp.n, [(i, m.state_derivative(x[i], self._sub(inp, i)))
                                    for m, i in self._split(inp.n) if i.size])

    def coefficients(self, x, inp):
        parts = [(i, m.coefficients(x[i], self._sub(inp, i))) for m, i in self._split(inp.n) if i.size]
        return tuple(self._gather(inp.n, [(i, c[j]) for i, c in parts]) for j in range(3))

    def __repr__(self) -> str:
        return f"SpanwiseModel({self.name!r}, {len(self.models)} polars)"


class StripPolars:
    """The static polar quantities of a spanwise model, strip by strip (flat batches as above)."""

    def __init__(self, model: SpanwiseModel):
        self._model = model

    def f_st(self, alpha):
        alpha = np.atleast_1d(np.asarray(alpha))
        parts = [(i, m.polar.f_st(alpha[i])) for m, i in self._model._split(alpha.size) if i.size]
        return self._model._gather(alpha.size, parts)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(m.polar.name for m in self._model.models)


MODELS = {"steady": Steady, "quasi-steady": QuasiSteady, "wagner": Wagner, "riso": RisoDynamicStall}
_ALIASES = {"quasi_steady": "quasi-steady", "quasisteady": "quasi-steady", "risoe": "riso",
            "hgm": "riso", "beddoes-leishman": "riso"}


def make_constants(**constants) -> IndicialConstants:
    unknown = sorted(set(constants) - set(CONSTANT_NAMES))
    if unknown:
        raise InputError(f"aero.{unknown[0]}", "unknown model constant", value=unknown[0],
                         hint="known: " + ", ".join(CONSTANT_NAMES))
    values = {}
    for k, v in constants.items():
        try:
            values[k] = float(v)
        except (TypeError, ValueError):
            raise InputError(f"aero.{k}", f"must be a number, got {v!r}", value=v) from None
    return IndicialConstants(**values)


def make_model(name: str, polar, **constants) -> AeroModel:
    """The model called ``name`` ("steady", "quasi-steady", "wagner", "riso") on ``polar`` (a
    :class:`Polar`, a built-in airfoil name or a polar file path) with the given constants."""
    key = str(name).strip().lower()
    key = _ALIASES.get(key, key)
    if key not in MODELS:
        raise InputError("aero.model", f"unknown aerodynamic model {name!r}", value=name,
                         hint="choose one of: " + ", ".join(MODELS))
    return MODELS[key](load_polar(polar), make_constants(**constants))
