"""Progress of a long command, readable on a terminal and in a log.

One :class:`Progress` per command run.  Work is reported in stages (``with progress.stage(name,
total, unit) as s: ... s.advance(note=...)``):

- on a terminal, a rich progress bar on stderr (it disappears when the stage ends), and one line
  per finished stage;
- otherwise (a log file, CI, a notebook) plain lines on stderr: one when a stage starts, one
  when it ends, and between them at most one every ``interval`` seconds (default 10), each
  with the count, the elapsed time and an estimate of the time left::

      flexwing flutter: flutter (linear): 12/41 speeds, 31 s, about 1 min 15 s left (12 m/s)

- with ``log=PATH`` (``--out DIR`` gives ``DIR/flexwing.log``) the same lines are appended to
  that file too, on a terminal as well.

The clock is injectable (``clock=``), so that tests do not depend on time.  The log file holds
timings; it is the one file of an output folder that differs between identical runs.

A command run by :func:`flexwing.cli.main` is a :class:`CommandRun` (``with command_run(...)``):
the progress made during it, its stages and the result files written
(:func:`flexwing.commands._output.save_result`) are recorded there, so that its final line says
truthfully what happened (what an interrupt stopped, which files are complete, what was lost)
and is appended to the log as well.
"""

from __future__ import annotations

import os
import sys
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Callable, Iterator, Optional, TextIO

LOG_NAME = "flexwing.log"


def duration_text(seconds: float) -> str:
    """``"45 s"``, ``"3 min 20 s"``, ``"1 h 05 min"``."""
    s = max(0.0, float(seconds))
    if s < 60:
        return f"{s:.0f} s" if s >= 10 else f"{s:.1f} s"
    m, sec = divmod(int(round(s)), 60)
    if m < 60:
        return f"{m} min {sec:02d} s"
    h, m = divmod(m, 60)
    return f"{h} h {m:02d} min"


class Progress:
    """Progress reports of one command (see the module docstring)."""

    def __init__(self, command: str, *, enabled: bool = True, stream: Optional[TextIO] = None,
                 log: str | Path | None = None, clock: Callable[[], float] = time.monotonic,
                 interval: float = 10.0, terminal: Optional[bool] = None):
        self.command = command
        self.enabled = enabled
        self.stream = stream if stream is not None else sys.stderr
        self.clock = clock
        self.interval = float(interval)
        self.log_path = Path(log) if log is not None else None
        if terminal is None:
            terminal = bool(getattr(self.stream, "isatty", lambda: False)())
        self.terminal = terminal and enabled
        self.lines: list[str] = []  # every line reported (kept for tests and the log)
        self._console = None
        self.run = current_run()  # the command run this progress belongs to (None outside one)
        if self.run is not None:
            self.run.attach(self)

    # ---- output -------------------------------------------------------------------------------
    def _console_of(self):
        if self._console is None:
            from rich.console import Console

            self._console = Console(file=self.stream, force_terminal=True)
        return self._console

    def say(self, text: str, *, to_stream: bool = True) -> None:
        """One line: on stderr (unless on a terminal and ``to_stream`` is False) and in the log."""
        line = f"flexwing {self.command}: {text}"
        self.lines.append(line)
        if self.log_path is not None:
            try:
                with open(self.log_path, "a", encoding="utf-8") as fh:
                    fh.write(line + "\n")
            except OSError:  # the log is a convenience: never stop the work for it
                self.log_path = None
        if not self.enabled or not to_stream:
            return
        if self.terminal:
            self._console_of().print(line, highlight=False, markup=False)
        else:
            print(line, file=self.stream, flush=True)

    def stage(self, name: str, total: int | None = None, unit: str = "", *,
              lost: Optional[Callable[["Stage"], Optional[str]]] = None) -> "Stage":
        """A stage of ``total`` steps (None: unknown) counted in ``unit`` ("speeds", "steps").

        ``lost(stage)``: what an interrupt of this stage loses (e.g. :func:`keeps_nothing`), said
        in the command's final line; None when it loses nothing worth saying."""
        return Stage(self, name, total, unit, lost=lost)

    def callback(self, name: str, total: int | None = None, unit: str = ""):
        """A stage as a context manager yielding ``advance(*args, note="")``, for analyses that take
        a ``progress=`` callback (its arguments are ignored)."""
        return _Callback(self.stage(name, total, unit))


