"""The arguments of a sweep: their limits and checks, and the standard command-line options.

:func:`gncbench.sweep.run_sweep` checks its arguments with the functions here
(:func:`check_cases`, :func:`check_scheduler`, :func:`check_results_path`,
:func:`check_picklable`, within the limits :data:`MAX_CASES`, :data:`MAX_WORKERS`, ...). A
command adds the options with :func:`add_sweep_arguments` and turns the parsed namespace into
checked keyword arguments with :func:`sweep_options`, by the same checks; errors name the option
(``--samples``, ``--scheduler``, ...) so that the CLI reports them in its one-line form with
exit status 2::

    add_sweep_arguments(parser, default_samples=200)
    ...
    opts = sweep_options(args)
    result = run_sweep(case_function, opts.samples, **opts.run_kwargs())
"""

from __future__ import annotations

import argparse
import numbers
import os
import pickle
import stat
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .._blas import available_cpus
from .._validate import check_int, check_range
from ..errors import InputError

__all__ = [
    "DEFAULT_CONNECT_TIMEOUT",
    "DEFAULT_SEED",
    "MAX_CASES",
    "MAX_CHUNK",
    "MAX_CONNECT_TIMEOUT",
    "MAX_WORKERS",
    "SweepOptions",
    "add_sweep_arguments",
    "available_cpus",
    "check_cases",
    "check_picklable",
    "check_results_path",
    "check_scheduler",
    "sweep_options",
]

#: Seed used when a study does not choose one (documented so that results are reproducible).
DEFAULT_SEED = 0
#: Largest number of cases of one sweep: ``run_sweep`` holds every outcome in memory
#: (``stream_sweep`` holds none) and the results file grows by ~100 bytes to a few kB a case;
#: a larger study is better split into sweeps.
MAX_CASES = 10_000_000
#: Largest number of local worker processes (far above any single machine's useful count).
MAX_WORKERS = 1024
#: Largest chunk (cases per task) a caller may ask for.
MAX_CHUNK = 100_000
#: Seconds to wait for a Dask scheduler to answer, and then for its first worker (s).
DEFAULT_CONNECT_TIMEOUT = 10.0
#: Longest connect timeout accepted (s): beyond that a typo would look like a hang.
MAX_CONNECT_TIMEOUT = 600.0

_LOCAL_BACKENDS = ("serial", "processes")


def check_cases(cases: Any) -> Sequence[Any]:
    """Return the cases of a sweep as a sequence, else raise InputError.

    Parameters
    ----------
    cases : sequence or int
        The cases (a non-empty sequence of at most :data:`MAX_CASES`), or a number ``N`` of
        cases [count], ``1 <= N <= MAX_CASES``, meaning ``0, 1, ..., N-1``.

    Returns
    -------
    sequence
        A list of the given cases, or ``range(N)`` for a number (no list of ``N`` integers
        is built: a 10-million-sample study starts at once and holds none of them).
    """
    if isinstance(cases, numbers.Integral) and not isinstance(cases, bool):
        n = int(cases)
        if not 1 <= n <= MAX_CASES:
            raise InputError("cases", n, f"a number of cases 1 <= N <= {MAX_CASES}")
        return range(n)
    if isinstance(cases, str | bytes | Mapping) or isinstance(cases, bool):
        raise InputError("cases", cases, "a non-empty sequence of cases or a number of cases")
    try:
        items = list(cases)
    except TypeError:
        raise InputError("cases", cases,
                         "a non-empty sequence of cases or a number of cases") from None
    if not 1 <= len(items) <= MAX_CASES:
        raise InputError("cases", f"<{len(items)} cases>", f"1 to {MAX_CASES} cases")
    return items


