"""Limit cycles by continuation on the two benchmark wings, against flutter analysis and time marching.

References:
  D. Tang, E. H. Dowell, "Experimental and theoretical study on aeroelastic response of
  high-aspect-ratio wings", AIAA Journal 39(8), 1430-1441, 2001 (the wing with tip store);
  M. J. Patil, D. H. Hodges, C. E. S. Cesnik, "Nonlinear aeroelasticity and flight dynamics of
  high-altitude long-endurance aircraft", J. Aircraft 38(1), 88-94, 2001 (the HALE wing).
  No limit-cycle amplitude is published for either model (/work/shared/reference/
  tang_dowell_lco.md): the references here are flexwing's own flutter analysis and time marching,
  which are validated elsewhere (tests/validation/test_flutter_published.py,
  tests/verification/test_transient_*.py, docs/time-marching.md).

Issue acceptance, and why each tolerance:
- the Hopf point equals the flutter speed of ``flutter_sweep(approach="nonlinear")`` within 0.1 %
  (that analysis refines its crossing to 0.01 m/s on a 30-mode basis, the Hopf point is refined on
  the nodal model; both linearise the same residual about the same equilibrium);
- a stable orbit agrees with time marching: amplitude within 1 %, frequency within 0.5 % (the
  marching with its default step of 1 ms, the orbit's own step T/48 = 0.96 ms; the marching
  measures amplitudes on its samples, about 0.2 % low at 22 Hz);
- an unstable orbit separates: marched from just inside it the motion moves away inwards, from
  just outside outwards (onto the stable cycle, or without bound).
"""

from __future__ import annotations

import numpy as np
import pytest

from flexwing.analysis.flutter import flutter_sweep
from flexwing.analysis.periodic import lco_continuation, march_orbit, orbit_at
from flexwing.io.case_file import load_case, shipped_cases


def _amplitudes(h, period: float, cycles: int = 3):
    """Tip twist amplitude (deg) over the first and the last ``cycles`` periods of a history."""
    n = int(round(cycles * period / (h.t[1] - h.t[0])))
    tw = h.tip_twist_deg
    return 0.5 * np.ptp(tw[:n]), 0.5 * np.ptp(tw[-n:])


# ---- Tang & Dowell wing, Risø dynamic stall ------------------------------------------------------
@pytest.fixture(scope="module")
def td_case():
    return load_case(shipped_cases()["tang_dowell_naca0012"])


@pytest.fixture(scope="module")
def td(td_case):
    return lco_continuation(td_case, speeds=(28.0, 31.0), max_orbits=14)


@pytest.mark.slow
def test_tang_dowell_hopf_point_is_the_nonlinear_flutter_speed_and_supercritical(td, td_case):
    fl = flutter_sweep(td_case, np.linspace(28.0, 31.0, 7), approach="nonlinear")
    h = td.hopf
    assert h.speed == pytest.approx(fl.flutter_speed, rel=1e-3)  # measured 29.2609 vs 29.2611 m/s
    assert h.frequency_hz == pytest.approx(fl.flutter_frequency_hz, rel=1e-3)
    assert h.kind == "supercritical"
    stable = [o for o in td.orbits if o.stable]
    assert stable and all(o.speed > h.speed for o in stable)


@pytest.mark.slow
def test_tang_dowell_stable_branch_ends_at_a_fold_and_turns_back_unstable(td):
    folds = td.folds
    assert len(folds) == 1
    f = folds[0]
    before = [o for o in td.orbits if o.amplitude_twist_deg < f.amplitude_twist_deg]
    after = [o for o in td.orbits if o.amplitude_twist_deg > f.amplitude_twist_deg]
    assert all(o.stable for o in before) and after and not any(o.stable for o in after)
    assert all(o.speed <= f.speed + 1e-9 for o in td.orbits)  # the fold is the fastest cycle
    assert all(o.min_separation > 0.6 for o in before)  # the stable cycles stay nearly attached


@pytest.mark.slow
def test_tang_dowell_cycles_agree_with_the_time_marching_of_docs_time_marching(td):
    # flexwing lco tang_dowell_naca0012, dt = 1 ms, 40 s per speed from a small twist, each run
    # from the previous one's final state (docs/time-marching.md, "Post-flutter"): settled tip
    # twist amplitudes 10.03, 11.35 and 12.73 deg at 30.0, 30.2 and 30.4 m/s, 21.61, 21.60, 21.61 Hz
    stable = [i for i, o in enumerate(td.orbits) if o.stable]
    for U, amp, f in ((30.0, 10.03, 21.61), (30.2, 11.35, 21.60), (30.4, 12.73, 21.61)):
        o = orbit_at(td, U, index=min(stable, key=lambda i: abs(td.orbits[i].speed - U)))
        assert o.stable
        assert o.amplitude_twist_deg == pytest.approx(amp, rel=0.01)
        assert o.frequency_hz == pytest.approx(f, rel=0.005)


