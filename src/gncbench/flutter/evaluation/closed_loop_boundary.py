"""The closed-loop flutter boundary: the highest dynamic pressure a controller keeps stable.

At one Mach number, :func:`closed_loop_boundary` scans the dynamic pressure, takes the largest
real part of the closed-loop eigenvalues at each q (over all the frozen-gain systems of a
nonlinear law), and refines every change of stability with :func:`scipy.optimize.brentq` on
the stability excess (:func:`gncbench.flutter.stability.stability_excess`, continuous in q), as
the open-loop counterpart :mod:`gncbench.flutter.analysis.boundary` does. A law designed per point
(``lqg-scheduled``) is redesigned at every q tried.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import brentq

from gncbench._validate import check_positive
from gncbench.errors import ConvergenceError, InputError
from gncbench.flutter.analysis.simulate import closed_loop
from gncbench.flutter.controllers.law import ControllerLaw, PlantFn, default_plant_fn, siso
from gncbench.flutter.model.conditions import FlightCondition
from gncbench.flutter.stability import is_stable, stability_excess

__all__ = ["BoundaryPoint", "closed_loop_boundary", "condition_at"]


def condition_at(mach: float, q_psf: float) -> Any:
    """The design condition at ``mach`` (-) and ``q_psf`` (psf), in air at 1100 ft/s.

    Parameters
    ----------
    mach : float
        Mach number (-).
    q_psf : float
        Dynamic pressure, psf.

    Returns
    -------
    FlightCondition
        The condition in air (Mach number, dynamic pressure in psf).
    """
    return FlightCondition(mach, q_psf)



@dataclass(frozen=True)
class BoundaryPoint:
    """Closed-loop stability along the dynamic-pressure axis at one Mach number.

    Attributes
    ----------
    mach : float
    stable_intervals_psf : tuple of (float, float)
        Maximal intervals of q (psf) found stable, ends refined by :func:`scipy.optimize.brentq`
        to ``tol_psf``; an interval ending at ``q_max_psf`` may continue above it.
    q_flutter_psf : float or None
        The highest dynamic pressure kept stable (psf): the upper end of the highest stable
        interval; None if the closed loop is still stable at ``q_max_psf``.
    freq_hz : float or None
        Frequency of the critical closed-loop mode just above ``q_flutter_psf`` (Hz).
    onset_psf : float or None
        Lowest q above ``q_min_psf`` at which the closed loop is unstable (psf), i.e. the end
        of the first stable interval (None if stable over the whole scan).
    q_min_psf, q_max_psf, step_psf : float
        Scan interval and step (psf); an instability window narrower than the step can be
        missed.
    """

    mach: float
    stable_intervals_psf: tuple[tuple[float, float], ...]
    q_flutter_psf: float | None
    freq_hz: float | None
    onset_psf: float | None
    q_min_psf: float
    q_max_psf: float
    step_psf: float


def closed_loop_boundary(
    law: ControllerLaw,
    mach: float,
    *,
    plant_fn: PlantFn | None = None,
    condition_fn: Callable[[float, float], Any] | None = None,
    q_min_psf: float = 25.0,
    q_max_psf: float = 500.0,
    step_psf: float = 12.5,
    tol_psf: float = 0.25,
) -> BoundaryPoint:
    """Where ``law`` keeps the loop stable along q at ``mach`` (scan + root finding).

    The q axis is scanned from ``q_min_psf`` to ``q_max_psf`` in ``step_psf`` steps; every
    change of stability between two scan points is refined by :func:`scipy.optimize.brentq`
    on the stability excess to ``tol_psf``. A law designed per point ("lqg-scheduled") is
    redesigned at every q tried.

    Parameters
    ----------
    law : ControllerLaw
    mach : float
        Mach number (-).
    plant_fn : callable, optional
        Plant factory.
    condition_fn : callable, optional
        ``condition_fn(mach, q_psf)`` -> flight condition (default
        :class:`gncbench.flutter.model.conditions.FlightCondition` in air, a = 1100 ft/s).
    q_min_psf, q_max_psf, step_psf, tol_psf : float
        Scan interval, scan step and root tolerance (psf).

    Returns
    -------
    BoundaryPoint

    Raises
    ------
    ConvergenceError
        If the root finder does not converge on a change of stability.
    """
    check_positive("step_psf", step_psf)
    check_positive("tol_psf", tol_psf)
    check_positive("q_min_psf", q_min_psf)
    if q_max_psf <= q_min_psf:
        raise InputError("q_max_psf", q_max_psf, f"> q_min_psf = {q_min_psf:g}")
    pf = default_plant_fn() if plant_fn is None else plant_fn
    cf = condition_at if condition_fn is None else condition_fn

    def worst(q: float) -> tuple[float, float]:
        """Largest real part (1/s) over the law's systems at q and its mode's frequency (Hz)."""
        cond = cf(mach, q)
        plant = siso(pf(cond))
        best = (-math.inf, 0.0)
        for k in law.systems_at(cond, plant):
            e = closed_loop(plant, k).eigenvalues
            j = int(np.argmax(e.real))
            best = max(best, (float(e[j].real), abs(float(e[j].imag)) / (2 * math.pi)))
        return best

    def excess(q: float) -> float:
        return stability_excess(worst(q)[0])

    n = math.ceil((q_max_psf - q_min_psf) / step_psf) + 1
    qs = np.linspace(q_min_psf, q_max_psf, n)
    stab = [is_stable(worst(float(q))[0]) for q in qs]

    def refine(lo: float, hi: float) -> float:
        q, res = brentq(excess, lo, hi, xtol=tol_psf, full_output=True, disp=False)
        if not res.converged:
            raise ConvergenceError(
                f"brentq did not converge on the closed-loop boundary at Mach {mach:g}",
                {"bracket_psf": [lo, hi], "iterations": res.iterations, "flag": res.flag})
        return float(q)

    intervals: list[tuple[float, float]] = []
    start = float(qs[0]) if stab[0] else None
    for i in range(1, n):
        if stab[i] and not stab[i - 1]:
            start = refine(float(qs[i - 1]), float(qs[i]))
        elif stab[i - 1] and not stab[i]:
            end = refine(float(qs[i - 1]), float(qs[i]))
            intervals.append((start if start is not None else float(qs[0]), end))
            start = None
    if start is not None:
        intervals.append((start, float(qs[-1])))
    q_fl = None if (not intervals or intervals[-1][1] >= q_max_psf) else intervals[-1][1]
    freq = worst(q_fl + 2.0 * tol_psf)[1] if q_fl is not None else None
    onset = None
    if not stab[0]:
        onset = float(qs[0])
    elif intervals and intervals[0][1] < q_max_psf:
        onset = intervals[0][1]
    if not intervals:
        q_fl = None
    return BoundaryPoint(mach=float(mach), stable_intervals_psf=tuple(intervals),
                         q_flutter_psf=q_fl, freq_hz=freq, onset_psf=onset,
                         q_min_psf=float(q_min_psf), q_max_psf=float(q_max_psf),
                         step_psf=float(step_psf))
