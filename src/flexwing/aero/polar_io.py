"""Reading airfoil polar files (CSV or whitespace ``.dat``) with their provenance.

Layout: any number of comment lines (``#``, ``!`` or ``%``; kept as provenance), an optional
free-text preamble (as written by XFOIL; also kept), a header line naming the columns, an
optional line of dashes, then one row per angle of attack.  Columns are found by name, case
and punctuation ignored: ``alpha_deg`` / ``alpha`` / ``aoa`` (degrees; ``alpha_rad`` in
radians), ``cl``, ``cd``, ``cm`` (about the quarter chord, nose-up positive).  ``cd`` and
``cm`` may be missing: they are then zero and a note says so in the provenance.  A column is
named once, and ``cd`` is never below zero.  Every error is an
:class:`~flexwing.errors.InputError` whose key is ``FILE:LINE``.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from flexwing.errors import InputError

COMMENT_PREFIXES = ("#", "!", "%")
_ALPHA_DEG = {"alpha", "alphadeg", "aoa", "aoadeg", "angle", "angledeg"}
_ALPHA_RAD = {"alpharad", "aoarad"}
MIN_ROWS = 4


@dataclass(frozen=True)
class ColumnFile:
    """Raw numeric columns of one file: ``columns[name]`` over the rows, with line numbers."""

    path: str
    names: tuple[str, ...]
    columns: dict
    lines: np.ndarray
    header_line: int
    comments: tuple[str, ...] = ()
    labels: tuple[str, ...] = ()  # the column names as written in the header (messages name these)

    @property
    def header(self) -> str:
        return ", ".join(self.labels or self.names)


@dataclass(frozen=True)
class PolarTable:
    """A validated static polar as read from a file (angles in degrees)."""

    path: str
    alpha_deg: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    cm: np.ndarray
    lines: np.ndarray
    header_line: int
    provenance: tuple[str, ...] = ()
    notes: tuple[str, ...] = field(default=())


def _norm(name: str) -> str:
    return re.sub(r"[^a-z0-9]", "", name.lower())


def _split(line: str, comma: bool) -> list[str]:
    if comma:
        return [tok.strip() for tok in line.split(",")]
    return line.split()


def _is_number(tok: str) -> bool:
    try:
        float(tok)
    except ValueError:
        return False
    return True


def read_columns(path) -> ColumnFile:
    """Numeric columns of a commented CSV / whitespace file with a header line."""
    path = Path(path)
    where = str(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise InputError(where, "file not found", value=where,
                         hint="give a built-in airfoil name or the path of a polar file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(where, f"cannot read the file ({exc})", value=where) from None
    comments: list[str] = []
    names: list[str] | None = None
    labels: tuple[str, ...] = ()
    comma = False
    header_line = 0
    rows: list[list[float]] = []
    lines: list[int] = []
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith(COMMENT_PREFIXES):
            comments.append(line.lstrip("#!% ").rstrip())
            continue
        if set(line) <= set("- \t"):
            continue
        if names is None:
            comma = "," in line
            tokens = _split(line, comma)
            if all(_is_number(tok) for tok in tokens if tok):
                raise InputError(f"{where}:{number}", "data row before any header line naming an alpha column",
                                 hint="the first non-comment line must name the columns, "
                                      "e.g. 'alpha_deg,cl,cd,cm'")
            normed = [_norm(tok) for tok in tokens]
            if any(n in _ALPHA_DEG | _ALPHA_RAD for n in normed):
                for j, n in enumerate(normed):
                    first = normed.index(n)
                    if n and first < j:
                        raise InputError(f"{where}:{number}", f"column {tokens[j].strip()} is given twice "
                                         f"(columns {first + 1} and {j + 1} of the header)", value=line,
                                         hint="name each column once")
                names = normed
                labels = tuple(tok.strip() for tok in tokens)
                header_line = number
            else:  # free-text preamble (XFOIL writes one): keep it with the provenance
                comments.append(line)
            continue
        tokens = _split(line, comma)
        if len(tokens) != len(names):
            raise InputError(f"{where}:{number}",
                             f"expected {len(names)} values (columns {', '.join(labels)}), "
                             f"found {len(tokens)}", value=line)
        values = []
        for label, tok in zip(labels, tokens):
            try:
                v = float(tok)
            except ValueError:
                raise InputError(f"{where}:{number}", f"column {label}: not a number, got {tok!r}", value=tok) from None
            if not math.isfinite(v):
                raise InputError(f"{where}:{number}", f"column {label}: value is {tok}", value=tok,
                                 hint="remove the row or give a finite value")
            values.append(v)
        rows.append(values)
        lines.append(number)
    if names is None:
        raise InputError(f"{where}:1", "no header line naming the columns",
                         hint="e.g. 'alpha_deg,cl,cd,cm' before the data rows")
    data = np.array(rows, dtype=float).reshape(len(rows), len(names))
    columns = {name: data[:, j] for j, name in enumerate(names)}
    return ColumnFile(where, tuple(names), columns, np.array(lines, dtype=int), header_line,
                      tuple(comments), labels)


def _alpha_column(cf: ColumnFile) -> np.ndarray:
    for name in cf.names:
        if name in _ALPHA_DEG:
            return cf.columns[name]
        if name in _ALPHA_RAD:
            return np.degrees(cf.columns[name])
    raise InputError(f"{cf.path}:{cf.header_line}", "missing column 'alpha_deg'",
                     value=cf.header)


def _check_alpha(cf: ColumnFile, alpha_deg: np.ndarray) -> None:
    where = cf.path
    if len(alpha_deg) < MIN_ROWS:
        last = cf.lines[-1] if len(cf.lines) else cf.header_line
        raise InputError(f"{where}:{last}", f"only {len(alpha_deg)} data rows; at least {MIN_ROWS} are needed",
                         hint="the table must cover the zero-lift angle and, for the riso model, stall")
    steps = np.diff(alpha_deg)
    bad = np.nonzero(steps <= 0.0)[0]
    if bad.size:
        i = bad[0] + 1
        raise InputError(f"{where}:{cf.lines[i]}",
                         f"alpha must increase strictly: {alpha_deg[i]:g} deg follows {alpha_deg[i - 1]:g} deg",
                         value=alpha_deg[i], hint="sort the rows by angle and remove duplicates")
    for i in (0, len(alpha_deg) - 1):
        if abs(alpha_deg[i]) > 180.0 + 1e-9:
            raise InputError(f"{where}:{cf.lines[i]}", f"alpha = {alpha_deg[i]:g} deg lies outside [-180, 180] deg",
                             value=alpha_deg[i])


def read_polar_table(path) -> PolarTable:
    """Read and validate a static polar file (see the module docstring for the layout)."""
    cf = read_columns(path)
    alpha_deg = _alpha_column(cf)
    if "cl" not in cf.columns:
        raise InputError(f"{cf.path}:{cf.header_line}", "missing column 'cl'", value=cf.header,
                         hint="the header must name the lift coefficient column 'cl'")
    _check_alpha(cf, alpha_deg)
    notes = []
    zeros = np.zeros_like(alpha_deg)
    cd = cf.columns.get("cd")
    cm = cf.columns.get("cm")
    if cd is None:
        notes.append("No cd column in the file: cd = 0 assumed by flexwing.")
        cd = zeros
    else:
        _check_drag(cf, cd)
    if cm is None:
        notes.append("No cm column in the file: cm assumed by flexwing from a centre of pressure that moves "
                     "from the quarter chord (attached flow, cm = 0) to mid-chord at 90 deg, "
                     "x_cp/c = 1/4 + (1 - cos alpha)/4, with the normal force of the table's cl and cd.")
        cm = missing_moment(alpha_deg, cf.columns["cl"], cd)
    return PolarTable(cf.path, alpha_deg, cf.columns["cl"], cd, cm, cf.lines, cf.header_line,
                      cf.comments + tuple(notes), tuple(notes))


def _check_drag(cf: ColumnFile, cd: np.ndarray) -> None:
    """A drag coefficient is never below zero."""
    bad = np.nonzero(cd < 0.0)[0]
    if bad.size:
        i = bad[0]
        label = cf.labels[cf.names.index("cd")] if cf.labels else "cd"
        raise InputError(f"{cf.path}:{cf.lines[i]}", f"{label} = {cd[i]:g} is below zero: a drag coefficient is "
                         f"zero or more", value=float(cd[i]), hint="check the sign and the column order")


def missing_moment(alpha_deg, cl, cd):
    """Quarter-chord moment of a polar given without one: the normal force of the table
    (cl cos a + cd sin a) acting at x_cp/c = 1/4 + (1 - cos a)/4, which is the quarter chord in
    attached flow (to second order in a: cm stays ~0 there, as for a symmetric section) and
    mid-chord at 90 deg, as for a flat plate in separated flow."""
    a = np.radians(np.asarray(alpha_deg, dtype=float))
    cn = np.asarray(cl) * np.cos(a) + np.asarray(cd) * np.sin(a)
    return -0.25 * (1.0 - np.cos(a)) * cn


def merge_polar_files(cl_path, cd_path, cm_path, *, step_deg: float = 0.5) -> str:
    """Merge separately digitised cl, cd and cm files onto one alpha grid.

    The grid is every ``step_deg`` inside the range all three files cover, plus its two ends;
    each coefficient is interpolated from its own file by monotone cubic (PCHIP)
    interpolation.  Returns the text of a CSV file that keeps every provenance line."""
    from scipy.interpolate import PchipInterpolator

    files = {"cl": read_columns(cl_path), "cd": read_columns(cd_path), "cm": read_columns(cm_path)}
    curves = {}
    lo, hi = -math.inf, math.inf
    for key, cf in files.items():
        a = _alpha_column(cf)
        if key not in cf.columns:
            raise InputError(f"{cf.path}:{cf.header_line}", f"missing column '{key}'", value=cf.header)
        _check_alpha(cf, a)
        if key == "cd":
            _check_drag(cf, cf.columns[key])
        curves[key] = PchipInterpolator(a, cf.columns[key])
        lo, hi = max(lo, a[0]), min(hi, a[-1])
    inner = np.arange(math.ceil(lo / step_deg) * step_deg, hi, step_deg)
    inner = inner[(inner - lo > 0.5 * step_deg) & (hi - inner > 0.5 * step_deg)]
    grid = np.concatenate([[lo], inner, [hi]])
    out = []
    for key, cf in files.items():
        out.extend(f"# {c}" for c in cf.comments)
    out.append(f"# Merged onto one alpha grid ({step_deg:g} deg steps over {lo:g} .. {hi:g} deg, the range all "
               "three digitised files cover) by monotone cubic (PCHIP) interpolation of each file.")
    out.append("alpha_deg,cl,cd,cm")
    for a in grid:
        out.append(f"{a:.5f},{float(curves['cl'](a)):.5f},{float(curves['cd'](a)):.5f},{float(curves['cm'](a)):.5f}")
    return "\n".join(out) + "\n"