@pytest.mark.slow
def test_tang_dowell_stable_cycle_is_where_time_marching_settles(td):
    i = min((i for i, o in enumerate(td.orbits) if o.stable), key=lambda i: abs(td.orbits[i].speed - 30.1))
    o = td.orbits[i]
    # from 1 % inside the cycle, with the marching's own default step: the deviation shrinks by
    # floquet_max per period (0.991: to about 0.3 % of the amplitude after 6 s, 130 periods), and the
    # marching's amplitude on its 1 ms samples is about 0.2 % low (measured: 0.7 % below at 2 %)
    h = march_orbit(td, i, t_end=6.0, dt=1e-3, scale=0.99)
    assert h.converged, h.message
    lc = h.limit_cycle(window=0.2)
    assert lc.amplitude_twist_deg == pytest.approx(o.amplitude_twist_deg, rel=0.01)
    assert lc.frequency_hz == pytest.approx(o.frequency_hz, rel=0.005)
    first, last = _amplitudes(h, o.period)
    assert first < last  # it did come from inside


@pytest.mark.slow
def test_tang_dowell_unstable_cycle_is_the_threshold_between_the_cycle_and_the_run_away(td):
    stable = [o for o in td.orbits if o.stable]
    i = min((i for i, o in enumerate(td.orbits) if not o.stable), key=lambda i: abs(td.orbits[i].speed - 30.2))
    o = td.orbits[i]
    assert o.floquet_max > 1.01  # a saddle cycle, left at about 1-2 % per period
    # the stable cycle at the same speed (interpolated along the stable part of the branch)
    sp = np.array([s.speed for s in stable])
    a_stable = float(np.interp(o.speed, sp, [s.amplitude_twist_deg for s in stable]))
    inside = march_orbit(td, i, t_end=5.0, scale=0.97)
    assert inside.converged, inside.message
    first, last = _amplitudes(inside, o.period)
    assert last < first - 0.15 * (first - a_stable)  # moving away inwards, towards the stable cycle
    outside = march_orbit(td, i, t_end=5.0, scale=1.03)
    first_out, last_out = _amplitudes(outside, o.period) if outside.t.size > 200 else (0.0, np.inf)
    assert (not outside.converged) or last_out > first_out + 1.0  # moving away outwards (or running away)


# ---- Patil-Hodges-Cesnik wing, Wagner strips (geometric nonlinearity only) -------------------------
@pytest.fixture(scope="module")
def patil_case():
    return load_case(shipped_cases()["patil"])


@pytest.fixture(scope="module")
def patil(patil_case):
    return lco_continuation(patil_case, speeds=(28.0, 40.0), max_orbits=10, max_step_deg=4.0)


@pytest.mark.slow
def test_patil_hopf_point_is_the_nonlinear_flutter_speed_and_subcritical(patil, patil_case):
    fl = flutter_sweep(patil_case, np.linspace(30.0, 34.0, 9), approach="nonlinear")
    h = patil.hopf
    assert h.speed == pytest.approx(fl.flutter_speed, rel=1e-3)  # measured 32.1826 vs 32.1825 m/s
    assert h.frequency_hz == pytest.approx(fl.flutter_frequency_hz, rel=1e-3)
    assert h.kind == "subcritical"
    assert all(o.speed < h.speed and not o.stable for o in patil.orbits)  # unstable cycles below flutter


@pytest.mark.slow
def test_patil_unstable_cycle_is_a_threshold_below_the_flutter_speed(patil):
    # the largest-amplitude orbit computed (about 16 deg of tip twist at 31.9 m/s); of its two real
    # unstable multipliers (1.16 and 1.03) the slower one belongs to the amplitude: marched from
    # 3 % inside or outside, the amplitude moves away by about 1.034^k over k periods
    o = patil.orbits[-1]
    i = len(patil.orbits) - 1
    assert o.floquet_max > 1.05 and o.speed < patil.hopf.speed
    inside = march_orbit(patil, i, t_end=40 * o.period, scale=0.97)
    assert inside.converged, inside.message
    first, last = _amplitudes(inside, o.period, cycles=1)
    assert last < first - 0.5  # inside: away from it, towards the (stable) equilibrium
    outside = march_orbit(patil, i, t_end=40 * o.period, scale=1.03)
    first_out, last_out = _amplitudes(outside, o.period, cycles=1) if outside.t.size > 100 else (0.0, np.inf)
    assert (not outside.converged) or last_out > first_out + 0.5  # outside: growing
