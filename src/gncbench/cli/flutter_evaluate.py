"""Flutter commands owned by the evaluate part of the package: ``gncbench flutter evaluate``.

``--controller`` takes any key of :data:`gncbench.flutter.evaluation.registry.CONTROLLER_BUILDERS`;
a new
controller (the fuzzy one) becomes available here by adding its builder there.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .._blas import BLAS_THREADS
from ..errors import InputError
from ._names import CONTROLLER_NAMES

if TYPE_CHECKING:  # annotations only: the command imports the core when it runs
    from ..flutter.controllers.law import ControllerLaw
    from ..flutter.evaluation.evaluate import Evaluation
    from ..flutter.evaluation.fuzzy_diagnostics import (
        DesignCheck,
        FuzzyDiagnostics,
        Mode,
        RecordDiagnostics,
    )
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
                   help="order of the reduced controller (default 6; from the number of unstable "
                   "controller modes, kept exactly, to the full order: 2..16 for the shipped "
                   "max-q LQG)")
    p.add_argument("--fcl", metavar="FILE", default=None,
                   help="with --controller fuzzy: your own Kfuzz system (IEC 61131-7 FCL; "
                   "inputs x2hat in rad and x4hat in rad/s, output kfuzz) in place of the "
                   "shipped one")
    p.add_argument("--export-mat", metavar="FILE", default=None,
                   help="also write the controller to a MATLAB .mat file (a fuzzy controller: "
                   "gains, Kfuzz range, observer matrices, and its rule base as FILE with the "
                   "suffix .fcl beside it)")
    p.add_argument("--frozen-kfuzz", metavar="K", type=float, default=None,
                   help="with --export-mat and a fuzzy controller: also export the frozen-gain "
                   "linear controller at Kfuzz = K (within the controller's Kfuzz range) as "
                   "the A, B, C, D struct of the linear controllers")
    p.add_argument("--json", action="store_true", help="print one JSON document")
    p.set_defaults(func=_evaluate, blas_threads=BLAS_THREADS)


def _evaluate(args: argparse.Namespace) -> int:
    # the controllers and the evaluation: imported by the command, not by its parser
    from .._io import check_output_file
    from ..flutter.controllers.export_linear import save_mat
    from ..flutter.evaluation.evaluate import evaluate_controller
    from ..flutter.evaluation.registry import build_controller

    fuzzy = args.controller.startswith("fuzzy")
    if args.export_mat is not None:  # before the controller is designed
        check_output_file(args.export_mat, "--export-mat")
        if fuzzy:
            _check_fcl_beside(args.export_mat)
    if args.frozen_kfuzz is not None and (args.export_mat is None or not fuzzy):
        raise InputError("--frozen-kfuzz", args.frozen_kfuzz,
                         "only with --export-mat and a fuzzy controller")
    try:
        law = build_controller(args.controller, order=args.order, fcl=args.fcl)
    except InputError as exc:
        if exc.parameter in ("controller", "order", "fcl"):
            raise InputError(f"--{exc.parameter}", exc.value, exc.allowed, exc.reason) from None
        raise
    if "fuzzy_controller" in law.diagnostics:
        return _evaluate_fuzzy(args, law)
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
    if args.controller in _LQG_BASED:
        doc.update(_linear_summary(ev))
    if args.export_mat is not None:
        doc["exported_mat"] = str(args.export_mat)
    if args.fcl is not None:
        doc["fcl"] = str(args.fcl)
    text = _text(doc)
    if args.export_mat is not None:
        text += "\n" + _exported(args.export_mat, law.controller)
    emit(args, doc, text)
    return 0


_LQG_BASED = ("lqg", "lqg-scheduled", "reduced")
"""Controllers designed with the note's Eq. (8) weights (the linear output path)."""


