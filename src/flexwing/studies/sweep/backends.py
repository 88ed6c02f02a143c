"""Where the points of a sweep run: in this process, a local process pool, a ``concurrent.futures``
executor or a Dask cluster."""

from __future__ import annotations

import builtins
import os
from multiprocessing.context import SpawnContext, SpawnProcess
from typing import Callable, Iterator, Optional

from flexwing.errors import InputError
from flexwing.model import Case
from flexwing.studies.sweep.grid import Grid, PointRecord, evaluate_point
from flexwing.threads import ANALYSIS_THREADS


def local_cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def has_dask() -> bool:
    import importlib.util

    return importlib.util.find_spec("distributed") is not None


def _label(grid: Grid, values) -> str:
    return ", ".join(f"{k} = {v!r}" for k, v in builtins.zip(grid.keys, values))


Task = tuple[int, Case, str]  # flat index, the point's case, its label for messages


def _task(index: int, case: Case, analysis, label: str) -> PointRecord:
    try:
        return evaluate_point(index, case, analysis)
    except Exception as exc:  # not a convergence failure: a defect or invalid input, reported with the point
        exc.add_note(f"(at the sweep point {label})")
        raise


def _run_serial(tasks: list[Task], analysis) -> Iterator[PointRecord]:
    with _one_blas_thread():
        for i, c, label in tasks:
            yield _task(i, c, analysis, label)


