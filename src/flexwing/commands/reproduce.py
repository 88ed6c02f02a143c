"""``flexwing reproduce [--out DIR] [--quick] [--resume]``: the seed paper's tables and figures.

Runs every piece on the shipped cases (Table 1, Figs. 3-10, the flutter speeds of the four
approaches, post-flutter limit cycles), writes figures (PNG, SVG), tables (CSV), the main results
as result files (NAME.nc, for flexwing plot) and one self-contained report.html into DIR, and
prints where the report is.  The full run takes about two minutes on an idle 2-core machine,
half of it in the post-flutter limit cycles (their branch by continuation, checked by time
marching); --quick about 40 seconds.  Progress goes to
stderr (a line per piece, with the time taken and an estimate of the time left) and to
DIR/flexwing.log.
"""

from __future__ import annotations

import sys
import time

from flexwing.commands._common import check_out_dir
from flexwing.commands._progress import LOG_NAME, Progress, duration_text

DEFAULT_OUT = "flexwing-reproduce"


def register(sub) -> None:
    p = sub.add_parser("reproduce", help="reproduce the seed paper's tables and figures (report.html)",
                       description=__doc__.split("\n\n", 1)[1])
    p.add_argument("--out", default=DEFAULT_OUT, metavar="DIR", help=f"output folder (default ./{DEFAULT_OUT})")
    p.add_argument("--quick", action="store_true", help="coarse grids and meshes (about twenty seconds)")
    p.add_argument("--resume", action="store_true", help="keep the pieces already made in DIR with the same settings")
    p.add_argument("--quiet", action="store_true", help="no progress display (the log file is still written)")
    p.set_defaults(func=run_reproduce)


class Display:
    """Progress of a reproduction: a rich bar on a terminal; otherwise a line when each piece
    starts and ends and, inside a long piece, at most one every ``interval`` s, each with the
    time taken and an estimate of the time left (from the pieces' typical times, scaled by how
    fast this run has gone so far)."""

    def __init__(self, progress: Progress, *, quick: bool, clock=time.monotonic):
        from flexwing.studies.reproduce.settings import TYPICAL_S

        self.p = progress
        self.typical = TYPICAL_S[bool(quick)]
        self.clock = clock
        self.t0 = clock()
        self.piece_t0 = self.t0
        self.last = self.t0
        self.done_typical = 0.0  # typical seconds of the pieces computed so far
        self.done_actual = 0.0
        self.remaining: list[str] = []
        self.bar = self.task = None

    def __enter__(self):
        if self.p.terminal:
            from rich.progress import BarColumn, MofNCompleteColumn, Progress as Bar, TextColumn, TimeElapsedColumn

            self.bar = Bar(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                           console=self.p._console_of(), transient=True)
            self.bar.__enter__()
        return self

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.__exit__(*exc)
        return False

    #: seconds of typical work assumed run at the typical pace before any is done: the pace is
    #: then learnt from this run without a few short pieces swinging the estimate
    PRIOR_S = 20.0

    def pace(self) -> float:
        """This run's time over the typical time, so far (1 at the start), within [0.25, 4]."""
        ratio = (self.done_actual + self.PRIOR_S) / (self.done_typical + self.PRIOR_S)
        return min(max(ratio, 0.25), 4.0)

    def left(self) -> float:
        """Seconds left, estimated."""
        return self.pace() * sum(self.typical.get(n, 1.0) for n in self.remaining)

    def __call__(self, ev) -> None:
        from flexwing.studies.reproduce import PIECE_NAMES

        now = self.clock()
        if not self.remaining and ev.index == 1:
            self.remaining = [n for n in PIECE_NAMES]
        if self.bar is not None and self.task is None:
            self.task = self.bar.add_task("reproduce", total=ev.total)
        head = f"[{ev.index}/{ev.total}] {ev.title}"
        if ev.status == "start":
            self.piece_t0 = self.last = now
            typical = self.typical.get(ev.name, 0.0)
            if self.bar is not None:
                self.bar.update(self.task, description=ev.title)
            self.p.say(f"{head}: started" + (f" (typically {duration_text(typical)})" if typical >= 10 else ""),
                       to_stream=self.bar is None)
            return
        if ev.status == "update":
            if self.bar is not None:
                self.bar.update(self.task, description=f"{ev.title} ({ev.message})")
            if now - self.last >= self.p.interval:
                self.last = now
                self.p.say(f"{head}: {ev.message}, {duration_text(now - self.piece_t0)} so far, about "
                           f"{duration_text(self._left_in_piece(ev.name, now))} left in it", to_stream=self.bar is None)
            return
        if ev.name in self.remaining:
            self.remaining.remove(ev.name)
        if ev.status != "skipped":
            self.done_typical += self.typical.get(ev.name, 1.0)
            self.done_actual += ev.elapsed_s
        line = f"{head}: {ev.status}"
        if ev.status != "skipped":
            line += f" ({duration_text(ev.elapsed_s)})"
        if ev.message:
            line += f" — {ev.message}"
        if self.remaining:
            line += f"; {duration_text(now - self.t0)} in all"
            if self.left() >= 1.0:
                line += f", about {duration_text(self.left())} left"
        if self.bar is not None:
            self.bar.advance(self.task)
        self.p.say(line)

    def _left_in_piece(self, name: str, now: float) -> float:
        return max(0.0, self.pace() * self.typical.get(name, 0.0) - (now - self.piece_t0))


def run_reproduce(args) -> int:
    from flexwing.studies.reproduce import reproduce

    out = check_out_dir(args.out)
    progress = Progress("reproduce", enabled=not args.quiet, log=out / LOG_NAME)
    _compile_first(progress)
    with Display(progress, quick=args.quick) as display:
        rep = reproduce(out, quick=args.quick, resume=args.resume, progress=display)
    print(f"report: {rep.html.resolve()}")
    print(f"  {len(rep.files)} files in {rep.out_dir.resolve()}, {rep.run_time_s:.1f} s"
          + (" (quick settings)" if rep.quick else ""))
    for name in rep.failed:
        print(f"  FAILED: {rep.pieces[name]['title']}: {rep.pieces[name].get('message', '')}", file=sys.stderr)
    return 0 if rep.ok else 3


def _compile_first(progress: Progress) -> None:
    """The first run after installing: the kernels compiled into numba's cache before the pieces."""
    from flexwing import compiled

    if compiled.mode() != "auto" or compiled.warm():
        return
    t0 = time.monotonic()
    progress.say("compiling the kernels into numba's cache, once after installing (about 1 min)")
    if compiled.compile_now():
        progress.say(f"kernels compiled in {duration_text(time.monotonic() - t0)}")
