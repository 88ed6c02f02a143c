"""Helpers shared by the subcommands: case arguments, numeric arguments and their ranges, output
paths, the effective case changes, JSON and tables.

Every numeric argument of every command is declared with :func:`add_number` (one number) or
:func:`add_range` (``start:stop:count`` or a comma list) and a :class:`Bounds`: the allowed range
is written into the argument's ``--help`` and checked when the command line is read, before
anything is computed; a value that is not finite or out of range stops the command with exit
code 2 and a message naming the argument.  Checks that involve two arguments (``--dt`` against
``--t-end``) are made by the command before it starts, with :class:`~flexwing.errors.InputError`.
Output paths (``--out DIR``, ``--plot FILE``) are checked the same way: :func:`check_out_dir`,
:func:`check_figure_path`.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from flexwing.errors import InputError
from flexwing.io.jsontypes import plain
from flexwing.plot.common import FIGURE_SUFFIXES  # the figure formats of --plot

# ---- limits of the models, shared by the commands --------------------------------------------------

#: airspeeds (m/s): strip theory here is incompressible; above the speed of sound at sea level it means nothing
MAX_SPEED = 340.0
#: points of a range (speeds, frequencies, gust gradients, ...)
MAX_COUNT = 10_000
#: time steps of one time-marching run
MAX_STEPS = 10_000_000


@dataclass(frozen=True)
class Bounds:
    """The values a numeric argument may take: finite, between ``low`` and ``high`` (an end left
    out when ``low_open`` / ``high_open``; None: no bound on that side), whole numbers when
    ``integer``; ``unit`` is shown with the range."""

    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    integer: bool = False
    unit: str = ""

    def describe(self) -> str:
        """The range in words: ``"0 < value <= 340 m/s"``, ``"an integer >= 1"``."""
        what = "an integer" if self.integer else "a finite number"
        g = (lambda v: f"{v:g}")
        unit = f" {self.unit}" if self.unit else ""
        if self.low is not None and self.high is not None:
            text = (f"{g(self.low)} {'<' if self.low_open else '<='} value "
                    f"{'<' if self.high_open else '<='} {g(self.high)}{unit}")
            return f"{what}, {text}" if self.integer else text
        if self.low is not None:
            return f"{what} {'>' if self.low_open else '>='} {g(self.low)}{unit}"
        if self.high is not None:
            return f"{what} {'<' if self.high_open else '<='} {g(self.high)}{unit}"
        return what + (f" ({self.unit})" if self.unit else "")

    def problem(self, value: float) -> str | None:
        """What is wrong with ``value`` (None if it is allowed)."""
        if not math.isfinite(value):
            return f"must be finite, got {value:g}"
        if self.integer and value != int(value):
            return f"must be a whole number, got {value:g}"
        low_bad = self.low is not None and (value <= self.low if self.low_open else value < self.low)
        high_bad = self.high is not None and (value >= self.high if self.high_open else value > self.high)
        if low_bad or high_bad:
            return f"must be {self.describe()}, got {value:g}"
        return None

    def check(self, key: str, value):
        """``value`` if it is allowed, else :class:`InputError` naming ``key``."""
        bad = self.problem(float(value))
        if bad:
            raise InputError(key, bad, value=value)
        return value


# bounds used by several commands
SPEED = Bounds(0.0, MAX_SPEED, unit="m/s")
SPEED_POSITIVE = Bounds(0.0, MAX_SPEED, low_open=True, unit="m/s")
DURATION = Bounds(0.0, 1e5, low_open=True, unit="s")
TIME_STEP = Bounds(0.0, 10.0, low_open=True, unit="s")
SPAN_FRACTION = Bounds(0.0, 1.0)
COUNT = Bounds(1, 1000, integer=True)


class _NumberType:
    """argparse ``type=``: text to a number within its bounds (argparse reports the error with the
    argument's name and exit code 2, before anything runs)."""

    def __init__(self, bounds: Bounds):
        self.bounds = bounds
        self.__name__ = "integer" if bounds.integer else "number"  # argparse's "invalid <name> value"

    def __call__(self, text: str):
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"cannot read {text!r} as a number ({self.bounds.describe()})") from None
        bad = self.bounds.problem(value)
        if bad:
            raise argparse.ArgumentTypeError(bad)
        return int(value) if self.bounds.integer else value


