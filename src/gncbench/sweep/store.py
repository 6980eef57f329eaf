"""The results file of a sweep: JSON Lines, one durable record per completed case.

Why hand-written: a resumable, crash-safe log of independent results needs a header that
identifies the sweep, append-only records made durable one chunk at a time, and recovery from
a torn last line. Dask and ``concurrent.futures`` keep results in memory only; a database
(SQLite) would do it but makes the file opaque to ``grep``/``jq`` users for no gain at these
sizes.

Format (version 1)
------------------
* Line 1, the header: ``{"format": "gncbench-sweep-results", "format_version": 1,
  "fingerprint": ..., "function": ..., "seed": ..., "n_cases": ..., "cases_sha256": ...,
  "created_utc": ..., "versions": {...}}``. The fingerprint is the SHA-256 of the canonical
  JSON of (format version, function name, seed, number of cases, SHA-256 of the cases); a file
  whose fingerprint differs from the sweep being run is refused.
* Then one line per completed case: ``{"index": i, "ok": true|false, "value": ...,
  "error": ..., "error_type": ..., "seconds": ...}``.

Durability: the header (and any rewrite on resume) is written atomically through
:func:`gncbench._io.atomic_write`; records are appended, flushed and ``fsync``-ed after each
completed chunk, so a crash loses at most the chunk that was running. A crash during an append
can leave a last line without its newline: on reading, it is ignored if incomplete (that case
simply runs again) and kept if the cut fell just before the newline; either way the file is
rewritten atomically before anything is appended to it. Any other
unreadable line is corruption and the file is refused. A case index recorded twice is counted
once (the first record wins).

Memory: the file is read one line at a time (:func:`read_header`, :func:`scan_records`) and
rewritten the same way (:func:`rewrite_results`), so resuming a sweep of millions of cases
holds no more than one record and a bitmap of the recorded case indices (:class:`IndexSet`,
one bit per case). :func:`read_results` collects every record, for small files and tests.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import os
import platform
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .._io import atomic_path, atomic_write, to_jsonable
from .errors import ResultsFileError
from .outcome import CaseOutcome

__all__ = [
    "FORMAT",
    "FORMAT_VERSION",
    "MAX_HEADER_BYTES",
    "IndexSet",
    "RecordScan",
    "ResultsAppender",
    "StoredResults",
    "SweepIdentity",
    "cases_digest",
    "identity_mismatch",
    "read_header",
    "read_results",
    "rewrite_results",
    "scan_records",
    "write_results",
]

FORMAT = "gncbench-sweep-results"
FORMAT_VERSION = 1

# Header fields that make up the identity of a sweep (compared on resume).
_IDENTITY_FIELDS = ("function", "seed", "n_cases", "cases_sha256")

#: Longest header line read (bytes): a header is a few hundred bytes; a first line longer
#: than this is not a header (and is not read whole into memory).
MAX_HEADER_BYTES = 1 << 20


def _canonical(obj: Any) -> str:
    return json.dumps(to_jsonable(obj), sort_keys=True, allow_nan=False, separators=(",", ":"))


def cases_digest(cases: Sequence[Any]) -> str:
    """Return the SHA-256 (hex) of the canonical JSON of each case, one per line.

    Parameters
    ----------
    cases : sequence
        The sweep's cases (JSON-serialisable).

    Returns
    -------
    str
        64 hexadecimal digits.

    Raises
    ------
    TypeError
        If a case has no JSON form (see :func:`gncbench._io.to_jsonable`).
    """
    h = hashlib.sha256()
    if isinstance(cases, range) and cases.step == 1 and cases.start >= 0:
        for text in _range_lines(cases.start, cases.stop):  # the Monte Carlo cases 0..N-1
            h.update(text)
        return h.hexdigest()
    lines: list[str] = []
    for case in cases:
        # a plain int's canonical JSON is its decimal text (the Monte Carlo case 0..N-1):
        # str() gives the same bytes without json.dumps per case (10 million in seconds)
        lines.append(str(case) if type(case) is int else _canonical(case))
        if len(lines) >= _DIGEST_BATCH:
            h.update(("\n".join(lines) + "\n").encode("utf-8"))
            lines.clear()
    if lines:
        h.update(("\n".join(lines) + "\n").encode("utf-8"))
    return h.hexdigest()


_DIGEST_BATCH = 65536
"""Cases hashed per update of :func:`cases_digest` (the digest does not depend on it)."""


def _range_lines(start: int, stop: int) -> Iterator[bytes]:
    """The text ``"start\\nstart+1\\n...stop-1\\n"`` in pieces, built by NumPy copies: in a
    block of 10 000 consecutive integers only the last four digits change, so each line is
    the block's prefix followed by a row of a table of the 10 000 four-digit endings (10
    million integers in ~0.2 s, against ~5 s for ``str`` of each)."""
    endings = np.arange(_BLOCK)[:, None] // 10 ** np.arange(3, -1, -1) % 10
    endings = (endings + ord("0")).astype(np.uint8)  # row i: the four digits of i
    lo = start
    for width in range(1, 5):  # integers of fewer than five digits: the table's last digits
        a, b = max(lo, 10 ** (width - 1) if width > 1 else 0), min(stop, 10 ** width)
        if a < b:
            rows = np.empty((b - a, width + 1), dtype=np.uint8)
            rows[:, :width] = endings[a:b, 4 - width:]
            rows[:, width] = ord("\n")
            yield rows.tobytes()
            lo = b
    while lo < stop:
        block = lo - lo % _BLOCK
        end = min(stop, block + _BLOCK)
        prefix = np.frombuffer(str(block // _BLOCK).encode("ascii"), dtype=np.uint8)
        rows = np.empty((end - lo, prefix.size + 5), dtype=np.uint8)
        rows[:, :prefix.size] = prefix
        rows[:, prefix.size:-1] = endings[lo - block:end - block]
        rows[:, -1] = ord("\n")
        yield rows.tobytes()
        lo = end


_BLOCK = 10_000
"""Consecutive integers sharing all but their last four digits (:func:`_range_lines`)."""


@dataclass(frozen=True)
class SweepIdentity:
    """What makes two runs the same sweep: function name, seed, and the exact case list.

    Attributes
    ----------
    function : str
        Name of the case function (``module.qualname``, or the ``name`` given to run_sweep).
    seed : int
        Seed of the sweep.
    n_cases : int
        Number of cases.
    cases_sha256 : str
        :func:`cases_digest` of the case list.
    """

    function: str
    seed: int
    n_cases: int
    cases_sha256: str

    @property
    def fingerprint(self) -> str:
        """SHA-256 (hex) of the canonical JSON of the identity and the format version."""
        payload = {f: getattr(self, f) for f in _IDENTITY_FIELDS}
        payload["format_version"] = FORMAT_VERSION
        return hashlib.sha256(_canonical(payload).encode("utf-8")).hexdigest()

    def header(self) -> dict[str, Any]:
        """Return the header record of a results file for this sweep.

        Returns
        -------
        dict of str to object
            ``format``, ``format_version``, ``fingerprint``, the identity fields, ``created_utc``
            (ISO 8601, to the second) and ``versions`` (of gncbench, NumPy and Python).
        """
        from .. import __version__  # read from the package metadata on first use

        return {
            "format": FORMAT,
            "format_version": FORMAT_VERSION,
            "fingerprint": self.fingerprint,
            **{f: getattr(self, f) for f in _IDENTITY_FIELDS},
            "created_utc": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
            "versions": {
                "gncbench": __version__,
                "numpy": np.__version__,
                "python": platform.python_version(),
            },
        }


@dataclass(frozen=True)
class StoredResults:
    """Content of a results file after recovery.

    Attributes
    ----------
    header : dict
        The header record.
    outcomes : dict of int to CaseOutcome
        One outcome per recorded case index (first record wins).
    torn_tail : bool
        True if an incomplete last line (a crash during an append) was ignored.
    ends_cleanly : bool
        True if the file ends with a newline, so that records can be appended to it as is
        (False after a crash during an append, even if the cut line happened to be complete).
    duplicates : int
        Number of records ignored because their case index was already recorded.
    """

    header: dict[str, Any]
    outcomes: dict[int, CaseOutcome]
    torn_tail: bool
    duplicates: int
    ends_cleanly: bool = True


def _record_line(outcome: CaseOutcome) -> bytes:
    return (json.dumps(outcome.to_record(), allow_nan=False) + "\n").encode("utf-8")


def _header_line(identity: SweepIdentity) -> bytes:
    return (json.dumps(identity.header(), allow_nan=False) + "\n").encode("utf-8")


def write_results(
    path: str | os.PathLike[str], identity: SweepIdentity, outcomes: Iterable[CaseOutcome] = ()
) -> None:
    """Write a results file (header and ``outcomes``) atomically, replacing ``path``.

    Parameters
    ----------
    path : str or path-like
        The results file.
    identity : SweepIdentity
        Identity of the sweep (the header).
    outcomes : iterable of CaseOutcome
        Outcomes to write after the header.
    """
    data = _header_line(identity) + b"".join(_record_line(o) for o in outcomes)
    atomic_write(path, data)


def _bad(path: Path, reason: str) -> ResultsFileError:
    return ResultsFileError("results_file", os.fspath(path), "a gncbench sweep results file",
                            reason)


def _parse_outcome(obj: Any, n_cases: int) -> CaseOutcome | None:
    if not isinstance(obj, dict):
        return None
    index, ok = obj.get("index"), obj.get("ok")
    if isinstance(index, bool) or not isinstance(index, int) or not 0 <= index < n_cases:
        return None
    if not isinstance(ok, bool):
        return None
    error, error_type = obj.get("error"), obj.get("error_type")
    if not (error is None or isinstance(error, str)):
        return None
    if not (error_type is None or isinstance(error_type, str)):
        return None
    seconds = obj.get("seconds", 0.0)
    seconds = float(seconds) if isinstance(seconds, int | float) else 0.0
    return CaseOutcome(index, ok, obj.get("value"), error, error_type, seconds)


class IndexSet:
    """A set of case indices ``0 <= i < n`` stored as a bitmap: ``n / 8`` bytes, whatever
    the number of members (10 million cases take 1.25 MB).

    Parameters
    ----------
    n : int
        Number of cases [count, >= 0].

    Examples
    --------
    >>> s = IndexSet(10)
    >>> s.add(3), s.add(3), 3 in s, 4 in s, len(s)
    (True, False, True, False, 1)
    """

    __slots__ = ("_bits", "_count", "_n")

    def __init__(self, n: int) -> None:
        self._n = n
        self._bits = bytearray((n + 7) // 8)
        self._count = 0

    def add(self, index: int) -> bool:
        """Add ``index``; return True if it was not a member yet.

        Parameters
        ----------
        index : int
            A case index, ``0 <= index < n``.

        Returns
        -------
        bool
            True if ``index`` was added, False if it was a member already.
        """
        byte, bit = index >> 3, 1 << (index & 7)
        if self._bits[byte] & bit:
            return False
        self._bits[byte] |= bit
        self._count += 1
        return True

    def discard(self, index: int) -> None:
        """Remove ``index`` if it is a member.

        Parameters
        ----------
        index : int
            A case index, ``0 <= index < n``.
        """
        byte, bit = index >> 3, 1 << (index & 7)
        if self._bits[byte] & bit:
            self._bits[byte] &= ~bit & 0xFF
            self._count -= 1

    def __contains__(self, index: object) -> bool:
        if not isinstance(index, int) or not 0 <= index < self._n:
            return False
        return bool(self._bits[index >> 3] & (1 << (index & 7)))

    def __len__(self) -> int:
        return self._count

    def missing(self) -> Iterator[int]:
        """The indices ``0 <= i < n`` that are not members, in increasing order.

        Yields
        ------
        int
            Each index that is not a member.
        """
        if self._count == 0:
            yield from range(self._n)
            return
        bits = self._bits
        for i in range(self._n):
            if not bits[i >> 3] & (1 << (i & 7)):
                yield i


@dataclass(frozen=True)
class RecordScan:
    """What :func:`scan_records` found after the header.

    Attributes
    ----------
    n_records : int
        Distinct case records passed on (first record of each case index).
    torn_tail : bool
        True if an incomplete last line (a crash during an append) was ignored.
    duplicates : int
        Records ignored because their case index was already recorded.
    ends_cleanly : bool
        True if the file ends with a newline (records can be appended to it as is).
    """

    n_records: int
    torn_tail: bool
    duplicates: int
    ends_cleanly: bool


def _open_for_reading(p: Path) -> Any:
    try:
        return open(p, "rb")
    except OSError as exc:
        raise _bad(p, f"cannot be read: {exc}") from None


def read_header(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Read and check the header (first line) of a results file.

    Parameters
    ----------
    path : path-like
        The results file.

    Returns
    -------
    dict
        The header record, with a valid ``format``, ``format_version`` and ``n_cases``.

    Raises
    ------
    ResultsFileError
        If the file cannot be read or its first line is not a valid header.
    """
    p = Path(path)
    with _open_for_reading(p) as fh:
        try:
            first = fh.readline(MAX_HEADER_BYTES)
        except OSError as exc:
            raise _bad(p, f"cannot be read: {exc}") from None
    header = None
    if first.endswith(b"\n"):  # a first line without its newline is no header
        try:
            header = json.loads(first)
        except (ValueError, UnicodeDecodeError):
            header = None
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        raise _bad(p, "its first line is not a sweep header")
    if header.get("format_version") != FORMAT_VERSION:
        raise _bad(p, f"format version {header.get('format_version')!r} is not "
                      f"{FORMAT_VERSION}")
    n_cases = header.get("n_cases")
    if isinstance(n_cases, bool) or not isinstance(n_cases, int) or n_cases < 1:
        raise _bad(p, "its header has no valid n_cases")
    return header


