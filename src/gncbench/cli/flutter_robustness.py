"""``gncbench flutter robustness``: Monte Carlo robustness of the controllers (sweep engine).

Options: the sweep engine's standard ones (``--samples``, ``--seed``, ``--scheduler``,
``--workers``, ``--results``/``--resume``, ``--no-progress``, ``--connect-timeout``) plus
``--controllers``, ``--match-flutter-data``, ``--worst``, ``--out`` and ``--json``. Everything
is checked before any work starts: bad input exits with status 2 and one line, and nothing is
written.
"""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path
from typing import Any

from .._blas import BLAS_THREADS
from ..errors import InputError
from ..sweep.arguments import MAX_CASES, add_sweep_arguments, sweep_options
from ._names import CONTROLLER_NAMES, DEFAULT_N_WORST, NOTE_CONTROLLERS
from .output import emit

__all__ = ["DEFAULT_SAMPLES", "add_commands"]

DEFAULT_SAMPLES: int = 200
"""Default ``--samples``: a Wilson half-width of at most 7 % at 95 % confidence."""


def add_commands(cmds: argparse._SubParsersAction) -> None:
    """Add ``robustness`` to the ``flutter`` command group.

    Parameters
    ----------
    cmds : argparse._SubParsersAction
        The sub-command collection of the ``flutter`` command group.
    """
    p = cmds.add_parser(
        "robustness",
        help="Monte Carlo robustness of the controllers to parameter errors",
        description="Probability of closed-loop stability of the controllers (designed once on "
        "the nominal plant) on the perturbed full-order plant at the 24 design points, under "
        "random errors of the structural frequencies and damping, the aerodynamic derivatives "
        "and the actuator (ranges: docs/flutter_robustness.md), with Wilson 95 % intervals "
        "and the worst cases.",
    )
    add_sweep_arguments(p, default_samples=DEFAULT_SAMPLES, max_samples=MAX_CASES)
    p.add_argument("--controllers", default=None, metavar="A,B,...",
                   help="comma-separated controllers (default: open-loop and the note's "
                   f"{', '.join(NOTE_CONTROLLERS)} where registered; also lqg-scheduled)")
    p.add_argument("--match-flutter-data", type=float, nargs="?", const=0.10, default=None,
                   metavar="TOL",
                   help="keep only draws whose open-loop flutter pressure is within TOL "
                   "(relative, 0 < TOL <= 1; 0.10 if given without a value) of every measured "
                   "flutter point (rejection sampling)")
    p.add_argument("--worst", type=int, default=DEFAULT_N_WORST, metavar="K",
                   help=f"worst cases listed per controller (0 to 100; default "
                   f"{DEFAULT_N_WORST})")
    p.add_argument("--out", default=None, metavar="FILE",
                   help="also write the JSON document to FILE (atomically)")
    p.add_argument("--json", action="store_true", help="print one JSON document")
    p.set_defaults(func=_robustness, blas_threads=BLAS_THREADS)


def _check_out(value: str | None) -> Path | None:
    if value is None:
        return None
    from .._io import check_output_file  # NumPy: imported by the command, not its parser

    return check_output_file(value, "--out")


def _same_file(a: Path, b: Path) -> bool:
    """Whether ``a`` and ``b`` name the same file (also through links or ``..``)."""
    try:
        if a.exists() and b.exists():
            return os.path.samefile(a, b)
    except OSError:
        pass
    return os.path.realpath(a) == os.path.realpath(b)


def _controllers(value: str | None) -> list[str] | None:
    if value is None:
        return None
    names = [s.strip() for s in value.split(",") if s.strip()]
    if not names:
        raise InputError("--controllers", value, "a comma-separated list of controller names")
    for n in names:  # checked again by the study; here before anything is printed or loaded
        if n not in CONTROLLER_NAMES:
            raise InputError("--controllers", n, "one of " + ", ".join(CONTROLLER_NAMES))
    if len(set(names)) != len(names):
        raise InputError("--controllers", value, "each controller at most once")
    return names


