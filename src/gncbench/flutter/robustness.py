"""Monte Carlo robustness of the flutter-suppression controllers to parameter errors.

The controllers are designed **once, on the nominal plant** (as a real controller would be:
the tunnel model's true parameters are unknown to the designer) and evaluated on the
*perturbed* full-order plant at each design point. One Monte Carlo sample is one realisation
of every uncertain parameter (:class:`Perturbation`, drawn from :class:`UncertaintyModel`);
the same realisation is applied at all the design points and to every controller (common
random numbers: the controllers are compared on the same wings). The result is the probability
of closed-loop stability per controller per design point, with its Wilson score interval, and
the worst cases (the largest closed-loop real eigenvalue, with the draw that gave it).

Stability criterion. A linear controller: every eigenvalue of the closed loop of perturbed
plant and nominal controller has a negative real part (as in
:func:`gncbench.flutter.evaluate.evaluate_point`). The fuzzy gain-scheduled controller: every
one of its frozen-gain linear controllers (``ControllerLaw.frozen_at``, a grid over the whole
``Kfuzz`` output range) gives a stable closed loop, i.e. the largest real part over all of
them is negative. Frozen-gain stability is *necessary* for the nonlinear loop to be stable
near every operating gain, not sufficient (a slowly varying gain between stable frozen
systems can still destabilise); the study does not run the nonlinear simulation per sample.

Uncertainties (ranges and reasons: :class:`UncertaintyModel`, ``docs/flutter_robustness.md``):
structural frequencies (plunge and pitch stiffness), structural damping, the aerodynamic
forces (their overall level, the point of action of the lift, the control-surface
effectiveness, the circulation-delay terms) and the actuator (bandwidth and damping). Every one
is a parameter of :class:`gncbench.flutter.wing.Wing`, so the perturbed plant is the plant
itself built with a perturbed wing (:func:`perturbed_wing`): one plant interface.

Optionally (:class:`FlutterDataFilter`) the draws are conditioned on the measured open-loop
flutter pressures: a draw is kept only if the perturbed model still reproduces them within a
tolerance (rejection sampling from the same per-sample stream).

Built on :func:`gncbench.sweep.run_sweep`: serial, local processes or a Dask cluster, with the
same numbers bit for bit for the same seed, a resumable results file, and one case per sample.
Hand-written rather than a generic uncertainty-quantification package (e.g. chaospy,
OpenTURNS): what is needed is a handful of uniform draws per sample from the sweep engine's
per-case stream, which those packages would not make reproducible across backends.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import partial
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from .._io import dumps_json, to_jsonable
from .._validate import check_int, check_range
from ..errors import ConvergenceError, InputError
from ..sweep import MAX_CASES, run_sweep, wilson_interval
from ..units import FT, PSF
from .conditions import DESIGN_POINTS, FlightCondition
from .plant import PlantMatrices, plant_matrices
from .wing import DEFAULT_WING, Wing

__all__ = [
    "DEFAULT_CONTROLLERS",
    "DEFAULT_N_WORST",
    "MAX_SAMPLES",
    "NOTE_CONTROLLERS",
    "STABILITY_CRITERION",
    "STUDY_VERSION",
    "ControllerSystems",
    "FlutterDataFilter",
    "ParameterRange",
    "Perturbation",
    "PointEstimate",
    "RobustnessResult",
    "RobustnessSetup",
    "UncertaintyModel",
    "WorstCase",
    "available_controllers",
    "evaluate_perturbation",
    "evaluate_sample",
    "matches_flutter_data",
    "perturbed_plant_matrices",
    "perturbed_wing",
    "prepare_study",
    "run_robustness",
    "sample_perturbation",
    "summarise",
]

STUDY_VERSION: str = "3"
"""Version of the case function's computation; part of the results-file fingerprint, so a
results file of an older computation is never resumed by a newer one."""

MAX_SAMPLES: int = MAX_CASES
"""Largest number of samples of one study (the sweep engine's limit)."""

NOTE_CONTROLLERS: tuple[str, ...] = ("lqg", "reduced", "fuzzy")
"""The three controllers of the note: full-order LQG designed at max q, the sixth-order
controller reduced from it, and the fuzzy gain-scheduled controller."""

DEFAULT_N_WORST: int = 5
"""Worst cases reported per controller."""

STABILITY_CRITERION: str = (
    "linear controllers: every closed-loop eigenvalue of perturbed plant and nominal "
    "controller has Re < 0; fuzzy: the same for every frozen-gain controller over its Kfuzz "
    "range (necessary, not sufficient, for the nonlinear loop)"
)
"""The stability verdict of one controller at one point for one sample."""

Kind = Literal["relative", "absolute"]


# --------------------------------------------------------------------------- uncertainty


@dataclass(frozen=True)
class ParameterRange:
    """The range of one parameter error, drawn uniformly.

    Attributes
    ----------
    low, high : float
        Bounds of the error, ``low <= high``; a relative error is a fraction of the nominal
        value (the perturbed value is ``nominal * (1 + e)``), an absolute one is added to it.
    kind : {"relative", "absolute"}
    unit : str
        Unit of an absolute error ("-" for a relative one).
    reason : str
        Why this range.
    """

    low: float
    high: float
    kind: Kind
    unit: str
    reason: str

    def __post_init__(self) -> None:
        lo = check_range("low", self.low)
        check_range("high", self.high, lo, reason="high must be >= low")
        if self.kind not in ("relative", "absolute"):
            raise InputError("kind", self.kind, "'relative' or 'absolute'")
        if self.kind == "relative" and self.low <= -1.0:
            raise InputError("low", self.low, "> -1 for a relative error",
                             "a parameter would change sign")

    def value(self, u: float) -> float:
        """The error at the uniform variate ``u`` in [0, 1): ``low + (high - low) u``.

        Parameters
        ----------
        u : float
            Uniform variate (-), in [0, 1).
        """
        return self.low + (self.high - self.low) * u

    def scaled(self, factor: float) -> ParameterRange:
        """The range with both bounds multiplied by ``factor`` (0 gives the nominal value).

        Parameters
        ----------
        factor : float
            Scale factor of the bounds (-), >= 0.
        """
        f = check_range("factor", factor, 0.0)
        return dataclasses.replace(self, low=self.low * f, high=self.high * f)


# The stated ranges (fields of UncertaintyModel), each with its reason.
_PLUNGE_FREQUENCY = ParameterRange(
    -0.02, 0.02, "relative", "-",
    "the measured wind-off frequencies differ from those of the published masses and "
    "stiffnesses by 0.4 % (plunge) and 1.2 % (pitch); +-2 % covers both with margin "
    "(rounding of the published data, unmodelled mount stiffness)")

_PITCH_FREQUENCY = ParameterRange(
    -0.02, 0.02, "relative", "-",
    "as plunge_frequency: 1.2 % between the measured and the published-data pitch "
    "frequency")

_DAMPING_PLUNGE = ParameterRange(
    -0.0005, 0.0005, "absolute", "fraction of critical",
    "not published; 'small' (lightly damped flexure mount): 0.001-0.002 of critical around "
    "the assumed 0.0015, the span of the plant's own sensitivity study")

_DAMPING_PITCH = ParameterRange(
    -0.0005, 0.0005, "absolute", "fraction of critical", "as damping_plunge")

_LIFT_CURVE_SLOPE = ParameterRange(
    -0.08, 0.08, "relative", "-",
    "the calibrated section factor (thin lifting surface to NACA 0012 section) is 1.066, and "
    "its leave-one-out values and the section-slope measurements on NACA 0012 spread by a "
    "few per cent to about 8 %")

_AERODYNAMIC_CENTRE = ParameterRange(
    -0.02, 0.02, "absolute", "fraction of chord (positive aft)",
    "the doublet-lattice centre moves by 0.016 c over Mach 0-0.82; thickness and viscous "
    "effects move the section centre by about 0.01 c")

_FLAP_EFFECTIVENESS = ParameterRange(
    -0.20, 0.10, "relative", "-",
    "lifting-surface theory overestimates the loads of a real trailing-edge flap (gap, "
    "boundary layer) by 10-25 %, and the flap geometry is only 'about 25 % chord, 30 % "
    "span' in the literature; skewed toward less effectiveness")

_LAG_AMPLITUDE = ParameterRange(
    -0.15, 0.15, "relative", "-",
    "the circulation-delay terms of the rational approximation carry the unsteady part of "
    "the doublet-lattice forces; lifting-surface theory against oscillating-wing "
    "measurements differs by 10-20 % in the out-of-phase forces")

_ACTUATOR_FREQUENCY = ParameterRange(
    -0.20, 0.20, "relative", "-",
    "the 25 Hz actuator is assumed (the identified BACT actuator models are not "
    "available); a servo's small-amplitude bandwidth varies with load and amplitude")

_ACTUATOR_DAMPING = ParameterRange(
    -0.15, 0.15, "absolute", "-",
    "assumed 0.7 (well-damped servo); 0.55 to 0.85 covers typical electro-hydraulic "
    "servos")


@dataclass(frozen=True)
class UncertaintyModel:
    """Every uncertain parameter of the robustness study, with its range and reason.

    Each field is a :class:`ParameterRange`; each sample draws every error independently and
    uniformly in its range, in the order of the fields (one ``rng.random(n)`` call).

    Attributes
    ----------
    plunge_frequency : ParameterRange
        Relative error of the wind-off plunge frequency, +-2 %, applied to the plunge
        stiffness as ``K_h (1 + e)**2``.
    pitch_frequency : ParameterRange
        Relative error of the wind-off pitch frequency, +-2 %, applied to the pitch stiffness.
    damping_plunge, damping_pitch : ParameterRange
        Absolute error of the structural damping ratios, +-0.0005 (the ratio spans 0.001 to
        0.002 of critical around the assumed 0.0015).
    lift_curve_slope : ParameterRange
        Relative error of every aerodynamic force, +-8 % (on the section factor,
        :attr:`gncbench.flutter.wing.AeroModel.section_factor`).
    aerodynamic_centre : ParameterRange
        Absolute shift of the aerodynamic centre, +-0.02 chord, positive aft.
    flap_effectiveness : ParameterRange
        Relative error of every control-surface aerodynamic load, -20 % to +10 %
        (:attr:`gncbench.flutter.wing.AeroModel.flap_effectiveness`).
    lag_amplitude : ParameterRange
        Relative error of the lag terms of the rational approximation, +-15 %
        (:attr:`gncbench.flutter.wing.AeroModel.lag_amplitude`).
    actuator_frequency : ParameterRange
        Relative error of the actuator natural frequency, +-20 %.
    actuator_damping : ParameterRange
        Absolute error of the actuator damping ratio, +-0.15.
    """

    plunge_frequency: ParameterRange = _PLUNGE_FREQUENCY
    pitch_frequency: ParameterRange = _PITCH_FREQUENCY
    damping_plunge: ParameterRange = _DAMPING_PLUNGE
    damping_pitch: ParameterRange = _DAMPING_PITCH
    lift_curve_slope: ParameterRange = _LIFT_CURVE_SLOPE
    aerodynamic_centre: ParameterRange = _AERODYNAMIC_CENTRE
    flap_effectiveness: ParameterRange = _FLAP_EFFECTIVENESS
    lag_amplitude: ParameterRange = _LAG_AMPLITUDE
    actuator_frequency: ParameterRange = _ACTUATOR_FREQUENCY
    actuator_damping: ParameterRange = _ACTUATOR_DAMPING

    def names(self) -> tuple[str, ...]:
        """Names of the uncertain parameters, in drawing order."""
        return tuple(f.name for f in dataclasses.fields(self))

    def ranges(self) -> dict[str, ParameterRange]:
        """Name -> range, in drawing order."""
        return {n: getattr(self, n) for n in self.names()}

    def scaled(self, factor: float) -> UncertaintyModel:
        """Every range multiplied by ``factor`` (0: no uncertainty, the nominal plant).

        Parameters
        ----------
        factor : float
            Scale factor of every range (-), >= 0.
        """
        return UncertaintyModel(**{n: r.scaled(factor) for n, r in self.ranges().items()})


@dataclass(frozen=True)
class Perturbation:
    """One realisation of the parameter errors (the fields of :class:`UncertaintyModel`).

    Relative errors are fractions of the nominal value; absolute ones are in the unit of the
    range. All zero: the nominal plant.
    """

    plunge_frequency: float = 0.0
    pitch_frequency: float = 0.0
    damping_plunge: float = 0.0
    damping_pitch: float = 0.0
    lift_curve_slope: float = 0.0
    aerodynamic_centre: float = 0.0
    flap_effectiveness: float = 0.0
    lag_amplitude: float = 0.0
    actuator_frequency: float = 0.0
    actuator_damping: float = 0.0

    def as_dict(self) -> dict[str, float]:
        """Name -> error."""
        return {f.name: float(getattr(self, f.name)) for f in dataclasses.fields(self)}


def sample_perturbation(model: UncertaintyModel, rng: np.random.Generator) -> Perturbation:
    """Draw one :class:`Perturbation`: every error uniform in its range, independent.

    Always draws one uniform variate per parameter (``rng.random(n)``), whatever the widths,
    so that a sample's stream maps to the same variates for every model.

    Parameters
    ----------
    model : UncertaintyModel
    rng : numpy.random.Generator
        The case's stream.

    Returns
    -------
    Perturbation
    """
    u = rng.random(len(model.names()))
    return Perturbation(**{n: r.value(float(ui))
                           for (n, r), ui in zip(model.ranges().items(), u, strict=True)})


def perturbed_wing(p: Perturbation, wing: Wing = DEFAULT_WING) -> Wing:
    """The wing with every error of ``p`` applied (the plant interface of the study).

    Parameters
    ----------
    p : Perturbation
        The errors.
    wing : Wing
        Nominal parameter set.

    Returns
    -------
    Wing
        Stiffnesses ``K (1 + e)**2`` and measured wind-off frequencies ``f (1 + e)``
        (frequency errors, whichever ``stiffness_source``), damping ratios and actuator damping
        plus their absolute errors, section factor, flap effectiveness, lag amplitude and
        actuator frequency times ``1 + e``, centre shift plus its error. An error of exactly 0
        leaves the field bit for bit unchanged.
    """
    d, s, a = wing.data, wing.assumptions, wing.aero
    data = dataclasses.replace(
        d, stiffness_plunge=d.stiffness_plunge * (1.0 + p.plunge_frequency) ** 2,
        stiffness_pitch=d.stiffness_pitch * (1.0 + p.pitch_frequency) ** 2,
        freq_plunge_measured_hz=d.freq_plunge_measured_hz * (1.0 + p.plunge_frequency),
        freq_pitch_measured_hz=d.freq_pitch_measured_hz * (1.0 + p.pitch_frequency))
    assumptions = dataclasses.replace(
        s, damping_ratio_plunge=s.damping_ratio_plunge + p.damping_plunge,
        damping_ratio_pitch=s.damping_ratio_pitch + p.damping_pitch,
        actuator_natural_frequency_hz=s.actuator_natural_frequency_hz
        * (1.0 + p.actuator_frequency),
        actuator_damping_ratio=s.actuator_damping_ratio + p.actuator_damping)
    aero = dataclasses.replace(
        a, section_factor=a.section_factor * (1.0 + p.lift_curve_slope),
        flap_effectiveness=a.flap_effectiveness * (1.0 + p.flap_effectiveness),
        centre_shift=a.centre_shift + p.aerodynamic_centre,
        lag_amplitude=a.lag_amplitude * (1.0 + p.lag_amplitude))
    return Wing(data=data, assumptions=assumptions, aero=aero)


def perturbed_plant_matrices(mach: float, q_pa: Any, speed_of_sound: float, p: Perturbation,
                             wing: Wing = DEFAULT_WING) -> PlantMatrices:
    """The perturbed full-order plant (all outputs) at one Mach number and one or more q.

    Parameters
    ----------
    mach : float
        Mach number (-).
    q_pa : float or array_like
        Dynamic pressure(s), Pa.
    speed_of_sound : float
        Speed of sound, m/s.
    p : Perturbation
        The errors.
    wing : Wing
        Nominal parameter set.

    Returns
    -------
    PlantMatrices
    """
    return plant_matrices(mach, q_pa, speed_of_sound, perturbed_wing(p, wing))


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


def _measured_points() -> tuple[tuple[float, float, float], ...]:
    from .calibration import load_flutter_data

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
    pts = _measured_points() if measured is None else measured
    for mach, a_ftps, q_psf in pts:
        q = np.array([1.0 - tolerance, 1.0 + tolerance]) * q_psf * PSF
        pm = perturbed_plant_matrices(mach, q, a_ftps * FT, p, wing)
        lo, hi = np.linalg.eigvals(pm.A).real.max(axis=-1)
        if not (lo < 0.0 <= hi):
            return False
    return True


# --------------------------------------------------------------------------- controllers


@dataclass(frozen=True)
class ControllerSystems:
    """The nominal controller(s) of one law at every study point, as stacked matrices.

    Attributes
    ----------
    name : str
        Controller name (a key of ``registry.CONTROLLER_BUILDERS``).
    order : int
        Controller states.
    systems : tuple
        Per point: ``None`` (open loop) or ``(A, B, C, D)`` stacks of shapes ``(k, n, n)``,
        ``(k, n, 1)``, ``(k, 1, n)``, ``(k, 1, 1)`` over the ``k`` systems that decide
        stability (1 for a linear law, the frozen-gain grid for the fuzzy law).
    frozen : bool
        The law is judged on frozen-gain systems.
    """

    name: str
    order: int
    systems: tuple[tuple[NDArray[np.float64], ...] | None, ...]
    frozen: bool


@dataclass(frozen=True)
class RobustnessSetup:
    """Everything a sample needs: the uncertainty, the points, the nominal controllers.

    Attributes
    ----------
    model : UncertaintyModel
    points : tuple of FlightCondition
    controllers : tuple of ControllerSystems
    wing : Wing
        Nominal parameter set (the one the controllers were designed on).
    data_filter : FlutterDataFilter or None
        Condition the draws on the measured flutter data (None: unconditioned).
    measured : tuple of (mach, speed_of_sound_ftps, q_psf)
        The measured flutter points the filter uses (empty without a filter; with a filter,
        an empty tuple means the packaged measured points).
    digest : str
        SHA-256 of the JSON form of all the above and :data:`STUDY_VERSION`; names the case
        function in the results file. Computed, never passed: a setup changed with
        :func:`dataclasses.replace` gets its own digest, so a results file of the old study
        is refused rather than resumed.
    """

    model: UncertaintyModel
    points: tuple[FlightCondition, ...]
    controllers: tuple[ControllerSystems, ...]
    wing: Wing
    data_filter: FlutterDataFilter | None = None
    measured: tuple[tuple[float, float, float], ...] = ()
    digest: str = field(init=False, default="")

    def __post_init__(self) -> None:
        if self.data_filter is not None and not self.measured:
            object.__setattr__(self, "measured", _measured_points())
        object.__setattr__(self, "digest", "")
        object.__setattr__(self, "digest", _digest([STUDY_VERSION, to_jsonable(self)]))

    @property
    def controller_names(self) -> tuple[str, ...]:
        """Names of the controllers, in study order."""
        return tuple(c.name for c in self.controllers)


def available_controllers() -> tuple[str, ...]:
    """Controllers the study can evaluate (the registered ones of ``registry``)."""
    from .registry import CONTROLLER_NAMES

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


def _digest(obj: Any) -> str:
    return hashlib.sha256(dumps_json(obj, indent=None).encode("utf-8")).hexdigest()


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
    from .law import siso  # python-control, imported lazily
    from .plant import plant
    from .registry import build_controller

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
        sets.append(ControllerSystems(name=n, order=int(law.order), systems=stacks,
                                      frozen=law.frozen_at is not None))
    return RobustnessSetup(model=mdl, points=pts, controllers=tuple(sets), wing=wing,
                           data_filter=data_filter)


# --------------------------------------------------------------------------- one sample


def _closed_loop_max_real(ap: NDArray[np.float64], bu: NDArray[np.float64],
                          cy: NDArray[np.float64], dyu: float,
                          k: tuple[NDArray[np.float64], ...] | None) -> float:
    """Largest real part over the closed loops of one plant with k stacked controllers.

    The interconnection of :func:`gncbench.flutter.simulate.closed_loop` (``u = K(s) y`` with
    the algebraic loop through the accelerometer's feed-through), batched over the stack.
    """
    if k is None:
        return float(np.linalg.eigvals(ap).real.max())
    ak, bk, ck, dk = k
    loop = 1.0 - dk * dyu  # (k,1,1)
    if np.any(np.abs(loop) < 1e-12):
        raise InputError("controller", "an ill-posed loop", "1 - Dk Dp != 0")
    m_inv = 1.0 / loop
    u_x = m_inv * dk * cy[None]  # (k,1,n)
    u_k = m_inv * ck  # (k,1,nk)
    y_x = cy[None] + dyu * u_x
    y_k = dyu * u_k
    n, nk, ns = ap.shape[0], ak.shape[1], ak.shape[0]
    a = np.empty((ns, n + nk, n + nk))
    a[:, :n, :n] = ap[None] + bu[None] @ u_x
    a[:, :n, n:] = bu[None] @ u_k
    a[:, n:, :n] = bk @ y_x
    a[:, n:, n:] = ak + bk @ y_k
    return float(np.linalg.eigvals(a).real.max())


def evaluate_perturbation(setup: RobustnessSetup, p: Perturbation) -> dict[str, list[float]]:
    """Largest closed-loop real eigenvalue (1/s) per controller at every point, for ``p``.

    Parameters
    ----------
    setup : RobustnessSetup
    p : Perturbation

    Returns
    -------
    dict
        Controller name -> list over ``setup.points`` of the largest real part of the
        closed-loop eigenvalues (for a frozen-gain law: the largest over its systems); the
        loop is stable when it is negative.
    """
    out = {c.name: [math.nan] * len(setup.points) for c in setup.controllers}
    groups: dict[tuple[float, float], list[int]] = {}
    for i, pt in enumerate(setup.points):
        groups.setdefault((pt.mach, pt.speed_of_sound), []).append(i)
    for (mach, a_sound), idx in groups.items():
        q = np.array([setup.points[i].q_pa for i in idx])
        pm = perturbed_plant_matrices(mach, q, a_sound, p, setup.wing)
        for j, i in enumerate(idx):
            ap, bu, cy, dyu = pm.A[j], pm.B[j][:, :1], pm.C[j][:1, :], float(pm.D[j][0, 0])
            for c in setup.controllers:
                out[c.name][i] = _closed_loop_max_real(ap, bu, cy, dyu, c.systems[i])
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


# --------------------------------------------------------------------------- results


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
        Controller orders and frozen-system counts, setup digest.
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
    from scipy.stats import spearmanr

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
    """
    ok = [(o.index, o.value) for o in outcomes if o.ok]
    failures = tuple(f"sample {o.index}: {o.error}" for o in outcomes if not o.ok)
    n = len(ok)
    est: dict[str, tuple[PointEstimate, ...]] = {}
    worst: dict[str, tuple[WorstCase, ...]] = {}
    worst_ns: dict[str, tuple[WorstCase, ...]] = {}
    sens: dict[str, dict[str, float]] = {}
    for c in setup.controller_names:
        mat = np.array([v["max_real_eig"][c] for _, v in ok], dtype=float).reshape(
            n, len(setup.points))
        stable = mat < 0.0
        row = []
        for j, pt in enumerate(setup.points):
            k = int(stable[:, j].sum())
            w = wilson_interval(k, n, confidence) if n else None
            row.append(PointEstimate(
                mach=pt.mach, q_psf=pt.q_psf, n=n, n_stable=k,
                p_stable=w.p if w else math.nan, ci_low=w.low if w else math.nan,
                ci_high=w.high if w else math.nan,
                nominal_stable=bool(nominal[c][j] < 0.0),
                nominal_max_real_eig=float(nominal[c][j])))
        est[c] = tuple(row)
        nominal_ok = np.array([x < 0.0 for x in nominal[c]])
        sens[c] = _sensitivity(ok, (~stable & nominal_ok[None, :]).sum(axis=1),
                               setup.model.names())
        worst[c] = _worst(ok, c, nominal[c], [True] * len(setup.points), setup.points, n_worst)
        worst_ns[c] = _worst(ok, c, nominal[c], [x < 0.0 for x in nominal[c]], setup.points,
                             n_worst)
    draws = [int(v.get("draws", 1)) for _, v in ok]
    diag = {"setup_digest": setup.digest,
            "data_filter": None if setup.data_filter is None else to_jsonable(setup.data_filter),
            "draws_per_sample": (sum(draws) / len(draws)) if draws else math.nan,
            "acceptance": (len(draws) / sum(draws)) if draws else math.nan,
            "orders": {c.name: c.order for c in setup.controllers},
            "systems_per_point": {c.name: (0 if c.systems[0] is None
                                           else int(c.systems[0][0].shape[0]))
                                  for c in setup.controllers}}
    return RobustnessResult(
        samples=samples, seed=seed, controllers=setup.controller_names,
        points=tuple((p.mach, p.q_psf) for p in setup.points), estimates=est, worst=worst,
        worst_nominally_stable=worst_ns, sensitivity=sens, model=setup.model,
        criterion=STABILITY_CRITERION,
        confidence=confidence, n_failed=len(failures), failures=failures,
        sweep=dict(sweep or {}), seconds=dict(seconds or {}), diagnostics=diag)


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

    Examples
    --------
    >>> res = run_robustness(4, seed=1, controllers=["open-loop"], scheduler="serial",
    ...                      progress=False)
    >>> [e.p_stable for e in res.estimates["open-loop"][:2]]    # Mach 0.5, 100 and 125 psf
    [1.0, 1.0]
    """
    n = check_int("samples", samples, 1, MAX_SAMPLES)
    k = check_int("n_worst", n_worst, 0, 100)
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
    res = run_sweep(partial(evaluate_sample, st), n, seed=seed,
                    name=f"gncbench.flutter.robustness.evaluate_sample/v{STUDY_VERSION}:"
                    f"{st.digest[:20]}", **sweep_kwargs)
    t2 = time.perf_counter()
    out = summarise(st, res.outcomes, nominal=nominal, samples=n, seed=res.seed, n_worst=k,
                    sweep=res.summary(), seconds={})
    t3 = time.perf_counter()
    return dataclasses.replace(out, seconds={"setup": t1 - t0, "sweep": t2 - t1,
                                             "reduce": t3 - t2, "total": t3 - t0})
