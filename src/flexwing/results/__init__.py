"""Result types: arrays plus converged / iterations / message.  Results never plot or save
themselves (see :mod:`flexwing.plot` and :mod:`flexwing.io`); they sit below the analyses that
make them and import nothing above the solvers.

- :mod:`flexwing.results.static` -- static equilibria and paths, members' shapes, modes;
- :mod:`flexwing.results.flutter` -- eigenvalues versus speed, flutter and divergence;
- :mod:`flexwing.results.history` -- time histories and the start of a run;
- :mod:`flexwing.results.limit_cycle` -- limit cycles found in a record, bifurcation diagrams;
- :mod:`flexwing.results.limit_cycle_branch` -- branches of limit cycles by continuation;
- :mod:`flexwing.results.gust` -- gust frequency responses, turbulence, tuned discrete gusts;
- :mod:`flexwing.results.section` -- two-dimensional section runs;
- :mod:`flexwing.results.sweep` -- parameter sweeps.
"""

_WHERE = {"FlutterResult": "flutter", "SpeedPoint": "flutter", "DiscreteGust": "gust", "GustResponse": "gust",
          "TunedGust": "gust", "Turbulence": "gust", "InitialCondition": "history", "TimeHistory": "history",
          "BifurcationPoint": "limit_cycle", "BifurcationResult": "limit_cycle", "LimitCycle": "limit_cycle",
          "HopfPoint": "limit_cycle_branch", "LimitCycleBranch": "limit_cycle_branch", "Orbit": "limit_cycle_branch",
          "SectionResult": "section", "MemberShape": "static", "ModalResult": "static", "Mode": "static",
          "StaticResult": "static", "SweepResult": "sweep"}

__all__ = sorted(_WHERE)


def __getattr__(name: str):
    """The result types, each imported from its module when first asked for (a static solve
    does not load the time histories' integrator)."""
    module = _WHERE.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