def _robustness(args: argparse.Namespace) -> int:
    # every option is checked before the study's modules load (seconds) and any work starts
    opts = sweep_options(args)
    out = _check_out(args.out)
    if out is not None and opts.results_file is not None and _same_file(out, opts.results_file):
        raise InputError("--out", args.out, "a file other than --results",
                         "the JSON document would overwrite the sweep results")
    names = _controllers(args.controllers)
    if not 0 <= args.worst <= 100:
        raise InputError("--worst", args.worst, "an integer 0 <= --worst <= 100")
    tol = args.match_flutter_data
    if tol is not None and not (isinstance(tol, float) and math.isfinite(tol)
                                and 0.0 < tol <= 1.0):
        raise InputError("--match-flutter-data", tol, "0 < TOL <= 1")
    # the study and the output helpers: imported by the command, not by its parser
    from .._io import write_json
    from ..flutter.studies.robustness import FlutterDataFilter, prepare_study, run_robustness
    from ..sweep import quiet_dask_logs

    data_filter = None if tol is None else FlutterDataFilter(tolerance=tol)
    try:
        setup = prepare_study(names, data_filter=data_filter)
    except InputError as exc:
        if exc.parameter == "controllers":
            raise InputError("--controllers", exc.value, exc.allowed, exc.reason) from None
        raise
    try:
        with quiet_dask_logs(opts.scheduler):  # this process is ours: one-line errors only
            res = run_robustness(opts.samples, n_worst=args.worst, setup=setup,
                                 **opts.run_kwargs())
    except InputError as exc:  # name the option, not the API keyword
        if exc.parameter in ("scheduler", "results_file"):
            opt = "--scheduler" if exc.parameter == "scheduler" else "--results"
            raise InputError(opt, exc.value, exc.allowed, exc.reason) from None
        raise
    doc = res.to_json()
    if out is not None:
        write_json(out, doc)
    emit(args, doc, _text(doc))
    return 0


def _fmt(x: Any, spec: str) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return format(x, spec)


def _text(doc: dict[str, Any]) -> str:
    lines = [f"robustness: {doc['samples']} samples, seed {doc['seed']}, "
             f"{doc['n_failed']} failed; P(stable) [Wilson {doc['confidence']:.0%}]; "
             "* = unstable on the nominal plant"]
    for name, c in doc["controllers"].items():
        pts = c["points"]
        qs = sorted({p["q_psf"] for p in pts})
        machs = sorted({p["mach"] for p in pts})
        lines.append(f"\n{name}")
        lines.append(f"{'Mach':>5} " + " ".join(f"{q:>17.0f}" for q in qs) + "  (q psf)")
        for m in machs:
            row = []
            for q in qs:
                p = next(x for x in pts if x["mach"] == m and x["q_psf"] == q)
                mark = " " if p["nominal_stable"] else "*"
                row.append(f"{_fmt(p['p_stable'], '.3f')}{mark}[{_fmt(p['ci_low'], '.2f')},"
                           f"{_fmt(p['ci_high'], '.2f')}]")
            lines.append(f"{m:5.2f} " + " ".join(f"{r:>17}" for r in row))
        sens = {k: v for k, v in c["sensitivity"].items() if v is not None}
        if sens:
            top = sorted(sens, key=lambda k: -abs(sens[k]))[:3]
            lines.append("  errors that matter (Spearman with points lost): "
                         + ", ".join(f"{k} {sens[k]:+.2f}" for k in top))
        for w in c["worst"][:3]:
            lines.append(f"  worst: sample {w['sample']} at Mach {w['mach']:g}, "
                         f"{w['q_psf']:g} psf: max Re = {w['max_real_eig']:.3f} 1/s "
                         f"(nominal {w['nominal_max_real_eig']:.3f})")
    filt = doc["diagnostics"].get("data_filter")
    if filt:
        lines.append(f"\ndraws conditioned on the measured flutter pressures within "
                     f"{filt['tolerance']:g}: acceptance {doc['diagnostics']['acceptance']:.2f}")
    lines.append(f"\nsweep: {doc['sweep'].get('backend')} in "
                 f"{doc['seconds'].get('total', math.nan):.1f} s")
    return "\n".join(lines)
