"""With the lifting line on, the linearised system is the tangent of the marched equations.

The induced angles are eliminated inside the residual (flexwing.aero.induced), so both the
eigen analysis (linearisation by complex step through the elimination) and time marching (the
induced angles follow the current shape at every step) see the same equations.  A small
perturbation along the least stable eigenvector must then grow or decay at that eigenvalue's rate
and oscillate at its frequency.  Tolerances (issue): 0.5 % in frequency, 5 % in rate; the scheme's
own mismatch at 64 steps per period is 0.08 % in frequency and 0.2-1 % in rate (see
test_transient_linear.py, whose procedure this is).

Wing: Tang & Dowell's wing with tip store and the NACA 0012 of the experiment, root angle 1 deg
(``tang_dowell_naca0012``, riso, gravity, modal damping; D. Tang & E.H. Dowell, AIAA J. 39(8),
2001), with [aero] induced = "lifting-line": its twist mode (22 Hz) flutters at 29.2 m/s about the
nonlinear equilibrium (eigen analysis, this code; 29.3 m/s with strip theory).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from test_transient_linear import _case, march_mode  # the procedure of the strip-theory check


def _lifting_line():
    case = _case("tang_dowell_naca0012")
    return replace(case, aero=replace(case.aero, induced="lifting-line"))


@pytest.mark.parametrize("U", [26.0, pytest.param(34.0, marks=pytest.mark.slow)], ids=["below", "above"])
def test_rate_and_frequency_with_the_lifting_line(U):
    """Measured: at 26 m/s the marched rate is -0.2692 against the eigenvalue's -0.2704 1/s
    (0.46 %), the frequency 141.46 against 141.57 rad/s (0.08 %); at 34 m/s 0.7498 against 0.7530
    1/s (0.44 %) and 135.84 against 135.95 rad/s (0.08 %)."""
    sigma, omega, s = march_mode(_lifting_line(), U, max_omega=300.0)
    assert np.sign(sigma) == np.sign(s.real) == (1 if U > 29.2 else -1)
    assert omega == pytest.approx(s.imag, rel=0.005)
    assert sigma == pytest.approx(s.real, rel=0.05)
