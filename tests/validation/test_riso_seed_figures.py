"""The seed's dynamic stall validation cases (qualitative statements only: no numbers are published).

A. Arena, W. Lacarbonara, P. Marzocca, "Nonlinear Aeroelastic Formulation for Flexible
High-Aspect Ratio Wings via Geometrically Exact Approach", AIAA 2011-1916, Section IV,
Figs. 4-5: the "NACA 6315" section (the airfoil of Hansen, Gaunaa & Madsen, Risø-R-1354(EN),
2004, Fig. 9; shipped as ``naca6315``), T_u = 1 s, tau_p = 1.7, tau_f = 3.

Fig. 4, harmonic pitch alpha_m +- 4 deg, k = 0.1, alpha_m = 3, 12, 21 deg: "the effective slope
of the counterclockwise lift loop in the linear region is reduced as compared to the dynamic
loops in the stall and post-stall regions, which are clockwise".
Fig. 5, Mexican-hat pitch (tw = 15 s, t0 = 100 s, +4 deg): "the maximum unsteady CL is attained
before the maximum angle-of-attack is reached.  Although the input is symmetric, the output is
not.  Furthermore, a third peak, of limited amplitude, occurs, before the system finally
settles to the steady state".
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import argrelextrema

from flexwing.analysis.section import HarmonicPitch, MexicanHat, loop_area, run_section
from flexwing.aero.polar import load_polar

MEANS = (3.0, 12.0, 21.0)


@pytest.fixture(scope="module")
def fig4():
    return {m: run_section("naca6315", HarmonicPitch(m, 4.0, 0.1, cycles=6)) for m in MEANS}


@pytest.fixture(scope="module")
def fig5():
    return {m: run_section("naca6315", MexicanHat(m, 4.0, tw=15.0, t0=100.0)) for m in MEANS}


def test_fig4_loop_directions(fig4):
    """Counter-clockwise (positive signed area) at 3 deg, clockwise in stall (12, 21 deg)."""
    assert loop_area(fig4[3.0]) > 0
    assert loop_area(fig4[12.0]) < 0 and loop_area(fig4[21.0]) < 0


def test_fig4_attached_loop_slope_is_reduced(fig4):
    """The attached loop's mean slope is below the static lift slope (unsteady lag, |C(k)| < 1)."""
    lc = fig4[3.0].last_cycle()
    slope = np.polyfit(np.radians(lc.alpha_deg), lc.cl, 1)[0]
    assert slope < 0.95 * load_polar("naca6315").CLa


@pytest.mark.parametrize("mean", [12.0, 21.0])
def test_fig4_stall_lift_peaks_before_the_angle(fig4, mean):
    """In stall the lift maximum leads the angle maximum (wrapped to half a period)."""
    lc = fig4[mean].last_cycle()
    T = fig4[mean].period
    lead = (lc.t[np.argmax(lc.alpha_deg)] - lc.t[np.argmax(lc.cl)]) % T
    assert 0.02 * T < lead < 0.5 * T


def test_fig4_lift_loops_dominate(fig4):
    """"the dynamic loop in the lift associated with the stall is more prominent than the one for
    the drag and moments": compare loop areas relative to each coefficient's range."""
    r = fig4[12.0]
    lc = r.last_cycle()
    rel = {c: abs(loop_area(r, c)) / (np.ptp(getattr(lc, c)) * np.ptp(np.radians(lc.alpha_deg)))
           for c in ("cl", "cd", "cm")}
    assert rel["cl"] > rel["cd"]


@pytest.mark.parametrize("mean", MEANS)
def test_fig5_lift_peaks_before_the_angle_and_is_asymmetric(fig5, mean):
    r = fig5[mean]
    assert r.t[np.argmax(r.cl)] < 100.0  # t0: the angle's maximum
    tau = np.linspace(0.0, 100.0, 401)
    asym = np.max(np.abs(np.interp(100 + tau, r.t, r.cl) - np.interp(100 - tau, r.t, r.cl))) / np.ptp(r.cl)
    assert asym > (0.02 if mean == 3.0 else 0.3)


@pytest.mark.parametrize("mean", [12.0, 21.0])
def test_fig5_later_smaller_peak_then_settles(fig5, mean):
    """After the main peak and the following trough a further, smaller peak; then CL returns to
    its steady value (within 1e-3 by t = 200 s)."""
    r = fig5[mean]
    dev = r.cl - r.cl[0]
    main = int(np.argmax(dev))
    trough = main + int(np.argmin(dev[main:]))
    later = [j for j in argrelextrema(dev, np.greater)[0] if j > trough]
    assert len(later) == 1 and 0 < dev[later[0]] < dev[main]
    assert abs(dev[-1]) < 1e-3


def test_fig4_and_fig5_plots(fig4, fig5, tmp_path):
    """Both figures are drawn (kept out of the repository, in tmp_path)."""
    from flexwing.plot.aero import save_section_figure

    loops = save_section_figure([fig4[m] for m in MEANS], tmp_path / "fig4_loops.png")
    hats = save_section_figure([fig5[m] for m in MEANS], tmp_path / "fig5_mexican_hat.png")
    for path in (loops, hats):
        assert path.stat().st_size > 20_000  # three panels with curves, not an empty canvas
