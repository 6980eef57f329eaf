"""Publishing a reproduction report so that readers see the old report or the new one, whole.

Layout of an output folder ``OUT``::

    OUT/.versions/<id>/            one complete report: report.html, results.json,
                                   assumptions.md, figures/ (and the hidden .owner.lock)
    OUT/current -> .versions/<id>  the published version: ONE symbolic link
    OUT/report.html -> current/report.html      stable names, links through ``current``
    OUT/results.json -> current/results.json
    OUT/assumptions.md -> current/assumptions.md
    OUT/figures -> current/figures

A run builds its report in a staging folder ``OUT/.reproduce-<random>/``, renames it to
``OUT/.versions/<id>`` (invisible: nothing points at it yet) and then publishes it by replacing
the ``current`` link with :func:`os.replace` (one atomic rename). Every stable name resolves
through ``current``, so whatever is killed when, a path opened under ``OUT`` belongs to the old
version or to the new one, never to a mix (a figure opened after the switch by a page loaded
before it is the new figure: the switch is atomic, reading two files is not).

An output folder written by an older gncbench (real files in place of the links) is adopted
first: its report is copied into a version, ``current`` is pointed at it, and each real entry is
replaced by its link (same content, so readers see no change; the figure folder is swapped with
its link by ``renameat2(RENAME_EXCHANGE)`` where Linux offers it, else by two renames with a
moment in which ``figures/`` is missing).

Each staging folder and version holds ``.owner.lock``, locked with :func:`fcntl.flock` by the
run that owns it for as long as it runs (the lock goes with the process, however it ends) and
holding its pid. A later run removes the staging folders and versions that nobody holds (and
that are not ``current``): those of runs that were killed. The ones of a live run are kept.
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import os
import shutil
import tempfile
import time
import uuid
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import IO

from .._io import FILE_MODE, FOLDER_MODE

try:  # POSIX
    import fcntl
except ImportError:  # pragma: no cover - Windows: fall back to the pid in the lock file
    fcntl = None  # type: ignore[assignment]

__all__ = [
    "CURRENT",
    "LOCK_NAME",
    "PUBLISHED",
    "STAGING_PREFIX",
    "VERSIONS",
    "hold",
    "new_staging",
    "publish",
    "remove_stale",
]

CURRENT = "current"
"""Name of the link to the published version."""
VERSIONS = ".versions"
"""Folder of the versions."""
STAGING_PREFIX = ".reproduce-"
"""Prefix of the staging folders."""
LOCK_NAME = ".owner.lock"
"""Lock file of a staging folder or version (locked by the run that owns it, holds its pid)."""
PUBLISHED: tuple[str, ...] = ("figures", "results.json", "assumptions.md", "report.html")
"""Stable names in the output folder; the page goes last (it refers to the others)."""
_TMP_PREFIX = ".tmp-"
_UNLOCKED_GRACE_S = 60.0  # a staging folder without lock file younger than this is a run
# that has just created it


def _step(name: str) -> None:
    """Called after every step of :func:`publish` (a hook for the kill-at-every-step tests)."""


# -- locks -------------------------------------------------------------------------------------


def hold(folder: Path) -> IO[str]:
    """Create and lock ``folder/.owner.lock`` for this process; keep the returned file open.

    Parameters
    ----------
    folder : Path
        The staging folder or version to hold (it must exist).
    """
    fh = open(folder / LOCK_NAME, "w", encoding="ascii")  # held open for the run
    if fcntl is not None:
        fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    os.fchmod(fh.fileno(), FILE_MODE)
    fh.write(f"{os.getpid()}\n")
    fh.flush()
    return fh


def new_staging(out: Path) -> tuple[Path, IO[str]]:
    """A new staging folder in ``out``, locked by this process.

    Parameters
    ----------
    out : Path
        The output folder (it must exist).
    """
    staging = Path(tempfile.mkdtemp(prefix=STAGING_PREFIX, dir=out))
    return staging, hold(staging)


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _abandoned(folder: Path) -> bool:
    """Whether no live run owns ``folder`` (a staging folder or a version)."""
    lock = folder / LOCK_NAME
    try:
        fd = os.open(lock, os.O_RDWR)
    except FileNotFoundError:  # killed before the lock existed, or left by an older gncbench
        try:
            age = time.time() - folder.lstat().st_mtime
        except FileNotFoundError:
            return False
        return age > _UNLOCKED_GRACE_S
    except OSError:
        return False
    try:
        if fcntl is not None:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:  # BlockingIOError: a live run holds it
                return False
            return True
        text = os.read(fd, 32).decode("ascii", "replace").strip()  # pragma: no cover
        return not (text.isdigit() and _pid_alive(int(text)))  # pragma: no cover
    finally:
        os.close(fd)


def _current_target(out: Path) -> str | None:
    try:
        return os.path.basename(os.readlink(out / CURRENT))
    except OSError:
        return None


def remove_stale(out: Path) -> list[Path]:
    """Remove what killed runs left in ``out``; return the removed paths.

    Staging folders and versions other than the current one are removed when no live run
    holds their lock; temporary links when the run whose pid they carry is gone.

    Parameters
    ----------
    out : Path
        The output folder.
    """
    removed: list[Path] = []
    candidates = [p for p in out.glob(STAGING_PREFIX + "*") if p.is_dir() and not p.is_symlink()]
    versions = out / VERSIONS
    if versions.is_dir():
        keep = _current_target(out)
        candidates += [p for p in versions.iterdir()
                       if p.name != keep and p.is_dir() and not p.is_symlink()]
    for p in candidates:
        if _abandoned(p):
            shutil.rmtree(p, ignore_errors=True)
            removed.append(p)
    for p in out.glob(_TMP_PREFIX + "*"):
        pid = p.name[len(_TMP_PREFIX):].split("-", 1)[0]
        if not pid.isdigit() or _pid_alive(int(pid)):
            continue
        if p.is_dir() and not p.is_symlink():  # an old figure folder swapped out by a link
            shutil.rmtree(p, ignore_errors=True)
            removed.append(p)
        else:
            with contextlib.suppress(OSError):
                p.unlink()
                removed.append(p)
    return removed


# -- atomic link operations --------------------------------------------------------------------


def _tmp_name(out: Path, what: str) -> Path:
    return out / f"{_TMP_PREFIX}{os.getpid()}-{uuid.uuid4().hex[:8]}-{what}"


def _link(out: Path, name: str, target: str) -> None:
    """Make ``out/name`` a symbolic link to ``target`` by one atomic rename (a file or a link
    in its place is replaced; a real folder is not: see :func:`_swap_folder`)."""
    tmp = _tmp_name(out, name)
    os.symlink(target, tmp)
    try:
        os.replace(tmp, out / name)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise


def _is_link_to(path: Path, target: str) -> bool:
    try:
        return os.readlink(path) == target
    except OSError:
        return False


def _exchange(a: Path, b: Path) -> bool:
    """Swap ``a`` and ``b`` atomically (Linux ``renameat2(RENAME_EXCHANGE)``); False if the
    system cannot."""
    try:
        fn = ctypes.CDLL(None, use_errno=True).renameat2
    except (OSError, AttributeError):
        return False
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    at_fdcwd, rename_exchange = -100, 2
    if fn(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP, errno.EOPNOTSUPP):
        return False
    raise OSError(err, os.strerror(err), os.fspath(a))


def _swap_folder(out: Path, name: str, target: str) -> None:
    """Replace the real folder ``out/name`` by a link to ``target`` (same content)."""
    tmp = _tmp_name(out, name)
    os.symlink(target, tmp)
    if _exchange(tmp, out / name):  # now tmp is the old folder
        shutil.rmtree(tmp, ignore_errors=True)
        return
    aside = _tmp_name(out, name + ".old")
    os.replace(out / name, aside)  # pragma: no cover - systems without RENAME_EXCHANGE
    os.replace(tmp, out / name)  # pragma: no cover
    shutil.rmtree(aside, ignore_errors=True)  # pragma: no cover


# -- durability --------------------------------------------------------------------------------


def _fsync_tree(root: Path) -> None:
    for dirpath, _dirs, files in os.walk(root):
        for f in files:
            with contextlib.suppress(OSError), open(os.path.join(dirpath, f), "rb") as fh:
                os.fsync(fh.fileno())
        _fsync_dir(Path(dirpath))


def _fsync_dir(path: Path) -> None:
    with contextlib.suppress(OSError):
        fd = os.open(path, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


# -- publishing --------------------------------------------------------------------------------


def _new_version_id() -> str:
    return time.strftime("%Y%m%dT%H%M%S") + f"-{os.getpid()}-{uuid.uuid4().hex[:8]}"


def _install(staging: Path, out: Path) -> str:
    """Move a complete staging folder into ``.versions``; return its version id."""
    os.chmod(staging, FOLDER_MODE)  # mkdtemp made it 0700
    _fsync_tree(staging)
    versions = out / VERSIONS
    versions.mkdir(exist_ok=True)
    vid = _new_version_id()
    os.replace(staging, versions / vid)
    _fsync_dir(versions)
    return vid


def _switch(out: Path, vid: str) -> None:
    _link(out, CURRENT, f"{VERSIONS}/{vid}")
    _fsync_dir(out)


def _adopt_legacy(out: Path, names: Sequence[str]) -> None:
    """Turn real entries of an older layout into links through ``current`` (no visible change).
    """
    real = [n for n in names if (out / n).exists() and not (out / n).is_symlink()]
    if not real:
        return
    staging, lock = new_staging(out)
    try:
        for n in names:  # what a reader sees now, through links or not
            src = out / n
            if src.is_dir():
                shutil.copytree(src, staging / n, symlinks=False)
            elif src.exists():
                shutil.copy2(src, staging / n)
        _step("legacy copied")
        vid = _install(staging, out)
        _step("legacy installed")
        _switch(out, vid)
        _step("legacy current")
        for n in names:
            p, target = out / n, f"{CURRENT}/{n}"
            if p.is_symlink() or not p.exists():
                continue
            if p.is_dir():
                _swap_folder(out, n, target)
            else:
                _link(out, n, target)
            _step(f"legacy link {n}")
    finally:
        lock.close()
        _discard(staging)


def publish(staging: Path, out: Path, names: Sequence[str] = PUBLISHED) -> Path:
    """Publish the complete report in ``staging`` as the current version of ``out``.

    Returns the version folder. The only visible step is the replacement of the ``current``
    link; the stable names are created (first run) or adopted (older layout) before it.

    Parameters
    ----------
    staging : Path
        The staging folder holding the complete report (from :func:`new_staging`).
    out : Path
        The output folder.
    names : sequence of str
        Stable names in ``out``, each linked through ``current``; the page goes last.
    """
    _adopt_legacy(out, names)
    vid = _install(staging, out)
    _step("installed")
    for n in names:
        target = f"{CURRENT}/{n}"
        if not _is_link_to(out / n, target):
            _link(out, n, target)
            _step(f"link {n}")
    _switch(out, vid)
    _step("current")
    remove_stale(out)
    _step("cleaned")
    return out / VERSIONS / vid


@contextlib.contextmanager
def staged(out: Path) -> Iterator[Path]:
    """A locked staging folder in ``out``, removed at the end if it was not published."""
    staging, lock = new_staging(out)
    try:
        yield staging
    finally:
        lock.close()
        _discard(staging)


def _discard(staging: Path) -> None:
    shutil.rmtree(staging, ignore_errors=True)
