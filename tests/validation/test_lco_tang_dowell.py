"""Post-flutter limit cycles of the Tang & Dowell wing with the Risø dynamic stall model.

References:
  D. Tang, E. H. Dowell, "Experimental and theoretical study on aeroelastic response of
  high-aspect-ratio wings", AIAA Journal 39(8), 1430-1441, 2001: above the flutter speed the
  wing with tip store settles into limit-cycle oscillations bounded by stall.
  A. Arena, W. Lacarbonara, P. Marzocca, AIAA 2011-1916: the same wing, Risø dynamic stall
  (post-flutter results announced, not published there).

Issue acceptance: above the flutter speed the response settles into a bounded limit cycle
(dynamic stall limits it) and its amplitude grows with speed.  No published amplitude is
asserted (none is published for this model); the assertion is qualitative.

Finding (kept as an expected failure until the aerodynamics or the coupling change): with the
shipped ``tang_dowell_naca0012`` case (tip store, NACA 0012, root 1 deg; flutter of the 21 Hz
twist mode at about 30 m/s about the nonlinear equilibrium) the twist oscillation grows through
stall (x4 -> 0) to more than 50 deg and the run stops on NaN, at every speed tried between
31 and 40 m/s; ``quasi-steady`` does the same, faster; ``wagner`` (no stall) is bounded near
20 deg by the geometric nonlinearity.  Small-amplitude growth matches the eigenvalues (see
tests/verification/test_transient_linear.py), so the scheme is not the cause.
"""

from __future__ import annotations

import numpy as np
import pytest

from flexwing.analysis.transient import simulate
from flexwing.io.case_file import load_case, shipped_cases


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="riso does not bound the twist flutter of the Tang & Dowell wing: the "
                                       "twist grows through stall beyond 50 deg (see the module docstring)")
def test_post_flutter_response_is_a_bounded_limit_cycle_growing_with_speed():
    case = load_case(shipped_cases()["tang_dowell_naca0012"])
    amplitudes = []
    for U in (34.0, 38.0):
        h = simulate(case, speed=U, t_end=1.5, dt=1e-3, perturbation="tip-twist-deg=8")
        assert h.converged, h.message
        assert np.abs(h.tip_twist_deg).max() < 30.0  # bounded (stall at about 14 deg of incidence)
        lc = h.limit_cycle(window=0.4)
        assert lc.detected, lc
        amplitudes.append(lc.amplitude_twist_deg)
    assert amplitudes[1] > amplitudes[0]
