"""Command line: thin argparse subcommands, each calling one public function.

Subcommands live in :mod:`flexwing.commands`; each module there has
``register(subparsers)`` which adds its parser and sets ``func`` (returning an
exit code).  Exit codes: 0 success, 2 invalid input, 3 solver did not converge, 130 interrupted
(Ctrl-C: the final line says which files are complete and what was lost), 141 the reader of
the output went away.  The final line of an error or an interrupt is also the last line of the
command's log (``--out DIR``: ``DIR/flexwing.log``).
Warnings raised while a command runs are printed in its own format,
``flexwing COMMAND: warning: MESSAGE``, without a source path.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import warnings
from contextlib import contextmanager

COMMAND_MODULES = (
    "check",
    "structural",
    "aero",
    "aeroelastic",
    "aircraft",
    "transient",
    "gust",
    "reproduce",
    "sweep",
    "plotting",
)


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's own errors: exit 2 with the usage line, no traceback
        self.print_usage(sys.stderr)
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    from flexwing import __version__

    parser = _Parser(prog="flexwing", description="Nonlinear aeroelastic analysis of flexible wings.")
    parser.add_argument("--version", action="version", version=f"flexwing {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(f"flexwing.commands.{name}")
        except ModuleNotFoundError as exc:  # a command module not present in this build
            if exc.name == f"flexwing.commands.{name}":
                continue
            raise
        module.register(sub)
    return parser


@contextmanager
def command_warnings(command: str, stream=None):
    """Warnings as ``flexwing COMMAND: warning: MESSAGE`` lines on stderr while a command runs
    (numerical ones from numpy named so), each message once."""
    seen = set()

    def show(message, category, filename, lineno, file=None, line=None):
        text = str(message)
        if issubclass(category, RuntimeWarning) and "flexwing" not in str(filename):
            text = f"numerical: {text}"
        if text in seen:
            return
        seen.add(text)
        print(f"flexwing {command}: warning: {text}", file=stream if stream is not None else sys.stderr)

    with warnings.catch_warnings():
        warnings.showwarning = show
        yield


#: commands whose work (a single static solve, modes, a check, a polar, a section, a plot) takes
#: less than loading numba and the compiled kernels would (about 1 s): they run the numpy code
ONE_SHOT = ("check", "modes", "polar", "section", "plot")


def _kernels_for(args):
    """Context: the numpy kernels for a one-shot command, unless FLEXWING_KERNELS says otherwise."""
    import contextlib

    from flexwing import compiled

    one_shot = args.command in ONE_SHOT or (args.command == "static" and getattr(args, "speeds", None) is None)
    if compiled.mode() != "auto" or not one_shot:
        return contextlib.nullcontext()
    return compiled.use_compiled(False)


def main(argv: list[str] | None = None) -> int:
    """Run the command of ``argv`` (None: the program's own arguments, ``sys.argv[1:]``) and
    return its exit code.

    Its final status is said truthfully, on stderr and, for a command with a log
    (``--out DIR``: ``DIR/flexwing.log``), as the log's last line: an error with its exit code,
    or an interrupt (Ctrl-C, exit code 130) with where it came, which files are complete on disk
    and what was lost."""
    from flexwing.errors import FlexwingError
    from flexwing.threads import analysis_threads, pin_blas_threads

    try:  # before numpy loads: its BLAS starts with one thread (see blas_threads below)
        pin_blas_threads(1)
        analysis_threads()  # FLEXWING_THREADS read (and refused if it is not a count) before any work
        _check_environment()
    except FlexwingError as exc:
        print(f"flexwing: error: {exc}", file=sys.stderr)
        return exc.exit_code
    parser = build_parser()
    try:  # an argument that cannot be read (or out of its range): exit code 2, checked before any work
        args = parser.parse_args(argv)
    except SystemExit as exc:  # also --help and --version (0): the code is returned, as for a command
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    from flexwing.commands._progress import command_run

    with command_run(args.command, args) as run:
        code = _run(args, run)
    if argv is None:  # the program itself: it ends now
        _ignore_late_interrupts()
    return code


def _run(args, run) -> int:
    """The command, its final status said (on stderr and in its log); the exit code."""
    from flexwing.errors import FlexwingError
    from flexwing.numerics import blas_threads

    say = lambda text: print(f"flexwing {args.command}: {text}", file=sys.stderr)  # noqa: E731
    try:
        # the analyses work on small dense matrices: one BLAS thread is faster and deterministic
        with blas_threads(1), command_warnings(args.command), _kernels_for(args):
            run.code = int(args.func(args) or 0)
        run.log(f"finished (exit code {run.code})")
        return run.code
    except FlexwingError as exc:
        say(f"error: {exc}")
        run.code = exc.exit_code
        run.log(f"error: {exc} (exit code {run.code})")
        return run.code
    except KeyboardInterrupt:
        text = run.interrupted_text()
        say(text)
        run.code = 130
        run.log(f"{text} (exit code 130)")
        return 130
    except BrokenPipeError:  # the reader closed the pipe (``| head``): stop quietly, as a shell tool does
        import os

        try:  # nothing more can reach the reader; the interpreter's final flush must not fail either
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        except (OSError, ValueError):
            pass
        run.code = 141
        run.log("stopped: the reader of the output closed the pipe (exit code 141)")
        return 141
    except Exception as exc:  # a bug: its traceback follows on stderr, its name goes in the log
        run.log(f"failed: {type(exc).__name__}: {exc} (an error in flexwing; exit code 1)")
        raise


#: the switches of the environment the tool reads, and the values each takes
_SWITCHES = {"FLEXWING_CASE_CACHE": ("1", "0", "on", "off", "true", "false", "yes", "no")}


def _check_environment() -> None:
    """The environment's switches refused, before any work, when set to a value they do not take
    (as ``FLEXWING_THREADS`` is): ``FLEXWING_KERNELS`` and ``FLEXWING_CASE_CACHE``."""
    import os

    from flexwing import compiled
    from flexwing.errors import InputError

    compiled.mode()
    for name, allowed in _SWITCHES.items():
        value = os.environ.get(name)
        if value is not None and value.strip() and value.strip().lower() not in allowed:
            raise InputError(name, f"unknown value {value!r}", value=value, hint="one of " + ", ".join(allowed))


def _ignore_late_interrupts() -> None:
    """Once the command has returned (its files complete, its final line said) the program only
    exits; a Ctrl-C then has nothing to cut short, and would end the interpreter's exit without
    a word and with exit code 130.  It is ignored: the exit code stays the command's."""
    import signal

    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    except (ValueError, OSError):  # not the main thread: the caller's own handling stays
        pass
