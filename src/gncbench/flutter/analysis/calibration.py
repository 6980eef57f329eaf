"""Calibration of the model's one fitted factor against the measured flutter points.

The doublet-lattice forces are those of a thin lifting surface; a real NACA 0012 section
carries somewhat more lift per unit angle in inviscid flow (thickness) and somewhat less in a
real boundary layer. The model therefore has one factor, ``AeroModel.section_factor``
(``kappa``), on every aerodynamic force, identified from the measured flutter *dynamic
pressures* of ``data/papa_naca0012_flutter_air.csv`` (five air points). No Mach or density
exponents are fitted. The measured flutter *frequencies* are not used: they check the model.

At a fixed Mach number and speed of sound the airspeed is fixed and every aerodynamic force
is proportional to ``kappa q``, so the model's flutter pressure is exactly
``q_f(kappa) = q_f(1) / kappa`` and the frequency does not change. The least-squares fit of
the relative errors ``q_f(1) / (kappa q_meas) - 1`` is then closed-form,
``kappa = sum r_i**2 / sum r_i`` with ``r_i = q_f,i(1) / q_meas,i``, and so is its
leave-one-out error (each point predicted by the factor fitted on the other four).

:func:`calibrate_section_factor` returns the factor, the errors and the leave-one-out errors;
its result is :data:`~gncbench.flutter.model.wing.SECTION_FACTOR`, and a test re-runs it.
:func:`calibration_report` adds the model's structural checks (``gncbench flutter
calibration`` prints it).
"""

from __future__ import annotations

import csv
import dataclasses
from dataclasses import dataclass
from importlib import resources
from typing import Any

import numpy as np

from gncbench.errors import InputError
from gncbench.flutter.analysis.boundary import flutter_boundary
from gncbench.flutter.analysis.pk import pk_flutter
from gncbench.flutter.model.wing import DEFAULT_WING, Wing

__all__ = [
    "DATA_FILE",
    "CalibrationResult",
    "MeasuredFlutterPoint",
    "calibrate_section_factor",
    "calibration_report",
    "compare_with_data",
    "load_flutter_data",
    "with_section_factor",
]

DATA_FILE = "papa_naca0012_flutter_air.csv"
"""Name of the packaged data file (copy of the shared data file, with its source header)."""


@dataclass(frozen=True)
class MeasuredFlutterPoint:
    """One measured open-loop flutter point (Bennett; Rivera et al., NASA TM-104211).

    Attributes
    ----------
    mach : float
        Mach number (-).
    speed_of_sound_ftps : float
        Speed of sound, ft/s.
    density_slugft3 : float
        Density at flutter, slug/ft^3.
    q_psf : float
        Flutter dynamic pressure, psf.
    freq_hz : float
        Flutter frequency, Hz.
    reduced_frequency : float
        ``omega b / V`` (-).
    medium : str
        Test medium (``"air"``).
    """

    mach: float
    speed_of_sound_ftps: float
    density_slugft3: float
    q_psf: float
    freq_hz: float
    reduced_frequency: float
    medium: str = "air"


def load_flutter_data() -> tuple[MeasuredFlutterPoint, ...]:
    """The measured flutter points of the packaged data file, in file order.

    Returns
    -------
    tuple of MeasuredFlutterPoint
        One point per data row: Mach number, speed of sound (ft/s), density (slug/ft^3), flutter
        dynamic pressure (psf), frequency (Hz) and reduced frequency (-).
    """
    text = resources.files("gncbench").joinpath("data", DATA_FILE).read_text(encoding="utf-8")
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.startswith("#")]
    return tuple(
        MeasuredFlutterPoint(
            mach=float(r["mach"]),
            speed_of_sound_ftps=float(r["speed_of_sound_ftps"]),
            density_slugft3=float(r["density_slugpft3"]),
            q_psf=float(r["flutter_q_psf"]),
            freq_hz=float(r["flutter_freq_hz"]),
            reduced_frequency=float(r["reduced_freq"]),
        )
        for r in csv.DictReader(lines)
    )


