"""Result files of time histories: deterministic bytes, atomic chunks, resume after a crash."""

from __future__ import annotations

import json

import numpy as np
import pytest

from factories import tang_dowell
from flexwing.analysis.transient import simulate
from flexwing.errors import InputError
from flexwing.io.history import HistoryWriter, load_history, npz_bytes, read_npz, write_npz

FIELDS = ("t", "positions", "rotations", "velocities", "aero_states", "cl", "cd", "cm", "alpha", "root_loads",
          "iterations")


def _run(folder=None, *, chunk=7, resume=False, t_end=0.05, **kw):
    case = tang_dowell(n=4)
    writer = HistoryWriter(folder, chunk_size=chunk) if folder is not None else None
    return simulate(case, t_end=t_end, dt=2e-3, perturbation="tip-velocity=0.2", aerodynamics=False, gravity=False,
                    writer=writer, resume=resume, **kw)


def _same(a, b):
    return all(np.array_equal(getattr(a, f), getattr(b, f)) for f in FIELDS)


def test_npz_bytes_are_deterministic_and_readable(tmp_path):
    arrays = {"b": np.arange(6.0).reshape(2, 3), "a": np.array(3.5), "c": np.array([1, 2], np.int64)}
    again = dict(reversed(list(arrays.items())))
    assert npz_bytes(arrays) == npz_bytes(again)
    write_npz(tmp_path / "x.npz", arrays)
    back = read_npz(tmp_path / "x.npz")
    assert back["a"].shape == () and float(back["a"]) == 3.5
    assert all(np.array_equal(back[k], v) for k, v in arrays.items())
    assert [p.name for p in tmp_path.iterdir()] == ["x.npz"]  # no temporary file left behind


def test_written_history_equals_the_returned_one_and_is_byte_reproducible(tmp_path):
    h = _run(tmp_path / "a")
    files = sorted(p.name for p in (tmp_path / "a").iterdir())
    assert "summary.json" in files and "run.json" in files
    assert sum(name.startswith("chunk_") for name in files) == 4  # 26 records in chunks of 7
    assert sum(name.startswith("checkpoint_") for name in files) == 1  # only the latest is kept
    back = load_history(tmp_path / "a")
    assert _same(h, back) and back.converged
    _run(tmp_path / "b")
    for name in files:
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes(), name
    summary = json.loads((tmp_path / "a" / "summary.json").read_text())
    assert summary["steps"] == 25 and "wall" not in json.dumps(summary)


class _Crash(Exception):
    pass


def _crash_at(step_to_die):
    def progress(step, t):
        if step == step_to_die:
            raise _Crash  # like a kill -9: nothing after the last written chunk survives

    return progress


def test_an_energy_momentum_run_resumes_bit_for_bit(tmp_path):
    """The energy-momentum scheme keeps its own iteration matrices in the checkpoint."""
    full = _run(tmp_path / "full", scheme="energy-momentum")
    f = tmp_path / "crash"
    with pytest.raises(_Crash):
        _run(f, progress=_crash_at(17), scheme="energy-momentum")
    resumed = _run(f, resume=True, scheme="energy-momentum")
    assert _same(resumed, full) and _same(load_history(f), full) and resumed.converged
    assert json.loads((f / "run.json").read_text())["scheme"] == "energy-momentum"


def test_resume_after_a_crash_equals_the_uninterrupted_run(tmp_path):
    full = _run(tmp_path / "full")
    f = tmp_path / "crash"
    with pytest.raises(_Crash):
        _run(f, progress=_crash_at(17))
    names = sorted(p.name for p in f.iterdir())
    assert names == ["checkpoint_000001.npz", "chunk_000000.npz", "chunk_000001.npz", "run.json", "start.npz"]
    unfinished = load_history(f)  # every step written so far is readable
    assert len(unfinished.t) == 14 and not unfinished.converged and "unfinished" in unfinished.message
    assert _same(unfinished, _slice(full, 14))
    resumed = _run(f, resume=True)
    assert _same(resumed, full) and _same(load_history(f), full)
    assert (f / "summary.json").read_bytes() == (tmp_path / "full" / "summary.json").read_bytes()


def test_resume_without_a_checkpoint_starts_again(tmp_path):
    full = _run(tmp_path / "full")
    f = tmp_path / "crash"
    with pytest.raises(_Crash):
        _run(f, progress=_crash_at(17))
    (f / "checkpoint_000001.npz").unlink()  # died between writing a chunk and its checkpoint
    assert _same(_run(f, resume=True), full)


def _slice(h, n):
    from dataclasses import replace

    return replace(h, **{k: getattr(h, k)[:n] for k in FIELDS})


def test_resume_refuses_a_different_run(tmp_path):
    _run(tmp_path / "r")
    with pytest.raises(InputError, match="different run"):
        case = tang_dowell(n=4)
        simulate(case, t_end=0.05, dt=1e-3, perturbation="tip-velocity=0.2", aerodynamics=False, gravity=False,
                 writer=HistoryWriter(tmp_path / "r", chunk_size=7), resume=True)
