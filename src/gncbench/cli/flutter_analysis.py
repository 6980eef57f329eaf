"""Flutter commands of the model's analysis: ``calibration`` and ``sensitivity``.

``calibration`` prints the fitted section factor, the model's errors at the measured points
and its structural checks (:func:`gncbench.flutter.analysis.calibration.calibration_report`);
``sensitivity`` the linear verdicts against the modelling choices
(:func:`gncbench.flutter.studies.sensitivity.run_variants`). The flutter package is imported by the
commands, not by their parsers, so ``gncbench flutter --help`` loads none of it.
"""

from __future__ import annotations

import argparse
from typing import Any

from .._blas import BLAS_THREADS
from .output import emit

__all__ = ["add_commands"]


def calibration_text(doc: dict[str, Any]) -> str:
    """The text form of ``gncbench flutter calibration``.

    Parameters
    ----------
    doc : dict
        :func:`gncbench.flutter.analysis.calibration.calibration_report`.

    Returns
    -------
    str
        The header line (fitted and model factor, rms and max q error), the table of the
        measured points (errors in %), the p-k check and the structural variants.
    """
    lines = [f"section factor kappa = {doc['section_factor_fit']:.4f} "
             f"(fit {doc['section_factor_fit']:.6f}; "
             f"the model uses SECTION_FACTOR = {doc['section_factor_model']:g})  "
             f"(rms q error {100 * doc['rms_q_error']:.1f} %, "
             f"max {100 * doc['max_abs_q_error']:.1f} %)",
             f"{'mach':>5} {'q_err%':>7} {'kappa=1%':>9} {'loo%':>6} {'f_err%':>7}"]
    lines += [f"{p['mach']:5.2f} {100 * p['q_error']:+7.1f} "
              f"{100 * p['uncalibrated_q_error']:+9.1f} {100 * p['leave_one_out_q_error']:+6.1f} "
              f"{100 * p['f_error']:+7.1f}" for p in doc["points"]]
    lines.append("state-space model (kappa = 1) against the direct p-k solution on the table:")
    lines += [f"  Mach {c['mach']:.2f}: {c['q_model_psf']:.2f} psf against p-k "
              f"{c['q_pk_psf']:.2f} psf ({100 * c['difference']:+.2f} %)"
              for c in doc["pk_check"]]
    lines.append("effect on the flutter pressure at the measured points (%):")
    lines += [f"  {name}: " + ", ".join(f"{100 * e:+.1f}" for e in eff)
              for name, eff in doc["variant_effects"].items()]
    return "\n".join(lines)


def _calibration(args: argparse.Namespace) -> int:
    from ..flutter.analysis.calibration import calibration_report

    doc = calibration_report()
    emit(args, doc, calibration_text(doc))
    return 0


def sensitivity_text(doc: dict[str, Any]) -> str:
    """The text form of ``gncbench flutter sensitivity``.

    Parameters
    ----------
    doc : dict
        ``n_points`` [count], the design points, and ``variants``: per variant ``name``,
        ``lqg_stable`` and ``reduced_stable`` [count] (design points with a stable loop).

    Returns
    -------
    str
        A header, the column names and one row per variant.
    """
    lines = [f"design points stabilised (of {doc['n_points']}) by the full-order LQG and the "
             "6-state reduced controller", f"{'lqg':>3} {'red':>3}  variant"]
    lines += [f"{r['lqg_stable']:3d} {r['reduced_stable']:3d}  {r['name']}"
              for r in doc["variants"]]
    return "\n".join(lines)


def _sensitivity(args: argparse.Namespace) -> int:
    from ..flutter.model.conditions import DESIGN_POINTS
    from ..flutter.studies.sensitivity import run_variants

    doc = {"n_points": len(DESIGN_POINTS),
           "variants": [{"name": r.name, "lqg_stable": r.lqg_stable,
                         "reduced_stable": r.reduced_stable} for r in run_variants()]}
    emit(args, doc, sensitivity_text(doc))
    return 0


def add_commands(cmds: argparse._SubParsersAction) -> None:
    """Add ``calibration`` and ``sensitivity`` to the ``flutter`` group.

    Parameters
    ----------
    cmds : argparse._SubParsersAction
        The sub-command collection of the ``flutter`` command group.
    """
    pc = cmds.add_parser(
        "calibration", help="the fitted section factor and the model's structural checks",
        description="Fit the one section factor of the model to the five measured air flutter "
        "pressures; print the model's errors (with the shipped factor), the leave-one-out "
        "errors, the state-space model against the direct p-k solution and the effect of the "
        "structural choices (docs/flutter_plant.md).")
    pc.add_argument("--json", action="store_true", help="print one JSON document")
    pc.set_defaults(func=_calibration, blas_threads=BLAS_THREADS)

    ps = cmds.add_parser(
        "sensitivity", help="the linear verdicts against the modelling choices",
        description="For each variant of the plant or the design, the design points (of 24) "
        "stabilised by the max-q LQG and its 6-state balanced truncation "
        "(docs/flutter_controllers.md).")
    ps.add_argument("--json", action="store_true", help="print one JSON document")
    ps.set_defaults(func=_sensitivity, blas_threads=BLAS_THREADS)
