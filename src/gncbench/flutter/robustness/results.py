"""The results of the robustness study: stability probabilities, worst cases, sensitivity.

:func:`summarise` reduces the sweep's per-sample outcomes (the largest closed-loop real
eigenvalue per controller and point, :func:`gncbench.flutter.robustness.study.evaluate_sample`)
to a :class:`RobustnessResult`: the verdict of :data:`STABILITY_CRITERION` per sample, the
probability of closed-loop stability per controller per point with its Wilson score interval
(:class:`PointEstimate`), the samples that drove each controller furthest into instability
(:class:`WorstCase`), and the Spearman rank correlation of each parameter error with the
number of nominally stable points a sample destabilises.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..._io import to_jsonable
from ...errors import ConvergenceError
from ...sweep import wilson_interval
from ..conditions import FlightCondition
from ..stability import STABILITY_TOL, is_stable
from .setup import RobustnessSetup
from .uncertainty import UncertaintyModel

__all__ = [
    "DEFAULT_N_WORST",
    "STABILITY_CRITERION",
    "PointEstimate",
    "RobustnessResult",
    "WorstCase",
    "summarise",
]

DEFAULT_N_WORST: int = 5
"""Worst cases reported per controller."""

STABILITY_CRITERION: str = (
    "linear controllers: every closed-loop eigenvalue of perturbed plant and nominal "
    f"controller has Re < -{STABILITY_TOL:g} 1/s; fuzzy: the same for the frozen-gain "
    "controller at every Kfuzz of "
    "its continuous output range, decided exactly (imaginary-axis crossings of the rank-one "
    "loop, no gain grid), its largest real part taken on a coarse gain grid refined at its "
    "maximum (necessary, not sufficient, for the nonlinear loop)"
)
"""The stability verdict of one controller at one point for one sample."""


@dataclass(frozen=True)
class PointEstimate:
    """Probability of closed-loop stability of one controller at one point.

    Attributes
    ----------
    mach, q_psf : float
        Design point (q in psf).
    n : int
        Samples evaluated (failed cases excluded).
    n_stable : int
        Samples with a stable closed loop.
    p_stable, ci_low, ci_high : float
        Estimate and its Wilson score interval (at ``confidence`` of the result).
    nominal_stable : bool
        Verdict on the nominal plant.
    nominal_max_real_eig : float
        Largest real part of the nominal closed-loop eigenvalues (1/s).
    """

    mach: float
    q_psf: float
    n: int
    n_stable: int
    p_stable: float
    ci_low: float
    ci_high: float
    nominal_stable: bool
    nominal_max_real_eig: float


@dataclass(frozen=True)
class WorstCase:
    """A sample that drove one controller's closed loop furthest into instability.

    Attributes
    ----------
    sample : int
        Sample index (replay with ``gncbench.sweep.case_rng(seed, sample)``).
    mach, q_psf : float
        The point where that sample's closed loop has its largest real eigenvalue.
    max_real_eig : float
        That eigenvalue's real part (1/s).
    nominal_max_real_eig : float
        The nominal value at the same point (1/s).
    perturbation : dict
        The sample's parameter errors.
    """

    sample: int
    mach: float
    q_psf: float
    max_real_eig: float
    nominal_max_real_eig: float
    perturbation: dict[str, float]


@dataclass(frozen=True)
class RobustnessResult:
    """The robustness study: stability probabilities, worst cases and diagnostics.

    Attributes
    ----------
    samples, seed : int
        Monte Carlo samples and the sweep's seed.
    controllers : tuple of str
    points : tuple of (float, float)
        (Mach, q psf) of the study points.
    estimates : dict
        Controller -> tuple of :class:`PointEstimate` over the points.
    worst : dict
        Controller -> the :data:`DEFAULT_N_WORST` samples with the largest real eigenvalue
        over all points (:class:`WorstCase`, distinct samples, worst first).
    worst_nominally_stable : dict
        The same over only the points where the nominal closed loop is stable (the draws
        that destabilise what the controller stabilises on the nominal plant).
    sensitivity : dict
        Controller -> parameter -> Spearman rank correlation between the parameter's error
        and the number of nominally stable points the sample destabilises (-1..1; positive:
        a larger error loses more points; nan when no sample loses a point). Which errors
        matter, not a causal decomposition (the errors act jointly).
    model : UncertaintyModel
    criterion : str
    confidence : float
        Confidence level of the intervals.
    n_failed : int
        Samples whose evaluation raised (recorded by the sweep; excluded from ``n``).
    failures : tuple of str
        Their errors.
    sweep : dict
        The sweep's ``summary()`` (backend, counts, fingerprint, wall time).
    seconds : dict
        Wall time of the controller design (``setup``), the sweep and the reduction (s).
    diagnostics : dict
        Controller orders and frozen-system counts, setup digest, and per frozen-gain law
        the test it was judged by (``frozen_gain_test``: ``"exact"`` over the continuous
        interval, or ``"grid"`` over its frozen systems).
    """

    samples: int
    seed: int
    controllers: tuple[str, ...]
    points: tuple[tuple[float, float], ...]
    estimates: dict[str, tuple[PointEstimate, ...]]
    worst: dict[str, tuple[WorstCase, ...]]
    worst_nominally_stable: dict[str, tuple[WorstCase, ...]]
    sensitivity: dict[str, dict[str, float]]
    model: UncertaintyModel
    criterion: str
    confidence: float
    n_failed: int
    failures: tuple[str, ...]
    sweep: dict[str, Any]
    seconds: dict[str, float]
    diagnostics: dict[str, Any] = field(default_factory=dict)

    def p_stable(self, controller: str) -> NDArray[np.float64]:
        """P(stable) over the points (shape ``(len(points),)``) of ``controller``.

        Parameters
        ----------
        controller : str
            Controller name, a key of :attr:`estimates`.
        """
        return np.array([e.p_stable for e in self.estimates[controller]])

    def to_json(self) -> dict[str, Any]:
        """The ``gncbench flutter robustness --json`` document."""
        ctrl = {}
        for c in self.controllers:
            ctrl[c] = {
                "points": [{"mach": e.mach, "q_psf": e.q_psf, "p_stable": e.p_stable,
                            "ci_low": e.ci_low, "ci_high": e.ci_high, "n": e.n,
                            "n_stable": e.n_stable, "nominal_stable": e.nominal_stable,
                            "nominal_max_real_eig": e.nominal_max_real_eig}
                           for e in self.estimates[c]],
                "worst": [to_jsonable(w) for w in self.worst[c]],
                "worst_nominally_stable": [to_jsonable(w)
                                           for w in self.worst_nominally_stable[c]],
                "sensitivity": to_jsonable(self.sensitivity[c]),
            }
        return {
            "samples": self.samples, "seed": self.seed, "confidence": self.confidence,
            "criterion": self.criterion, "controllers": ctrl,
            "uncertainty": {n: to_jsonable(r) for n, r in self.model.ranges().items()},
            "n_failed": self.n_failed, "failures": list(self.failures),
            "sweep": self.sweep, "seconds": self.seconds, "diagnostics": self.diagnostics,
        }


def _worst(samples: list[tuple[int, dict[str, Any]]], name: str, nominal: Sequence[float],
           mask: Sequence[bool], points: Sequence[FlightCondition], k: int
           ) -> tuple[WorstCase, ...]:
    cols = [j for j, m in enumerate(mask) if m]
    if not cols:
        return ()
    rows = []
    for idx, v in samples:
        vals = v["max_real_eig"][name]
        j = max(cols, key=lambda jj: vals[jj])
        rows.append((vals[j], idx, j, v["perturbation"]))
    rows.sort(key=lambda r: (-r[0], r[1]))
    return tuple(WorstCase(sample=idx, mach=points[j].mach, q_psf=points[j].q_psf,
                           max_real_eig=float(val), nominal_max_real_eig=float(nominal[j]),
                           perturbation=dict(pert))
                 for val, idx, j, pert in rows[:k])


def _sensitivity(ok: list[tuple[int, dict[str, Any]]], lost: NDArray[np.int64],
                 names: Sequence[str]) -> dict[str, float]:
    """Spearman correlation of each parameter error with the points lost per sample."""
    from scipy.stats import spearmanr  # only here: scipy.stats takes long to import

    if len(ok) < 3 or np.all(lost == lost[0]):
        return {n: math.nan for n in names}
    out = {}
    for n in names:
        x = np.array([v["perturbation"][n] for _, v in ok], dtype=float)
        out[n] = math.nan if np.all(x == x[0]) else float(spearmanr(x, lost).statistic)
    return out


def summarise(setup: RobustnessSetup, outcomes: Sequence[Any], *,
              nominal: Mapping[str, Sequence[float]], samples: int, seed: int,
              n_worst: int = DEFAULT_N_WORST, confidence: float = 0.95,
              sweep: Mapping[str, Any] | None = None,
              seconds: Mapping[str, float] | None = None) -> RobustnessResult:
    """Reduce the sweep's outcomes to probabilities, intervals and worst cases.

    Parameters
    ----------
    setup : RobustnessSetup
    outcomes : sequence of CaseOutcome
        The sweep's outcomes (failed ones are counted and excluded).
    nominal : mapping
        Controller -> nominal largest real eigenvalue per point (1/s).
    samples, seed : int
    n_worst : int
        Worst cases kept per controller.
    confidence : float
        Confidence level of the Wilson intervals.
    sweep, seconds : mapping, optional
        Provenance copied into the result.

    Returns
    -------
    RobustnessResult

    Raises
    ------
    ConvergenceError
        When no sample is valid (every evaluation failed): the study has no result.
    """
    ok = [(o.index, o.value) for o in outcomes if o.ok]
    failures = tuple(f"sample {o.index}: {o.error}" for o in outcomes if not o.ok)
    n = len(ok)
    if n == 0:  # no probability, interval or worst case exists: a failed study, not a result
        first = f"; first: {failures[0]}" if failures else ""
        raise ConvergenceError(
            f"robustness study failed: none of the {len(failures)} samples is valid{first}",
            {"samples": samples, "n_failed": len(failures), "failures": list(failures[:10])})
    est: dict[str, tuple[PointEstimate, ...]] = {}
    worst: dict[str, tuple[WorstCase, ...]] = {}
    worst_ns: dict[str, tuple[WorstCase, ...]] = {}
    sens: dict[str, dict[str, float]] = {}
    for c in setup.controller_names:
        mat = np.array([v["max_real_eig"][c] for _, v in ok], dtype=float).reshape(
            n, len(setup.points))
        stable = is_stable(mat[..., None], axis=-1)
        row = []
        for j, pt in enumerate(setup.points):
            k = int(stable[:, j].sum())
            w = wilson_interval(k, n, confidence) if n else None
            row.append(PointEstimate(
                mach=pt.mach, q_psf=pt.q_psf, n=n, n_stable=k,
                p_stable=w.p if w else math.nan, ci_low=w.low if w else math.nan,
                ci_high=w.high if w else math.nan,
                nominal_stable=is_stable(nominal[c][j]),
                nominal_max_real_eig=float(nominal[c][j])))
        est[c] = tuple(row)
        nominal_ok = np.array([is_stable(x) for x in nominal[c]])
        sens[c] = _sensitivity(ok, (~stable & nominal_ok[None, :]).sum(axis=1),
                               setup.model.names())
        worst[c] = _worst(ok, c, nominal[c], [True] * len(setup.points), setup.points, n_worst)
        worst_ns[c] = _worst(ok, c, nominal[c], nominal_ok.tolist(), setup.points,
                             n_worst)
    draws = [int(v.get("draws", 1)) for _, v in ok]
    diag = {"setup_digest": setup.digest,
            "data_filter": None if setup.data_filter is None else to_jsonable(setup.data_filter),
            "draws_per_sample": (sum(draws) / len(draws)) if draws else math.nan,
            "acceptance": (len(draws) / sum(draws)) if draws else math.nan,
            "orders": {c.name: c.order for c in setup.controllers},
            "systems_per_point": {c.name: (0 if c.systems[0] is None
                                           else int(c.systems[0][0].shape[0]))
                                  for c in setup.controllers},
            "frozen_gain_test": {c.name: ("exact" if getattr(c, "rank_one", None) is not None
                                          else "grid")
                                 for c in setup.controllers if c.frozen}}
    return RobustnessResult(
        samples=samples, seed=seed, controllers=setup.controller_names,
        points=tuple((p.mach, p.q_psf) for p in setup.points), estimates=est, worst=worst,
        worst_nominally_stable=worst_ns, sensitivity=sens, model=setup.model,
        criterion=STABILITY_CRITERION,
        confidence=confidence, n_failed=len(failures), failures=failures,
        sweep=dict(sweep or {}), seconds=dict(seconds or {}), diagnostics=diag)
