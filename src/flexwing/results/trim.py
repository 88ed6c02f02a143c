"""Trimmed flight of a free aircraft (:func:`flexwing.analysis.trim.trim`)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from flexwing.model import Case
from flexwing.results.static import StaticResult


@dataclass(frozen=True, eq=False)
class TrimResult:
    """Steady level flight (or a steady pull-up at ``load_factor``) of the free aircraft at
    ``speed``, or, without a thrust to trim, its straight climb or glide: its attitude, the trimmed
    thrust and control deflections, the flight path angle, and the deformed structure
    (``equilibrium``).  ``alpha_deg`` is the pitch of the reference section against the free
    stream (nose-up); ``path_angle_deg`` the angle of the path above the horizontal (< 0: a
    descent; 0 in level flight), so the attitude above the horizon is their sum.  ``imbalance``
    holds the force (N) and moment (N m, about the reference point, in the axes of the flight:
    the air along +x) of the whole aircraft that no trim variable balances: ``Fy``, ``Mx`` and
    ``Mz`` (zero for a symmetric aircraft), ``Fx`` in a pull-up without a thrust to trim, ``Fz``
    when no control is trimmed; a converged trim has ``My`` = 0 to the solver's tolerance."""

    case: Case
    speed: float
    load_factor: float
    rigid: bool
    converged: bool
    iterations: int
    residual_norm: float
    message: str
    alpha_deg: float
    thrust: dict  # name -> N (every thrust, given or trimmed)
    controls: dict  # name -> deg (every control, trimmed or at its case deflection)
    equilibrium: StaticResult
    imbalance: dict = field(default_factory=dict)
    trimmed: tuple[str, ...] = ()  # the trim variables: "alpha", thrust and control names, "path_angle"
    pitch_rate: float = 0.0  # rad/s, nose-up (a pull-up)
    path_angle_deg: float = 0.0  # deg above the horizontal (< 0: a glide)

    @property
    def beam(self):
        return self.equilibrium.beam

    @property
    def state(self):
        return self.equilibrium.state

    @property
    def members(self):
        return self.equilibrium.members

    @property
    def deflections(self) -> np.ndarray:
        """The controls' deflections (rad) in the case's order."""
        return np.deg2rad([self.controls[n] for n in self.case.control_names()])

    @property
    def thrust_values(self) -> np.ndarray:
        return np.array([self.thrust[n] for n in self.case.thrust_names()], float)

    @property
    def gravity(self) -> np.ndarray:
        """The gravity vector (m/s^2) in the axes of this flight (turned by the path angle,
        :func:`flexwing.model.aircraft.path_gravity`): what a residual about this trim applies."""
        from flexwing.model.aircraft import path_gravity

        return np.array(path_gravity(self.beam.gravity, np.deg2rad(self.path_angle_deg)))

    @property
    def glide_ratio(self) -> float | None:
        """Lift over drag of a glide, 1 / tan(-gamma) (None unless the path descends)."""
        return 1.0 / float(np.tan(np.deg2rad(-self.path_angle_deg))) if self.path_angle_deg < 0 else None

    @property
    def sink_rate(self) -> float:
        """The speed of descent (m/s; < 0: a climb), U sin(-gamma)."""
        return float(self.speed * np.sin(np.deg2rad(-self.path_angle_deg)))


from flexwing.results.flutter import FlutterResult  # noqa: E402  (below the trim result it extends)


@dataclass(frozen=True, eq=False)
class StabilityResult(FlutterResult):
    """Eigenvalues of the free aircraft about trim versus speed
    (:func:`flexwing.analysis.flight.stability_sweep`): a :class:`FlutterResult` whose branches are
    named (``branch_kinds``: phugoid, short period, dutch roll, roll, spiral, body-freedom, or an
    elastic kind) and the trims it was linearised about."""

    trims: tuple = ()
    rigid: bool = False
