"""Flutter commands owned by the plant part of the package: ``boundary``, ``plant``,
``diagnostics`` and ``build-aero``.

The flutter package (NumPy, SciPy, python-control) is imported by the commands, not by their
parsers, so ``gncbench flutter --help`` loads none of it."""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import re
import sys
from collections.abc import Iterator
from types import MappingProxyType
from typing import Any

from .._blas import BLAS_THREADS
from .._validate import check_int, check_range
from ..errors import InputError
from ._names import MEDIA_NAMES, Q_PSF_MAX, SPEED_OF_SOUND_RANGE_FTPS
from .output import emit

__all__ = ["add_commands"]

_OPTION = MappingProxyType({
    "mach": "--mach", "q_psf": "--q-psf", "speed_of_sound_ftps": "--speed-of-sound",
    "medium": "--medium"})


@contextlib.contextmanager
def _options() -> Iterator[None]:
    """Name the command-line option (``--speed-of-sound``) in errors of the API checks."""
    try:
        yield
    except InputError as exc:
        if exc.parameter in _OPTION:
            raise exc.renamed(_OPTION[exc.parameter], exc.allowed.replace(
                exc.parameter, _OPTION[exc.parameter])) from None
        raise


@contextlib.contextmanager
def _renamed(option: str, fields: dict[str, str]) -> Iterator[None]:
    """Name ``option`` and its metavar (``--mesh NC``) in errors of the API field checks."""
    try:
        yield
    except InputError as exc:
        if exc.parameter in fields:
            meta = fields[exc.parameter]
            allowed = re.sub(rf"\b{exc.parameter}\b", meta, exc.allowed)
            raise exc.renamed(f"{option} {meta}", allowed) from None
        raise


def _wing(args: argparse.Namespace) -> Any:
    from ..flutter.model.wing import DEFAULT_WING
    from ..flutter.model.wing_file import load_wing

    if getattr(args, "wing", None) is None:
        return DEFAULT_WING

    return load_wing(args.wing)


def _compare(args: argparse.Namespace) -> int:
    from ..flutter.analysis.calibration import compare_with_data

    rows = compare_with_data(_wing(args))
    lines = [f"{'mach':>6} {'a_ftps':>8} {'q_meas':>8} {'q_model':>8} {'q_err%':>7} "
             f"{'f_meas':>7} {'f_model':>7} {'f_err%':>7}"]
    lines += [f"{c['mach']:6.2f} {c['speed_of_sound_ftps']:8.1f} {c['q_measured_psf']:8.1f} "
              f"{c['q_model_psf']:8.1f} {100 * c['q_error']:+7.1f} {c['f_measured_hz']:7.2f} "
              f"{c['f_model_hz']:7.2f} {100 * c['f_error']:+7.1f}" for c in rows]
    qe = max(abs(c["q_error"]) for c in rows)
    fe = max(abs(c["f_error"]) for c in rows)
    lines.append(f"max |q error| {100 * qe:.1f} %, max |f error| {100 * fe:.1f} % "
                 f"at {len(rows)} measured air points")
    emit(args, rows, "\n".join(lines))
    return 0


