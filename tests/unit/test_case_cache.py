"""Validated case files remembered between processes (flexwing.io.case_file.cache): a second
reading gives the same case and the same warnings without the schema, and anything that could make
the remembered case wrong (another text, folder or code, a polar file changed or gone, a damaged
entry) validates the file again."""

import os
import pickle
import shutil
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

from flexwing.io.case_file import CaseError, CaseWarning, load_case, shipped_cases
from flexwing.io.case_file import cache

POLAR = Path(__file__).resolve().parents[2] / "src" / "flexwing" / "data" / "polars" / "naca0012.csv"

# the shipped case with its own polar file, and a root angle that warns (0.35: degrees or radians?)
TEXT = (shipped_cases()["tang_dowell_naca0012"].read_text().replace('airfoil = "naca0012"', 'airfoil = "polar.csv"')
        .replace("root_aoa_deg = 1.0", "root_aoa_deg = 0.35"))
assert 'airfoil = "polar.csv"' in TEXT and "root_aoa_deg = 0.35" in TEXT


@pytest.fixture
def where(tmp_path, monkeypatch):
    monkeypatch.setenv("FLEXWING_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv("FLEXWING_CASE_CACHE", raising=False)
    folder = tmp_path / "case"
    folder.mkdir()
    shutil.copy(POLAR, folder / "polar.csv")
    (folder / "w.toml").write_text(TEXT)
    return folder


def _load(path):
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        case = load_case(path)
    return case, [(w.message.key, str(w.message)) for w in record if issubclass(w.category, CaseWarning)]


def _entries():
    return sorted(cache.folder().glob("*.pickle"))


def test_a_second_reading_is_the_first_with_its_warnings(where, monkeypatch):
    first, warned = _load(where / "w.toml")
    assert len(_entries()) == 1
    assert any(k == "flight.root_aoa_deg" and m.startswith(f"{where / 'w.toml'}, line ") for k, m in warned)

    def no_validation(*a, **k):
        raise AssertionError("validated again")

    import flexwing.io.case_file as cf

    monkeypatch.setattr(cf, "_checked", no_validation)
    again, warned_again = _load(where / "w.toml")
    assert again == first and again.source == first.source
    assert warned_again == warned


def test_a_reading_from_the_cache_imports_no_schema(tmp_path):
    env = {**os.environ, "FLEXWING_CACHE_DIR": str(tmp_path)}
    env.pop("FLEXWING_CASE_CACHE", None)
    code = ("import sys; from flexwing.io.case_file import load_case; c = load_case('tang_dowell_store'); "
            "print(c.wing.elements if c.wing else '', 'pydantic' in sys.modules, 'flexwing.io.schema' in sys.modules)")
    outs = [subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout.split()
            for _ in range(2)]
    assert outs[0][1:] == ["True", "True"]  # the first reading validates
    assert outs[1][1:] == ["False", "False"]  # the second does not need to
    assert outs[0][0] == outs[1][0]


def test_another_text_or_folder_is_another_entry(where, tmp_path):
    _load(where / "w.toml")
    (where / "w.toml").write_text(TEXT.replace("elements = 20", "elements = 9"))
    assert _load(where / "w.toml")[0].wing.elements == 9
    other = tmp_path / "other"
    shutil.copytree(where, other)
    _load(other / "w.toml")
    assert len(_entries()) == 3


def test_a_polar_file_gone_or_changed_is_validated_again(where):
    _load(where / "w.toml")
    (where / "polar.csv").unlink()
    with pytest.raises(CaseError) as err:  # the message of a first reading
        load_case(where / "w.toml")
    assert "aero.airfoil" in str(err.value) and "does not exist" in str(err.value)
    shutil.copy(POLAR, where / "polar.csv")
    os.utime(where / "polar.csv", ns=(1, 1))  # another modification time: the entry is passed over
    entry = pickle.loads(_entries()[0].read_bytes())
    assert entry["files"] and entry["files"][0][0] == str((where / "polar.csv").resolve())
    assert cache.lookup(TEXT, str(where / "w.toml"), where.resolve()) is None
    assert _load(where / "w.toml")[0].aero.airfoil == str((where / "polar.csv").resolve())


def test_a_damaged_entry_or_an_unwritable_cache_changes_nothing(where, tmp_path, monkeypatch):
    first, _ = _load(where / "w.toml")
    _entries()[0].write_bytes(b"not a pickle")
    assert _load(where / "w.toml")[0] == first
    blocked = tmp_path / "a-file"
    blocked.write_text("")
    monkeypatch.setenv("FLEXWING_CACHE_DIR", str(blocked))  # the cache's folder cannot be made
    assert _load(where / "w.toml")[0] == first


def test_the_cache_can_be_turned_off(where, monkeypatch):
    monkeypatch.setenv("FLEXWING_CASE_CACHE", "0")
    _load(where / "w.toml")
    assert not cache.folder().exists() or not _entries()


def test_at_most_max_entries_are_kept(where, monkeypatch):
    monkeypatch.setattr(cache, "MAX_ENTRIES", 4)
    name = shipped_cases()["tang_dowell"]
    text = name.read_text()
    for k in range(7):
        (where / "w.toml").write_text(f"{text}\n# {k}\n")
        load_case(where / "w.toml")
    assert 1 <= len(_entries()) <= 4