def _with_range(help_text: str | None, allowed: str) -> str:
    return f"{help_text or ''} [{allowed}]".strip().replace("%", "%%")


def add_number(parser, *flags, bounds: Bounds, help: str | None = None, **kwargs):
    """An option taking one number within ``bounds`` (written into its help)."""
    return parser.add_argument(*flags, type=_NumberType(bounds), help=_with_range(help, bounds.describe()), **kwargs)


class Interval(np.ndarray):
    """The two ends ``[a, b]`` of an interval written ``a:b`` (where an option takes one)."""


class _RangeType:
    """argparse ``type=`` for ``start:stop:count`` or a comma list; returns the numbers as an array
    (with ``interval``, ``a:b`` too, as an :class:`Interval`)."""

    def __init__(self, bounds: Bounds, max_count: int, min_count: int, interval: bool = False,
                 increasing: bool = False):
        self.bounds, self.max_count, self.min_count, self.interval = bounds, max_count, min_count, interval
        self.increasing = increasing
        self.__name__ = "range"

    def __call__(self, text: str):
        try:
            return parse_range(text, "", bounds=self.bounds, max_count=self.max_count, min_count=self.min_count,
                               interval=self.interval, increasing=self.increasing)
        except InputError as exc:
            raise argparse.ArgumentTypeError(f"{exc.message}" + (f" ({exc.hint})" if exc.hint else "")) from None


def range_help(bounds: Bounds, max_count: int = MAX_COUNT, min_count: int = 1, increasing: bool = False) -> str:
    return (f"start:stop:count, both ends included, or a comma list; {min_count} to {max_count} values"
            f"{', increasing' if increasing else ''}, each {bounds.describe()}")


def add_range(parser, *flags, bounds: Bounds, help: str | None = None, max_count: int = MAX_COUNT,
              min_count: int = 1, interval: bool = False, increasing: bool = False, **kwargs):
    """An option taking a range of numbers within ``bounds`` (an array of floats once parsed);
    with ``interval`` it also takes ``a:b``, the two ends of an interval; with ``increasing``
    the values must rise (a sweep that follows its branches from one value to the next)."""
    return parser.add_argument(*flags, type=_RangeType(bounds, max_count, min_count, interval, increasing),
                               help=_with_range(help, range_help(bounds, max_count, min_count, increasing)),
                               **kwargs)


def parse_range(text: str, key: str, *, minimum: float | None = None, bounds: Bounds | None = None,
                max_count: int = MAX_COUNT, min_count: int = 1, interval: bool = False,
                increasing: bool = False) -> np.ndarray:
    """``start:stop:count`` (both ends included) or a comma list, every value within ``bounds``
    (or ``>= minimum``), at most ``max_count`` values; with ``interval`` also ``a:b`` (an
    :class:`Interval` of its two ends); with ``increasing`` each value above the one before."""
    if bounds is None:
        bounds = Bounds(minimum)
    hint = "write start:stop:count (both ends included) or a comma list, e.g. 0:40:41"
    parts = text.split(":") if ":" in text else None
    vals = None
    try:
        if parts is not None and interval and len(parts) == 2:
            vals = np.array([float(parts[0]), float(parts[1])]).view(Interval)
        elif parts is not None:
            if len(parts) != 3:
                raise ValueError
            a, b, n = float(parts[0]), float(parts[1]), float(parts[2])
        else:
            items = text.split(",")
            if any(not v.strip() for v in items):
                raise ValueError  # an empty item ("1,,2", "1,"): a value left out
            vals = np.array([float(v) for v in items])
    except ValueError:
        raise InputError(key, f"cannot read the range {text!r}", value=text, hint=hint) from None
    if vals is None:  # start:stop:count
        if not (math.isfinite(n) and n == int(n)) or n < 1:
            raise InputError(key, f"the count of {text!r} must be a whole number >= 1, got {parts[2].strip()}",
                             value=text, hint=hint)
        if n == 1 and a != b:
            raise InputError(key, f"a count of 1 needs start = stop, got {text!r}", value=text,
                             hint=f"a count of at least 2 goes from {parts[0]} to {parts[1]}")
        if n > max_count:
            raise InputError(key, f"{int(n)} values is too many (at most {max_count})", value=text)
        vals = np.linspace(a, b, int(n)) if math.isfinite(a) and math.isfinite(b) else np.array([a, b])
    if vals.size > max_count:
        raise InputError(key, f"{vals.size} values is too many (at most {max_count})", value=text)
    if not np.all(np.isfinite(vals)):
        raise InputError(key, f"non-finite value in {text!r}", value=text, hint=f"each {bounds.describe()}")
    if vals.size < min_count:
        raise InputError(key, f"needs at least {min_count} values, got {vals.size}", value=text, hint=hint)
    for v in vals:
        bad = bounds.problem(float(v))
        if bad:
            raise InputError(key, f"every value {bad}", value=text)
    if not isinstance(vals, Interval):
        u, counts = np.unique(vals, return_counts=True)
        if counts.size < vals.size:
            twice = int(np.flatnonzero(counts > 1)[0])
            raise InputError(key, f"the value {u[twice]:g} is given {int(counts[twice])} times in {text!r}",
                             value=text, hint="give each value once (a repeated point would be computed again)")
    if increasing and not isinstance(vals, Interval) and np.any(np.diff(vals) <= 0):
        raise InputError(key, f"the values must increase, got {text!r}", value=text,
                         hint="start:stop:count with start < stop, or a comma list in increasing order")
    return vals


