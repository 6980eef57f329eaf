"""The uncertainty model of the robustness study: which parameters are uncertain, and how.

Every uncertain parameter has a :class:`ParameterRange` (bounds, kind, unit and the reason for
the range); :class:`UncertaintyModel` collects them, :func:`sample_perturbation` draws one
:class:`Perturbation` (one realisation of every error) from a sample's stream, and
:func:`perturbed_wing` applies it. Every error is a parameter of
:class:`gncbench.flutter.model.wing.Wing`, so the perturbed plant is the plant itself built with a
perturbed wing (:func:`perturbed_plant_matrices`): one plant interface.

The uncertain parameters: structural frequencies (plunge and pitch stiffness), structural
damping, the aerodynamic forces (their overall level, the point of action of the lift, the
control-surface effectiveness, the circulation-delay terms) and the actuator (bandwidth and
damping). Ranges and reasons: :class:`UncertaintyModel`, ``docs/flutter_robustness.md``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from gncbench._validate import check_range
from gncbench.errors import InputError
from gncbench.flutter.model.plant import PlantMatrices, plant_matrices
from gncbench.flutter.model.wing import DEFAULT_WING, Wing

__all__ = [
    "ParameterRange",
    "Perturbation",
    "UncertaintyModel",
    "perturbed_plant_matrices",
    "perturbed_wing",
    "sample_perturbation",
]

Kind = Literal["relative", "absolute"]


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

        Returns
        -------
        float
            The error: a fraction of the nominal value (-) for a relative range, else in the
        range's ``unit``.
        """
        return self.low + (self.high - self.low) * u

    def scaled(self, factor: float) -> ParameterRange:
        """The range with both bounds multiplied by ``factor`` (0 gives the nominal value).

        Parameters
        ----------
        factor : float
            Scale factor of the bounds (-), >= 0.

        Returns
        -------
        ParameterRange
            The range with ``low`` and ``high`` times ``factor`` (kind, unit and reason kept).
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
        :attr:`gncbench.flutter.model.wing.AeroModel.section_factor`).
    aerodynamic_centre : ParameterRange
        Absolute shift of the aerodynamic centre, +-0.02 chord, positive aft.
    flap_effectiveness : ParameterRange
        Relative error of every control-surface aerodynamic load, -20 % to +10 %
        (:attr:`gncbench.flutter.model.wing.AeroModel.flap_effectiveness`).
    lag_amplitude : ParameterRange
        Relative error of the lag terms of the rational approximation, +-15 %
        (:attr:`gncbench.flutter.model.wing.AeroModel.lag_amplitude`).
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
        """Names of the uncertain parameters, in drawing order.

        Returns
        -------
        tuple of str
            The field names.
        """
        return tuple(f.name for f in dataclasses.fields(self))

    def ranges(self) -> dict[str, ParameterRange]:
        """Name -> range, in drawing order.

        Returns
        -------
        dict of str to ParameterRange
            ``{name: range}`` in drawing order.
        """
        return {n: getattr(self, n) for n in self.names()}

    def scaled(self, factor: float) -> UncertaintyModel:
        """Every range multiplied by ``factor`` (0: no uncertainty, the nominal plant).

        Parameters
        ----------
        factor : float
            Scale factor of every range (-), >= 0.

        Returns
        -------
        UncertaintyModel
            The model with every range scaled by ``factor``.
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
        """Name -> error.

        Returns
        -------
        dict of str to float
            ``{parameter name: error}`` in field order (relative errors as fractions, absolute
            ones in their range's unit).
        """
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
