"""What a sweep computes at each point: the analyses that can be swept and their outputs.

``Modes``, ``Static``, ``Flutter`` and ``Simulate`` are small frozen dataclasses; calling one on a case
returns ``(values, message)`` (output name -> value) or raises ``ConvergenceError``.
"""

from __future__ import annotations

from dataclasses import MISSING, asdict, dataclass, fields
from typing import ClassVar, Optional

import numpy as np

from flexwing.errors import ConvergenceError, InputError
from flexwing.results.sweep import Output
from flexwing.model import Case

__all__ = ["ANALYSES", "Flutter", "Modes", "Output", "Simulate", "Static", "analysis_named", "available"]


@dataclass(frozen=True)
class Modes:
    """The ``n`` lowest natural modes (about the static equilibrium unless ``undeformed``)."""

    n: int = 6
    undeformed: bool = False
    name: ClassVar[str] = "modes"

    def __post_init__(self):
        from flexwing.errors import whole_number

        whole_number(self.n, "--n")

    def outputs(self) -> tuple[Output, ...]:
        r = range(1, self.n + 1)
        return (Output("frequency_hz", tuple(f"f{i}_hz" for i in r), axis="mode"),
                Output("kind", tuple(f"kind{i}" for i in r), "str", axis="mode"),
                Output("order", tuple(f"order{i}" for i in r), "int", axis="mode"))

    def __call__(self, case: Case) -> tuple[dict, str]:
        from flexwing.analysis.modal import solve_modes

        res = solve_modes(case, n=self.n, undeformed=self.undeformed)
        pad = self.n - len(res.modes)  # a mesh with fewer degrees of freedom than n
        return {"frequency_hz": [m.frequency_hz for m in res.modes] + [np.nan] * pad,
                "kind": [m.kind for m in res.modes] + [""] * pad,
                "order": [m.order for m in res.modes] + [-1] * pad}, ""


@dataclass(frozen=True)
class Static:
    """Static (aero)elastic equilibrium at ``speed`` (default: each case's flight.speed)."""

    speed: Optional[float] = None
    linear_structure: bool = False
    name: ClassVar[str] = "static"

    def outputs(self) -> tuple[Output, ...]:
        return (Output("tip_displacement", ("tip_ux_m", "tip_uy_m", "tip_uz_m"), axis="component"),
                Output("tip_twist_deg", ("tip_twist_deg",)))

    def __call__(self, case: Case) -> tuple[dict, str]:
        from flexwing.analysis.static import solve_static

        res = solve_static(case, speed=self.speed, linear_structure=self.linear_structure)
        if not res.converged:
            raise ConvergenceError(f"static equilibrium did not converge: reached load level {res.load_level:.4g}, "
                                   f"residual {res.residual_norm:.3e} ({res.message})", result=res)
        return {"tip_displacement": [float(v) for v in res.tip_displacement],
                "tip_twist_deg": res.tip_twist_deg}, ""


@dataclass(frozen=True)
class Flutter:
    """Flutter and divergence speeds along ``speeds`` (m/s) by ``approach``; none found = NaN."""

    speeds: tuple[float, ...]
    approach: str = "nonlinear"
    u0: Optional[float] = None
    n_modes: int = 8
    tolerance: float = 0.01
    name: ClassVar[str] = "flutter"

    def __post_init__(self):
        from flexwing.analysis.flutter import APPROACHES

        object.__setattr__(self, "speeds", tuple(float(u) for u in self.speeds))
        if len(self.speeds) < 2:
            raise InputError("--speeds", "a flutter sweep needs at least two speeds", hint="e.g. --speeds 5:45:41")
        if self.approach not in APPROACHES:
            raise InputError("--approach", f"unknown approach {self.approach!r}",
                             hint=f"allowed: {', '.join(APPROACHES)}")
        if self.approach == "incremental" and self.u0 is None:
            raise InputError("--u0", "the incremental approach needs the prestress speed U0", hint="e.g. --u0 20")
        from flexwing.analysis.flutter import check_sweep_speeds
        from flexwing.errors import is_number, whole_number

        check_sweep_speeds(self.speeds, "--speeds")
        whole_number(self.n_modes, "--modes")
        if not (is_number(self.tolerance) and np.isfinite(self.tolerance) and self.tolerance > 0):
            raise InputError("--tolerance", "must be a finite number > 0 (m/s)", value=self.tolerance)
        if self.u0 is not None and not (is_number(self.u0) and np.isfinite(self.u0) and self.u0 >= 0):
            raise InputError("--u0", "must be a finite number >= 0 (m/s)", value=self.u0)

    def outputs(self) -> tuple[Output, ...]:
        return (Output("flutter_speed", ("flutter_speed_m_s",)),
                Output("flutter_frequency_hz", ("flutter_frequency_hz",)),
                Output("flutter_mode", ("flutter_mode",), "str"),
                Output("divergence_speed", ("divergence_speed_m_s",)))

    def __call__(self, case: Case) -> tuple[dict, str]:
        from flexwing.analysis.flutter import flutter_sweep

        res = flutter_sweep(case, self.speeds, approach=self.approach, u0=self.u0, n_modes=self.n_modes,
                            tolerance=self.tolerance)
        none = lambda v: np.nan if v is None else float(v)  # noqa: E731
        return {"flutter_speed": none(res.flutter_speed), "flutter_frequency_hz": none(res.flutter_frequency_hz),
                "flutter_mode": res.flutter_mode or "", "divergence_speed": none(res.divergence_speed)}, \
            "; ".join(res.messages)


