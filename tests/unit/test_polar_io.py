"""Polar files: layouts, built-in names, provenance, and errors that name the file and line."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from flexwing.aero.models import make_model
from flexwing.aero.polar import FlatPlatePolar, builtin_names, load_polar
from flexwing.aero.polar_io import merge_polar_files, read_polar_table
from flexwing.errors import InputError

SHARED = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "polars"

GOOD = """# a hand-made polar
# second provenance line
alpha_deg,cl,cd,cm
-10,-0.9,0.02,0.01
-5,-0.5,0.01,0.0
0,0.0,0.008,0.0
5,0.5,0.01,-0.01
10,0.9,0.02,-0.02
15,1.1,0.05,-0.04
20,0.9,0.2,-0.08
"""

HEADER = "# comment\nalpha_deg,cl,cd,cm\n"
ROWS = ["-10,-0.9,0.02,0.01", "-5,-0.5,0.01,0.0", "0,0.0,0.008,0.0", "5,0.5,0.01,-0.01",
        "10,0.9,0.02,-0.02", "15,1.1,0.05,-0.04", "20,0.9,0.2,-0.08"]


def write(tmp_path, text, name="polar.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_builtin_names_load():
    assert set(builtin_names()) == {"naca0012", "naca0012_re5e6", "naca0018", "naca6315", "flat_plate"}
    for name in builtin_names():
        polar = load_polar(name)
        assert polar.name == name
        assert polar.provenance, "every shipped polar carries its provenance"
    assert isinstance(load_polar("flat_plate"), FlatPlatePolar)


def test_flat_plate_is_thin_airfoil_theory():
    p = load_polar("flat_plate")
    a = np.linspace(-0.3, 0.3, 7)
    assert np.allclose(p.cl(a), 2 * np.pi * a) and np.all(p.cd(a) == 0) and np.all(p.cm(a) == 0)
    assert np.all(p.f_st(a) == 1.0) and np.allclose(p.cl_fs(a), np.pi * a)
    assert (p.alpha0, p.CLa, p.CD0, p.CM0) == (0.0, 2 * np.pi, 0.0, 0.0)


def test_csv_reading_keeps_provenance_and_rows(tmp_path):
    path = write(tmp_path, GOOD)
    p = load_polar(path)
    assert p.provenance[:2] == ("a hand-made polar", "second provenance line")
    assert np.allclose(p.cl(np.radians([-5.0, 5.0, 15.0])), [-0.5, 0.5, 1.1], atol=1e-12)
    assert np.allclose(p.cd(np.radians([0.0, 20.0])), [0.008, 0.2], atol=1e-12)


def test_missing_cd_is_zero_and_missing_cm_is_the_flat_plate_centre_of_pressure(tmp_path):
    rows = "\n".join(",".join(r.split(",")[:2]) for r in ROWS)
    p = load_polar(write(tmp_path, "# only lift\nalpha_deg,cl\n" + rows + "\n"))
    a = np.radians([-7.0, 3.0, 12.0])
    assert np.all(p.cd(a) == 0.0)
    # cm = -cn (1 - cos a)/4: the normal force at x_cp = c/4 + c (1 - cos a)/4 (zero at 0 deg)
    ar = np.radians(p.alpha_deg_data)
    cn = p.cl_data * np.cos(ar)
    assert np.allclose(p.cm_data, -0.25 * (1 - np.cos(ar)) * cn, atol=1e-12)
    assert np.abs(p.cm(np.radians(3.0))) < 1e-3  # ~0 in attached flow
    assert any("No cd column" in s for s in p.provenance) and any("No cm column" in s for s in p.provenance)
    # the shipped NACA 0012 has no moment column: said so in its provenance
    assert any("No cm column" in s for s in load_polar("naca0012").provenance)


def test_whitespace_dat_with_xfoil_like_header(tmp_path):
    dat = """ XFOIL  Version 6.99
 Calculated polar for: hand-made
 Mach =   0.000     Re =     1.000 e 6     Ncrit =   9.000

   alpha    CL        CD       CDp       CM     Top_Xtr  Bot_Xtr
  ------ -------- --------- --------- -------- -------- --------
