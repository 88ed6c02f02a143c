"""The Python examples of docs/getting-started.md run as written (in a scratch folder)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

pytest.importorskip("xarray")

DOC = Path(__file__).resolve().parents[2] / "docs" / "getting-started.md"


def test_getting_started_python_examples_run(tmp_path, monkeypatch, capsys):
    blocks = re.findall(r"```python\n(.*?)```", DOC.read_text(encoding="utf-8"), flags=re.S)
    assert len(blocks) == 3
    monkeypatch.chdir(tmp_path)
    scope: dict = {}
    for code in blocks:
        exec(compile(code, str(DOC), "exec"), scope)  # noqa: S102 - our own documentation
    out = capsys.readouterr().out
    assert "True" in out and "Hz" in out
    assert scope["fl"].flutter_speed is not None
    for name in ("wing", "wings", "modes", "path", "spanwise", "vg", "root_locus"):
        assert (tmp_path / "results" / f"{name}.png").stat().st_size > 10_000
    assert (tmp_path / "results" / "twist.gif").stat().st_size > 10_000
