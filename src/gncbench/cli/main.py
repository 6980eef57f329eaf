"""The ``gncbench`` entry point: the top-level parser and the exit-status contract.

Every command group is a module of :mod:`gncbench.cli` (:data:`GROUPS`) with a
``configure(parser)`` function that adds its commands to the group's parser. A group's module
is imported only when its command runs (or when the full parser is built), so ``gncbench
--help`` imports no subcommand's dependencies. Conventions (``docs/cli.md``): ``--json``
prints exactly one JSON document on standard output; progress and logs go to standard error;
a user error exits with status 2 and a one-line message, a non-converged solve with status 3.

The command line owns its process, so it sets the BLAS thread pools
(:func:`gncbench._blas.blas_threads`) for the commands that ask for it: a command's parser
sets the default ``blas_threads`` (``BLAS_THREADS``, or None to leave the pools alone).
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import re
import sys
from collections.abc import Iterable, Mapping, Sequence
from types import MappingProxyType
from typing import Any

import gncbench

from .._blas import blas_threads
from ..errors import ConvergenceError, GncbenchError, InputError
from . import _signals

__all__ = ["EXIT_INPUT", "EXIT_NOT_CONVERGED", "EXIT_OK", "GROUPS", "build_parser", "main"]

EXIT_OK = 0
EXIT_INPUT = 2
EXIT_NOT_CONVERGED = 3

GROUPS: Mapping[str, tuple[str, str]] = MappingProxyType({
    "reproduce": ("gncbench.cli.reproduce", "reproduce every figure and table of both notes"),
    "tether": ("gncbench.cli.tether", "geodesic deployment/retrieval of a tethered subsatellite"),
    "flutter": ("gncbench.cli.flutter", "BACT flutter suppression: plant, boundary, controllers"),
    "fuzzy": ("gncbench.cli.fuzzy", "fuzzy-inference engine (IEC 61131-7 FCL)"),
    "sweep": ("gncbench.cli.sweep", "the sweep engine's demo: benchmark it, check a cluster"),
})
"""Command group -> (module with ``configure(parser)``, one-line help)."""


# A negative number in any notation argparse's float() accepts (-1, -1.5, -.5, -1e-8, -1E+3,
# -inf, -nan) is a value, not an option: argparse's own matcher only knows -1 and -1.5, so
# ``--tol -1e-8`` would fail with "expected one argument" instead of reaching the range check.
_NEGATIVE_NUMBER = re.compile(
    r"^-(?:(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?|inf(?:inity)?|nan)$", re.IGNORECASE
)


class _Parser(argparse.ArgumentParser):
    """ArgumentParser of every gncbench command and subcommand.

    Errors are ONE line ``gncbench: error: <command>: <message>`` on standard error with exit
    status 2 (no usage block), and negative numbers in scientific notation parse as values.
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message: str) -> None:  # type: ignore[override]
        command = self.prog.removeprefix("gncbench").strip()
        where = f"{command}: " if command else ""
        text = " ".join(f"{where}{message} (see '{self.prog} --help')".split())
        self.exit(EXIT_INPUT, f"gncbench: error: {text}\n")


class _Version(argparse.Action):
    """``--version``, reading the installed version only when asked (not for every command)."""

    def __init__(self, option_strings: Sequence[str], dest: str, **kwargs: Any) -> None:
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, **kwargs)

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: Any, option_string: str | None = None) -> None:
        sys.stdout.write(f"gncbench {gncbench.__version__}\n")
        parser.exit()


def build_parser(groups: Iterable[str] | None = None) -> argparse.ArgumentParser:
    """Build the ``gncbench`` argument parser.

    Parameters
    ----------
    groups : iterable of str, optional
        The command groups (keys of :data:`GROUPS`) whose commands are configured; the others
        are listed with their help only. Default: all of them.

    Returns
    -------
    argparse.ArgumentParser
    """
    wanted = set(GROUPS) if groups is None else set(groups)
    parser = _Parser(
        prog="gncbench",
        description="Reproduce and extend two AIAA JGCD notes: BACT flutter suppression and "
        "geodesic tethered-subsatellite deployment/retrieval.",
    )
    parser.add_argument("--version", action=_Version, help="show the version and exit")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name, (module, text) in GROUPS.items():
        group = sub.add_parser(name, help=text, description=text)
        if name in wanted:
            importlib.import_module(module).configure(group)
    return parser


def _load_blas() -> None:
    """Load NumPy's and SciPy's BLAS libraries (each wheel ships its own) before the thread
    limit: :mod:`threadpoolctl` limits only the libraries loaded when it is applied, and the
    commands import NumPy lazily, inside the command function."""
    import numpy  # noqa: F401
    import scipy.linalg  # noqa: F401


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status (never raises for user errors).

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments after ``gncbench``; default ``sys.argv[1:]``.

    Returns
    -------
    int
        Exit status: 0 done (or the command's own status), 1 a run that could not complete,
        2 a user error (bad input, an output that cannot be written), 3 not converged, 130
        interrupted, 143 terminated (SIGTERM).
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser([argv[0]] if argv and argv[0] in GROUPS else [])
    args = parser.parse_args(argv)
    threads = getattr(args, "blas_threads", None)
    if threads is not None:
        _load_blas()
    try:
        with (_signals.sigterm_raises(),
              blas_threads(threads) if threads is not None else contextlib.nullcontext()):
            status = args.func(args)
    except InputError as exc:
        print(f"gncbench: error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except ConvergenceError as exc:
        print(f"gncbench: not converged: {exc.message}", file=sys.stderr)
        if getattr(args, "json", False):
            from .output import dumps_json  # NumPy: left out of --help; a solve has loaded it

            sys.stdout.write(
                dumps_json({"converged": False, "message": exc.message,
                            "diagnostics": exc.diagnostics})
            )
        return EXIT_NOT_CONVERGED
    except OSError as exc:  # an output the checks could not foresee (full disk, read-only
        # file system, a folder created meanwhile): one line, not a traceback
        where = f": {exc.filename}" if exc.filename else ""
        print(f"gncbench: error: cannot write{where}: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_INPUT
    except GncbenchError as exc:  # a run that could not complete (e.g. a sweep's workers died)
        print(f"gncbench: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        _signals.end_children()
        print("gncbench: interrupted", file=sys.stderr)
        return 130
    except _signals.Terminated:  # SIGTERM: cleaned up on the way here (docs/cli.md)
        _signals.end_children()
        print("gncbench: terminated", file=sys.stderr)
        return _signals.EXIT_TERMINATED
    return EXIT_OK if status is None else int(status)
