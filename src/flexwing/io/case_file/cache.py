"""Validated case files remembered between processes.

Validating a case file builds the schema (pydantic models of :mod:`flexwing.io.schema`), which
costs a process about as much as the analysis of a small case.  A case file read again with the
same text, under the same name, from the same folder, by the same flexwing source, gives the same
case and the same warnings; this module keeps them (one pickle a file) and gives them back
without the schema being imported.

- Where: ``$FLEXWING_CACHE_DIR/cases``, else ``$XDG_CACHE_HOME/flexwing/cases``, else
  ``~/.cache/flexwing/cases``.  ``FLEXWING_CASE_CACHE=0`` turns the cache off.
- The key is a SHA-256 of the text, the name, the folder, the Python version and the size and
  modification time of every module of the package: any change to the code that validates makes
  a new entry.  An entry also records the files the case names (polar files: their size and
  modification time); if one has changed or gone, the file is validated again, with the message
  of a first reading.
- A cache that cannot be read or written (a read-only home, a damaged entry) is passed over in
  silence: the file is then validated as if there were no cache.  At most :data:`MAX_ENTRIES`
  are kept, the least recently written removed first.
- The entries are pickles, read back as they were written: the folder should be the user's own,
  as numba's cache of compiled code is.
"""

from __future__ import annotations

import hashlib
import os
import pickle
import sys
import tempfile
from pathlib import Path

#: entries kept before the oldest are removed
MAX_ENTRIES = 400
_FORMAT = 1  # of the pickled entry
_code = None  # this process's digest of the package's modules


def enabled() -> bool:
    return os.environ.get("FLEXWING_CASE_CACHE", "1").strip().lower() not in ("0", "off", "false", "no")


def folder() -> Path:
    root = os.environ.get("FLEXWING_CACHE_DIR")
    if root:
        return Path(root).expanduser() / "cases"
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg).expanduser() if xdg else Path.home() / ".cache"
    return base / "flexwing" / "cases"


def _code_digest() -> str:
    """Size and modification time of every module of the package (computed once a process)."""
    global _code
    if _code is None:
        h = hashlib.sha256(sys.version.encode())
        package = Path(__file__).resolve().parents[2]
        for root, dirs, files in os.walk(package):
            dirs[:] = sorted(d for d in dirs if d != "__pycache__")
            for f in sorted(files):
                if f.endswith((".py", ".toml", ".csv")):
                    st = os.stat(os.path.join(root, f))
                    h.update(f"{os.path.relpath(os.path.join(root, f), package)}:{st.st_size}:{st.st_mtime_ns};"
                             .encode())
        _code = h.hexdigest()
    return _code


def _key(text: str, name: str, base_dir: Path) -> str:
    h = hashlib.sha256()
    for part in (_code_digest(), name, str(base_dir), text):
        h.update(part.encode("utf-8", "surrogatepass"))
        h.update(b"\0")
    return h.hexdigest()


def _signature(path: str):
    try:
        st = os.stat(path)
    except OSError:
        return None
    return st.st_size, st.st_mtime_ns


def _named_files(case) -> list[str]:
    """The absolute paths of existing files among the case's strings (its polar files)."""
    from dataclasses import fields, is_dataclass

    out, todo = [], [case]
    while todo:
        v = todo.pop()
        if is_dataclass(v):
            todo.extend(getattr(v, f.name) for f in fields(v) if f.name != "source")
        elif isinstance(v, (tuple, list)):
            todo.extend(v)
        elif isinstance(v, str) and os.path.isabs(v) and os.path.isfile(v):
            out.append(v)
    return sorted(set(out))


def lookup(text: str, name: str, base_dir: Path):
    """(case, warnings) remembered for this reading, or None."""
    if not enabled():
        return None
    try:
        with open(folder() / f"{_key(text, name, base_dir)}.pickle", "rb") as fh:
            entry = pickle.load(fh)
        if entry.get("format") != _FORMAT:
            return None
        if any(_signature(p) != tuple(sig) for p, sig in entry["files"]):
            return None
        return entry["case"], list(entry["warnings"])
    except Exception:  # noqa: BLE001 - no entry, an unreadable or damaged one: validate again
        return None


def store(text: str, name: str, base_dir: Path, case, warnings) -> None:
    """Remember a validated reading (in silence if the cache cannot be written)."""
    if not enabled():
        return
    try:
        where = folder()
        where.mkdir(parents=True, exist_ok=True)
        files = [(p, _signature(p)) for p in _named_files(case)]
        entry = {"format": _FORMAT, "case": case, "warnings": list(warnings), "files": files}
        fd, tmp = tempfile.mkstemp(dir=where, suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as fh:
                pickle.dump(entry, fh, protocol=pickle.HIGHEST_PROTOCOL)
            os.replace(tmp, where / f"{_key(text, name, base_dir)}.pickle")
        except BaseException:
            try:
                os.unlink(tmp)
            except OSError:
                pass
            raise
        _trim(where)
    except Exception:  # noqa: BLE001 - a read-only or full disk: no cache, nothing else changes
        return


def _trim(where: Path) -> None:
    entries = list(where.glob("*.pickle"))
    if len(entries) <= MAX_ENTRIES:
        return
    entries.sort(key=lambda p: p.stat().st_mtime_ns)
    for p in entries[: len(entries) - MAX_ENTRIES + MAX_ENTRIES // 4]:
        try:
            p.unlink()
        except OSError:
            pass
