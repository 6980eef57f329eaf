"""``SweepResult`` (the outcomes of a sweep in case order, with how they were obtained) and
``SweepSummary`` (the same counts and provenance without the outcomes, for a streamed sweep)."""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable, Hashable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .outcome import CaseOutcome

__all__ = ["SweepResult", "SweepSummary"]


@dataclass(frozen=True)
class SweepResult:
    """Outcomes of a sweep, in case order, with how they were obtained.

    Attributes
    ----------
    outcomes : tuple of CaseOutcome
        One per case; ``outcomes[i].index == i``.
    cases : tuple
        The cases, as given (``cases[i]`` produced ``outcomes[i]``).
    seed : int
        Seed of the sweep.
    fingerprint : str
        SHA-256 identifying (function, seed, cases); stored in the results file header.
    backend : str
        ``"serial"``, ``"processes"`` or ``"dask"``.
    scheduler : str or None
        Dask scheduler address, for the Dask backend.
    parallelism : int
        Cases that could run at once (worker processes or Dask worker threads).
    results_file : pathlib.Path or None
        The results file, if one was used.
    n_resumed : int
        Cases read back from the results file instead of being run.
    n_run : int
        Cases run by this call.
    torn_lines_ignored : int
        Incomplete last lines (a crash during an append) found and dropped on resume.
    duplicates_ignored : int
        Records ignored on resume because their case was already recorded.
    wall_seconds : float
        Wall-clock time of the call (s). Diagnostic only: excluded from equality.
    """

    outcomes: tuple[CaseOutcome, ...]
    cases: tuple[Any, ...]
    seed: int
    fingerprint: str
    backend: str
    scheduler: str | None
    parallelism: int
    results_file: Path | None
    n_resumed: int
    n_run: int
    torn_lines_ignored: int = 0
    duplicates_ignored: int = 0
    wall_seconds: float = dataclasses.field(default=0.0, compare=False)

    @property
    def n_cases(self) -> int:
        """Number of cases."""
        return len(self.outcomes)

    @property
    def n_ok(self) -> int:
        """Number of cases whose function returned."""
        return sum(o.ok for o in self.outcomes)

    @property
    def n_failed(self) -> int:
        """Number of cases whose function raised (recorded with their error)."""
        return self.n_cases - self.n_ok

    @property
    def ok(self) -> bool:
        """True if no case failed."""
        return self.n_failed == 0

    @property
    def values(self) -> tuple[Any, ...]:
        """JSON form of each case's result, in case order (``None`` for a failed case)."""
        return tuple(o.value for o in self.outcomes)

    @property
    def failures(self) -> tuple[CaseOutcome, ...]:
        """The failed cases, in case order."""
        return tuple(o for o in self.outcomes if not o.ok)

    def group_by(self, key: Callable[[Any], Hashable]) -> dict[Hashable, tuple[CaseOutcome, ...]]:
        """Group the outcomes by ``key(case)``, groups and members in case order.

        Parameters
        ----------
        key : callable
            ``key(case)`` -> a hashable group label.

        Returns
        -------
        dict
            ``{label: outcomes}``, labels in order of their first case, each tuple of
            :class:`CaseOutcome` in case order.

        Examples
        --------
        >>> from gncbench.sweep import run_sweep
        >>> res = run_sweep(lambda c, rng: c["x"], [{"p": 0, "x": 1}, {"p": 1, "x": 2},
        ...                 {"p": 0, "x": 3}], scheduler="serial", progress=False)
        >>> {k: [o.value for o in v] for k, v in res.group_by(lambda c: c["p"]).items()}
        {0: [1, 3], 1: [2]}
        """
        groups: dict[Hashable, list[CaseOutcome]] = {}
        for case, outcome in zip(self.cases, self.outcomes, strict=True):
            groups.setdefault(key(case), []).append(outcome)
        return {k: tuple(v) for k, v in groups.items()}

    def summary(self) -> dict[str, Any]:
        """Return counts and provenance as a JSON-serialisable dict (no per-case data).

        Returns
        -------
        dict of str to object
            ``n_cases``, ``n_ok``, ``n_failed``, ``n_resumed``, ``n_run``, ``seed``,
            ``fingerprint``, ``backend``, ``scheduler``, ``parallelism``, ``results_file`` (str or
            None), ``torn_lines_ignored``, ``duplicates_ignored``, ``wall_seconds`` [s] and
            ``failure_types`` (``{error type: count}``).
        """
        return _summary(self, _count_types(self.failures))


_SUMMARY_KEYS = ("n_cases", "n_ok", "n_failed", "n_resumed", "n_run", "seed", "fingerprint",
                 "backend", "scheduler", "parallelism", "results_file", "torn_lines_ignored",
                 "duplicates_ignored", "wall_seconds")


def _summary(sweep: Any, failure_types: dict[str, int]) -> dict[str, Any]:
    """The summary dict of a :class:`SweepResult` or a :class:`SweepSummary` (same keys)."""
    out = {k: getattr(sweep, k) for k in _SUMMARY_KEYS}
    if out["results_file"] is not None:
        out["results_file"] = os.fspath(out["results_file"])
    out["failure_types"] = dict(sorted(failure_types.items()))
    return out


def _count_types(failures: tuple[CaseOutcome, ...]) -> dict[str, int]:
    counts: dict[str, int] = {}
    for o in failures:
        key = o.error_type or "unknown"
        counts[key] = counts.get(key, 0) + 1
    return dict(sorted(counts.items()))


@dataclass(frozen=True)
class SweepSummary:
    """Counts and provenance of a sweep whose outcomes were streamed
    (:func:`gncbench.sweep.stream_sweep`), not kept.

    Attributes
    ----------
    n_cases, n_ok, n_failed : int
        Cases, cases whose function returned, cases whose function raised.
    seed : int
        Seed of the sweep.
    fingerprint : str
        SHA-256 identifying (function, seed, cases); stored in the results file header.
    backend : str
        ``"serial"``, ``"processes"`` or ``"dask"``.
    scheduler : str or None
        Dask scheduler address, for the Dask backend.
    parallelism : int
        Cases that could run at once.
    results_file : pathlib.Path or None
        The results file, if one was used.
    n_resumed, n_run : int
        Cases read back from the results file; cases run by this call.
    torn_lines_ignored, duplicates_ignored : int
        What recovery of the results file ignored.
    failure_types : dict of str to int
        Failed cases per exception type name.
    wall_seconds : float
        Wall-clock time of the call (s). Diagnostic only: excluded from equality.
    """

    n_cases: int
    n_ok: int
    n_failed: int
    seed: int
    fingerprint: str
    backend: str
    scheduler: str | None
    parallelism: int
    results_file: Path | None
    n_resumed: int
    n_run: int
    torn_lines_ignored: int = 0
    duplicates_ignored: int = 0
    failure_types: dict[str, int] = dataclasses.field(default_factory=dict)
    wall_seconds: float = dataclasses.field(default=0.0, compare=False)

    @property
    def ok(self) -> bool:
        """True if no case failed."""
        return self.n_failed == 0

    def summary(self) -> dict[str, Any]:
        """Return counts and provenance as a JSON-serialisable dict.

        Returns
        -------
        dict of str to object
            The same keys and values as :meth:`SweepResult.summary` of the same sweep.
        """
        return _summary(self, self.failure_types)
