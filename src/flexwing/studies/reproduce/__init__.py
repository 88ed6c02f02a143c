"""Reproduce the tables and figures of the seed paper on the shipped cases.

A. Arena, W. Lacarbonara, P. Marzocca, AIAA 2011-1916: Table 1, Figs. 3-10, the flutter speeds
of the four approaches, and the post-flutter limit cycles the paper announces but does not
show (their branch by continuation, checked by time marching).  ``reproduce(out_dir)`` writes into ``out_dir``::

    report.html             self-contained: figures embedded, the paper's numbers beside ours
    validation.md           the comparison tables as Markdown (docs/validation.md is one of these)
    NAME.nc, .csv, ...      the main results as result files (flexwing.io.results), for
                            ``flexwing plot``, xarray and ParaView: static (Fig. 8 at 30 m/s),
                            static_path (Fig. 7a-b), modes (Table 1 with the store), flutter
                            (linear approach) and lco_branch (the limit cycles)
    figures/NAME.png|.svg   every figure
    tables/NAME.csv         every table (full precision; no dates or times in them)
    cases/NAME.toml         the case files used
    manifest.json           what was made, with which settings (and how long each piece took)
    .cache/                 finished sweeps, kept for --resume until the run completes

Each piece (a table with its figures) is written as soon as it is finished, through a temporary
file and a rename, so an interrupted run keeps what it finished; ``resume=True`` skips the pieces
already made with the same settings.  ``quick=True`` runs coarser grids and meshes
(:data:`flexwing.studies.reproduce.settings.QUICK`).
"""

from __future__ import annotations

import json
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from flexwing.errors import InputError

__all__ = ["Report", "ProgressEvent", "reproduce", "PIECE_NAMES"]

MANIFEST = "manifest.json"


@dataclass(frozen=True)
class ProgressEvent:
    index: int  # 1-based
    total: int
    name: str
    title: str
    status: str  # "start", "update" (message: progress within the piece), "done", "skipped", "failed"
    elapsed_s: float = 0.0
    message: str = ""


@dataclass(frozen=True)
class Report:
    """What a reproduction run made: the report file, and per piece its files and status."""

    out_dir: Path
    html: Path
    pieces: dict  # name -> manifest record
    run_time_s: float
    quick: bool
    files: tuple[Path, ...] = field(default_factory=tuple)

    @property
    def failed(self) -> list[str]:
        return [n for n, r in self.pieces.items() if r.get("status") == "failed"]

    @property
    def ok(self) -> bool:
        return not self.failed


def _pieces():
    from flexwing.studies.reproduce.pieces import PIECES

    return PIECES


def __getattr__(name):
    if name == "PIECE_NAMES":
        return tuple(p.name for p in _pieces())
    raise AttributeError(name)


class _Context:
    """What a piece writes through: tables, figures, notes (recorded for the manifest)."""

    def __init__(self, out: Path, analyses):
        self.out = out
        self.analyses = analyses
        self.record = None

    def begin(self, piece):
        self.record = {"title": piece.title, "tables": [], "figures": [], "notes": [], "results": []}

    def result(self, name: str, result, case, caption: str) -> None:
        """The result files NAME.nc, NAME.csv, NAME.case.toml (and the VTK files for a result with a
        wing) at the top of the output folder, as ``--out`` writes them."""
        from flexwing.io import vtk
        from flexwing.io.results import write_result

        files = write_result(self.out, name, None, result=result, case=case)
        if vtk.available():
            files |= {f"vtk{k}": p for k, p in enumerate(vtk.write_result_vtk(self.out, name, result, case=case))}
        self.record["results"].append({"name": name, "files": sorted(p.name for p in files.values()),
                                       "caption": caption})

    def table(self, stem: str, rows: list[dict], caption: str) -> Path:
        from flexwing.studies.reproduce.tables import write_csv

        path = write_csv(self.out / "tables" / f"{stem}.csv", rows)
        self.record["tables"].append({"stem": stem, "file": f"tables/{stem}.csv", "caption": caption})
        return path

    def figure(self, fig, stem: str, caption: str) -> list[Path]:
        from flexwing.plot.common import save

        paths = save(fig, self.out / "figures" / f"{stem}.png", svg=True)
        if "matplotlib.pyplot" in __import__("sys").modules:
            import matplotlib.pyplot as plt

            plt.close(fig)
        self.record["figures"].append({"stem": stem, "files": [f"figures/{p.name}" for p in paths],
                                       "caption": caption})
        return paths

    def note(self, text: str) -> None:
        self.record["notes"].append(text)

    def read_table(self, stem: str):
        from flexwing.studies.reproduce.tables import read_csv

        p = self.out / "tables" / f"{stem}.csv"
        return read_csv(p)[1] if p.is_file() else None


