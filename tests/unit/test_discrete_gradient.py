"""The strain energy's discrete gradient (the elastic forces of the energy-momentum scheme).

Properties that make the scheme conserve (Gonzalez 1996; Simo, Tarnow & Doblaré 1995), checked on
random finite increments of a structure with and without offset mass centres:

- the work identity V(q_1) - V(q_0) = sum f . dx_c + m . c exactly, for any increment (the
  invariants are quadratic in the centres and directors, the Cayley increment moves the directors
  by exactly hat(c) R_m): to round-off of the energy, 1e-12 relative;
- no resultant force nor moment about the origin of the midpoint configuration: round-off of the
  largest force, 1e-13 relative (times the span for the moment);
- at equal configurations it is the beam's internal force (conjugate to the mass centre's
  position: the moment about the centre): to the fourth-order difference of the energy's
  gradient, measured 7e-14 relative, hence 1e-11;
- the energy of the invariants is the element's strain energy: to round-off.
"""

from __future__ import annotations

import numpy as np
import pytest

from flexwing.io.case_file import load_case, loads_case
from flexwing.structure import discrete_gradient as DG
from flexwing.structure.beam import BeamState, internal_forces, strain_energy
from flexwing.structure.mesh import build_beam
from flexwing.structure.rotations import cross, matvec, quat_from_rotvec, quat_mul, quat_to_matrix, skew
from flexwing.system.energy_momentum import cayley_quaternion

OFFSET = """
[[member]]
name = "beam"
reference_line = [[0.0, 0.0, 0.0], [0.0, 10.0, 0.0]]
elements = 10
[member.section]
chord = 0.5
elastic_axis = 0.4
mass_axis = 0.55
GJ = 5e4
EI_flap = 1e4
EI_lag = 4e4
mass = 1.0
inertia_twist = 0.05
inertia_flap = 0.002
inertia_lag = 0.048
[[clamp]]
at = "beam:0"
"""


@pytest.fixture(params=["tang_dowell_store", "offset"])
def beam(request):
    case = load_case("tang_dowell_store") if request.param != "offset" else loads_case(OFFSET)
    return build_beam(case)


def _random_step(beam, rng):
    N = beam.n_node
    r, _ = DG.mass_centres(beam)
    span = float(np.ptp(beam.X0, axis=0).max())
    s0 = BeamState(beam.X0 + 0.01 * span * rng.standard_normal((N, 3)), quat_from_rotvec(0.1 * rng.standard_normal((N, 3))))
    R0 = quat_to_matrix(s0.p)
    xc0 = s0.x + matvec(R0, r)
    c = 0.05 * rng.standard_normal((N, 3))
    p1 = quat_mul(cayley_quaternion(c), s0.p)
    R1 = quat_to_matrix(p1)
    dxc = 0.003 * span * rng.standard_normal((N, 3))
    xc1 = xc0 + dxc
    s1 = BeamState(xc1 - matvec(R1, r), p1)
    return r, s0, s1, R0, R1, xc0, xc1, dxc, c


def test_cayley_increment_moves_the_directors_by_hat_c_times_their_midpoint():
    rng = np.random.default_rng(3)
    c = rng.standard_normal((5, 3))
    Q = quat_to_matrix(cayley_quaternion(c))
    R0 = quat_to_matrix(quat_from_rotvec(rng.standard_normal((5, 3))))
    R1 = Q @ R0
    np.testing.assert_allclose(R1 - R0, skew(c) @ (0.5 * (R0 + R1)), atol=1e-14)
    angle = np.arccos(np.clip((np.trace(Q, axis1=1, axis2=2) - 1) / 2, -1, 1))
    np.testing.assert_allclose(angle, 2 * np.arctan(np.linalg.norm(c, axis=1) / 2), rtol=1e-12)


def test_the_energy_of_the_invariants_is_the_strain_energy(beam):
    r, s0, *_ , R0, _, xc0, _, _, _ = _random_step(beam, np.random.default_rng(1))
    W = DG.element_energy(beam, DG.invariants(beam, R0, xc0), r).sum()
    assert W == pytest.approx(float(strain_energy(beam, s0)), rel=1e-13)


def test_the_work_identity_holds_for_finite_increments(beam):
    rng = np.random.default_rng(2)
    for _ in range(3):
        r, s0, s1, R0, R1, xc0, xc1, dxc, c = _random_step(beam, rng)
        f = DG.step_forces(beam, R0, R1, xc0, xc1, r)
        dV = float(strain_energy(beam, s1) - strain_energy(beam, s0))
        work = float(np.sum(f[:, :3] * dxc) + np.sum(f[:, 3:] * c))
        assert work == pytest.approx(dV, rel=1e-12, abs=1e-12 * float(strain_energy(beam, s0)))
        assert abs(dV) > 1e-3 * float(strain_energy(beam, s0))  # a real change of energy


def test_no_resultant_force_nor_moment_about_the_midpoint(beam):
    r, s0, s1, R0, R1, xc0, xc1, dxc, c = _random_step(beam, np.random.default_rng(4))
    f = DG.step_forces(beam, R0, R1, xc0, xc1, r)
    scale = np.abs(f).max()
    span = float(np.ptp(beam.X0, axis=0).max())
    xm = 0.5 * (xc0 + xc1)
    assert np.abs(f[:, :3].sum(axis=0)).max() < 1e-13 * scale * beam.n_node
    assert np.abs((cross(xm, f[:, :3]) + f[:, 3:]).sum(axis=0)).max() < 1e-13 * scale * span * beam.n_node


def test_at_equal_configurations_it_is_the_internal_force(beam):
    r, s0, *_ , R0, _, xc0, _, _, _ = _random_step(beam, np.random.default_rng(5))
    f = DG.step_forces(beam, R0, R0, xc0, xc0, r)
    fi = internal_forces(beam, s0)
    rc = matvec(R0, r)
    about_centre = np.concatenate((fi[:, :3], fi[:, 3:] + cross(fi[:, :3], rc)), axis=1)
    assert np.abs(f - about_centre).max() < 1e-11 * np.abs(fi).max()
