"""Atomic output, checked targets and inputs, and JSON conventions.

Every file gncbench writes goes through :func:`atomic_write`, :func:`atomic_path` or
:func:`atomic_paths`: the content is written to a temporary file in the destination folder,
flushed, ``fsync``-ed and renamed over the target, so a crash never leaves a half-written file
(and a failed write names the target, not the temporary file). The file gets the mode a plain
``open(target, "w")`` would give it, ``0o666 & ~umask`` (``tempfile.mkstemp`` creates
``0o600``), so figures, results and exported files are as readable as the user's umask says.

Targets and inputs (one policy for every command, ``docs/cli.md``):

- :func:`check_output_target` checks an output file or folder before any work. An existing
  target that is a symbolic link, a FIFO, a device, a socket (or, for a file, a folder; for a
  folder, anything but a folder) is refused: gncbench never writes through a link and never
  replaces a special file. Links in the folders *above* the target are followed as usual.
  :func:`atomic_paths` refuses the same targets again when it writes.
- :func:`read_input_file` reads a text input: a regular file (links to one are followed) of
  at most a stated size, UTF-8 without NUL bytes (a byte-order mark is dropped). A FIFO or a
  device is refused without being opened for a blocking read.
"""

from __future__ import annotations

import contextlib
import dataclasses
import errno
import json
import math
import os
import signal
import stat
import tempfile
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .errors import InputError