def scan_records(
    path: str | os.PathLike[str], n_cases: int, consume: Callable[[CaseOutcome], None]
) -> RecordScan:
    """Pass each case record of a results file to ``consume``, one line at a time.

    The first record of each case index is passed on (in file order); later ones are counted
    as duplicates. An unreadable last line without its newline is a torn append and is
    ignored; any other unreadable line is corruption.

    Parameters
    ----------
    path : path-like
        The results file (its header checked by :func:`read_header`).
    n_cases : int
        The header's ``n_cases`` [count]: records of other indices are invalid.
    consume : callable
        ``consume(outcome)``, called once per distinct recorded case.

    Returns
    -------
    RecordScan
        Counts and what recovery ignored.

    Raises
    ------
    ResultsFileError
        If the file cannot be read or a line other than an incomplete last one is not a
        valid case record (``consume`` may have been called for the lines before it).
    """
    p = Path(path)
    seen = IndexSet(n_cases)
    duplicates = 0
    torn = False
    clean = True
    with _open_for_reading(p) as fh:
        try:
            fh.readline(MAX_HEADER_BYTES)  # the header, checked by read_header
            for lineno, raw in enumerate(fh, start=2):
                is_tail = not raw.endswith(b"\n")
                if is_tail:
                    clean = False
                if not raw.strip():
                    continue
                try:
                    outcome = _parse_outcome(json.loads(raw), n_cases)
                except (ValueError, UnicodeDecodeError):
                    outcome = None
                if outcome is None:
                    if is_tail:
                        torn = True
                        continue
                    raise _bad(p, f"line {lineno} is not a valid case record")
                if not seen.add(outcome.index):
                    duplicates += 1
                    continue
                consume(outcome)
        except OSError as exc:
            raise _bad(p, f"cannot be read: {exc}") from None
    return RecordScan(len(seen), torn, duplicates, clean)


