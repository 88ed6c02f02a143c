"""The strip quantities of a static equilibrium, computed when first read.

A flutter sweep or a static path solves many equilibria whose strips (angle, lift, ... per strip)
are seldom read, so :func:`flexwing.analysis.static.solve_static` hands them over as a
:class:`flexwing.results.static.StripQuantities`, a read-only dict that computes them once, on
the first look.  What must hold: the values are those of the eager computation to the last bit
(the same function of the same state), computed by the kernels that were in use when the
equilibrium was solved, once, and a copy (pickle, as for a sweep's worker processes) is a plain
dict.  Reference: the eager call itself, ``residual.strips.quantities(residual.aero_state(state))``.
"""

from __future__ import annotations

import json
import pickle

import numpy as np
import pytest

from flexwing import compiled
from flexwing.aero.strips import StripTheory
from flexwing.analysis.static import solve_static, static_residual
from flexwing.io.case_file import load_case
from flexwing.results.static import StripQuantities

SPEED = 25.0


@pytest.fixture(scope="module")
def case():
    return load_case("tang_dowell_naca0012")


def _eager(case, res):
    system = static_residual(case, speed=res.speed)
    return system.strips.quantities(system.aero_state(res.state))


def test_the_values_are_those_of_the_eager_computation(case):
    res = solve_static(case, speed=SPEED)
    assert isinstance(res.strips, StripQuantities)
    want = _eager(case, res)
    assert set(res.strips) == set(want) and len(res.strips) == len(want)
    for key, value in want.items():
        np.testing.assert_array_equal(res.strips[key], value)
    assert res.strips.get("no such quantity") is None
    assert "induced_alpha_deg" in res.strips


def test_computed_once_on_the_first_read(case, monkeypatch):
    calls = []
    original = StripTheory.quantities

    def counting(self, *args, **kwargs):
        calls.append(1)
        return original(self, *args, **kwargs)

    monkeypatch.setattr(StripTheory, "quantities", counting)
    res = solve_static(case, speed=SPEED)
    assert calls == []  # solving computed none
    first = res.strips["cl"]
    assert res.strips["cl"] is first and list(res.strips) and dict(res.strips)
    assert calls == [1]


def test_computed_by_the_kernels_in_use_when_solved(case, monkeypatch):
    """An equilibrium solved with the numpy reference and read with the compiled kernels on (or the
    other way round) still has its strips from the kernels it was solved with, and the choice in use
    is left as it was."""
    seen = []
    original = StripTheory.quantities

    def recording(self, *args, **kwargs):
        seen.append(compiled.in_use())
        return original(self, *args, **kwargs)

    monkeypatch.setattr(StripTheory, "quantities", recording)
    for solved_with in (False, True):
        with compiled.use_compiled(solved_with):
            res = solve_static(case, speed=SPEED)
        with compiled.use_compiled(not solved_with):
            res.strips["cl"]
            assert compiled.in_use() is (not solved_with)
        assert seen[-1] is solved_with


def test_a_copy_is_a_plain_dict(case):
    res = solve_static(case, speed=SPEED)
    back = pickle.loads(pickle.dumps(res))
    assert type(back.strips) is dict
    for key, value in res.strips.items():
        np.testing.assert_array_equal(back.strips[key], value)
    assert repr(res.strips) == repr(dict(res.strips))


def test_static_json_has_the_strips(case, tmp_path, capsys):
    from flexwing.cli import main

    assert main(["static", "tang_dowell_naca0012", "--speed", str(SPEED), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(doc["strips"]) >= {"eta", "alpha_deg", "induced_alpha_deg", "cl", "lift_per_span"}
    assert len(doc["strips"]["cl"]) == len(doc["strips"]["eta"]) > 0
