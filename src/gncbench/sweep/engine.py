"""``run_sweep``: many independent cases, serial, in local processes or on a Dask cluster.

One engine for every study made of independent cases (Monte Carlo robustness, design maps,
flight-condition grids). A study supplies a function ``func(case, rng)`` and a list of cases;
the engine gives each case its own random stream, runs the cases where asked, records each
completed case durably in a results file, resumes a partial run, applies one failure policy,
and returns the outcomes in case order (:func:`run_sweep`) or passes each to a reducer as it
arrives (:func:`stream_sweep`).

Memory: :func:`stream_sweep` keeps no outcome. The cases ``0..N-1`` of a Monte Carlo are a
``range`` (no list), the remaining cases are cut into chunks as workers free up, at most
``TASKS_IN_FLIGHT_PER_WORKER`` chunks per worker are in flight, a resumed results file is read
one line at a time, and the cases done are one bit each (:class:`~gncbench.sweep.store.
IndexSet`). :func:`run_sweep` is :func:`stream_sweep` with a reducer that keeps every outcome.
The progress bar appears as soon as the backend is ready (and a results file to resume has been
read back), before the first case completes.

Reproducibility guarantee: with the same function, cases and seed, the outcomes are identical
bit for bit whichever backend runs them, in whatever order, in how many chunks, and whether in
one run or resumed over several: case ``i`` always draws from
``Generator(PCG64(SeedSequence(seed, spawn_key=(i,))))`` and runs with BLAS limited to one
thread. This holds for one software stack (NumPy/SciPy/BLAS build and CPU family); workers on
machines with different CPUs may take different SIMD code paths in BLAS or libm and differ in
the last bits.

Why hand-written rather than ``dask.bag``/``client.map`` alone: Dask is an optional dependency
used only for clusters, and neither it nor ``concurrent.futures`` gives per-case seeding,
durable resumable results or a failure policy that records failed cases.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import itertools
import math
import os
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

from .._validate import check_int, check_range
from ..errors import InputError
from .arguments import (
    DEFAULT_CONNECT_TIMEOUT,
    DEFAULT_SEED,
    MAX_CHUNK,
    MAX_CONNECT_TIMEOUT,
    MAX_WORKERS,
    available_cpus,
    check_cases,
    check_picklable,
    check_results_path,
    check_scheduler,
)
from .backends import Backend, Chunk, dask_backend, processes_backend, serial_backend
from .errors import ResultsFileError, SweepError
from .outcome import CaseFunction, CaseOutcome
from .result import SweepResult, SweepSummary
from .seeding import check_seed
from .store import (
    IndexSet,
    RecordScan,
    ResultsAppender,
    SweepIdentity,
    cases_digest,
    identity_mismatch,
    read_header,
    rewrite_results,
    scan_records,
    write_results,
)

__all__ = ["TARGET_CHUNK_SECONDS", "run_sweep", "stream_sweep"]

#: Automatic chunking aims at chunks of about this much work (s): long enough to amortise the
#: per-task cost (~1 ms for a Dask task, ~0.2 ms for an fsync), short enough that a killed
#: worker or an interrupted run loses little.
TARGET_CHUNK_SECONDS = 0.25


def _function_name(func: Any) -> tuple[str, bool]:
    """Return ``(name, stable)``: a name for ``func`` and whether it identifies its behaviour.

    Stable: a module-level function (``module.qualname``), a partial of one with JSON-able
    arguments (their digest is part of the name), a dataclass instance with JSON-able fields.
    Not stable: lambdas, local functions, other callable objects (their state is unknown).
    """
    if isinstance(func, functools.partial):
        inner, stable = _function_name(func.func)
        try:
            bound = cases_digest([[list(func.args), func.keywords]])
        except (TypeError, ValueError):
            return f"{inner}(partial)", False
        return f"{inner}(partial:{bound[:16]})", stable
    qualname = getattr(func, "__qualname__", None)
    if qualname is None:  # a callable object: its class and, for a dataclass, its fields
        cls = type(func)
        base = f"{cls.__module__}.{cls.__qualname__}"
        if dataclasses.is_dataclass(func):
            try:
                return f"{base}(fields:{cases_digest([func])[:16]})", True
            except (TypeError, ValueError):
                pass
        return base, False
    stable = "<lambda>" not in qualname and "<locals>" not in qualname
    return f"{getattr(func, '__module__', None)}.{qualname}", stable


# ---------------------------------------------------------------------------------------------
# Results file


def _check_previous(path: Path, identity: SweepIdentity, resume: bool) -> bool:
    """Whether ``path`` holds a results file of this sweep to resume (its header checked)."""
    if not path.exists():
        return False
    if not resume:
        raise InputError("results_file", os.fspath(path), "a file that does not exist yet",
                         "it exists; resume it (resume=True / --resume) or choose another file")
    header = read_header(path)
    diff = identity_mismatch(header, identity)
    if diff:
        raise ResultsFileError(
            "results_file", os.fspath(path), "a results file of this same sweep",
            "it was written by a different sweep (differs in " + ", ".join(diff) + ")",
        )
    return True


def _writing(path: Path, write: Callable[[], Any]) -> None:
    """Run ``write`` (a write of the results file); an OSError names the file."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write()
    except OSError as exc:
        raise InputError("results_file", os.fspath(path), "a writable file path",
                         str(exc)) from None


