"""The ``inertia`` key of ``[wing]`` and ``[[member]]``: validation, defaults, round trip."""

from __future__ import annotations

import numpy as np
import pytest

from flexwing.errors import InputError
from flexwing.io.case_file import case_to_toml, load_case, loads_case, set_case_value
from flexwing.structure.mesh import build_beam


def _with_wing_key(value: str) -> str:
    text = case_to_toml(load_case("tang_dowell"))
    return text.replace("elements = 20\n", f"elements = 20\ninertia = {value}\n", 1)


def test_default_is_lumped_and_not_written():
    case = load_case("tang_dowell")
    assert case.wing.inertia == "lumped"
    assert "inertia =" not in case_to_toml(case)
    assert build_beam(case).consistent is None


@pytest.mark.parametrize("kind", ["consistent", "cubic"])
def test_wing_key_round_trips(kind):
    case = loads_case(_with_wing_key(f'"{kind}"'))
    assert case.wing.inertia == kind
    again = loads_case(case_to_toml(case))
    assert again.wing.inertia == kind
    assert build_beam(again).consistent is not None


def test_unknown_value_names_the_key_and_the_choices():
    with pytest.raises(InputError) as err:
        loads_case(_with_wing_key('"consistant"'))
    assert "wing.inertia" in str(err.value)
    assert "consistent" in str(err.value)


def test_wrong_type_is_an_error():
    with pytest.raises(InputError, match="wing.inertia"):
        loads_case(_with_wing_key("1"))


def test_member_key_round_trips_and_mixes_with_lumped_members():
    case = load_case("hale")
    name = case.members[0].name
    case = set_case_value(case, f"member.{name}.inertia", "cubic")
    assert case.member(name).inertia == "cubic"
    assert all(m.inertia == "lumped" for m in case.members if m.name != name)
    again = loads_case(case_to_toml(case))
    assert [m.inertia for m in again.members] == [m.inertia for m in case.members]
    beam = build_beam(again)
    mm = next(m for m in beam.members if m.name == name)
    assert np.array_equal(beam.consistent.elements, mm.elements)
    # the mass and first moments gravity acts on are those of the lumped model
    lumped = build_beam(load_case("hale"))
    assert np.array_equal(beam.consistent.gravity_mass, lumped.mass)
    assert np.array_equal(beam.consistent.gravity_S, lumped.S)