__all__ = [
    "FILE_MODE",
    "FOLDER_MODE",
    "UMASK",
    "atomic_path",
    "atomic_paths",
    "atomic_write",
    "check_creatable",
    "check_output_dir",
    "check_output_file",
    "check_output_target",
    "created_dir",
    "describe_file",
    "dumps_json",
    "ensure_writable_dir",
    "read_input_file",
    "read_input_stream",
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


def describe_file(mode: int) -> str:
    """What kind of file a ``st_mode`` is, for messages ("a FIFO", "a symbolic link", ...).

    Parameters
    ----------
    mode : int
        ``st_mode`` of an ``os.lstat`` (or ``os.stat``) result.

    Returns
    -------
    str
        The kind, with its article: ``"a symbolic link"``, ``"a folder"``, ``"a file"``,
        ``"a FIFO"``, ``"a character device"``, ``"a block device"``, ``"a socket"`` or
        ``"a special file"``.
    """
    for test, what in ((stat.S_ISLNK, "a symbolic link"), (stat.S_ISDIR, "a folder"),
                       (stat.S_ISREG, "a file"), (stat.S_ISFIFO, "a FIFO"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return what
    return "a special file"  # pragma: no cover - no other kind on POSIX


def _lstat(path: str | os.PathLike[str]) -> os.stat_result | None:
    try:
        return os.lstat(path)
    except FileNotFoundError:
        return None
    except NotADirectoryError:  # a file where a folder of the path should be
        return None


def _refuse_special_target(target: Path) -> None:
    """Raise InputError unless ``target`` is missing or a regular file (not a link)."""
    st = _lstat(target)
    if st is not None and not stat.S_ISREG(st.st_mode):
        raise InputError("path", os.fspath(target), "a regular file or a new file name",
                         f"it is {describe_file(st.st_mode)}; gncbench replaces only regular "
                         "files")


def _name_target(exc: OSError, target: Path, tmp: Path | None) -> OSError:
    """``exc`` naming ``target`` when it names the temporary file or no file at all."""
    if exc.filename is None or (tmp is not None and os.fspath(exc.filename) == os.fspath(tmp)):
        new = OSError(exc.errno, exc.strerror or str(exc), os.fspath(target))
        return new
    return exc


@contextlib.contextmanager
def _signals_held() -> Iterator[None]:
    """Hold SIGINT and SIGTERM (delivered at the end) while a few renames run, so that a set
    of files is replaced together or not at all. The mask is restored as it was."""
    mask = getattr(signal, "pthread_sigmask", None)
    if mask is None:  # pragma: no cover - not POSIX
        yield
        return
    old = mask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
    try:
        yield
    finally:
        mask(signal.SIG_SETMASK, old)


@contextlib.contextmanager
def atomic_paths(targets: Sequence[str | os.PathLike[str]]) -> Iterator[list[Path]]:
    """Yield temporary paths beside ``targets``; on success rename them over the targets.

    The files are written (by the caller, into the yielded paths) and ``fsync``-ed first; the
    renames come last, one after the other with SIGINT/SIGTERM held, so an interruption leaves
    either every target as it was or every target new. On an exception the temporary files
    are removed and no target is touched. An existing target that is not a regular file (a
    link, a FIFO, a device, a folder) is refused with InputError before anything is created.

    Parameters
    ----------
    targets : sequence of str or path-like
        Files to create or replace.

    Yields
    ------
    list of Path
        The temporary files to write, one per target in the same order, each in its
        target's folder.
    """
    paths = [Path(t) for t in targets]
    for target in paths:
        _refuse_special_target(target)
    tmps: list[Path] = []
    try:
        for target in paths:
            try:
                fd, name = tempfile.mkstemp(prefix=f".{target.name}.",
                                            suffix=".tmp" + target.suffix, dir=target.parent)
            except OSError as exc:
                raise _name_target(exc, target, None) from exc
            os.close(fd)
            tmps.append(Path(name))
        try:
            yield tmps
        except OSError as exc:
            failed = next((t for t, tmp in zip(paths, tmps, strict=True)
                           if exc.filename is not None
                           and os.fspath(exc.filename) == os.fspath(tmp)), paths[0])
            raise _name_target(exc, failed, tmps[paths.index(failed)]) from exc
        for target, tmp in zip(paths, tmps, strict=True):
            try:
                with open(tmp, "rb+") as fh:
                    os.fchmod(fh.fileno(), FILE_MODE)
                    os.fsync(fh.fileno())
            except OSError as exc:
                raise _name_target(exc, target, tmp) from exc
        for target in paths:  # checked again: the target may have changed during the work
            _refuse_special_target(target)
        with _signals_held():
            for target, tmp in zip(paths, tmps, strict=True):
                try:
                    os.replace(tmp, target)
                except OSError as exc:
                    raise _name_target(exc, target, tmp) from exc
    except BaseException:
        for tmp in tmps:
            with contextlib.suppress(FileNotFoundError):
                tmp.unlink()
        raise


@contextlib.contextmanager
def atomic_path(target: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path beside ``target``; on success rename it over ``target``.

    Use it for writers that want a file name (``savefig``, ``scipy.io.savemat``). On an
    exception the temporary file is removed and ``target`` is left untouched; see
    :func:`atomic_paths` (an existing target that is not a regular file is refused).

    Parameters
    ----------
    target : str or path-like
        File to create or replace.

    Yields
    ------
    Path
        The temporary file to write, in the folder of ``target``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> with atomic_path(d / "a.txt") as tmp:
    ...     _ = tmp.write_text("hello")
    >>> (d / "a.txt").read_text()
    'hello'
    """
    with atomic_paths([target]) as (tmp,):
        yield tmp


def atomic_write(target: str | os.PathLike[str], data: str | bytes) -> Path:
    """Write ``data`` (text as UTF-8, or bytes) to ``target`` atomically; return the path.

    Parameters
    ----------
    target : str or path-like
        File to create or replace.
    data : str or bytes
        Content (text is written as UTF-8).

    Returns
    -------
    Path
        ``target``.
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

    Returns
    -------
    object
        ``obj`` made of dicts (string keys), lists, str, int, float, bool and None: numpy
        arrays become nested lists, dataclasses dicts of their fields, complex numbers
        ``{"re": ..., "im": ...}``, paths strings, NaN and infinities None; anything else is
        returned unchanged.
    """
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: to_jsonable(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        if obj.dtype.kind in "biu" or (obj.dtype.kind == "f" and np.isfinite(obj).all()):
            return obj.tolist()  # already Python bools, ints and finite floats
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

    Returns
    -------
    str
        The JSON text, ending in a newline.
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

    Returns
    -------
    Path
        ``target``.
    """
    return atomic_write(target, dumps_json(obj))


def _nonempty(path: str | os.PathLike[str], parameter: str, what: str) -> Path:
    if not os.fspath(path).strip():  # Path("") is ".": it would write into the current folder
        raise InputError(parameter, os.fspath(path), f"{what} (not empty)")
    return Path(path)


def _why_not(path: Path, *, folder: bool) -> str:
    """``PATH: <the system's reason>`` (errno text) why ``path``, a folder to write into or a
    file to replace, cannot be written."""
    if _lstat(path) is None:
        why = os.strerror(errno.ENOENT)
    elif folder and not path.is_dir():
        why = os.strerror(errno.ENOTDIR)
    else:
        try:
            read_only = bool(os.statvfs(path).f_flag & os.ST_RDONLY)
        except OSError:
            read_only = False
        why = os.strerror(errno.EROFS if read_only else errno.EACCES)
    return f"{os.fspath(path)}: {why}"


def check_creatable(p: Path, parameter: str, what: str) -> None:
    """Check that the missing path ``p`` can be created: its nearest existing ancestor must be a
    writable folder (the one definition of this check in gncbench).

    Parameters
    ----------
    p : Path
        A path that does not exist.
    parameter : str
        Option name used in the error message.
    what : str
        What the option allows, for the error message.

    Raises
    ------
    InputError
        If the nearest existing ancestor is not a folder or not writable.
    """
    ancestor = p.parent
    while _lstat(ancestor) is None and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise InputError(parameter, os.fspath(p), what,
                         f"cannot be created: {os.fspath(ancestor)} is not a folder")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise InputError(parameter, os.fspath(p), what,
                         f"not writable: {_why_not(ancestor, folder=True)}")


def check_output_target(
    path: str | os.PathLike[str], parameter: str, kind: str = "file"
) -> Path:
    """Check, before any work, that an output file or folder can be written; create nothing.

    Refused with InputError naming ``parameter``: an empty path; an existing target that is a
    symbolic link, a FIFO, a device or a socket; for ``kind="file"`` a folder, or a file whose
    folder does not exist or is not writable; for ``kind="dir"`` an existing non-folder, or a
    missing folder whose nearest existing ancestor is not a writable folder.

    Running as root, permission bits do not stop a write: what is checked then is the kind of
    each file.

    Parameters
    ----------
    path : str or path-like
        The output file or folder.
    parameter : str
        Option name (or environment variable) used in the error message.
    kind : {"file", "dir"}
        Whether ``path`` is a file or a folder.

    Returns
    -------
    Path
        ``path``.
    """
    if kind not in ("file", "dir"):
        raise InputError("kind", kind, "'file' or 'dir'")
    what = "a file in an existing writable folder" if kind == "file" else "a writable folder"
    p = _nonempty(path, parameter, "a file path" if kind == "file" else "a folder path")
    text = os.fspath(path)
    st = _lstat(p)
    if st is not None:
        if stat.S_ISLNK(st.st_mode):
            raise InputError(parameter, text, what, "it is a symbolic link (gncbench does not "
                             "write through links: give the real path)")
        if kind == "file" and not stat.S_ISREG(st.st_mode):
            raise InputError(parameter, text, what, f"it is {describe_file(st.st_mode)}")
        if kind == "dir" and not stat.S_ISDIR(st.st_mode):
            raise InputError(parameter, text, what, f"it is {describe_file(st.st_mode)}")
    if kind == "dir":
        if st is None:
            check_creatable(p, parameter, what)
        elif not os.access(p, os.W_OK | os.X_OK):
            raise InputError(parameter, text, what, f"not writable: {_why_not(p, folder=True)}")
        return p
    if text.endswith(os.sep):
        raise InputError(parameter, text, what, "it is a folder")
    folder = p.parent
    if not folder.is_dir():
        raise InputError(parameter, text, what,
                         f"not an existing folder: {_why_not(folder, folder=True)}")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise InputError(parameter, text, what, f"not writable: {_why_not(folder, folder=True)}")
    if st is not None and not os.access(p, os.W_OK):
        raise InputError(parameter, text, what, f"not writable: {_why_not(p, folder=False)}")
    return p


def check_output_dir(
    path: str | os.PathLike[str], names: tuple[str, ...] = (), parameter: str = "--out"
) -> Path:
    """Check, before any work, that ``path`` is (or can be created as) a writable folder in
    which the files ``names`` can be written; create nothing, raise InputError if not.

    See :func:`check_output_target`; each of ``names`` that exists must be a regular file (not
    a link, a folder or a special file).

    Parameters
    ----------
    path : str or path-like
        The output folder.
    names : tuple of str
        File names that will be written in it.
    parameter : str
        Option name used in the error message.

    Returns
    -------
    Path
        The folder (as given, not resolved).
    """
    p = check_output_target(path, parameter, "dir")
    for name in names:
        st = _lstat(p / name)
        if st is not None and not stat.S_ISREG(st.st_mode):
            raise InputError(parameter, os.fspath(p), f"a folder where {name} can be written",
                             f"{os.fspath(p / name)} is {describe_file(st.st_mode)}")
    return p


def check_output_file(path: str | os.PathLike[str], parameter: str) -> Path:
    """Check, before any work, that the file ``path`` can be written (atomically) in an
    existing writable folder; create nothing, raise InputError if not.

    See :func:`check_output_target` (``kind="file"``).

    Parameters
    ----------
    path : str or path-like
        The output file.
    parameter : str
        Option name used in the error message.

    Returns
    -------
    Path
        The file (as given, not resolved).
    """
    return check_output_target(path, parameter, "file")


def ensure_writable_dir(path: str | os.PathLike[str], parameter: str = "--out") -> Path:
    """Create ``path`` if needed and check it is a writable folder, else raise InputError.

    An empty path, and an existing link or non-folder, are refused
    (:func:`check_output_target`).

    Parameters
    ----------
    path : str or path-like
        Folder to create or check.
    parameter : str
        Option name used in the error message.

    Returns
    -------
    Path
        The folder, created if it was missing.
    """
    p = check_output_target(path, parameter, "dir")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        allowed = "a folder that can be created"
        raise InputError(parameter, os.fspath(p), allowed, str(exc)) from None
    if not p.is_dir() or not os.access(p, os.W_OK | os.X_OK):
        raise InputError(parameter, os.fspath(p), "a writable folder")
    return p


@contextlib.contextmanager
def created_dir(path: str | os.PathLike[str], parameter: str = "--out") -> Iterator[Path]:
    """Create the output folder ``path`` (as :func:`ensure_writable_dir`) for the body; if
    the body fails, remove the folders this call created, when they are still empty.

    A failed write (a full disk) thus leaves no empty folder behind; a folder that existed,
    or that holds a file, is left as it is.

    Parameters
    ----------
    path : str or path-like
        Folder to create or check.
    parameter : str
        Option name used in the error message.

    Yields
    ------
    Path
        The folder, created and writable.
    """
    p = check_output_target(path, parameter, "dir")
    missing: list[Path] = []
    q = p
    while _lstat(q) is None and q != q.parent:
        missing.append(q)
        q = q.parent
    out = ensure_writable_dir(p, parameter)
    try:
        yield out
    except BaseException:
        for folder in missing:  # deepest first
            try:
                os.rmdir(folder)
            except OSError:
                break
        raise


# -- inputs ------------------------------------------------------------------------------------


def _decode_text(data: bytes, parameter: str, name: str, what: str) -> str:
    nul = data.find(b"\x00")
    if nul >= 0:
        raise InputError(parameter, name, what, f"binary content (a NUL byte at offset {nul})")
    try:
        text = data.decode("utf-8-sig")  # a byte-order mark (Excel, Notepad) is dropped
    except UnicodeDecodeError as exc:
        raise InputError(parameter, name, what, f"not UTF-8 text (byte 0x{data[exc.start]:02x} "
                         f"at offset {exc.start})") from None
    return text


def read_input_file(
    path: str | os.PathLike[str], parameter: str, max_bytes: int,
    what: str = "a UTF-8 text file",
) -> str:
    """Read a text input file, refusing what is not one; raise InputError naming ``parameter``.

    Refused: a missing or unreadable file; anything but a regular file (a FIFO, a device, a
    socket, a folder: checked with ``os.stat`` before opening, and the file is opened
    non-blocking, so it never waits on a writer); a file of more than ``max_bytes`` bytes;
    content with a NUL byte or that is not UTF-8. A symbolic link to a regular file is read.

    Parameters
    ----------
    path : str or path-like
        The file.
    parameter : str
        Option name (or argument name) used in the error message.
    max_bytes : int
        Largest accepted size [bytes].
    what : str
        What the file should be, for the message.

    Returns
    -------
    str
        The text (without a byte-order mark).
    """
    name = os.fspath(path)
    if not name.strip():
        raise InputError(parameter, name, f"{what} (not empty)")
    try:
        st = os.stat(name)
    except OSError as exc:
        raise InputError(parameter, name, what, exc.strerror or str(exc)) from None
    if not stat.S_ISREG(st.st_mode):
        raise InputError(parameter, name, what, f"it is {describe_file(st.st_mode)}")
    if st.st_size > max_bytes:
        raise InputError(parameter, name, f"{what} of at most {max_bytes} bytes",
                         f"it has {st.st_size} bytes")
    try:
        fd = os.open(name, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise InputError(parameter, name, what, exc.strerror or str(exc)) from None
    with os.fdopen(fd, "rb") as fh:
        st = os.fstat(fh.fileno())  # the file opened may not be the one looked at
        if not stat.S_ISREG(st.st_mode):
            raise InputError(parameter, name, what, f"it is {describe_file(st.st_mode)}")
        try:
            data = fh.read(max_bytes + 1)
        except OSError as exc:
            raise InputError(parameter, name, what, exc.strerror or str(exc)) from None
    if len(data) > max_bytes:
        raise InputError(parameter, name, f"{what} of at most {max_bytes} bytes",
                         "it is larger")
    return _decode_text(data, parameter, name, what)


def read_input_stream(
    stream: Any, parameter: str, max_bytes: int, name: str = "-",
    what: str = "UTF-8 text",
) -> str:
    """Read text from a binary stream (standard input) with the checks of
    :func:`read_input_file` on size and content.

    Parameters
    ----------
    stream : binary file object
        The stream (``sys.stdin.buffer``).
    parameter : str
        Option name used in the error message.
    max_bytes : int
        Largest accepted size [bytes].
    name : str
        Name of the stream in the message.
    what : str
        What the content should be, for the message.

    Returns
    -------
    str
        The decoded text.
    """
    data = stream.read(max_bytes + 1)
    if isinstance(data, str):  # a text stream (tests replace stdin by StringIO)
        data = data.encode("utf-8")
    if len(data) > max_bytes:
        raise InputError(parameter, name, f"{what} of at most {max_bytes} bytes",
                         "it is larger")
    return _decode_text(data, parameter, name, what)