# ---------------------------------------------------------------------------------------------
# Chunking


class _Chunker:
    """Cut the remaining cases into chunks, sized from the measured time per case.

    Until a case has been timed, chunks hold one case; then about ``TARGET_CHUNK_SECONDS`` of
    work, never more than a fair share of what remains per worker. Chunking changes no
    result (each case has its own stream), only overheads. The cases are drawn from an
    iterator as chunks are cut: no list of the remaining cases is ever built.
    """

    def __init__(self, items: Iterator[tuple[int, Any]], n_items: int, parallelism: int,
                 fixed: int | None):
        self._items = items
        self._left = n_items
        self._parallelism = parallelism
        self._fixed = fixed
        self._seconds = 0.0
        self._timed = 0

    def observe(self, outcomes: list[CaseOutcome]) -> None:
        self._seconds += sum(o.seconds for o in outcomes)
        self._timed += len(outcomes)

    def _size(self) -> int:
        if self._fixed is not None:
            return self._fixed
        if self._timed == 0:
            return 1
        per_case = max(self._seconds / self._timed, 1e-6)
        fair = math.ceil(self._left / self._parallelism)
        return max(1, min(round(TARGET_CHUNK_SECONDS / per_case), fair, MAX_CHUNK))

    def __iter__(self) -> Iterator[Chunk]:
        while self._left > 0:
            chunk = list(itertools.islice(self._items, self._size()))
            if not chunk:
                return
            self._left -= len(chunk)
            yield chunk


# ---------------------------------------------------------------------------------------------
# The engine


@dataclasses.dataclass(frozen=True)
class _Plan:
    """The checked arguments of a sweep and its identity (what runs, where, into which file)."""

    func: CaseFunction
    cases: Sequence[Any]
    seed: int
    kind: str
    address: str | None
    workers: int | None
    connect_timeout: float
    chunk_size: int | None
    path: Path | None
    resume: bool
    retry_failed: bool
    progress: bool
    identity: SweepIdentity


