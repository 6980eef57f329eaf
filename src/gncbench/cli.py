"""Command-line entry point ``gncbench``.

Each subsystem registers its own command group from a private ``_cli`` module (listed in
:data:`_GROUPS`) so that the commands live next to the code they drive. Conventions
(``docs/cli.md``): ``--json`` prints exactly one JSON document on standard output; progress
and logs go to standard error; a user error exits with status 2 and a one-line message, a
non-converged solve with status 3.

The command line owns its process, so it sets the BLAS thread pools
(:func:`gncbench._blas.blas_threads`) for the commands that ask for it: a command's parser
sets the default ``blas_threads`` (``BLAS_THREADS``, or None to leave the pools alone).
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import sys
from collections.abc import Sequence
from typing import Any

from . import __version__
from ._blas import blas_threads
from ._io import dumps_json
from .errors import ConvergenceError, GncbenchError, InputError

__all__ = ["EXIT_INPUT", "EXIT_NOT_CONVERGED", "EXIT_OK", "build_parser", "emit", "main"]

EXIT_OK = 0
EXIT_INPUT = 2
EXIT_NOT_CONVERGED = 3

# Modules exposing ``register(subparsers)``; each adds one command group.
_GROUPS: tuple[str, ...] = (
    "gncbench.report._cli",
    "gncbench.tether._cli",
    "gncbench.flutter._cli",
    "gncbench.fuzzy._cli",
)


class _Parser(argparse.ArgumentParser):
    """ArgumentParser whose errors are one line plus the usage, exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.print_usage(sys.stderr)
        self.exit(EXIT_INPUT, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    """Build the full ``gncbench`` argument parser."""
    parser = _Parser(
        prog="gncbench",
        description="Reproduce and extend two AIAA JGCD notes: BACT flutter suppression and "
        "geodesic tethered-subsatellite deployment/retrieval.",
    )
    parser.add_argument("--version", action="version", version=f"gncbench {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in _GROUPS:
        importlib.import_module(name).register(sub)
    return parser


def emit(args: argparse.Namespace, obj: Any, text: str) -> None:
    """Print ``obj`` as JSON when ``args.json`` is set, else the human-readable ``text``.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments (``args.json`` selects the JSON form).
    obj : object
        The JSON document.
    text : str
        The human-readable form.
    """
    if getattr(args, "json", False):
        sys.stdout.write(dumps_json(obj))
    else:
        sys.stdout.write(text if text.endswith("\n") else text + "\n")


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status (never raises for user errors).

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments after ``gncbench``; default ``sys.argv[1:]``.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    threads = getattr(args, "blas_threads", None)
    try:
        with blas_threads(threads) if threads is not None else contextlib.nullcontext():
            status = args.func(args)
    except InputError as exc:
        print(f"gncbench: error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except ConvergenceError as exc:
        print(f"gncbench: not converged: {exc.message}", file=sys.stderr)
        if getattr(args, "json", False):
            sys.stdout.write(
                dumps_json({"converged": False, "message": exc.message,
                            "diagnostics": exc.diagnostics})
            )
        return EXIT_NOT_CONVERGED
    except GncbenchError as exc:  # a run that could not complete (e.g. a sweep's workers died)
        print(f"gncbench: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("gncbench: interrupted", file=sys.stderr)
        return 130
    return EXIT_OK if status is None else int(status)
