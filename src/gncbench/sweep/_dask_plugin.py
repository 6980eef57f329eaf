"""The Dask worker plugin that sets a worker's BLAS thread pools for a sweep.

Imported only when a sweep runs on a Dask scheduler (it imports :mod:`distributed`).
"""

from __future__ import annotations

from typing import Any

from distributed.diagnostics.plugin import WorkerPlugin

from .._blas import blas_threads

__all__ = ["BlasThreadsPlugin"]


class BlasThreadsPlugin(WorkerPlugin):
    """Limit each worker process's BLAS pools while the sweep's client is connected.

    Parameters
    ----------
    threads : int
        Threads per BLAS/OpenMP pool on the workers [count, >= 1].
    """

    name = "gncbench-sweep-blas-threads"

    def __init__(self, threads: int) -> None:
        self.threads = threads
        self._limits: Any = None

    def setup(self, worker: Any) -> None:
        """Apply the limit on ``worker`` (a :class:`distributed.Worker`) when it starts.

        Parameters
        ----------
        worker : distributed.Worker
            The worker starting.
        """
        self._limits = blas_threads(self.threads)

    def teardown(self, worker: Any) -> None:
        """Give ``worker`` back the thread counts it had before :meth:`setup`.

        Parameters
        ----------
        worker : distributed.Worker
            The worker stopping (or the plugin being removed).
        """
        if self._limits is not None:
            self._limits.restore_original_limits()
            self._limits = None
