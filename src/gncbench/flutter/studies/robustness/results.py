"""The results of the robustness study: stability probabilities, worst cases, sensitivity.

:func:`summarise` reduces the sweep's per-sample outcomes (the largest closed-loop real
eigenvalue per controller and point,
:func:`gncbench.flutter.studies.robustness.study.evaluate_sample`)
to a :class:`RobustnessResult`: the verdict of :data:`STABILITY_CRITERION` per sample, the
probability of closed-loop stability per controller per point with its Wilson score interval
(:class:`PointEstimate`), the samples that drove each controller furthest into instability
(:class:`WorstCase`), and the Spearman rank correlation of each parameter error with the
number of nominally stable points a sample destabilises.
"""

from __future__ import annotations

import math
from array import array
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gncbench._io import to_jsonable
from gncbench.errors import ConvergenceError
from gncbench.flutter.model.conditions import FlightCondition
from gncbench.flutter.stability import STABILITY_TOL, is_stable
from gncbench.flutter.studies.robustness.setup import RobustnessSetup
from gncbench.flutter.studies.robustness.uncertainty import UncertaintyModel
from gncbench.sweep import wilson_interval

__all__ = [
    "DEFAULT_N_WORST",
    "MAX_FAILURES_LISTED",
    "SENSITIVITY_SAMPLES",
    "STABILITY_CRITERION",
    "PointEstimate",
    "RobustnessAccumulator",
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
        a larger error loses more points; nan when no sample loses a point), over the valid
        samples of index below :data:`SENSITIVITY_SAMPLES` (all of them in a smaller study).
        Which errors matter, not a causal decomposition (the errors act jointly).
    model : UncertaintyModel
    criterion : str
    confidence : float
        Confidence level of the intervals.
    n_failed : int
        Samples whose evaluation raised (recorded by the sweep; excluded from ``n``).
    failures : tuple of str
        Their errors, of the first :data:`MAX_FAILURES_LISTED` by sample index.
    sweep : dict
        The sweep's ``summary()`` (backend, counts, fingerprint, wall time).
    seconds : dict
        Wall time of the controller design (``setup``), the sweep and the reduction (s).
    diagnostics : dict
        Controller orders and frozen-system counts, setup digest, and per frozen-gain law
        the test it was judged by (``frozen_gain_test``: ``"exact"`` over the continuous
        interval, or ``"grid"`` over its frozen systems); ``sensitivity_samples`` when the
        sensitivity used fewer than the ``n`` valid samples (the valid samples of index
        below :data:`SENSITIVITY_SAMPLES`).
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

        Returns
        -------
        ndarray, shape (n_points,)
            Estimated probability of stability at each point, in [0, 1] (-).
        """
        return np.array([e.p_stable for e in self.estimates[controller]])

    def to_json(self) -> dict[str, Any]:
        """The ``gncbench flutter robustness --json`` document.

        Returns
        -------
        dict of str to object
            ``samples``, ``seed``, ``confidence``, ``criterion``, ``controllers`` (per controller:
            the ``points`` with ``mach``, ``q_psf`` (psf), ``p_stable``, ``ci_low``, ``ci_high``,
            ``n``, ``n_stable``, ``nominal_stable``, ``nominal_max_real_eig`` (1/s); the
            ``worst`` cases, ``worst_nominally_stable`` and ``sensitivity``), ``uncertainty``
            (the ranges), ``n_failed``, ``failures``, ``sweep``, ``seconds`` (s) and
            ``diagnostics``.
        """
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


def _worst_row(vals: Sequence[float], cols: Sequence[int]) -> int:
    """The point (among ``cols``) of a sample's largest value: the first of equal maxima."""
    return max(cols, key=lambda jj: vals[jj])


def _sensitivity(x: NDArray[np.float64], lost: NDArray[np.int64],
                 names: Sequence[str]) -> dict[str, float]:
    """Spearman correlation of each parameter error (columns of ``x``, samples in index
    order) with the points lost per sample."""
    from scipy.stats import spearmanr  # only here: scipy.stats takes long to import

    if lost.size < 3 or np.all(lost == lost[0]):
        return {n: math.nan for n in names}
    out = {}
    for k, n in enumerate(names):
        col = np.ascontiguousarray(x[:, k])
        out[n] = math.nan if np.all(col == col[0]) else float(spearmanr(col, lost).statistic)
    return out


