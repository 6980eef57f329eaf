"""Parameter sweeps: many independent cases, serial, in local processes or on a Dask cluster.

The public API:

* :func:`run_sweep` runs ``func(case, rng)`` on every case and returns a :class:`SweepResult`.
* :func:`stream_sweep` runs the same sweep but passes each outcome to a reducer as it arrives
  and keeps none (a :class:`SweepSummary` of counts): memory independent of the number of
  cases.
* :meth:`SweepResult.group_by` and :func:`wilson_interval` reduce a Monte Carlo sweep to
  probabilities with confidence intervals.
* :func:`case_rng` rebuilds the random stream a case received (for checks and replays).
* :func:`add_sweep_arguments` and :func:`sweep_options` give commands the standard sweep
  options (``--samples``, ``--seed``, ``--scheduler``, ``--workers``, ``--results``,
  ``--resume``, ``--no-progress``, ``--connect-timeout``).
* :func:`quiet_dask_logs` silences Dask's own tracebacks for the duration of a command-line run
  (the sweep reports a lost scheduler in one line); library calls leave logging alone.

:data:`BLAS_THREADS` is the BLAS thread count of the worker processes and Dask workers a sweep
runs on (:mod:`gncbench._blas`). Importing this package imports neither Dask nor tqdm; Dask is
imported only when a scheduler address is given. See ``docs/sweeps.md``.
"""

from __future__ import annotations

import importlib
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

from .._blas import BLAS_THREADS
from .arguments import (
    DEFAULT_CONNECT_TIMEOUT,
    DEFAULT_SEED,
    MAX_CASES,
    MAX_WORKERS,
    SweepOptions,
    add_sweep_arguments,
    available_cpus,
    sweep_options,
)
from .errors import ResultsFileError, SchedulerUnreachableError, SweepError

if TYPE_CHECKING:
    from .backends import quiet_dask_logs
    from .engine import run_sweep, stream_sweep
    from .outcome import CaseOutcome
    from .result import SweepResult, SweepSummary
    from .seeding import case_rng, case_seed_sequence
    from .stats import ProportionEstimate, wilson_interval
    from .store import read_results

# The names whose modules import NumPy are loaded on first use (PEP 562), so that a command's
# parser can take the standard sweep options (arguments.py) without NumPy: ``--help`` stays fast.
_LAZY = MappingProxyType({
    "quiet_dask_logs": "backends", "run_sweep": "engine", "CaseOutcome": "outcome",
    "SweepResult": "result", "SweepSummary": "result", "stream_sweep": "engine",
    "case_rng": "seeding", "case_seed_sequence": "seeding",
    "ProportionEstimate": "stats", "wilson_interval": "stats", "read_results": "store",
})


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "BLAS_THREADS",
    "DEFAULT_CONNECT_TIMEOUT",
    "DEFAULT_SEED",
    "MAX_CASES",
    "MAX_WORKERS",
    "CaseOutcome",
    "ProportionEstimate",
    "ResultsFileError",
    "SchedulerUnreachableError",
    "SweepError",
    "SweepOptions",
    "SweepResult",
    "SweepSummary",
    "add_sweep_arguments",
    "available_cpus",
    "case_rng",
    "case_seed_sequence",
    "quiet_dask_logs",
    "read_results",
    "run_sweep",
    "stream_sweep",
    "sweep_options",
    "wilson_interval",
]
