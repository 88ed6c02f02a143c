"""A corpus of bad command-line invocations, generated over every command and every numeric
argument (from the parsers themselves, so a new argument joins the corpus), with the output paths
and the checks that involve two arguments written out by hand.

Each must stop with exit code 2, a message that names the argument, no traceback, and no result
file; and it must stop before any computation: the analyses are replaced by functions that fail
the test if they are called.
"""

from __future__ import annotations

import functools
import math

import pytest

from flexwing.cli import build_parser, main
from flexwing.commands._common import _NumberType, _RangeType

#: a valid command line of each command that has numeric arguments (the bad value is added)
BASE = {
    "static": ["static", "tang_dowell_store"],
    "modes": ["modes", "tang_dowell_store"],
    "flutter": ["flutter", "tang_dowell_store"],
    "polar": ["polar", "naca6315"],
    "section": ["section", "naca6315"],
    "simulate": ["simulate", "tang_dowell_store", "--t-end", "0.01"],
    "lco": ["lco", "tang_dowell_store", "--speeds", "20"],
    "gust": ["gust", "tang_dowell_store", "--speed", "20"],
    "sweep": ["sweep", "tang_dowell_store", "--vary", "store.0.eta=0.5,1", "--analysis", "modes"],
    "plot": ["plot", "no-such-result.nc"],
    "trim": ["trim", "hale"],
}
#: analyses (module, function) that a rejected command line must never reach
ANALYSES = [("flexwing.analysis.static", "solve_static"), ("flexwing.analysis.static", "static_path"),
            ("flexwing.analysis.modal", "solve_modes"), ("flexwing.analysis.flutter", "flutter_sweep"),
            ("flexwing.analysis.flutter", "modes_sweep"), ("flexwing.analysis.transient", "simulate"),
            ("flexwing.studies.bifurcation", "bifurcation_sweep"), ("flexwing.analysis.gust_response", "gust_response"),
            ("flexwing.analysis.gust_response", "tuned_gust"), ("flexwing.analysis.section", "run_section"),
            ("flexwing.studies.sweep", "sweep"), ("flexwing.studies.reproduce", "reproduce"),
            ("flexwing.analysis.trim", "trim"), ("flexwing.analysis.trim", "trim_path"),
            ("flexwing.analysis.flight", "stability_sweep"), ("flexwing.analysis.periodic", "lco_continuation")]


def _numeric_arguments():
    """(command, option, bounds, is_range) of every numeric option of every command."""
    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    out = []
    for command, p in sub.choices.items():
        for action in p._actions:
            if isinstance(action.type, (_NumberType, _RangeType)):
                out.append((command, action.option_strings[0], action.type.bounds, isinstance(action.type, _RangeType)))
    return out


def _bad_values(bounds, is_range):
    """Texts that must be refused: not finite, below and above the range, not whole."""
    vals = ["nan", "inf", "-inf"]
    if bounds.low is not None:
        vals.append(f"{bounds.low:g}" if bounds.low_open else f"{bounds.low - max(1.0, abs(bounds.low)):g}")
    if bounds.high is not None:
        vals.append(f"{10 * abs(bounds.high) + 1:g}")
    if bounds.integer:
        vals.append("1.5")
    if is_range:  # the bad value inside a range, and a range that cannot be read
        vals = [f"{v},{v}" if v in ("nan", "inf", "-inf") else v for v in vals] + ["1:2"]
    return vals


GENERATED = [(c, [*BASE[c], opt, v], opt) for c, opt, b, r in _numeric_arguments() for v in _bad_values(b, r)]

