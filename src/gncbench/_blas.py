"""The BLAS thread setting of the processes gncbench owns, and the CPUs they may use.

The dense systems of the tether solver (a few hundred unknowns) and the small matrices of a
sweep case gain nothing from BLAS threads; on a shared machine competing BLAS threads can
make one LU many times slower, and a multi-threaded BLAS may sum in a thread-count-dependent
order, which would break bit-for-bit equality between sweep backends.

A thread limit is a setting of the whole process (:mod:`threadpoolctl` changes the libraries'
global thread count), so it belongs to whoever owns the process, not to library functions: a
limit entered and left by two threads at once restores the wrong value. gncbench applies
:func:`blas_threads` only where it owns the process: the ``gncbench`` command line, the
worker processes and Dask workers of :func:`gncbench.sweep.run_sweep`, and the benchmarks.
A library user who wants the same setting wraps their own loop::

    from threadpoolctl import threadpool_limits

    with threadpool_limits(1):
        for ratio in ratios:
            solve_geodesic(1.0, ratio, 1.0)
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from threadpoolctl import threadpool_limits

__all__ = ["BLAS_THREADS", "available_cpus", "blas_threads"]

BLAS_THREADS: int = 1
"""BLAS/OpenMP threads in the processes gncbench owns (command line, sweep workers,
benchmarks)."""


def blas_threads(threads: int | None = BLAS_THREADS) -> threadpool_limits:
    """Limit the BLAS and OpenMP thread pools of this process to ``threads`` threads.

    The limit applies at once; use the return value as a context manager to restore the
    previous thread counts on exit, or call its ``restore_original_limits()``. Only the owner
    of the process should call this (see the module docstring).

    Parameters
    ----------
    threads : int or None
        Threads per pool [count, >= 1]; None leaves the pools alone.

    Returns
    -------
    threadpoolctl.threadpool_limits
        The applied limit (a context manager).
    """
    from threadpoolctl import threadpool_limits  # here: a parser's --help needs none of it

    return threadpool_limits(limits=threads)


def available_cpus() -> int:
    """Number of CPUs this process may run on (the affinity mask where the OS has one).

    The one CPU count of gncbench: the sweep's default worker count and the compiled fuzzy
    kernel's threads both take it.

    Returns
    -------
    int
        CPUs, >= 1.
    """
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return max(1, os.cpu_count() or 1)