def _plan(func: CaseFunction, cases: Any, *, seed: int, scheduler: str | None,
          workers: int | None, results_file: Any, resume: bool, retry_failed: bool,
          progress: bool, connect_timeout: float, chunk_size: int | None,
          name: str | None) -> _Plan:
    """Check every argument of a sweep (nothing is run or written); errors name them."""
    if not callable(func):
        raise InputError("func", func, "a callable func(case, rng)")
    case_list = check_cases(cases)
    seed = check_seed(seed)
    if workers is not None:
        workers = check_int("workers", workers, 1, MAX_WORKERS)
    if chunk_size is not None:
        chunk_size = check_int("chunk_size", chunk_size, 1, MAX_CHUNK)
    connect_timeout = check_range("connect_timeout", connect_timeout, 0.0, MAX_CONNECT_TIMEOUT,
                                  lo_open=True)
    for flag, value in (("resume", resume), ("retry_failed", retry_failed),
                        ("progress", progress)):
        if not isinstance(value, bool):
            raise InputError(flag, value, "True or False")
    kind, address = check_scheduler(scheduler, workers)
    path = check_results_path(results_file)
    if name is not None and (not isinstance(name, str) or not name.strip()):
        raise InputError("name", name, "a non-empty string naming the case function")
    if name is not None:  # the caller's name: no digest of the function's arguments
        fn_name = name
    else:
        fn_name, stable = _function_name(func)
        if path is not None and not stable:
            raise InputError("name", None, "a string naming the case function",
                             f"{fn_name} does not identify what it computes (a lambda, "
                             "local function, callable object or partial with non-JSON "
                             "arguments); pass name= to use a results file")
    try:
        digest = cases_digest(case_list)
    except (TypeError, ValueError) as exc:
        raise InputError("cases", f"<{len(case_list)} cases>",
                         "cases with a JSON form (numbers, strings, lists, dicts, dataclasses)",
                         str(exc)) from None
    if kind == "processes":
        check_picklable(func, case_list)
    identity = SweepIdentity(fn_name, seed, len(case_list), digest)
    return _Plan(func, case_list, seed, kind, address, workers, connect_timeout, chunk_size,
                 path, resume, retry_failed, progress, identity)


class _Tally:
    """Counts of the outcomes passed on so far (ok, failed, failures per type)."""

    def __init__(self) -> None:
        self.n_ok = 0
        self.n_failed = 0
        self.failure_types: dict[str, int] = {}

    def count(self, o: CaseOutcome) -> None:
        if o.ok:
            self.n_ok += 1
            return
        self.n_failed += 1
        key = o.error_type or "unknown"
        self.failure_types[key] = self.failure_types.get(key, 0) + 1


def _stream(plan: _Plan, consume: Callable[[CaseOutcome], None]) -> SweepSummary:
    """Run the planned sweep, passing every outcome to ``consume`` once; keep none."""
    t_start = time.perf_counter()
    n_cases = len(plan.cases)
    path = plan.path
    resuming = path is not None and _check_previous(path, plan.identity, plan.resume)
    done = IndexSet(n_cases)
    tally = _Tally()
    with _open_backend(plan.kind, plan.address, plan.workers, plan.connect_timeout) as backend:
        scan = None
        dropped = 0
        if resuming:  # read and checked whole before the bar: a corrupt file is one line
            assert path is not None
            scan, dropped = _resume(path, n_cases, plan.retry_failed, done, tally, consume)
            if plan.progress:
                print(f"sweep: resuming {os.fspath(path)}: {len(done)} of {n_cases} cases "
                      "already done", file=sys.stderr)
        n_resumed = len(done)
        if path is not None and (scan is None or not scan.ends_cleanly or scan.duplicates
                                 or dropped):
            if scan is None:
                _writing(path, lambda: write_results(path, plan.identity))
            else:
                keep = _successes if dropped else None  # failures dropped: they rerun
                _writing(path, lambda: rewrite_results(path, plan.identity, keep))
        remaining = n_cases - n_resumed
        bar = _progress_bar(plan.progress, n_cases, n_resumed, backend.kind)
        try:
            if tally.n_failed:
                bar.set_postfix(failed=tally.n_failed)
            if remaining:
                _execute(backend, plan, done, tally, consume, bar)
        finally:
            bar.close()
        if len(done) != n_cases:  # a backend bug, never silently accepted
            raise SweepError(f"sweep finished with {n_cases - len(done)} cases without an "
                             "outcome")
    return SweepSummary(
        n_cases=n_cases, n_ok=tally.n_ok, n_failed=tally.n_failed, seed=plan.seed,
        fingerprint=plan.identity.fingerprint, backend=backend.kind,
        scheduler=backend.address, parallelism=backend.parallelism, results_file=path,
        n_resumed=n_resumed, n_run=remaining,
        torn_lines_ignored=int(scan.torn_tail) if scan else 0,
        duplicates_ignored=scan.duplicates if scan else 0,
        failure_types=dict(sorted(tally.failure_types.items())),
        wall_seconds=time.perf_counter() - t_start,
    )