def check_scheduler(
    scheduler: Any, workers: int | None, parameter: str = "scheduler"
) -> tuple[str, str | None]:
    """Return ``(backend kind, address)`` for a ``scheduler`` value, else raise InputError.

    Parameters
    ----------
    scheduler : str or None
        ``"serial"``, ``"processes"``, a Dask address ``tcp://host:port``, or None (processes
        when more than one worker is available, else serial).
    workers : int or None
        Requested number of workers [count]; None: the CPUs available.
    parameter : str
        Parameter name used in the error message.

    Returns
    -------
    kind : str
        ``"serial"``, ``"processes"`` or ``"dask"``.
    address : str or None
        The Dask scheduler address, None for a local backend.
    """
    if scheduler is None:
        n = available_cpus() if workers is None else workers
        return ("processes" if n > 1 else "serial"), None
    if not isinstance(scheduler, str):
        raise InputError(parameter, scheduler,
                         "'serial', 'processes' or a Dask scheduler address tcp://HOST:PORT")
    if scheduler in _LOCAL_BACKENDS:
        return scheduler, None
    from .backends import check_dask_address  # here: the parsers need no NumPy

    return "dask", check_dask_address(scheduler, parameter)


def check_results_path(
    results_file: Any, parameter: str = "results_file", *, create_folders: bool = True
) -> Path | None:
    """Return ``results_file`` as a Path if it can be read/written or created, else raise.

    Nothing is created here. With ``create_folders`` (the API's default) missing folders are
    allowed and created when the file is first written: the nearest existing ancestor must be a
    writable folder. Without it (the command line's ``--results``) the folder of the file must
    exist and be writable, so a typo in the path is an error rather than new folders.

    Parameters
    ----------
    results_file : str, path-like or None
        The results file (None: no file).
    parameter : str
        Parameter name used in the error message.
    create_folders : bool
        Allow missing folders (created at the first write).

    Returns
    -------
    Path or None
        The file as a Path (not resolved), or None when ``results_file`` is None.
    """
    if results_file is None:
        return None
    try:
        path = Path(os.fspath(results_file))
    except TypeError:
        raise InputError(parameter, results_file, "a file path or None") from None
    if not os.fspath(path).strip():
        raise InputError(parameter, os.fspath(results_file), "a file path (not empty)")
    st = _lstat(path)
    if st is not None and stat.S_ISDIR(st.st_mode):
        raise InputError(parameter, os.fspath(path), "a file path, not a folder")
    if st is not None and not stat.S_ISREG(st.st_mode):  # a FIFO would hang the reading
        from .._io import describe_file  # NumPy: not for a parser

        raise InputError(parameter, os.fspath(path), "a regular file or a new file name",
                         f"it is {describe_file(st.st_mode)}"
                         + (" (gncbench does not write through links: give the real path)"
                            if stat.S_ISLNK(st.st_mode) else ""))
    if st is not None:
        if not os.access(path, os.R_OK | os.W_OK):
            raise InputError(parameter, os.fspath(path), "a readable and writable file")
        return path
    if not create_folders:
        folder = path.parent
        if not folder.is_dir():
            raise InputError(parameter, os.fspath(path), "a file in an existing writable folder",
                             f"the folder {os.fspath(folder)} does not exist")
        if not os.access(folder, os.W_OK | os.X_OK):
            raise InputError(parameter, os.fspath(path), "a file in an existing writable folder",
                             f"{os.fspath(folder)} is not writable")
        return path
    from .._io import check_creatable  # NumPy: not at the import of a parser

    check_creatable(path, parameter, "a path in a writable folder")
    return path



def _lstat(path: Path) -> os.stat_result | None:
    try:
        return os.lstat(path)
    except (FileNotFoundError, NotADirectoryError):
        return None


def check_picklable(func: Any, cases: Sequence[Any]) -> None:
    """Raise InputError unless ``func`` and ``cases`` can be sent to worker processes.

    Parameters
    ----------
    func : callable
        The case function.
    cases : sequence
        The cases.
    """
    try:
        pickle.dumps(func)
    except Exception as exc:
        raise InputError("func", func, "a picklable function defined at module level",
                         f"the processes backend sends it to worker processes: {exc}") from None
    try:
        pickle.dumps(cases)
    except Exception as exc:
        raise InputError("cases", f"<{len(cases)} cases>", "picklable cases", str(exc)) from None


# ---------------------------------------------------------------------------------------------
# Command-line options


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
        """Keyword arguments of :func:`gncbench.sweep.run_sweep` (all but the cases).

        Returns
        -------
        dict of str to object
            ``seed``, ``scheduler``, ``workers``, ``results_file``, ``resume``, ``progress`` and
            ``connect_timeout`` (seconds), as the options hold them.
        """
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
    from .seeding import check_seed  # here: the parsers need no NumPy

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