def read_results(path: str | os.PathLike[str]) -> StoredResults:
    """Read and recover a results file, every record in memory.

    Parameters
    ----------
    path : path-like
        The results file.

    Returns
    -------
    StoredResults
        Header, one outcome per recorded case, and what recovery ignored.

    Raises
    ------
    ResultsFileError
        If the file cannot be read, has no valid header, or has an unreadable line other than
        an incomplete last one.
    """
    header = read_header(path)
    outcomes: dict[int, CaseOutcome] = {}

    def keep(o: CaseOutcome) -> None:
        outcomes[o.index] = o

    scan = scan_records(path, header["n_cases"], keep)
    return StoredResults(header, outcomes, scan.torn_tail, scan.duplicates,
                         ends_cleanly=scan.ends_cleanly)


def rewrite_results(
    path: str | os.PathLike[str], identity: SweepIdentity,
    keep: Callable[[CaseOutcome], bool] | None = None,
) -> int:
    """Rewrite a results file atomically with a new header and its valid records.

    Streams: one record in memory at a time. Dropped: a torn last line, duplicate records,
    and the records for which ``keep`` is false. The records keep their file order.

    Parameters
    ----------
    path : path-like
        An existing results file of the sweep ``identity`` (checked by the caller).
    identity : SweepIdentity
        Identity of the sweep (the new header).
    keep : callable, optional
        ``keep(outcome) -> bool``; default: keep every record.

    Returns
    -------
    int
        Records written.
    """
    header = read_header(path)
    written = 0
    with atomic_path(path) as tmp, open(tmp, "wb") as out:
        out.write(_header_line(identity))

        def copy(o: CaseOutcome) -> None:
            nonlocal written
            if keep is None or keep(o):
                out.write(_record_line(o))
                written += 1

        scan_records(path, header["n_cases"], copy)
    return written


