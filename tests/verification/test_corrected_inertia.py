"""Corrected lumped inertia (``inertia = "lumped-corrected"``): the lumped bodies with the end
correction of the trapezoidal rule, fourth order in the bending frequencies.

References and tolerances:

- Uniform cantilever, Euler-Bernoulli (the Tang & Dowell wing without store of the test factories:
  shear-rigid, inextensible, no rotary inertia of the section in flap): f_n = (beta_n L)^2 /
  (2 pi L^2) sqrt(EI / m), beta_n L = 1.87510, 4.69409, 7.85476.  The corrected trapezoidal rule
  of each element's kinetic energy is exact for cubics (Euler-Maclaurin); with the rotary
  inertia of the half elements cancelling the one-point stiffness's (kh)^2/24 inside the chain
  the frequencies converge as h^4.  Measured order log2(e(10)/e(20)) 3.6-3.8 for the first three
  flap modes (pre-asymptotic: 4 is reached at finer meshes, where the penalty stiffness of the
  rigid axial and shear strains, 1e-6 of the bending stiffness, leaves a floor of ~1e-6); the
  plain lumped bodies give 2.00.  Asserted: order > 3.4, and the third flap mode within 0.01 % at
  20 elements (measured -0.0017 %; the target of the speed issue is 0.1 %, lumped is -0.65 %).
- Statics: the weight does its work on the lumped forces (exact for the element's linear
  displacements): the equilibria are those of ``lumped`` to round-off, and the tip deflection
  of a uniform cantilever under its weight is mu g L^4 / (8 EI) at the nodes (within the 1e-6
  of the rigid-strain penalty) at any mesh.
- Rigid body: mass and centre of mass exact (the two first moments of each element cancel); the
  inertia about the centre of mass across the span exceeds mu L^3/12 + J_f L by mu L h^2 / 12
  exactly (the half elements' own rotary inertia; the corrected rule integrates mu s^2 exactly),
  against mu L h^2 / 4 for the plain lumped bodies (the trapezoidal rule's own error added):
  closed forms, asserted to round-off.
- An equilibrium under gravity is at rest in the equations of motion (the weight acts on the same
  first moments in statics and in motion), numpy and compiled kernels, 1e-12 of the force scale.
- Time marching: the compiled kernels and the fused step give the numpy history to 1e-10 m, with
  and without gravity.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from factories import TD, TD_SPAN, beam_case, tang_dowell
from flexwing import compiled
from flexwing.analysis.modal import solve_modes
from flexwing.analysis.static import solve_static
from flexwing.model import Member, Section, clamped_wing
from flexwing.structure.beam import BeamState
from flexwing.structure.mesh import build_beam
from flexwing.system.aircraft import mass_properties

BETA = (1.8751040687, 4.6940911330, 7.8547574382)
KIND = "lumped-corrected"


def with_inertia(case, kind):
    return replace(case, members=tuple(replace(m, inertia=kind) for m in case.members))


def _flap_errors(kind, n):
    exact = np.array([b**2 / (2 * np.pi * TD_SPAN**2) * np.sqrt(TD["EI_flap"] / TD["mass"]) for b in BETA])
    r = solve_modes(with_inertia(tang_dowell(n=n), kind), n=6, undeformed=True)
    return np.array([r.first("flap", k).frequency_hz for k in (1, 2, 3)]) / exact - 1.0


def test_bending_frequencies_converge_as_h4_and_the_third_flap_mode_is_within_0p01_percent_at_20_elements():
    err = {n: _flap_errors(KIND, n) for n in (10, 20)}
    order = np.log2(np.abs(err[10] / err[20]))
    assert np.all(order > 3.4), order
    assert abs(err[20][2]) < 1e-4, err[20]
    lumped = {n: _flap_errors("lumped", n) for n in (10, 20)}
    assert np.allclose(np.log2(np.abs(lumped[10] / lumped[20])), 2.0, atol=0.1)
    assert np.all(np.abs(err[20]) < 0.02 * np.abs(lumped[20]))


def test_the_lag_modes_gain_the_same_and_torsion_keeps_its_h2():
    """The correction is a first moment along the element: it couples the nodes' translations
    with their bending rotations, about both bending axes, and leaves the twist alone."""
    def modes(kind, n):
        r = solve_modes(with_inertia(tang_dowell(n=n), kind), n=8, undeformed=True)
        return r.first("lag", 1).frequency_hz, r.first("twist", 1).frequency_hz

    ref = modes("lumped", 160)  # both converge to the same limit; lumped's own h^2 error at 160: ~1e-5
    lag_l, tw_l = modes("lumped", 20)
    lag_c, tw_c = modes(KIND, 20)
    assert abs(lag_c / ref[0] - 1) < 0.05 * abs(lag_l / ref[0] - 1)
    assert tw_c == pytest.approx(tw_l, rel=1e-12)


def test_statics_are_those_of_the_lumped_bodies_and_the_weight_deflection_is_exact_at_the_nodes():
    case = tang_dowell(n=20, store=True, gravity=9.80665)
    a = solve_static(with_inertia(case, "lumped"))
    b = solve_static(with_inertia(case, KIND))
    assert a.converged and b.converged
    assert np.allclose(a.state.x, b.state.x, rtol=0, atol=1e-14)
    L, EI, mu, g = 1.0, 1e4, 1.0, 9.81
    for n in (5, 20):
        eq = solve_static(with_inertia(beam_case(n=n, L=L, EI=EI, gravity=g, mass=mu), KIND), aerodynamics=False)
        w = eq.beam.X0[-1, 2] - eq.state.x[-1, 2]
        assert w == pytest.approx(mu * g * L**4 / (8 * EI), rel=2e-6)


def test_rigid_body_mass_and_centre_are_exact_and_the_inertia_errs_by_mu_L_h2_over_12():
    sec = Section(chord=0.2, GJ=50.0, EI_flap=30.0, EI_lag=900.0, mass=1.3, inertia_twist=3e-3, elastic_axis=0.4,
                  mass_axis=0.3, inertia_flap=2e-4, inertia_lag=1e-3)
    L, n = 0.7, 8
    h, mu, d = L / n, sec.mass, (sec.mass_axis - sec.elastic_axis) * sec.chord
    exact = np.diag([mu * L**3 / 12 + sec.inertia_flap * L, (sec.inertia_twist - mu * d * d) * L,
                     mu * L**3 / 12 + sec.inertia_lag * L])
    excess = {"lumped": mu * L * h * h / 4, KIND: mu * L * h * h / 12}
    for kind, e in excess.items():
        case = clamped_wing(Member("wing", reference_line=((0, 0, 0), (0, L, 0)), elements=n, sections=(sec,),
                                   inertia=kind))
        mp = mass_properties(build_beam(case))
        assert mp.mass == pytest.approx(mu * L, rel=1e-13)
        assert np.allclose(mp.cg, [d, L / 2, 0.0], rtol=0, atol=1e-13)
        assert np.allclose(mp.inertia, exact + np.diag([e, 0.0, e]), rtol=0, atol=1e-13)


@pytest.mark.parametrize("kernels", [False, True])
def test_an_equilibrium_under_gravity_is_at_rest_in_the_equations_of_motion(kernels):
    from flexwing.system.residual import Residual

    case = with_inertia(tang_dowell(n=10, store=True, gravity=9.80665), KIND)
    case = replace(case, members=tuple(replace(m, sections=tuple(replace(s, mass_axis=0.45) for s in m.sections))
                                       for m in case.members))
    with compiled.use_compiled(kernels):
        eq = solve_static(case)
        assert eq.converged
        res = Residual(case, eq.beam)
        R_static, scale = res.static_residual(eq.state)
        zero = np.zeros((2, res.n_dof))
        R_moving = res.evaluate(BeamState(np.broadcast_to(eq.state.x, (2,) + eq.state.x.shape),
                                          np.broadcast_to(eq.state.p, (2,) + eq.state.p.shape)), zero, zero)[0]
    assert np.abs(R_static).max() < 1e-6 * scale
    assert np.allclose(R_moving, R_static, rtol=0, atol=1e-12 * scale)


@pytest.mark.parametrize("gravity", [0.0, 9.80665])
def test_compiled_time_marching_gives_the_numpy_history(gravity):
    """The fused step serves, the weight on its own first moments (with gravity the difference of
    the kinetic ones matters)."""
    from flexwing.analysis.transient import simulate
    from flexwing.system.dynamics import Dynamics
    from flexwing.system.residual import Residual

    case = with_inertia(tang_dowell(n=8, store=True, gravity=gravity), KIND)
    runs = {}
    for k in (False, True):
        with compiled.use_compiled(k):
            if k:
                assert Dynamics(Residual(case, speed=20.0))._fused_data() is not None
            h = simulate(case, speed=20.0, t_end=0.03, dt=1e-3, perturbation="tip-velocity=0.1")
            assert h.converged, h.message
            runs[k] = np.asarray(h.positions)
    assert np.allclose(runs[True], runs[False], rtol=0, atol=1e-10)


def test_the_energy_momentum_scheme_keeps_the_energy_with_the_weight_on_its_own_first_moments():
    """A large release under gravity (tip store, centre of mass 0.05 c aft, in vacuo, undamped):
    the energy with the weight's potential on ``beam.S`` is kept to the Newton tolerance: the
    scheme's weight acts at the weight's centre, an offset (S - S_kinetic)/m from the mass centre,
    its moment taken with the step's mean rotation, exact for the Cayley step.  Measured 8.3e-10 of
    the largest energy over 120 steps (the plain lumped bodies on the same case: 1.9e-9), hence
    1e-8; with the weight at the kinetic mass centres instead the energy drifts by 3.3e-2 as the
    nodes turn.  Generalised-alpha (rho_inf = 0.9) on the same model gives the same motion within
    3.2e-7 m (4.8e-4 m with that wrong weight), hence 2e-6 m, of a 0.045 m release."""
    from flexwing.analysis.transient import mechanical_energy, simulate
    from flexwing.solvers.integrator import IntegratorOptions

    g = 9.80665
    case = with_inertia(tang_dowell(n=6, store=True, gravity=g), KIND)
    case = replace(case, members=tuple(replace(m, sections=tuple(replace(s, mass_axis=0.45) for s in m.sections))
                                       for m in case.members))
    kw = dict(t_end=0.3, dt=2.5e-3, perturbation=f"tip-displacement={0.1 * TD_SPAN}", aerodynamics=False,
              damping=False)
    em = simulate(case, scheme="energy-momentum", options=IntegratorOptions(tolerance=1e-11), **kw)
    assert em.converged, em.message
    E = np.array([mechanical_energy(em.beam, x, p, v, gravity=em.beam.gravity)
                  for x, p, v in zip(em.positions, em.rotations, em.velocities)])
    T = np.array([mechanical_energy(em.beam, x, p, v) - mechanical_energy(em.beam, x, p, 0 * v)
                  for x, p, v in zip(em.positions, em.rotations, em.velocities)])
    assert T.max() > 0.01 * np.abs(E).max()  # it moves
    assert (E.max() - E.min()) / np.abs(E).max() < 1e-8
    ga = simulate(case, options=IntegratorOptions(rho_inf=0.9), **kw)
    assert ga.converged
    assert np.abs(np.asarray(ga.positions) - np.asarray(em.positions)).max() < 2e-6


def test_the_case_file_key_takes_it():
    from flexwing.io.case_file import load_case, set_case_value

    case = set_case_value(load_case("tang_dowell"), "wing.inertia", KIND)
    assert case.members[0].inertia == KIND
    assert build_beam(case).S_kinetic is not None
    assert build_beam(load_case("tang_dowell")).S_kinetic is None


def test_a_whole_aircraft_of_joined_members_gains_the_same_on_its_bending_modes():
    """The HALE aircraft (shipped case ``hale``: two wings, a boom and two tails joined, free):
    its eight lowest elastic modes at the shipped mesh against the same model with four times the
    elements.  Each element carries its own correction, so joints and free ends of any member
    are treated alike.  Measured: the flap and lag modes err by 0.22-1.04 % with lumped bodies and
    by 0.024-0.11 % corrected; the twist modes are the same with either (h^2, 0.04 %).  Modes
    whose shapes mix bending with the members' twist keep an h^2 part (the error halves as h^2
    from this mesh on), hence the bound 0.15 %, not the single wing's h^4."""
    from flexwing.io.case_file import load_case

    case = load_case("hale")

    def elastic(kind, k):
        c = replace(case, members=tuple(replace(m, inertia=kind, elements=m.elements * k) for m in case.members))
        r = solve_modes(c, n=14)
        return r.frequencies_hz[6:14], [m.kind for m in r.modes[6:14]]

    ref, kinds = elastic(KIND, 4)
    err = {kind: np.abs(elastic(kind, 1)[0] / ref - 1) for kind in ("lumped", KIND)}
    bending = np.array([k in ("flap", "lag") for k in kinds])
    assert bending.sum() >= 5, kinds
    assert np.all(err[KIND][bending] < 1.5e-3), err[KIND]
    assert np.all(err["lumped"][bending] > 2e-3), err["lumped"]