def _successes(o: CaseOutcome) -> bool:
    """The records a rewrite keeps when the failed cases run again."""
    return o.ok


def _resume(path: Path, n_cases: int, retry_failed: bool, done: IndexSet, tally: _Tally,
            consume: Callable[[CaseOutcome], None]) -> tuple[RecordScan, int]:
    """Pass the recorded outcomes on (one line in memory at a time); return the scan and the
    number of failed records dropped to be run again."""
    dropped = 0

    def take(o: CaseOutcome) -> None:
        nonlocal dropped
        if retry_failed and not o.ok:
            dropped += 1
            return
        done.add(o.index)
        tally.count(o)
        consume(o)

    return scan_records(path, n_cases, take), dropped


def _progress_bar(progress: bool, n_cases: int, n_done: int, kind: str) -> Any:
    """The sweep's progress bar on standard error, shown at once at ``n_done`` of
    ``n_cases`` (disabled: a no-op object, no output)."""
    from tqdm import tqdm  # here: importing gncbench.sweep loads no progress-bar library

    return tqdm(total=n_cases, initial=n_done, disable=not progress, file=sys.stderr,
                unit="case", desc=f"sweep ({kind})", dynamic_ncols=True)


def run_sweep(
    func: CaseFunction,
    cases: Any,
    *,
    seed: int = DEFAULT_SEED,
    scheduler: str | None = None,
    workers: int | None = None,
    results_file: str | os.PathLike[str] | None = None,
    resume: bool = True,
    retry_failed: bool = False,
    progress: bool = True,
    connect_timeout: float = DEFAULT_CONNECT_TIMEOUT,
    chunk_size: int | None = None,
    name: str | None = None,
) -> SweepResult:
    """Run ``func(case, rng)`` on every case; return the outcomes in case order.

    Every outcome is held in memory; for a sweep too large for that, reduce the outcomes as
    they arrive with :func:`stream_sweep` (same arguments, same outcomes).

    Parameters
    ----------
    func : callable
        ``func(case, rng) -> result``. ``rng`` is the case's own
        :class:`numpy.random.Generator` (:func:`gncbench.sweep.case_rng` of ``(seed, i)``);
        the function must draw all its randomness from it. The result must have a JSON form
        (numbers, strings, lists, dicts, numpy arrays/scalars, dataclasses); it is returned in
        that form. For the ``"processes"`` backend ``func`` must be picklable (defined at
        module level); Dask also accepts closures.
    cases : sequence or int
        The cases (any objects with a JSON form, e.g. dicts of parameters), or a number ``N``
        meaning the cases ``0, 1, ..., N-1`` (a Monte Carlo whose samples differ only by their
        random stream). ``1 <= N <= MAX_CASES``.
    seed : int, optional
        Seed of the sweep, ``0 <= seed <= 2**128 - 1``. Default :data:`DEFAULT_SEED`.
    scheduler : {None, "serial", "processes"} or str, optional
        Where the cases run: ``"serial"`` (this process), ``"processes"`` (local worker
        processes), or the address ``"tcp://HOST:PORT"`` of a Dask scheduler. ``None`` (the
        default) means ``"processes"`` if more than one worker is available, else
        ``"serial"``.
    workers : int, optional
        Number of local worker processes, ``1 <= workers <= MAX_WORKERS``; default: the CPUs
        available to this process. Ignored by the serial and Dask backends (a cluster's size
        is set by the ``dask worker`` processes it has).
    results_file : path-like, optional
        JSON Lines file recording every completed case durably (see
        :mod:`gncbench.sweep.store`). If it exists and ``resume`` is true, the sweep resumes
        from it (only missing cases run); a file of another sweep is refused.
    resume : bool, optional
        Continue an existing ``results_file`` (default). If false, an existing file is an
        error: a results file is never overwritten.
    retry_failed : bool, optional
        On resume, run the cases recorded as failed again (default false: a failure is a
        deterministic result of the case and its stream, and is kept).
    progress : bool, optional
        Show a progress bar on standard error (default true).
    connect_timeout : float, optional
        Seconds to wait for the Dask scheduler, then again for its first worker (s);
        ``0 < connect_timeout <= 600``. Default :data:`DEFAULT_CONNECT_TIMEOUT` (10 s).
    chunk_size : int, optional
        Cases per task (and per durable write). Default: automatic, about
        :data:`TARGET_CHUNK_SECONDS` of work per chunk from the measured time per case.
    name : str, optional
        Name of the case function stored in the results file's fingerprint. Default:
        ``module.qualname`` of ``func``. Give one for lambdas and local functions, and change
        it (e.g. add a version) when the function's behaviour changes, so that results of
        the old code are not resumed by the new one.

    Returns
    -------
    SweepResult
        One :class:`~gncbench.sweep.CaseOutcome` per case, in case order, with counts
        (``n_ok``, ``n_failed``, ``n_resumed``, ``n_run``) and provenance.

    Raises
    ------
    InputError
        A parameter out of range; ``results_file`` not writable or existing with
        ``resume=False``.
    ResultsFileError
        ``results_file`` is corrupt or belongs to another sweep (an :class:`InputError`).
    SchedulerUnreachableError
        No Dask scheduler with a worker answered within ``connect_timeout`` (an
        :class:`InputError`).
    SweepError
        The machinery failed mid-run (local worker processes died more than
        ``MAX_POOL_RESTARTS`` times, a task killed Dask workers repeatedly, the scheduler was
        lost);
        completed cases are in the results file.
    KeyboardInterrupt
        Propagated after the cases completed so far have been recorded.

    Notes
    -----
    Failure policy: a case whose function raises an ``Exception`` is recorded as failed with
    ``"Type: message"``; the sweep continues and :attr:`SweepResult.n_failed` counts them.
    Nothing is dropped: a completed sweep has exactly one outcome per case.

    Examples
    --------
    >>> res = run_sweep(lambda case, rng: case * rng.random(), [1.0, 2.0], seed=3,
    ...                 scheduler="serial", progress=False)
    >>> res.n_ok, res.n_failed
    (2, 0)
    >>> res.values == run_sweep(lambda case, rng: case * rng.random(), [1.0, 2.0], seed=3,
    ...                         scheduler="serial", progress=False).values
    True
    """
    plan = _plan(func, cases, seed=seed, scheduler=scheduler, workers=workers,
                 results_file=results_file, resume=resume, retry_failed=retry_failed,
                 progress=progress, connect_timeout=connect_timeout, chunk_size=chunk_size,
                 name=name)
    slots: list[CaseOutcome | None] = [None] * len(plan.cases)

    def keep(o: CaseOutcome) -> None:
        slots[o.index] = o

    summ = _stream(plan, keep)
    outcomes = tuple(o for o in slots if o is not None)
    return SweepResult(
        outcomes=outcomes,
        cases=tuple(plan.cases),
        seed=summ.seed,
        fingerprint=summ.fingerprint,
        backend=summ.backend,
        scheduler=summ.scheduler,
        parallelism=summ.parallelism,
        results_file=summ.results_file,
        n_resumed=summ.n_resumed,
        n_run=summ.n_run,
        torn_lines_ignored=summ.torn_lines_ignored,
        duplicates_ignored=summ.duplicates_ignored,
        wall_seconds=summ.wall_seconds,
    )


