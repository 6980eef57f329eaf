"""Evaluate flutter-suppression controllers on the full-order plant at the design points.

For each controller (a :class:`~gncbench.flutter.controllers.law.ControllerLaw`, built by name with
:func:`gncbench.flutter.evaluation.registry.build_controller`) at each point: closed-loop
eigenvalues and
stability; stability margins at the plant input
(:func:`gncbench.flutter.analysis.margins.loop_margins`:
classical gain and phase margins, and the symmetric disk margin); the response to a 1 degree
initial pitch disturbance; and the stationary response to Dryden vertical turbulence (Lyapunov
covariance, plus the peak of a seeded realisation). A nonlinear law (``frozen_at``) is judged
stable when all its frozen-gain closed loops are, and runs its own simulations of the same
experiments (:mod:`gncbench.flutter.controllers.law` fixes them); the rest of the evaluation, the
tables
and the CLI are shared. The closed-loop flutter boundary is
:mod:`gncbench.flutter.evaluation.closed_loop_boundary`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterable, Mapping, Sequence
from contextlib import nullcontext
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

import numpy as np
from threadpoolctl import threadpool_limits

from gncbench.errors import InputError
from gncbench.flutter.analysis.margins import Margins, loop_margins
from gncbench.flutter.analysis.simulate import (
    DEFAULT_GUST,
    RESPONSE_SIGNALS,
    DrydenGust,
    closed_loop,
    initial_response,
    simulate_turbulence,
    turbulence_rms,
)
from gncbench.flutter.controllers.law import (
    INITIAL_PITCH_DEG,
    INITIAL_RESPONSE_DT,
    INITIAL_RESPONSE_SECONDS,
    TURBULENCE_SEED,
    TURBULENCE_SIM_DT,
    TURBULENCE_SIM_SECONDS,
    ControllerLaw,
    PlantFn,
    condition_key,
    default_plant_fn,
    siso,
)
from gncbench.flutter.model.conditions import DESIGN_POINTS, airspeed
from gncbench.flutter.stability import is_stable
from gncbench.units import DEG, FT, INCH

if TYPE_CHECKING:  # python-control imports matplotlib; imported in the functions
    import control

__all__ = [
    "Evaluation",
    "PointResult",
    "ResponseStats",
    "closed_loop_max_real_eig",
    "default_points",
    "evaluate_controller",
    "evaluate_point",
]


def default_points() -> list[Any]:
    """The 24 design points (:data:`gncbench.flutter.model.conditions.DESIGN_POINTS`).

    Returns
    -------
    list of FlightCondition
        The 24 design points in their iteration order (a new list).
    """
    return list(DESIGN_POINTS)


# --------------------------------------------------------------------------- results


@dataclass(frozen=True)
class ResponseStats:
    """RMS and peak of the response signals, in the tunnel literature's units.

    Attributes
    ----------
    rms_pitch_deg, peak_pitch_deg : float
        Pitch angle (deg).
    rms_plunge_in, peak_plunge_in : float
        Plunge (in).
    rms_delta_deg, peak_delta_deg : float
        Control-surface deflection (deg).
    rms_deltadot_degps, peak_deltadot_degps : float
        Deflection rate (deg/s).
    rms_u_deg, peak_u_deg : float
        Commanded deflection (deg), the control effort.
    """

    rms_pitch_deg: float
    peak_pitch_deg: float
    rms_plunge_in: float
    peak_plunge_in: float
    rms_delta_deg: float
    peak_delta_deg: float
    rms_deltadot_degps: float
    peak_deltadot_degps: float
    rms_u_deg: float
    peak_u_deg: float


_SCALE = MappingProxyType({"h": 1.0 / INCH, "theta": 1.0 / DEG, "delta": 1.0 / DEG,
                           "deltadot": 1.0 / DEG, "u": 1.0 / DEG})


def _stats(rms_si: Sequence[float], peak_si: Sequence[float]) -> ResponseStats:
    r = {s: float(v) * _SCALE[s] for s, v in zip(RESPONSE_SIGNALS, rms_si, strict=True)}
    p = {s: float(v) * _SCALE[s] for s, v in zip(RESPONSE_SIGNALS, peak_si, strict=True)}
    return ResponseStats(
        rms_pitch_deg=r["theta"], peak_pitch_deg=p["theta"], rms_plunge_in=r["h"],
        peak_plunge_in=p["h"], rms_delta_deg=r["delta"], peak_delta_deg=p["delta"],
        rms_deltadot_degps=r["deltadot"], peak_deltadot_degps=p["deltadot"],
        rms_u_deg=r["u"], peak_u_deg=p["u"],
    )


def _record_stats(y: np.ndarray) -> ResponseStats:
    return _stats(np.sqrt(np.mean(y**2, axis=1)), np.max(np.abs(y), axis=1))


_INF_STATS = _stats([math.inf] * 5, [math.inf] * 5)


@dataclass(frozen=True)
class PointResult:
    """One controller at one flight condition, on the full-order plant.

    Attributes
    ----------
    mach, q_psf : float
        Flight condition (q in psf).
    stable : bool
        All closed-loop eigenvalues in the open left half plane.
    max_real_eig : float
        Largest real part of the closed-loop eigenvalues (1/s); for a law with frozen-gain
        systems, the largest over all of them.
    eigenvalues : ndarray of complex
        Closed-loop eigenvalues (1/s) (of the first frozen system for a nonlinear law).
    margins : Margins or None
        Plant-input margins (None for the open loop or an unstable closed loop).
    initial : ResponseStats
        Response to the 1 deg initial pitch disturbance over ``INITIAL_RESPONSE_SECONDS``
        (RMS over that window, peak of the absolute value).
    turbulence : ResponseStats
        Stationary RMS (Lyapunov) per the Dryden gust intensity, and peaks of a seeded
        realisation; inf for an unstable closed loop.
    turbulence_sim_rms : tuple of float
        RMS of the seeded realisation (h, theta, delta, deltadot, u; SI), a check on the
        Lyapunov values.
    """

    mach: float
    q_psf: float
    stable: bool
    max_real_eig: float
    eigenvalues: np.ndarray
    margins: Margins | None
    initial: ResponseStats
    turbulence: ResponseStats
    turbulence_sim_rms: tuple[float, ...] = ()


@dataclass(frozen=True)
class Evaluation:
    """A controller evaluated at all the design points.

    Attributes
    ----------
    controller : str
    order : int
    points : tuple of PointResult
    gust : DrydenGust
    seconds : float
        Wall time of the evaluation (s).
    diagnostics : dict
    """

    controller: str
    order: int
    points: tuple[PointResult, ...]
    gust: DrydenGust
    seconds: float
    diagnostics: dict[str, Any] = field(default_factory=dict)

    @property
    def all_stable(self) -> bool:
        """True when every point is closed-loop stable."""
        return all(p.stable for p in self.points)

    def point(self, mach: float, q_psf: float) -> PointResult:
        """The result at ``(mach, q_psf)``.

        Parameters
        ----------
        mach : float
            Mach number (-).
        q_psf : float
            Dynamic pressure (psf).

        Returns
        -------
        PointResult
            The result at that point (matched with :func:`math.isclose`).
        """
        for p in self.points:
            if math.isclose(p.mach, mach) and math.isclose(p.q_psf, q_psf):
                return p
        raise InputError("(mach, q_psf)", (mach, q_psf), "one of the evaluated points")

    def to_cli_json(self) -> dict[str, Any]:
        """The ``gncbench flutter evaluate --json`` document (architecture page).

        Returns
        -------
        dict of str to object
            ``controller``, ``order``, ``points`` (per point: ``mach``, ``q_psf`` (psf),
            ``stable``, ``max_real_eig`` (1/s), the RMS and peak responses in deg and in, the
            margins in dB and deg, or None without margins) and ``units`` (what the RMS and peak
            values are responses to).
        """
        pts = []
        for p in self.points:
            pts.append({
                "mach": p.mach, "q_psf": p.q_psf, "stable": p.stable,
                "max_real_eig": p.max_real_eig,
                "rms_u_deg": p.turbulence.rms_u_deg, "peak_u_deg": p.initial.peak_u_deg,
                "rms_pitch_deg": p.turbulence.rms_pitch_deg,
                "rms_plunge_in": p.turbulence.rms_plunge_in,
                "peak_pitch_deg": p.initial.peak_pitch_deg,
                "gain_margin_upper_db": None if p.margins is None else
                p.margins.gain_margin_upper_db,
                "gain_margin_lower_db": None if p.margins is None else
                p.margins.gain_margin_lower_db,
                "phase_margin_deg": None if p.margins is None else p.margins.phase_margin_deg,
                "disk_margin": None if p.margins is None else p.margins.disk_margin,
            })
        return {"controller": self.controller, "order": self.order, "points": pts,
                "units": {"rms_*": "stationary RMS per Dryden gust of sigma_w = "
                          f"{self.gust.sigma_mps / FT:g} ft/s, L_w = "
                          f"{self.gust.scale_length_m / FT:g} ft",
                          "peak_*": f"peak in the {INITIAL_PITCH_DEG:g} deg initial pitch "
                          "disturbance response"}}


# --------------------------------------------------------------------------- evaluation


def closed_loop_max_real_eig(plant: control.StateSpace,
                             controller: control.StateSpace | None) -> float:
    """Largest real part (1/s) of the closed-loop eigenvalues of plant and controller.

    Parameters
    ----------
    plant : control.StateSpace
        Plant, input 0 ``delta_cmd`` (rad), output 0 the measurement (m/s^2).
    controller : control.StateSpace or None
        ``u = K(s) y``; None for the open loop.

    Returns
    -------
    float
        Spectral abscissa of the closed loop (1/s); < 0 is stable.
    """
    return float(closed_loop(plant, controller).eigenvalues.real.max())


def evaluate_point(
    law: ControllerLaw,
    condition: Any,
    plant_gust: control.StateSpace,
    *,
    gust: DrydenGust = DEFAULT_GUST,
    margins: bool = True,
    turbulence_sim: bool = True,
) -> PointResult:
    """Evaluate ``law`` at one condition on the full-order plant.

    Parameters
    ----------
    law : ControllerLaw
    condition : object
        Flight condition (``mach``, ``q_psf``).
    plant_gust : control.StateSpace
        Plant with inputs ``delta_cmd, w_gust`` and output the measurement.
    gust : DrydenGust
        Turbulence.
    margins : bool
        Compute the plant-input margins.
    turbulence_sim : bool
        Also run the seeded turbulence realisation (peaks and an RMS check).

    Returns
    -------
    PointResult
    """
    if law.frozen_at is not None and (law.simulate_initial is None
                                      or law.simulate_turbulence is None):
        raise InputError("law", law.name, "a law with frozen_at must also give "
                         "simulate_initial and simulate_turbulence (its own simulations)")
    plant = siso(plant_gust)
    systems = law.systems_at(condition, plant)
    eig_sets = [closed_loop(plant, k).eigenvalues for k in systems]
    max_re = max(float(e.real.max()) for e in eig_sets)
    stable = all(is_stable(e) for e in eig_sets)
    v = airspeed(condition)
    kmain = systems[0]
    m = None
    if margins and stable and law.frozen_at is None and kmain is not None:
        m = loop_margins(plant, kmain)
    theta0 = math.radians(INITIAL_PITCH_DEG)
    if law.simulate_initial is not None:
        ir = law.simulate_initial(condition, plant_gust, theta0, INITIAL_RESPONSE_SECONDS,
                                  INITIAL_RESPONSE_DT)
    else:
        ir = initial_response(closed_loop(plant, kmain), theta0_rad=theta0,
                              t_final_s=INITIAL_RESPONSE_SECONDS, dt_s=INITIAL_RESPONSE_DT)
    init = _record_stats(ir.y)
    sim_rms: tuple[float, ...] = ()
    if not stable:
        turb = _INF_STATS
    elif law.simulate_turbulence is not None:
        rms_si, peak_si = law.simulate_turbulence(condition, plant_gust, gust)
        turb = _stats(rms_si, peak_si)
    else:
        clg = closed_loop(plant_gust, kmain, gust=gust, airspeed_mps=v)
        rms = turbulence_rms(clg)
        peak = np.full(5, math.nan)
        if turbulence_sim:
            sim = simulate_turbulence(clg, t_final_s=TURBULENCE_SIM_SECONDS,
                                      dt_s=TURBULENCE_SIM_DT, seed=TURBULENCE_SEED)
            peak = np.max(np.abs(sim.y), axis=1)
            sim_rms = tuple(float(x) for x in np.sqrt(np.mean(sim.y**2, axis=1)))
        turb = _stats(rms, peak)
    return PointResult(mach=float(condition.mach), q_psf=float(condition.q_psf), stable=stable,
                       max_real_eig=max_re, eigenvalues=eig_sets[0], margins=m, initial=init,
                       turbulence=turb, turbulence_sim_rms=sim_rms)


def evaluate_controller(
    law: ControllerLaw,
    points: Iterable[Any] | None = None,
    *,
    plant_fn: PlantFn | None = None,
    gust: DrydenGust = DEFAULT_GUST,
    margins: bool = True,
    turbulence_sim: bool = True,
    plants: Mapping[tuple[float, float], control.StateSpace] | None = None,
    blas_threads: int | None = None,
) -> Evaluation:
    """Evaluate ``law`` at every point on the full-order plant.

    Parameters
    ----------
    law : ControllerLaw
        From :func:`gncbench.flutter.evaluation.registry.build_controller`.
    points : iterable, optional
        Flight conditions (default the 24 design points).
    plant_fn : callable, optional
        Plant factory (default :func:`gncbench.flutter.model.plant.plant`).
    gust : DrydenGust
        Turbulence (default :data:`gncbench.flutter.analysis.simulate.DEFAULT_GUST`).
    margins, turbulence_sim : bool
        See :func:`evaluate_point`.
    plants : mapping, optional
        Pre-built plants with gust input, keyed by ``(mach, q_psf)`` (reused across laws).
    blas_threads : int or None
        BLAS threads during the evaluation (:mod:`threadpoolctl`, a setting of the whole
        process: pass it only from code that owns the process); None (default) leaves them
        alone. One thread is about twice as fast for these 16-18 state problems
        (``benchmarks/bench_flutter_linear.py``); the ``gncbench`` commands set it
        (:data:`gncbench._blas.BLAS_THREADS`).

    Returns
    -------
    Evaluation
    """
    t0 = time.perf_counter()
    pts = default_points() if points is None else list(points)
    pf = default_plant_fn() if plant_fn is None else plant_fn
    results = []
    with threadpool_limits(blas_threads) if blas_threads is not None else nullcontext():
        for cond in pts:
            pg = plants.get(condition_key(cond)) if plants is not None else None
            if pg is None:
                pg = pf(cond, outputs=("accel",), gust=True)
            results.append(evaluate_point(law, cond, pg, gust=gust, margins=margins,
                                          turbulence_sim=turbulence_sim))
    return Evaluation(controller=law.name, order=law.order, points=tuple(results), gust=gust,
                      seconds=time.perf_counter() - t0, diagnostics=dict(law.diagnostics))