def compare_with_data(
    wing: Wing = DEFAULT_WING, data: tuple[MeasuredFlutterPoint, ...] | None = None
) -> list[dict[str, Any]]:
    """Model flutter points against each measured one (same Mach and speed of sound).

    Parameters
    ----------
    wing : Wing
        Parameter set of the model.
    data : tuple of MeasuredFlutterPoint, optional
        Default: the packaged data file.

    Returns
    -------
    list of dict
        Per point: ``mach``, ``speed_of_sound_ftps``, ``q_measured_psf``, ``q_model_psf``,
        ``q_error`` (relative, -), ``f_measured_hz``, ``f_model_hz``, ``f_error`` (relative).
    """
    pts = load_flutter_data() if data is None else data
    out = []
    for p in pts:
        fp = flutter_boundary(p.mach, medium=p.medium, speed_of_sound_ftps=p.speed_of_sound_ftps,
                              wing=wing)
        out.append({
            "mach": p.mach,
            "speed_of_sound_ftps": p.speed_of_sound_ftps,
            "q_measured_psf": p.q_psf,
            "q_model_psf": fp.q_psf,
            "q_error": fp.q_psf / p.q_psf - 1.0,
            "f_measured_hz": p.freq_hz,
            "f_model_hz": fp.freq_hz,
            "f_error": fp.freq_hz / p.freq_hz - 1.0,
        })
    return out


@dataclass(frozen=True)
class CalibrationResult:
    """Result of :func:`calibrate_section_factor`.

    Attributes
    ----------
    section_factor : float
        Calibrated factor ``kappa`` on every aerodynamic force (-).
    rms_q_error : float
        RMS relative error of the flutter dynamic pressure at the optimum (-).
    max_abs_q_error : float
        Largest absolute relative error of the flutter dynamic pressure (-).
    leave_one_out_q_errors : tuple of float
        Relative error at each point of the factor fitted on the other points (-).
    uncalibrated_q_errors : tuple of float
        Relative errors with ``kappa = 1`` (-).
    comparison : list of dict
        :func:`compare_with_data` at the optimum.
    """

    section_factor: float
    rms_q_error: float
    max_abs_q_error: float
    leave_one_out_q_errors: tuple[float, ...]
    uncalibrated_q_errors: tuple[float, ...]
    comparison: list[dict[str, Any]]


def with_section_factor(wing: Wing, section_factor: float) -> Wing:
    """A copy of ``wing`` with the calibrated factor replaced.

    Parameters
    ----------
    wing : Wing
        Parameter set to copy.
    section_factor : float
        Factor on every aerodynamic force (-).

    Returns
    -------
    Wing
        The copy (``wing`` itself is unchanged).
    """
    return dataclasses.replace(
        wing, aero=dataclasses.replace(wing.aero, section_factor=float(section_factor)))


def _fit(r: np.ndarray) -> float:
    return float(np.sum(r**2) / np.sum(r))


def calibrate_section_factor(
    wing: Wing = DEFAULT_WING,
    data: tuple[MeasuredFlutterPoint, ...] | None = None,
) -> CalibrationResult:
    """Fit the section factor to the measured flutter pressures (closed form, module doc).

    Parameters
    ----------
    wing : Wing
        Parameter set to calibrate (its own ``section_factor`` is replaced by 1 first).
    data : tuple of MeasuredFlutterPoint, optional
        Default: the packaged data file (at least two points).

    Returns
    -------
    CalibrationResult

    Raises
    ------
    InputError
        With fewer than two data points.
    """
    pts = load_flutter_data() if data is None else tuple(data)
    if len(pts) < 2:
        raise InputError("data", len(pts), "at least 2 measured flutter points")
    base = compare_with_data(with_section_factor(wing, 1.0), pts)
    r = np.array([c["q_model_psf"] / c["q_measured_psf"] for c in base])
    kappa = _fit(r)
    loo = tuple(float(r[i] / _fit(np.delete(r, i)) - 1.0) for i in range(r.size))
    comp = compare_with_data(with_section_factor(wing, kappa), pts)
    err = np.array([c["q_error"] for c in comp])
    return CalibrationResult(
        section_factor=kappa,
        rms_q_error=float(np.sqrt(np.mean(err**2))),
        max_abs_q_error=float(np.abs(err).max()),
        leave_one_out_q_errors=loo,
        uncalibrated_q_errors=tuple(float(x - 1.0) for x in r),
        comparison=comp,
    )


