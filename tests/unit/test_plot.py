"""Plots and 3-D views on real results of the shipped Tang & Dowell wing with tip store
(10 elements), and ``flexwing plot`` re-drawing saved results.

Each test checks what is drawn against the result (the tip of the drawn wing is the computed
tip; the flutter marker sits at the computed flutter speed; the seed's reference values are
drawn where they exist), not only that a file appears.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from flexwing.analysis.flutter import flutter_sweep
from flexwing.analysis.modal import solve_modes
from flexwing.analysis.static import solve_static, static_path
from flexwing.errors import InputError
from flexwing.io.case_file import load_case, set_case_value
from flexwing.plot import flutter as fl
from flexwing.plot import static as st
from flexwing.plot import wing3d as w3
from flexwing.plot.common import TANG_DOWELL_FLUTTER, benchmark

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def case():
    return set_case_value(load_case("tang_dowell_store"), "wing.elements", 10)


@pytest.fixture(scope="module")
def static(case):
    return solve_static(case, speed=20.0)


@pytest.fixture(scope="module")
def path(case):
    return static_path(case, [0.0, 10.0, 20.0, 30.0])


@pytest.fixture(scope="module")
def modes(case):
    return solve_modes(case, n=6)


@pytest.fixture(scope="module")
def flutter(case):
    res = flutter_sweep(case, np.linspace(20.0, 40.0, 5), approach="linear", tolerance=0.5)
    assert res.flutter_speed is not None, "the fixture needs a flutter crossing in 20-40 m/s"
    return res


def _png(path):
    data = path.read_bytes()
    assert data[:8] == PNG and len(data) > 10_000
    return data


def _lines_3d(ax):
    return [ln for ln in ax.get_lines()]


def test_benchmarks_are_recognised_from_their_data(case):
    ref = benchmark(case)
    assert ref["flutter_speed"] == TANG_DOWELL_FLUTTER == {"linear": 32.5, "self-weight": 33.8, "nonlinear": 40.1}
    assert ref["frequencies_hz"][("flap", 1)] == 2.316 and ref["experiment_hz"][("twist", 1)] == 22.88
    assert benchmark(load_case("tang_dowell"))["frequencies_hz"][("flap", 1)] == 3.682
    assert "flutter_speed" not in benchmark(load_case("tang_dowell"))  # the seed's flutter speeds need the store
    assert benchmark(load_case("patil"))["flutter_speed"]["linear"] == 32.21
    assert benchmark(load_case("goland"))["flutter_speed"]["linear"] == 137.2
    assert benchmark(set_case_value(case, "section.GJ", 2.0)) is None
    assert benchmark(set_case_value(case, "store.0.eta", 0.5)) is None


def test_deformed_wing_is_drawn_from_the_state(tmp_path, static):
    ax = w3.plot_wing(static, file=tmp_path / "wing.png", svg=True)
    _png(tmp_path / "wing.png")
    assert (tmp_path / "wing.svg").read_text().lstrip().startswith("<?xml")
    line = next(ln for ln in _lines_3d(ax) if ln.get_label() == "U = 20 m/s")
    x, y, z = line.get_data_3d()
    np.testing.assert_allclose([x[-1], y[-1], z[-1]], static.tip_position)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == ["reference (undeformed)", "U = 20 m/s", "store"]
    assert f"{1e3 * static.tip_displacement[2]:.4g} mm" in ax.get_title()
    # the chord lines run from the leading edge to the trailing edge, one chord long
    _, le, te, _ = w3.section_lines(static.beam, static.state)
    np.testing.assert_allclose(np.linalg.norm(te - le, axis=1), 0.0508, rtol=1e-12)


def test_sections_turn_with_the_nodal_rotations(static):
    _, le, te, F = w3.section_lines(static.beam, static.state)
    chord_dir = (te - le) / np.linalg.norm(te - le, axis=1)[:, None]
    np.testing.assert_allclose(chord_dir, F[:, :, 0], atol=1e-12)
    # a nose-up twist raises the leading edge above the trailing edge, by the twist angle
    assert static.tip_twist_deg > 0
    rise_deg = np.rad2deg(np.arcsin((le[-1, 2] - te[-1, 2]) / 0.0508))
    assert rise_deg == pytest.approx(static.tip_twist_deg, rel=1e-2)  # to the small tilt of the bent span


def test_a_bare_state_is_drawn_with_its_mesh(tmp_path, static, case):
    from flexwing.structure.beam import BeamState

    state = BeamState(static.positions, np.asarray(static.state.p))
    ax = w3.plot_wing(state, beam=static.beam, case=case, file=tmp_path / "state.png")
    _png(tmp_path / "state.png")
    line = next(ln for ln in ax.get_lines() if ln.get_label() == "deformed")
    assert line.get_data_3d()[2][-1] == static.tip_position[2]
    with pytest.raises(InputError, match="beam="):
        w3.plot_wing(state)


def test_overlay_of_a_path(tmp_path, path):
    ax = w3.plot_wing(path, file=tmp_path / "path3d.png")
    _png(tmp_path / "path3d.png")
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels[1:5] == [f"U = {u:g} m/s" for u in (0, 10, 20, 30)] and labels[-1] == "store"


def test_mode_shapes(tmp_path, modes):
    fig = w3.plot_modes(modes, file=tmp_path / "modes.png")
    _png(tmp_path / "modes.png")
    titles = [a.get_title() for a in fig.axes]
    assert titles[0].startswith(f"flap 1: {modes.modes[0].frequency_hz:.4g} Hz")
    assert "seed 2.316" in titles[0] and "exp. 2.625" in titles[0]  # seed Table 1, with store
    twist = next(t for t in titles if t.startswith("twist 1"))
    assert "seed 23.833" in twist
    # the drawn mode is the equilibrium moved by the scaled shape
    m = modes.first("flap", 1)
    ax = w3.plot_mode(modes, "flap 1")
    a = w3.mode_amplitude(modes.equilibrium.beam, m.shape)
    line = next(ln for ln in ax.get_lines() if ln.get_label() == "+ mode")
    tip = line.get_data_3d()[2][-1]
    moved = modes.equilibrium.state.updated(a * m.shape)
    assert tip == pytest.approx(np.asarray(moved.x)[-1, 2])
    assert abs(tip - modes.equilibrium.tip_position[2]) == pytest.approx(0.15 * 0.4508, rel=0.05)


def test_mode_animation(tmp_path, modes):
    from PIL import Image

    out = w3.animate_mode(modes, "twist 1", file=tmp_path / "twist.gif", frames=6, fps=6, dpi=50)
    with Image.open(out) as im:
        assert im.format == "GIF" and im.n_frames == 6
    with pytest.raises(InputError, match="gif"):
        w3.animate_mode(modes, 1, file=tmp_path / "x.avi", frames=2)


def test_animation_of_a_time_history(tmp_path, path):
    from PIL import Image

    beam = path[0].beam
    X = np.stack([r.positions for r in path])
    P = np.stack([np.asarray(r.state.p) for r in path])
    out = w3.animate_states(beam, (X, P), file=tmp_path / "h.gif", times=np.arange(4) * 0.1, dpi=50)
    with Image.open(out) as im:
        assert im.n_frames == 4

    class History:  # the fields of a time history
        t = np.arange(4) * 0.1
        positions, rotations = X, P

    History.beam = beam
    out = w3.animate_history(History(), file=tmp_path / "h2.gif", every=2, dpi=50)
    with Image.open(out) as im:
        assert im.n_frames == 2


def test_equilibrium_path(tmp_path, path, case):
    linear = static_path(case, [0.0, 10.0, 20.0, 30.0], linear_structure=True)
    fig = st.plot_path({"nonlinear": path, "linear": linear}, file=tmp_path / "path.png")
    _png(tmp_path / "path.png")
    a_uz, a_tw = fig.axes
    assert a_uz.get_xlabel() == "airspeed U (m/s)" and "(m)" in a_uz.get_ylabel() and "deg" in a_tw.get_ylabel()
    nl = next(ln for ln in a_uz.get_lines() if ln.get_label() == "nonlinear")
    np.testing.assert_array_equal(nl.get_ydata(), [r.tip_displacement[2] for r in path])
    tw = next(ln for ln in a_tw.get_lines() if ln.get_label() == "linear")
    np.testing.assert_array_equal(tw.get_ydata(), [r.tip_twist_deg for r in linear])


def test_spanwise(tmp_path, path):
    fig = st.plot_spanwise(path[1:], file=tmp_path / "span.png")
    _png(tmp_path / "span.png")
    assert len(fig.axes) == 5  # uz, ux, twist, alpha, cl (the wing flies)
    cl = fig.axes[4].get_lines()[-1]
    np.testing.assert_array_equal(cl.get_ydata(), path[-1].strips["cl"])


def test_vg_marks_flutter_and_the_seed_value(tmp_path, flutter, case):
    fig = fl.plot_vg(flutter, file=tmp_path / "vg.png", case=case)
    _png(tmp_path / "vg.png")
    top, bottom = fig.axes[:2]
    vlines = {round(ln.get_xdata()[0], 6) for ln in bottom.get_lines() if len(set(ln.get_xdata())) == 1}
    assert round(flutter.flutter_speed, 6) in vlines and TANG_DOWELL_FLUTTER["linear"] in vlines
    labels = [t.get_text() for t in top.get_legend().get_texts()]
    assert "published flutter (linear): 32.5 m/s" in labels
    assert any(lab.startswith(f"flutter: {flutter.flutter_speed:.4g} m/s") for lab in labels)
    j = fl.flutter_branch(flutter)
    assert flutter.branch_kinds[j] == flutter.flutter_mode
    zeta = flutter.damping_ratio[:, j]
    assert zeta[0] > 0 > zeta[-1]  # the branch drawn as the flutter branch does cross
    assert bottom.get_ylabel().startswith("damping ratio")
    growth = fl.plot_vg(flutter, damping="growth", normalise=True)
    assert growth.axes[1].get_ylabel() == "growth rate Re s (1/s)"


def test_root_locus(tmp_path, flutter, case):
    ax = fl.plot_root_locus(flutter, file=tmp_path / "rl.png", case=case)
    _png(tmp_path / "rl.png")
    star = next(ln for ln in ax.get_lines() if ln.get_label().startswith("flutter"))
    assert star.get_xdata()[0] == 0.0 and star.get_ydata()[0] == flutter.flutter_frequency_hz
    assert ax.get_xlabel().startswith("Re s (1/s)") and ax.get_ylabel() == "Im s / 2π (Hz)"


def test_flutter_mode(tmp_path, flutter, case):
    ax = w3.plot_flutter_mode(flutter, file=tmp_path / "fm.png", case=case)
    _png(tmp_path / "fm.png")
    assert f"{flutter.flutter_speed:.4g} m/s" in ax.get_title()
    with pytest.raises(InputError, match="mesh"):
        w3.plot_flutter_mode(flutter)  # linear approach: no equilibrium, no mesh without the case


def test_store_sweep(tmp_path, case):
    rows = []
    for eta in (0.4, 0.7, 1.0):
        m = solve_modes(set_case_value(case, "store.0.eta", eta), n=5)
        rows.append({"store_eta": eta, "modes": [{"frequency_hz": x.frequency_hz, "kind": x.kind, "order": x.order}
                                                 for x in m.modes]})
    ax = fl.plot_store_sweep({"store_sweep": rows}, file=tmp_path / "ss.png", case=case)
    _png(tmp_path / "ss.png")
    flap1 = next(ln for ln in ax.get_lines() if ln.get_label() == "flap 1")
    np.testing.assert_array_equal(flap1.get_xdata(), [0.4, 0.7, 1.0])
    assert np.all(np.diff(flap1.get_ydata()) < 0)  # the store moving out lowers the first flap frequency
    seed = [ln for ln in ax.get_lines() if ln.get_marker() == "D"]
    assert sorted(ln.get_ydata()[0] for ln in seed) == sorted(
        f for k, f in benchmark(case)["frequencies_hz"].items() if k in {(x["kind"], x["order"]) for x in rows[-1]["modes"]})


def test_importing_flexwing_and_its_plot_modules_does_not_load_matplotlib():
    code = ("import sys, flexwing, flexwing.plot.wing3d, flexwing.plot.static, flexwing.plot.flutter, "
            "flexwing.io.results, flexwing.commands.plotting; print('matplotlib' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_the_same_figure_gives_the_same_bytes(tmp_path, flutter, case):
    for k in range(2):
        fl.plot_vg(flutter, case=case, file=tmp_path / f"vg{k}.png", svg=True)
    assert (tmp_path / "vg0.png").read_bytes() == (tmp_path / "vg1.png").read_bytes()
    assert (tmp_path / "vg0.svg").read_bytes() == (tmp_path / "vg1.svg").read_bytes()
