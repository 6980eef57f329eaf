"""Flutter commands owned by the evaluate part of the package: ``gncbench flutter evaluate``.

``--controller`` takes any key of :data:`gncbench.flutter.registry.CONTROLLER_BUILDERS`; a new
controller (the fuzzy one) becomes available here by adding its builder there.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

from .._blas import BLAS_THREADS
from ..errors import InputError
from ._names import CONTROLLER_NAMES
from .output import emit


def add_commands(cmds: argparse._SubParsersAction) -> None:
    """Add this module's commands to the `flutter` group.

    Parameters
    ----------
    cmds : argparse._SubParsersAction
        The sub-command collection of the ``flutter`` command group.
    """
    p = cmds.add_parser(
        "evaluate",
        help="evaluate a flutter-suppression controller at the 24 design points",
        description="Closed-loop stability, margins, 1 deg pitch disturbance and Dryden "
        "turbulence responses of one controller on the full-order plant at the 24 design "
        "points (Mach 0.50-0.77 x 100-225 psf).",
    )
    p.add_argument("--controller", required=True, metavar="NAME",
                   help="one of: " + ", ".join(CONTROLLER_NAMES))
    p.add_argument("--order", type=int, default=None,
                   help="order of the reduced controller (default 6; 1..full order)")
    p.add_argument("--fcl", metavar="FILE", default=None,
                   help="with --controller fuzzy: your own Kfuzz system (IEC 61131-7 FCL; "
                   "inputs x2hat in rad and x4hat in rad/s, output kfuzz) in place of the "
                   "shipped one")
    p.add_argument("--export-mat", metavar="FILE", default=None,
                   help="also write the controller to a MATLAB .mat file")
    p.add_argument("--json", action="store_true", help="print one JSON document")
    p.set_defaults(func=_evaluate, blas_threads=BLAS_THREADS)


def _evaluate(args: argparse.Namespace) -> int:
    # the controllers and the evaluation: imported by the command, not by its parser
    from .._io import check_output_file
    from ..flutter.controllers.export_linear import save_mat
    from ..flutter.evaluate import evaluate_controller
    from ..flutter.registry import build_controller

    if args.export_mat is not None:  # before the controller is designed
        check_output_file(args.export_mat, "--export-mat")
    try:
        law = build_controller(args.controller, order=args.order, fcl=args.fcl)
    except InputError as exc:
        if exc.parameter in ("controller", "order", "fcl"):
            raise InputError(f"--{exc.parameter}", exc.value, exc.allowed, exc.reason) from None
        raise
    if args.export_mat is not None:
        if law.controller is None:
            raise InputError("--export-mat", args.export_mat,
                             "only with a fixed linear controller (lqg, reduced)")
        try:
            save_mat(law.controller, Path(args.export_mat))
        except OSError as exc:  # e.g. a read-only file system, found only by writing
            raise InputError("--export-mat", args.export_mat, "a writable file",
                             exc.strerror or str(exc)) from None
        if args.json:  # standard output is the JSON document (it names the file too)
            print(_exported(args.export_mat, law.controller), file=sys.stderr)
    ev = evaluate_controller(law)
    doc = ev.to_cli_json()
    if args.export_mat is not None:
        doc["exported_mat"] = str(args.export_mat)
    if args.fcl is not None:
        doc["fcl"] = str(args.fcl)
    text = _text(doc)
    if args.export_mat is not None:
        text += "\n" + _exported(args.export_mat, law.controller)
    emit(args, doc, text)
    return 0


def _exported(path: str, controller: Any) -> str:
    """What ``--export-mat`` wrote: the file and the controller it holds."""
    return (f"exported: {path} (MATLAB .mat: the {controller.order}-state controller "
            f"{controller.name}, its A, B, C, D)")


def _fmt(x: float | None, spec: str) -> str:
    """``x`` in the fixed-width field ``spec`` (``"7.3f"``); ``-`` (right-aligned) if missing.

    Every result has exactly the field width, so the columns line up on every row: a value
    too wide for ``spec`` falls back to the most precise exponent form that fits.
    """
    width = int(spec.split(".", 1)[0])
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-".rjust(width)
    out = format(x, spec)
    for prec in range(max(width - 6, 0), -1, -1):
        if len(out) <= width:
            break
        out = format(x, f"{width}.{prec}e")
    return out


def _text(doc: dict) -> str:
    kfuzz = f", Kfuzz system {doc['fcl']}" if doc.get("fcl") else ""
    lines = [f"controller {doc['controller']} (order {doc['order']}){kfuzz}",
             f"{'Mach':>5} {'q psf':>6} {'stable':>6} {'max Re':>8} {'rms u':>7} "
             f"{'peak u':>7} {'rms th':>7} {'rms h':>7} {'GM+ dB':>7} {'PM deg':>7} {'disk':>6}",
             f"{'':>5} {'':>6} {'':>6} {'1/s':>8} {'deg':>7} {'deg':>7} {'deg':>7} {'in':>7}"]
    for p in doc["points"]:
        lines.append(
            f"{p['mach']:5.2f} {p['q_psf']:6.0f} {'yes' if p['stable'] else 'NO':>6} "
            f"{_fmt(p['max_real_eig'], '8.3f')} {_fmt(p['rms_u_deg'], '7.3f')} "
            f"{_fmt(p['peak_u_deg'], '7.2f')} {_fmt(p['rms_pitch_deg'], '7.3f')} "
            f"{_fmt(p['rms_plunge_in'], '7.3f')} {_fmt(p['gain_margin_upper_db'], '7.2f')} "
            f"{_fmt(p['phase_margin_deg'], '7.1f')} {_fmt(p['disk_margin'], '6.3f')}")
    n_stable = sum(p["stable"] for p in doc["points"])
    lines.append(f"stable at {n_stable} of {len(doc['points'])} points; "
                 f"{doc['units']['rms_*']}; {doc['units']['peak_*']}")
    return "\n".join(lines)