@dataclass(frozen=True)
class Simulate:
    """Time marching at ``speed`` to ``t_end`` from the equilibrium plus ``perturbation``
    (``"tip-velocity=0.1"``, ...): the tip's flap and twist range over the last ``window`` fraction
    of the run (a limit cycle's peak-to-peak amplitude, or ~0 if the motion decays)."""

    speed: float
    t_end: float
    dt: float
    perturbation: tuple[str, ...] = ()
    window: float = 0.25
    name: ClassVar[str] = "simulate"

    def __post_init__(self):
        object.__setattr__(self, "perturbation", tuple(self.perturbation))
        _require(self.name)
        if not 0 < self.window <= 1:
            raise InputError("window", f"must be in (0, 1], got {self.window}", value=self.window)

    def outputs(self) -> tuple[Output, ...]:
        return (Output("tip_uz_range", ("tip_uz_range_m",)), Output("tip_twist_range", ("tip_twist_range_deg",)),
                Output("tip_uz_final", ("tip_uz_final_m",)))

    def __call__(self, case: Case) -> tuple[dict, str]:
        from flexwing.analysis.transient import simulate

        hist = simulate(case, speed=self.speed, t_end=self.t_end, dt=self.dt, perturbation=self.perturbation or None)
        if not hist.converged:
            raise ConvergenceError(f"time marching stopped at t = {hist.t[-1]:.4g} s: {hist.message}")
        t = np.asarray(hist.t)
        late = t >= t[-1] - self.window * (t[-1] - t[0])
        uz = np.asarray(hist.tip_displacement)[:, 2]
        tw = np.asarray(hist.tip_twist_deg)
        return {"tip_uz_range": float(np.ptp(uz[late])), "tip_twist_range": float(np.ptp(tw[late])),
                "tip_uz_final": float(uz[-1])}, ""


ANALYSES = {cls.name: cls for cls in (Modes, Static, Flutter, Simulate)}


def available(name: str) -> bool:
    """Whether the analysis ``name`` can run in this installation."""
    if name != "simulate":
        return name in ANALYSES
    import importlib.util

    try:
        return importlib.util.find_spec("flexwing.analysis.transient") is not None
    except ImportError:
        return False


def _require(name: str) -> None:
    if not available(name):
        raise InputError("--analysis", f"{name} is not available in this version of flexwing "
                         "(it has no time marching, flexwing.analysis.transient)",
                         hint="sweep modes, static or flutter instead")


_OPTION = {"n_modes": "--modes", "perturbation": "--perturb"}  # command-line names that differ


def _option(field_name: str) -> str:
    return _OPTION.get(field_name, "--" + field_name.replace("_", "-"))


def analysis_named(name: str, **options):
    """The analysis for a command-line name (``modes``, ``static``, ``flutter``, ``simulate``)
    with the given options (the others keep their defaults)."""
    if name not in ANALYSES:
        raise InputError("--analysis", f"unknown analysis {name!r}", value=name, hint=f"allowed: {', '.join(ANALYSES)}")
    _require(name)
    cls = ANALYSES[name]
    known = {f.name for f in fields(cls)}
    for k in options:
        if k not in known:
            hint = ("vary flight.speed to take the modes about the equilibrium at each speed"
                    if name == "modes" and k == "speed" else None)
            raise InputError(_option(k), f"is not an option of a {name} sweep", hint=hint)
    missing = [_option(f.name) for f in fields(cls) if f.default is MISSING and f.name not in options]
    if missing:
        raise InputError(missing[0], f"a {name} sweep needs {', '.join(missing)}")
    return cls(**options)


def _describe(analysis) -> dict:
    return {"name": analysis.name, **asdict(analysis)}
