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

Cleanup removes only what gncbench wrote. A staging folder is named ``.reproduce-<run id>``
(32 hexadecimal digits) and its marker ``.gncbench-run.json``, holding that run id, is the
first file written in it; a version is named ``<time>-<pid>-<run id>`` and its marker lists
every file and folder of the version (the manifest, written before it is installed). A folder
is removed only if its name and its marker agree, and it holds nothing else than the marker
lists (for a staging folder: no link and no special file). A symbolic link is never followed:
a linked ``.versions`` is refused (:func:`check_layout`), and links found at any depth are
foreign entries, which keep their folder in place. A folder of the same prefix that gncbench
did not make (``.reproduce-mine``, ``.versions/my_notes``) is left alone; an empty
``.reproduce-<run id>`` (a run killed before its marker) is removed with ``rmdir``, which
cannot remove content. A file that is not gncbench's in the published report (a user's plot
saved in ``OUT/figures``) or in a folder of an older layout makes :func:`check_layout` refuse
the run, naming the file, before any work, instead of discarding it.
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import filecmp
import json
import os
import re
import shutil
import stat
import time
import uuid
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import IO, Any

from .._io import FILE_MODE, FOLDER_MODE, describe_file
from ..errors import InputError

try:  # POSIX
    import fcntl
except ImportError:  # pragma: no cover - Windows: fall back to the pid in the lock file
    fcntl = None  # type: ignore[assignment]

