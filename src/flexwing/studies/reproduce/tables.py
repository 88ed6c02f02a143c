"""Tables of the reproduction: CSV files (full precision, no run metadata) and their display.

A table is a list of rows (dicts with the same keys).  The CSV holds every float at full
precision (``repr``), an empty cell where there is no value; the report and the validation
document read the CSV back and format it with :data:`COLUMNS`, so what they show is what the
file holds.
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

from flexwing.io.atomic import write_text


def pct(ours, ref):
    """Relative difference (%) of ``ours`` from ``ref``; None when either is missing."""
    if ours is None or ref is None or not math.isfinite(ours) or not ref:
        return None
    return 100.0 * (ours - ref) / ref


def _cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float) or hasattr(v, "dtype"):
        v = float(v)
        return repr(v) if math.isfinite(v) else ""
    return str(v)


def csv_text(rows: list[dict]) -> str:
    buf = io.StringIO()
    if rows:
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(list(rows[0]))
        for r in rows:
            w.writerow([_cell(r.get(k)) for k in rows[0]])
    return buf.getvalue()


def write_csv(path: Path, rows: list[dict]) -> Path:
    return write_text(path, csv_text(rows))


def read_csv(path: Path) -> tuple[list[str], list[dict]]:
    """(columns, rows) with numbers as floats and empty cells as None."""
    with open(path, newline="", encoding="utf-8") as fh:
        rd = csv.DictReader(fh)
        cols = list(rd.fieldnames or [])
        rows = [{k: _parse(v) for k, v in r.items()} for r in rd]
    return cols, rows


def _parse(v: str):
    if v == "":
        return None
    try:
        return float(v)
    except ValueError:
        return v


# ---- display ----------------------------------------------------------------------------------
#: column name -> (header, format); formats: "f3" = 3 decimals, "g4" = 4 significant digits,
#: "+f2" = signed 2 decimals, "s" = text.  Columns not listed are shown with "g6".
COLUMNS = {
    "configuration": ("configuration", "s"),
    "mode": ("mode", "s"),
    "kind": ("kind", "s"),
    "order": ("order", "i"),
    "paper_model_hz": ("paper NL model (Hz)", "f3"),
    "paper_experiment_hz": ("experiment (Hz)", "f3"),
    "paper_percent": ("paper Δ vs exp. (%)", "+f2"),
    "flexwing_hz": ("flexwing (Hz)", "f3"),
    "diff_model_pct": ("Δ vs paper model (%)", "+f2"),
    "diff_experiment_pct": ("Δ vs experiment (%)", "+f2"),
    "flexwing_undeformed_hz": ("flexwing, undeformed (Hz)", "f3"),
    "approach": ("approach", "s"),
    "u0_m_s": ("U0 (m/s)", "g4"),
    "paper_flutter_m_s": ("paper flutter (m/s)", "f1"),
    "flexwing_flutter_m_s": ("flexwing flutter (m/s)", "f2"),
    "diff_pct": ("Δ (%)", "+f2"),
    "flexwing_frequency_hz": ("flutter frequency (Hz)", "f3"),
    "flexwing_mode": ("flutter branch", "s"),
    "flexwing_divergence_m_s": ("divergence (m/s)", "f2"),
    "eigenvectors": ("structural coordinates", "s"),
    "twist1_min_damping_ratio": ("twist 1: lowest damping ratio (U ≥ 10 m/s)", "+f5"),
    "twist1_min_damping_speed_m_s": ("at U (m/s)", "g4"),
    "quantity": ("quantity", "s"),
    "unit": ("unit", "s"),
    "paper": ("paper", "g6"),
    "flexwing": ("flexwing", "g6"),
    "difference": ("flexwing − paper", "+g4"),
    "source": ("source in the paper", "s"),
    "speed_m_s": ("U (m/s)", "g4"),
    "store_eta": ("store position η", "f2"),
    "crossing_below_u0": ("unstable at U0", "s"),
    "sweep": ("sweep", "s"),
    "direction": ("direction", "s"),
    "state": ("end state", "s"),
    "re_per_s": ("Re s (1/s)", "g5"),
    "im_over_2pi_hz": ("Im s / 2π (Hz)", "g5"),
    "tip_twist_per_tip_uz_rad_m_abs": ("|tip twist / tip u_z| (rad/m)", "g4"),
    "tip_twist_per_tip_uz_phase_deg": ("phase of tip twist against tip u_z (deg)", "f1"),
    "flexwing_difference_pct": ("flexwing: (linear − nonlinear)/nonlinear (%)", "+f1"),
    "paper_difference_pct": ("paper (%)", "g3"),
    # the Pazy wing (flexwing.studies.reproduce.pazy)
    "gvt_hz": ("test, GVT (Hz)", "f2"),
    "um_nast_hz": ("UM/NAST (Hz)", "f4"),
    "flexwing_no_weight_hz": ("flexwing, no weight (Hz)", "f4"),
    "flexwing_in_the_tunnel_hz": ("flexwing, in the tunnel (Hz)", "f4"),
    "diff_um_nast_pct": ("Δ vs UM/NAST (%)", "+f3"),
    "diff_gvt_pct": ("Δ vs test (%)", "+f2"),
    "test_pct": ("test", "f2"),
    "um_nast_tip_loss_pct": ("UM/NAST, tip loss", "f2"),
    "um_nast_spanwise_slopes_pct": ("UM/NAST, spanwise slopes", "f2"),
    "strip_theory_pct": ("strip theory", "f2"),
    "tip_loss_pct": ("tip loss", "f2"),
    "lifting_line_pct": ("lifting line", "f2"),
    "lifting_line_vs_test_pct": ("Δ lifting line vs test (%)", "+f1"),
    "tip_loss_vs_test_pct": ("Δ tip loss vs test (%)", "+f1"),
    "root_angle_deg": ("root angle (deg)", "g3"),
    "test": ("test", "f2"),
    "um_nast": ("UM/NAST", "f2"),
    "strip_theory": ("strip theory", "f2"),
    "tip_loss": ("tip loss", "f2"),
    "lifting_line": ("lifting line", "f2"),
}


def fmt(value, spec: str) -> str:
    if value is None:
        return "–"
    if spec == "s" or isinstance(value, str):
        return str(value)
    v = float(value)
    if not math.isfinite(v):
        return "–"
    if spec == "i":
        return f"{int(round(v))}"
    sign = "+" if spec.startswith("+") else ""
    body = spec.lstrip("+")
    kind, digits = body[0], int(body[1:] or 6)
    return f"{v:{sign}.{digits}{'f' if kind == 'f' else 'g'}}"


_UNITS = (("_m_s", "m/s"), ("_per_s", "1/s"), ("_deg", "deg"), ("_hz", "Hz"), ("_rad", "rad"), ("_pct", "%"),
          ("_m", "m"), ("_s", "s"))


def header_and_format(column: str) -> tuple[str, str]:
    """Display header and format of a column: from :data:`COLUMNS`, else from the name, whose
    suffix gives the unit (``_m``, ``_m_s``, ``_deg``, ``_hz``, ``_per_s``, ...)."""
    if column in COLUMNS:
        return COLUMNS[column]
    import re

    name, unit = column, ""
    for suffix, u in _UNITS:
        if name.endswith(suffix):
            name, unit = name[: -len(suffix)], u
            break
    name = re.sub(r"root(\d+)(?:p(\d+))?deg", lambda m: f"root {m.group(1)}{'.' + m.group(2) if m.group(2) else ''}°",
                  name)
    name = name.replace("_", " ")
    return (f"{name} ({unit})" if unit else name), "g6"


def display_rows(columns: list[str], rows: list[dict]) -> tuple[list[str], list[list[str]]]:
    """(headers, formatted cells) of a table read by :func:`read_csv`."""
    specs = [header_and_format(c) for c in columns]
    return [h for h, _ in specs], [[fmt(r.get(c), f) for c, (_, f) in zip(columns, specs)] for r in rows]
