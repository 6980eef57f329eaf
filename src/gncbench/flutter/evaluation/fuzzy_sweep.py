"""The fuzzy controller at the 24 design points: nonlinear sweep and the evaluation hooks.

:func:`sweep` simulates, for every point at once (lockstep batches of
:func:`gncbench.flutter.controllers.fuzzy.simulate.simulate_batch`), the nonlinear closed loop
from the 1 deg pitch disturbance and in Dryden turbulence, and scans the frozen-gain linear
closed loops over the whole Kfuzz output range. The numbers use the linear evaluation's definitions
(:mod:`gncbench.flutter.controllers.law`: the same initial state, record length and sampling, the
same Dryden filter and intensity, the same signals and units), so the controllers compare
directly. One difference is stated: the linear controllers' turbulence RMS is the exact
stationary (Lyapunov) value, which does not exist for a nonlinear loop; here it is the RMS of a
seeded :data:`~gncbench.flutter.controllers.law.TURBULENCE_SIM_SECONDS` record after a burn-in of
:data:`TURBULENCE_BURN_IN_S`. As a check, the frozen-gain Lyapunov RMS at the gain the loop
sits at near the origin (``Kfuzz(0, 0)``) is reported beside it.

:func:`fuzzy_law` wraps the controller as a
:class:`gncbench.flutter.controllers.law.ControllerLaw` (``frozen_at``, ``simulate_initial``,
``simulate_turbulence``) so that ``gncbench flutter evaluate --controller fuzzy`` and the
report tables treat it like the linear controllers.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from gncbench._validate import check_positive, check_range
from gncbench.errors import InputError
from gncbench.flutter.analysis.frozen_gain import stable_everywhere
from gncbench.flutter.analysis.simulate import DEFAULT_GUST, DrydenGust, InitialResponse
from gncbench.flutter.controllers.fuzzy.controller import FuzzyController
from gncbench.flutter.controllers.fuzzy.loop import (
    AffineLoop,
    affine_closed_loop,
    frozen_gain_scan,
    rank_one_family,
)
from gncbench.flutter.controllers.fuzzy.simulate import (
    RK4_MAX_STEP_S,
    SimulationBatch,
    simulate_batch,
)
from gncbench.flutter.controllers.fuzzy.tuning import kfuzz_system, tuned_controller
from gncbench.flutter.controllers.law import (
    INITIAL_PITCH_DEG,
    INITIAL_RESPONSE_DT,
    INITIAL_RESPONSE_SECONDS,
    TURBULENCE_SEED,
    TURBULENCE_SIM_DT,
    TURBULENCE_SIM_SECONDS,
    BuildOptions,
    ControllerLaw,
)
from gncbench.flutter.model.conditions import DESIGN_POINTS, airspeed
from gncbench.flutter.model.plant import plant
from gncbench.flutter.stability import is_stable

if TYPE_CHECKING:  # python-control imports matplotlib; imported lazily in the functions
    import control

__all__ = [
    "DECAY_CHECK_SECONDS",
    "TURBULENCE_BURN_IN_S",
    "FuzzyPoint",
    "FuzzySweep",
    "build_fuzzy_law",
    "disturbance_response",
    "fuzzy_law",
    "sweep",
    "turbulence_response",
    "turbulence_seed",
]

DECAY_CHECK_SECONDS: float = 10.0
"""Length of the initial-disturbance simulation used to decide "decays" (s); the RMS and peak
metrics use the first :data:`~gncbench.flutter.controllers.law.INITIAL_RESPONSE_SECONDS` of it, as
for
the linear controllers."""
DECAY_WINDOW_S: float = 1.0
"""Windows compared by the decay test (s): peak pitch over the last window against the first."""
DECAY_DT_S: float = 4e-3
"""Sampling interval of the continuation of the disturbance response beyond the metrics window
(s); it is integrated at the step :data:`DECAY_MAX_STEP_S`."""
DECAY_MAX_STEP_S: float = 1e-3
"""RK4 step of the decay-check continuation (s): it only decides "decays" from peak pitch.
The fastest closed-loop eigenvalues (the aerodynamic lags, near -790 1/s) give
``|h lambda| = 0.8`` at 1 ms; at 2 ms (1.6) RK4 is stable but no longer accurate."""
TURBULENCE_MAX_STEP_S: float = 1e-3
"""RK4 step of the turbulence simulation (s), half its sampling interval
(:data:`~gncbench.flutter.controllers.law.TURBULENCE_SIM_DT`), for the same reason as
:data:`DECAY_MAX_STEP_S`; the accuracy against DOP853 on the same realisation is measured in
``tests/flutter/test_flutter_fuzzy_controller.py``."""
BOUNDED_RATIO: float = 3.0
"""Largest accepted ratio of the pitch RMS over the second and the first half of the
turbulence record (-): sampling variability of a stationary 5 s window stays well below it."""
TURBULENCE_BURN_IN_S: float = 2.0
"""Simulated time discarded before the turbulence record (s); the gust filter starts
stationary, the wing and the controller at rest."""


@dataclass(frozen=True)
class FuzzyPoint:
    """The fuzzy controller at one flight condition (full-order plant).

    Attributes
    ----------
    mach, q_psf : float
    frozen_max_real : float
        Largest real part over the frozen-gain closed loops at ``n_frozen`` gains uniform over
        the whole Kfuzz range (1/s): the reported value, from a grid.
    frozen_stable : bool
        Every frozen-gain loop over the continuous Kfuzz interval is stable: the exact test of
        :func:`gncbench.flutter.analysis.frozen_gain.stable_everywhere` (and ``frozen_max_real <
        0``).
    decay_ratio : float
        Peak pitch over the last :data:`DECAY_WINDOW_S` of the :data:`DECAY_CHECK_SECONDS`
        disturbance response over the peak in the first window (-).
    decays : bool
        ``decay_ratio < 1`` and every signal finite.
    turbulence_bounded : bool
        The turbulence record is finite and the pitch RMS of its second half is below
        :data:`BOUNDED_RATIO` times that of its first half (a stationary response gives about
        1, a growing one far more).
    initial_rms_si, initial_peak_si : tuple of float
        RMS and peak of ``h, theta, delta, deltadot, u`` (SI) over the first
        ``INITIAL_RESPONSE_SECONDS`` of the disturbance response.
    turbulence_rms_si, turbulence_peak_si : tuple of float
        RMS and peak of the same signals over the turbulence record (SI, per the gust
        intensity of the evaluation).
    frozen_lyapunov_rms_si : tuple of float
        Stationary RMS of the frozen-gain loop at ``Kfuzz(0, 0)`` (SI), a check (nan if unstable).
    kfuzz_range : tuple of float
        Smallest and largest Kfuzz met in the two simulations (-).
    """

    mach: float
    q_psf: float
    frozen_max_real: float
    frozen_stable: bool
    decay_ratio: float
    decays: bool
    turbulence_bounded: bool
    initial_rms_si: tuple[float, ...]
    initial_peak_si: tuple[float, ...]
    turbulence_rms_si: tuple[float, ...]
    turbulence_peak_si: tuple[float, ...]
    frozen_lyapunov_rms_si: tuple[float, ...]
    kfuzz_range: tuple[float, float]


@dataclass(frozen=True)
class FuzzySweep:
    """The sweep over the points, with the records of the max-q point for figures.

    Attributes
    ----------
    points : tuple of FuzzyPoint
    t_initial : ndarray
        Time of the disturbance responses (s).
    y_initial : ndarray, shape (npoints, 5, nt)
        Disturbance responses (SI).
    k_initial : ndarray, shape (npoints, nt)
        Kfuzz along them (-).
    seconds : dict
        Wall time per phase (s).
    diagnostics : dict
        ``kfuzz_origin``, ``n_frozen``, the integration ``method``, ``rk4_step_s`` per
        simulation, ``kfuzz_evaluations`` and ``rhs_evaluations`` (all simulations and points)
        and ``loop_seconds`` (time inside the compiled loops, s).
    """

    points: tuple[FuzzyPoint, ...]
    t_initial: NDArray[np.float64]
    y_initial: NDArray[np.float64]
    k_initial: NDArray[np.float64]
    seconds: dict[str, float]
    diagnostics: dict[str, Any] = field(default_factory=dict)

    @property
    def all_stable(self) -> bool:
        """Frozen-gain stable, decaying and bounded at every point."""
        return all(p.frozen_stable and p.decays and p.turbulence_bounded for p in self.points)


def turbulence_seed(condition: Any, seed: int = TURBULENCE_SEED) -> list[int]:
    """Seed of the turbulence realisation at one point (the same in every evaluation).

    Parameters
    ----------
    condition : FlightCondition
        The point (Mach number, dynamic pressure in psf).
    seed : int
        Base seed (default :data:`~gncbench.flutter.controllers.law.TURBULENCE_SEED`).

    Returns
    -------
    list of int
        ``[seed, round(1000 mach), round(10 q_psf)]`` for :func:`numpy.random.default_rng`.
    """
    return [int(seed), round(float(condition.mach) * 1000), round(float(condition.q_psf) * 10)]


def disturbance_response(ctrl: FuzzyController, loops: Sequence[AffineLoop], *,
                         theta0_rad: float = math.radians(INITIAL_PITCH_DEG),
                         t_final_s: float = INITIAL_RESPONSE_SECONDS,
                         dt_s: float = INITIAL_RESPONSE_DT,
                         max_step_s: float = RK4_MAX_STEP_S,
                         record_states: bool = False) -> SimulationBatch:
    """The nonlinear response to the initial pitch disturbance (wing at ``theta0``, all else
    at rest, the observer included), batched over ``loops``.

    Parameters
    ----------
    ctrl : FuzzyController
        The controller (its Kfuzz surface is evaluated at every RK4 stage).
    loops : sequence of AffineLoop
        Closed loops without gust filter (:func:`.fuzzy_loop.affine_closed_loop`).
    theta0_rad : float
        Initial pitch (rad).
    t_final_s : float
        Record length (s).
    dt_s : float
        Sampling interval (s).
    max_step_s : float
        Largest RK4 step (s).
    record_states : bool
        Also record the states (:attr:`SimulationBatch.z`).

    Returns
    -------
    SimulationBatch
    """
    z0 = np.zeros(loops[0].a0.shape[0])
    z0[1] = theta0_rad
    return simulate_batch(loops, ctrl, z0, dt_s=dt_s, n_steps=round(t_final_s / dt_s),
                          max_step_s=max_step_s, record_states=record_states)


def _decay_tail(ctrl: FuzzyController, loops: Sequence[AffineLoop], z0: NDArray[np.float64],
                seconds: float, max_step_s: float) -> Any:
    return simulate_batch(loops, ctrl, z0, dt_s=DECAY_DT_S, n_steps=round(seconds / DECAY_DT_S),
                          max_step_s=max_step_s)


def turbulence_response(ctrl: FuzzyController, loops: Sequence[AffineLoop],
                        seeds: Sequence[Any], *, t_record_s: float = TURBULENCE_SIM_SECONDS,
                        dt_s: float = TURBULENCE_SIM_DT,
                        max_step_s: float = TURBULENCE_MAX_STEP_S,
                        record_states: bool = False) -> SimulationBatch:
    """The nonlinear response in seeded Dryden turbulence, batched over ``loops``.

    The loops start at rest with the gust filter stationary; the first
    :data:`TURBULENCE_BURN_IN_S` are discarded.

    Parameters
    ----------
    ctrl : FuzzyController
        The controller.
    loops : sequence of AffineLoop
        Closed loops with the gust filter (``affine_closed_loop(..., gust=...)``).
    seeds : sequence
        One seed per loop (:func:`turbulence_seed`).
    t_record_s : float
        Record length after the burn-in (s).
    dt_s : float
        Sampling interval, also the interval of the gust increments (s).
    max_step_s : float
        Largest RK4 step (s); halving it keeps the realisation.
    record_states : bool
        Also record the states.

    Returns
    -------
    SimulationBatch
    """
    burn = round(TURBULENCE_BURN_IN_S / dt_s)
    n = burn + round(t_record_s / dt_s)
    z0 = np.zeros(loops[0].a0.shape[0])
    return simulate_batch(loops, ctrl, z0, dt_s=dt_s, n_steps=n, noise_seed=list(seeds),
                          record_from=burn, max_step_s=max_step_s, record_states=record_states)


def _lyapunov_rms(loop: AffineLoop, k: float) -> tuple[float, ...]:
    a = loop.a(k)
    if not is_stable(np.linalg.eigvals(a)):
        return (math.nan,) * 5
    x = scipy.linalg.solve_continuous_lyapunov(a, -loop.b_noise @ loop.b_noise.T)
    c = loop.c(k)
    return tuple(float(v) for v in np.sqrt(np.maximum(np.diag(c @ x @ c.T), 0.0)))


def sweep(
    ctrl: FuzzyController,
    points: Iterable[Any] | None = None,
    *,
    gust: DrydenGust = DEFAULT_GUST,
    plant_fn: Any = None,
    n_frozen: int = 41,
    decay_seconds: float = DECAY_CHECK_SECONDS,
    max_step_s: float = RK4_MAX_STEP_S,
) -> FuzzySweep:
    """Evaluate ``ctrl`` at every point: frozen gains, disturbance, turbulence.

    Parameters
    ----------
    ctrl : FuzzyController
    points : iterable of FlightCondition, optional
        Default the 24 design points.
    gust : DrydenGust
        Turbulence (default the linear evaluation's).
    plant_fn : callable, optional
        ``plant_fn(condition, outputs=("accel",), gust=True)``; default the package plant.
    n_frozen : int
        Frozen gains over the whole output range.
    decay_seconds : float
        Length of the disturbance simulation (s), at least the metrics' window
        (``INITIAL_RESPONSE_SECONDS``) plus the decay check's window (:data:`DECAY_WINDOW_S`).
    max_step_s : float
        Largest RK4 step of every simulation (s), > 0; default
        :data:`~gncbench.flutter.controllers.fuzzy.simulate.RK4_MAX_STEP_S` (the value of
        :data:`DECAY_MAX_STEP_S` and :data:`TURBULENCE_MAX_STEP_S` too). The sampling and the
        turbulence realisation do not depend on it: a smaller step is a convergence check.

    Returns
    -------
    FuzzySweep
    """
    if plant_fn is None:
        plant_fn = plant
    if points is None:
        points = DESIGN_POINTS
    pts = list(points)
    if not pts:
        raise InputError("points", 0, "at least one flight condition")
    decay_seconds = check_range(
        "decay_seconds", decay_seconds, INITIAL_RESPONSE_SECONDS + DECAY_WINDOW_S,
        reason="the metrics' window plus the decay check's window (s)")
    max_step_s = check_positive("max_step_s", max_step_s)
    return _sweep(ctrl, pts, gust, plant_fn, n_frozen, decay_seconds, max_step_s)


def _sweep(ctrl: FuzzyController, pts: list[Any], gust: DrydenGust, plant_fn: Any,
           n_frozen: int, decay_seconds: float, max_step_s: float) -> FuzzySweep:
    secs: dict[str, float] = {}
    t0 = time.perf_counter()
    plants = [plant_fn(c, outputs=("accel",), gust=True) for c in pts]
    loops_i = [affine_closed_loop(ctrl, p) for p in plants]
    loops_t = [affine_closed_loop(ctrl, p, gust=gust, airspeed_mps=airspeed(c))
               for p, c in zip(plants, pts, strict=True)]
    ks = ctrl.frozen_gains(n_frozen)
    frozen = [float(frozen_gain_scan(lp, ks).max()) for lp in loops_i]
    # the verdict is exact over the continuous Kfuzz interval (the grid value is reported)
    exact = [stable_everywhere(rank_one_family(
        ctrl, np.asarray(p.A, float), np.asarray(p.B, float)[:, :1],
        np.asarray(p.C, float)[:1], float(np.asarray(p.D, float)[0, 0])))[0] for p in plants]
    secs["build_and_frozen"] = time.perf_counter() - t0

    t1 = time.perf_counter()
    theta0 = math.radians(INITIAL_PITCH_DEG)
    ini = disturbance_response(ctrl, loops_i, theta0_rad=theta0, max_step_s=max_step_s)
    tail = _decay_tail(ctrl, loops_i, ini.z_final, decay_seconds - INITIAL_RESPONSE_SECONDS,
                       max_step_s)
    secs["initial"] = time.perf_counter() - t1
    t2 = time.perf_counter()
    seeds = [turbulence_seed(c) for c in pts]
    tur = turbulence_response(ctrl, loops_t, seeds, max_step_s=max_step_s)
    secs["turbulence"] = time.perf_counter() - t2

    k00 = float(np.clip(ctrl.kfuzz(np.zeros(1), np.zeros(1))[0], *ctrl.k_range))
    nw0 = round(DECAY_WINDOW_S / INITIAL_RESPONSE_DT)
    nw1 = round(DECAY_WINDOW_S / DECAY_DT_S)
    out = []
    # an unstable loop's records grow without bound: their squares may overflow to inf, which
    # is what the statistics then say (no warning; the verdicts come from the flags)
    with np.errstate(over="ignore", invalid="ignore"):
        for i, c in enumerate(pts):
            out.append(_point(c, i, ini, tail, tur, frozen, exact, loops_t, k00, nw0, nw1))
    secs["total"] = time.perf_counter() - t0
    sims = {"initial": ini, "decay_tail": tail, "turbulence": tur}
    diag = {
        "kfuzz_origin": k00, "n_frozen": n_frozen,
        "method": ini.diagnostics["method"],
        "rk4_step_s": {k: v.diagnostics["step_s"] for k, v in sims.items()},
        "kfuzz_evaluations": sum(v.diagnostics["kfuzz_evaluations"] for v in sims.values()),
        "rhs_evaluations": sum(v.diagnostics["rhs_evaluations"] for v in sims.values()),
        "loop_seconds": sum(v.diagnostics["loop_seconds"] for v in sims.values()),
    }
    return FuzzySweep(points=tuple(out), t_initial=ini.t, y_initial=ini.y, k_initial=ini.kfuzz,
                      seconds=secs, diagnostics=diag)


def _point(c: Any, i: int, ini: Any, tail: Any, tur: Any, frozen: Any, exact: Any,
           loops_t: Any, k00: float, nw0: int, nw1: int) -> FuzzyPoint:
    """The statistics of one design point from the batched simulations."""
    y = ini.y[i]
    th_tail = np.abs(tail.y[i, 1])
    finite = bool(np.all(np.isfinite(y)) and np.all(np.isfinite(tail.y[i])))
    ratio = (float(th_tail[-nw1:].max() / np.abs(y[1, :nw0]).max()) if finite
             else math.inf)
    yt = tur.y[i]
    tfin = bool(np.all(np.isfinite(yt)))
    rms_t = np.sqrt(np.mean(yt**2, axis=1)) if tfin else np.full(5, math.inf)
    half = yt.shape[1] // 2
    bounded = tfin and bool(np.sqrt(np.mean(yt[1, half:] ** 2))
                            < BOUNDED_RATIO * np.sqrt(np.mean(yt[1, :half] ** 2)))
    yw = y
    return FuzzyPoint(
        mach=float(c.mach), q_psf=float(c.q_psf), frozen_max_real=frozen[i],
        frozen_stable=bool(exact[i]) and is_stable(frozen[i]), decay_ratio=ratio,
        decays=finite and ratio < 1.0,
        turbulence_bounded=bounded,
        initial_rms_si=tuple(float(v) for v in np.sqrt(np.mean(yw**2, axis=1))),
        initial_peak_si=tuple(float(v) for v in np.max(np.abs(yw), axis=1)),
        turbulence_rms_si=tuple(float(v) for v in rms_t),
        turbulence_peak_si=tuple(float(v) for v in np.max(np.abs(yt), axis=1)),
        frozen_lyapunov_rms_si=_lyapunov_rms(loops_t[i], k00),
        kfuzz_range=(float(min(ini.kfuzz[i].min(), tail.kfuzz[i].min(),
                               tur.kfuzz[i].min())),
                     float(max(ini.kfuzz[i].max(), tail.kfuzz[i].max(),
                               tur.kfuzz[i].max()))),
    )


def fuzzy_law(ctrl: FuzzyController, *, n_frozen: int = 41, name: str = "fuzzy",
              design: str | None = None) -> ControllerLaw:
    """The controller as a :class:`gncbench.flutter.controllers.law.ControllerLaw`.

    ``frozen_at`` gives the frozen-gain controllers over the whole output range;
    ``simulate_initial`` and ``simulate_turbulence`` run the nonlinear loop at one point (the
    same simulations as :func:`sweep`, batch of one, same seeds).

    Parameters
    ----------
    ctrl : FuzzyController
        The controller.
    n_frozen : int
        Number of frozen gains over the output range (-), >= 2.
    name : str
        Name of the law in the results.
    design : str, optional
        Name of the shipped design it is (``"max-q"``, ``"envelope"``), kept with the
        controller itself in the law's ``diagnostics`` (``"design"``, ``"fuzzy_controller"``)
        for the design checks of :mod:`gncbench.flutter.evaluation.fuzzy_diagnostics` and the
        export.

    Returns
    -------
    ControllerLaw
        The law: ``frozen_at`` (the ``n_frozen`` frozen-gain controllers), the nonlinear
        ``simulate_initial`` and ``simulate_turbulence``, and ``diagnostics``.
    """
    ks = ctrl.frozen_gains(n_frozen)
    systems = [ctrl.frozen(float(k)) for k in ks]

    def frozen_at(_cond: Any, _plant: control.StateSpace) -> list[control.StateSpace]:
        return systems

    def sim_initial(cond: Any, plant_gust: control.StateSpace, theta0: float, t_final: float,
                    dt: float) -> InitialResponse:
        res = disturbance_response(ctrl, [affine_closed_loop(ctrl, plant_gust)],
                                   theta0_rad=theta0, t_final_s=t_final, dt_s=dt)
        return InitialResponse(t=res.t, y=res.y[0])

    def sim_turb(cond: Any, plant_gust: control.StateSpace, gust: DrydenGust
                 ) -> tuple[list[float], list[float]]:
        lp = affine_closed_loop(ctrl, plant_gust, gust=gust, airspeed_mps=airspeed(cond))
        res = turbulence_response(ctrl, [lp], [turbulence_seed(cond)])
        y = res.y[0]
        return (list(np.sqrt(np.mean(y**2, axis=1))), list(np.max(np.abs(y), axis=1)))

    return ControllerLaw(name=name, order=ctrl.order, frozen_at=frozen_at,
                         simulate_initial=sim_initial, simulate_turbulence=sim_turb,
                         diagnostics={"k_range": ctrl.k_range, "n_frozen": n_frozen,
                                      "gains": ctrl.gains, "fuzzy_controller": ctrl,
                                      "controller": ctrl,
                                      "design": design})


def build_fuzzy_law(opt: BuildOptions, design: str = "max-q") -> ControllerLaw:
    """Builder for :data:`gncbench.flutter.evaluation.registry.CONTROLLER_BUILDERS` (key
    ``"fuzzy"``).

    The shipped tuning (:data:`~gncbench.flutter.controllers.fuzzy.tuning.TUNED`) with the
    observer designed at ``opt.design_condition`` (default the max-q point); ``opt.fcl`` (a
    path or a parsed system), if set, replaces the shipped Kfuzz system (see
    :func:`~gncbench.flutter.controllers.fuzzy.tuning.kfuzz_system`).

    Parameters
    ----------
    opt : BuildOptions
        The :class:`gncbench.flutter.controllers.law.BuildOptions`: ``plant_fn``,
        ``design_condition``, ``order`` (``None`` or the full order) and ``fcl``.
    design : {"max-q", "envelope"}
        Which shipped design (:data:`~gncbench.flutter.controllers.fuzzy.tuning.DESIGNS`).

    Returns
    -------
    ControllerLaw
        :func:`fuzzy_law` of the controller, named ``"fuzzy"`` (max-q) or
        ``"fuzzy-<design>"``.
    """
    fcl = getattr(opt, "fcl", None)
    fis = None if fcl is None else kfuzz_system(fcl)  # checked before the plant is built
    ctrl = tuned_controller(opt.plant_fn(opt.design_condition), fcl=fis, design=design)
    name = "fuzzy" if design == "max-q" else f"fuzzy-{design}"
    if opt.order is not None and opt.order != ctrl.order:
        raise InputError("order", opt.order, f"{ctrl.order} for controller {name!r}",
                         "only the reduced controller takes an order")
    return fuzzy_law(ctrl, name=name, design=design)