def _files_of(record: dict) -> list[str]:
    return ([t["file"] for t in record.get("tables", [])] + [f for g in record.get("figures", []) for f in g["files"]]
            + [f for r in record.get("results", []) for f in r["files"]])


def _complete(out: Path, record: dict) -> bool:
    files = _files_of(record)
    return record.get("status") == "done" and bool(files) and all(
        (out / f).is_file() and (out / f).stat().st_size > 0 for f in files)


def _write_manifest(out: Path, manifest: dict) -> None:
    from flexwing.io.atomic import write_text

    write_text(out / MANIFEST, json.dumps(manifest, indent=1, sort_keys=False) + "\n")


def _code_digest() -> str:
    """SHA-256 of flexwing's source and data files: a resumed run must come from the same build."""
    import hashlib

    root = Path(__file__).resolve().parents[2]  # the flexwing package
    h = hashlib.sha256()
    for p in sorted(root.rglob("*")):
        if p.is_file() and p.suffix in (".py", ".toml", ".csv", ".dat", ".txt") and "__pycache__" not in p.parts:
            h.update(str(p.relative_to(root)).encode())
            h.update(p.read_bytes())
    return h.hexdigest()[:16]


def _blas_threads(n: int | None):
    """Limit the BLAS thread pools (see :func:`flexwing.numerics.blas_threads`)."""
    from flexwing.numerics import blas_threads

    return blas_threads(n)