__all__ = [
    "CURRENT",
    "LOCK_NAME",
    "MARKER",
    "PUBLISHED",
    "STAGING_PREFIX",
    "VERSIONS",
    "check_layout",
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
MARKER = ".gncbench-run.json"
"""Marker of a staging folder or version: its run id, and (for a version) its manifest."""
_TMP_PREFIX = ".tmp-"
_RUN_ID = re.compile(r"^[0-9a-f]{32}$")
_VERSION_ID = re.compile(r"^\d{8}T\d{6}-\d+-([0-9a-f]{32})$")
_TMP_NAME = re.compile(r"^\.tmp-(\d+)-[0-9a-f]{8}-(.+)$")
_OWN = (MARKER, MARKER + ".tmp", LOCK_NAME)  # what gncbench keeps in each of its folders
_MAX_MARKER_BYTES = 1 << 20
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

    Returns
    -------
    file object
        ``folder/.owner.lock``, open for writing and holding this process's pid, exclusively
        locked where :mod:`fcntl` exists; the lock lasts as long as the file stays open.
    """
    fh = open(folder / LOCK_NAME, "w", encoding="ascii")  # held open for the run
    if fcntl is not None:
        fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    os.fchmod(fh.fileno(), FILE_MODE)
    fh.write(f"{os.getpid()}\n")
    fh.flush()
    return fh


def new_staging(out: Path) -> tuple[Path, IO[str]]:
    """A new staging folder in ``out``, marked as this run's and locked by this process.

    Parameters
    ----------
    out : Path
        The output folder (it must exist).

    Returns
    -------
    staging : Path
        The new folder ``out/.reproduce-<run id>`` (mode 0700), holding its marker.
    lock : file object
        Its held ``.owner.lock`` (see :func:`hold`).
    """
    run = uuid.uuid4().hex
    staging = out / f"{STAGING_PREFIX}{run}"
    os.mkdir(staging, 0o700)
    _write_marker(staging, run, None)  # first: what makes the folder gncbench's
    return staging, hold(staging)


# -- markers: what gncbench wrote --------------------------------------------------------------


def _write_marker(folder: Path, run: str, files: list[str] | None) -> None:
    """Write ``folder/MARKER`` (the run id and, for a complete report, its manifest)."""
    tmp = folder / (MARKER + ".tmp")
    with open(tmp, "w", encoding="utf-8") as fh:
        json.dump({"gncbench": "reproduce", "run": run, "files": files}, fh)
        fh.flush()
        os.fchmod(fh.fileno(), FILE_MODE)
        os.fsync(fh.fileno())
    os.replace(tmp, folder / MARKER)


def _read_marker(folder: Path) -> dict[str, Any] | None:
    """The marker of ``folder`` if it is a valid one, else None."""
    path = folder / MARKER
    try:
        st = os.lstat(path)
        if not stat.S_ISREG(st.st_mode) or st.st_size > _MAX_MARKER_BYTES:
            return None
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(doc, dict) or doc.get("gncbench") != "reproduce":
        return None
    run, files = doc.get("run"), doc.get("files")
    if not isinstance(run, str) or not _RUN_ID.match(run):
        return None
    if files is not None and not (isinstance(files, list)
                                  and all(isinstance(f, str) for f in files)):
        return None
    return doc


def _empty_dir(folder: Path) -> bool:
    """Whether ``folder`` has no entry (the directory iterator is closed at once).

    Parameters
    ----------
    folder : Path

    Returns
    -------
    bool
    """
    with os.scandir(folder) as it:
        return next(it, None) is None


def _entries(folder: Path) -> tuple[list[str], list[str]]:
    """``(entries, odd)`` under ``folder``, never following a link: ``entries`` are relative
    paths of files and of folders (with a trailing ``/``), ``odd`` those of links and special
    files. gncbench's own marker and lock at the top are left out."""
    entries: list[str] = []
    odd: list[str] = []
    stack = [("", folder)]
    while stack:
        rel, d = stack.pop()
        with os.scandir(d) as it:
            for e in it:
                r = rel + e.name
                if not rel and e.name in _OWN:
                    continue
                if e.is_symlink():
                    odd.append(r)
                elif e.is_dir(follow_symlinks=False):
                    entries.append(r + "/")
                    stack.append((r + "/", Path(e.path)))
                elif e.is_file(follow_symlinks=False):
                    entries.append(r)
                else:
                    odd.append(r)
    return sorted(entries), sorted(odd)


def _real_dir(path: Path) -> bool:
    try:
        return stat.S_ISDIR(os.lstat(path).st_mode)
    except OSError:
        return False


def _foreign(folder: Path, run: str | None) -> list[str] | None:
    """Entries of ``folder`` that gncbench did not write (relative paths), or None if
    ``folder`` is not one of gncbench's folders of run ``run`` at all."""
    if not _real_dir(folder):
        return None
    marker = _read_marker(folder)
    if marker is None or (run is not None and marker["run"] != run):
        return None
    try:
        entries, odd = _entries(folder)
    except OSError:
        return None
    files = marker["files"]
    if files is None:  # a staging folder: everything in it was written by its run
        return odd
    listed = set(files)
    return odd + [e for e in entries if e not in listed]


def _remove_tree(folder: Path) -> None:
    """Remove the real folder ``folder`` and its content, never following a link (checked
    again here; :func:`shutil.rmtree` unlinks links, it does not descend into them)."""
    if _real_dir(folder):
        shutil.rmtree(folder, ignore_errors=True)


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


def _check_versions(out: Path, parameter: str = "--out") -> None:
    """Refuse a ``.versions`` that is a link (or not a folder): gncbench never follows one."""
    try:
        st = os.lstat(out / VERSIONS)
    except FileNotFoundError:
        return
    if not stat.S_ISDIR(st.st_mode):
        raise InputError(parameter, os.fspath(out), "an output folder of gncbench reproduce",
                         f"{out / VERSIONS} is {describe_file(st.st_mode)}; gncbench keeps its "
                         "versions there and never follows a link: remove it or choose "
                         "another folder")


def _age(path: Path) -> float:
    try:
        return time.time() - os.lstat(path).st_mtime
    except OSError:
        return 0.0


def remove_stale(out: Path) -> list[Path]:
    """Remove what killed runs of gncbench left in ``out``; return the removed paths.

    Staging folders and versions other than the current one are removed when their marker
    says they are gncbench's, no live run holds their lock and they hold nothing gncbench did
    not write; temporary links and folders when the run whose pid they carry is gone and they
    are what that run made. Everything else is left in place (module docstring).

    Parameters
    ----------
    out : Path
        The output folder.

    Returns
    -------
    list of Path
        The removed staging folders, versions, temporary links and folders, in the order they
        were removed.

    Raises
    ------
    InputError
        ``out/.versions`` is a symbolic link or not a folder.
    """
    _check_versions(out)
    removed: list[Path] = []
    for p in sorted(out.iterdir()):
        if not p.name.startswith(STAGING_PREFIX) or not _real_dir(p):
            continue
        run = p.name[len(STAGING_PREFIX):]
        if not _RUN_ID.match(run):
            continue  # not a name gncbench gives
        if _read_marker(p) is None:  # killed between mkdir and marker: empty, or not ours
            with contextlib.suppress(OSError):
                if _age(p) > _UNLOCKED_GRACE_S and _empty_dir(p):
                    os.rmdir(p)  # cannot remove content
                    removed.append(p)
            continue
        if _foreign(p, run) == [] and _abandoned(p):
            _remove_tree(p)
            removed.append(p)
    versions = out / VERSIONS
    if _real_dir(versions):
        keep = _current_target(out)
        for p in sorted(versions.iterdir()):
            m = _VERSION_ID.match(p.name)
            if p.name == keep or m is None:
                continue
            if _foreign(p, m.group(1)) == [] and _abandoned(p):
                _remove_tree(p)
                removed.append(p)
    for p in sorted(out.glob(_TMP_PREFIX + "*")):
        m = _TMP_NAME.match(p.name)
        if m is None or _pid_alive(int(m.group(1))):
            continue
        if p.is_symlink():
            if _own_link(p):
                with contextlib.suppress(OSError):
                    p.unlink()
                    removed.append(p)
        elif _real_dir(p) and _copy_of_a_version(out, p):  # an old figure folder swapped out
            _remove_tree(p)
            removed.append(p)
    return removed


def _own_link(p: Path) -> bool:
    """Whether ``p`` is a link as :func:`_link` makes them (to a stable name or a version)."""
    try:
        target = os.readlink(p)
    except OSError:
        return False
    if target in {f"{CURRENT}/{n}" for n in PUBLISHED}:
        return True
    head, _, name = target.partition("/")
    return head == VERSIONS and _VERSION_ID.match(name) is not None


def _copy_of_a_version(out: Path, folder: Path) -> bool:
    """Whether every entry of ``folder`` is a file identical to the same-named figure of one
    of gncbench's versions (the legacy figure folder, copied into a version, then swapped out
    by a link)."""
    try:
        entries, odd = _entries(folder)
    except OSError:
        return False
    if odd or any("/" in e for e in entries):
        return False
    versions = out / VERSIONS
    if not _real_dir(versions):
        return False
    for v in versions.iterdir():
        if _read_marker(v) is None or not _real_dir(v / "figures"):
            continue
        if all(_same_regular(folder / e, v / "figures" / e) for e in entries):
            return True
    return False


def _same_regular(a: Path, b: Path) -> bool:
    try:
        if not (stat.S_ISREG(os.lstat(a).st_mode) and stat.S_ISREG(os.lstat(b).st_mode)):
            return False
        return filecmp.cmp(a, b, shallow=False)
    except OSError:
        return False


# -- the layout of an output folder, checked before any work -----------------------------------


def _legacy_figures(out: Path) -> set[str]:
    """The figures an older gncbench listed in its ``results.json`` (relative paths)."""
    path = out / "results.json"
    try:
        st = os.lstat(path)
        if not stat.S_ISREG(st.st_mode) or st.st_size > 64 * _MAX_MARKER_BYTES:
            return set()
        figs = json.loads(path.read_text(encoding="utf-8")).get("figures", [])
    except (OSError, ValueError, AttributeError):
        return set()
    return {f for f in figs if isinstance(f, str)} if isinstance(figs, list) else set()


def _not_ours(parameter: str, out: Path, shown: Path, why: str = "") -> InputError:
    return InputError(parameter, os.fspath(out), "an output folder holding only what gncbench "
                      "wrote", f"{shown} was not written by gncbench{why}; move it out of the "
                      "folder (gncbench never discards a file it did not write)")


def check_layout(out: Path, parameter: str = "--out") -> None:
    """Check, before any work, that ``out`` can receive a report without touching anything
    gncbench did not write; raise InputError naming the offending file if not.

    Refused: a stable name (``report.html``, ``results.json``, ``assumptions.md``,
    ``figures``) that is a link gncbench did not make, a special file, or the wrong kind; a
    ``current`` that is not gncbench's link into ``.versions``; a linked ``.versions``; a file
    in the published report or in an older layout's ``figures/`` that gncbench did not write.

    Parameters
    ----------
    out : Path
        The output folder (it may not exist yet).
    parameter : str
        Option name used in the error message.
    """
    if not _real_dir(out):
        return
    _check_versions(out, parameter)
    for name in PUBLISHED:
        p = out / name
        try:
            st = os.lstat(p)
        except FileNotFoundError:
            continue
        where = f"a folder where {name} can be written"
        if stat.S_ISLNK(st.st_mode):
            if not _is_link_to(p, f"{CURRENT}/{name}"):
                raise InputError(parameter, os.fspath(out), where,
                                 f"{p} is a symbolic link gncbench did not make")
        elif name == "figures" and not stat.S_ISDIR(st.st_mode):
            raise InputError(parameter, os.fspath(out), where,
                             f"{p} is {describe_file(st.st_mode)}")
        elif name != "figures" and not stat.S_ISREG(st.st_mode):
            raise InputError(parameter, os.fspath(out), where,
                             f"{p} is {describe_file(st.st_mode)}")
    cur = out / CURRENT
    if os.path.lexists(cur):
        target = os.readlink(cur) if cur.is_symlink() else None
        head, _, vid = (target or "").partition("/")
        if target is None or head != VERSIONS or "/" in vid or not vid:
            raise InputError(parameter, os.fspath(out), f"a folder where {CURRENT} can be "
                             "written", f"{cur} is not a link into {VERSIONS}/ made by gncbench")
    fig = out / "figures"
    if _real_dir(fig):  # an older layout: its figures are those its results.json lists
        listed = _legacy_figures(out)
        entries, odd = _entries(fig)
        for e in odd + entries:
            if f"figures/{e}" not in listed:
                raise _not_ours(parameter, out, fig / e.rstrip("/"),
                                f" (not a figure listed in {out / 'results.json'})")
    vid = _current_target(out) or ""
    m = _VERSION_ID.match(vid)
    if m is not None:
        version = out / VERSIONS / vid
        foreign = _foreign(version, m.group(1))
        if foreign:
            first = foreign[0].rstrip("/")
            shown = out / first if first.split("/", 1)[0] in PUBLISHED else version / first
            raise _not_ours(parameter, out, shown)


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


def _new_version_id(run: str) -> str:
    return time.strftime("%Y%m%dT%H%M%S") + f"-{os.getpid()}-{run}"


def _install(staging: Path, out: Path) -> str:
    """Move a complete staging folder into ``.versions``; return its version id."""
    run = staging.name[len(STAGING_PREFIX):]
    entries, odd = _entries(staging)
    if odd:  # gncbench writes no link or special file into a report
        raise InputError("staging", os.fspath(staging), "a report of files and folders",
                         f"{staging / odd[0]} is a link or a special file")
    _write_marker(staging, run, entries)  # the manifest: what this version holds
    os.chmod(staging, FOLDER_MODE)  # made 0700
    _fsync_tree(staging)
    versions = out / VERSIONS
    versions.mkdir(exist_ok=True)
    _check_versions(out)
    vid = _new_version_id(run)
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
    check_layout(out)  # a file an older gncbench did not write is refused, not adopted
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

    Returns
    -------
    Path
        The published version folder, ``out/.versions/<id>``.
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
    _remove_tree(staging)  # this run's own folder (if it was not published)
