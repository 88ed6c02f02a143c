"""The wing's period map (flexwing.analysis.period_map): its coordinates and its derivatives.

The monodromy matrix and the derivatives with respect to the period and the parameter are
propagated through the integrator's steps analytically (module docstring); here they are checked
against central finite differences of the map itself, on a coarse Tang & Dowell wing (6
elements, Risø strips, 12 steps per period) moved off its equilibrium along the flutter mode.
The finite differences carry the map's own smoothness (the integrator's Newton tolerance over
the step of the difference) and their truncation error: 1e-4 relative is far above both and far
below any error of a wrong term (a missing recurrence or damping term shows at 1e-2 to 1).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from flexwing.analysis.period_map import PeriodMapOptions, WingPeriodMap
from flexwing.analysis.periodic import _critical, _to_coordinates
from flexwing.io.case_file import load_case, set_case_value, shipped_cases


@pytest.fixture(scope="module")
def setup():
    case = set_case_value(load_case(shipped_cases()["tang_dowell_naca0012"]), "wing.elements", 6)
    pm = WingPeriodMap(case, options=PeriodMapOptions(steps=12, tolerance=1e-10))
    lam = 29.6
    u_eq = pm.set_base(lam)
    s, y, nf = _critical(pm, lam, 136.0j)
    phi = _to_coordinates(pm, u_eq, s, y, nf)
    pm.set_scales(case.wing.span, s.imag)
    scale = 0.05 / np.abs(phi[pm.sl["q"]].reshape(-1, 6)[-1, 3:]).max()  # about 3 deg at the tip
    u = u_eq + scale * phi.real
    T = 2 * math.pi / s.imag
    return pm, u, T, lam, scale * phi


def test_coordinates_and_states_round_trip(setup):
    pm, u, T, lam, _ = setup
    ws = pm.system(lam)
    s = pm.state(u, ws)
    assert np.abs(pm.coordinates(s) - u).max() < 1e-13
    # the start is consistent: the equations of motion hold with its vdot and Xdot
    r_s, r_X, _ = ws.dynamics.evaluate(0.0, s.beam_state, s.v, s.vdot, s.X, s.Xdot)
    r_s = r_s + ws.dynamics.damping @ s.v
    assert np.abs(r_s).max() < 1e-9 * np.abs(pm._mass(ws, s.beam_state)).max() * np.abs(s.vdot).max()
    assert np.abs(r_X).max() < 1e-12


def test_the_equilibrium_is_a_fixed_point_of_the_map(setup):
    pm, _, T, lam, _ = setup
    u_eq = pm.equilibrium_coordinates(pm.system(lam))
    fl = pm.flow(u_eq, T, lam, sensitivities=False)
    assert np.sqrt(np.sum(pm.weights * (fl.end - u_eq) ** 2)) < 1e-7


def test_monodromy_and_parameter_derivatives_agree_with_finite_differences(setup):
    pm, u, T, lam, phi = setup
    fl = pm.flow(u, T, lam, sensitivities=True)
    n = pm.size
    assert fl.monodromy.shape == (n, n)

    def end(du=0.0, dT=0.0, dl=0.0):
        return pm.flow(u + du, T + dT, lam + dl, sensitivities=False).end

    for d in (phi.real, phi.imag):  # along the flutter mode, whose motion the map carries
        eps = 1e-3
        fd = (end(du=eps * d) - end(du=-eps * d)) / (2 * eps)
        lin = fl.monodromy @ d
        assert np.abs(fd - lin).max() <= 1e-4 * np.abs(lin).max()
    eps = 1e-6 * T
    fd = (end(dT=eps) - end(dT=-eps)) / (2 * eps)
    assert np.abs(fd - fl.d_period).max() <= 1e-4 * np.abs(fl.d_period).max()
    eps = 1e-2
    fd = (end(dl=eps) - end(dl=-eps)) / (2 * eps)
    assert np.abs(fd - fl.d_parameter).max() <= 1e-4 * np.abs(fl.d_parameter).max()
