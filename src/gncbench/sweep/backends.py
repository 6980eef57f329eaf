"""Where the cases run: in this process, in local worker processes, or on a Dask cluster.

Each backend takes an iterator of *chunks* (lists of ``(index, case)`` pairs), pulls chunks
as workers free up (a bounded window, so a million cases are never all submitted at once) and
yields the outcomes of each completed chunk, in completion order. Results do not depend on
the backend: every case draws from its own stream (:mod:`.seeding`), and the workers the
backends own run with BLAS limited to :data:`~gncbench._blas.BLAS_THREADS` thread: a local
worker process from its start (:func:`init_worker_process`), a Dask worker while the sweep's
client is connected (a worker plugin). The serial backend runs in the caller's process and
leaves its thread pools alone: the caller owns them (the ``gncbench`` command line limits them;
a library user wraps the call in ``threadpoolctl.threadpool_limits(1)``).

Why ``concurrent.futures`` for local processes rather than a local Dask cluster: it is in the
standard library, starts faster, and keeps Dask an optional dependency imported only when a
scheduler address is given. Worker processes are started with ``spawn``: forking a parent
that already runs threads (the progress bar, BLAS) is unsafe.
"""

from __future__ import annotations

import contextlib
import logging
import multiprocessing
import re
import uuid
import warnings
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, CancelledError, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import Any

from .._blas import BLAS_THREADS, blas_threads
from ..errors import InputError
from .errors import SchedulerUnreachableError, SweepError
from .outcome import CaseFunction, CaseOutcome, run_chunk

__all__ = [
    "DASK_ADDRESS_PATTERN",
    "MAX_POOL_RESTARTS",
    "TASKS_IN_FLIGHT_PER_WORKER",
    "Backend",
    "Chunk",
    "check_dask_address",
    "dask_backend",
    "init_worker_process",
    "processes_backend",
    "quiet_dask_logs",
    "serial_backend",
]

Chunk = list[tuple[int, Any]]

#: Chunks kept queued per worker: enough that a worker never waits for the client, few enough
#: that an interrupted run has little work in flight.
TASKS_IN_FLIGHT_PER_WORKER = 2

#: Restarts of the local process pool allowed in one run after a worker process died (the
#: role of Dask's ``distributed.scheduler.allowed-failures``, whose default is also 3).
MAX_POOL_RESTARTS = 3

#: Accepted scheduler addresses: what ``dask scheduler`` prints ("Scheduler at: tcp://h:p").
#: Only plain TCP: TLS needs a security configuration this engine does not manage.
DASK_ADDRESS_PATTERN = re.compile(r"^tcp://(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.\-]+):(\d{1,5})$")


@dataclass(frozen=True)
class Backend:
    """A way of running chunks of cases.

    Attributes
    ----------
    kind : str
        ``"serial"``, ``"processes"`` or ``"dask"``.
    parallelism : int
        Number of cases that can run at once (worker processes, or Dask worker threads).
    address : str or None
        Scheduler address of the Dask backend.
    run : callable
        ``run(func, chunks, seed)`` yields the list of outcomes of each completed chunk.
    """

    kind: str
    parallelism: int
    address: str | None
    run: Callable[[CaseFunction, Iterable[Chunk], int], Iterator[list[CaseOutcome]]]


def serial_backend() -> Backend:
    """Run every case in this process, in order (BLAS threads as the caller set them).

    Returns
    -------
    Backend
        A ``"serial"`` backend of parallelism 1.
    """

    def run(func: CaseFunction, chunks: Iterable[Chunk], seed: int) -> Iterator[list[CaseOutcome]]:
        for chunk in chunks:
            yield run_chunk(func, chunk, seed)

    return Backend("serial", 1, None, run)


def init_worker_process() -> None:
    """Initialise a local worker process: BLAS limited to :data:`BLAS_THREADS` for its life.

    The sweep starts and owns the process, so the limit is never undone (the process ends
    with the pool).
    """
    blas_threads(BLAS_THREADS)


