"""``run_sweep``: many independent cases, serial, in local processes or on a Dask cluster.

One engine for every study made of independent cases (Monte Carlo robustness, design maps,
flight-condition grids). A study supplies a function ``func(case, rng)`` and a list of cases;
the engine gives each case its own random stream, runs the cases where asked, records each
completed case durably in a results file, resumes a partial run, applies one failure policy,
and returns the outcomes in case order.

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
import math
import os
import sys
import time
from collections.abc import Iterator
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
from .result import SweepResult
from .seeding import check_seed
from .store import (
    ResultsAppender,
    StoredResults,
    SweepIdentity,
    cases_digest,
    identity_mismatch,
    read_results,
    write_results,
)

__all__ = ["TARGET_CHUNK_SECONDS", "run_sweep"]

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


def _load_previous(path: Path, identity: SweepIdentity, resume: bool) -> StoredResults | None:
    if not path.exists():
        return None
    if not resume:
        raise InputError("results_file", os.fspath(path), "a file that does not exist yet",
                         "it exists; resume it (resume=True / --resume) or choose another file")
    stored = read_results(path)
    diff = identity_mismatch(stored.header, identity)
    if diff:
        raise ResultsFileError(
            "results_file", os.fspath(path), "a results file of this same sweep",
            "it was written by a different sweep (differs in " + ", ".join(diff) + ")",
        )
    return stored


def _write(path: Path, identity: SweepIdentity, outcomes: list[CaseOutcome]) -> None:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_results(path, identity, outcomes)
    except OSError as exc:
        raise InputError("results_file", os.fspath(path), "a writable file path",
                         str(exc)) from None


# ---------------------------------------------------------------------------------------------
# Chunking


class _Chunker:
    """Cut the remaining cases into chunks, sized from the measured time per case.

    Until a case has been timed, chunks hold one case; then about ``TARGET_CHUNK_SECONDS`` of
    work, never more than a fair share of what remains per worker. Chunking changes no
    result (each case has its own stream), only overheads.
    """

    def __init__(self, items: list[tuple[int, Any]], parallelism: int, fixed: int | None):
        self._items = items
        self._next = 0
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
        fair = math.ceil((len(self._items) - self._next) / self._parallelism)
        return max(1, min(round(TARGET_CHUNK_SECONDS / per_case), fair, MAX_CHUNK))

    def __iter__(self) -> Iterator[Chunk]:
        while self._next < len(self._items):
            size = self._size()
            chunk = self._items[self._next:self._next + size]
            self._next += len(chunk)
            yield chunk


# ---------------------------------------------------------------------------------------------
# The engine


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
    t_start = time.perf_counter()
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
    fn_name, stable = _function_name(func)
    if name is not None:
        fn_name = name
    elif path is not None and not stable:
        raise InputError("name", None, "a string naming the case function",
                         f"{fn_name} does not identify what it computes (a lambda, local "
                         "function, callable object or partial with non-JSON arguments); "
                         "pass name= to use a results file")
    try:
        digest = cases_digest(case_list)
    except (TypeError, ValueError) as exc:
        raise InputError("cases", f"<{len(case_list)} cases>",
                         "cases with a JSON form (numbers, strings, lists, dicts, dataclasses)",
                         str(exc)) from None
    if kind == "processes":
        check_picklable(func, case_list)
    identity = SweepIdentity(fn_name, seed, len(case_list), digest)

    stored = None if path is None else _load_previous(path, identity, resume)
    done: dict[int, CaseOutcome] = {} if stored is None else dict(stored.outcomes)
    dropped = 0
    if retry_failed:
        failed = [i for i, o in done.items() if not o.ok]
        for i in failed:
            del done[i]
        dropped = len(failed)
    n_resumed = len(done)
    remaining = [(i, case_list[i]) for i in range(len(case_list)) if i not in done]

    with _open_backend(kind, address, workers, connect_timeout) as backend:
        if path is not None and (stored is None or not stored.ends_cleanly
                                 or stored.duplicates or dropped):
            _write(path, identity, [done[i] for i in sorted(done)])
        if remaining:
            _execute(backend, func, seed, remaining, chunk_size, path, done, n_resumed,
                     len(case_list), progress, stored is not None)

    return SweepResult(
        outcomes=tuple(done[i] for i in range(len(case_list))),
        cases=tuple(case_list),
        seed=seed,
        fingerprint=identity.fingerprint,
        backend=backend.kind,
        scheduler=backend.address,
        parallelism=backend.parallelism,
        results_file=path,
        n_resumed=n_resumed,
        n_run=len(remaining),
        torn_lines_ignored=int(stored.torn_tail) if stored else 0,
        duplicates_ignored=stored.duplicates if stored else 0,
        wall_seconds=time.perf_counter() - t_start,
    )


def _open_backend(kind: str, address: str | None, workers: int | None,
                  connect_timeout: float) -> Any:
    if kind == "dask" and address is not None:
        return dask_backend(address, connect_timeout)
    if kind == "processes":
        return contextlib.nullcontext(processes_backend(workers or available_cpus()))
    return contextlib.nullcontext(serial_backend())


def _execute(backend: Backend, func: CaseFunction, seed: int, remaining: list[tuple[int, Any]],
             chunk_size: int | None, path: Path | None, done: dict[int, CaseOutcome],
             n_resumed: int, n_cases: int, progress: bool, resuming: bool) -> None:
    from tqdm import tqdm  # here: importing gncbench.sweep loads no progress-bar library

    if progress and resuming and path is not None:
        print(f"sweep: resuming {os.fspath(path)}: {n_resumed} of {n_cases} cases already done",
              file=sys.stderr)
    chunker = _Chunker(remaining, backend.parallelism, chunk_size)
    failed = sum(not o.ok for o in done.values())
    appender = ResultsAppender(path) if path is not None else None
    bar = tqdm(total=n_cases, initial=n_resumed, disable=not progress, file=sys.stderr,
               unit="case", desc=f"sweep ({backend.kind})", dynamic_ncols=True)
    try:
        for outcomes in backend.run(func, chunker, seed):
            fresh = [o for o in outcomes if o.index not in done]  # never count a case twice
            if appender is not None:
                appender.append(fresh)
            for o in fresh:
                done[o.index] = o
            chunker.observe(outcomes)
            new_failed = sum(not o.ok for o in fresh)
            if new_failed:
                failed += new_failed
                bar.set_postfix(failed=failed, refresh=False)
            bar.update(len(fresh))
    finally:
        bar.close()
        if appender is not None:
            appender.close()
    missing = n_cases - len(done)
    if missing:  # a backend bug, never silently accepted
        raise SweepError(f"sweep finished with {missing} cases without an outcome")

