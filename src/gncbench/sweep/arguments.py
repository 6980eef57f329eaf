"""Standard command-line options of a sweep, for commands built on :func:`run_sweep`.

A command adds the options with :func:`add_sweep_arguments` and turns the parsed namespace
into checked keyword arguments with :func:`sweep_options`; errors name the option
(``--samples``, ``--scheduler``, ...) so that the CLI reports them in its one-line form with
exit status 2::

    add_sweep_arguments(parser, default_samples=200)
    ...
    opts = sweep_options(args)
    result = run_sweep(case_function, opts.samples, **opts.run_kwargs())
"""

from __future__ import annotations

import argparse
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .._validate import check_int, check_range
from ..errors import InputError
from .engine import (
    DEFAULT_CONNECT_TIMEOUT,
    DEFAULT_SEED,
    MAX_CASES,
    MAX_CONNECT_TIMEOUT,
    MAX_WORKERS,
    check_results_path,
    check_scheduler,
)
from .seeding import check_seed

__all__ = ["SweepOptions", "add_sweep_arguments", "sweep_options"]


@dataclass(frozen=True)
class SweepOptions:
    """Checked sweep options from the command line.

    Attributes
    ----------
    samples : int or None
        ``--samples``: number of random samples (None if the command has no such option).
    seed : int
        ``--seed``.
    scheduler : str or None
        ``--scheduler``: ``"serial"``, ``"processes"``, ``"tcp://HOST:PORT"`` or None (auto).
    workers : int or None
        ``--workers``: local worker processes.
    results_file : pathlib.Path or None
        ``--results``.
    resume : bool
        ``--resume`` (default) / ``--no-resume``.
    progress : bool
        False with ``--no-progress``.
    connect_timeout : float
        ``--connect-timeout`` (s).
    """

    samples: int | None
    seed: int
    scheduler: str | None
    workers: int | None
    results_file: Path | None
    resume: bool
    progress: bool
    connect_timeout: float

    def run_kwargs(self) -> dict[str, Any]:
        """Keyword arguments of :func:`gncbench.sweep.run_sweep` (all but the cases)."""
        return {
            "seed": self.seed,
            "scheduler": self.scheduler,
            "workers": self.workers,
            "results_file": self.results_file,
            "resume": self.resume,
            "progress": self.progress,
            "connect_timeout": self.connect_timeout,
        }


def add_sweep_arguments(
    parser: argparse.ArgumentParser,
    *,
    samples: bool = True,
    default_samples: int | None = 100,
    max_samples: int = MAX_CASES,
) -> None:
    """Add the standard sweep options to ``parser``, in a group "sweep options".

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The command's parser.
    samples : bool, optional
        Add ``--samples N`` (for Monte Carlo studies; a grid study leaves it out).
    default_samples : int or None, optional
        Default of ``--samples``; None makes the option required.
    max_samples : int, optional
        Largest ``--samples`` accepted (checked by :func:`sweep_options`).

    Examples
    --------
    >>> p = argparse.ArgumentParser()
    >>> add_sweep_arguments(p, default_samples=10)
    >>> opts = sweep_options(p.parse_args(["--samples", "5", "--scheduler", "serial"]))
    >>> opts.samples, opts.scheduler, opts.seed
    (5, 'serial', 0)
    """
    g = parser.add_argument_group("sweep options")
    if samples:
        g.add_argument("--samples", type=int, metavar="N", default=default_samples,
                       required=default_samples is None,
                       help=f"number of random samples (1 to {max_samples}"
                       + ("" if default_samples is None else f"; default {default_samples}")
                       + ")")
    g.set_defaults(_sweep_max_samples=max_samples, _sweep_has_samples=samples)
    g.add_argument("--seed", type=int, default=DEFAULT_SEED, metavar="SEED",
                   help=f"seed of the sweep; case i uses SeedSequence(SEED, spawn_key=(i,)) "
                   f"(default {DEFAULT_SEED})")
    g.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="where cases run: 'serial', 'processes', or a Dask scheduler "
                   "tcp://HOST:PORT (default: processes if more than one CPU)")
    g.add_argument("--workers", type=int, default=None, metavar="N",
                   help=f"local worker processes (1 to {MAX_WORKERS}; default: the CPUs "
                   "available)")
    g.add_argument("--results", default=None, metavar="FILE",
                   help="JSON Lines file recording each completed case; rerun with the same "
                   "file to resume")
    g.add_argument("--resume", action=argparse.BooleanOptionalAction, default=True,
                   help="continue an existing --results file of the same sweep (default); "
                   "--no-resume refuses an existing file")
    g.add_argument("--no-progress", dest="progress", action="store_false",
                   help="no progress bar on standard error")
    g.add_argument("--connect-timeout", type=float, default=DEFAULT_CONNECT_TIMEOUT,
                   metavar="SECONDS",
                   help="seconds to wait for the Dask scheduler and for its first worker "
                   f"(default {DEFAULT_CONNECT_TIMEOUT:g})")


def sweep_options(args: argparse.Namespace) -> SweepOptions:
    """Check the sweep options of a parsed namespace; errors name the option.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of a parser given the options by :func:`add_sweep_arguments`.

    Returns
    -------
    SweepOptions
        The checked options; ``run_kwargs()`` gives the keywords of ``run_sweep``.

    Raises
    ------
    InputError
        An option out of range, a malformed ``--scheduler``, a ``--results`` file that cannot
        be written, or one that exists with ``--no-resume``.
    """
    samples = None
    if getattr(args, "_sweep_has_samples", False):
        samples = check_int("--samples", args.samples, 1,
                            getattr(args, "_sweep_max_samples", MAX_CASES))
    seed = check_seed(args.seed, "--seed")
    workers = None if args.workers is None else check_int("--workers", args.workers, 1,
                                                          MAX_WORKERS)
    check_scheduler(args.scheduler, workers, "--scheduler")
    timeout = check_range("--connect-timeout", args.connect_timeout, 0.0, MAX_CONNECT_TIMEOUT,
                          lo_open=True)
    path = check_results_path(args.results, "--results", create_folders=False)
    if path is not None and path.exists() and not args.resume:
        raise InputError("--results", os.fspath(path), "a file that does not exist yet",
                         "it exists; pass --resume to continue it or choose another file")
    return SweepOptions(samples, seed, args.scheduler, workers, path, bool(args.resume),
                        bool(args.progress), timeout)
