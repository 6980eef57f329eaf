"""The ``gncbench reproduce`` command."""

from __future__ import annotations

import argparse

from .._blas import BLAS_THREADS

__all__ = ["configure"]


def _run(args: argparse.Namespace) -> int:
    from ..report.build import reproduce  # the report's modules: not for --help

    # SIGTERM raises in gncbench.cli.main (the staging folder is removed on the way out)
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