#: invocations written out: (command line, the argument the message must name)
WRITTEN = [
    (["gust", "tang_dowell", "--tuned-gust", "5,5"], "--tuned-gust"),  # a point given twice
    (["static", "tang_dowell", "--speeds", "5:5:3"], "--speeds"),
    (["flutter", "tang_dowell", "--speeds", "10,20,10"], "--speeds"),
    (["simulate", "tang_dowell_store", "--t-end", "0.01", "--dt", "0.1"], "--dt"),
    (["simulate", "tang_dowell_store", "--t-end", "1e5", "--dt", "1e-6"], "--dt"),
    (["lco", "tang_dowell_store", "--speeds", "20", "--t-end", "0.01", "--dt", "0.1"], "--dt"),
    (["sweep", "tang_dowell_store", "--vary", "flight.speed=5,10", "--analysis", "simulate", "--speed", "10",
      "--t-end", "0.01", "--dt", "0.1"], "--dt"),
    (["simulate", "tang_dowell_store", "--t-end", "0.01", "--perturb", "tip-velocity=nan"], "--perturb"),
    (["simulate", "tang_dowell_store", "--t-end", "0.01", "--perturb", "tip-twist-deg=400"], "--perturb"),
    (["simulate", "tang_dowell_store", "--t-end", "0.01", "--perturb", "tip-displacement=3"], "--perturb"),
    (["simulate", "tang_dowell_naca0012", "--t-end", "0.01", "--pitch", "harmonic", "--pitch-amplitude-deg", "89.5"],
     "--pitch-amplitude-deg"),
    (["lco", "tang_dowell_store", "--speeds", "20", "--perturb-start", "mode=1:9"], "--perturb-start"),
    (["lco", "tang_dowell_store"], "--speeds"),
    (["lco", "tang_dowell_store", "--speeds", "20", "--max-orbits", "3"], "--max-orbits"),
    (["lco", "tang_dowell_store", "--continuation", "--speeds", "20"], "--speeds"),
    (["lco", "tang_dowell_store", "--continuation", "--speeds", "20:20"], "--speeds"),
    (["lco", "tang_dowell_store", "--speeds", "28:31"], "--speeds"),  # a branch's interval, not the runs' speeds
    (["lco", "tang_dowell_store", "--continuation", "--speeds", "20,20"], "--speeds"),
    (["lco", "tang_dowell_store", "--continuation", "--t-end", "1"], "--t-end"),
    (["lco", "tang_dowell_store", "--continuation", "--perturb", "tip-twist-deg=1"], "--perturb"),
    (["lco", "tang_dowell_store", "--continuation", "--first-step-deg", "2", "--max-step-deg", "1"], "--max-step-deg"),
    (["lco", "tang_dowell_store", "--continuation", "--model", "steady"], "--model"),
    (["lco", "tang_dowell_store", "--continuation", "--marching", "no-such-result.nc"], "--marching"),
    (["lco", "tang_dowell_store", "--continuation", "--plot", "out.png", "--marching", "no-such-result.nc"],
     "no-such-result.nc"),
    (["lco", "tang_dowell_store", "--continuation", "--plot", "out.xyz"], "--plot"),
    (["lco", "tang_dowell_store", "--continuation", "--out", "{file}/out"], "--out"),
    (["sweep", "tang_dowell_store", "--vary", "flight.speed=5,10", "--analysis", "simulate", "--speed", "10",
      "--t-end", "0.01", "--dt", "0.005", "--perturb", "tip-velocity=inf"], "--perturb"),
    (["section", "naca6315", "--mean-deg", "170", "--amplitude-deg", "20"], "--amplitude-deg"),
    (["section", "naca6315", "--set", "tau_f=nan"], "--set tau_f"),
    (["section", "naca6315", "--step", "--dt", "100"], "--dt"),
    (["gust", "tang_dowell_store", "--speed", "20", "--frequencies", "10,5"], "--frequencies"),
    (["static", "tang_dowell_store", "--speed", "10", "--speeds", "0:10:3"], "--speed"),
    (["flutter", "tang_dowell_store", "--speeds", "20"], "--speeds"),
    # a sweep follows its branches from one speed to the next: the speeds must rise
    (["flutter", "tang_dowell_store", "--speeds", "10:5:3"], "--speeds"),
    (["flutter", "tang_dowell_store", "--speeds", "5,5,6"], "--speeds"),
    (["modes", "tang_dowell_store", "--speeds", "10:5:3"], "--speeds"),
    (["sweep", "tang_dowell_store", "--vary", "store.0.eta=0.5,1", "--analysis", "flutter", "--speeds", "30,20"],
     "--speeds"),
    (["flutter", "tang_dowell_store", "--speeds", "0:40:100000"], "--speeds"),
    (["static", "tang_dowell_store", "--set", "flight.speed=nan"], "flight.speed"),
    # a range's count: too many, zero, or one for two different ends; an empty item of a list
    (["static", "tang_dowell_store", "--speeds", "10:20:100000"], "--speeds"),
    (["static", "tang_dowell_store", "--speeds", "40:20:0"], "--speeds"),
    (["static", "tang_dowell_store", "--speeds", "10:20:1"], "--speeds"),
    (["static", "tang_dowell_store", "--speeds", "1,,2"], "--speeds"),
    # options the chosen analysis does not read
    (["gust", "tang_dowell_store", "--speed", "20", "--u0", "10"], "--u0"),
    (["gust", "tang_dowell_store", "--speed", "20", "--sigma", "5"], "--sigma"),
    (["gust", "tang_dowell_store", "--speed", "20", "--scale", "100"], "--scale"),
    (["gust", "tang_dowell_store", "--speed", "20", "--gust-velocity", "3"], "--gust-velocity"),
    (["gust", "tang_dowell_store", "--speed", "20", "--cs25-profile"], "--cs25-profile"),
    (["sweep", "tang_dowell_store", "--vary", "store.0.eta=0.5,1", "--analysis", "flutter", "--u0", "10",
      "--speeds", "30:40:2"], "--u0"),
]
PLOTTING = ["static", "modes", "flutter", "polar", "section", "simulate", "lco", "gust"]
for _c in PLOTTING:
    WRITTEN.append(([*BASE[_c], "--plot", "out.xyz"], "--plot"))
    WRITTEN.append(([*BASE[_c], "--plot", "{file}/figure.png"], "--plot"))
