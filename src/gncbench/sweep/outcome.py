"""Running one case: its random stream, the failure policy, and the JSON form of its result.

This module is what executes on the workers (a local process or a Dask worker), so it is kept
small and imports neither Dask nor tqdm.

Failure policy
--------------
A case whose function raises an :class:`Exception` (including
:class:`~gncbench.errors.ConvergenceError`) is recorded as *failed* with the exception's type
and message; the sweep goes on and reports how many failed. A result that cannot be
represented as JSON is a failure of that case too. :class:`BaseException` that is not an
``Exception`` (``KeyboardInterrupt``, ``SystemExit``) is not a case failure: it stops the sweep,
and every case completed before it is kept in the results file.

Every successful result is normalised to its JSON form (:func:`gncbench._io.to_jsonable`:
numpy arrays and tuples become lists, numpy scalars Python numbers, dataclasses dicts,
non-finite floats ``None``), so a result is the same object whether it was just computed or
read back from a results file. Finite floats survive the JSON round trip exactly (Python writes
the shortest repr that reads back to the same double).
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from .._io import to_jsonable
from .seeding import case_rng

__all__ = ["CaseFunction", "CaseOutcome", "run_case", "run_chunk"]

#: Signature of a case function: ``func(case, rng) -> JSON-serialisable result``.
CaseFunction = Callable[[Any, Any], Any]


@dataclass(frozen=True)
class CaseOutcome:
    """What happened to one case.

    Attributes
    ----------
    index : int
        Zero-based position of the case in the sweep's case list.
    ok : bool
        True if the function returned; False if it raised (see the failure policy).
    value : object
        JSON form of the returned result; ``None`` for a failed case.
    error : str or None
        ``"ExceptionType: message"`` of a failed case, else ``None``.
    error_type : str or None
        Name of the exception class of a failed case, else ``None``.
    seconds : float
        Wall-clock time of the case (s). Diagnostic only: excluded from equality.
    """

    index: int
    ok: bool
    value: Any
    error: str | None = None
    error_type: str | None = None
    seconds: float = field(default=0.0, compare=False)

    def to_record(self) -> dict[str, Any]:
        """Return the JSON record written to the results file.

        Returns
        -------
        dict of str to object
            ``index``, ``ok``, ``value``, ``error``, ``error_type`` and ``seconds`` (the case's
            run time [s], rounded to the microsecond).
        """
        return {
            "index": self.index,
            "ok": self.ok,
            "value": self.value,
            "error": self.error,
            "error_type": self.error_type,
            "seconds": round(self.seconds, 6),
        }


def _json_form(value: Any) -> Any:
    return json.loads(json.dumps(to_jsonable(value), allow_nan=False))


def run_case(func: CaseFunction, case: Any, seed: int, index: int) -> CaseOutcome:
    """Run ``func(case, rng)`` with the case's own generator and apply the failure policy.

    Parameters
    ----------
    func : callable
        ``func(case, rng)``; ``rng`` is :func:`gncbench.sweep.case_rng` ``(seed, index)``.
    case : object
        The case, as given in the sweep's case list.
    seed : int
        Seed of the sweep.
    index : int
        Position of the case in the case list.

    Returns
    -------
    CaseOutcome
        The JSON form of the result, or the error of a failed case.
    """
    rng = case_rng(seed, index)
    t0 = time.perf_counter()
    try:
        raw = func(case, rng)
    except Exception as exc:  # the failure policy: record, do not drop, do not stop
        return CaseOutcome(index, False, None, f"{type(exc).__name__}: {exc}",
                           type(exc).__name__, time.perf_counter() - t0)
    try:
        value = _json_form(raw)
    except (TypeError, ValueError) as exc:
        return CaseOutcome(index, False, None, f"result is not JSON-serialisable: {exc}",
                           "TypeError", time.perf_counter() - t0)
    return CaseOutcome(index, True, value, None, None, time.perf_counter() - t0)


def run_chunk(
    func: CaseFunction, items: Sequence[tuple[int, Any]], seed: int
) -> list[CaseOutcome]:
    """Run a chunk of ``(index, case)`` pairs (the task a worker executes).

    The BLAS thread pools are left alone: a worker process or a Dask worker has them limited
    to :data:`~gncbench._blas.BLAS_THREADS` threads once, when it starts
    (:mod:`gncbench.sweep.backends`).

    Parameters
    ----------
    func : callable
        ``func(case, rng)``.
    items : sequence of (int, object)
        ``(index, case)`` pairs: the case's position in the case list and the case.
    seed : int
        Seed of the sweep.

    Returns
    -------
    list of CaseOutcome
        One outcome per pair, in order.
    """
    return [run_case(func, case, seed, index) for index, case in items]
