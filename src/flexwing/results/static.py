"""Static equilibria and natural modes."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

from flexwing.model import Case


@dataclass(frozen=True, eq=False)
class StaticResult:
    """Static (aero)elastic equilibrium of the structure.  ``tip_*`` are the end (eta = 1) of the
    first member; :meth:`member` gives any member's."""

    case: Case
    beam: object  # flexwing.structure.mesh.BeamModel
    state: object  # flexwing.structure.beam.BeamState
    speed: float
    converged: bool
    iterations: int
    residual_norm: float
    load_level: float
    message: str = ""
    linear_structure: bool = False
    strips: Optional[Mapping] = None  # aerodynamic strip quantities at the equilibrium, if any

    @property
    def positions(self) -> np.ndarray:
        return np.asarray(self.state.x).real

    @property
    def displacements(self) -> np.ndarray:
        return self.positions - self.beam.X0

    @property
    def tip_position(self) -> np.ndarray:
        return self.positions[self.beam.tip_node]

    @property
    def tip_displacement(self) -> np.ndarray:
        return self.displacements[self.beam.tip_node]

    @property
    def twist(self) -> np.ndarray:
        """Nose-up elastic twist (rad) of every node's section."""
        from flexwing.structure.beam import section_twist

        return np.array([section_twist(self.beam, self.state, i) for i in range(self.beam.n_node)])

    @property
    def tip_twist_deg(self) -> float:
        from flexwing.structure.beam import section_twist

        return float(np.rad2deg(section_twist(self.beam, self.state)))

    @property
    def tip_rotation(self) -> np.ndarray:
        """Rotation vector (rad, global axes) of the tip section relative to the reference."""
        from flexwing.structure.rotations import rotvec_from_quat

        return rotvec_from_quat(np.asarray(self.state.p[self.beam.tip_node]).real)

    def member(self, name: str | None = None) -> "MemberShape":
        """The deformed shape of one member (None: the first): eta, displacements, twist."""
        from flexwing.structure.beam import section_twist

        m = self.beam.member(name)
        twist = np.array([section_twist(self.beam, self.state, int(i)) for i in m.nodes])
        return MemberShape(m.name, m.eta.copy(), self.displacements[m.nodes], np.rad2deg(twist))

    @property
    def members(self) -> tuple["MemberShape", ...]:
        return tuple(self.member(m.name) for m in self.beam.members)


class StripQuantities(Mapping):
    """The strip quantities of an equilibrium (a read-only dict: name -> array per strip), computed
    when first read: a path or a flutter sweep solves many equilibria whose strips are never looked
    at.  ``compute`` is called once and returns the dict; a copy (``pickle``, ``copy``) is the plain
    dict."""

    __slots__ = ("_compute", "_values")

    def __init__(self, compute: Callable[[], dict]):
        self._compute = compute
        self._values = None

    def _get(self) -> dict:
        if self._values is None:
            self._values = self._compute()
            self._compute = None  # (the residual it holds is no longer needed)
        return self._values

    def __getitem__(self, key):
        return self._get()[key]

    def __iter__(self):
        return iter(self._get())

    def __len__(self):
        return len(self._get())

    def __repr__(self):
        return repr(self._get())

    def __reduce__(self):
        return dict, (dict(self._get()),)


@dataclass(frozen=True, eq=False)
class MemberShape:
    """A member's deformed shape: at its nodes (root to tip), arc-length fraction, displacement
    (global axes, m) and nose-up elastic twist (deg)."""

    name: str
    eta: np.ndarray
    displacement: np.ndarray
    twist_deg: np.ndarray

    @property
    def tip_displacement(self) -> np.ndarray:
        return self.displacement[-1]

    @property
    def tip_twist_deg(self) -> float:
        return float(self.twist_deg[-1])


@dataclass(frozen=True, eq=False)
class Mode:
    frequency_hz: float
    kind: str  # flap | lag | twist | axial
    order: int  # 1-based order within its kind
    shape: np.ndarray  # (n_node, 6) nodal [translation, rotation], max |translation| = 1
    energy_fractions: dict = field(default_factory=dict)
    damping_ratio: float = 0.0


@dataclass(frozen=True, eq=False)
class ModalResult:
    modes: tuple[Mode, ...]
    equilibrium: Optional[StaticResult]
    undeformed: bool
    beam: object = None  # the BeamModel the shapes live on

    @property
    def frequencies_hz(self) -> np.ndarray:
        return np.array([m.frequency_hz for m in self.modes])

    def first(self, kind: str, order: int = 1) -> Mode:
        for m in self.modes:
            if m.kind == kind and m.order == order:
                return m
        raise KeyError(f"no {kind} mode of order {order} among the {len(self.modes)} computed")
