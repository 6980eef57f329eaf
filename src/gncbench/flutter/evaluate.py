"""Evaluate flutter-suppression controllers on the full-order plant at the design points.

For each controller at each point: closed-loop eigenvalues and stability; stability margins at
the plant input (classical gain and phase margins, and the symmetric disk margin); the response
to a 1 degree initial pitch disturbance; the stationary response to Dryden vertical turbulence
(Lyapunov covariance, plus the peak of a seeded realisation); and, beyond the note, the
closed-loop flutter boundary (the highest dynamic pressure the controller keeps stable at each
Mach number, by bracketing and bisection).

Margins are computed here rather than by :func:`control.stability_margins`, which reports the
first crossing only and does not separate the upper and lower gain margins of a loop around an
open-loop unstable plant (where reducing the gain destabilises): every real-axis crossing of
the Nyquist plot ``L(jw) = -K(jw) P(jw)`` is located on a dense logarithmic grid and refined by
Brent's method; the gain margins are the nearest destabilising gain factors above and below 1.
The disk margin is ``alpha = 1 / max_w |S(jw) - 1/2|`` with ``S = 1/(1+L)`` (balanced disk,
skew 0; Seiler, Packard and Gahinet, "An Introduction to Disk Margins", IEEE Control Systems
Magazine 40(5), 2020); the tests compare it with :func:`control.disk_margins`.

Extension point for nonlinear controllers
-----------------------------------------
A controller is a :class:`ControllerLaw`. A linear one gives ``linear_at`` (the controller
used at a flight condition). A nonlinear one (the fuzzy gain-scheduled controller) gives
``frozen_at`` (the frozen-gain linear controllers over its gain range: stability and the
largest real part are taken over all of them) and ``simulate_initial`` /
``simulate_turbulence`` (its own nonlinear simulations returning the same signals); the rest of
the evaluation, the tables and the CLI are shared. New laws are registered in
:data:`CONTROLLER_BUILDERS`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from contextlib import nullcontext
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.optimize
from threadpoolctl import threadpool_limits

from .._validate import check_int, check_positive
from ..errors import InputError
from ..units import FT, INCH
from .conditions import airspeed
from .controllers.lqg import LinearController, LqgWeights, design_lqg
from .controllers.reduced import balanced_reduction
from .simulate import (
    DEFAULT_GUST,
    RESPONSE_SIGNALS,
    DrydenGust,
    InitialResponse,
    closed_loop,
    initial_response,
    simulate_turbulence,
    turbulence_rms,
)

if TYPE_CHECKING:  # python-control imports matplotlib; imported in the functions
    import control

__all__ = [
    "CONTROLLER_BUILDERS",
    "CONTROLLER_NAMES",
    "INITIAL_PITCH_DEG",
    "BoundaryPoint",
    "ControllerLaw",
    "Evaluation",
    "Margins",
    "PointResult",
    "ResponseStats",
    "build_controller",
    "closed_loop_boundary",
    "closed_loop_max_real_eig",
    "condition_at",
    "default_plant_fn",
    "default_points",
    "evaluate_controller",
    "loop_margins",
    "siso",
]

INITIAL_PITCH_DEG: float = 1.0
"""Initial pitch disturbance of the note's Fig. 2 (deg)."""
INITIAL_RESPONSE_SECONDS: float = 2.0
"""Record length of the initial-disturbance response (s): about 9 flutter periods."""
INITIAL_RESPONSE_DT: float = 1e-3
"""Sampling interval of the initial-disturbance response (s)."""
TURBULENCE_SIM_SECONDS: float = 10.0
"""Length of the seeded turbulence realisation used for the peak values (s)."""
TURBULENCE_SIM_DT: float = 2e-3
"""Sampling interval of the seeded turbulence realisation (s)."""
TURBULENCE_SEED: int = 20260
"""Seed of the turbulence realisation (fixed: results are reproducible)."""
MARGIN_GRID_RAD_S: tuple[float, float, int] = (1e-2, 1e5, 6000)
"""Frequency grid of the margin computation: (lowest, highest, points), rad/s, log spaced."""


