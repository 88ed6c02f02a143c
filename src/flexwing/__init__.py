"""flexwing: nonlinear aeroelastic analysis of flexible high-aspect-ratio wings.

Geometrically exact (special Cosserat) beam, strip-theory unsteady aerodynamics with
the Risø Beddoes-Leishman dynamic stall model, static aeroelastic equilibrium,
modes about the deformed state, flutter by the four approaches of Arena,
Lacarbonara & Marzocca (AIAA 2011-1916), nonlinear time marching, and branches of
limit cycles by continuation.

Heavy modules are imported lazily so that ``import flexwing`` stays fast.
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

_LAZY = {
    "load_case": "flexwing.io.case_file",
    "loads_case": "flexwing.io.case_file",
    "solve_static": "flexwing.analysis.static",
    "solve_modes": "flexwing.analysis.modal",
    "static_path": "flexwing.analysis.static",
    "flutter_sweep": "flexwing.analysis.flutter",
    "modes_sweep": "flexwing.analysis.flutter",
    "simulate": "flexwing.analysis.transient",
    "bifurcation_sweep": "flexwing.studies.bifurcation",
    "trim": "flexwing.analysis.trim",
    "trim_path": "flexwing.analysis.trim",
    "stability_sweep": "flexwing.analysis.flight",
    "lco_continuation": "flexwing.analysis.periodic",
    "gust_response": "flexwing.analysis.gust_response",
    "tuned_gust": "flexwing.analysis.gust_response",
    "load_polar": "flexwing.aero.polar",
    "run_section": "flexwing.analysis.section",
    "sweep": "flexwing.studies.sweep",
    "Case": "flexwing.model",
    "InputError": "flexwing.errors",
    "ConvergenceError": "flexwing.errors",
}

__all__ = sorted(_LAZY) + ["__version__"]


def __getattr__(name: str):
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'flexwing' has no attribute {name!r}")
