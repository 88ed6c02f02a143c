"""Strip aerodynamics: static polars and unsteady models (steady, quasi-steady, Wagner, Risø).

- :mod:`flexwing.aero.polar` -- polars (reading, extension to +-180 deg, smooth complex-safe
  interpolation) and the Risø quantities alpha0, CLa, CD0, CM0, f_st, CL_fs, x_st;
- :mod:`flexwing.aero.models` -- the models, vectorised over strips, complex-step safe;
- :mod:`flexwing.aero.cubic` -- the piecewise cubic evaluator behind them;
- :mod:`flexwing.aero.polar_io` -- polar files.
"""

from flexwing.aero.models import (AeroModel, IndicialConstants, QuasiSteady, RisoDynamicStall, Steady,
                                  StripInput, Wagner, make_model)
from flexwing.aero.polar import FlatPlatePolar, Polar, load_polar

__all__ = ["AeroModel", "FlatPlatePolar", "IndicialConstants", "Polar", "QuasiSteady", "RisoDynamicStall",
           "Steady", "StripInput", "Wagner", "load_polar", "make_model"]
