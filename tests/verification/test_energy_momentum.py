"""The energy-momentum scheme (``scheme="energy-momentum"``) on clamped wings, in air, and its limits.

The free-structure checks (momenta and energy exact, gravity, order) are in test_free_flight.py.
References and why each tolerance holds:

- The clamped Tang & Dowell wing released from a tip displacement of 10 % of the span, in vacuo,
  undamped, 24 steps per period of the first flap mode: the generalised-alpha scheme needs
  rho_inf < 1 there (the stiff axial and shear modes the release rings grow at rho_inf = 1) and
  then drifts by its numerical dissipation (test_transient_energy.py: < 1 % over 100 periods);
  the energy-momentum scheme keeps the energy to the Newton tolerance (1e-11: measured 1.1e-11
  over 3 periods), hence 1e-9, and the motion is still the 10 % oscillation at the flap
  frequency of the modal analysis (hardening at this amplitude: 1 %, as the other scheme).
- In air (the Tang & Dowell wing with its store at 15 m/s, Risø dynamic stall, a tip-velocity
  kick, 0.15 s): both schemes are second order and converge to the same motion; at h = 1 ms and
  0.5 ms their tip histories differ by 2.2e-8 and 1.4e-8 m against 1.4e-6 m for either scheme's
  own change between the two steps, so 1e-7 m (of a 0.03 m deflection).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from factories import TD_SPAN, tang_dowell
from flexwing.analysis.transient import mechanical_energy, simulate
from flexwing.errors import InputError
from flexwing.io.case_file import load_case
from flexwing.solvers.integrator import IntegratorOptions

FLAP1_HZ = 3.657  # first flap frequency of the Tang & Dowell wing without store (test_transient_energy.py)
HINGED = Path(__file__).resolve().parents[1] / "data" / "cases" / "hinged_tip.toml"


def test_a_large_release_keeps_its_energy_exactly():
    T = 1.0 / FLAP1_HZ
    h = simulate(tang_dowell(n=6), t_end=3 * T, dt=T / 24, perturbation=f"tip-displacement={0.1 * TD_SPAN}",
                 aerodynamics=False, damping=False, gravity=False, scheme="energy-momentum",
                 options=IntegratorOptions(tolerance=1e-11))
    assert h.converged, h.message
    E = np.array([mechanical_energy(h.beam, x, p, v) for x, p, v in zip(h.positions, h.rotations, h.velocities)])
    assert (E.max() - E.min()) / E[0] < 1e-9
    lc = h.limit_cycle(window=1.0, min_cycles=2)
    assert lc.amplitude_flap == pytest.approx(0.1 * TD_SPAN, rel=0.01)
    assert lc.frequency_hz == pytest.approx(FLAP1_HZ, rel=0.02)


@pytest.fixture(scope="module")
def in_air():
    case = load_case("tang_dowell_store")
    return {(scheme, dt): simulate(case, speed=15.0, t_end=0.15, dt=dt, perturbation="tip-velocity=0.5", scheme=scheme,
                                   options=IntegratorOptions(tolerance=1e-10))
            for scheme in ("generalised-alpha", "energy-momentum") for dt in (1e-3, 5e-4)}


def test_in_air_both_schemes_converge_to_the_same_motion(in_air):
    for dt in (1e-3, 5e-4):
        a, b = in_air[("generalised-alpha", dt)], in_air[("energy-momentum", dt)]
        assert a.converged and b.converged and b.model == "riso"
        assert np.abs(a.tip_displacement - b.tip_displacement).max() < 1e-7
    own = in_air[("energy-momentum", 1e-3)].tip_displacement - in_air[("energy-momentum", 5e-4)].tip_displacement[::2]
    assert np.abs(own).max() > 1e-7  # the comparison is sharper than the time step's own error
    assert np.abs(in_air[("energy-momentum", 1e-3)].tip_displacement).max() > 0.025  # it moved


def test_what_the_energy_momentum_scheme_does_not_march_is_named():
    case = load_case(HINGED)
    with pytest.raises(InputError, match="hinges") as exc:
        simulate(case, t_end=0.01, dt=1e-3, aerodynamics=False, scheme="energy-momentum")
    assert exc.value.key == "scheme"
    consistent = load_case("tang_dowell_store")
    from flexwing.io.case_file import set_case_value

    consistent = set_case_value(consistent, "wing.inertia", "cubic")
    with pytest.raises(InputError, match="consistent or cubic"):
        simulate(consistent, t_end=0.01, dt=1e-3, aerodynamics=False, scheme="energy-momentum")
    with pytest.raises(InputError, match="generalised-alpha, energy-momentum"):
        simulate(case, t_end=0.01, dt=1e-3, scheme="newmark")


def test_a_step_started_from_a_neighbouring_trajectory_lands_where_the_step_does():
    """``unknowns_towards`` (the predictor the periodic-orbit code takes from the previous pass)
    gives the chart's unknowns of a known end state: Newton started there stays (one iteration)
    and ends on the same state to the tolerance, 1e-10 of the span at a tolerance of 1e-12."""
    from flexwing.analysis import transient

    run = transient._prepare(load_case("tang_dowell_store"), speed=15.0, dt=1e-3, t_end=0.01, model=None,
                             perturbation="tip-velocity=0.5", gusts=None, root_pitch=None, speed_ramp=None,
                             initial=None, gravity=True, aerodynamics=True, damping=True,
                             options=IntegratorOptions(tolerance=1e-12), scheme="energy-momentum")
    integ, s = run.integ, run.start
    s, _, _ = integ.try_step(s, 1e-3)
    end, _, its = integ.try_step(s, 1e-3)
    again, _, its_again = integ.try_step_from(s, 1e-3, integ.unknowns_towards(s, end))
    assert its > 1 and its_again == 1
    span = run.case.length_scale
    assert np.abs(again.x - end.x).max() < 1e-10 * span
    assert np.abs(again.v - end.v).max() < 1e-8 * np.abs(end.v).max()
