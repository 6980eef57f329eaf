"""Atomic output and JSON conventions.

Every file gncbench writes goes through :func:`atomic_write` or :func:`atomic_path`: the
content is written to a temporary file in the destination folder, flushed, ``fsync``-ed and
renamed over the target, so a crash never leaves a half-written file. The file gets the mode a
plain ``open(target, "w")`` would give it, ``0o666 & ~umask`` (``tempfile.mkstemp`` creates
``0o600``), so figures, results and exported files are as readable as the user's umask says.
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import math
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from .errors import InputError

__all__ = [
    "FILE_MODE",
    "FOLDER_MODE",
    "UMASK",
    "atomic_path",
    "atomic_write",
    "check_output_dir",
    "check_output_file",
    "dumps_json",
    "ensure_writable_dir",
    "to_jsonable",
    "write_json",
]


def _read_umask() -> int:
    """The process umask, read without changing it.

    Linux reports it in ``/proc/self/status`` (``Umask:\t0022``). Elsewhere the only way is to
    set and restore it, done once here at import, before any thread of gncbench exists.
    """
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8) & 0o777
    except (OSError, ValueError, IndexError):
        pass
    old = os.umask(0o022)
    os.umask(old)
    return old & 0o777


UMASK: int = _read_umask()
"""The umask of the process when gncbench was imported."""
FILE_MODE: int = 0o666 & ~UMASK
"""Mode of every file gncbench writes (what ``open(path, "w")`` gives)."""
FOLDER_MODE: int = 0o777 & ~UMASK
"""Mode of the folders gncbench creates with ``tempfile.mkdtemp`` (which gives ``0o700``)."""


@contextlib.contextmanager
def atomic_path(target: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path beside ``target``; on success rename it over ``target``.

    Use it for writers that want a file name (``savefig``, ``scipy.io.savemat``). On an
    exception the temporary file is removed and ``target`` is left untouched.

    Parameters
    ----------
    target : str or path-like
        File to create or replace.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> with atomic_path(d / "a.txt") as tmp:
    ...     _ = tmp.write_text("hello")
    >>> (d / "a.txt").read_text()
    'hello'
    """
    target = Path(target)
    fd, name = tempfile.mkstemp(
        prefix=f".{target.name}.", suffix=".tmp" + target.suffix, dir=target.parent
    )
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        with open(tmp, "rb+") as fh:
            os.fchmod(fh.fileno(), FILE_MODE)
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        raise


def atomic_write(target: str | os.PathLike[str], data: str | bytes) -> Path:
    """Write ``data`` (text as UTF-8, or bytes) to ``target`` atomically; return the path.

    Parameters
    ----------
    target : str or path-like
        File to create or replace.
    data : str or bytes
        Content (text is written as UTF-8).
    """
    payload = data.encode("utf-8") if isinstance(data, str) else data
    with atomic_path(target) as tmp:
        tmp.write_bytes(payload)
    return Path(target)


def to_jsonable(obj: Any) -> Any:
    """Convert numpy scalars/arrays, dataclasses, paths and non-finite floats for JSON.

    Non-finite floats become ``None`` (JSON has no NaN or infinity).

    Parameters
    ----------
    obj : object
        Value to convert (nested containers are converted recursively).
    """
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: to_jsonable(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, np.bool_ | bool):
        return bool(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.floating | float):
        x = float(obj)
        return x if math.isfinite(x) else None
    if isinstance(obj, complex | np.complexfloating):
        return {"re": to_jsonable(obj.real), "im": to_jsonable(obj.imag)}
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    return obj


def dumps_json(obj: Any, *, indent: int | None = 2) -> str:
    """Serialise ``obj`` with :func:`to_jsonable`; strict JSON (no NaN).

    Parameters
    ----------
    obj : object
        Value to serialise (through :func:`to_jsonable`).
    indent : int or None
        Indentation [spaces]; None writes one line.
    """
    return json.dumps(to_jsonable(obj), indent=indent, allow_nan=False) + "\n"


def write_json(target: str | os.PathLike[str], obj: Any) -> Path:
    """Write ``obj`` as strict JSON to ``target`` atomically.

    Parameters
    ----------
    target : str or path-like
        File to create or replace.
    obj : object
        Value to write (through :func:`to_jsonable`).
    """
    return atomic_write(target, dumps_json(obj))


def _nonempty(path: str | os.PathLike[str], parameter: str, what: str) -> Path:
    if not os.fspath(path).strip():  # Path("") is ".": it would write into the current folder
        raise InputError(parameter, os.fspath(path), f"{what} (not empty)")
    return Path(path)


def _check_creatable(p: Path, parameter: str, what: str) -> None:
    """``p`` does not exist: its nearest existing ancestor must be a writable folder."""
    ancestor = p.parent
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise InputError(parameter, os.fspath(p), what,
                         f"cannot be created: {os.fspath(ancestor)} is not a folder")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise InputError(parameter, os.fspath(p), what, f"{os.fspath(ancestor)} is not writable")


def check_output_dir(
    path: str | os.PathLike[str], names: tuple[str, ...] = (), parameter: str = "--out"
) -> Path:
    """Check, before any work, that ``path`` is (or can be created as) a writable folder in
    which the files ``names`` can be written; create nothing, raise InputError if not.

    Running as root, permission bits do not stop a write: what is checked then is that the
    folder or its nearest existing ancestor is a folder (not a file) and no target is a folder.

    Parameters
    ----------
    path : str or path-like
        The output folder.
    names : tuple of str
        File names that will be written in it.
    parameter : str
        Option name used in the error message.
    """
    p = _nonempty(path, parameter, "a folder path")
    what = "a writable folder"
    if not p.exists():
        _check_creatable(p, parameter, what)
        return p
    if not p.is_dir():
        raise InputError(parameter, os.fspath(p), what, "it is a file")
    if not os.access(p, os.W_OK | os.X_OK):
        raise InputError(parameter, os.fspath(p), what, "it is not writable")
    for name in names:
        if (p / name).is_dir():
            raise InputError(parameter, os.fspath(p), f"a folder where {name} can be written",
                             f"{os.fspath(p / name)} is a folder")
    return p


def check_output_file(path: str | os.PathLike[str], parameter: str) -> Path:
    """Check, before any work, that the file ``path`` can be written (atomically) in an
    existing writable folder; create nothing, raise InputError if not.

    Parameters
    ----------
    path : str or path-like
        The output file.
    parameter : str
        Option name used in the error message.
    """
    p = _nonempty(path, parameter, "a file path")
    what = "a file in an existing writable folder"
    if p.is_dir() or os.fspath(path).endswith(os.sep):
        raise InputError(parameter, os.fspath(path), what, "it is a folder")
    folder = p.parent
    if not folder.is_dir():
        raise InputError(parameter, os.fspath(path), what,
                         f"{os.fspath(folder)} is not an existing folder")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise InputError(parameter, os.fspath(path), what, f"{os.fspath(folder)} is not writable")
    return p


def ensure_writable_dir(path: str | os.PathLike[str], parameter: str = "--out") -> Path:
    """Create ``path`` if needed and check it is a writable folder, else raise InputError.

    An empty path is refused (it would mean the current folder).

    Parameters
    ----------
    path : str or path-like
        Folder to create or check.
    parameter : str
        Option name used in the error message.
    """
    p = _nonempty(path, parameter, "a folder path")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        allowed = "a folder that can be created"
        raise InputError(parameter, os.fspath(p), allowed, str(exc)) from None
    if not p.is_dir() or not os.access(p, os.W_OK | os.X_OK):
        raise InputError(parameter, os.fspath(p), "a writable folder")
    return p