for _c in PLOTTING + ["sweep", "reproduce"]:
    WRITTEN.append(([*BASE.get(_c, ["reproduce"]), "--out", "{file}/out"], "--out"))
    WRITTEN.append(([*BASE.get(_c, ["reproduce"]), "--out", ""], "--out"))  # not "here", silently
for _c in PLOTTING:
    WRITTEN.append(([*BASE[_c], "--plot", ""], "--plot"))


def test_the_corpus_covers_every_command_and_numeric_argument():
    assert len(GENERATED) + len(WRITTEN) >= 40
    commands = {c for c, _, _ in GENERATED}
    assert commands == set(BASE)
    assert {opt for c, _, opt in GENERATED if c == "simulate"} >= {"--speed", "--t-end", "--dt", "--gust-amplitude",
                                                                    "--pitch-amplitude-deg", "--rho-inf"}


@pytest.fixture
def no_computation(monkeypatch):
    import importlib

    def refuse(*args, **kwargs):
        raise AssertionError("the computation started although the command line is invalid")

    _import_every_module()
    for module, name in ANALYSES:
        monkeypatch.setattr(importlib.import_module(module), name, refuse)


@functools.cache
def _import_every_module():
    """Import every module of the package before any analysis is replaced: a module imported for
    the first time while the replacement is in place would keep it in its own names (``from ...
    import solve_static``) after the test, and refuse to compute in every later test of the
    process.  Once a process: a walk of the package per test would cost more than the test."""
    import importlib
    import pkgutil

    import flexwing

    for info in pkgutil.walk_packages(flexwing.__path__, "flexwing."):
        if not info.name.endswith("__main__"):
            importlib.import_module(info.name)


