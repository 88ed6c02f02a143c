"""Parallel sweeps give the serial loop's numbers exactly, and survive lost workers and Ctrl-C.

- a Dask ``LocalCluster`` of 2 workers started here;
- ``flexwing sweep --scheduler``: a scheduler and workers started here as separate processes
  on 127.0.0.1 (``python -m distributed.cli.dask_scheduler`` / ``dask_worker``), free ports;
- a worker that dies on starting its first task: the scheduler runs its tasks again elsewhere and the
  sweep completes;
- the process-pool fallback (no Dask), including a pool worker killed mid-sweep;
- ``flexwing sweep --out`` interrupted with SIGINT, then ``--resume``: only the missing points run.

Every interruption and kill happens at a known point of the run (a worker plugin, a save hook, a
progress call), never at a moment chosen by polling or sleeping.

The wing is the Tang & Dowell wing with its tip store on 6-8 elements: fast, and on such meshes
the modal solver's rounding does not depend on the process that runs it.
"""

from __future__ import annotations

import json
import multiprocessing
import os
import signal
import socket
import subprocess
import sys
import threading

import numpy as np
import pytest

import flexwing.studies.sweep.backends as backends_module
import flexwing.studies.sweep.folder as folder_module
from flexwing.analysis.modal import solve_modes
from flexwing.studies.sweep import Modes, sweep
from flexwing.cli import main
from flexwing.io.case_file import case_to_toml, load_case, set_case_value


@pytest.fixture(scope="module")
def distributed():
    return pytest.importorskip("distributed")

VARY = {"store.0.eta": [0.25, 0.5, 0.625, 0.75, 0.875, 1.0], "store.0.mass": [0.02, 0.0417]}


@pytest.fixture(scope="module")
def case():
    return set_case_value(load_case("tang_dowell_store"), "wing.elements", 6)


@pytest.fixture(scope="module")
def serial(case):
    """The plain serial loop over VARY: first 4 frequencies at every point."""
    f = np.empty((6, 2, 4))
    for i, eta in enumerate(VARY["store.0.eta"]):
        for j, m in enumerate(VARY["store.0.mass"]):
            c = set_case_value(set_case_value(case, "store.0.eta", eta), "store.0.mass", m)
            f[i, j] = [mode.frequency_hz for mode in solve_modes(c, n=4).modes]
    return f


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start_worker(address: str, name: str, *extra: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address, "--name", name,
                             "--nthreads", "1", "--no-nanny", "--no-dashboard", "--host", "127.0.0.1",
                             "--death-timeout", "60", *extra],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def stop(procs) -> None:
    """Stop the processes one after the other (workers before their scheduler, so that they do
    not wait for it to say goodbye)."""
    for p in procs:
        if p.poll() is None:
            p.terminate()
        try:
            p.wait(timeout=5)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


@pytest.fixture(scope="module")
def cluster(distributed):
    """A Dask scheduler and two workers, each its own process, on 127.0.0.1."""
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                               "--port", str(port), "--no-dashboard"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        procs += [start_worker(address, f"w{i}") for i in range(2)]
        with distributed.Client(address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=60)
        yield address, procs
    finally:
        stop(procs[::-1])


def test_local_cluster_of_two_workers_equals_the_serial_loop(case, serial, distributed):
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as lc, distributed.Client(lc) as client:
        res = sweep(case, VARY, Modes(n=4), client=client)
        ran_on = client.run(os.getpid)
    assert len(set(ran_on.values())) == 2
    np.testing.assert_array_equal(res.outputs["frequency_hz"], serial)
    # the store moving outboard lowers the first (flap) frequency
    assert np.all(np.diff(res.frequency_of("flap", 1), axis=0) < 0)


def test_command_through_a_scheduler_equals_the_serial_loop(case, serial, cluster, tmp_path, capsys):
    address, _ = cluster
    path = tmp_path / "wing.toml"
    path.write_text(case_to_toml(case))
    args = ["sweep", str(path), "--analysis", "modes", "--n", "4", "--scheduler", address, "--json"]
    for key, values in VARY.items():
        args += ["--vary", f"{key}={','.join(map(str, values))}"]
    assert main(args) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["done"] == 12 and doc["failed"] == 0
    got = np.array([[p[f"f{k}_hz"] for k in range(1, 5)] for p in doc["points"]]).reshape(6, 2, 4)
    np.testing.assert_array_equal(got, serial)


# A worker that dies at the moment it starts its first task: loaded into the victim's process by
# ``dask worker --preload``, so that the kill lands while it holds a task by construction.
DIE_ON_FIRST_TASK = """
import os

from distributed import WorkerPlugin


class DieOnFirstTask(WorkerPlugin):
    def transition(self, key, start, finish, **kwargs):
        if finish == "executing":
            os._exit(17)


async def dask_setup(worker):
    await worker.plugin_add(DieOnFirstTask(), name="die-on-first-task")
"""


