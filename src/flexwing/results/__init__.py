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

from flexwing.results.flutter import FlutterResult, SpeedPoint
from flexwing.results.gust import DiscreteGust, GustResponse, TunedGust, Turbulence
from flexwing.results.history import InitialCondition, TimeHistory
from flexwing.results.limit_cycle import BifurcationPoint, BifurcationResult, LimitCycle
from flexwing.results.limit_cycle_branch import HopfPoint, LimitCycleBranch, Orbit
from flexwing.results.section import SectionResult
from flexwing.results.static import MemberShape, ModalResult, Mode, StaticResult
from flexwing.results.sweep import SweepResult

__all__ = ["BifurcationPoint", "BifurcationResult", "DiscreteGust", "FlutterResult", "GustResponse", "HopfPoint",
           "InitialCondition", "LimitCycle", "LimitCycleBranch", "MemberShape", "ModalResult", "Mode", "Orbit",
           "SectionResult", "SpeedPoint", "StaticResult", "SweepResult", "TimeHistory", "TunedGust", "Turbulence"]