class _TopK:
    """The ``k`` rows with the largest value, ties to the smaller sample index: the same
    whatever the order the rows arrive in. Holds at most ``2 k + 16`` rows."""

    def __init__(self, k: int) -> None:
        self._k = k
        self._rows: list[tuple[float, int, int, Any]] = []

    def offer(self, val: float, idx: int, j: int, pert: Any) -> None:
        if self._k == 0:
            return
        self._rows.append((val, idx, j, pert))
        if len(self._rows) > 2 * self._k + 16:
            self._prune()

    def _prune(self) -> None:
        self._rows.sort(key=lambda r: (-r[0], r[1]))
        del self._rows[self._k:]

    def rows(self) -> list[tuple[float, int, int, Any]]:
        self._prune()
        return list(self._rows)


class _ControllerTally:
    """Per controller: stable counts per point, the worst samples, the points lost."""

    def __init__(self, nominal: Sequence[float], n_points: int, k: int) -> None:
        self.nominal = [float(x) for x in nominal]
        self.nominal_ok = [is_stable(x) for x in nominal]
        self.stable = [0] * n_points
        self.cols_all = list(range(n_points))
        self.cols_ns = [j for j, m in enumerate(self.nominal_ok) if m]
        self.worst = _TopK(k)
        self.worst_ns = _TopK(k)

    def add(self, idx: int, vals: Sequence[Any], pert: Any) -> int:
        """Count one sample; return the number of nominally stable points it destabilises."""
        lost = 0
        # one verdict per point in one call; a non-finite value is None in the JSON form (nan
        # here): not stable
        col = np.array([math.nan if v is None else float(v) for v in vals])[:, None]
        for j, ok in enumerate(is_stable(col, axis=1).tolist()):
            if ok:
                self.stable[j] += 1
            elif self.nominal_ok[j]:
                lost += 1
        j = _worst_row(vals, self.cols_all)
        self.worst.offer(vals[j], idx, j, pert)
        if self.cols_ns:
            j = _worst_row(vals, self.cols_ns)
            self.worst_ns.offer(vals[j], idx, j, pert)
        return lost


#: Samples (the valid ones among the first, by sample index) whose parameter errors are kept
#: for the Spearman sensitivity: its standard error is about ``1/sqrt(n)``, 0.003 here, so
#: more samples change nothing that matters while memory would grow with the study.
SENSITIVITY_SAMPLES: int = 100_000

#: Errors of failed samples listed in the result (the first, by sample index); ``n_failed``
#: counts them all.
MAX_FAILURES_LISTED: int = 100


