"""The robustness study: the nominal controllers, one Monte Carlo sample, the sweep.

:func:`prepare_study` designs the controllers once on the nominal plant and stacks their
state-space matrices per study point (:class:`ControllerSystems`, collected with the uncertainty
model and the points in :class:`RobustnessSetup`). One sample (:func:`evaluate_sample`, the
sweep's case function) draws a
:class:`~gncbench.flutter.studies.robustness.uncertainty.Perturbation`
from its stream (redrawing while a flutter-data filter rejects it), builds the closed loops of
the perturbed plant with every nominal controller at every point (:func:`perturbed_closed_loops`,
the interconnection :func:`gncbench.flutter.analysis.simulate.closed_loop_matrices`) and returns
their
largest real eigenvalue (:func:`evaluate_perturbation`). :func:`run_robustness` runs the
samples on :func:`gncbench.sweep.stream_sweep` and reduces each as it arrives with
:class:`gncbench.flutter.studies.robustness.results.RobustnessAccumulator`: no sample is kept in
memory, and the memory of a study does not grow with its number of samples (beyond the
:data:`~gncbench.flutter.studies.robustness.results.SENSITIVITY_SAMPLES` rows of the sensitivity and
one bit per sample).

Stability criterion. A linear controller: every eigenvalue of the closed loop of perturbed
plant and nominal controller has a negative real part (as in
:func:`gncbench.flutter.evaluation.evaluate.evaluate_point`). The fuzzy gain-scheduled controller:
the
frozen-gain closed loop is Hurwitz at *every* ``Kfuzz`` of the continuous output interval,
decided exactly (no gain grid) by :func:`gncbench.flutter.analysis.frozen_gain.stable_everywhere` on
the loop's rank-one form ``A(k) = A0 + c r(k)^T``
(:func:`gncbench.flutter.controllers.fuzzy.loop.rank_one_controller`). The value recorded for
it is the largest real part over the interval from a coarse gain grid refined at its maximum
(:func:`gncbench.flutter.analysis.frozen_gain.worst_real_part`): a lower bound of the true maximum
whose sign agrees with the exact verdict (both from one eigendecomposition per point,
:func:`gncbench.flutter.analysis.frozen_gain.judge_many` over the points of a sample). A
frozen-gain law that is not an Eq. (9)
controller keeps the grid of its ``frozen_at`` systems. Frozen-gain stability is *necessary* for the
nonlinear loop to be stable near every operating gain, not sufficient (a slowly varying gain
between stable frozen systems can still destabilise); the study does not run the nonlinear
simulation per sample.

Per sample, the perturbed plants of all the points are built as stacks (one plant call per
Mach number) and the eigenvalue problems of each linear law at all the points are one stacked
``numpy.linalg.eigvals`` call: the same values, bit for bit, as one call per point.

Serial, local processes or a Dask cluster give the same numbers bit for bit for the same seed,
with a resumable results file and one case per sample.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import time
from collections.abc import Iterable, Mapping, Sequence
from functools import partial
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gncbench._validate import check_int
from gncbench.errors import ConvergenceError, InputError
from gncbench.flutter.analysis.frozen_gain import RankOneController, judge_many
from gncbench.flutter.analysis.simulate import closed_loop_matrices
from gncbench.flutter.controllers.fuzzy.controller import FuzzyController, controller_matrices
from gncbench.flutter.controllers.fuzzy.loop import rank_one_controller
from gncbench.flutter.controllers.fuzzy.tuning import tuned_controller
from gncbench.flutter.controllers.law import ControllerLaw, siso
from gncbench.flutter.evaluation.registry import CONTROLLER_NAMES, build_controller
from gncbench.flutter.model.conditions import DESIGN_POINTS, FlightCondition
from gncbench.flutter.model.plant import plant
from gncbench.flutter.model.wing import DEFAULT_WING, Wing
from gncbench.flutter.studies.robustness.data_filter import FlutterDataFilter, matches_flutter_data
from gncbench.flutter.studies.robustness.results import (
    DEFAULT_N_WORST,
    SENSITIVITY_SAMPLES,
    RobustnessAccumulator,
    RobustnessResult,
)
from gncbench.flutter.studies.robustness.setup import (
    STUDY_VERSION,
    ControllerSystems,
    RobustnessSetup,
)
from gncbench.flutter.studies.robustness.uncertainty import (
    Perturbation,
    UncertaintyModel,
    perturbed_plant_matrices,
    sample_perturbation,
)
from gncbench.sweep import MAX_CASES, stream_sweep

__all__ = [
    "DEFAULT_CONTROLLERS",
    "MAX_SAMPLES",
    "NOTE_CONTROLLERS",
    "STUDY_VERSION",
    "ControllerSystems",
    "RobustnessSetup",
    "available_controllers",
    "evaluate_perturbation",
    "evaluate_sample",
    "perturbed_closed_loops",
    "perturbed_plants",
    "prepare_study",
    "run_robustness",
]

MAX_SAMPLES: int = MAX_CASES
"""Largest number of samples of one study (the sweep engine's limit)."""

NOTE_CONTROLLERS: tuple[str, ...] = ("lqg", "reduced", "fuzzy")
"""The three controllers of the note: full-order LQG designed at max q, the sixth-order
controller reduced from it, and the fuzzy gain-scheduled controller."""


def available_controllers() -> tuple[str, ...]:
    """Controllers the study can evaluate (the registered ones of ``registry``).

    Returns
    -------
    tuple of str
        The registered controller names.
    """
    return CONTROLLER_NAMES


def _default_controllers() -> tuple[str, ...]:
    names = available_controllers()
    return ("open-loop", *(n for n in NOTE_CONTROLLERS if n in names))


DEFAULT_CONTROLLERS: tuple[str, ...] = ("open-loop", *NOTE_CONTROLLERS)
"""Default controllers: the open loop (reference) and the note's three; a controller that is
not registered in the evaluator's registry is left out by :func:`prepare_study` when the
default is used."""


def _stack(systems: Sequence[Any]) -> tuple[NDArray[np.float64], ...] | None:
    if len(systems) == 1 and systems[0] is None:
        return None
    if any(s is None for s in systems):
        raise InputError("controller", "mixed open and closed loops",
                         "frozen-gain systems that are all StateSpace")
    mats = [[np.asarray(getattr(s, m), dtype=float) for m in "ABCD"] for s in systems]
    shapes = {tuple(x.shape for x in ms) for ms in mats}
    if len(shapes) != 1:
        raise InputError("controller", "frozen systems of different orders",
                         "one order for all the frozen-gain systems")
    n_in, n_out = mats[0][1].shape[1], mats[0][2].shape[0]
    if n_in != 1 or n_out != 1:
        raise InputError("controller", f"{n_in} inputs x {n_out} outputs",
                         "a SISO controller from the accelerometer to delta_cmd")
    return tuple(np.ascontiguousarray(np.stack([ms[i] for ms in mats])) for i in range(4))


def _dedupe(stack: tuple[NDArray[np.float64], ...] | None,
            shared: dict[bytes, tuple[NDArray[np.float64], ...]]
            ) -> tuple[NDArray[np.float64], ...] | None:
    """The same array objects for equal stacks (a fixed controller is the same at every
    point): pickle then sends them once per chunk instead of once per point."""
    if stack is None:
        return None
    key = hashlib.sha256(b"".join(m.tobytes() + repr(m.shape).encode() for m in stack)).digest()
    return shared.setdefault(key, stack)


_FUZZY_DESIGNS: Mapping[str, str] = MappingProxyType({"fuzzy": "max-q",
                                                      "fuzzy-envelope": "envelope"})
"""Registered Eq. (9) laws and their shipped design (:func:`tuned_controller`)."""


def _eq9_form(name: str, law: ControllerLaw, plant_fn: Any, stacks: Sequence[Any]
              ) -> RankOneController | None:
    """The rank-one form of an Eq. (9) law, checked bit for bit against its frozen systems.

    The controller is ``law.diagnostics["controller"]`` when the law carries one, else the
    shipped design of that name rebuilt at the max-q point as the registry builds it. Its
    frozen controllers at the law's grid must equal the law's own ``frozen_at`` systems
    exactly, or the law is not this controller (an error).
    """
    ctrl = law.diagnostics.get("controller")
    if not isinstance(ctrl, FuzzyController):
        design = _FUZZY_DESIGNS.get(name)
        if design is None or law.frozen_at is None:
            return None
        ctrl = tuned_controller(plant_fn(DESIGN_POINTS.max_q_point), design=design)
    ks = ctrl.frozen_gains(int(law.diagnostics.get("n_frozen", stacks[0][0].shape[0])))
    ak, bk, ck, dk = stacks[0]
    same = ak.shape[0] == ks.size
    for i, k in enumerate(ks if same else ()):
        a2, a4 = ctrl.gains.coefficients(float(k))
        m = controller_matrices(ctrl.observer, ctrl.gains.k3, float(a2), float(a4))
        same = same and all(np.array_equal(x, y[i]) for x, y in zip(m, (ak, bk, ck, dk),
                                                                      strict=True))
    if not same:
        raise InputError("controllers", name, "a fuzzy law whose frozen systems are the "
                         "shipped Eq. (9) controller's (or that carries it as "
                         "diagnostics['controller'])")
    return rank_one_controller(ctrl)


def prepare_study(
    controllers: Sequence[str] | None = None,
    *,
    model: UncertaintyModel | None = None,
    points: Iterable[FlightCondition] | None = None,
    wing: Wing = DEFAULT_WING,
    data_filter: FlutterDataFilter | None = None,
) -> RobustnessSetup:
    """Design the controllers once on the nominal plant and collect them for the study.

    Parameters
    ----------
    controllers : sequence of str, optional
        Names from :func:`available_controllers` (default :data:`DEFAULT_CONTROLLERS` that
        are registered).
    model : UncertaintyModel, optional
        Default: the stated ranges, ``UncertaintyModel()``.
    points : iterable of FlightCondition, optional
        Default: the 24 design points.
    wing : Wing
        Nominal parameter set the controllers are designed on.
    data_filter : FlutterDataFilter, optional
        Condition the draws on the measured flutter data (default: unconditioned).

    Returns
    -------
    RobustnessSetup

    Raises
    ------
    InputError
        An unknown or repeated controller name, no controller, a bad model, points or
        filter.
    """
    names = _default_controllers() if controllers is None else tuple(controllers)
    avail = available_controllers()
    if not names:
        raise InputError("controllers", names, "at least one of " + ", ".join(avail))
    for n in names:
        if n not in avail:
            raise InputError("controllers", n, "one of " + ", ".join(avail))
    if len(set(names)) != len(names):
        raise InputError("controllers", ",".join(names), "each controller at most once")
    mdl = UncertaintyModel() if model is None else model
    if not isinstance(mdl, UncertaintyModel):
        raise InputError("model", model, "an UncertaintyModel")
    pts = tuple(DESIGN_POINTS) if points is None else tuple(points)
    if not pts or not all(isinstance(p, FlightCondition) for p in pts):
        raise InputError("points", pts, "a non-empty sequence of FlightCondition")
    if data_filter is not None and not isinstance(data_filter, FlutterDataFilter):
        raise InputError("data_filter", data_filter, "a FlutterDataFilter or None")
    plant_fn = partial(plant, wing=wing)
    nominal = [siso(plant_fn(p, outputs=("accel",), gust=False)) for p in pts]
    sets = []
    shared: dict[bytes, tuple[NDArray[np.float64], ...]] = {}
    for n in names:
        law = build_controller(n, plant_fn=plant_fn)
        stacks = tuple(_dedupe(_stack(law.systems_at(p, g)), shared)
                       for p, g in zip(pts, nominal, strict=True))
        frozen = law.frozen_at is not None
        form = _eq9_form(n, law, plant_fn, stacks) if frozen else None
        sets.append(ControllerSystems(name=n, order=int(law.order), systems=stacks,
                                      frozen=frozen, rank_one=form))
    return RobustnessSetup(model=mdl, points=pts, controllers=tuple(sets), wing=wing,
                           data_filter=data_filter)


def perturbed_closed_loops(setup: RobustnessSetup, p: Perturbation
                           ) -> dict[str, list[NDArray[np.float64]]]:
    """The closed-loop state matrices of every controller at every point, for ``p``.

    The perturbed full-order plant (:func:`perturbed_plant_matrices`, one call per Mach number)
    in the loop with each nominal controller (:func:`gncbench.flutter.analysis.simulate.
    closed_loop_matrices`, input ``delta_cmd``, measurement the accelerometer).

    Parameters
    ----------
    setup : RobustnessSetup
        The study (points, controllers, nominal wing).
    p : Perturbation
        The parameter errors.

    Returns
    -------
    dict
        Controller name -> list over ``setup.points`` of stacks of shape ``(k, m, m)`` (1/s):
        for the open loop the plant itself (``k = 1``, ``m = n`` plant states), for a linear
        law its one closed loop (``k = 1``), for a frozen-gain law one closed loop per frozen
        gain; ``m`` = plant plus controller states.
    """
    out: dict[str, list[Any]] = {c.name: [None] * len(setup.points) for c in setup.controllers}
    for i, (ap, bu, cy, dyu) in enumerate(perturbed_plants(setup, p)):
        for c in setup.controllers:
            k = c.systems[i]
            out[c.name][i] = (ap[None] if k is None
                              else closed_loop_matrices(ap, bu, cy, dyu, *k)[0])
    return out


def perturbed_plants(setup: RobustnessSetup, p: Perturbation
                      ) -> list[tuple[NDArray[np.float64], ...]]:
    """``(Ap, Bu, Cy, Dyu)`` of the perturbed plant at every point (one call per Mach).

    Parameters
    ----------
    setup : RobustnessSetup
        The study (points, nominal wing).
    p : Perturbation
        The parameter errors.

    Returns
    -------
    list of tuple
        Per point: ``Ap`` (n, n) in 1/s, ``Bu`` (n, 1) of ``delta_cmd``, ``Cy`` (1, n) of the
        accelerometer (m/s^2 per state unit), ``Dyu`` (m/s^2 per rad).
    """
    ap, bu, cy, dyu = _plant_stack(setup, p)
    return [(ap[i], bu[i], cy[i], float(dyu[i])) for i in range(len(setup.points))]


def _plant_stack(setup: RobustnessSetup, p: Perturbation
                 ) -> tuple[NDArray[np.float64], ...]:
    """:func:`perturbed_plants` as stacks over the points: ``Ap`` (P, n, n), ``Bu`` (P, n, 1),
    ``Cy`` (P, 1, n) and ``Dyu`` (P,), in the units there."""
    groups: dict[tuple[float, float], list[int]] = {}
    for i, pt in enumerate(setup.points):
        groups.setdefault((pt.mach, pt.speed_of_sound), []).append(i)
    out: list[NDArray[np.float64]] = []
    for (mach, a_sound), idx in groups.items():
        q = np.array([setup.points[i].q_pa for i in idx])
        pm = perturbed_plant_matrices(mach, q, a_sound, p, setup.wing)
        if not out:
            n_pts, n = len(setup.points), pm.A.shape[1]
            out = [np.empty((n_pts, n, n)), np.empty((n_pts, n, 1)), np.empty((n_pts, 1, n)),
                   np.empty(n_pts)]
        out[0][idx] = pm.A
        out[1][idx] = pm.B[:, :, :1]
        out[2][idx] = pm.C[:, :1, :]
        out[3][idx] = pm.D[:, 0, 0]
    return tuple(out)


def evaluate_perturbation(setup: RobustnessSetup, p: Perturbation) -> dict[str, list[float]]:
    """Largest closed-loop real eigenvalue (1/s) per controller at every point, for ``p``.

    Parameters
    ----------
    setup : RobustnessSetup
        The study.
    p : Perturbation
        The parameter errors.

    Returns
    -------
    dict
        Controller name -> list over ``setup.points`` of the largest real part of the
        eigenvalues of :func:`perturbed_closed_loops` (for a grid-judged frozen-gain law: the
        largest over its systems); for an Eq. (9) law, the largest real part over its
        continuous gain interval from a coarse grid refined at its maximum, with its sign set
        by the exact test (:func:`gncbench.flutter.analysis.frozen_gain.judge_many`); the loop
        is stable when it is negative. The eigenvalue problems of a linear law at all the
        points are one stacked call (the values of one call per point).
    """
    ap, bu, cy, dyu = _plant_stack(setup, p)
    pts = range(len(setup.points))
    out: dict[str, list[float]] = {}
    for c in setup.controllers:
        if c.rank_one is not None:
            fams = [c.rank_one.family(ap[i], bu[i], cy[i], float(dyu[i])) for i in pts]
            out[c.name] = [float(j.worst_real_part) for j in judge_many(fams)]
        elif all(k is None for k in c.systems):
            out[c.name] = [float(x) for x in np.linalg.eigvals(ap).real.max(axis=1)]
        elif all(k is not None and k[0].shape[0] == 1 for k in c.systems):
            a = closed_loop_matrices(ap, bu, cy, dyu, *(  # controller i at point i
                np.concatenate([k[m] for k in c.systems]) for m in range(4)))[0]
            out[c.name] = [float(x) for x in np.linalg.eigvals(a).real.max(axis=1)]
        else:  # a grid-judged frozen-gain law: the largest over its systems at each point
            out[c.name] = [float(np.linalg.eigvals(closed_loop_matrices(
                ap[i], bu[i], cy[i], float(dyu[i]), *c.systems[i])[0]).real.max())
                for i in pts]
    return out


def evaluate_sample(setup: RobustnessSetup, case: Any, rng: np.random.Generator
                    ) -> dict[str, Any]:
    """The sweep's case function: draw a perturbation, evaluate every controller and point.

    Parameters
    ----------
    setup : RobustnessSetup
    case : int
        Sample index (the randomness comes from ``rng``).
    rng : numpy.random.Generator
        The case's stream (:func:`gncbench.sweep.case_rng`).

    Returns
    -------
    dict
        ``perturbation`` (name -> error), ``draws`` (draws made, > 1 only with a flutter-data
        filter) and ``max_real_eig`` (controller -> list over the points, 1/s).

    Raises
    ------
    ConvergenceError
        With a filter, when no draw of ``max_draws`` matches (the sweep records the sample
        as failed).
    """
    f = setup.data_filter
    n_max = 1 if f is None else f.max_draws
    for draws in range(1, n_max + 1):
        p = sample_perturbation(setup.model, rng)
        if f is None or matches_flutter_data(p, f.tolerance, setup.measured, setup.wing):
            return {"perturbation": p.as_dict(), "draws": draws,
                    "max_real_eig": evaluate_perturbation(setup, p)}
    tol = math.nan if f is None else f.tolerance
    raise ConvergenceError(f"no draw of {n_max} matched the measured flutter data within "
                           f"{tol:g}", {"draws": n_max})


def run_robustness(
    samples: int,
    *,
    seed: int = 0,
    controllers: Sequence[str] | None = None,
    model: UncertaintyModel | None = None,
    points: Iterable[FlightCondition] | None = None,
    wing: Wing = DEFAULT_WING,
    data_filter: FlutterDataFilter | None = None,
    n_worst: int = DEFAULT_N_WORST,
    setup: RobustnessSetup | None = None,
    sensitivity_samples: int = SENSITIVITY_SAMPLES,
    **sweep_kwargs: Any,
) -> RobustnessResult:
    """Run the Monte Carlo robustness study.

    Parameters
    ----------
    samples : int
        Monte Carlo samples, ``1 <= samples <= MAX_SAMPLES``.
    seed : int
        Seed of the sweep; sample ``i`` draws from ``case_rng(seed, i)``.
    controllers : sequence of str, optional
        Controllers to evaluate (default :data:`DEFAULT_CONTROLLERS` that are registered).
    model : UncertaintyModel, optional
        Uncertainty ranges (default ``UncertaintyModel()``).
    points : iterable of FlightCondition, optional
        Default: the 24 design points.
    wing : Wing
        Nominal parameter set.
    data_filter : FlutterDataFilter, optional
        Condition the draws on the measured flutter data (default: unconditioned).
    n_worst : int
        Worst cases kept per controller, ``0 <= n_worst <= 100``.
    setup : RobustnessSetup, optional
        A prepared study (then ``controllers``, ``model``, ``points``, ``wing`` and
        ``data_filter`` are ignored); saves the design when several studies share it.
    sensitivity_samples : int
        The sensitivity is computed over the valid samples of index below this,
        ``1 <= sensitivity_samples <= MAX_SAMPLES`` (default :data:`~gncbench.flutter.
        robustness.results.SENSITIVITY_SAMPLES`): the only data kept per sample (its index,
        its parameter errors and one count per controller, 8 bytes each).
    **sweep_kwargs
        ``scheduler``, ``workers``, ``results_file``, ``resume``, ``progress``,
        ``connect_timeout``, ``chunk_size`` of :func:`gncbench.sweep.run_sweep`.

    Returns
    -------
    RobustnessResult

    Raises
    ------
    InputError
        ``samples`` or ``n_worst`` out of range, an unknown controller, a bad sweep option, an
        unreachable scheduler (``SchedulerUnreachableError``), an unusable results file.
    ConvergenceError
        When no sample is valid (e.g. no draw matches a tight flutter-data filter).

    Examples
    --------
    >>> res = run_robustness(4, seed=1, controllers=["open-loop"], scheduler="serial",
    ...                      progress=False)
    >>> [e.p_stable for e in res.estimates["open-loop"][:2]]    # Mach 0.5, 100 and 125 psf
    [1.0, 1.0]
    """
    n = check_int("samples", samples, 1, MAX_SAMPLES)
    k = check_int("n_worst", n_worst, 0, 100)
    m = check_int("sensitivity_samples", sensitivity_samples, 1, MAX_SAMPLES)
    allowed = {"scheduler", "workers", "results_file", "resume", "progress", "connect_timeout",
               "chunk_size", "retry_failed"}
    for key in sweep_kwargs:
        if key not in allowed:
            raise InputError(key, sweep_kwargs[key], "a keyword of run_sweep: "
                             + ", ".join(sorted(allowed)))
    t0 = time.perf_counter()
    st = prepare_study(controllers, model=model, points=points, wing=wing,
                       data_filter=data_filter) if setup is None else setup
    nominal = evaluate_perturbation(st, Perturbation())
    t1 = time.perf_counter()
    # streamed: each outcome is reduced as it arrives and none is kept (memory independent
    # of the number of samples; the reduction does not depend on the order of arrival)
    acc = RobustnessAccumulator(st, nominal=nominal, n_worst=k, sensitivity_samples=m)
    res = stream_sweep(partial(evaluate_sample, st), n, acc.add, seed=seed,
                       name=f"gncbench.flutter.studies.robustness.evaluate_sample/v{STUDY_VERSION}:"
                       f"{st.digest[:20]}", **sweep_kwargs)
    t2 = time.perf_counter()
    out = acc.result(samples=n, seed=res.seed, sweep=res.summary(), seconds={})
    t3 = time.perf_counter()
    return dataclasses.replace(out, seconds={"setup": t1 - t0, "sweep": t2 - t1,
                                             "reduce": t3 - t2, "total": t3 - t0})