class Stage:
    """One stage of a :class:`Progress`; use as a context manager."""

    def __init__(self, progress: Progress, name: str, total: int | None, unit: str, *,
                 lost: Optional[Callable[["Stage"], Optional[str]]] = None):
        self.p = progress
        self.name = name
        self.total = None if total is None else int(total)
        self.unit = unit
        self.done = 0
        self.earlier = 0  # of ``done``: the steps an earlier run had made (``--resume``)
        self.note = ""
        self.lost = lost
        self.outcome = ""  # "", then "done", "interrupted" or "stopped"
        self._t0 = 0.0
        self._last = 0.0
        self._bar = None
        self._task = None

    def __enter__(self) -> "Stage":
        p = self.p
        self._t0 = self._last = p.clock()
        size = "" if self.total is None else f", {self.total} {self.unit}".rstrip()
        bar = p.terminal and (self.total or 0) > 1
        p.say(f"{self.name}: started{size}", to_stream=not bar)  # on a terminal the bar says it
        if bar:
            from rich.progress import BarColumn, MofNCompleteColumn, Progress as Bar, TextColumn, TimeElapsedColumn, \
                TimeRemainingColumn

            self._bar = Bar(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                            TimeRemainingColumn(), console=p._console_of(), transient=True)
            self._bar.__enter__()
            self._task = self._bar.add_task(self.name, total=self.total)
        return self

    def advance(self, n: int = 1, *, note: str = "") -> None:
        """``n`` more steps done; ``note`` says where the work is (a speed, a time)."""
        self.done += n
        self.note = note or self.note
        p = self.p
        if self._bar is not None:
            self._bar.update(self._task, advance=n, description=f"{self.name} {self.note}".strip())
        now = p.clock()
        if now - self._last >= p.interval and (self.total is None or self.done < self.total):
            self._last = now
            p.say(self.status(now), to_stream=not p.terminal)

    def skip(self, n: int, *, note: str = "") -> None:
        """``n`` steps found done by an earlier run (``--resume``): counted, but not in the time
        estimate, and said so when the stage ends (``already complete`` if nothing was left)."""
        n = int(n)
        if n <= 0:
            return
        self.done += n
        self.earlier += n
        self.note = note or self.note
        if self._bar is not None:
            self._bar.update(self._task, advance=n, description=f"{self.name} {self.note}".strip())

    def count(self) -> str:
        """``"12/41 speeds"`` (``"12 speeds"`` with no total, ``""`` for nothing counted)."""
        if self.total is not None:
            return f"{self.done}/{self.total} {self.unit}".rstrip()
        return f"{self.done} {self.unit}".rstrip() if self.done else ""

    def status(self, now: float | None = None) -> str:
        """``"name: 12/41 speeds, 31 s, about 1 min 15 s left (note)"``."""
        now = self.p.clock() if now is None else now
        elapsed = now - self._t0
        count = f"{self.done}/{self.total}" if self.total is not None else f"{self.done}"
        text = f"{self.name}: {count} {self.unit}".rstrip() + f", {duration_text(elapsed)}"
        made = self.done - self.earlier
        if self.total and 0 < made and self.done < self.total:
            text += f", about {duration_text(elapsed / made * (self.total - self.done))} left"
        if self.note:
            text += f" ({self.note})"
        return text

    def __exit__(self, exc_type, exc, tb):
        if self._bar is not None:
            self._bar.__exit__(exc_type, exc, tb)
        elapsed = duration_text(self.p.clock() - self._t0)
        count = self.count()
        count = f", {count}" if count else ""
        before = f" ({self.earlier} of them by the earlier run)" if self.earlier else ""
        if exc_type is None:
            self.outcome = "done"
            if self.earlier and self.earlier == self.done and self.total in (None, self.done):
                self.p.say(f"{self.name}: already complete{count}, nothing left to do")
            else:
                self.p.say(f"{self.name}: done{count} in {elapsed}{before}")
        elif issubclass(exc_type, KeyboardInterrupt):
            self.outcome = "interrupted"
            self.p.say(f"{self.name}: interrupted{count} after {elapsed}{before}")
        else:
            self.outcome = "stopped"
            self.p.say(f"{self.name}: stopped{count} after {elapsed}{before}")
        if self.p.run is not None:
            self.p.run.ended(self)
        return False


def keeps_nothing(what: str) -> Callable[[Stage], Optional[str]]:
    """For ``stage(lost=...)``: ``what`` (``"a flutter sweep"``) keeps no partial result, so an
    interrupt loses the steps it made."""

    def lost(stage: Stage) -> Optional[str]:
        if stage.done <= 0:
            return None
        return (f"{what} keeps no partial result: the {stage.done} of {stage.total} {stage.unit} computed "
                f"are lost (run it again)")

    return lost


class _Callback:
    def __init__(self, stage: Stage):
        self.stage = stage

    def __enter__(self):
        self.stage.__enter__()

        def advance(*args, note: str = "", **kwargs):
            self.stage.advance(note=note)

        return advance

    def __exit__(self, *exc):
        return self.stage.__exit__(*exc)


