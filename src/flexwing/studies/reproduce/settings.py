"""The two resolutions of ``flexwing reproduce``: the full run and the coarse ``--quick`` one.

Both use the shipped cases unchanged except for what is listed here: ``elements`` (None keeps
the case's own mesh) and the grids of speeds, store positions and prestress speeds.  Every
field enters the run's fingerprint, so ``--resume`` never mixes pieces of different settings.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass


def _grid(start: float, stop: float, step: float) -> tuple[float, ...]:
    n = int(round((stop - start) / step)) + 1
    return tuple(round(start + k * step, 10) for k in range(n))


@dataclass(frozen=True)
class Settings:
    quick: bool
    elements: int | None  # beam elements of every wing (None: the case's own, 20)
    flutter_speeds: tuple[float, ...]  # m/s, the eigenvalue sweeps of every approach
    flutter_tolerance: float  # m/s, refinement of each crossing
    path_speeds: tuple[float, ...]  # m/s, static equilibrium paths (Figs. 6-7)
    modal_speeds: tuple[float, ...]  # m/s, in vacuo modes about the equilibrium (Fig. 7c)
    store_etas: tuple[float, ...]  # span fractions of the store (Fig. 7d)
    u0_grid: tuple[float, ...]  # m/s, prestress speeds of the incremental approach (Fig. 9d)
    n_modes: int  # modes computed for Table 1
    section_cycles: int  # harmonic pitch cycles (Fig. 4)
    section_steps_per_cycle: int
    section_dt: float  # s, Mexican hat time step (Fig. 5)
    lco_case: str  # role (reproduce.analyses.CASE_NAMES) of the wing of the post-flutter limit cycles
    branch_speeds: tuple[float, float]  # m/s, range of the Hopf search and of the limit-cycle branch
    branch_orbits: int  # orbits of the branch by continuation, at most
    # time-marching checks of the branch (all at the step lco_dt):
    lco_speeds: tuple[float, ...]  # m/s, runs started on the stable cycle (orbit_at) ...
    lco_t_end: float  # s, ... and their length
    lco_dt: float  # s
    lco_start_speed: float  # m/s, a run from the static equilibrium plus lco_start_perturbation ...
    lco_start_perturbation: str  # (flexwing.analysis.excitation.Perturbation)
    lco_start_t_end: float  # s, ... and its length
    lco_threshold_speed: float  # m/s, runs from just inside and outside the unstable orbit nearest this speed ...
    lco_threshold_scales: tuple[float, float]  # deviation from the equilibrium x scale (inside, outside)
    lco_threshold_t_end: float  # s, ... and their length

    def fingerprint(self, extra: dict | None = None) -> str:
        doc = {"settings": asdict(self), **(extra or {})}
        return hashlib.sha256(json.dumps(doc, sort_keys=True, default=str).encode()).hexdigest()[:16]


FULL = Settings(
    quick=False,
    elements=None,
    flutter_speeds=_grid(1.0, 45.0, 1.0),
    flutter_tolerance=0.01,
    path_speeds=_grid(0.0, 40.0, 1.0),
    modal_speeds=_grid(0.0, 40.0, 5.0),
    store_etas=_grid(0.0, 1.0, 0.05),
    u0_grid=_grid(5.0, 40.0, 2.5),
    n_modes=10,
    section_cycles=6,
    section_steps_per_cycle=360,
    section_dt=0.05,
    lco_case="naca0012",
    branch_speeds=(28.0, 31.0),
    branch_orbits=20,
    lco_speeds=(30.0, 30.2, 30.4),
    lco_t_end=1.0,
    lco_dt=1e-3,
    lco_start_speed=30.2,
    lco_start_perturbation="tip-twist-deg=30",
    lco_start_t_end=4.0,
    lco_threshold_speed=28.8,
    lco_threshold_scales=(0.97, 1.03),
    lco_threshold_t_end=1.5,
)

QUICK = Settings(
    quick=True,
    elements=8,
    flutter_speeds=_grid(5.0, 45.0, 5.0),
    flutter_tolerance=0.05,
    path_speeds=_grid(0.0, 40.0, 5.0),
    modal_speeds=_grid(0.0, 40.0, 10.0),
    store_etas=_grid(0.0, 1.0, 0.25),
    u0_grid=(10.0, 20.0, 30.0),
    n_modes=10,
    section_cycles=3,
    section_steps_per_cycle=120,
    section_dt=0.2,
    lco_case="naca0012",
    branch_speeds=(28.0, 31.0),
    branch_orbits=11,
    lco_speeds=(30.2,),
    lco_t_end=0.5,
    lco_dt=1e-3,
    lco_start_speed=30.2,
    lco_start_perturbation="tip-twist-deg=30",
    lco_start_t_end=0.5,
    lco_threshold_speed=28.8,
    lco_threshold_scales=(0.97, 1.03),
    lco_threshold_t_end=0.6,
)


def settings_for(quick: bool) -> Settings:
    return QUICK if quick else FULL


#: seconds each piece takes on an idle 2-core machine (measured; only for the time-left estimate
#: of the progress lines, never part of a result)
TYPICAL_S = {
    False: {"table1": 1.6, "fig03": 1.3, "fig04": 1.9, "fig05": 1.5, "fig06": 2.4, "fig07ab": 1.3, "fig07d": 0.6,
            "fig08": 0.9, "flutter": 4.8, "fig07c": 0.4, "fig09abc": 0.9, "fig09d": 6.6, "fig10": 1.6, "lco_branch": 63.0,
            "pazy": 25.0, "summary": 0.0},
    True: {"table1": 1.4, "fig03": 1.2, "fig04": 2.3, "fig05": 1.3, "fig06": 1.6, "fig07ab": 0.7, "fig07d": 0.5,
           "fig08": 1.2, "flutter": 1.6, "fig07c": 0.4, "fig09abc": 1.4, "fig09d": 0.4, "fig10": 1.2, "lco_branch": 14.7,
           "pazy": 8.0, "summary": 0.0},
}