def processes_backend(workers: int) -> Backend:
    """Run cases in ``workers`` local processes (started with ``spawn``; none if nothing runs).

    A worker process that dies (killed, out of memory, a crash in compiled code) breaks a
    ``ProcessPoolExecutor`` for good; the backend then starts a new pool and reruns the chunks
    that had not finished (results that had arrived are kept, nothing runs twice into the
    results), like Dask does for a lost worker. After :data:`MAX_POOL_RESTARTS` restarts in
    one run it raises :class:`SweepError` naming the cases that were in flight, since a case
    that kills its process every time would otherwise loop forever.

    Parameters
    ----------
    workers : int
        Number of worker processes [count, >= 1].

    Returns
    -------
    Backend
        A ``"processes"`` backend of parallelism ``workers``.
    """

    def run(func: CaseFunction, chunks: Iterable[Chunk], seed: int) -> Iterator[list[CaseOutcome]]:
        source = iter(chunks)
        window = TASKS_IN_FLIGHT_PER_WORKER * workers
        ctx = multiprocessing.get_context("spawn")
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=ctx,
                                   initializer=init_worker_process)
        pending: dict[Future[list[CaseOutcome]], Chunk] = {}
        retry: list[Chunk] = []
        restarts = 0

        def refill() -> bool:
            """Submit chunks up to the window; return True if the pool turned out broken."""
            while len(pending) < window:
                chunk = retry.pop() if retry else next(source, None)
                if chunk is None:
                    return False
                try:
                    pending[pool.submit(run_chunk, func, chunk, seed)] = chunk
                except BrokenProcessPool:  # the death was noticed between wait and submit
                    retry.append(chunk)
                    return True
            return False

        try:
            broken = refill()
            while pending or broken:
                if not broken:
                    done, _ = wait(list(pending), return_when=FIRST_COMPLETED)
                    for fut in done:
                        chunk = pending.pop(fut)
                        try:
                            outcomes = fut.result()
                        except BrokenProcessPool:
                            retry.append(chunk)
                            broken = True
                            continue
                        yield outcomes
                if broken:
                    wait(list(pending))  # a dead pool fails all its other futures at once
                    for fut, chunk in list(pending.items()):
                        try:
                            outcomes = fut.result()
                        except BrokenProcessPool:
                            retry.append(chunk)
                            continue
                        yield outcomes
                    pending.clear()
                    restarts += 1
                    if restarts > MAX_POOL_RESTARTS:
                        cases = sorted(i for chunk in retry for i, _ in chunk)
                        raise SweepError(
                            f"local worker processes died {restarts} times; cases in flight "
                            f"at the last death: {cases}. Completed cases are kept in the "
                            "results file; run the sweep again to resume"
                        )
                    pool.shutdown(wait=True, cancel_futures=True)
                    pool = ProcessPoolExecutor(max_workers=workers, mp_context=ctx,
                                               initializer=init_worker_process)
                broken = refill()
        finally:
            pool.shutdown(wait=True, cancel_futures=True)

    return Backend("processes", workers, None, run)


def check_dask_address(address: str, parameter: str = "scheduler") -> str:
    """Return ``address`` if it looks like ``tcp://host:port`` with ``1 <= port <= 65535``.

    Parameters
    ----------
    address : str
        The address to check.
    parameter : str
        Parameter name used in the error message.

    Returns
    -------
    str
        ``address``.
    """
    m = DASK_ADDRESS_PATTERN.match(address)
    if m is None or not 1 <= int(m.group(2)) <= 65535:
        raise InputError(parameter, address,
                         "'serial', 'processes' or a Dask scheduler address tcp://HOST:PORT")
    return address


@contextlib.contextmanager
def dask_backend(address: str, connect_timeout: float) -> Iterator[Backend]:
    """Connect to the Dask scheduler at ``address``; yield a backend running tasks there.

    Parameters
    ----------
    address : str
        ``tcp://host:port`` of a running ``dask scheduler``.
    connect_timeout : float
        Seconds to wait for the connection, and then again for at least one worker (s).

    Yields
    ------
    Backend
        A ``"dask"`` backend whose parallelism is the scheduler's worker threads at connection;
        the client is closed when the block ends.

    Raises
    ------
    SchedulerUnreachableError
        No scheduler answered, or it had no worker, within ``connect_timeout``.
    InputError
        Dask is not installed.

    Notes
    -----
    A worker that dies mid-task is handled by Dask: the scheduler reruns its tasks on the
    other workers (the results are the same, since a case's stream depends only on the seed
    and its index), and the client records each chunk once, when its result arrives. A task
    that kills workers repeatedly (Dask's ``allowed-failures``, 3 by default) raises
    :class:`SweepError`, as does losing the scheduler.
    """
    try:
        import distributed
    except ImportError:
        raise InputError("scheduler", address, "'serial' or 'processes'",
                         "Dask is not installed: pip install 'dask[distributed]'") from None
    allowed = "the address of a running Dask scheduler with at least one worker"
    try:
        client = distributed.Client(address, timeout=connect_timeout, set_as_default=False)
    except (OSError, TimeoutError) as exc:
        raise SchedulerUnreachableError(
            "scheduler", address, allowed,
            f"no answer within the connect timeout of {connect_timeout:g} s: {exc}",
        ) from None
    try:
        try:
            client.wait_for_workers(1, timeout=connect_timeout)
        except (TimeoutError, OSError):
            raise SchedulerUnreachableError(
                "scheduler", address, allowed,
                f"the scheduler has no worker after {connect_timeout:g} s",
            ) from None
        nthreads = client.nthreads()
        if any(t > 1 for t in nthreads.values()):
            warnings.warn(
                "some Dask workers run several threads; the one-thread BLAS limit is a "
                "process-wide setting, so start workers with `dask worker --nthreads 1` "
                "(and --nworkers N) for results that are bit-for-bit reproducible",
                RuntimeWarning, stacklevel=3,
            )
        threads = max(1, sum(nthreads.values()))
        from ._dask_plugin import BlasThreadsPlugin  # imports distributed (optional)

        plugin = BlasThreadsPlugin(BLAS_THREADS)
        client.register_plugin(plugin)
        try:
            yield Backend("dask", threads, address, _dask_runner(client, threads))
        finally:
            with contextlib.suppress(Exception):  # the scheduler may be gone already
                client.unregister_worker_plugin(plugin.name)
    finally:
        client.close()


