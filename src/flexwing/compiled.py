"""Whether the compiled kernels are used, and the decorator that compiles them.

The residual's hot kernels (beam element kinematics and internal forces, nodal inertia, strip
kinematics, the strip models and their polars, the loads on the nodes) exist twice: as the
numpy code of :mod:`flexwing.structure.beam`, :mod:`flexwing.aero.strips` and
:mod:`flexwing.aero.models` (the reference implementation, vectorised over elements and strips),
and as loops over elements and strips compiled by numba (:mod:`flexwing.structure.kernels`,
:mod:`flexwing.aero.kernels`), which compute the same formulas in the same order for real and
complex (complex-step) arguments.  The tests run both and compare them to round-off.  A result
file records which computed it (:func:`provenance`, the ``kernels`` attribute); through whole
analyses the two differ by what a change of the last bit of an input makes (README, Benchmarks).

``FLEXWING_KERNELS`` chooses: ``numba`` (compiled, compiling on first use if need be), ``numpy``
(the reference) or ``auto`` (the default): compiled when numba is installed and its compiled code
is in the cache, else the numpy reference for this process while a background process at low
priority compiles the kernels once into the cache (about 1 min of one core), so that the first
run after an install is no slower than the numpy code and the later ones are fast.
:func:`use_compiled` switches in a running process (tests, benchmarks).  numba is imported only
when a kernel is first needed, so ``import flexwing`` stays light; loading numba and the cached
code costs about 1 s, which is why the command line's one-shot commands (a single static solve,
modes, checks) run the numpy code unless ``FLEXWING_KERNELS=numba``.
"""

from __future__ import annotations

import contextlib
import os

_enabled: bool | None = None  # None: not decided yet (read FLEXWING_KERNELS on first use)
_modules: dict[str, object] = {}
_used: set[bool] = set()  # the kinds of kernels (True: compiled) this process has computed with


DECIDED = "FLEXWING_KERNELS_DECIDED"  # the auto choice of a parent process, inherited by its children
KERNEL_MODULES = ("structure/kernels.py", "aero/kernels.py", "system/kernels.py", "solvers/modified_newton.py",
                  "solvers/kernels.py")


def mode() -> str:
    """``numba``, ``numpy`` or ``auto``, from ``FLEXWING_KERNELS``."""
    m = os.environ.get("FLEXWING_KERNELS", "").strip().lower()
    if m in ("numpy", "0", "off", "reference"):
        return "numpy"
    if m in ("numba", "1", "on", "compiled"):
        return "numba"
    if m in ("", "auto"):
        return "auto"
    from flexwing.errors import InputError

    raise InputError("FLEXWING_KERNELS", f"unknown value {os.environ['FLEXWING_KERNELS']!r}",
                     value=os.environ["FLEXWING_KERNELS"], hint="numba, numpy or auto (the default)")


def _default() -> bool:
    m = mode()
    if m == "numpy":
        return False
    import importlib.util

    if importlib.util.find_spec("numba") is None:
        return False
    inherited = os.environ.get(DECIDED)
    if m == "auto" and inherited in ("numba", "numpy"):
        return inherited == "numba"
    if m == "numba" or warm():
        return True
    start_warm_up()
    return False


def _marker():
    """The file that says the kernels of these sources are compiled in the cache."""
    import hashlib
    import sys
    from pathlib import Path

    here = Path(__file__).resolve().parent
    key = hashlib.sha1(sys.version.encode())
    for name in KERNEL_MODULES:
        st = (here / name).stat()
        key.update(f"{name}:{st.st_size}:{st.st_mtime_ns}".encode())
    folder = os.environ.get("NUMBA_CACHE_DIR") or str(here / "__pycache__")
    if not os.access(folder if os.path.isdir(folder) else os.path.dirname(folder), os.W_OK):
        folder = os.path.join(os.path.expanduser("~"), ".cache", "flexwing")
    return Path(folder) / f"flexwing-kernels-{key.hexdigest()[:16]}.ok"


def warm() -> bool:
    """True if the compiled code of the kernels is in the cache (a warm-up has completed)."""
    try:
        return _marker().is_file()
    except OSError:
        return False


#: the module whose run compiles every kernel into the cache (it drives the analyses, so it lives
#: above them; this module only starts it, in a process of its own)
WARM_UP_MODULE = "flexwing.analysis.warm_up"


def start_warm_up() -> bool:
    """Start, once, a background process at low priority that compiles the kernels into the cache."""
    import subprocess
    import sys
    import time

    if os.environ.get("FLEXWING_NO_WARM_UP"):
        return False
    try:
        marker = _marker()
        marker.parent.mkdir(parents=True, exist_ok=True)
        lock = marker.with_suffix(".lock")
        if lock.exists() and time.time() - lock.stat().st_mtime < 600:
            return False  # another process is compiling
        lock.write_text(str(os.getpid()))
        env = {**os.environ, "FLEXWING_KERNELS": "numba", "FLEXWING_NO_WARM_UP": "1"}
        subprocess.Popen([sys.executable, "-m", WARM_UP_MODULE, "--background"], env=env,
                         stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                         start_new_session=True)
        return True
    except OSError:
        return False