def _one_blas_thread():
    """One BLAS thread in this process while the points run, if ``threadpoolctl`` is installed
    (the numbers do not change; on a busy machine, multi-threaded BLAS on these small matrices
    can be ten times slower).  Worker processes are started single-threaded instead."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:
        from contextlib import nullcontext

        return nullcontext()
    return threadpool_limits(1)


# Each worker process is one core's worth of work: its BLAS and OpenMP libraries get one thread
# (as Dask's nanny gives its workers) unless the user set these; two-thread BLAS on tiny
# matrices in two processes on two cores is several times slower, not faster.  The analyses'
# own threads (a flutter sweep's speeds, ``FLEXWING_THREADS``) are kept to one as well.
SINGLE_THREADED = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
                   ANALYSIS_THREADS: "1"}


class _SingleThreadedProcess(SpawnProcess):
    """A ``spawn`` process (a fresh interpreter, as Dask workers are) launched with
    :data:`SINGLE_THREADED` added to its environment."""

    def start(self):
        added = {k: v for k, v in SINGLE_THREADED.items() if k not in os.environ}
        os.environ.update(added)  # the child's environment is taken when it is launched
        try:
            super().start()
        finally:
            for k in added:
                os.environ.pop(k, None)


class _SingleThreadedSpawn(SpawnContext):
    Process = _SingleThreadedProcess


def _process_pool(workers: int):
    import signal
    from concurrent.futures import ProcessPoolExecutor

    # Ctrl-C is the parent's to handle: the workers ignore it
    return ProcessPoolExecutor(workers, mp_context=_SingleThreadedSpawn(),
                               initializer=signal.signal, initargs=(signal.SIGINT, signal.SIG_IGN))


def _run_executor(pool, tasks: list[Task], analysis, *, restart: Optional[Callable] = None,
                  max_restarts: int = 3) -> Iterator[PointRecord]:
    """Tasks on a ``concurrent.futures`` executor.  A process pool that breaks (a worker killed)
    is replaced by ``restart()`` and the unfinished points are submitted again."""
    from concurrent.futures import as_completed
    from concurrent.futures.process import BrokenProcessPool

    pending = {t[0]: t for t in tasks}
    restarts = 0
    while pending:
        futures = {pool.submit(_task, *t[:2], analysis, t[2]): t[0] for t in pending.values()}
        try:
            for f in as_completed(futures):
                rec = f.result()
                del pending[rec.index]
                yield rec
        except BrokenProcessPool:
            if restart is None or restarts >= max_restarts:
                raise
            for f in futures:  # keep what finished before the pool broke
                if f.done() and not f.cancelled() and f.exception() is None and futures[f] in pending:
                    rec = f.result()
                    del pending[rec.index]
                    yield rec
            restarts += 1
            pool = restart()
        finally:
            for f in futures:
                f.cancel()


def _run_dask(client, tasks: list[Task], analysis, prefix: str) -> Iterator[PointRecord]:
    """Tasks on a Dask cluster, one task per point (a task lost with its worker is run again by
    the scheduler)."""
    from distributed import as_completed

    futures = [client.submit(_task, i, c, analysis, label, key=f"{prefix}-{i}") for i, c, label in tasks]
    try:
        for _, rec in as_completed(futures, with_results=True):
            yield rec
    finally:
        client.cancel([f for f in futures if not f.done()])


def _is_dask_client(obj) -> bool:
    return type(obj).__module__.startswith("distributed") and hasattr(obj, "submit") and hasattr(obj, "scheduler")


def _check_workers(client, address: str) -> None:
    """The workers of a cluster we did not start must run this flexwing."""
    import importlib.metadata

    from flexwing import __version__

    found = client.run(importlib.metadata.version, "flexwing", on_error="return")
    bad = {w: v for w, v in found.items() if v != __version__}
    if bad:
        w, v = next(iter(bad.items()))
        what = "no flexwing" if isinstance(v, BaseException) else f"flexwing {v}"
        raise InputError("--scheduler", f"{len(bad)} of the {len(found)} workers at {address} have {what} "
                         f"(e.g. {w}); this is flexwing {__version__}",
                         hint="install the same flexwing on every worker (pip install flexwing[cluster])")


class _Backend:
    """Chooses where the points run and owns (starts and stops) what it starts."""

    def __init__(self, *, client=None, scheduler: Optional[str] = None, workers: Optional[int] = None):
        if sum(x is not None for x in (client, scheduler, workers)) > 1:
            raise InputError("--workers", "give one of client, --scheduler or --workers")
        if workers is not None and workers < 1:
            raise InputError("--workers", f"must be >= 1, got {workers}", value=workers)
        self.client, self.scheduler, self.workers = client, scheduler, workers
        self._close = []

    def describe(self, n_tasks: int) -> str:
        """Where the points run, as a phrase: "on 2 local processes"."""
        if self.client is not None:
            return f"on the given {type(self.client).__name__}"
        if self.scheduler:
            return f"on the Dask cluster at {self.scheduler}"
        n = min(self.workers or local_cores(), n_tasks)
        if n <= 1:
            return "in this process"
        return f"on {n} local processes"

    def run(self, tasks: list[Task], analysis, prefix: str) -> Iterator[PointRecord]:
        if not tasks:
            return _run_serial([], analysis)
        if self.client is not None:
            if _is_dask_client(self.client):
                return _run_dask(self.client, tasks, analysis, prefix)
            return _run_executor(self.client, tasks, analysis)
        if self.scheduler:
            return _run_dask(self._connect(self.scheduler), tasks, analysis, prefix)
        n = min(self.workers or local_cores(), len(tasks))
        if n == 1:
            return _run_serial(tasks, analysis)
        pools = []

        def restart():
            if pools:
                pools[-1].shutdown(wait=False, cancel_futures=True)
            pools.append(_process_pool(n))
            self._close.append(lambda p=pools[-1]: p.shutdown(wait=False, cancel_futures=True))
            return pools[-1]

        return _run_executor(restart(), tasks, analysis, restart=restart)

    def _connect(self, address: str):
        try:
            from distributed import Client
        except ImportError:
            raise InputError("--scheduler", "needs Dask", hint="pip install 'flexwing[cluster]'") from None
        try:
            client = Client(address, timeout="10s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise InputError("--scheduler", f"cannot reach a Dask scheduler at {address} ({exc})", value=address,
                             hint="start one with `dask scheduler` and workers with `dask worker ADDRESS`") from None
        self._close.append(client.close)
        _check_workers(client, address)
        return client

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        while self._close:
            try:
                self._close.pop()()
            except Exception:  # noqa: BLE001 - best effort while shutting down
                pass