def stream_sweep(
    func: CaseFunction,
    cases: Any,
    consume: Callable[[CaseOutcome], None],
    *,
    seed: int = DEFAULT_SEED,
    scheduler: str | None = None,
    workers: int | None = None,
    results_file: str | os.PathLike[str] | None = None,
    resume: bool = True,
    retry_failed: bool = False,
    progress: bool = True,
    connect_timeout: float = DEFAULT_CONNECT_TIMEOUT,
    chunk_size: int | None = None,
    name: str | None = None,
) -> SweepSummary:
    """Run ``func(case, rng)`` on every case, passing each outcome to ``consume``; keep none.

    The same sweep as :func:`run_sweep` (same arguments, streams, results file, resume,
    failure policy and errors), for sweeps too large to hold: the memory it takes does not
    grow with the number of cases, apart from one bit per case marking those done. The
    outcomes reach ``consume`` in no fixed order (the recorded ones first when resuming, then
    each chunk as it completes), once each, in this process; a reduction that must not depend
    on the backend has to be independent of that order (counts, extremes with ties broken by
    the case index, or data stored by case index).

    Parameters
    ----------
    func : callable
        ``func(case, rng) -> result``, as for :func:`run_sweep`.
    cases : sequence or int
        The cases, or a number ``N`` of cases (then no list of them is built).
    consume : callable
        ``consume(outcome)`` with a :class:`~gncbench.sweep.CaseOutcome`, called once per case.
        An exception it raises stops the sweep (the outcomes recorded before it are kept in
        the results file); if the sweep fails, ``consume`` may have seen part of the
        outcomes.
    seed, scheduler, workers, results_file, resume : optional
        As for :func:`run_sweep`.
    retry_failed, progress, connect_timeout, chunk_size, name : optional
        As for :func:`run_sweep`.

    Returns
    -------
    SweepSummary
        Counts and provenance (:meth:`SweepSummary.summary` equals
        :meth:`SweepResult.summary` of the same sweep).

    Raises
    ------
    InputError, ResultsFileError, SchedulerUnreachableError, SweepError, KeyboardInterrupt
        As for :func:`run_sweep`.

    Examples
    --------
    >>> total = []
    >>> summ = stream_sweep(lambda case, rng: case + 1, 4, lambda o: total.append(o.value),
    ...                     scheduler="serial", progress=False)
    >>> summ.n_ok, sorted(total)
    (4, [1, 2, 3, 4])
    """
    if not callable(consume):
        raise InputError("consume", consume, "a callable consume(outcome)")
    plan = _plan(func, cases, seed=seed, scheduler=scheduler, workers=workers,
                 results_file=results_file, resume=resume, retry_failed=retry_failed,
                 progress=progress, connect_timeout=connect_timeout, chunk_size=chunk_size,
                 name=name)
    return _stream(plan, consume)


