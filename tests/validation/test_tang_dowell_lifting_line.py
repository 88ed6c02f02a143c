"""Static paths of the Tang & Dowell wing with and without the lifting line, against the experiment.

Reference: D. Tang & E.H. Dowell, "Experimental and theoretical study on aeroelastic response of
high-aspect-ratio wings", AIAA J. 39(8), 1430-1441, 2001: tip flap displacement of the wing with its
tip store and the NACA 0012 surface at root angles 1.0 and 2.2 deg, measured; as digitised in
luizpancini/AeroBeams.jl, test/referenceData/TDWing/u3_1deg_exp.txt and
test/referenceData/TDWingAirspeedRange/u3_2_2deg_exp.txt (transcribed below, tokens unchanged).
The digitised points carry the figure's reading error, about 2 mm here.

Case: ``tang_dowell_naca0012`` (gravity on, steady polar in statics), strip theory and
[aero] induced = "lifting-line".  Measured (tip u_z, mm; strip / lifting line / test):

    1.0 deg, 10.1 m/s: -53.2 / -54.1 / -48.2     2.2 deg, 10.0 m/s: -48.3 / -50.3 / -53.1
             20.1 m/s: -39.3 / -43.7 / -42.1              20.0 m/s: -17.3 / -27.0 / -21.2
             30.1 m/s:  -9.8 / -22.7 / -18.3              30.0 m/s:  46.6 /  19.6 /  38.6
             33.0 m/s:   3.4 / -13.7 /   0.6              35.1 m/s:  94.8 /  55.5 /  98.1

The lifting line lowers the tip at every speed, by a few mm at 10 m/s and by 17 mm (1 deg, 33 m/s)
and 39 mm (2.2 deg, 35 m/s) at the highest speeds: with 10-15 % less lift the wing stays nearer its
weight's sag.  Against this test strip theory is the closer over all (rms 4.5 and 10.2 mm against 8.1
and 19.5 mm), the lifting line at 2.2 deg between 15 and 28 m/s: the wing carries a slender tip body
(the store), which may hold the tip's lift as an end plate would, and neither model has it;
docs/three-dimensional-aerodynamics.md.
"""

from __future__ import annotations

import numpy as np
import pytest

from flexwing.analysis.static import static_path
from flexwing.io.case_file import load_case, set_case_values

# (U m/s, tip u3 m), Tang & Dowell (2001) experiment via AeroBeams.jl reference data
EXPERIMENT = {
    1.0: ((1.0060e+01, -4.8192e-02), (1.5072e+01, -4.5498e-02), (2.0052e+01, -4.2100e-02),
          (2.4080e+01, -3.4174e-02), (2.6046e+01, -2.7695e-02), (2.8124e+01, -2.3430e-02),
          (3.0122e+01, -1.8292e-02), (3.2055e+01, -1.0093e-03), (3.3038e+01, 6.0303e-04)),
    2.2: ((9.9671e+00, -5.3102e-02), (1.5000e+01, -4.1192e-02), (1.9992e+01, -2.1197e-02),
          (2.4017e+01, -1.7665e-03), (2.6003e+01, 5.0249e-03), (2.8042e+01, 1.2190e-02),
          (2.9986e+01, 3.8637e-02), (3.1555e+01, 4.0139e-02), (3.2062e+01, 5.6875e-02),
          (3.3054e+01, 6.6709e-02), (3.4099e+01, 7.6418e-02), (3.5075e+01, 9.8133e-02)),
}


def tip_path(aoa, induced):
    case = set_case_values(load_case("tang_dowell_naca0012"), [("flight.root_aoa_deg", aoa), ("aero.induced", induced)])
    U = [u for u, _ in EXPERIMENT[aoa]]
    path = static_path(case, [0.0] + U)
    assert all(r.converged for r in path)
    return np.array([r.tip_displacement[2] for r in path[1:]])


@pytest.fixture(scope="module", params=[1.0, 2.2], ids=["1deg", "2.2deg"])
def paths(request):
    aoa = request.param
    return aoa, tip_path(aoa, "none"), tip_path(aoa, "lifting-line"), np.array([w for _, w in EXPERIMENT[aoa]])


def test_lifting_line_lowers_the_tip_at_every_speed(paths):
    """The change strip -> lifting line is negative at every speed and grows with it: 1-2 mm at
    10 m/s, 17 mm (1 deg, 33 m/s) and 39 mm (2.2 deg, 35 m/s) at the highest speeds (less lift)."""
    aoa, strip, ll, _ = paths
    change = ll - strip
    assert np.all(change < 0.0)
    assert abs(change[0]) < 0.005 and abs(change[-1]) > 0.015
    assert np.all(np.diff(change) < 0.001)  # grows in size with the speed (to the digitising noise)


def test_both_against_the_experiment(paths):
    """rms difference from the test (m): strip theory 0.0045 (1 deg) and 0.0102 (2.2 deg), the
    lifting line 0.0081 and 0.0195; asserted within 0.006 / 0.012 (strip) and 0.010 / 0.022 (lifting
    line), strip theory the closer over the path.  Speed by speed the picture is mixed up to
    31.6 m/s (the lifting line is the closer at 24, 28 and 30 m/s at 1 deg, at 15, 26, 28 and
    31.6 m/s at 2.2 deg, where the test's tip rises by 26 mm between 28 and 30 m/s); from 32 m/s
    strip theory is the closer, by 8-40 mm at 2.2 deg."""
    aoa, strip, ll, exp = paths
    rms = lambda w: float(np.sqrt(np.mean((w - exp) ** 2)))  # noqa: E731
    assert rms(strip) < (0.006 if aoa == 1.0 else 0.012)
    assert rms(ll) < (0.010 if aoa == 1.0 else 0.022)
    assert rms(strip) < rms(ll)
    U = np.array([u for u, _ in EXPERIMENT[aoa]])
    assert np.all((np.abs(strip - exp) < np.abs(ll - exp))[U > 32.0])