class RobustnessAccumulator:
    """Reduce the sweep's outcomes one at a time, in any order, to a :class:`RobustnessResult`.

    Memory does not grow with the number of samples beyond :data:`SENSITIVITY_SAMPLES` rows of
    parameter errors: stable counts per controller and point, the worst cases (a bounded
    candidate list), the first :data:`MAX_FAILURES_LISTED` failures and the draw counts are
    all kept incrementally. The result does not depend on the order of the outcomes (the
    sensitivity rows are put in sample-index order before the correlation), so every backend
    gives the same result, and it equals the reduction of all the outcomes at once.

    Parameters
    ----------
    setup : RobustnessSetup
        The study.
    nominal : mapping
        Controller -> nominal largest real eigenvalue per point (1/s).
    n_worst : int
        Worst cases kept per controller.
    sensitivity_samples : int
        Samples kept for the sensitivity: the valid samples of index below this
        (default :data:`SENSITIVITY_SAMPLES`).

    Examples
    --------
    >>> from gncbench.flutter.studies.robustness import prepare_study, evaluate_perturbation
    >>> from gncbench.flutter.studies.robustness import Perturbation
    >>> from gncbench.flutter.model.conditions import FlightCondition
    >>> from gncbench.sweep import CaseOutcome
    >>> st = prepare_study(["open-loop"], points=[FlightCondition(0.5, 100.0)])
    >>> nom = evaluate_perturbation(st, Perturbation())
    >>> acc = RobustnessAccumulator(st, nominal=nom)
    >>> v = {"perturbation": Perturbation().as_dict(), "draws": 1, "max_real_eig": nom}
    >>> acc.add(CaseOutcome(0, True, v))
    >>> acc.result(samples=1, seed=0).estimates["open-loop"][0].n_stable
    1
    """

    def __init__(self, setup: RobustnessSetup, *, nominal: Mapping[str, Sequence[float]],
                 n_worst: int = DEFAULT_N_WORST,
                 sensitivity_samples: int = SENSITIVITY_SAMPLES) -> None:
        self._setup = setup
        self._names = tuple(setup.controller_names)
        self._params: tuple[str, ...] | None = None  # the model's names, at the first sample
        n_points = len(setup.points)
        self._tallies = {c: _ControllerTally(nominal[c], n_points, n_worst)
                         for c in self._names}
        self._n_ok = 0
        self._n_failed = 0
        self._failures: list[tuple[int, str]] = []
        self._draws = 0
        self._sens_limit = sensitivity_samples
        self._sens_idx = array("q")
        self._sens_x = array("d")
        self._sens_lost = {c: array("q") for c in self._names}

    def add(self, outcome: Any) -> None:
        """Add one sample's outcome (a :class:`~gncbench.sweep.CaseOutcome`).

        Parameters
        ----------
        outcome : CaseOutcome
            A failed outcome is counted and its error kept (the first ones by index); a valid
            one is reduced.
        """
        idx = int(outcome.index)
        if not outcome.ok:
            self._n_failed += 1
            self._failures.append((idx, f"sample {idx}: {outcome.error}"))
            if len(self._failures) > 2 * MAX_FAILURES_LISTED:
                self._failures.sort()
                del self._failures[MAX_FAILURES_LISTED:]
            return
        v = outcome.value
        pert = v["perturbation"]
        self._n_ok += 1
        self._draws += int(v.get("draws", 1))
        lost = {c: self._tallies[c].add(idx, v["max_real_eig"][c], pert) for c in self._names}
        if idx < self._sens_limit:
            if self._params is None:
                self._params = tuple(self._setup.model.names())
            self._sens_idx.append(idx)
            self._sens_x.extend(float(pert[n]) for n in self._params)
            for c in self._names:
                self._sens_lost[c].append(lost[c])

    def result(self, *, samples: int, seed: int, confidence: float = 0.95,
               sweep: Mapping[str, Any] | None = None,
               seconds: Mapping[str, float] | None = None) -> RobustnessResult:
        """The reduction of the outcomes added so far.

        Parameters
        ----------
        samples, seed : int
            Monte Carlo samples and the sweep's seed (reported).
        confidence : float
            Confidence level of the Wilson intervals [-].
        sweep, seconds : mapping, optional
            Provenance copied into the result.

        Returns
        -------
        RobustnessResult
            The estimates, sensitivities, worst cases and diagnostics of every sample added.

        Raises
        ------
        ConvergenceError
            When no sample is valid (every evaluation failed): the study has no result.
        """
        setup = self._setup
        self._failures.sort()
        failures = tuple(text for _, text in self._failures[:MAX_FAILURES_LISTED])
        n = self._n_ok
        if n == 0:  # no probability, interval or worst case exists: a failed study
            first = f"; first: {failures[0]}" if failures else ""
            raise ConvergenceError(
                f"robustness study failed: none of the {self._n_failed} samples is valid"
                f"{first}",
                {"samples": samples, "n_failed": self._n_failed,
                 "failures": list(failures[:10])})
        params = tuple(setup.model.names()) if self._params is None else self._params
        # views of the rows (no copy), put in sample-index order (one copy)
        order = np.argsort(_view(self._sens_idx, np.int64), kind="stable")
        x = _view(self._sens_x, np.float64).reshape(len(order), len(params))[order]
        est: dict[str, tuple[PointEstimate, ...]] = {}
        worst: dict[str, tuple[WorstCase, ...]] = {}
        worst_ns: dict[str, tuple[WorstCase, ...]] = {}
        sens: dict[str, dict[str, float]] = {}
        for c in self._names:
            t = self._tallies[c]
            row = []
            for j, pt in enumerate(setup.points):
                w = wilson_interval(t.stable[j], n, confidence)
                row.append(PointEstimate(
                    mach=pt.mach, q_psf=pt.q_psf, n=n, n_stable=t.stable[j], p_stable=w.p,
                    ci_low=w.low, ci_high=w.high, nominal_stable=bool(t.nominal_ok[j]),
                    nominal_max_real_eig=t.nominal[j]))
            est[c] = tuple(row)
            lost = _view(self._sens_lost[c], np.int64)[order]
            sens[c] = _sensitivity(x, lost, params)
            worst[c] = _worst_cases(t.worst.rows(), t.nominal, setup.points)
            worst_ns[c] = _worst_cases(t.worst_ns.rows(), t.nominal, setup.points)
        diag = {"setup_digest": setup.digest,
                "data_filter": (None if setup.data_filter is None
                                else to_jsonable(setup.data_filter)),
                "draws_per_sample": self._draws / n,
                "acceptance": n / self._draws,
                "orders": {c.name: c.order for c in setup.controllers},
                "systems_per_point": {c.name: (0 if c.systems[0] is None
                                               else int(c.systems[0][0].shape[0]))
                                      for c in setup.controllers},
                "frozen_gain_test": {c.name: ("exact" if getattr(c, "rank_one", None)
                                              is not None else "grid")
                                     for c in setup.controllers if c.frozen}}
        if len(order) < n:  # stated only when the sensitivity did not use every valid sample
            diag["sensitivity_samples"] = len(order)
        return RobustnessResult(
            samples=samples, seed=seed, controllers=setup.controller_names,
            points=tuple((p.mach, p.q_psf) for p in setup.points), estimates=est,
            worst=worst, worst_nominally_stable=worst_ns, sensitivity=sens,
            model=setup.model, criterion=STABILITY_CRITERION, confidence=confidence,
            n_failed=self._n_failed, failures=failures, sweep=dict(sweep or {}),
            seconds=dict(seconds or {}), diagnostics=diag)