def command_progress(args, command: str, *, out=None, **kwargs) -> Progress:
    """The progress of a command run: off with ``--json`` (the document is all a script reads) or
    ``--quiet``; logged into ``OUT/flexwing.log`` when there is an output folder."""
    enabled = not (getattr(args, "json", False) or getattr(args, "quiet", False))
    log = None if out is None else Path(out) / LOG_NAME
    return Progress(command, enabled=enabled, log=log, **kwargs)


# ==== the run of one command: what it did, for its final line ========================================

_RUN: Optional["CommandRun"] = None

#: at most this many files of an output folder are looked at (a larger folder: only the result
#: files the command wrote itself are reported)
SCAN_LIMIT = 20000


def current_run() -> Optional["CommandRun"]:
    """The command run under way (None outside :func:`command_run`)."""
    return _RUN


@contextmanager
def command_run(command: str, args=None) -> Iterator["CommandRun"]:
    """Record what the command ``command`` (its arguments ``args``) does while the block runs."""
    global _RUN
    run, before = CommandRun(command, args), _RUN
    _RUN = run
    try:
        yield run
    finally:
        _RUN = before


def _files(root: Path, limit: int = SCAN_LIMIT) -> Optional[dict[Path, tuple[int, int]]]:
    """{file: (mtime_ns, size)} under ``root`` (a folder or a file; {} if absent), without the
    log and hidden entries (temporary files, caches); None past ``limit`` files."""
    found: dict[Path, tuple[int, int]] = {}
    try:
        if root.is_file():
            st = root.stat()
            return {root: (st.st_mtime_ns, st.st_size)}
        if not root.is_dir():
            return {}
        for folder, dirs, names in os.walk(root):
            dirs[:] = sorted(d for d in dirs if not d.startswith("."))
            for name in names:
                if name.startswith(".") or name == LOG_NAME:
                    continue
                p = Path(folder, name)
                try:
                    st = p.stat()
                except OSError:
                    continue
                found[p] = (st.st_mtime_ns, st.st_size)
                if len(found) > limit:
                    return None
    except OSError:
        return {}
    return found


def _names(paths, limit: int = 8) -> str:
    """``"a, b and c"``; past ``limit`` names, ``"a, b, ... and 12 more"``."""
    paths = list(paths)
    if len(paths) > limit:
        return ", ".join(paths[:limit]) + f" and {len(paths) - limit} more"
    return paths[0] if len(paths) == 1 else ", ".join(paths[:-1]) + " and " + paths[-1]