def identity_mismatch(header: dict[str, Any], identity: SweepIdentity) -> list[str]:
    """Return the identity fields in which ``header`` differs from ``identity`` (empty: same).

    Parameters
    ----------
    header : dict
        Header read from a results file.
    identity : SweepIdentity
        Identity of the sweep being run.

    Returns
    -------
    list of str
        Names of the differing identity fields, in their declared order, then
        ``"fingerprint"`` if only the fingerprint differs; empty if the sweep is the same.
    """
    diff = [f for f in _IDENTITY_FIELDS if header.get(f) != getattr(identity, f)]
    if not diff and header.get("fingerprint") != identity.fingerprint:
        diff.append("fingerprint")
    return diff


class ResultsAppender:
    """Append case records to a results file, durable after each :meth:`append`.

    Parameters
    ----------
    path : path-like
        An existing results file whose content ends with a newline.
    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self._path = os.fspath(path)
        self._fh = open(path, "ab")

    def append(self, outcomes: Iterable[CaseOutcome]) -> None:
        """Write the records of ``outcomes``, flush and fsync them.

        Parameters
        ----------
        outcomes : iterable of CaseOutcome
            Outcomes to record.
        """
        data = b"".join(_record_line(o) for o in outcomes)
        if data:
            try:
                self._fh.write(data)
                self._fh.flush()
                os.fsync(self._fh.fileno())
            except OSError as exc:  # a full disk: name the file
                raise OSError(exc.errno, exc.strerror or str(exc), self._path) from exc

    def close(self) -> None:
        """Close the file."""
        self._fh.close()

    def __enter__(self) -> ResultsAppender:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