def _boundary(args: argparse.Namespace) -> int:
    from ..flutter.analysis.boundary import flutter_boundary
    from ..flutter.model.conditions import FlightCondition

    if args.compare_data:  # the parser requires exactly one of --compare-data and --mach
        return _compare(args)
    with _options():  # every Mach number is checked before the first boundary is computed
        for m in args.mach:
            FlightCondition(m, 1.0, args.medium, args.speed_of_sound)
    wing = _wing(args)
    pts = [
        flutter_boundary(m, medium=args.medium, speed_of_sound_ftps=args.speed_of_sound,
                         wing=wing)
        for m in args.mach
    ]
    obj = [
        {
            "mach": p.mach,
            "medium": p.medium,
            "speed_of_sound_ftps": p.speed_of_sound_ftps,
            "flutter_q_psf": p.q_psf,
            "flutter_freq_hz": p.freq_hz,
            "flutter_speed_ftps": p.velocity_ftps,
            "density_slugft3": p.density_slugft3,
            "reduced_frequency": p.reduced_frequency,
            "kind": p.kind,
        }
        for p in pts
    ]
    lines = [f"{'mach':>6} {'a_ftps':>8} {'q_psf':>9} {'f_Hz':>7} {'k':>7}  medium"]
    lines += [
        f"{p.mach:6.3f} {p.speed_of_sound_ftps:8.1f} {p.q_psf:9.2f} {p.freq_hz:7.3f} "
        f"{p.reduced_frequency:7.4f}  {p.medium}"
        for p in pts
    ]
    emit(args, obj, "\n".join(lines))
    return 0


def _labels(names: tuple[str, ...], units: tuple[str, ...]) -> str:
    return ", ".join(f"{n} [{u}]" for n, u in zip(names, units, strict=True))


def _plant(args: argparse.Namespace) -> int:
    import numpy as np

    from ..flutter.model.conditions import FlightCondition
    from ..flutter.model.plant import (
        INPUT_NAMES,
        INPUT_UNITS,
        OUTPUT_NAMES,
        OUTPUT_UNITS,
        plant_matrices,
        state_names,
        state_units,
    )
    from ..flutter.stability import is_stable

    with _options():
        fc = FlightCondition(args.mach, args.q_psf, args.medium, args.speed_of_sound)
    wing = _wing(args)
    pm = plant_matrices(fc.mach, fc.q_pa, fc.speed_of_sound, wing)
    nl = pm.poles.size
    STATE_NAMES, STATE_UNITS = state_names(nl), state_units(nl)
    eig = np.linalg.eigvals(pm.A)
    obj = {
        "condition": {
            "mach": fc.mach, "q_psf": fc.q_psf, "medium": fc.medium,
            "speed_of_sound_ftps": fc.speed_of_sound_ftps,
            "velocity_mps": fc.velocity, "density_kgpm3": fc.density,
        },
        "states": [{"name": n, "unit": u} for n, u in zip(STATE_NAMES, STATE_UNITS, strict=True)],
        "inputs": [{"name": n, "unit": u} for n, u in zip(INPUT_NAMES, INPUT_UNITS, strict=True)],
        "outputs": [{"name": n, "unit": u}
                    for n, u in zip(OUTPUT_NAMES, OUTPUT_UNITS, strict=True)],
        "A": pm.A, "B": pm.B, "C": pm.C, "D": pm.D,
        "eigenvalues": [{"re": float(e.real), "im": float(e.imag)} for e in eig],
        "stable": is_stable(eig),
    }
    with np.printoptions(precision=5, suppress=False, linewidth=120):
        text = (
            f"plant at Mach {fc.mach:g}, q = {fc.q_psf:g} psf, {fc.medium}, "
            f"a = {fc.speed_of_sound_ftps:g} ft/s (SI inside)\n"
            f"states: {_labels(STATE_NAMES, STATE_UNITS)}\n"
            f"inputs: {_labels(INPUT_NAMES, INPUT_UNITS)}\n"
            f"outputs: {_labels(OUTPUT_NAMES, OUTPUT_UNITS)}\n"
            f"A =\n{pm.A}\nB =\n{pm.B}\nC =\n{pm.C}\nD =\n{pm.D}\n"
            f"eigenvalues (1/s) =\n{np.sort_complex(eig)}\n"
            f"open-loop {'stable' if obj['stable'] else 'UNSTABLE'}"
        )
    emit(args, obj, text)
    return 0