def _linear_summary(ev: Evaluation) -> dict:
    """The units of the Eq. (8) weights and the thinnest disk margin, beside the verdict."""
    from ..flutter.controllers.note_units import NOTE_UNITS, NOTE_UNITS_SOURCE
    from ..flutter.studies.linear import margin_verdict, thinnest_margin

    t = thinnest_margin(ev)
    return {"weights_units": NOTE_UNITS.label, "weights_units_source": NOTE_UNITS_SOURCE,
            "thinnest_disk_margin": None if t is None else {
                "mach": t.mach, "q_psf": t.q_psf, "disk_margin": t.disk_margin,
                "gain_margin_lower": t.gain_margin_lower,
                "gain_margin_upper": t.gain_margin_upper},
            "margin_verdict": margin_verdict(ev, digits=3)}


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
    if "margin_verdict" in doc:  # the LQG-based controllers
        lines.append(f"{doc['controller']} {doc['margin_verdict']}; disk: balanced disk "
                     "margin alpha at each stable point")
        lines.append(f"Eq. (8) weights read on {doc['weights_units']} "
                     f"({doc['weights_units_source']})")
    return "\n".join(lines)


# --------------------------------------------------------------------------- fuzzy controllers


def _check_fcl_beside(path: str) -> Path:
    from .._io import check_output_file
    from ..flutter.controllers.fuzzy.export import fcl_path_for

    try:
        fcl = fcl_path_for(path)
    except InputError as exc:
        raise InputError("--export-mat", path, exc.allowed, exc.reason) from None
    return check_output_file(fcl, "--export-mat")


def _evaluate_fuzzy(args: argparse.Namespace, law: ControllerLaw) -> int:
    """``evaluate`` of a fuzzy controller: the design checks first, the export, the table."""
    from ..flutter.controllers.fuzzy.export import save_fuzzy_mat
    from ..flutter.controllers.law import condition_key
    from ..flutter.evaluation.evaluate import evaluate_controller
    from ..flutter.evaluation.fuzzy_diagnostics import diagnose
    from ..flutter.model.conditions import DESIGN_POINTS

    ctrl = law.diagnostics["fuzzy_controller"]
    design = law.diagnostics.get("design") or "custom"
    if args.frozen_kfuzz is not None:  # before the evaluation
        lo, hi = ctrl.k_range
        k = args.frozen_kfuzz
        if not (math.isfinite(k) and lo <= k <= hi):
            raise InputError("--frozen-kfuzz", k,
                             f"a Kfuzz in the controller's range [{lo:.6g}, {hi:.6g}]")
    written: list[str] = []
    files: dict[str, Any] = {}
    if args.export_mat is not None:
        try:
            mat, fcl = save_fuzzy_mat(ctrl, Path(args.export_mat), design=design,
                                      name=law.name, frozen_kfuzz=args.frozen_kfuzz,
                                      design_point=condition_key(DESIGN_POINTS.max_q_point))
        except OSError as exc:
            raise InputError("--export-mat", args.export_mat, "a writable file",
                             exc.strerror or str(exc)) from None
        frozen = ("" if args.frozen_kfuzz is None else
                  f", and the frozen-gain controller at Kfuzz = {args.frozen_kfuzz:g} "
                  f"(struct {law.name.replace('-', '_')}_frozen: A, B, C, D)")
        written.append(f"wrote {mat} (K1-K4, Kfuzz range, observer A, B, C, D, L{frozen}) "
                       f"and its rule base {fcl} (FCL)")
        files = {"exported_mat": str(mat), "exported_fcl": str(fcl)}
        if args.frozen_kfuzz is not None:
            files["exported_frozen_kfuzz"] = args.frozen_kfuzz
    ev = evaluate_controller(law)
    diag = diagnose(ctrl, design=design)
    doc = ev.to_cli_json()
    for p, d in zip(doc["points"], diag.points, strict=True):
        p["disk_margin"] = d.disk_margin_min  # the frozen-gain loops' smallest
    doc["units"]["disk_margin"] = ("fuzzy: smallest balanced disk margin of the frozen-gain "
                                   "loops over the Kfuzz range (0 if one is unstable)")
    doc["design"] = design
    doc["diagnostics"] = diag.to_json()
    doc.update(files)
    if args.fcl is not None:
        doc["fcl"] = str(args.fcl)
    if args.json:
        for line in written:
            sys.stderr.write(f"gncbench: {line}\n")
        emit(args, doc, "")
    else:
        emit(args, doc, "\n".join([_checks_text(diag, doc.get("fcl")), "", _text(doc), "",
                                    _diagnostics_text(diag), *written]))
    return 0