#: Loggers that report a lost scheduler with tracebacks of their own (the sweep then raises
#: its one-line SweepError): Dask's and those of tornado, its event loop.
_DASK_LOGGERS: tuple[str, ...] = ("distributed", "tornado")


@contextlib.contextmanager
def quiet_dask_logs(
    scheduler: str | None = "dask", level: int = logging.CRITICAL
) -> Iterator[None]:
    """Raise the level of Dask's loggers to ``level`` for the duration of the block, then
    restore each exactly as it was.

    For the code that owns the process (the command line): a lost scheduler makes
    ``distributed`` log two tracebacks before the sweep raises its own one-line error. Library
    calls of :func:`~gncbench.sweep.run_sweep` leave logging as they find it. With a
    ``scheduler`` that is not a Dask address (``"serial"``, ``"processes"``, None) nothing is
    done; otherwise ``distributed`` is imported first (its import configures its loggers).

    Parameters
    ----------
    scheduler : str or None, optional
        The sweep's scheduler: a Dask address quiets the loggers; ``"serial"``,
        ``"processes"`` or None (local backends) leave them alone.
    level : int, optional
        Level set on the ``distributed*`` and ``tornado*`` loggers (default CRITICAL).

    Examples
    --------
    >>> import logging
    >>> with quiet_dask_logs("tcp://127.0.0.1:8786"):
    ...     logging.getLogger("distributed.client").isEnabledFor(logging.ERROR)
    False
    """
    if scheduler in (None, "serial", "processes"):
        yield
        return
    with contextlib.suppress(ImportError):
        import distributed  # noqa: F401 - configures its loggers at import: before we change them
    manager = logging.Logger.manager
    names = set(_DASK_LOGGERS) | {n for n in list(manager.loggerDict)
                                  if n.split(".", 1)[0] in _DASK_LOGGERS}
    saved = {n: logging.getLogger(n).level for n in names}
    for n in names:
        logging.getLogger(n).setLevel(level)
    try:
        yield
    finally:
        for n, lvl in saved.items():
            logging.getLogger(n).setLevel(lvl)


def _dask_runner(
    client: Any, threads: int
) -> Callable[[CaseFunction, Iterable[Chunk], int], Iterator[list[CaseOutcome]]]:
    from distributed import KilledWorker, as_completed

    def run(func: CaseFunction, chunks: Iterable[Chunk], seed: int) -> Iterator[list[CaseOutcome]]:
        prefix = f"gncbench-sweep-{uuid.uuid4().hex[:12]}"
        source = iter(chunks)
        window = TASKS_IN_FLIGHT_PER_WORKER * threads
        counter = 0

        def submit(chunk: Chunk) -> Any:
            nonlocal counter
            counter += 1
            return client.submit(run_chunk, func, chunk, seed, key=f"{prefix}-{counter}",
                                 pure=False)

        first = []
        for chunk in source:
            first.append(submit(chunk))
            if len(first) >= window:
                break
        queue = as_completed(first, loop=client.loop)
        live = set(first)
        try:
            for fut in queue:
                live.discard(fut)
                try:
                    outcomes = fut.result()
                except KilledWorker as exc:
                    raise SweepError(
                        f"a task repeatedly killed Dask workers ({exc}); completed cases are "
                        "kept in the results file"
                    ) from None
                except (OSError, CancelledError) as exc:  # Dask: FutureCancelledError
                    why = " ".join(str(exc).split())  # Dask's message has line breaks
                    raise SweepError(
                        f"lost the Dask scheduler ({type(exc).__name__}: {why}); completed "
                        "cases are kept in the results file, run again to resume"
                    ) from None
                fut.release()
                yield outcomes
                for chunk in source:
                    new = submit(chunk)
                    live.add(new)
                    queue.add(new)
                    if len(live) >= window:
                        break
        finally:
            if live:
                with contextlib.suppress(Exception):
                    client.cancel(list(live))

    return run