# ---- case arguments --------------------------------------------------------------------------------


def add_case_argument(parser) -> None:
    parser.add_argument("case", metavar="CASE", help="case file (TOML), or the name of a shipped case")
    parser.add_argument("--set", action="append", metavar="KEY=VALUE", dest="overrides", default=None,
                        help="change one value of the case, e.g. flight.root_aoa_deg=2.2, store.0.eta=0.5, "
                             "aero.model=wagner or damping.ratios=[0.02,0.03] (a TOML value; repeatable, "
                             "validated like the file)")


def parse_override(item: str) -> tuple[str, object]:
    """``KEY=VALUE`` of ``--set``: VALUE is read as a TOML value, else taken as a bare string."""
    import tomllib

    key, sep, text = item.partition("=")
    key, text = key.strip(), text.strip()
    if not sep or not key or not text:
        raise InputError("--set", f"cannot read {item!r}", value=item,
                         hint="write KEY=VALUE, e.g. flight.root_aoa_deg=2.2 or aero.model=wagner")
    try:
        return key, tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        if any(c in text for c in "[]{}\"\'"):
            raise InputError("--set", f"cannot read the value of {key} as TOML: {text!r}", value=text,
                             hint="an array is [a, b]; a string with spaces needs quotes") from None
        return key, text


def load_case_arg(args):
    """The case of a command's arguments: a case file path or a shipped case's name (see
    :func:`flexwing.io.case_file.load_case`), with the ``--set`` overrides applied in order."""
    from flexwing.io.case_file import load_case, set_case_values

    case = load_case(args.case)
    items = [parse_override(item) for item in getattr(args, "overrides", None) or ()]
    # validated together: keys that go together (aero.tip_loss and aero.tip_loss_tau) change together
    return set_case_values(case, items) if items else case


def require_clamped(case, args, what: str, instead: str) -> None:
    """``what`` (e.g. "a static equilibrium") is an analysis of a clamped structure: a free aircraft
    (a [body] table, no [[clamp]]) is refused before any work, pointing to ``instead``."""
    if case.is_free:
        raise InputError(str(args.case), f"is a free aircraft ([body], no [[clamp]]): {what} needs a clamped "
                         "structure (held, a free one drifts away as a rigid body)", value=str(args.case),
                         hint=instead)


def require_free(case, args, option: str | None = "--about trim",
                 instead: str = "flexwing static solves a clamped structure") -> None:
    """A trim, and the analyses about it, need a free aircraft: a clamped case is refused before any
    work (the error names ``option``, or the case when the command itself is the trim)."""
    if not case.is_free:
        what = "is not a free aircraft: a trim needs a [body] table (and no [[clamp]])"
        if option is None:
            raise InputError(str(args.case), what, value=str(args.case), hint=instead)
        raise InputError(option, f"{args.case} {what}", value=str(args.case),
                         hint=f"leave {option} out for a clamped structure")