class CommandRun:
    """What one run of a command did: the logs of its progress, its stages, the files it wrote
    complete and those it meant to write (:meth:`planned`, :meth:`written`), and what an
    interrupt loses (:meth:`lose`).  :meth:`interrupted_text` and :meth:`log` give its final
    line; :meth:`kept_text` what is on disk."""

    def __init__(self, command: str, args=None):
        self.command = command
        self.code: Optional[int] = None  # the exit code, once the command has returned
        self.logs: list[Path] = []
        self.progress: Optional[Progress] = None  # the first progress of the run (the command's own)
        self.stages: list[Stage] = []  # those that ended, in order
        self.kept: list[Path] = []  # files written complete by save_result
        self.plan: dict[str, Path | str] = {}  # files save_result means to write, not written yet
        self.losses: list[str] = []
        self.resumable = args is not None and hasattr(args, "resume")
        out, plot = getattr(args, "out", None), getattr(args, "plot", None)
        self.out = Path(out) if isinstance(out, (str, os.PathLike)) and str(out) else None
        watch = [self.out] if self.out is not None else []
        if isinstance(plot, (str, os.PathLike)) and str(plot):
            p = Path(plot)
            watch += [p, p.with_name(p.stem + "_root_locus" + p.suffix)]
        self._watch = {w: _files(w) for w in watch}

    # ---- records ------------------------------------------------------------------------------
    def attach(self, progress: Progress) -> None:
        if self.progress is None:
            self.progress = progress
        if progress.log_path is not None and progress.log_path not in self.logs:
            self.logs.append(progress.log_path)

    def ended(self, stage: Stage) -> None:
        self.stages.append(stage)
        if stage.outcome == "interrupted" and stage.lost is not None:
            text = stage.lost(stage)
            if text:
                self.lose(text)

    def planned(self, key: str, label: Path | str) -> None:
        """``label`` (a file, or words such as "the VTK files") is to be written."""
        self.plan[key] = label

    def written(self, key: str, path: Path | None = None) -> None:
        """The file of ``key`` is complete on disk (``path``, if it differs from the plan's)."""
        label = self.plan.pop(key, path)
        path = path if path is not None else label
        if isinstance(path, Path) and path not in self.kept:
            self.kept.append(path)

    def lose(self, text: str) -> None:
        """Say, in the final line of an interrupt, that ``text`` (what is lost)."""
        if text not in self.losses:
            self.losses.append(text)

    # ---- the final line ---------------------------------------------------------------------------
    def _changed(self) -> list[Path]:
        """Files under the watched paths written (or rewritten) since the run began."""
        out = []
        for root, before in self._watch.items():
            if before is None:
                continue
            now = _files(root)
            for p, sig in (now or {}).items():
                if before.get(p) != sig:
                    out.append(p)
        return out

    def kept_files(self) -> tuple[list[Path], list[Path]]:
        """The files this run wrote complete: (the result files of save_result, the others written
        since the run began in ``--out`` (a run folder's chunks, a sweep's points) or at ``--plot``)."""
        results = [p for p in self.kept if p.exists()]
        others = [p for p in self._changed() if p not in results]
        return results, others

    def _where(self, results: list[Path], others: list[Path]) -> str:
        """``"a.nc, b.csv, b_vtu/ (5 files) and 12 other files of the run in DIR/"``: the result
        files by name, folders by their count of files, the other files by name if they are few."""
        root = self.out if self.out is not None and self.out.is_dir() else None
        top: dict[str, bool] = {}  # name -> a result file
        folders: dict[str, int] = {}
        away: list[str] = []
        for p in results + others:
            try:
                rel = p.relative_to(root) if root is not None else None
            except ValueError:
                rel = None
            if rel is None:
                away.append(str(p))
            elif len(rel.parts) == 1:
                top[rel.name] = top.get(rel.name, False) or p in results
            else:
                folders[rel.parts[0]] = folders.get(rel.parts[0], 0) + 1
        named = [n for n, res in top.items() if res]
        rest = [n for n, res in top.items() if not res]
        if len(named) + len(rest) <= 8:
            named, rest = sorted(named + rest), []
        items = named + [f"{d}/ ({n} file{'s' if n > 1 else ''})" for d, n in sorted(folders.items())]
        if rest:
            items.append(f"{len(rest)} other file{'s' if len(rest) > 1 else ''} of the run")
        text = f"{_names(items, limit=12)} in {root}{os.sep}" if items else ""
        if away:
            text += ("; " if text else "") + _names(away)
        return text

    def kept_text(self) -> str:
        results, others = self.kept_files()
        return f"kept (complete): {self._where(results, others)}" if results or others else ""

    def interrupted_text(self) -> str:
        """The final line of an interrupt: where it came, what is kept, what is lost."""
        stopped = next((s for s in self.stages if s.outcome == "interrupted"), None)
        finished = [s for s in self.stages if s.outcome == "done" and s.name != WRITING]
        if stopped is not None and stopped.name == WRITING:
            where = "while writing the results"
            if finished:
                where += f" (after {finished[-1].name}: {finished[-1].count()})"
        elif stopped is not None:
            where = f"during {stopped.name} at {stopped.count()}"
        elif self.code is not None:
            where = f"after the run had ended (exit code {self.code}): nothing was cut short"
        elif finished:
            where = f"after {finished[-1].name} ({finished[-1].count()})"
        else:
            where = ""
        parts = ["interrupted" + (" " + where if where else "")]
        results, others = self.kept_files()
        files = results + others
        if files:
            parts.append(f"kept (complete): {self._where(results, others)}")
        elif self.out is None and self.code is None:
            parts.append("nothing was kept (no --out)")
        elif self.code is None:
            parts.append("nothing was kept")
        losses = list(self.losses)
        if self.plan:
            files = [v for v in self.plan.values() if isinstance(v, Path)]
            labels = [v.name for v in files] + [v for v in self.plan.values() if not isinstance(v, Path)]
            stale = [v.name for v in files if v.exists()]
            text = f"not written: {_names(labels)}"
            if stale:
                text += f" ({_names(stale)} in {self.out}{os.sep} {'is' if len(stale) == 1 else 'are'} " \
                        f"from an earlier run)"
            if any(v.suffix == ".nc" for v in files):
                text += "; the result computed is lost with them (run it again)"
            losses.append(text)
        parts += losses
        if files and self.resumable and self.code is None:
            parts.append("continue with --resume")
        return "; ".join(parts)

    def log(self, text: str) -> None:
        """Append ``flexwing COMMAND: text`` to the run's logs (the final line); a command without
        progress of its own (a single static solve) that wrote its results into ``--out`` gets its log
        there too (a command refused before any work writes nothing into the folder)."""
        logs = self.logs or ([self.out / LOG_NAME] if self.out is not None and self.kept else [])
        for path in logs:
            try:
                with open(path, "a", encoding="utf-8") as fh:
                    fh.write(f"flexwing {self.command}: {text}\n")
            except OSError:  # the log is a convenience
                pass


#: the name of the stage that writes the result files (:func:`flexwing.commands._output.save_result`)
WRITING = "writing results"