def test_a_worker_killed_mid_sweep_has_its_tasks_run_again(case, serial, distributed, tmp_path):
    # Its own scheduler, with the victim as the only worker at first: every task goes to it, and it
    # dies on starting the first one.  Only then is a healthy worker started, which runs them all.
    preload = tmp_path / "die_on_first_task.py"
    preload.write_text(DIE_ON_FIRST_TASK)
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                               "--port", str(port), "--no-dashboard"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    victim = start_worker(address, "victim", "--preload", str(preload))
    procs.append(victim)
    try:
        with distributed.Client(address, timeout="30s") as client:
            client.wait_for_workers(1, timeout=60)
            done = {}
            runner = threading.Thread(target=lambda: done.update(res=sweep(case, VARY, Modes(n=4), client=client)))
            runner.start()
            assert victim.wait(timeout=120) == 17  # it died on its own, in the middle of its first task
            procs.append(start_worker(address, "healthy"))
            runner.join(timeout=300)
            assert not runner.is_alive()
            names = [w["name"] for w in client.scheduler_info(n_workers=-1)["workers"].values()]
            assert names == ["healthy"]
    finally:
        stop(procs[::-1])
    res = done["res"]
    assert res.done.all() and not res.failed.any()
    np.testing.assert_array_equal(res.outputs["frequency_hz"], serial)


def test_process_pool_without_dask_equals_the_serial_loop_and_survives_a_killed_worker(case, serial, monkeypatch):
    monkeypatch.setattr(backends_module, "has_dask", lambda: False)
    killed = []

    def kill_a_worker(status):
        if status.record is not None and not killed:
            children = multiprocessing.active_children()
            os.kill(children[0].pid, signal.SIGKILL)
            killed.append(status.done)

    res = sweep(case, VARY, Modes(n=4), workers=2, progress=kill_a_worker)
    assert killed and killed[0] < res.size
    np.testing.assert_array_equal(res.outputs["frequency_hz"], serial)


def test_interrupted_sweep_resumes_without_recomputing_finished_points(tmp_path, capsys, monkeypatch):
    case = set_case_value(load_case("tang_dowell_store"), "wing.elements", 8)
    path = tmp_path / "wing.toml"
    path.write_text(case_to_toml(case))
    out = tmp_path / "sweep"
    args = ["sweep", str(path), "--vary", "store.0.eta=0.2:1:200", "--analysis", "modes", "--n", "3", "--out", str(out)]
    # Ctrl-C, delivered as a real SIGINT to this process the moment the third point is on disk
    save = folder_module._Folder.save
    saved = []

    def save_then_interrupt(folder, rec):
        save(folder, rec)
        saved.append(rec.index)
        if len(saved) == 3:
            signal.raise_signal(signal.SIGINT)

    monkeypatch.setattr(folder_module._Folder, "save", save_then_interrupt)
    # Python's own Ctrl-C handler, whatever an earlier test or library left installed
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        code = main([*args, "--workers", "2"])
    finally:
        signal.signal(signal.SIGINT, previous)
    assert code == 130, f"exit {code} after {len(saved)} points saved; SIGINT handler was {previous!r}"
    assert "kept (complete): manifest.json, sweep.csv, sweep.json and points/ (3 files)" in capsys.readouterr().err
    assert len(saved) == 3  # nothing was saved after the interrupt
    points = out / "points"
    kept = {p.name: (p.stat().st_mtime_ns, p.read_text()) for p in points.glob("*.json")}
    assert len(kept) == 3
    table = (out / "sweep.csv").read_text().splitlines()
    assert len(table) == 1 + len(kept)  # the table was written on the way out
    monkeypatch.setattr(folder_module._Folder, "save", save)

    assert main([*args, "--resume", "--workers", "1", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["done"] == 200 and doc["reused"] == len(kept)
    for name, (mtime, text) in kept.items():  # finished points were not computed again
        p = points / name
        assert p.stat().st_mtime_ns == mtime and p.read_text() == text
    f1 = []
    for eta in np.linspace(0.2, 1.0, 200)[[0, 66, 199]]:
        f1.append(solve_modes(set_case_value(case, "store.0.eta", float(eta)), n=3).modes[0].frequency_hz)
    assert [doc["points"][i]["f1_hz"] for i in (0, 66, 199)] == f1


def test_ctrl_c_on_the_process_pool_keeps_the_finished_points(case, serial, tmp_path, monkeypatch):
    monkeypatch.setattr(backends_module, "has_dask", lambda: False)
    out = tmp_path / "sweep"

    def interrupt(status):
        if status.done == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        sweep(case, VARY, Modes(n=4), workers=2, out=out, progress=interrupt)
    kept = sorted(int(p.stem) for p in (out / "points").glob("*.json"))
    assert len(kept) == 3 and len((out / "sweep.csv").read_text().splitlines()) == 4
    res = sweep(case, VARY, Modes(n=4), workers=2, out=out, resume=True)
    assert np.flatnonzero(res.reused.ravel()).tolist() == kept
    np.testing.assert_array_equal(res.outputs["frequency_hz"], serial)
