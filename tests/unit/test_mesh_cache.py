"""The beam model of a case is built once (flexwing.structure.mesh.build_beam keeps the beams of
the cases asked for last), and the strains of all mode shapes are taken in one complex step
(flexwing.structure.modes.label_modes): neither changes a number."""

from __future__ import annotations

import gc
from dataclasses import replace

import numpy as np

from flexwing.analysis.modal import solve_modes
from flexwing.io.case_file import load_case, set_case_value
from flexwing.structure import mesh
from flexwing.structure.modes import strain_energy_fractions


def test_a_case_gives_its_beam_again_and_another_case_its_own():
    case = load_case("tang_dowell_store")
    beam = mesh.build_beam(case)
    assert mesh.build_beam(case) is beam
    twin = replace(case)  # equal, but another object: built anew, the same arrays
    other = mesh.build_beam(twin)
    assert other is not beam
    for name in ("X0", "conn", "L0", "E", "C", "mass", "S", "J"):
        np.testing.assert_array_equal(getattr(other, name), getattr(beam, name))
    finer = set_case_value(case, "wing.elements", 12)
    assert mesh.build_beam(finer).n_elem == 12 and beam.n_elem != 12


def test_a_case_that_is_gone_takes_its_beam_with_it():
    case = set_case_value(load_case("tang_dowell"), "wing.elements", 7)
    mesh.build_beam(case)
    key = id(case)
    assert key in mesh._BEAMS
    del case
    gc.collect()
    assert key not in mesh._BEAMS or mesh._BEAMS[key][0]() is not None  # gone, or the key reused since


def test_at_most_so_many_beams_are_kept():
    cases = [set_case_value(load_case("tang_dowell"), "wing.elements", 4 + k) for k in range(mesh._BEAMS_KEPT + 3)]
    for c in cases:
        mesh.build_beam(c)
    assert len(mesh._BEAMS) <= mesh._BEAMS_KEPT
    assert mesh.build_beam(cases[-1]) is mesh.build_beam(cases[-1])


def test_the_labels_of_all_modes_at_once_are_those_of_each_alone():
    """The energy fractions of each mode, from the strains of all shapes in one batch, equal (bit
    for bit) those of the shape taken alone, about a deformed equilibrium."""
    case = load_case("tang_dowell_store")
    res = solve_modes(case, n=10)
    state = res.equilibrium.state
    for m in res.modes:
        assert strain_energy_fractions(res.beam, state, m.shape) == m.energy_fractions
    assert [m.kind for m in res.modes][:4] == ["flap", "lag", "flap", "twist"]