"""
    for a, cl, cd, cm in [(-10, -0.9, 0.02, 0.01), (-5, -0.5, 0.01, 0), (0, 0, 0.008, 0), (5, 0.5, 0.01, -0.01),
                          (10, 0.9, 0.02, -0.02), (15, 1.1, 0.05, -0.04), (20, 0.9, 0.2, -0.08)]:
        dat += f"  {a:6.2f} {cl:8.4f} {cd:9.5f} {cd / 2:9.5f} {cm:8.4f} 0.5 0.9\n"
    p = load_polar(write(tmp_path, dat, "polar.dat"))
    assert np.isclose(float(p.cl(math.radians(5.0))), 0.5)
    assert np.isclose(float(p.cm(math.radians(15.0))), -0.04)
    assert any("XFOIL" in s for s in p.provenance)


def test_a_path_works_wherever_a_name_does(tmp_path):
    path = write(tmp_path, GOOD)
    for source in (path, str(path)):
        assert make_model("wagner", source).polar.source == str(path)
        assert make_model("riso", source).n_states == 4


def test_shipped_naca6315_is_the_merge_of_the_digitised_files():
    """The shipped file is reproducible from the three digitised Risø Fig. 9 files."""
    files = [SHARED / f"risoe1354_fig9_static_{c}.csv" for c in ("cl", "cd", "cm")]
    if not all(f.exists() for f in files):
        pytest.skip("the shared digitised files are not beside the project")
    shipped = (Path(load_polar("naca6315").source)).read_text()
    assert merge_polar_files(*files) == shipped
    table = read_polar_table(load_polar("naca6315").source)
    assert sum("Risoe-R-1354" in s for s in table.provenance) == 3  # every file's provenance kept


# ---- bad files: InputError naming FILE and LINE -------------------------------------------
def rows_with(i, row):
    out = list(ROWS)
    out[i] = row
    return HEADER + "\n".join(out) + "\n"


BAD = [
    # (case, text, line, words in the message, model)
    ("non-monotonic alpha", rows_with(3, "-1,0.5,0.01,-0.01"), 6, "increase", None),
    ("duplicate alpha", rows_with(3, "0,0.5,0.01,-0.01"), 6, "increase", None),
    ("NaN", rows_with(2, "0,nan,0.008,0.0"), 5, "nan", None),
    ("infinite", rows_with(4, "10,0.9,inf,-0.02"), 7, "inf", None),
    ("not a number", rows_with(1, "-5,-0.5,abc,0.0"), 4, "not a number", None),
    ("missing value", rows_with(5, "15,1.1,0.05"), 8, "expected 4 values", None),
    ("missing cl column", HEADER.replace(",cl", ",cx") + "\n".join(ROWS) + "\n", 2, "missing column 'cl'", None),
    ("missing alpha column", HEADER.replace("alpha_deg", "beta") + "\n".join(ROWS) + "\n", 3, "alpha", None),
    ("no header", "# c\n0,0.0\n1,0.1\n", 2, "header", None),
    ("too few rows", HEADER + "\n".join(ROWS[:3]) + "\n", 5, "at least 4", None),
    ("no zero-lift angle", HEADER + "\n".join(ROWS[4:] + ["25,0.8,0.3,-0.1"]) + "\n", 3, "zero-lift", None),
    ("alpha beyond 180", rows_with(6, "190,0.9,0.2,-0.08"), 9, "outside", None),
    ("riso needs stall", HEADER + "\n".join(ROWS[:5]) + "\n", 7, "stall", "riso"),
]


@pytest.mark.parametrize("case,text,line,words,model", BAD, ids=[b[0] for b in BAD])
def test_bad_polar_files_name_file_and_line(tmp_path, case, text, line, words, model):
    path = write(tmp_path, text, "bad.csv")
    with pytest.raises(InputError) as info:
        if model:
            make_model(model, path)
        else:
            load_polar(path)
    message = str(info.value)
    assert f"{path}:{line}" in message, message
    assert words.lower() in message.lower(), message


def test_unknown_airfoil_name_is_an_input_error():
    with pytest.raises(InputError) as info:
        load_polar("naca9999")
    assert "naca0012" in str(info.value)  # the hint lists the built-in names


def test_missing_file_is_an_input_error(tmp_path):
    with pytest.raises(InputError):
        load_polar(tmp_path / "none.csv")