PlantFn = Callable[..., Any]  # (condition, *, outputs, gust) -> control.StateSpace


# --------------------------------------------------------------------------- results


@dataclass(frozen=True)
class Margins:
    """Stability margins at the plant input of ``L(s) = -K(s) P(s)``.

    Attributes
    ----------
    gain_margin_upper : float
        Smallest loop-gain factor > 1 that destabilises (inf if none).
    gain_margin_lower : float
        Largest loop-gain factor < 1 that destabilises (0 if none; > 0 for an open-loop
        unstable plant, which needs a minimum gain).
    phase_margin_deg : float
        Smallest phase change (deg) at a gain crossover that destabilises (inf if none).
    disk_margin : float
        Balanced disk margin alpha (skew 0).
    disk_gain_margin : tuple of float
        Gain factors ``((1 - a/2)/(1 + a/2), (1 + a/2)/(1 - a/2))`` tolerated simultaneously
        with the disk phase margin.
    disk_phase_margin_deg : float
        ``2 atan(alpha/2)`` (deg).
    phase_crossovers_rad_s, gain_crossovers_rad_s : tuple of float
        Frequencies of the Nyquist real-axis crossings (L real negative) and of ``|L| = 1``.
    disk_peak_rad_s : float
        Frequency of the peak of ``|S - 1/2|``.
    """

    gain_margin_upper: float
    gain_margin_lower: float
    phase_margin_deg: float
    disk_margin: float
    disk_gain_margin: tuple[float, float]
    disk_phase_margin_deg: float
    phase_crossovers_rad_s: tuple[float, ...]
    gain_crossovers_rad_s: tuple[float, ...]
    disk_peak_rad_s: float

    @property
    def gain_margin_upper_db(self) -> float:
        """Upper gain margin in dB."""
        return 20 * math.log10(self.gain_margin_upper) if self.gain_margin_upper > 0 else -math.inf

    @property
    def gain_margin_lower_db(self) -> float:
        """Lower gain margin in dB (negative; -inf if none)."""
        return 20 * math.log10(self.gain_margin_lower) if self.gain_margin_lower > 0 else -math.inf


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


