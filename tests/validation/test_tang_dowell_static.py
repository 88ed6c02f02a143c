"""Static aeroelastic paths of the Tang & Dowell wing with tip store (seed Figs. 6-7).

References: D. Tang, E.H. Dowell, AIAA J. 39(8), 2001 (wing and store data, NACA 0012 surface);
Arena, Lacarbonara & Marzocca, AIAA 2011-1916, Figs. 6-7 (paths versus speed, root angle of
attack 1 and 2.2 deg for the NACA 0012, 0 deg for the NACA 6315 section).

What is asserted is what the paper states in its text: the paths exist over 0-35 m/s, start
from the gravity sag at U = 0, and are smooth (the twist and the flap displacement grow
monotonically with speed; no jumps).  The numbers of the figures are not given in the text.
"""

import numpy as np
import pytest

from flexwing.analysis.static import solve_static, static_path
from flexwing.io.case_file import load_case, set_case_value, shipped_cases

SPEEDS = np.linspace(0.0, 35.0, 15)


@pytest.fixture(scope="module")
def naca0012():
    return load_case(shipped_cases()["tang_dowell_naca0012"])


@pytest.mark.parametrize("aoa", [1.0, 2.2])
def test_naca0012_paths_start_at_gravity_sag_and_are_smooth(naca0012, aoa):
    case = set_case_value(naca0012, "flight.root_aoa_deg", aoa)
    path = static_path(case, SPEEDS)
    assert all(r.converged for r in path)
    sag = solve_static(case, speed=0.0, aerodynamics=False)
    assert path[0].tip_displacement == pytest.approx(sag.tip_displacement, abs=1e-9)
    assert path[0].tip_displacement[2] < -0.01  # the wing sags under its and the store's weight
    w = np.array([r.tip_displacement[2] for r in path])
    tw = np.array([r.tip_twist_deg for r in path])
    assert np.all(np.diff(w) > 0) and np.all(np.diff(tw[1:]) > 0)
    # smooth: second differences small against the first ones (no jumps or kinks)
    assert np.abs(np.diff(w, 2)).max() < 0.5 * np.abs(np.diff(w)).max()
    assert np.abs(np.diff(tw, 2)).max() < 0.5 * np.abs(np.diff(tw)).max()


def test_higher_root_angle_lifts_and_twists_more(naca0012):
    a = static_path(set_case_value(naca0012, "flight.root_aoa_deg", 1.0), [35.0])[0]
    b = static_path(set_case_value(naca0012, "flight.root_aoa_deg", 2.2), [35.0])[0]
    assert b.tip_displacement[2] > a.tip_displacement[2]
    assert b.tip_twist_deg > a.tip_twist_deg > 0


def test_linear_and_nonlinear_structure_agree_for_small_deflection_and_part_for_large(naca0012):
    case = set_case_value(naca0012, "flight.root_aoa_deg", 2.2)
    small_nl, small_lin = (solve_static(case, speed=10.0, linear_structure=f) for f in (False, True))
    assert small_lin.tip_displacement[2] == pytest.approx(small_nl.tip_displacement[2], rel=0.03)
    big_nl, big_lin = (solve_static(case, speed=35.0, linear_structure=f) for f in (False, True))
    # at 35 m/s the tip rises by ~20% of the span: the geometrically exact model is stiffer
    # (the lift turns inboard with the bent wing); the seed reports this hardening (Fig. 7a-b)
    assert big_nl.tip_displacement[2] < big_lin.tip_displacement[2]
    assert big_nl.tip_twist_deg < big_lin.tip_twist_deg