def _check(capsys, tmp_path, argv, key):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    argv = [a.replace("{file}", str(blocker)) for a in argv]
    if "--out" not in argv and argv[0] not in ("plot",):
        argv = [*argv, "--out", str(tmp_path / "results")]
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2, (argv, err)
    assert key in err, (argv, err)
    assert "Traceback" not in err and "File \"" not in err, err
    written = [p for p in tmp_path.rglob("*") if p.suffix in (".nc", ".csv", ".json", ".vtu", ".pvd", ".png")]
    assert not written, written


@pytest.mark.parametrize("command, argv, key", GENERATED, ids=[" ".join(a[0:1] + a[-2:]) for _, a, _ in GENERATED])
def test_a_bad_number_stops_the_command_before_it_starts(command, argv, key, capsys, tmp_path, no_computation):
    _check(capsys, tmp_path, argv, key)


@pytest.mark.parametrize("argv, key", WRITTEN, ids=[" ".join(a[:1] + a[-2:]) for a, _ in WRITTEN])
def test_a_bad_combination_or_output_path_stops_the_command_before_it_starts(argv, key, capsys, tmp_path,
                                                                              no_computation):
    _check(capsys, tmp_path, argv, key)


def test_speeds_that_do_not_rise_are_refused_with_the_value_and_what_is_allowed(capsys, no_computation):
    assert main(["flutter", "tang_dowell_store", "--speeds", "40:10:4"]) == 2
    err = capsys.readouterr().err
    assert "--speeds" in err and "'40:10:4'" in err and "must increase" in err and "start < stop" in err, err
    assert "started" not in err, err  # refused before the sweep says it started


def test_the_allowed_range_is_in_the_help(capsys):
    assert main(["simulate", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "[0 < value <= 10 s]" in text  # --dt
    assert "[0 <= value <= 340 m/s]" in text  # --speed
    assert "[-90 <= value <= 90 deg]" in text  # --pitch-amplitude-deg


def test_a_solver_that_does_not_converge_is_exit_3_with_no_converged_looking_file(capsys, tmp_path):
    """The other outcome the corpus allows: a valid command line whose solver fails gives exit 3,
    and its result file says it did not converge."""
    from flexwing.io.results import read_result

    case = tmp_path / "hard.toml"
    case.write_text("[wing]\nspan = 1.0\nelements = 4\n[section]\nchord = 0.1\nGJ = 1.0\nEI_flap = 1.0\n"
                    "EI_lag = 10.0\nmass = 1.0\ninertia_twist = 1e-3\n[[load]]\neta = 1.0\nforce = [0.0, 0.0, -1.0e4]\n"
                    "[flight]\ngravity = 0.0\n[solver]\nadaptive = false\nmax_iterations = 5\n")
    code = main(["static", str(case), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 3 and "did not converge" in err and "Traceback" not in err
    res = read_result(tmp_path / "o" / "static.nc")
    assert not res.converged and not math.isnan(res.load_level) and res.load_level < 1


@pytest.mark.parametrize("call", ["flutter", "gust"])
def test_the_library_names_the_speeds_or_frequencies_it_refuses_with_their_values(call):
    """The same rule where the functions are called from Python: the error shows what it was given."""
    from flexwing.analysis.flutter import flutter_sweep
    from flexwing.analysis.gust_response import gust_response
    from flexwing.errors import InputError
    from flexwing.io.case_file import load_case

    case = load_case("tang_dowell_store")
    with pytest.raises(InputError) as exc:
        if call == "flutter":
            flutter_sweep(case, [30.0, 20.0])
        else:
            gust_response(case, speed=20.0, frequencies_hz=[5.0, 1.0])
    assert exc.value.key in ("speeds", "frequencies")
    assert "increasing" in str(exc.value) and ("[30.0, 20.0]" in str(exc.value) or "[5.0, 1.0]" in str(exc.value))