def reproduce(out_dir, *, quick: bool = False, resume: bool = False,
              progress: Callable[[ProgressEvent], None] | None = None, only=None,
              blas_threads: int | None = 1) -> Report:
    """Run every piece of the reproduction into ``out_dir`` and write ``report.html``.

    ``quick``: the coarse settings (under a minute); ``resume``: keep the pieces already made
    in ``out_dir`` with the same settings; ``progress(event)`` is called as each piece starts
    and ends (and with ``"update"`` events inside long pieces); ``only`` (names from
    :data:`PIECE_NAMES`) restricts the run, for tests and debugging; ``blas_threads`` limits the
    linear-algebra thread pools during the run (None: leave them as they are).  A piece that fails is recorded as failed (with its message) and the others go on.
    KeyboardInterrupt stops the run after writing the report of what is finished.
    """
    from flexwing import __version__
    from flexwing.studies.reproduce.analyses import Analyses
    from flexwing.studies.reproduce.report import write_report
    from flexwing.studies.reproduce.settings import settings_for
    from flexwing.io.atomic import write_text
    from flexwing.studies.reproduce.validation_doc import from_run as validation_markdown

    t_start = time.perf_counter()
    out = Path(out_dir)
    pieces = _pieces()
    if only is not None:
        unknown = set(only) - {p.name for p in pieces}
        if unknown:
            raise InputError("only", f"unknown pieces {sorted(unknown)}", hint="pieces: " + ", ".join(p.name for p in pieces))
    if out.exists() and not out.is_dir():
        raise InputError("--out", f"{out} exists and is not a folder", value=str(out))
    out.mkdir(parents=True, exist_ok=True)
    settings = settings_for(quick)
    analyses = Analyses(settings, cache_dir=out / ".cache")
    for role, aoa in (("no_store", None), ("store", None), ("naca0012", None), ("naca0012", 2.2)):
        analyses.case(role, root_aoa_deg=aoa)
    cases = analyses.used_cases()
    source_digest = _code_digest()
    fingerprint = settings.fingerprint({"version": __version__, "code": source_digest,
                                        "cases": {k: c.source for k, c in cases.items()}})

    old = None
    if resume and (out / MANIFEST).is_file():
        try:
            old = json.loads((out / MANIFEST).read_text(encoding="utf-8"))
        except (OSError, ValueError):
            old = None
        if old is not None and old.get("fingerprint") != fingerprint:
            raise InputError("--resume", f"{out} holds a run with other settings or another flexwing build "
                                         f"({'quick' if old.get('quick') else 'full'}, flexwing {old.get('version')})",
                             hint="drop --resume to start again there, or give another --out folder")
    if not resume:
        shutil.rmtree(out / ".cache", ignore_errors=True)
    manifest = {"flexwing_reproduce": 1, "version": __version__, "source_digest": source_digest, "quick": quick,
                "fingerprint": fingerprint,
                "pieces": dict(old["pieces"]) if old else {}}
    for name, c in cases.items():
        write_text(out / "cases" / f"{name}.toml", c.source if c.source.endswith("\n") else c.source + "\n")
    manifest["cases"] = {name: f"cases/{name}.toml" for name in cases}
    _write_manifest(out, manifest)

    ctx = _Context(out, analyses)
    selected = [p for p in pieces if only is None or p.name in only]
    total = len(selected)

    def emit(i, p, status, elapsed=0.0, message=""):
        if progress is not None:
            progress(ProgressEvent(i, total, p.name, p.title, status, elapsed, message))

    interrupted = False
    limits = _blas_threads(blas_threads)
    limits.__enter__()
    try:
        for i, p in enumerate(selected, 1):
            prev = manifest["pieces"].get(p.name)
            if resume and prev is not None and not p.always and _complete(out, prev):
                emit(i, p, "skipped", prev.get("elapsed_s", 0.0))
                continue
            emit(i, p, "start")
            t0, c0 = time.perf_counter(), time.process_time()
            analyses.say = lambda text, i=i, p=p, t0=t0: emit(i, p, "update", time.perf_counter() - t0, text)
            ctx.begin(p)
            try:
                p.run(ctx)
                status, message = "done", ""
            except (KeyboardInterrupt, SystemExit):
                raise
            except Exception as exc:  # recorded; the other pieces go on
                status, message = "failed", f"{type(exc).__name__}: {exc}"
            elapsed = time.perf_counter() - t0
            record = dict(ctx.record, status=status, message=message, elapsed_s=round(elapsed, 3),
                          cpu_s=round(time.process_time() - c0, 3))
            manifest["pieces"][p.name] = record
            _write_manifest(out, manifest)
            emit(i, p, status, elapsed, message)
    except KeyboardInterrupt:
        interrupted = True
        raise
    finally:
        limits.__exit__(None, None, None)
        run_time = time.perf_counter() - t_start
        order = [p.name for p in pieces]
        manifest["pieces"] = {k: manifest["pieces"][k] for k in order if k in manifest["pieces"]}
        manifest["last_run_s"] = round(run_time, 3)
        _write_manifest(out, manifest)
        html = write_report(out, manifest, pieces, run_time_s=run_time, interrupted=interrupted,
                            cases={k: c.source for k, c in cases.items()})
        write_text(out / "validation.md", validation_markdown(out))
    complete = all(_complete(out, manifest["pieces"].get(p.name, {})) for p in pieces)
    if complete:  # nothing left to resume
        shutil.rmtree(out / ".cache", ignore_errors=True)
    files = sorted({out / f for r in manifest["pieces"].values() for f in _files_of(r)}
                   | {html, out / "validation.md", out / MANIFEST} | {out / f for f in manifest["cases"].values()})
    return Report(out_dir=out, html=html, pieces=manifest["pieces"], run_time_s=run_time, quick=quick,
                  files=tuple(files))
