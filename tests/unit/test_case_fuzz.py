"""Property test: a valid case file spoilt by 1-3 random mutations (a wrong type, a missing
required key, an unknown key, an out-of-range or non-finite value, a vector of the wrong
length) is rejected by `flexwing check` with exit code 2 and a short message that names every
offending key, never with a traceback."""

from __future__ import annotations

import contextlib
import copy
import io
import math
import tempfile
import warnings
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from flexwing.cli import main
from flexwing.io.case_file import case_to_document, document_to_toml, load_case, loads_case
from flexwing.io.schema import TABLES

RICH = """\
title = "fuzz base"
[wing]
reference_line = [[0, 0, 0], [0.1, 1.0, 0.0], [0.2, 2.0, 0.1]]
elements = 10
[[sections]]
eta = 0
chord = 0.3
GJ = 100
EI_flap = 200
EI_lag = 4000
mass = 2.0
inertia_twist = 0.02
EA = 1e7
stiffness = [[1e6, 0, 0, 0, 0, 0], [0, 1e7, 0, 0, 0, 0], [0, 0, 1e6, 0, 0, 0],
             [0, 0, 0, 200, 0, 0], [0, 0, 0, 0, 100, 0], [0, 0, 0, 0, 0, 4000]]
[[sections]]
eta = 1
chord = 0.2
GJ = 50
EI_flap = 100
EI_lag = 2000
mass = 1.0
inertia_twist = 0.01
[[store]]
eta = 0.6
mass = 0.5
offset = [0.02, -0.01]
inertia = [1e-4, 2e-4, 2e-4]
[[load]]
eta = 1.0
force = [0, 0, -2.5]
moment = [0.1, 0, 0]
follower = true
[aero]
airfoil = "naca0012"
model = "riso"
A1 = 0.165
tau_p = 1.7
"""


def _bases() -> list[dict]:
    cases = [load_case(name) for name in ("tang_dowell_store", "patil", "goland")] + [loads_case(RICH)]
    return [case_to_document(c) for c in cases]


BASES = _bases()

# leaves that must stay inside a range (by key name); everything numeric else only needs to be finite
POSITIVE = {"span", "chord", "GJ", "EI_flap", "EI_lag", "EA", "GA_chord", "GA_flap",
            "A1", "A2", "b1", "b2", "tau_p", "tau_f", "pitch_rate_moment"}
# a section may carry no mass (it is all in point masses): "mass" is only out of range below zero there
# (a store's mass must be positive, but a negative one is out of range for both)
NON_NEGATIVE = {"mass", "inertia_twist", "inertia_flap", "inertia_lag", "speed", "density", "gravity",
                "rayleigh_mass", "rayleigh_stiffness", "max_cutbacks"}
FRACTION = {"eta", "elastic_axis", "mass_axis", "aero_center"}
AT_LEAST_ONE = {"elements", "max_iterations", "load_steps"}
REQUIRED = {("wing", "elements"), ("section", "chord"), ("section", "GJ"), ("section", "EI_flap"),
            ("section", "EI_lag"), ("section", "mass"), ("section", "inertia_twist"), ("sections", "eta"),
            ("sections", "chord"), ("sections", "GJ"), ("sections", "mass"), ("store", "eta"), ("store", "mass"),
            ("load", "eta")}
FIXED_LENGTH = {"offset": 2, "inertia": 3, "force": 3, "moment": 3}

texts = st.text(st.characters(blacklist_categories=("Cs",)), max_size=12)
names = st.from_regex(r"[A-Za-z_][A-Za-z0-9_]{0,10}", fullmatch=True)
ints = st.integers(-(2**62), 2**62)
scalars = st.one_of(texts, st.booleans(), ints, st.floats(allow_nan=False, allow_infinity=False))
odd_values = st.one_of(texts, st.booleans(), st.lists(scalars, max_size=3), st.dictionaries(names, scalars, max_size=2))