_SCALE = {"h": 1.0 / INCH, "theta": 180 / math.pi, "delta": 180 / math.pi,
          "deltadot": 180 / math.pi, "u": 180 / math.pi}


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
        """
        for p in self.points:
            if math.isclose(p.mach, mach) and math.isclose(p.q_psf, q_psf):
                return p
        raise InputError("(mach, q_psf)", (mach, q_psf), "one of the evaluated points")

    def to_cli_json(self) -> dict[str, Any]:
        """The ``gncbench flutter evaluate --json`` document (architecture page)."""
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


# --------------------------------------------------------------------------- controllers


@dataclass(frozen=True)
class ControllerLaw:
    """A controller as the evaluation sees it.

    Attributes
    ----------
    name : str
    order : int
        Number of controller states.
    linear_at : callable or None
        ``linear_at(condition, plant) -> StateSpace | None``: the linear controller used at a
        condition (``plant`` is the SISO plant there, for laws designed per point); ``None``
        result = open loop.
    frozen_at : callable or None
        For a nonlinear law: ``frozen_at(condition, plant) -> list of StateSpace``, the
        frozen-gain linear controllers spanning its gain range.
    simulate_initial : callable or None
        For a nonlinear law: ``simulate_initial(condition, plant_with_gust, theta0_rad,
        t_final_s, dt_s) -> InitialResponse`` with the signals of
        :data:`gncbench.flutter.simulate.RESPONSE_SIGNALS`.
    simulate_turbulence : callable or None
        For a nonlinear law: ``simulate_turbulence(condition, plant_with_gust, gust) ->
        (rms_si, peak_si)``, 5 values each.
    controller : LinearController or None
        The fixed linear controller, if there is one (for export).
    diagnostics : dict
    """

    name: str
    order: int
    linear_at: Callable[[Any, control.StateSpace], control.StateSpace | None] | None = None
    frozen_at: Callable[[Any, control.StateSpace], list[control.StateSpace]] | None = None
    simulate_initial: Callable[..., InitialResponse] | None = None
    simulate_turbulence: Callable[..., tuple[Sequence[float], Sequence[float]]] | None = None
    controller: LinearController | None = None
    diagnostics: dict[str, Any] = field(default_factory=dict)

    def systems_at(self, condition: Any, plant: control.StateSpace
                   ) -> list[control.StateSpace | None]:
        """The linear system(s) whose closed loops decide stability at ``condition``.

        Parameters
        ----------
        condition : FlightCondition
            The flight condition (Mach number, dynamic pressure in psf).
        plant : control.StateSpace
            The SISO plant at ``condition``: input ``delta_cmd`` (rad), output the
            accelerometer (m/s^2).
        """
        if self.frozen_at is not None:
            return list(self.frozen_at(condition, plant))
        if self.linear_at is None:
            raise InputError("law", self.name, "a law with linear_at or frozen_at")
        return [self.linear_at(condition, plant)]


def default_plant_fn() -> PlantFn:
    """The plant factory used by default: :func:`gncbench.flutter.plant.plant`."""
    from .plant import plant  # the plant contract; imported lazily (separate module)

    return plant


def default_points() -> list[Any]:
    """The 24 design points (:data:`gncbench.flutter.conditions.DESIGN_POINTS`)."""
    from .conditions import DESIGN_POINTS

    return list(DESIGN_POINTS)


def condition_at(mach: float, q_psf: float) -> Any:
    """The design condition at ``mach`` (-) and ``q_psf`` (psf), in air at 1100 ft/s.

    Parameters
    ----------
    mach : float
        Mach number (-).
    q_psf : float
        Dynamic pressure, psf.
    """
    from .conditions import FlightCondition

    return FlightCondition(mach, q_psf)


def siso(plant: control.StateSpace) -> control.StateSpace:
    """The ``delta_cmd -> measurement`` channel, keeping the state names.

    Parameters
    ----------
    plant : control.StateSpace
        Plant whose first input is ``delta_cmd`` (rad) and first output the measurement.
    """
    import control  # lazily: python-control imports matplotlib
    return control.ss(plant.A, np.asarray(plant.B)[:, :1], np.asarray(plant.C)[:1, :],
                      np.asarray(plant.D)[:1, :1], states=list(plant.state_labels),
                      inputs=["delta_cmd"], outputs=[plant.output_labels[0]])


def _key(condition: Any) -> tuple[float, float]:
    return (float(condition.mach), float(condition.q_psf))


@dataclass(frozen=True)
class BuildOptions:
    """What a controller builder needs.

    Attributes
    ----------
    plant_fn : callable
        ``plant_fn(condition, outputs=("accel",), gust=False) -> StateSpace``.
    design_condition : object
        The maximum dynamic pressure design point.
    order : int or None
        Requested order (reduced controller only).
    weights : LqgWeights or None
        LQG weights (default the note's Eq. 8).
    fcl : FuzzySystem, path or None
        Kfuzz system of the fuzzy controller (default the shipped one).
    """

    plant_fn: PlantFn
    design_condition: Any
    order: int | None = None
    weights: LqgWeights | None = None
    fcl: Any = None


def _fixed_law(name: str, ctrl: LinearController, diagnostics: dict[str, Any]) -> ControllerLaw:
    sys = ctrl.system
    return ControllerLaw(name=name, order=ctrl.order, linear_at=lambda _c, _p: sys,
                         controller=ctrl, diagnostics=diagnostics)


def _check_order_fixed(name: str, order: int | None, n: int) -> None:
    if order is not None and order != n:
        raise InputError("order", order, f"{n} for controller {name!r}",
                         "only the reduced controller takes an order")


def _build_open_loop(opt: BuildOptions) -> ControllerLaw:
    _check_order_fixed("open-loop", opt.order, 0)
    return ControllerLaw(name="open-loop", order=0, linear_at=lambda _c, _p: None)


def _max_q_design(opt: BuildOptions) -> LinearController:
    plant = siso(opt.plant_fn(opt.design_condition))
    return design_lqg(plant, opt.weights, name="lqg",
                      design_point=_key(opt.design_condition)).controller


def _build_lqg(opt: BuildOptions) -> ControllerLaw:
    ctrl = _max_q_design(opt)
    _check_order_fixed("lqg", opt.order, ctrl.order)
    return _fixed_law("lqg", ctrl, dict(ctrl.diagnostics))


def _build_lqg_scheduled(opt: BuildOptions) -> ControllerLaw:
    n = int(opt.plant_fn(opt.design_condition).nstates)
    _check_order_fixed("lqg-scheduled", opt.order, n)
    weights = opt.weights

    def at(cond: Any, plant: control.StateSpace) -> control.StateSpace:
        return design_lqg(plant, weights, name="lqg-scheduled",
                          design_point=_key(cond)).controller.system

    return ControllerLaw(name="lqg-scheduled", order=n, linear_at=at)


REDUCED_DEFAULT_ORDER: int = 6
"""The note's reduced controller order."""


def _build_reduced(opt: BuildOptions) -> ControllerLaw:
    full = _max_q_design(opt)
    order = REDUCED_DEFAULT_ORDER if opt.order is None else opt.order
    red = balanced_reduction(full, order, name="reduced")
    return _fixed_law("reduced", red.controller, dict(red.controller.diagnostics))


def _build_fuzzy(opt: BuildOptions) -> ControllerLaw:
    # Imported lazily: the fuzzy controller needs the Mamdani engine (gncbench.fuzzy).
    from .controllers.fuzzy_evaluate import build_fuzzy_law

    return build_fuzzy_law(opt)


CONTROLLER_BUILDERS: Mapping[str, Callable[[BuildOptions], ControllerLaw]] = MappingProxyType({
    "open-loop": _build_open_loop,
    "lqg": _build_lqg,
    "lqg-scheduled": _build_lqg_scheduled,
    "reduced": _build_reduced,
    "fuzzy": _build_fuzzy,
})
"""Controller name -> builder. The CLI's ``--controller`` choices are these keys."""

CONTROLLER_NAMES: tuple[str, ...] = tuple(CONTROLLER_BUILDERS)


def build_controller(
    name: str,
    *,
    order: int | None = None,
    plant_fn: PlantFn | None = None,
    design_condition: Any = None,
    weights: LqgWeights | None = None,
    fcl: Any = None,
) -> ControllerLaw:
    """Build a controller law by name.

    Parameters
    ----------
    name : str
        One of :data:`CONTROLLER_NAMES`.
    order : int, optional
        Order of the reduced controller (default 6); for the others, must equal their order.
    plant_fn : callable, optional
        Plant factory (default :func:`gncbench.flutter.plant.plant`).
    design_condition : object, optional
        Design point of the fixed controllers (default Mach 0.77, 225 psf).
    weights : LqgWeights, optional
        LQG weights (default the note's Eq. 8).
    fcl : FuzzySystem or path, optional
        Controller ``"fuzzy"`` only: your own Kfuzz system (a parsed system or an FCL file)
        in place of the shipped one, checked against Eq. (9) by
        :func:`gncbench.flutter.controllers.fuzzy_tuning.kfuzz_system`.

    Returns
    -------
    ControllerLaw

    Raises
    ------
    InputError
        Unknown ``name``, ``order`` out of range, bad weights, ``fcl`` with another controller
        than ``"fuzzy"``, or an ``fcl`` that does not fit Eq. (9).
    """
    if name not in CONTROLLER_BUILDERS:
        raise InputError("controller", name, "one of " + ", ".join(CONTROLLER_NAMES))
    if fcl is not None and name != "fuzzy":
        raise InputError("fcl", str(fcl), "only with controller 'fuzzy'")
    if order is not None:
        order = check_int("order", order, 1 if name != "open-loop" else 0)
    pf = default_plant_fn() if plant_fn is None else plant_fn
    if design_condition is None:
        from .conditions import DESIGN_POINTS

        dc = DESIGN_POINTS.max_q_point
    else:
        dc = design_condition
    return CONTROLLER_BUILDERS[name](BuildOptions(pf, dc, order, weights, fcl))


# --------------------------------------------------------------------------- margins


_MODAL_RTOL = 1e-6
"""Accepted relative error of the modal frequency response on the search grid (the crossings
and the disk-margin peak are then refined with direct solves)."""


def _freqresp_direct(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: float,
                     w: np.ndarray) -> np.ndarray:
    n = a.shape[0]
    m = 1j * w[:, None, None] * np.eye(n)[None] - a[None]
    x = np.linalg.solve(m, np.broadcast_to(b[None], (w.size, n, 1)))
    return (c[None] @ x)[:, 0, 0] + d


def _freqresp(sys: control.StateSpace, w: np.ndarray) -> np.ndarray:
    """SISO frequency response at ``w`` (rad/s).

    On grids, the modal form ``sum_i r_i / (jw - lambda_i) + D`` is used (O(n) per
    frequency); it is checked against direct solves at a few frequencies and replaced by
    direct solves when the eigenvector matrix is too ill-conditioned for it.
    """
    a, b, c, d = (np.asarray(m, float) for m in (sys.A, sys.B, sys.C, sys.D))
    n = a.shape[0]
    if n == 0:
        return np.full(w.shape, d[0, 0], dtype=complex)
    if w.size <= 16:
        return _freqresp_direct(a, b, c, d[0, 0], w)
    lam, v = np.linalg.eig(a)
    try:
        resid = (c @ v)[0] * np.linalg.solve(v, b)[:, 0]
    except np.linalg.LinAlgError:
        return _freqresp_direct(a, b, c, d[0, 0], w)
    g = (resid[None, :] / (1j * w[:, None] - lam[None, :])).sum(axis=1) + d[0, 0]
    probe = np.linspace(0, w.size - 1, 7).astype(int)
    ref = _freqresp_direct(a, b, c, d[0, 0], w[probe])
    if np.max(np.abs(g[probe] - ref) / np.maximum(np.abs(ref), 1e-300)) > _MODAL_RTOL:
        return _freqresp_direct(a, b, c, d[0, 0], w)
    return g


def _refine(f: Callable[[float], float], w: np.ndarray, vals: np.ndarray) -> list[float]:
    roots = []
    for i in np.nonzero(np.sign(vals[:-1]) * np.sign(vals[1:]) < 0)[0]:
        lo, hi = math.log(w[i]), math.log(w[i + 1])
        r = scipy.optimize.brentq(lambda lw: f(math.exp(lw)), lo, hi, xtol=1e-12)
        roots.append(math.exp(r))
    return roots


def loop_margins(plant: control.StateSpace, controller: control.StateSpace,
                 grid: tuple[float, float, int] = MARGIN_GRID_RAD_S) -> Margins:
    """Gain, phase and disk margins of ``L = -K P`` broken at the plant input.

    Parameters
    ----------
    plant : control.StateSpace
        SISO plant ``delta_cmd -> y``.
    controller : control.StateSpace
        ``u = K(s) y``.
    grid : tuple
        ``(w_min, w_max, n)`` of the logarithmic search grid (rad/s).

    Returns
    -------
    Margins
        Valid when the nominal closed loop is stable (the caller checks).

    Examples
    --------
    ``P = 1/(s + 1)`` with ``u = -2 y``: ``L = 2/(s + 1)``, crossover at ``sqrt(3)`` rad/s
    with 120 deg of phase margin, no destabilising gain.

    >>> import numpy as np, control
    >>> p = control.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]])
    >>> k = control.ss(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), [[-2.0]])
    >>> m = loop_margins(p, k)
    >>> round(m.phase_margin_deg, 6), round(m.gain_crossovers_rad_s[0] ** 2, 6)
    (120.0, 3.0)
    >>> m.gain_margin_upper, m.gain_margin_lower
    (inf, 0.0)
    """
    w = np.logspace(math.log10(grid[0]), math.log10(grid[1]), int(grid[2]))
    lw = -_freqresp(controller, w) * _freqresp(plant, w)

    def l_at(x: float) -> complex:
        xs = np.array([x])
        return complex(-_freqresp(controller, xs)[0] * _freqresp(plant, xs)[0])

    # Real-axis crossings with L < 0: the loop gain k = -1/L(jw) puts a closed-loop pole on
    # the imaginary axis; also the zero-frequency end.
    pcs = [x for x in _refine(lambda x: l_at(x).imag, w, lw.imag) if l_at(x).real < 0]
    ks = [-1.0 / l_at(x).real for x in pcs]
    try:
        l0 = l_at(0.0)
    except np.linalg.LinAlgError:  # a pole at s = 0: no finite gain crossing there
        l0 = complex(math.inf)
    if math.isfinite(l0.real) and l0.real < 0:
        ks.append(-1.0 / l0.real)
    upper = min((k for k in ks if k > 1.0), default=math.inf)
    lower = max((k for k in ks if k < 1.0), default=0.0)
    gcs = _refine(lambda x: math.log(abs(l_at(x))), w, np.log(np.abs(lw)))
    pms = [180.0 - abs(math.degrees(np.angle(l_at(x)))) for x in gcs]
    pm = min(pms, default=math.inf)
    # Balanced disk margin: peak of |S - 1/2| = |(1 - L) / (2 (1 + L))|, refined locally.
    ds = np.abs((1 - lw) / (2 * (1 + lw)))
    i = int(np.argmax(ds))
    lo, hi = math.log(w[max(i - 1, 0)]), math.log(w[min(i + 1, w.size - 1)])
    opt = scipy.optimize.minimize_scalar(
        lambda lx: -abs((1 - l_at(math.exp(lx))) / (2 * (1 + l_at(math.exp(lx))))),
        bounds=(lo, hi), method="bounded", options={"xatol": 1e-10})
    peak = max(float(ds[i]), -float(opt.fun))
    w_peak = math.exp(opt.x) if -float(opt.fun) >= ds[i] else float(w[i])
    alpha = 1.0 / peak
    if alpha < 2.0:
        dgm = ((1 - alpha / 2) / (1 + alpha / 2), (1 + alpha / 2) / (1 - alpha / 2))
    else:
        dgm = ((1 - alpha / 2) / (1 + alpha / 2), math.inf)
    return Margins(
        gain_margin_upper=upper, gain_margin_lower=lower, phase_margin_deg=pm,
        disk_margin=alpha, disk_gain_margin=dgm,
        disk_phase_margin_deg=math.degrees(2 * math.atan(alpha / 2)),
        phase_crossovers_rad_s=tuple(pcs), gain_crossovers_rad_s=tuple(gcs),
        disk_peak_rad_s=w_peak,
    )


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
    stable = bool(max_re < 0.0)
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
        From :func:`build_controller`.
    points : iterable, optional
        Flight conditions (default the 24 design points).
    plant_fn : callable, optional
        Plant factory (default :func:`gncbench.flutter.plant.plant`).
    gust : DrydenGust
        Turbulence (default :data:`gncbench.flutter.simulate.DEFAULT_GUST`).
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
            pg = plants.get(_key(cond)) if plants is not None else None
            if pg is None:
                pg = pf(cond, outputs=("accel",), gust=True)
            results.append(evaluate_point(law, cond, pg, gust=gust, margins=margins,
                                          turbulence_sim=turbulence_sim))
    return Evaluation(controller=law.name, order=law.order, points=tuple(results), gust=gust,
                      seconds=time.perf_counter() - t0, diagnostics=dict(law.diagnostics))


# --------------------------------------------------------------------------- boundary


@dataclass(frozen=True)
class BoundaryPoint:
    """Closed-loop stability along the dynamic-pressure axis at one Mach number.

    Attributes
    ----------
    mach : float
    stable_intervals_psf : tuple of (float, float)
        Maximal intervals of q (psf) found stable, ends refined by bisection to ``tol_psf``;
        an interval ending at ``q_max_psf`` may continue above it.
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
    """Where ``law`` keeps the loop stable along q at ``mach`` (scan + bisection).

    The q axis is scanned from ``q_min_psf`` to ``q_max_psf`` in ``step_psf`` steps; every
    change of stability between two scan points is refined by bisection to ``tol_psf``. A law
    designed per point ("lqg-scheduled") is redesigned at every q tried.

    Parameters
    ----------
    law : ControllerLaw
    mach : float
        Mach number.
    plant_fn : callable, optional
        Plant factory.
    condition_fn : callable, optional
        ``condition_fn(mach, q_psf)`` -> flight condition (default
        :class:`gncbench.flutter.conditions.FlightCondition` in air, a = 1100 ft/s).
    q_min_psf, q_max_psf, step_psf, tol_psf : float
        Scan interval, scan step and bisection tolerance (psf).

    Returns
    -------
    BoundaryPoint
    """
    check_positive("step_psf", step_psf)
    check_positive("tol_psf", tol_psf)
    check_positive("q_min_psf", q_min_psf)
    if q_max_psf <= q_min_psf:
        raise InputError("q_max_psf", q_max_psf, f"> q_min_psf = {q_min_psf:g}")
    pf = default_plant_fn() if plant_fn is None else plant_fn
    cf = condition_at if condition_fn is None else condition_fn

    def worst(q: float) -> tuple[float, float]:
        cond = cf(mach, q)
        plant = siso(pf(cond))
        best = (-math.inf, 0.0)
        for k in law.systems_at(cond, plant):
            e = closed_loop(plant, k).eigenvalues
            j = int(np.argmax(e.real))
            best = max(best, (float(e[j].real), abs(float(e[j].imag)) / (2 * math.pi)))
        return best

    n = math.ceil((q_max_psf - q_min_psf) / step_psf) + 1
    qs = np.linspace(q_min_psf, q_max_psf, n)
    stab = [worst(float(q))[0] < 0 for q in qs]

    def bisect(lo: float, hi: float, stable_lo: bool) -> float:
        while hi - lo > tol_psf:
            mid = 0.5 * (lo + hi)
            if (worst(mid)[0] < 0) == stable_lo:
                lo = mid
            else:
                hi = mid
        return lo if stable_lo else hi

    intervals: list[tuple[float, float]] = []
    start = float(qs[0]) if stab[0] else None
    for i in range(1, n):
        if stab[i] and not stab[i - 1]:
            start = bisect(float(qs[i - 1]), float(qs[i]), False)
        elif stab[i - 1] and not stab[i]:
            end = bisect(float(qs[i - 1]), float(qs[i]), True)
            intervals.append((start if start is not None else float(qs[0]), end))
            start = None
    if start is not None:
        intervals.append((start, float(qs[-1])))
    q_fl = None if (not intervals or intervals[-1][1] >= q_max_psf) else intervals[-1][1]
    freq = worst(q_fl + tol_psf)[1] if q_fl is not None else None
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
