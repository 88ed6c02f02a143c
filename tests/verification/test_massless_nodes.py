"""Nodes without mass: a structure whose inertia is all in point masses, on a mesh finer than them.

Reference: a massless cantilever of length L with a point mass m at its tip (Euler-Bernoulli,
shear-rigid): the tip stiffness 3 EI / L^3 gives the one mode per direction of the tip mass,
omega^2 = 3 EI / (m L^3) in flap and in lag, and the torsion of the tip body against the twist
stiffness, omega^2 = GJ / (L J_y) (every textbook of structural dynamics, e.g. Meirovitch,
*Fundamentals of Vibrations*, 2001, §1.10).  The beam elements of flexwing are exact for the
cantilever under an end load only in the limit h -> 0 (two-node elements, one-point integration:
error h^2): 20 elements give the tip flexibility within 1e-3, and the frequency within 0.05 %.

The mass matrix is singular (the 19 inner nodes carry none): the natural modes (inverse iteration
form), the state-space eigenvalues without a modal basis (generalised problem, infinite
eigenvalues left out) and the time integrator's start (the massless nodes' accelerations are
algebraic) must all stay right.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from flexwing.analysis.modal import solve_modes
from flexwing.model import Flight, Member, Section, Store, clamped_wing
from flexwing.solvers.eigen import state_space_eigen
from flexwing.system.linear import linearise
from flexwing.system.residual import Residual

L, EI, EI_LAG, GJ, M, JY = 1.0, 1.0, 100.0, 1.0, 1.0, 1e-4


def tip_mass_beam(mass=0.0, elements=20):
    sec = Section(chord=0.1, GJ=GJ, EI_flap=EI, EI_lag=EI_LAG, mass=mass, inertia_twist=mass * 1e-4)
    wing = Member("wing", reference_line=((0.0, 0.0, 0.0), (0.0, L, 0.0)), elements=elements, sections=(sec,))
    tip = Store(eta=1.0, mass=M, inertia=(1e-8, JY, 1e-8))
    return clamped_wing(wing, stores=(tip,), flight=Flight(gravity=0.0))


EXACT_HZ = {"flap": math.sqrt(3 * EI / (M * L**3)) / (2 * math.pi),
            "lag": math.sqrt(3 * EI_LAG / (M * L**3)) / (2 * math.pi),
            "twist": math.sqrt(GJ / (L * JY)) / (2 * math.pi)}


def test_natural_modes_of_a_massless_beam_with_a_tip_mass():
    """Six modes exist (the tip body's six degrees of freedom), however many are asked for; the
    flap, lag and twist ones have the exact frequencies within 0.1 %."""
    res = solve_modes(tip_mass_beam(), n=12, undeformed=True)
    assert len(res.modes) == 6
    for kind, f in EXACT_HZ.items():
        got = [m.frequency_hz for m in res.modes if m.kind == kind]
        assert got and got[0] == pytest.approx(f, rel=1e-3), kind
    assert np.all(np.isfinite([m.shape for m in res.modes]))


def test_little_mass_is_the_limit_of_no_mass():
    """Sections with 1e-9 of the tip mass per metre give the massless beam's frequencies to 1e-6."""
    f0 = solve_modes(tip_mass_beam(0.0), n=3, undeformed=True).frequencies_hz
    f1 = solve_modes(tip_mass_beam(1e-9), n=3, undeformed=True).frequencies_hz
    assert np.allclose(f1, f0, rtol=1e-6)


def test_state_space_eigenvalues_without_a_modal_basis():
    """The first-order system B y' = A y on the unknowns themselves, with its singular B, has the
    natural frequencies of the modes as its eigenvalues (in vacuo, undamped: on the imaginary
    axis), within 1e-5: on the nodal unknowns the tangent carries the round-off of the stiff axial
    and shear terms that the modes' strain chart keeps apart (measured 1.3e-7 on the lowest)."""
    case = tip_mass_beam()
    op = Residual(case, gravity=False)
    state = op.reference_state()
    e = state_space_eigen(linearise(op, state), 0.0)
    f = np.sort(e.frequency_hz[e.frequency_hz > 1e-6])
    modes = solve_modes(case, n=6, undeformed=True).frequencies_hz
    assert f.size == 6
    assert np.allclose(f, np.sort(modes), rtol=1e-5)
    assert np.all(np.abs(e.values.real) <= 1e-6 * np.abs(e.values))


def test_time_marching_starts_and_rings_at_the_frequency():
    """From a tip velocity the tip oscillates in flap at the mode's frequency (1 %, the scheme's
    period error at 50 steps a period): the massless nodes follow quasi-statically."""
    from flexwing.analysis.transient import simulate
    from flexwing.results.limit_cycle import dominant_mode

    case = tip_mass_beam()
    T = 1.0 / EXACT_HZ["flap"]
    h = simulate(case, speed=0.0, t_end=4 * T, dt=T / 50, perturbation="tip-velocity=0.01")
    assert h.converged, h.message
    _, omega = dominant_mode(h.t, h.tip_displacement[:, 2])
    assert omega / (2 * math.pi) == pytest.approx(EXACT_HZ["flap"], rel=0.01)


def test_massless_unknowns_from_the_mass_matrix_agree_with_the_nodal_blocks():
    """The count of unknowns without mass is the same taken from the assembled mass matrix (as the
    flutter sweep's modes have it) as from the nodal blocks, and so are the modes: the 19 inner
    nodes of the massless beam, none of the Tang & Dowell wing's."""
    from flexwing.io.case_file import load_case
    from flexwing.structure.beam import BeamState
    from flexwing.structure.mesh import build_beam
    from flexwing.system.linear import _massless_unknowns, natural_modes

    for case, massless in ((tip_mass_beam(), 19 * 6), (load_case("tang_dowell_store"), 0)):
        r = Residual(case, build_beam(case))
        state = BeamState.reference(r.beam)
        Mm = r.mass_matrix(state)
        assert _massless_unknowns(r, state, Mm) == _massless_unknowns(r, state) == massless
        w_a, v_a = natural_modes(r, state, 12, M=Mm)
        w_b, v_b = natural_modes(r, state, 12)
        assert np.array_equal(w_a, w_b) and np.array_equal(v_a, v_b)