def _value(c: DesignCheck) -> tuple[str, str]:
    unit = "" if c.unit == "-" else f" {c.unit}"
    return f"{_fmt(c.value, '9.4g').strip()}{unit}", f"{c.relation} {c.limit:g}{unit}"


def _checks_text(diag: FuzzyDiagnostics, fcl: str | None = None) -> str:
    n_pass = sum(c.passed for c in diag.checks)
    own = "" if fcl is None else f" (its K1-K4 with the Kfuzz system {fcl})"
    lines = [f"design checks of the {diag.design} design{own}: {n_pass} of "
             f"{len(diag.checks)} pass"
             + ("" if diag.all_pass else " (FAIL: " + ", ".join(diag.failed) + ")")]
    for c in diag.checks:
        value, limit = _value(c)
        lines.append(f"  {c.verdict:4s}  {c.key:29s} {value:>13s}  {limit:<12s} {c.label}")
    return "\n".join(lines)


def _mode(m: Mode) -> str:
    return f"{m.real:.4g} +- {m.imag:.4g}j 1/s (damping ratio {m.damping:.3g})"


def _record_text(what: str, r: RecordDiagnostics) -> str:
    return (f"  {what} ({r.seconds:g} s sampled every {r.dt_s * 1e3:g} ms): on the flat part "
            f"x2hat {r.saturation_x2hat:.3f}, x4hat {r.saturation_x4hat:.3f} of the time; "
            f"RMS error / RMS state x2hat {r.tracking_x2hat:.3f}, x4hat {r.tracking_x4hat:.3f}; "
            f"peak command {r.peak_command_deg:.2f} deg; Kfuzz {r.kfuzz_range[0]:.3f}-"
            f"{r.kfuzz_range[1]:.3f}")


def _diagnostics_text(d: FuzzyDiagnostics) -> str:
    lo, hi = d.k_range
    worst = min(d.points, key=lambda p: p.disk_margin_min)
    mach, q, kf = d.fastest_at
    return "\n".join([
        f"diagnostics ({d.n_frozen} frozen gains over Kfuzz in [{lo:.4g}, {hi:.4g}]; at the "
        "max-q point unless stated):",
        f"  |K(j w_f)| at the flutter frequency w_f = {d.flutter_frequency_rad_s:.2f} rad/s: "
        f"{d.gain_at_k_min:.4g} at k_min, {d.gain_at_k_max:.4g} at k_max (rad per "
        f"accelerometer unit): influence R = {d.influence:.3f}",
        f"  least-damped closed-loop mode: {_mode(d.least_damped_k_min)} at k_min, "
        f"{_mode(d.least_damped_k_max)} at k_max",
        f"  compensator alone: largest real part {d.compensator_max_real:.4g} 1/s "
        f"(at Kfuzz = {d.compensator_max_real_k:.4g})",
        f"  frozen-gain disk margin: smallest {d.disk_margin_max_q:.4f} (at Kfuzz = "
        f"{d.disk_margin_max_q_k:.4g}); {d.disk_margin_max_q_ends[0]:.4f} at k_min, "
        f"{d.disk_margin_max_q_ends[1]:.4f} at k_max; over the 24 points smallest "
        f"{worst.disk_margin_min:.4f} (Mach {worst.mach:.2f}, {worst.q_psf:.0f} psf)",
        f"  surface flat beyond x2hat in [{d.flat_x2hat[0]:.4g}, {d.flat_x2hat[1]:.4g}] rad, "
        f"x4hat in [{d.flat_x4hat[0]:.4g}, {d.flat_x4hat[1]:.4g}] rad/s",
        _record_text("1 deg pitch disturbance", d.disturbance),
        _record_text("turbulence", d.turbulence),
        f"  fastest closed-loop eigenvalue {d.fastest_rad_s:.1f} 1/s (Mach {mach:.2f}, "
        f"{q:.0f} psf, Kfuzz = {kf:.3g}); |lambda| h = {d.fastest_rad_s * d.rk4_step_s:.3f} "
        f"at the RK4 step h = {d.rk4_step_s * 1e3:g} ms (real-axis bound 2.785)",
    ])