def compile_now() -> bool:
    """Under ``auto``, before a long job: if numba is there, its cache is cold and this process has
    not decided yet, compile the kernels here and now (blocking, about 1 min once after installing)
    so that the job runs the compiled code rather than the numpy reference beside a background
    compilation (in a process of its own, waited for). True if it ran the compilation."""
    import importlib.util

    if (_enabled is not None or mode() != "auto" or os.environ.get(DECIDED) or os.environ.get("FLEXWING_NO_WARM_UP")
            or importlib.util.find_spec("numba") is None or warm()):
        return False
    _run_warm_up()
    return True


def _run_warm_up() -> None:
    """Run the warm-up module in a process of its own and wait for it."""
    import subprocess
    import sys

    env = {**os.environ, "FLEXWING_KERNELS": "numba", "FLEXWING_NO_WARM_UP": "1"}
    subprocess.run([sys.executable, "-m", WARM_UP_MODULE], env=env, stdin=subprocess.DEVNULL, check=False)


def enabled() -> bool:
    """True if the compiled kernels are in use.

    The first call decides (see the module docstring) and, under ``auto``, writes the decision to
    ``FLEXWING_KERNELS_DECIDED`` so that the processes this one starts (the workers of a sweep)
    compute with the same code, to the last bit."""
    global _enabled
    if _enabled is None:
        _enabled = _default()
        if mode() == "auto":
            os.environ[DECIDED] = "numba" if _enabled else "numpy"
    return _enabled


def in_use() -> bool:
    """Whether the compiled kernels are in use now (as :func:`kernels` decides, without counting it
    as a use for :func:`provenance`)."""
    return _enabled if _enabled is not None else enabled()


def set_compiled(flag: bool | None) -> None:
    """Use the compiled kernels (True), the numpy reference (False), or the default (None)."""
    global _enabled
    _enabled = None if flag is None else bool(flag)


@contextlib.contextmanager
def use_compiled(flag: bool):
    """Context: the compiled kernels on (True) or off (False), the previous choice restored after."""
    global _enabled
    before = _enabled
    _enabled = bool(flag)
    try:
        yield
    finally:
        _enabled = before


def kernels(name: str):
    """The kernel module ``flexwing.<name>.kernels`` if the compiled kernels are in use, else None."""
    if not (_enabled if _enabled is not None else enabled()):
        _used.add(False)
        return None
    _used.add(True)
    mod = _modules.get(name)
    if mod is None:
        import importlib

        mod = _modules[name] = importlib.import_module(f"flexwing.{name}.kernels")
    return mod


def provenance() -> str:
    """Which kernels this process has computed with, for a result file's ``kernels`` attribute:
    ``numba X.Y.Z`` (compiled), ``numpy`` (the reference) or ``numpy and numba X.Y.Z`` (both, as
    in a process that switched); before any computation, the kernels it would use."""
    used = set(_used) or {enabled()}
    names = []
    if False in used:
        names.append("numpy")
    if True in used:
        try:
            from importlib.metadata import version

            names.append(f"numba {version('numba')}")
        except Exception:  # noqa: BLE001 - metadata missing: the name alone
            names.append("numba")
    return " and ".join(names)


def flat(a, batch: tuple, tail: tuple, dtype):
    """``a`` as a C-contiguous (B, *tail) array of ``dtype`` over the leading ``batch`` axes
    (broadcast where it has fewer), as the kernels take it; no copy when it already is one."""
    import numpy as np

    shape = batch + tail
    if a.shape == shape and a.dtype == dtype and a.flags.c_contiguous:
        return a.reshape((-1,) + tail)
    return np.ascontiguousarray(np.broadcast_to(a, shape), dtype=dtype).reshape((-1,) + tail)


def jit(fn=None, **options):
    """numba's ``njit`` with the project's settings: cached on disk, no fast-math (the same
    arithmetic as numpy, to round-off), numpy's error model (inf and nan, no exceptions)."""
    import numba

    settings = dict(cache=True, error_model="numpy", nogil=True)
    settings.update(options)
    if fn is None:
        return lambda f: numba.njit(**settings)(f)
    return numba.njit(**settings)(fn)


def lapack(name: str, signature):
    """numba's handle on scipy's LAPACK routine ``name`` (``scipy.linalg.cython_lapack``, the
    library scipy.linalg itself calls), linked by a symbol of its own so that the cached compiled
    code that calls it links to it again in the next process; ``signature`` is numba's type of the
    Fortran routine (every argument a pointer)."""
    import llvmlite.binding as llvm
    from numba import types
    from numba.extending import get_cython_function_address

    symbol = f"flexwing_lapack_{name}"
    llvm.add_symbol(symbol, get_cython_function_address("scipy.linalg.cython_lapack", name))
    return types.ExternalFunction(symbol, signature)
