"""``sweep()``: the grid validated, the points run where asked, the finished ones kept."""

from __future__ import annotations

import os
from contextlib import closing
from dataclasses import dataclass, replace
from typing import Callable, Iterable, Mapping, Optional

from flexwing.errors import InputError
from flexwing.model import Case
from flexwing.studies.sweep.analyses import analysis_named
from flexwing.studies.sweep.backends import _Backend, _label
from flexwing.studies.sweep.folder import _Folder, _manifest
from flexwing.studies.sweep.grid import Grid, PointRecord, point_case
from flexwing.studies.sweep.result import SweepResult, _assemble

__all__ = ["SweepProgress", "sweep"]


@dataclass(frozen=True)
class SweepProgress:
    """Where a sweep has got to: given to ``sweep(progress=...)``."""

    total: int  # points in the grid
    reused: int  # points taken from the earlier run (resume)
    done: int  # points finished, reused ones included
    where: str  # where the points run
    record: Optional[PointRecord] = None  # the point just finished; None before the first

    @property
    def to_compute(self) -> int:
        return self.total - self.reused


def sweep(
    case: Case | str | os.PathLike,
    vary: Mapping[str, Iterable],
    analysis="modes",
    *,
    zip: bool = False,
    client=None,
    scheduler: Optional[str] = None,
    workers: Optional[int] = None,
    out: str | os.PathLike | None = None,
    resume: bool = False,
    progress: Optional[Callable[["SweepProgress"], None]] = None,
) -> SweepResult:
    """Run ``analysis`` at every point of the grid ``vary`` (dotted case key -> values).

    ``analysis`` is a :class:`Modes`, :class:`Static`, :class:`Flutter` or :class:`Simulate`, or
    the name of one with its default options.  ``zip=True`` pairs the values of the keys instead
    of taking every combination.  ``client`` (a ``dask.distributed.Client`` or a
    ``concurrent.futures.Executor``), ``scheduler`` (a Dask scheduler's address) or ``workers``
    (local processes; default all cores; 1 = in this process) say where the points run.  With
    ``out`` every finished point is kept on disk; ``resume`` reuses those of an earlier run of
    the same sweep.  ``progress(SweepProgress)`` is called once before the first point runs
    (``record`` None) and again as each computed point arrives.
    """
    if not isinstance(case, Case):
        from flexwing.io.case_file import load_case

        case = load_case(case)
    if isinstance(analysis, str):
        analysis = analysis_named(analysis)
    if not (callable(analysis) and callable(getattr(analysis, "outputs", None)) and hasattr(analysis, "name")):
        raise InputError("analysis", f"must be an analysis of a sweep (Modes, Static, Flutter or Simulate of "
                         f"flexwing.studies.sweep) or its name, got {analysis!r}"[:200],
                         hint="e.g. Modes(n=6), or \"modes\"")
    if resume and out is None:
        raise InputError("--resume", "needs the folder of the earlier run", hint="give --out DIR")
    grid = Grid.of(vary, zip)
    points = grid.points()
    cases = [point_case(case, grid.keys, vals) for vals in points]  # every point validated before any runs
    manifest = _manifest(case, grid, analysis)
    backend = _Backend(client=client, scheduler=scheduler, workers=workers)
    folder = _Folder(out, manifest, resume=resume) if out is not None else None
    records = folder.finished(grid.size) if folder is not None and resume else {}
    reused = set(records)
    tasks = [(i, c, _label(grid, points[i])) for i, c in enumerate(cases) if i not in records]
    title = case.title

    status = SweepProgress(grid.size, len(reused), len(records), backend.describe(len(tasks)))
    if progress is not None:
        progress(status)
    prefix = f"flexwing-sweep-{manifest['digest'][:16]}"  # task keys on a Dask cluster
    with backend, closing(backend.run(tasks, analysis, prefix)) as run:
        try:
            for rec in run:
                records[rec.index] = rec
                if folder is not None:
                    folder.save(rec)
                    if folder.due():
                        folder.write_table(_assemble(grid, analysis, records, reused, title))
                if progress is not None:
                    progress(replace(status, done=len(records), record=rec))
        finally:  # also on Ctrl-C or an error: the table of every finished point
            if folder is not None:
                folder.write_table(_assemble(grid, analysis, records, reused, title))
    return _assemble(grid, analysis, records, reused, title)
