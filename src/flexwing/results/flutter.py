"""Frequencies and damping versus airspeed (:func:`flexwing.analysis.flutter.flutter_sweep`):
the eigenvalues at each speed, the tracked branches, flutter and divergence, and every crossing of
the imaginary axis along the sweep (the onset and offset of a hump mode)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from flexwing.solvers.eigen import Eigen

#: |Im s| / |s| below which an eigenvalue counts as real (the sweeps, their labels and plots)
REAL_TOL = 1e-6


@dataclass(frozen=True, eq=False)
class SpeedPoint:
    speed: float
    eigen: Eigen
    equilibrium: object | None  # StaticResult or None (linear approach)


@dataclass(frozen=True)
class Crossing:
    """An oscillatory branch crossing the imaginary axis: ``kind`` "onset" (it becomes unstable as the
    speed rises) or "offset" (stable again), at ``speed`` (m/s) and ``frequency_hz``; ``mode`` the
    branch's kind (as ``flutter_mode``), ``branch`` its index among the tracked branches (from 1) and
    ``order`` its mode's order within its kind; ``refined``: to the sweep's speed tolerance (else
    interpolated linearly between the two speeds around it)."""

    speed: float
    frequency_hz: float
    mode: str
    kind: str
    branch: int
    order: int = 1
    refined: bool = True

    def as_dict(self) -> dict:
        return {"speed": self.speed, "frequency_hz": self.frequency_hz, "mode": self.mode, "kind": self.kind,
                "branch": self.branch, "order": self.order, "refined": self.refined}


@dataclass(frozen=True, eq=False)
class FlutterResult:
    approach: str
    u0: Optional[float]
    points: tuple[SpeedPoint, ...]
    branches: np.ndarray  # (n_speed, n_branch) complex eigenvalues of the tracked modes
    branch_kinds: tuple[str, ...]
    branch_orders: tuple[int, ...]
    flutter_speed: Optional[float]
    flutter_frequency_hz: Optional[float]
    flutter_mode: Optional[str]
    divergence_speed: Optional[float]
    flutter_equilibrium: object | None = None
    flutter_vector: Optional[np.ndarray] = None
    failed_speeds: tuple[float, ...] = ()
    messages: tuple[str, ...] = field(default_factory=tuple)
    lift_deficiency: str = "jones"
    crossings: tuple[Crossing, ...] = ()  # every onset and offset along the sweep, by speed

    @property
    def speeds(self) -> np.ndarray:
        return np.array([p.speed for p in self.points])

    @property
    def frequency_hz(self) -> np.ndarray:
        return np.abs(self.branches.imag) / (2 * np.pi)

    @property
    def damping_ratio(self) -> np.ndarray:
        return -self.branches.real / np.maximum(np.abs(self.branches), 1e-300)

    @property
    def oscillatory(self) -> np.ndarray:
        """Per branch: oscillatory (complex) at some speed of the sweep; False for a branch that
        stays real (an overdamped or divergence root, followed beside the modes)."""
        b = self.branches
        return (np.abs(b.imag) > REAL_TOL * np.maximum(np.abs(b), 1.0)).any(axis=0)

    def branch_labels(self) -> list[str]:
        """A unique label per branch: ``"flap 1"``; a branch that stays real gets ``" (real)"``, and a
        label met again a number (``"flap 2 #2"``)."""
        osc = self.oscillatory
        out, seen = [], set()
        for j, (k, o) in enumerate(zip(self.branch_kinds, self.branch_orders)):
            lab = f"{k} {o}" + ("" if osc[j] else " (real)")
            base, n = lab, 2
            while lab in seen:
                lab, n = f"{base} #{n}", n + 1
            seen.add(lab)
            out.append(lab)
        return out