def _variant_effects(wing: Wing) -> dict[str, list[float]]:
    """Relative change of the flutter pressure at each measured point per model variant."""
    base = [c["q_model_psf"] for c in compare_with_data(wing)]
    s = wing.assumptions
    variants = {
        "stiffness from measured frequencies": dataclasses.replace(
            s, stiffness_source="measured-frequencies"),
        "structural damping 0.001": dataclasses.replace(
            s, damping_ratio_plunge=0.001, damping_ratio_pitch=0.001),
        "structural damping 0.002": dataclasses.replace(
            s, damping_ratio_plunge=0.002, damping_ratio_pitch=0.002),
    }
    out = {}
    for name, a in variants.items():
        q = [c["q_model_psf"] for c in compare_with_data(dataclasses.replace(wing, assumptions=a))]
        out[name] = [x / y - 1.0 for x, y in zip(q, base, strict=True)]
    return out


def calibration_report(wing: Wing = DEFAULT_WING) -> dict[str, Any]:
    """The fitted factor, the model's errors and its structural checks, as one document.

    What ``gncbench flutter calibration`` prints: the factor fitted on ``wing``
    (:func:`calibrate_section_factor`), the errors of the model as every command runs it
    (``wing``'s own ``section_factor``, for the package's wing
    :data:`~gncbench.flutter.model.wing.SECTION_FACTOR`, the fit rounded to four digits, which
    ``flutter boundary --compare-data`` and the report print: one computation), the
    state-space model against the direct p-k solution (``kappa = 1``), and the effect of the
    structural choices on the flutter pressure.

    Parameters
    ----------
    wing : Wing
        Parameter set of the model.

    Returns
    -------
    dict
        ``section_factor_fit`` (-), the fitted factor; ``section_factor_model`` (-),
        ``wing``'s; ``rms_q_error`` and ``max_abs_q_error`` (relative, -) of the model;
        ``points``: per measured point ``mach``, ``q_error``, ``uncalibrated_q_error``,
        ``leave_one_out_q_error`` and ``f_error`` (relative, -); ``pk_check``: per point
        ``mach``, ``q_model_psf`` and ``q_pk_psf`` (psf) and ``difference`` (relative, -);
        ``variant_effects``: variant name -> relative change of the flutter pressure at each
        point (-).
    """
    res = calibrate_section_factor(wing)
    comp = compare_with_data(wing)
    err = np.array([c["q_error"] for c in comp])
    raw = with_section_factor(wing, 1.0)
    pk_check = []
    for c, p in zip(compare_with_data(raw), load_flutter_data(), strict=True):
        pk = pk_flutter(p.mach, p.speed_of_sound_ftps, raw)
        pk_check.append({"mach": p.mach, "q_model_psf": c["q_model_psf"], "q_pk_psf": pk.q_psf,
                         "difference": c["q_model_psf"] / pk.q_psf - 1.0})
    return {
        "section_factor_fit": res.section_factor,
        "section_factor_model": wing.aero.section_factor,
        "rms_q_error": float(np.sqrt(np.mean(err**2))),
        "max_abs_q_error": float(np.abs(err).max()),
        "points": [
            {"mach": c["mach"], "q_error": c["q_error"], "uncalibrated_q_error": u,
             "leave_one_out_q_error": lo, "f_error": c["f_error"]}
            for c, u, lo in zip(comp, res.uncalibrated_q_errors, res.leave_one_out_q_errors,
                                strict=True)
        ],
        "pk_check": pk_check,
        "variant_effects": _variant_effects(wing),
    }
