"""The command line: every ``gncbench`` command, its parsing and its terminal output.

The layer above the core packages (:mod:`gncbench.tether`, :mod:`gncbench.flutter`,
:mod:`gncbench.fuzzy`, :mod:`gncbench.sweep`) and the report: it imports them, never the other
way round. One module per command group (``reproduce``, ``tether``, ``flutter_*``, ``fuzzy``,
``sweep``);
:mod:`.main` holds the top-level parser and the exit statuses, :mod:`.output` what the
commands print. The command line owns its
process, so it is where the BLAS thread pools are set (:func:`gncbench._blas.blas_threads`).
"""

from __future__ import annotations

from .main import EXIT_INPUT, EXIT_NOT_CONVERGED, EXIT_OK, GROUPS, build_parser, main

__all__ = ["EXIT_INPUT", "EXIT_NOT_CONVERGED", "EXIT_OK", "GROUPS", "build_parser", "main"]
