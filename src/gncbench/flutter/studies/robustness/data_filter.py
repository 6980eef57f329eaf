"""The flutter-data filter: condition the parameter draws on the measured flutter pressures.

A draw of :class:`gncbench.flutter.studies.robustness.uncertainty.UncertaintyModel` is kept only if
the
perturbed open loop still brackets every measured open-loop flutter pressure of the packaged
data file within a tolerance (:func:`matches_flutter_data`); the study redraws from the same
per-sample stream until one is kept (rejection sampling), configured by
:class:`FlutterDataFilter`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from gncbench._validate import check_int, check_range
from gncbench.flutter.analysis.calibration import load_flutter_data
from gncbench.flutter.model.wing import DEFAULT_WING, Wing
from gncbench.flutter.studies.robustness.uncertainty import Perturbation, perturbed_plant_matrices
from gncbench.units import FT, PSF

__all__ = [
    "FlutterDataFilter",
    "matches_flutter_data",
    "measured_flutter_points",
]


@dataclass(frozen=True)
class FlutterDataFilter:
    """Keep only the draws whose open-loop flutter boundary agrees with the measured one.

    The parameter errors of :class:`UncertaintyModel` are drawn independently of the flutter
    measurements that calibrated the model, and many of them move the open-loop flutter
    pressure by more than the measurements allow (about +-13 % at the 5-95 % quantiles,
    ``docs/flutter_robustness.md``). With this filter a sample is redrawn (from the same
    stream, so still reproducible) until, at every measured flutter point of the packaged data
    file (air, Mach 0.30-0.82), the perturbed open loop is stable at ``(1 - tolerance) q_meas``
    and unstable at ``(1 + tolerance) q_meas``: the draws are then conditioned on "the model
    reproduces the measured flutter pressures within the tolerance", a rejection-sampling
    posterior of the errors with a uniform prior.

    Attributes
    ----------
    tolerance : float
        Relative band around each measured flutter pressure (-), ``0 < tolerance <= 1``.
        Default 0.10: the calibrated model's own residuals are within 4 % and its
        leave-one-out prediction errors within 10 % (``docs/flutter_plant.md``).
    max_draws : int
        Draws tried per sample before the sample fails with ``ConvergenceError`` (recorded
        as a failed case), ``1 <= max_draws <= 100000``.
    """

    tolerance: float = 0.10
    max_draws: int = 1000

    def __post_init__(self) -> None:
        check_range("tolerance", self.tolerance, 0.0, 1.0, lo_open=True)
        check_int("max_draws", self.max_draws, 1, 100_000)


def measured_flutter_points() -> tuple[tuple[float, float, float], ...]:
    """The measured open-loop flutter points of the packaged data file (air, Mach 0.30-0.82).

    Returns
    -------
    tuple of (mach, speed_of_sound_ftps, q_psf)
        Mach number (-), speed of sound (ft/s) and measured flutter dynamic pressure (psf) of
        each point, in file order.
    """
    return tuple((m.mach, m.speed_of_sound_ftps, m.q_psf) for m in load_flutter_data())


def matches_flutter_data(p: Perturbation, tolerance: float,
                         measured: Sequence[tuple[float, float, float]] | None = None,
                         wing: Wing = DEFAULT_WING) -> bool:
    """Whether the perturbed open loop brackets every measured flutter pressure.

    Parameters
    ----------
    p : Perturbation
    tolerance : float
        Relative band (-): stable at ``(1 - tolerance) q``, unstable at ``(1 + tolerance) q``.
    measured : sequence of (mach, speed_of_sound_ftps, q_psf), optional
        Default: the packaged measured flutter points.
    wing : Wing
        Nominal parameter set.

    Returns
    -------
    bool
    """
    pts = measured_flutter_points() if measured is None else measured
    for mach, a_ftps, q_psf in pts:
        q = np.array([1.0 - tolerance, 1.0 + tolerance]) * q_psf * PSF
        pm = perturbed_plant_matrices(mach, q, a_ftps * FT, p, wing)
        lo, hi = np.linalg.eigvals(pm.A).real.max(axis=-1)
        if not (lo < 0.0 <= hi):
            return False
    return True
