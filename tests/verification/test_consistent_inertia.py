"""Consistent and cubic inertia of the beam elements (``inertia = "consistent" | "cubic"``).

References and tolerances:

- Rigid body: a straight uniform member of length L, mass per length mu, centre of mass at d aft of
  the reference line: mass mu L, centre of mass (d, L/2, 0), inertia about it
  diag(mu L^3/12 + J_f L, (J_t - mu d^2) L, mu L^3/12 + J_l L) (J_t the twist inertia about the
  reference line, J_f, J_l the section's flap and lag rotary inertia about its centre of mass).
  Both interpolations reproduce a rigid motion exactly, so the element sums are exact to
  round-off (1e-12); the lumped bodies keep the mass and centre of mass exactly.
- The mass matrix is the derivative of the residual's inertia forces with respect to the
  accelerations, and the inertia forces are those of the kinetic energy: their power equals
  dT/dt along any motion (Lagrange's equations for a scleronomic system), complex step, 1e-10.
- Uniform cantilever, Euler-Bernoulli (the Tang & Dowell wing without store, shear-rigid,
  inextensible, no rotary inertia of the section in flap): f_n = (beta_n L)^2 / (2 pi L^2)
  sqrt(EI / m), beta_n L = 1.87510, 4.69409, 7.85476.  The two-node, one-point element converges
  as h^2 whatever the inertia: the measured orders log2(e(h)/e(h/2)) between 20, 40 and 80
  elements are 2.00 +- 0.02 for every mode and inertia (asserted within 0.1: the next term
  is O(h^4), 1e-4 of the error at 20 elements), and the extrapolated value
  (4 f(h/2) - f(h)) / 3 from 40 and 80 elements meets the formula within 2e-5 (the h^4 rest).
  Lumped converges from below, consistent and cubic from above.
- Time marching: a released 40 deg tip twist of the wing with its tip store and an offset
  centre of mass (0.05 c aft), no air, gravity or damping, rho_inf = 0.95, 300 steps: the
  mechanical energy with the consistent kinetic energy stays within 1e-3 (measured 1.2e-4 for
  both; the scheme's own drift with lumped inertia in the same run is 1.0e-4).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from factories import TD, TD_SPAN, tang_dowell
from flexwing.analysis.modal import solve_modes
from flexwing.model import Member, Section, clamped_wing
from flexwing.structure.beam import BeamState
from flexwing.structure.inertia import consistent_inertia_forces, consistent_kinetic_energy, consistent_mass_matrix
from flexwing.structure.mesh import build_beam
from flexwing.structure.rotations import quat_from_rotvec, quat_to_matrix
from flexwing.system.aircraft import mass_properties

BETA = (1.8751040687, 4.6940911330, 7.8547574382)
KINDS = ("consistent", "cubic")


def with_inertia(case, kind):
    return replace(case, members=tuple(replace(m, inertia=kind) for m in case.members))


def offset_wing(kind, n=8, L=0.7):
    sec = Section(chord=0.2, GJ=50.0, EI_flap=30.0, EI_lag=900.0, mass=1.3, inertia_twist=3e-3, elastic_axis=0.4,
                  mass_axis=0.3, inertia_flap=2e-4, inertia_lag=1e-3)
    return clamped_wing(Member("wing", reference_line=((0.0, 0.0, 0.0), (0.0, L, 0.0)), elements=n,
                               sections=(sec,), inertia=kind)), sec, L


def rigidly_moved(beam, Q_vec, shift):
    """The reference configuration turned by exp(hat Q_vec) about the origin and shifted."""
    q = quat_from_rotvec(np.asarray(Q_vec, float))
    Q = quat_to_matrix(q)
    return BeamState(beam.X0 @ Q.T + shift, np.tile(q, (beam.n_node, 1))), Q


@pytest.mark.parametrize("kind", KINDS)
def test_rigid_body_mass_centre_and_inertia_are_exact(kind):
    case, s, L = offset_wing(kind)
    beam = build_beam(case)
    d = (s.mass_axis - s.elastic_axis) * s.chord
    mu = s.mass
    I0 = np.diag([mu * L**3 / 12 + s.inertia_flap * L, (s.inertia_twist - mu * d * d) * L,
                  mu * L**3 / 12 + s.inertia_lag * L])
    c0 = np.array([d, L / 2, 0.0])
    shift = np.array([0.3, -0.2, 0.5])
    state, Q = rigidly_moved(beam, [0.4, -0.7, 0.25], shift)
    for st, cg, I in ((None, c0, I0), (state, Q @ c0 + shift, Q @ I0 @ Q.T)):
        mp = mass_properties(beam, st)
        assert mp.mass == pytest.approx(mu * L, rel=1e-13)
        assert np.allclose(mp.cg, cg, rtol=0, atol=1e-13)
        assert np.allclose(mp.inertia, I, rtol=0, atol=1e-12 * np.abs(I0).max())
    # the lumped bodies: same mass and centre of mass; inertia right to O(h^2) only
    lumped = mass_properties(build_beam(with_inertia(case, "lumped")))
    assert lumped.mass == pytest.approx(mu * L, rel=1e-13)
    assert np.allclose(lumped.cg, c0, atol=1e-13)
    assert not np.allclose(lumped.inertia, I0, rtol=1e-6)


@pytest.mark.parametrize("kind", KINDS)
def test_mass_matrix_and_gyroscopic_forces_come_from_one_kinetic_energy(kind):
    from flexwing.numerics import H
    from flexwing.system.residual import Residual

    case, _, _ = offset_wing(kind, n=5)
    beam = build_beam(case)
    rng = np.random.default_rng(3)
    n = beam.n_node
    state = BeamState(beam.X0 + 0.05 * rng.standard_normal((n, 3)),
                      quat_from_rotvec(0.6 * rng.standard_normal((n, 3))))
    v, vd = rng.standard_normal((n, 6)), rng.standard_normal((n, 6))
    ci = beam.consistent
    g = np.zeros(3)
    # M = d f_in / d vdot (complex step on the accelerations)
    M = consistent_mass_matrix(ci, state.p)
    E = np.eye(6 * n).reshape(6 * n, n, 6)
    dF = consistent_inertia_forces(ci, state.p, g, v[None], vd[None] + 1j * H * E).imag / H
    assert np.allclose(dF.reshape(6 * n, 6 * n).T, M, rtol=0, atol=1e-12 * np.abs(M).max())
    assert np.allclose(M, M.T, atol=1e-15) and np.linalg.eigvalsh(M).min() > 0
    # the power of the inertia forces is dT/dt along the motion (q + t v, v + t vd)
    f = consistent_inertia_forces(ci, state.p, g, v, vd)
    moved = state.perturbed(1j * H * v)
    dT = consistent_kinetic_energy_complex(ci, moved.p, v + 1j * H * vd).imag / H
    assert np.sum(f * v) == pytest.approx(dT, rel=1e-10)
    # and the residual's inertia is this one
    res = Residual(case, beam, gravity=False)
    assert np.allclose(res.inertia(state, v, vd), f, rtol=0, atol=1e-14 * np.abs(f).max())
    assert np.allclose(res.mass_matrix(state), M[6:, 6:])  # node 0 is clamped


def consistent_kinetic_energy_complex(ci, p, v):
    vv = v.reshape(-1)
    return 0.5 * vv @ consistent_mass_matrix(ci, p) @ vv


def test_kinetic_energy_helper_is_half_v_M_v():
    case, _, _ = offset_wing("cubic", n=3)
    beam = build_beam(case)
    v = np.arange(6.0 * beam.n_node).reshape(-1, 6) / 10
    p = BeamState.reference(beam).p
    assert consistent_kinetic_energy(beam.consistent, p, v) == pytest.approx(
        0.5 * v.reshape(-1) @ consistent_mass_matrix(beam.consistent, p) @ v.reshape(-1), rel=1e-14)


def _flap(kind, n):
    r = solve_modes(with_inertia(tang_dowell(n=n), kind), n=6, undeformed=True)
    return np.array([r.first("flap", k).frequency_hz for k in (1, 2, 3)])


@pytest.fixture(scope="module")
def refinement():
    return {kind: {n: _flap(kind, n) for n in (20, 40, 80)} for kind in ("lumped",) + KINDS}


def test_cantilever_flap_frequencies_converge_as_h2_to_euler_bernoulli(refinement):
    exact = np.array([b**2 / (2 * np.pi * TD_SPAN**2) * np.sqrt(TD["EI_flap"] / TD["mass"]) for b in BETA])
    for kind, f in refinement.items():
        err = {n: f[n] / exact - 1.0 for n in f}
        order = np.log2(np.abs(err[20] / err[40])), np.log2(np.abs(err[40] / err[80]))
        for o in order:
            assert np.all(np.abs(o - 2.0) < 0.1), (kind, order)
        richardson = (4 * f[80] - f[40]) / 3
        assert np.allclose(richardson, exact, rtol=2e-5), (kind, richardson / exact - 1)
        side = -1.0 if kind == "lumped" else 1.0
        assert np.all(side * err[20] > 0), (kind, err[20])
    # third flap mode at 20 elements: lumped -0.65 %, consistent +1.78 %, cubic +0.81 %
    e3 = {kind: refinement[kind][20][2] / exact[2] - 1 for kind in refinement}
    assert abs(e3["cubic"]) < abs(e3["consistent"])


def test_time_marching_conserves_the_consistent_energy():
    from flexwing.analysis.transient import mechanical_energy, simulate
    from flexwing.io.case_file import load_case, set_case_value
    from flexwing.solvers.integrator import IntegratorOptions
    from flexwing.system.dynamics import Dynamics
    from flexwing.system.residual import Residual

    base = set_case_value(load_case("tang_dowell_store"), "wing.elements", 10)
    base = set_case_value(base, "section.mass_axis", 0.45)
    # the linear element's rotations have only the sections' rotary inertia: give it some
    base = set_case_value(set_case_value(base, "section.inertia_flap", 1e-6), "section.inertia_lag", 1e-6)
    for kind in KINDS:
        case = set_case_value(base, "wing.inertia", kind)
        assert Dynamics(Residual(case))._fused_data() is None  # the fused step stands aside
        h = simulate(case, speed=0.0, t_end=0.3, dt=1e-3, perturbation="tip-twist-deg=40", aerodynamics=False,
                     damping=False, gravity=False, options=IntegratorOptions(rho_inf=0.95))
        assert h.converged, h.message
        E = np.array([mechanical_energy(h.beam, x, p, v) for x, p, v in zip(h.positions, h.rotations, h.velocities)])
        assert (E.max() - E.min()) / E[0] < 1e-3
        late = h.tip_twist_deg[-100:]
        assert late.max() == pytest.approx(40.0, rel=0.01)


def test_time_marching_refuses_linear_elements_without_rotary_inertia():
    """The Tang & Dowell sections have no flap or lag rotary inertia: the linear element leaves
    those nodal rotations massless (in directions that turn with the nodes), which time marching
    cannot start from; the modes solve with the singular mass matrix (the test above)."""
    from flexwing.analysis.transient import simulate
    from flexwing.errors import InputError
    from flexwing.io.case_file import load_case, set_case_value

    case = set_case_value(set_case_value(load_case("tang_dowell"), "wing.elements", 6), "wing.inertia", "consistent")
    assert build_beam(case).consistent.singular == "wing"
    with pytest.raises(InputError, match="wing.inertia"):
        simulate(case, speed=0.0, t_end=0.01, dt=1e-3, aerodynamics=False)
    cubic = set_case_value(case, "wing.inertia", "cubic")
    assert build_beam(cubic).consistent.singular is None


@pytest.mark.parametrize("kind", KINDS)
def test_at_rest_the_moving_residual_is_the_static_one(kind):
    """Gravity acts on the same nodal masses and first moments in statics and in motion: the
    static equilibrium under gravity (tip store, offset centre of mass) is at rest in the
    equations of motion, to the static solver's tolerance."""
    from flexwing.analysis.static import solve_static
    from flexwing.system.residual import Residual

    case = with_inertia(tang_dowell(n=10, store=True, gravity=9.80665), kind)
    case = replace(case, members=tuple(replace(m, sections=tuple(replace(s, mass_axis=0.45, inertia_flap=1e-7)
                                                                 for s in m.sections)) for m in case.members))
    eq = solve_static(case)
    assert eq.converged
    res = Residual(case, eq.beam)
    R_static, scale = res.static_residual(eq.state)
    zero = np.zeros((2, res.n_dof))  # a batch of two, as the integrator's tangents evaluate it
    R_moving = res.evaluate(BeamState(np.broadcast_to(eq.state.x, (2,) + eq.state.x.shape),
                                      np.broadcast_to(eq.state.p, (2,) + eq.state.p.shape)), zero, zero)[0]
    assert np.abs(R_static).max() < 1e-6 * scale  # the static solver's tolerance
    assert np.allclose(R_moving, R_static, rtol=0, atol=1e-12 * scale)
