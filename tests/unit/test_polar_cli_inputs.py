"""``flexwing polar``: a table step that would make too many angles is refused before any array is made."""

from __future__ import annotations

import json

import pytest

from flexwing.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("step", ["1e-9", "0.036"])
def test_a_step_that_makes_too_many_angles_is_refused_with_the_smallest_step(capsys, step):
    code, out, err = run(capsys, "polar", "naca0012", "--step-deg", step)
    assert code == 2 and "Traceback" not in err and out == "", err
    assert f"--step-deg: a step of {float(step):g} deg" in err and "-180 to 180 deg" in err, err
    assert "more than 10,000" in err and "the smallest step for this range is 0.03601 deg" in err, err


def test_the_smallest_step_shown_is_accepted(capsys):
    code, out, err = run(capsys, "polar", "naca0012", "--step-deg", "0.03601", "--json")
    assert code == 0, err
    assert 9_990 < len(json.loads(out)["table"]["alpha_deg"]) <= 10_000
