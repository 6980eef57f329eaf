"""The ``gncbench reproduce`` command."""

from __future__ import annotations

import argparse
import contextlib
import signal
from collections.abc import Iterator
from types import FrameType

from .._blas import BLAS_THREADS

__all__ = ["configure"]


def _terminate(signum: int, _frame: FrameType | None) -> None:
    raise SystemExit(128 + signum)


@contextlib.contextmanager
def _terminate_cleanly() -> Iterator[None]:
    """Turn SIGTERM into SystemExit for the run, so the staging folder is removed on the way
    out (SIGKILL cannot be caught: the next run removes what it leaves)."""
    try:
        old = signal.signal(signal.SIGTERM, _terminate)
    except ValueError:  # not the main thread: leave signals alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


def _run(args: argparse.Namespace) -> int:
    from ..report.build import reproduce  # the report's modules: not for --help

    with _terminate_cleanly():
        res = reproduce(args.out, quick=args.quick, show_progress=not args.no_progress)
    # the result on standard output, the progress (the bar, the sections) on standard error
    print(f"report: {res.report}\nresults: {res.results}\nfigures: {len(res.figures)}\n"
          f"time: {res.seconds:.1f} s")
    return 0


def configure(p: argparse.ArgumentParser) -> None:
    """Add the options of ``gncbench reproduce`` to its parser.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The ``reproduce`` parser of the top-level ``gncbench`` parser.
    """
    p.add_argument("--out", default="reproduce-out", help="output folder (default: %(default)s)")
    p.add_argument("--quick", action="store_true", help="reduced setting, for tests")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_run, blas_threads=BLAS_THREADS)