def check_theodorsen(args, case) -> None:
    """``--theodorsen`` (the exact Theodorsen function in place of the Wagner lag states): only with a
    model that has those states, checked before any work."""
    if not getattr(args, "theodorsen", False):
        return
    model = getattr(args, "model", None) or case.aero.model
    if model not in ("wagner", "riso"):
        raise InputError("--theodorsen", f"the exact Theodorsen function replaces the Wagner lag states, which "
                         f"the {model!r} model does not have", value=model,
                         hint="use the wagner or riso model, or leave --theodorsen out")


def case_changes(args) -> list[str]:
    """The ``--set`` changes of this run as ``key = value`` (TOML as given)."""
    out = []
    for item in getattr(args, "overrides", None) or ():
        key, _, text = item.partition("=")
        out.append(f"{key.strip()} = {text.strip()}")
    return out


def case_heading(case, args) -> str:
    """The name of the case for a heading: its title (or the argument), with the ``--set`` changes
    of this run, so that what was run is what is shown."""
    name = case.title or str(args.case)
    changes = case_changes(args)
    return f"{name} [with {', '.join(changes)}]" if changes else name


# ---- output paths ---------------------------------------------------------------------------------


def _probe_folder(folder: Path, key: str, value: str, *, create: bool) -> None:
    """Make sure ``folder`` exists (or can be made) and a file can be written in it."""
    if folder.exists() and not folder.is_dir():
        raise InputError(key, f"{folder} exists and is not a folder", value=value)
    try:
        if create:
            folder.mkdir(parents=True, exist_ok=True)
        elif not folder.is_dir():
            raise InputError(key, f"the folder {folder} does not exist", value=value, hint="create it first")
        fd, name = tempfile.mkstemp(prefix=".flexwing-probe-", dir=folder)
        os.close(fd)
        os.unlink(name)
    except OSError as exc:
        raise InputError(key, f"cannot write into {folder}: {exc.strerror or exc}", value=value) from None


def check_out_dir(path, key: str = "--out") -> Path | None:
    """The folder of ``--out``: created if needed and checked to be writable, before any work."""
    if path is None:
        return None
    if not str(path).strip():
        raise InputError(key, "an empty folder name", value=str(path),
                         hint="give a folder, e.g. --out results (. for the current one)")
    folder = Path(path)
    _probe_folder(folder, key, str(path), create=True)
    return folder


def check_figure_path(path, key: str = "--plot", suffixes=FIGURE_SUFFIXES) -> Path | None:
    """The image file of ``--plot``: a known format, in a folder that exists and can be written."""
    if path is None:
        return None
    if not str(path).strip():
        raise InputError(key, "an empty file name", value=str(path), hint="give a file, e.g. figure.png")
    p = Path(path)
    if p.suffix.lower() not in suffixes:
        raise InputError(key, f"cannot write a figure as {p.suffix or 'a file without a suffix'!s}", value=str(path),
                         hint="give a file name ending in " + ", ".join(suffixes))
    _probe_folder(p.parent if str(p.parent) else Path("."), key, str(path), create=False)
    return p


# ---- JSON and tables ------------------------------------------------------------------------------


def print_json(doc) -> None:
    sys.stdout.write(json.dumps(plain(doc), indent=None, separators=(",", ":")) + "\n")


def print_table(headers, rows, *, title: str | None = None) -> None:
    if title:
        print(title)
    cells = [[str(h) for h in headers]] + [[_fmt(c) for c in r] for r in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(headers))]
    for k, r in enumerate(cells):
        print("  ".join(c.rjust(w) for c, w in zip(r, widths)))
        if k == 0:
            print("  ".join("-" * w for w in widths))


def _fmt(c):
    if isinstance(c, (float, np.floating)):
        if not math.isfinite(c):
            return "-"
        return f"{c:.6g}"
    if c is None:
        return "-"
    return str(c)


def span_text(values, unit: str) -> str:
    """``"5-60 m/s"`` for the range a sweep covered (``"20 m/s"`` for one value)."""
    v = np.asarray(values, float)
    if v.size == 0:
        return "no values"
    lo, hi = float(v.min()), float(v.max())
    return f"{lo:g} {unit}" if lo == hi else f"{lo:g}-{hi:g} {unit}"