def _view(rows: array[Any], dtype: Any) -> NDArray[Any]:
    """A NumPy view of an ``array.array`` (empty arrays have no buffer to view)."""
    return np.frombuffer(rows, dtype=dtype) if len(rows) else np.zeros(0, dtype=dtype)


def _worst_cases(rows: list[tuple[float, int, int, Any]], nominal: Sequence[float],
                 points: Sequence[FlightCondition]) -> tuple[WorstCase, ...]:
    return tuple(WorstCase(sample=idx, mach=points[j].mach, q_psf=points[j].q_psf,
                           max_real_eig=float(val), nominal_max_real_eig=float(nominal[j]),
                           perturbation=dict(pert))
                 for val, idx, j, pert in rows)


def summarise(setup: RobustnessSetup, outcomes: Iterable[Any], *,
              nominal: Mapping[str, Sequence[float]], samples: int, seed: int,
              n_worst: int = DEFAULT_N_WORST, confidence: float = 0.95,
              sweep: Mapping[str, Any] | None = None,
              seconds: Mapping[str, float] | None = None) -> RobustnessResult:
    """Reduce the sweep's outcomes to probabilities, intervals and worst cases.

    The outcomes are added one at a time to a :class:`RobustnessAccumulator` (in any
    order: the result is the same).

    Parameters
    ----------
    setup : RobustnessSetup
    outcomes : iterable of CaseOutcome
        The sweep's outcomes (failed ones are counted and excluded).
    nominal : mapping
        Controller -> nominal largest real eigenvalue per point (1/s).
    samples, seed : int
    n_worst : int
        Worst cases kept per controller.
    confidence : float
        Confidence level of the Wilson intervals (-).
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
    acc = RobustnessAccumulator(setup, nominal=nominal, n_worst=n_worst)
    for o in outcomes:
        acc.add(o)
    return acc.result(samples=samples, seed=seed, confidence=confidence, sweep=sweep,
                      seconds=seconds)