def _open_backend(kind: str, address: str | None, workers: int | None,
                  connect_timeout: float) -> Any:
    if kind == "dask" and address is not None:
        return dask_backend(address, connect_timeout)
    if kind == "processes":
        return contextlib.nullcontext(processes_backend(workers or available_cpus()))
    return contextlib.nullcontext(serial_backend())


def _execute(backend: Backend, plan: _Plan, done: IndexSet, tally: _Tally,
             consume: Callable[[CaseOutcome], None], bar: Any) -> None:
    """Run the cases not yet done; record, count and pass on each outcome once."""
    cases = plan.cases
    remaining = len(cases) - len(done)
    items = ((i, cases[i]) for i in done.missing())
    chunker = _Chunker(items, remaining, backend.parallelism, plan.chunk_size)
    appender = ResultsAppender(plan.path) if plan.path is not None else None
    try:
        for outcomes in backend.run(plan.func, chunker, plan.seed):
            fresh = [o for o in outcomes if o.index not in done]  # never count a case twice
            if appender is not None:
                appender.append(fresh)
            before = tally.n_failed
            for o in fresh:
                done.add(o.index)
                tally.count(o)
                consume(o)
            chunker.observe(outcomes)
            if tally.n_failed != before:
                bar.set_postfix(failed=tally.n_failed, refresh=False)
            bar.update(len(fresh))
    finally:
        if appender is not None:
            appender.close()
