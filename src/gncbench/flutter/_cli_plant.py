"""Flutter commands owned by the plant part of the package: ``boundary`` and ``plant``."""

from __future__ import annotations

import argparse
import contextlib
from collections.abc import Iterator

import numpy as np

from ..errors import InputError
from .conditions import MEDIA, Q_PSF_MAX, SPEED_OF_SOUND_RANGE_FTPS, FlightCondition

__all__ = ["add_commands"]

_OPTION = {"mach": "--mach", "q_psf": "--q-psf", "speed_of_sound_ftps": "--speed-of-sound",
           "medium": "--medium"}


@contextlib.contextmanager
def _options() -> Iterator[None]:
    """Name the command-line option (``--speed-of-sound``) in errors of the API checks."""
    try:
        yield
    except InputError as exc:
        if exc.parameter in _OPTION:
            raise InputError(_OPTION[exc.parameter], exc.value, exc.allowed.replace(
                exc.parameter, _OPTION[exc.parameter]), exc.reason) from None
        raise


def _boundary(args: argparse.Namespace) -> int:
    from ..cli import emit
    from .boundary import flutter_boundary

    with _options():  # every Mach number is checked before the first boundary is computed
        for m in args.mach:
            FlightCondition(m, 1.0, args.medium, args.speed_of_sound)
    pts = [
        flutter_boundary(m, medium=args.medium, speed_of_sound_ftps=args.speed_of_sound)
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
    from ..cli import emit
    from .plant import (
        INPUT_NAMES,
        INPUT_UNITS,
        OUTPUT_NAMES,
        OUTPUT_UNITS,
        STATE_NAMES,
        STATE_UNITS,
        plant_matrices,
    )

    with _options():
        fc = FlightCondition(args.mach, args.q_psf, args.medium, args.speed_of_sound)
    pm = plant_matrices(fc.mach, fc.q_pa, fc.speed_of_sound)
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
        "stable": bool(np.all(eig.real < 0.0)),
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


def _add_medium(p: argparse.ArgumentParser) -> None:
    p.add_argument("--medium", default="air", choices=sorted(MEDIA),
                   help="test medium (default: %(default)s)")
    p.add_argument("--speed-of-sound", dest="speed_of_sound", type=float, default=None,
                   metavar="FTPS",
                   help=f"speed of sound, ft/s, {SPEED_OF_SOUND_RANGE_FTPS[0]:g} to "
                   f"{SPEED_OF_SOUND_RANGE_FTPS[1]:g} (default: the medium's nominal value, "
                   "1100 for air, 500 for r12)")
    p.add_argument("--json", action="store_true", help="print one JSON document")


def add_commands(cmds: argparse._SubParsersAction) -> None:
    """Add ``boundary`` and ``plant`` to the ``flutter`` group."""
    pb = cmds.add_parser("boundary", help="open-loop flutter boundary of the plant model")
    pb.add_argument("--mach", type=float, nargs="+", required=True, metavar="M",
                    help="Mach number(s), subsonic model: 0.05 <= M <= 0.85")
    _add_medium(pb)
    pb.set_defaults(func=_boundary)

    pp = cmds.add_parser("plant", help="state-space matrices of the plant at one condition")
    pp.add_argument("--mach", type=float, required=True, metavar="M", help="Mach number")
    pp.add_argument("--q-psf", dest="q_psf", type=float, required=True, metavar="Q",
                    help=f"dynamic pressure, psf, 0 < Q <= {Q_PSF_MAX:g}")
    _add_medium(pp)
    pp.set_defaults(func=_plant)
