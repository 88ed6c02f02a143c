"""Free flight: trim, the free structure's modes and motion, and a clamped aircraft.

References and why each tolerance holds:

- Trim of a rigid aircraft (``tests/data/cases/stiff_aircraft.toml``): the three equations of a
  rigid body in steady level flight (lift = weight, pitching moment zero, thrust = drag) and in
  a steady pull-up at load factor n (the body turning nose-up at q = (n - 1) g / U about the
  reference point, d'Alembert's inertia forces m (a_ref + omega x (omega x r)) included), written
  out here from flat-plate strip theory (CL = 2 pi alpha_34, the lift normal to the relative wind
  at each surface's three-quarter chord, acting at its quarter chord; a trailing-edge flap as
  an angle of attack CL_d / CL_a delta, a moment CM_d delta and a drag CD_d |delta|, thin-airfoil
  CL_d, CM_d: Glauert 1927, Abbott & von Doenhoff 1959 Sec. 8.8) and solved with scipy.  Every
  strip of a straight surface sees the same flow, so the surface is one strip of its area.
  Both solve the same equations: agreement to 1e-8 (the solvers' tolerance).
- Free-free Euler-Bernoulli beam: omega_n = (beta_n L)^2 sqrt(EI / (m L^4)), beta_n L = 4.7300,
  7.8532, 10.9956 (e.g. Blevins, *Formulas for Natural Frequency and Mode Shape*, 1979,
  table 8-1); the two-node lumped-mass element converges as h^2: at 80 elements the third
  bending frequency is about 0.2 % low, hence 0.5 %.  The six rigid-body modes: zero to
  round-off of the stiff axial springs (below 1e-6 of the first elastic frequency).
- A free flexible structure with no external load conserves its linear and angular momentum.
  The generalised-alpha scheme conserves the linear momentum exactly (the velocity update is
  linear in the pseudo-accelerations, whose mass-weighted sum the balance of forces at every
  step keeps zero), so to the Newton tolerance: 1e-9 with Newton converged to 1e-13.  It is not
  an energy-momentum scheme: the angular momentum and the energy drift by its second-order
  truncation error (measured: 4e-5 and 3e-4 relative over 2 s at h = 5 ms, rho_inf = 1; the
  angular momentum error 2e-4, 4e-5, 2e-5 at h = 10, 5, 2.5 ms over 1 s), hence 1e-4 and 1e-3.
- The energy-momentum scheme (``scheme="energy-momentum"``, :mod:`flexwing.system.energy_momentum`:
  Simo & Wong 1991 for the nodal bodies about their mass centres, Gonzalez 1996 for the elastic
  forces) conserves the linear and angular momentum and the energy of a free structure exactly
  for any step: the linear momentum to round-off (its equations are linear in the increments,
  which get a last Newton correction of their own), the angular momentum and the energy to the
  Newton tolerance (1e-13 on the increments: measured 5e-15 to 1.2e-14, 1.1e-11 to 1.3e-11 and
  2.0e-11 to 2.6e-11 relative over 1 s at h = 5 ms; over 2 s see docs/time-marching.md), hence
  1e-12, 1e-9, 1e-9.  In uniform gravity
  (acting at the mass centres) the linear momentum grows by M g t exactly, the angular momentum
  about the moving centre of mass and the energy with the gravity potential stay constant.  It
  is second order (error ratio 4 per halving, measured 4.0) and converges to the
  generalised-alpha solution (both second order with nearly the same error constant here:
  measured 8.5e-4 and 8.6e-4 at h = 5 ms against h = 0.625 ms).
- An aircraft clamped at its centre (the HALE case with a clamp instead of [body], no controls,
  no thrust): each half wing is the 16 m cantilever of the ``patil`` case (same sections and
  elements), so static deflection agrees to 1e-8 and the frequencies to 1e-7 (the round-off of
  two eigenproblems of different size, measured 1.3e-8).
- Roll subsidence of the rigid HALE aircraft (steady strips): s = L_p / I_xx with the strip-theory
  roll damping L_p = -(rho U CL_a / 2) sum c y^2 dy over the lifting surfaces (Etkin & Reid,
  *Dynamics of Flight*, 1996, Sec. 5.3: the one-degree-of-freedom roll approximation); the exact
  eigenvalue also carries the coupling with sideslip and yaw, a few per cent: 5 %.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import fsolve

from flexwing.analysis.trim import trim
from flexwing.io.case_file import load_case, loads_case
from flexwing.model import Clamp, MemberPoint, thin_airfoil_flap

STIFF = Path(__file__).resolve().parents[1] / "data" / "cases" / "stiff_aircraft.toml"


# ---- the rigid aircraft by hand ---------------------------------------------------------------------
#: (area m^2, chord m, body x of the quarter chord, of the three-quarter chord, flap) of the lifting surfaces
SURFACES = ((10.0, 1.0, -0.25, 0.25, False), (0.8, 0.4, 3.9, 4.1, True))
MASS, X_CG = 40.6, (4.0 * 2.0 + 1.0 * 4.0 + 0.6 * -0.6 + 15.0 * -1.2) / 40.6
G, RHO, CD_FLAP = 9.80665, 1.225, 0.05


def hand_trim(U: float, n: float = 1.0, thrust: float | None = None, path_deg: float = 0.0):
    """(alpha, delta, T) of the rigid stiff aircraft from the rigid-body equations written out, on
    a straight path climbing at ``path_deg``; with a ``thrust`` given (0: a glider), (alpha,
    delta, gamma) of its straight climb or glide.  On a path at gamma the weight is turned in the
    axes of the flight, (sin gamma, 0, -cos gamma) M g with the air along +x.  A pull-up (level)
    turns at q = (n - 1) g / U."""
    cl_d, cm_d = thin_airfoil_flap(0.75)
    turn = n - 1.0
    q = turn * G / U  # nose-up pitch rate of the pull-up

    def equations(z):
        a, d, T = z
        gam = math.radians(path_deg)
        if thrust is not None:
            gam, T = T, thrust
        e1 = np.array([math.cos(a), 0.0, -math.sin(a)])  # section axes, pitched nose-up by a
        e3 = np.array([math.sin(a), 0.0, math.cos(a)])
        rot = lambda xb: xb * e1  # noqa: E731  the body point (xb, y, 0) in space (y apart)
        F, My = np.zeros(3), 0.0
        for S, c, x25, x75, flap in SURFACES:
            r34 = rot(x75)
            V = np.array([U, 0.0, 0.0]) - np.cross([0.0, q, 0.0], r34)  # relative wind at 3/4 chord
            uc, un = V @ e1, V @ e3
            alpha = math.atan2(un, uc) + (cl_d / (2 * math.pi) * d if flap else 0.0)
            dyn = 0.5 * RHO * (uc * uc + un * un)
            dirn = (uc * e1 + un * e3) / math.hypot(uc, un)
            lift = np.cross(dirn, [0.0, 1.0, 0.0])
            f = dyn * S * (2 * math.pi * alpha * lift + (CD_FLAP * abs(d) if flap else 0.0) * dirn)
            r25 = rot(x25)
            F += f
            My += r25[2] * f[0] - r25[0] * f[2] + (dyn * S * c * cm_d * d if flap else 0.0)
        F += T * np.array([-math.cos(a), 0.0, math.sin(a)])  # thrust along the body, forward
        r_cg = rot(X_CG)
        weight = MASS * G * np.array([math.sin(gam), 0.0, -math.cos(gam)])
        F += weight
        My += r_cg[2] * weight[0] - r_cg[0] * weight[2]
        a_cg = np.array([-q * q * r_cg[0], 0.0, turn * G - q * q * r_cg[2]])  # d'Alembert
        F -= MASS * a_cg
        My -= -r_cg[0] * MASS * turn * G
        return [F[0], F[2], My]

    return fsolve(equations, [0.05, 0.0, 1.0 if thrust is None else 0.0], xtol=1e-13)


@pytest.fixture(scope="module")
def stiff():
    return load_case(STIFF)


@pytest.mark.parametrize("U", [15.0, 20.0, 30.0])
def test_rigid_trim_is_the_hand_calculation(stiff, U):
    a, d, T = hand_trim(U)
    res = trim(stiff, speed=U, rigid=True)
    assert res.converged
    assert res.alpha_deg == pytest.approx(math.degrees(a), rel=1e-8)
    assert res.controls["elevator"] == pytest.approx(math.degrees(d), rel=1e-8)
    assert res.thrust["motor"] == pytest.approx(T, rel=1e-8)
    assert a > 0 and T > 0  # a sensible trim: nose-up, pulling


@pytest.mark.parametrize("n", [2.0, 3.5])
def test_rigid_pull_up_is_the_hand_calculation(stiff, n):
    U = 20.0
    a, d, T = hand_trim(U, n)
    res = trim(stiff, speed=U, rigid=True, load_factor=n)
    assert res.converged and res.pitch_rate == pytest.approx((n - 1) * G / U, rel=1e-12)
    assert res.alpha_deg == pytest.approx(math.degrees(a), rel=1e-8)
    assert res.controls["elevator"] == pytest.approx(math.degrees(d), rel=1e-8)
    assert res.thrust["motor"] == pytest.approx(T, rel=1e-8)
    level = trim(stiff, speed=U, rigid=True)
    assert res.alpha_deg > level.alpha_deg  # more lift at the same speed


@pytest.mark.parametrize("T", [0.0, 8.0])
def test_rigid_glide_and_climb_are_the_hand_calculation(stiff, T):
    """Without a thrust to trim (none, or its magnitude given), the path angle balances along x:
    a glide descends at the angle whose weight component carries the drag, a thrust above the
    drag climbs."""
    U = 20.0
    a, d, gam = hand_trim(U, thrust=T)
    motor = dataclasses.replace(stiff.thrusts[0], magnitude=T)
    case = dataclasses.replace(stiff, thrusts=() if T == 0 else (motor,))
    res = trim(case, speed=U, rigid=True)
    assert res.converged and "path_angle" in res.trimmed
    assert res.alpha_deg == pytest.approx(math.degrees(a), rel=1e-8)
    assert res.controls["elevator"] == pytest.approx(math.degrees(d), rel=1e-8)
    assert res.path_angle_deg == pytest.approx(math.degrees(gam), rel=1e-8)
    level = trim(stiff, speed=U, rigid=True)
    drag = level.thrust["motor"]
    # the signs, and the size to first order: sin(gamma) ~ (T - D) / W (the drag changes a little with
    # the elevator that the weight's new direction and the thrust line ask for)
    assert (res.path_angle_deg < 0) == (T < drag)
    assert math.sin(gam) == pytest.approx((T - drag) / (MASS * G), rel=0.05)
    if T == 0:
        assert res.glide_ratio == pytest.approx(1 / math.tan(-gam), rel=1e-8)
        assert res.sink_rate == pytest.approx(U * math.sin(-gam), rel=1e-8)


@pytest.mark.parametrize("path_deg", [3.0, -0.02])
def test_rigid_trim_on_a_given_path_is_the_hand_calculation(stiff, path_deg):
    """``flight.path_angle_deg`` with the thrust trimmed: a climb needs the drag and the weight's
    component along the path, a shallow descent less than the drag."""
    U = 20.0
    a, d, T = hand_trim(U, path_deg=path_deg)
    case = dataclasses.replace(stiff, flight=dataclasses.replace(stiff.flight, path_angle_deg=path_deg))
    res = trim(case, speed=U, rigid=True)
    assert res.converged and "path_angle" not in res.trimmed and res.path_angle_deg == path_deg
    assert res.alpha_deg == pytest.approx(math.degrees(a), rel=1e-8)
    assert res.controls["elevator"] == pytest.approx(math.degrees(d), rel=1e-8)
    assert res.thrust["motor"] == pytest.approx(T, rel=1e-8)
    level = trim(stiff, speed=U, rigid=True).thrust["motor"]
    # T - D = W sin(gamma), D nearly the level flight's
    assert T - level == pytest.approx(MASS * G * math.sin(math.radians(path_deg)), rel=0.05)


def test_a_given_path_needs_a_thrust_to_trim_and_no_pull_up(stiff):
    from flexwing.errors import InputError

    climb = dataclasses.replace(stiff, flight=dataclasses.replace(stiff.flight, path_angle_deg=2.0))
    with pytest.raises(InputError, match="needs a thrust to trim") as err:
        trim(dataclasses.replace(climb, thrusts=()), speed=20.0)
    assert err.value.key == "flight.path_angle_deg"
    with pytest.raises(InputError, match="level path") as err:
        trim(climb, speed=20.0, load_factor=2.0)
    assert err.value.key == "load_factor"


def test_a_pull_up_without_a_thrust_to_trim_leaves_the_balance_along_x_open(stiff):
    glider = dataclasses.replace(stiff, thrusts=())
    res = trim(glider, speed=20.0, rigid=True, load_factor=2.0)
    assert res.converged and "path_angle" not in res.trimmed and res.path_angle_deg == 0.0
    # the drag and the inertia of the turning body along x, which no variable balances (the speed
    # would change): reported, not hidden
    assert abs(res.imbalance["Fx"]) > 1e-3 * MASS * G
    assert abs(res.imbalance["Fz"]) < 1e-8 * MASS * G and abs(res.imbalance["My"]) < 1e-8 * MASS * G * 5.0


def test_flexible_trim_of_a_stiff_aircraft_is_nearly_the_rigid_one(stiff):
    rigid = trim(stiff, speed=20.0, rigid=True)
    flex = trim(stiff, speed=20.0)
    assert flex.converged
    # the structure deflects ~1e-4 of a real wing: the attitude moves by a few thousandths of a degree
    assert abs(flex.alpha_deg - rigid.alpha_deg) < 0.01
    assert flex.alpha_deg != rigid.alpha_deg
    W = MASS * G
    assert abs(flex.imbalance["My"]) < 1e-6 * W and abs(flex.imbalance["Fz"]) < 1e-6 * W
    assert abs(flex.imbalance["Fy"]) < 1e-9 * W and abs(flex.imbalance["Mx"]) < 1e-9 * W  # symmetric


def test_trim_needs_a_free_aircraft_and_a_control():
    from flexwing.errors import InputError

    with pytest.raises(InputError, match="free aircraft"):
        trim(load_case("patil"), speed=20.0)


# ---- the free structure ---------------------------------------------------------------------------------
FREE_BEAM = """
[body]
[[member]]
name = "beam"
reference_line = [[0.0, 0.0, 0.0], [0.0, 10.0, 0.0]]
elements = 80
[member.section]
chord = 0.5
GJ = 5e4
EI_flap = 1e4
EI_lag = 4e4
mass = 1.0
inertia_twist = 0.05
[flight]
gravity = 0.0
"""


def test_free_free_beam_frequencies_and_rigid_body_modes():
    from flexwing.analysis.modal import solve_modes

    res = solve_modes(loads_case(FREE_BEAM), n=12)
    kinds = [m.kind for m in res.modes]
    assert kinds[:6] == ["rigid"] * 6
    f = res.frequencies_hz
    flap = [m.frequency_hz for m in res.modes if m.kind == "flap"]
    lag = [m.frequency_hz for m in res.modes if m.kind == "lag"]
    L, m = 10.0, 1.0
    for k, bl in enumerate((4.7300408, 7.8532046, 10.9956078)):
        assert flap[k] == pytest.approx(bl**2 * math.sqrt(1e4 / (m * L**4)) / (2 * math.pi), rel=5e-3)
    assert lag[0] == pytest.approx(4.7300408**2 * math.sqrt(4e4 / (m * L**4)) / (2 * math.pi), rel=5e-3)
    assert np.all(f[:6] < 1e-6 * f[6])


def _momenta(hist, beam):
    from flexwing.structure.rotations import quat_to_matrix

    R = quat_to_matrix(hist.rotations)
    S = np.einsum("tnij,nj->tni", R, beam.S)
    J = R @ beam.J @ np.swapaxes(R, -1, -2)
    v, w, x = hist.velocities[..., :3], hist.velocities[..., 3:], hist.positions
    p_node = beam.mass[None, :, None] * v + np.cross(w, S)
    P = p_node.sum(axis=1)
    H = (np.cross(x, p_node) + np.cross(S, v) + np.einsum("tnij,tnj->tni", J, w)).sum(axis=1)
    T = 0.5 * (beam.mass[None] * (v * v).sum(-1) + 2 * (v * np.cross(w, S)).sum(-1)
               + np.einsum("tni,tni->tn", w, np.einsum("tnij,tnj->tni", J, w))).sum(axis=1)
    return P, H, T


def test_a_free_structure_conserves_momentum_and_energy():
    from flexwing.solvers.integrator import IntegratorOptions

    case = loads_case(FREE_BEAM.replace("elements = 80", "elements = 12"))
    hist, beam = _spinning(case, t_end=2.0, dt=0.005, scheme="generalised-alpha",
                           options=IntegratorOptions(rho_inf=1.0, tolerance=1e-13, reuse_tangent=False, max_iterations=30))
    P, H, T = _momenta(hist, beam)
    assert np.abs(P - P[0]).max() < 1e-9 * np.linalg.norm(P[0])
    assert np.abs(H - H[0]).max() < 1e-4 * np.linalg.norm(H[0])
    E = _energy(hist, beam)
    assert np.abs(E - E[0]).max() < 1e-3 * E[0]
    assert np.ptp(hist.positions[:, 0, 0]) > 0.5  # it did fly off and turn


OFFSET_BEAM = FREE_BEAM.replace("elements = 80", "elements = 12").replace(
    "chord = 0.5", "chord = 0.5\nelastic_axis = 0.4\nmass_axis = 0.55\ninertia_flap = 0.002\ninertia_lag = 0.048")


def _spinning(case, *, t_end, dt, scheme="energy-momentum", tolerance=1e-12, gravity=False, options=None):
    """A free beam given a drift, a spin about an oblique axis and a bending velocity field
    (``options``: of the integrator, else Newton to ``tolerance``)."""
    from flexwing.analysis.transient import InitialCondition, simulate
    from flexwing.solvers.integrator import IntegratorOptions
    from flexwing.structure.beam import BeamState
    from flexwing.structure.mesh import build_beam

    beam = build_beam(case)
    y = beam.X0[:, 1] / 10.0
    vel = np.zeros((beam.n_node, 6))
    vel[:, :3] = [0.3, -0.1, 0.2]
    spin = np.array([0.4, 0.2, 1.0])
    vel[:, :3] += np.cross(spin, beam.X0 - beam.X0.mean(axis=0))
    vel[:, 3:] = spin
    vel[:, 2] += 0.5 * np.sin(2 * np.pi * y)
    hist = simulate(case, t_end=t_end, dt=dt, initial=InitialCondition(BeamState.reference(beam), velocity=vel),
                    gravity=gravity, aerodynamics=False, scheme=scheme,
                    options=options or IntegratorOptions(tolerance=tolerance, max_iterations=30))
    assert hist.converged, hist.message
    return hist, beam


def _energy(hist, beam, gravity=None):
    from flexwing.analysis.transient import mechanical_energy

    return np.array([mechanical_energy(beam, x, p, v, gravity) for x, p, v in
                     zip(hist.positions, hist.rotations, hist.velocities)])


@pytest.mark.parametrize("text", [FREE_BEAM.replace("elements = 80", "elements = 12"), OFFSET_BEAM],
                         ids=["centred", "offset-mass"])
def test_the_energy_momentum_scheme_conserves_momentum_and_energy_exactly(text):
    hist, beam = _spinning(loads_case(text), t_end=1.0, dt=0.005, tolerance=1e-13)
    P, H, T = _momenta(hist, beam)
    E = _energy(hist, beam)
    assert np.abs(P - P[0]).max() < 1e-12 * np.linalg.norm(P[0])
    assert np.abs(H - H[0]).max() < 1e-9 * np.linalg.norm(H[0])
    assert np.abs(E - E[0]).max() < 1e-9 * E[0]
    assert np.ptp(hist.positions[:, 0, 0]) > 0.5  # it flew off and turned
    assert np.ptp(T) > 1e-3 * E[0]  # and vibrated: kinetic and strain energy were exchanged


def test_the_energy_momentum_schemes_energy_error_is_the_newton_tolerance():
    """What is left of the energy error is Newton's: it falls with the tolerance (measured 7.5e-10
    at 1e-11 and 2.0e-11 at 1e-13 over 1 s at h = 5 ms), not with the step."""
    case = loads_case(OFFSET_BEAM)
    err = []
    for tol in (1e-11, 1e-13):
        hist, beam = _spinning(case, t_end=1.0, dt=0.005, tolerance=tol)
        E = _energy(hist, beam)
        err.append(np.abs(E - E[0]).max() / E[0])
    assert err[1] < 1e-9 and err[0] > 10.0 * err[1]


def test_the_energy_momentum_scheme_in_uniform_gravity():
    case = loads_case(OFFSET_BEAM)
    g = np.array([0.0, 0.0, -9.80665])
    case = dataclasses.replace(case, flight=dataclasses.replace(case.flight, gravity=9.80665))
    hist, beam = _spinning(case, t_end=1.0, dt=0.005, gravity=True, tolerance=1e-13)
    P, H, _ = _momenta(hist, beam)
    M = beam.mass.sum()
    t = hist.t[:, None]
    np.testing.assert_allclose(P, P[0] + M * g * t, rtol=0, atol=1e-9 * np.linalg.norm(P[0] + M * g))
    # the centre of mass (of the nodal bodies) and the angular momentum about it
    from flexwing.structure.rotations import quat_to_matrix

    S = np.einsum("tnij,nj->tni", quat_to_matrix(hist.rotations), beam.S)
    x_cm = (beam.mass[None, :, None] * hist.positions + S).sum(axis=1) / M
    H_cm = H - np.cross(x_cm, P)
    assert np.abs(H_cm - H_cm[0]).max() < 1e-9 * np.linalg.norm(H_cm[0])
    E = _energy(hist, beam, gravity=g)
    assert np.abs(E - E[0]).max() < 1e-10 * np.abs(E).max()
    # it fell as a body: x_cm(t) = x_cm(0) + P(0) t / M + g t^2 / 2
    np.testing.assert_allclose(x_cm - x_cm[0], P[0] * t / M + 0.5 * g * t * t, rtol=0, atol=1e-9)


def test_the_energy_momentum_scheme_is_second_order_and_agrees_with_generalised_alpha():
    case = loads_case(FREE_BEAM.replace("elements = 80", "elements = 12"))
    ref, _ = _spinning(case, t_end=0.5, dt=0.000625, scheme="generalised-alpha")
    err = [np.abs(_spinning(case, t_end=0.5, dt=h)[0].positions[-1] - ref.positions[-1]).max()
           for h in (0.005, 0.0025)]
    assert 3.0 < err[0] / err[1] < 5.0  # second order (the reference's own error is 16x smaller)
    assert err[1] < 1e-3 * 10.0  # and converging to the same motion (1e-3 of the span at h = 2.5 ms)


# ---- an aircraft clamped at its centre -----------------------------------------------------------------
def test_the_hale_aircraft_clamped_at_its_centre_is_two_patil_wings():
    from flexwing.analysis.modal import solve_modes
    from flexwing.analysis.static import solve_static
    from flexwing.io.case_file import set_case_value

    hale = load_case("hale")
    clamped = dataclasses.replace(hale, body=None, controls=(), thrusts=(), stores=(),
                                  clamps=(Clamp(MemberPoint("right_wing", 0.0)),))
    wing = load_case("patil")
    # the same sections to the last key: the effectively inextensible, shear-rigid springs that a
    # section without EA and GA gets scale with the structure's length, so give them explicitly
    for key, value in (("EA", 1e10), ("GA_chord", 1e10), ("GA_flap", 1e10)):
        for m in ("right_wing", "left_wing"):
            clamped = set_case_value(clamped, f"member.{m}.section.{key}", value)
        wing = set_case_value(wing, f"section.{key}", value)
    for key, value in (("inertia_flap", 5e-4), ("inertia_lag", 0.0995), ("elements", 16)):
        wing = set_case_value(wing, f"section.{key}" if key != "elements" else "wing.elements", value)
    clamped = set_case_value(set_case_value(clamped, "flight.root_aoa_deg", 2.0), "flight.speed", 0.0)
    wing = set_case_value(set_case_value(wing, "flight.root_aoa_deg", 2.0), "flight.gravity", hale.flight.gravity)
    for U in (0.0, 20.0):
        a, b = solve_static(clamped, speed=U), solve_static(wing, speed=U)
        assert a.converged and b.converged
        right = a.member("right_wing").tip_displacement
        np.testing.assert_allclose(right, b.tip_displacement, rtol=1e-8, atol=1e-10)
    fa = sorted(m.frequency_hz for m in solve_modes(clamped, n=12).modes if m.kind in ("flap", "lag", "twist"))
    fb = sorted(m.frequency_hz for m in solve_modes(wing, n=6).modes)
    # each cantilever frequency twice (the two half wings), the stiff tail far above
    np.testing.assert_allclose(fa[0:6:2], fb[:3], rtol=1e-7)
    np.testing.assert_allclose(fa[1:6:2], fb[:3], rtol=1e-7)


# ---- flight dynamics ------------------------------------------------------------------------------------
def test_rigid_roll_subsidence_is_the_strip_theory_roll_damping():
    from flexwing.analysis.flight import stability_sweep
    from flexwing.system.aircraft import mass_properties

    case = load_case("hale")
    U = 25.0
    res = stability_sweep(case, [U], model="steady", rigid=True, refine=False)
    roll = res.branches[0, res.branch_kinds.index("roll")]
    beam = res.trims[0].beam
    Ixx = mass_properties(beam, res.trims[0].state).inertia[0, 0]
    rho, cla = case.flight.density, 2 * math.pi
    Lp = -0.5 * rho * U * cla * (1.0 * 2 * 16.0**3 / 3 + 0.5 * 2 * 2.5**3 / 3)
    assert abs(roll.imag) < 1e-6 * abs(roll)  # a subsidence
    assert roll.real == pytest.approx(Lp / Ixx, rel=0.05)


def test_helios_rigid_trim_balances_the_parasite_drag_by_hand():
    """The flying wing's five motors carry its parasite drag: cd0 0.01 on the wing (chord
    2.4384 m), 0.02 on the three 1.8288 m pods of the same chord; the flaps add none, and the lift
    of every strip is normal to the wind.  Strip theory leaves out the wind's component along a
    strip's span axis e2 (pitched by alpha with the aircraft): a strip sees q (1 - c^2), c = x . e2,
    and its drag lies in its section plane, at an angle whose cosine is (1 - c^2)^(1/2) to the
    wind: its drag along x is q S cd0 (1 - c^2)^(3/2).  c = 0 on the flat inner panels,
    sin(10 deg) sin(alpha) on the dihedral outer ones, sin(alpha) on the vertical pods.  Each motor
    pulls along the body axis: 5 T cos(alpha) = the sum.  Exact to the solver."""
    case = load_case("helios")
    res = trim(case, speed=12.192, rigid=True)
    assert res.converged
    q = 0.5 * case.flight.density * 12.192**2
    a = math.radians(res.alpha_deg)
    chord = 2.4384
    parts = ((2 * 24.384 * chord, 0.01, 0.0), (2 * 12.192 * chord, 0.01, math.sin(math.radians(10)) * math.sin(a)),
             (3 * 1.8288 * chord, 0.02, math.sin(a)))
    drag = sum(q * S * cd * (1 - c * c) ** 1.5 for S, cd, c in parts)
    assert 5 * res.thrust["motors"] * math.cos(a) == pytest.approx(drag, rel=1e-8)
    flex = trim(case, speed=12.192)
    assert flex.converged and flex.controls["flap"] != res.controls["flap"]
    W = flex.beam.mass.sum() * case.flight.gravity
    assert max(abs(v) for v in flex.imbalance.values()) < 1e-6 * W


def test_helios_rigid_glide_carries_the_parasite_drag_by_its_weight():
    """The flying wing without its motors glides: the weight's component along the path carries the
    parasite drag of the test above, W sin(-gamma) = D(alpha) at the glide's attitude, and its normal
    component the lift; the glide ratio is 1 / tan(-gamma).  Exact to the solver."""
    case = dataclasses.replace(load_case("helios"), thrusts=())
    U = 12.192
    res = trim(case, speed=U, rigid=True)
    assert res.converged and res.trimmed == ("alpha", "path_angle", "flap")
    q = 0.5 * case.flight.density * U**2
    a = math.radians(res.alpha_deg)
    chord = 2.4384
    parts = ((2 * 24.384 * chord, 0.01, 0.0), (2 * 12.192 * chord, 0.01, math.sin(math.radians(10)) * math.sin(a)),
             (3 * 1.8288 * chord, 0.02, math.sin(a)))
    drag = sum(q * S * cd * (1 - c * c) ** 1.5 for S, cd, c in parts)
    W = res.beam.mass.sum() * case.flight.gravity
    gam = math.radians(res.path_angle_deg)
    assert W * math.sin(-gam) == pytest.approx(drag, rel=1e-8)
    assert max(abs(v) for v in res.imbalance.values()) < 1e-8 * W


def test_a_flexible_glide_is_balanced_and_marching_from_it_stays_on_its_path():
    """The flexible HALE aircraft without its propeller glides at about the angle of its level
    flight's thrust to weight (the same drag at nearly the same lift: cos(gamma) = 1 - 1e-5; the
    propeller's line and the elevator it asks for move the drag by a fraction of a per cent), and
    the trimmed glide is an equilibrium of the equations of motion: a second of time marching
    from it (gravity turned by the path angle, as the trim's) leaves the reference point where it
    was.  Without the turned gravity the drag, 0.36 % of the weight, would slow it by about
    0.035 m/s in that second, 1.8 cm of path."""
    from flexwing.analysis.transient import simulate

    hale = load_case("hale")
    glider = dataclasses.replace(hale, thrusts=())
    level = trim(hale)
    res = trim(glider)
    assert res.converged and "path_angle" in res.trimmed
    W = res.beam.mass.sum() * hale.flight.gravity
    assert max(abs(v) for v in res.imbalance.values()) < 1e-6 * W
    T = sum(level.thrust.values())
    assert math.sin(math.radians(-res.path_angle_deg)) == pytest.approx(T / W, rel=0.01)
    hist = simulate(glider, t_end=1.0, dt=0.01, trim=res)
    assert hist.converged
    path = hist.flight_path
    drift = np.abs(path - path[0] - np.outer(hist.t - hist.t[0], [-hale.flight.speed, 0, 0])).max()
    assert drift < 1e-4


def test_the_modes_about_a_glide_are_linearised_about_its_equilibrium():
    """The flight-dynamic and elastic modes about a glide linearise the residual with the glide's
    turned gravity, which the trimmed glide balances (the residual there is the trim's tolerance,
    where the level flight's gravity would leave the drag, 0.36 % of the weight, on the reference
    point).  The glide of the HALE aircraft is shallow (0.3 deg): its phugoid and short period are
    the level flight's within 2 % (Lanchester's phugoid depends on the speed alone; the lift
    differs by 1 - cos(gamma) = 1.4e-5, the elevator by 0.3 deg)."""
    from flexwing.analysis.flight import FreeFlightEvaluator, stability_sweep

    hale = load_case("hale")
    glider = dataclasses.replace(hale, thrusts=())
    ev = FreeFlightEvaluator(glider, None, 6, 40)
    eq = ev.equilibrium(25.0)
    W = eq.beam.mass.sum() * hale.flight.gravity
    R, _ = ev.operator_at(25.0, eq).static_residual(eq.state)
    assert np.abs(R).max() < 1e-6 * W
    level, glide = (stability_sweep(c, [25.0], refine=False) for c in (hale, glider))
    for mode in ("phugoid", "short period"):
        a = dict(zip(level.branch_kinds, level.branches[0]))[mode]
        b = dict(zip(glide.branch_kinds, glide.branches[0]))[mode]
        assert abs(b - a) < 0.02 * abs(a), mode