def _dotted(path) -> str:
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else part)
    return out


def _table_of(path) -> str:
    return path[0] if path and isinstance(path[0], str) else ""


def _walk(node, path=()):
    """(path, value) of every table, entry and leaf below ``node``."""
    yield path, node
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _walk(v, path + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _walk(v, path + (i,))


def _get(doc, path):
    for part in path:
        doc = doc[part]
    return doc


def _clashes(path, taken) -> bool:
    return any(path[: len(t)] == t or t[: len(path)] == path for t in taken)


@st.composite
def wrong_type(draw, value):
    if isinstance(value, bool):
        return draw(st.one_of(ints, texts, st.floats()))
    if isinstance(value, int):
        return draw(st.one_of(texts, st.booleans(), st.floats(),
                              st.lists(ints, max_size=2)))
    if isinstance(value, float):
        return draw(odd_values)
    if isinstance(value, str):
        return draw(st.one_of(st.booleans(), ints, st.floats(), st.lists(ints, max_size=2)))
    if isinstance(value, dict):
        return draw(st.one_of(texts, st.booleans(), ints, st.lists(ints, min_size=1, max_size=2)))
    if isinstance(value, list) and value and all(isinstance(x, dict) for x in value):
        return draw(st.one_of(texts, ints, st.lists(ints, min_size=1, max_size=2)))
    return draw(st.one_of(texts, st.booleans(), ints))  # a vector or list of numbers


def out_of_range(name):
    if name in POSITIVE:
        return st.one_of(st.just(0), st.floats(max_value=0.0, allow_nan=False, allow_infinity=False))
    if name in NON_NEGATIVE and name != "max_cutbacks":
        return st.floats(max_value=-1e-300, allow_nan=False, allow_infinity=False)
    if name == "max_cutbacks":
        return st.integers(-100, -1)
    if name in FRACTION:
        return st.one_of(st.floats(min_value=1.0, exclude_min=True, allow_infinity=False),
                         st.floats(max_value=0.0, exclude_max=True, allow_infinity=False))
    if name in AT_LEAST_ONE:
        return st.integers(-1000, 0)
    if name == "root_aoa_deg":
        return st.floats(min_value=90, exclude_min=True, allow_infinity=False).map(lambda x: x * (-1) ** int(x))
    if name == "tolerance":
        return st.one_of(st.floats(max_value=0.0, allow_nan=False, allow_infinity=False),
                         st.floats(min_value=1.0, allow_nan=False, allow_infinity=False))
    return None


@st.composite
def mutate(draw, doc, taken):
    """Apply one mutation to ``doc``; return (path mutated, strings one of which the message must contain)."""
    sites = [(p, v) for p, v in _walk(doc) if p and not _clashes(p, taken)]
    kind = draw(st.sampled_from(["type", "missing", "extra", "range", "finite", "length"]))
    if kind == "type":
        path, value = draw(st.sampled_from(sites))
        parent, last = _get(doc, path[:-1]), path[-1]
        parent[last] = draw(wrong_type(value))
        return path, (_dotted(path),)
    if kind == "missing":
        cands = [(p, v) for p, v in sites if isinstance(p[-1], str) and (_table_of(p), p[-1]) in REQUIRED]
        if not cands:
            return None
        path, _ = draw(st.sampled_from(cands))
        del _get(doc, path[:-1])[path[-1]]
        return path, (_dotted(path), f"`{path[-1]}`")  # the key, or a "did you mean" pointing at it
    if kind == "extra":
        tables = [(p, v) for p, v in _walk(doc) if isinstance(v, dict) and not _clashes(p, taken)]
        path, table = draw(st.sampled_from(tables))
        schema = TABLES[_table_of(path)][1] if path else TABLES[""][1]
        name = draw(names.filter(lambda n: n not in schema.model_fields and n not in table))
        table[name] = draw(scalars)
        return path + (name,), (_dotted(path + (name,)),)
    if kind == "range":
        cands = [(p, v) for p, v in sites if isinstance(p[-1], str) and out_of_range(p[-1]) is not None
                 and isinstance(v, (int, float)) and not isinstance(v, bool)]
        cands += [(p, v) for p, v in sites if isinstance(p[-1], int) and len(p) > 1 and p[-2] in ("ratios", "inertia")]
        if not cands:
            return None
        path, _ = draw(st.sampled_from(cands))
        strategy = out_of_range(path[-1]) if isinstance(path[-1], str) else st.one_of(
            st.floats(max_value=-1e-300, allow_nan=False, allow_infinity=False),
            st.floats(min_value=1.0, allow_nan=False, allow_infinity=False) if path[-2] == "ratios" else st.nothing())
        _get(doc, path[:-1])[path[-1]] = draw(strategy)
        return path, (_dotted(path),)
    if kind == "finite":
        cands = [(p, v) for p, v in sites if isinstance(v, float)]
        path, _ = draw(st.sampled_from(cands))
        _get(doc, path[:-1])[path[-1]] = draw(st.sampled_from([math.inf, -math.inf, math.nan]))
        return path, (_dotted(path),)
    # a vector (or a keypoint, or a stiffness row) of the wrong length
    cands = [(p, v) for p, v in sites if isinstance(v, list) and v and all(isinstance(x, float) for x in v)
             and (p[-1] in FIXED_LENGTH or (len(p) > 1 and p[-2] in ("reference_line", "stiffness"))
                  or p[-1] == "stiffness")]
    cands += [(p, v) for p, v in sites if p[-1] == "stiffness"]
    if not cands:
        return None
    path, vector = draw(st.sampled_from(cands))
    vector = list(vector)
    if draw(st.booleans()) or len(vector) == 1:
        vector.append(vector[0])
    else:
        vector.pop()
    _get(doc, path[:-1])[path[-1]] = vector
    return path, (_dotted(path),)


@st.composite
def bad_documents(draw):
    doc = copy.deepcopy(draw(st.sampled_from(BASES)))
    taken, expected = [], []
    for _ in range(draw(st.integers(1, 3))):
        done = draw(mutate(doc, taken))
        if done is not None:
            taken.append(done[0])
            expected.append(done[1])
    if not expected:  # every drawn mutation was impossible on this base: spoil the wing
        doc["wing"]["elements"] = 0
        expected.append(("wing.elements",))
    return doc, expected


_folder = tempfile.TemporaryDirectory(prefix="flexwing-fuzz-")


@settings(max_examples=500, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(bad_documents())
def test_spoilt_case_is_rejected_with_a_short_message_naming_the_key(spoilt):
    doc, expected = spoilt
    path = Path(_folder.name) / "case.toml"
    path.write_text(document_to_toml(doc), encoding="utf-8")
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), warnings.catch_warnings():
        warnings.simplefilter("error")  # a spoilt case must fail on an error, not get through with a warning
        code = main(["check", str(path)])
    message = err.getvalue()
    assert code == 2, (document_to_toml(doc), message)
    assert "Traceback" not in message
    assert out.getvalue() == ""
    assert 1 <= len(message.splitlines()) <= 25, message
    for acceptable in expected:
        assert any(a in message for a in acceptable), (acceptable, message)


def test_mutations_start_from_valid_cases():
    for doc in BASES:
        assert loads_case(document_to_toml(doc)) is not None


@pytest.mark.parametrize("value", [math.inf, -math.inf, math.nan])
def test_non_finite_anywhere_is_rejected(value):
    for doc in BASES:
        for path, leaf in _walk(doc):
            if isinstance(leaf, float):
                spoilt = copy.deepcopy(doc)
                _get(spoilt, path[:-1])[path[-1]] = value
                with pytest.raises(Exception) as info:
                    loads_case(document_to_toml(spoilt))
                assert getattr(info.value, "exit_code", None) == 2
                assert _dotted(path) in str(info.value)
