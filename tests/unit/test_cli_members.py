"""The command line on a structure of members: ``check`` lists members, joints and clamps,
``static --json`` gives every member's shape, ``--tip MEMBER`` picks the reported tip, and the
result files (VTK, plots) follow the topology rather than a chain of nodes.

The case (tests/data/cases/hinged_tip.toml) is a straight wing of two members tied by a hinge
about the flow axis, so the member shapes can be checked against the nodal output they come from.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from flexwing.cli import main

CASE = str(Path(__file__).resolve().parents[1] / "data" / "cases" / "hinged_tip.toml")


def _json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_check_summarises_members_joints_and_clamps(capsys):
    assert main(["check", CASE]) == 0
    text = capsys.readouterr().out
    assert "member inboard" in text and "member tip" in text
    assert "inboard:1.0 - tip:0.0 hinge about [1, 0, 0], spring 2 N m/rad" in text
    assert "clamps" in text and "inboard:0.0" in text
    doc = _json(capsys, ["check", CASE, "--json"])
    assert [m["name"] for m in doc["members"]] == ["inboard", "tip"]
    assert doc["members"][1]["span"] == pytest.approx(0.1)
    assert doc["joints"] == [{"at": ["inboard:1.0", "tip:0.0"], "kind": "hinge", "axis": [1.0, 0.0, 0.0],
                              "stiffness": 2.0, "damping": 0.0}]
    assert doc["clamps"] == ["inboard:0.0"]
    assert "span" not in doc  # the top-level wing keys belong to one-wing cases


def test_a_one_wing_case_keeps_its_summary(capsys):
    doc = _json(capsys, ["check", "tang_dowell_store", "--json"])
    assert doc["span"] == pytest.approx(0.4508) and doc["elements"] == 20
    assert [m["name"] for m in doc["members"]] == ["wing"] and doc["clamps"] == ["wing:0.0"]


def test_static_json_lists_every_member_and_tip_picks_the_member(capsys):
    doc = _json(capsys, ["static", CASE, "--json"])
    nodes = doc["nodes"]
    members = {m["name"]: m for m in doc["members"]}
    assert list(members) == ["inboard", "tip"]
    assert members["inboard"]["eta"][0] == 0.0 and members["tip"]["eta"][-1] == 1.0
    assert len(members["inboard"]["eta"]) == 15 and len(members["tip"]["eta"]) == 5
    # the default tip is the end of the first member, the same numbers as its member entry
    assert "tip_member" not in doc
    np.testing.assert_allclose(doc["tip"]["displacement"], members["inboard"]["displacement"][-1], rtol=0, atol=0)
    # every member displacement is a nodal displacement of the same run
    flat = np.asarray(nodes["displacement"])
    for m in members.values():
        for d in m["displacement"]:
            assert np.min(np.abs(flat - np.asarray(d)).max(axis=1)) == 0.0
    tip = _json(capsys, ["static", CASE, "--json", "--tip", "tip"])
    assert tip["tip_member"] == "tip"
    np.testing.assert_allclose(tip["tip"]["displacement"], members["tip"]["displacement"][-1], rtol=0, atol=0)
    assert tip["tip"]["twist_deg"] == members["tip"]["twist_deg"][-1]
    assert tip["tip"]["position"][1] == pytest.approx(0.45, abs=1e-3)


def test_tip_on_a_path(capsys):
    doc = _json(capsys, ["static", CASE, "--speeds", "10:20:2", "--tip", "tip", "--json"])
    assert doc["tip_member"] == "tip" and len(doc["path"]) == 2
    one = _json(capsys, ["static", CASE, "--speed", "20", "--tip", "tip", "--json"])
    np.testing.assert_allclose(doc["path"][-1]["tip_displacement"], one["tip"]["displacement"], rtol=1e-9, atol=1e-12)


def test_an_unknown_tip_member_is_an_input_error(capsys):
    assert main(["static", CASE, "--tip", "tipp"]) == 2
    err = capsys.readouterr().err
    assert "--tip" in err and "'tipp'" in err and "did you mean `tip`" in err and "Traceback" not in err


def test_vtk_and_plots_follow_the_topology(tmp_path, capsys):
    meshio = pytest.importorskip("meshio")
    out = tmp_path / "run"
    assert main(["static", CASE, "--out", str(out), "--plot", str(tmp_path / "s.png")]) == 0
    capsys.readouterr()
    mesh = meshio.read(out / "static.vtu")
    from flexwing.io.case_file import load_case
    from flexwing.structure.mesh import build_beam

    beam = build_beam(load_case(CASE))
    lines = dict((c.type, c.data) for c in mesh.cells)["line"]
    np.testing.assert_array_equal(lines, beam.conn)  # one line cell per element, no bridge across members
    assert beam.n_node == 20  # 15 + 5: the hinge's two points are two coincident nodes
    corners = mesh.points[beam.n_node:beam.n_node + 4 * beam.n_elem].reshape(-1, 4, 3)
    np.testing.assert_allclose(np.linalg.norm(corners[:, 1] - corners[:, 0], axis=1), beam.chord, rtol=1e-12)
    assert (tmp_path / "s.png").stat().st_size > 10_000
    assert main(["modes", CASE, "--n", "4", "--plot", str(tmp_path / "m.png")]) == 0


def test_check_names_an_inertia_other_than_the_default(capsys):
    assert main(["check", "tang_dowell", "--set", "wing.inertia=lumped-corrected"]) == 0
    assert "20 elements, lumped-corrected inertia" in capsys.readouterr().out
    assert main(["check", "tang_dowell"]) == 0
    assert "inertia" not in capsys.readouterr().out
    doc = _json(capsys, ["check", "tang_dowell", "--json"])
    assert doc["members"][0]["inertia"] == "lumped"