def _diagnostics(args: argparse.Namespace) -> int:
    import numpy as np

    from ..flutter.analysis.diagnostics import control_derivatives, flutter_mode_residue
    from ..flutter.model.conditions import DESIGN_POINTS, MACH_MAX, MACH_MIN

    wing = _wing(args)
    for m in args.mach:  # the Mach range of every flight condition (boundary, plant)
        check_range("--mach", m, MACH_MIN, MACH_MAX,
                    reason="the plant model is subsonic (Prandtl-Glauert), not transonic")
    derivs = control_derivatives(args.mach, wing)
    residues = [flutter_mode_residue(fc, args.sensor, wing) for fc in DESIGN_POINTS]
    obj = {
        "control_derivatives": [vars(d) for d in derivs],
        "sensor": args.sensor,
        "residues": [{"mach": r.mach, "q_psf": r.q_psf, "pole_re": r.pole.real,
                      "pole_im": r.pole.imag, "magnitude": r.magnitude,
                      "phase_deg": r.phase_deg} for r in residues],
    }
    lines = [f"{'mach':>6} {'CL_alpha':>9} {'x_ac/c':>7} {'CL_delta':>9} {'Cm_delta':>9}"]
    lines += [f"{d.mach:6.3f} {d.cl_alpha:9.4f} {d.x_ac:7.4f} {d.cl_delta:9.4f} "
              f"{d.cm_delta:+9.5f}" for d in derivs]
    lines.append(f"\nflutter-mode residue, delta_cmd -> {args.sensor} (design points, air)")
    lines.append(f"{'mach':>6} {'q_psf':>6} {'Re pole':>8} {'f_Hz':>6} {'|res|':>9} "
                 f"{'phase':>7}")
    lines += [f"{r.mach:6.2f} {r.q_psf:6.0f} {r.pole.real:+8.3f} "
              f"{r.pole.imag / (2 * np.pi):6.3f} {r.magnitude:9.3g} {r.phase_deg:+7.1f}"
              for r in residues]
    emit(args, obj, "\n".join(lines))
    return 0


def _available_cpus() -> int:
    from ..sweep.arguments import available_cpus  # the package's one CPU count

    return available_cpus()


def _build_aero(args: argparse.Namespace) -> int:
    from importlib import resources

    from ..flutter.model.aero_tables import (
        SHIPPED_TABLE,
        TABLE_MACHS,
        TABLE_REDUCED_FREQUENCIES,
        build_table,
    )
    from ..flutter.model.geometry import Mesh

    if args.out is not None:  # before the build (minutes), not after it
        from .._io import check_output_file

        check_output_file(args.out, "--out")
    wing = _wing(args)
    if args.flap_span is not None:
        start, end = args.flap_span
        with _renamed("--flap-span", {"flap_span_start": "START", "flap_span_end": "END"}):
            wing = dataclasses.replace(wing, assumptions=dataclasses.replace(
                wing.assumptions, flap_span_start=start, flap_span_end=end))
    machs = TABLE_MACHS[::4] if args.coarse else TABLE_MACHS
    ks = TABLE_REDUCED_FREQUENCIES[::4] if args.coarse else TABLE_REDUCED_FREQUENCIES
    with _renamed("--mesh", {"n_chord": "NC", "n_span": "NS"}):
        mesh = Mesh(*args.mesh)
    workers = _available_cpus() if args.workers is None else args.workers
    check_int("--workers", workers, 1)
    tab = build_table(wing.geometry(), mesh, machs, ks, progress=not args.no_progress,
                      workers=workers)
    if args.out is None:
        out = resources.files("gncbench").joinpath("data", SHIPPED_TABLE)
    else:
        out = args.out
    path = tab.save(str(out))
    print(f"table: {path} ({len(machs)} Mach x {len(ks)} k, mesh {mesh.n_chord} x "
          f"{mesh.n_span}, {tab.source}, {workers} process{'es' if workers > 1 else ''})",
          file=sys.stderr)
    return 0


def _add_wing(p: argparse.ArgumentParser) -> None:
    p.add_argument("--wing", default=None, metavar="FILE",
                   help="TOML file of another rectangular wall-mounted wing "
                   "(docs/flutter_plant.md)")


