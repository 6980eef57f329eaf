"""The ``gncbench sweep`` command group: ``demo``.

``demo`` sweeps :func:`gncbench.sweep.demo.random_closed_loop` (a random 8-state closed loop
per sample) with the sweep engine's standard options, to benchmark the engine and check a
cluster end to end (``docs/sweeps.md``). Exit status: 0; 2 for bad input (one line on
standard error, also for a scheduler that does not answer); 1 if the sweep machinery failed
mid-run (the completed cases are in the ``--results`` file); 130 if interrupted.

The parser takes the options from :mod:`gncbench.sweep.arguments`, whose package loads its
NumPy modules on first use; the case function, NumPy and SciPy are imported by the command.
"""

from __future__ import annotations

import argparse
from typing import Any

from .._blas import BLAS_THREADS
from ..sweep.arguments import add_sweep_arguments, sweep_options
from .output import emit

__all__ = ["DEFAULT_DEMO_SAMPLES", "configure", "demo_text"]

DEFAULT_DEMO_SAMPLES: int = 200
"""Default ``--samples`` of ``gncbench sweep demo`` [count]."""


def configure(grp: argparse.ArgumentParser) -> None:
    """Add the ``sweep`` commands (``demo``) to the group's parser.

    Parameters
    ----------
    grp : argparse.ArgumentParser
        The ``sweep`` parser of the top-level ``gncbench`` parser.
    """
    cmds = grp.add_subparsers(dest="sweep_command", metavar="COMMAND")
    cmds.required = True
    p = cmds.add_parser("demo", help="benchmark/smoke-test sweep of random 8-state closed loops",
                        description="Benchmark/smoke-test sweep of random 8-state closed loops "
                        "(eigenvalues and a short response per sample; no physical meaning).")
    add_sweep_arguments(p, default_samples=DEFAULT_DEMO_SAMPLES)
    p.add_argument("--json", action="store_true", help="print one JSON document")
    p.set_defaults(func=_demo, blas_threads=BLAS_THREADS)


def demo_text(summary: dict[str, Any]) -> str:
    """The text form of ``gncbench sweep demo``.

    Parameters
    ----------
    summary : dict
        :meth:`gncbench.sweep.SweepResult.summary` with ``n_stable`` [count] added.

    Returns
    -------
    str
        One line: the stable closed loops, the cases, the failures, the backend and the wall
        time (s).
    """
    return (f"{summary['n_stable']} of {summary['n_cases']} closed loops stable "
            f"({summary['n_failed']} failed) on {summary['backend']} in "
            f"{summary['wall_seconds']:.2f} s")


def _demo(args: argparse.Namespace) -> int:
    from ..sweep import quiet_dask_logs, run_sweep
    from ..sweep.demo import random_closed_loop

    opts = sweep_options(args)
    with quiet_dask_logs(opts.scheduler):  # a lost scheduler: our one line, no tracebacks
        res = run_sweep(random_closed_loop, opts.samples, **opts.run_kwargs())
    n_stable = sum(bool(v and v["stable"]) for v in res.values)
    summary = {**res.summary(), "n_stable": n_stable}
    emit(args, summary, demo_text(summary))
    return 0