def _add_medium(p: argparse.ArgumentParser) -> None:
    p.add_argument("--medium", default="air", choices=sorted(MEDIA_NAMES),
                   help="test medium (default: %(default)s)")
    p.add_argument("--speed-of-sound", dest="speed_of_sound", type=float, default=None,
                   metavar="FTPS",
                   help=f"speed of sound, ft/s, {SPEED_OF_SOUND_RANGE_FTPS[0]:g} to "
                   f"{SPEED_OF_SOUND_RANGE_FTPS[1]:g} (default: the medium's nominal value, "
                   "1100 for air, 500 for r12)")
    p.add_argument("--json", action="store_true", help="print one JSON document")


def add_commands(cmds: argparse._SubParsersAction) -> None:
    """Add ``boundary`` and ``plant`` to the ``flutter`` group.

    Parameters
    ----------
    cmds : argparse._SubParsersAction
        The sub-command collection of the ``flutter`` command group.
    """
    pb = cmds.add_parser("boundary", help="open-loop flutter boundary of the plant model")
    what = pb.add_mutually_exclusive_group(required=True)  # a missing --mach: argparse's line
    what.add_argument("--mach", type=float, nargs="+", default=[], metavar="M",
                      help="Mach number(s), subsonic model: 0.05 <= M <= 0.85")
    what.add_argument("--compare-data", action="store_true",
                      help="compare with the measured air flutter points instead")
    _add_medium(pb)
    _add_wing(pb)
    pb.set_defaults(func=_boundary, blas_threads=BLAS_THREADS)

    pp = cmds.add_parser("plant", help="state-space matrices of the plant at one condition")
    pp.add_argument("--mach", type=float, required=True, metavar="M", help="Mach number")
    pp.add_argument("--q-psf", dest="q_psf", type=float, required=True, metavar="Q",
                    help=f"dynamic pressure, psf, 0 < Q <= {Q_PSF_MAX:g}")
    _add_medium(pp)
    _add_wing(pp)
    pp.set_defaults(func=_plant, blas_threads=BLAS_THREADS)

    pd = cmds.add_parser("diagnostics", help="control-surface derivatives and flutter-mode "
                         "residues of the plant")
    pd.add_argument("--mach", type=float, nargs="+", default=[0.3, 0.5, 0.6, 0.7, 0.77, 0.82],
                    metavar="M", help="Mach numbers of the derivatives (default: %(default)s)")
    pd.add_argument("--sensor", default="accel",
                    choices=["accel", "accel_le", "accel_3c4", "accel_te", "theta", "thetadot"],
                    help="output of the residues (default: %(default)s)")
    pd.add_argument("--json", action="store_true", help="print one JSON document")
    _add_wing(pd)
    pd.set_defaults(func=_diagnostics, blas_threads=BLAS_THREADS)

    pa = cmds.add_parser("build-aero", help="regenerate the doublet-lattice table (needs the "
                         "aero extra)")
    pa.add_argument("--out", default=None, metavar="FILE",
                    help="output .npz (default: the package's shipped table)")
    pa.add_argument("--mesh", type=int, nargs=2, default=[12, 14], metavar=("NC", "NS"),
                    help="chordwise and half-span boxes (default: 12 14)")
    pa.add_argument("--flap-span", type=float, nargs=2, default=None, metavar=("START", "END"),
                    help="control-surface edges, fractions of the span from the wall")
    pa.add_argument("--coarse", action="store_true",
                    help="every fourth Mach number and reduced frequency only (tests)")
    pa.add_argument("--workers", type=int, default=None, metavar="N",
                    help="processes of the build, N >= 1 (default: the available cores; the "
                    "table is the same for any N)")
    pa.add_argument("--no-progress", action="store_true", help="no progress bar")
    _add_wing(pa)
    pa.set_defaults(func=_build_aero, blas_threads=BLAS_THREADS)
