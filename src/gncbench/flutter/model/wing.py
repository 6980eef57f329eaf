"""The benchmark wing on the Pitch and Plunge Apparatus: published data and named assumptions.

Two frozen parameter sets, kept apart on purpose:

* :class:`PublishedWingData` holds only numbers published for the NACA 0012 rectangular wing on
  the PAPA mount (Bennett, DTIC ADP010713; Rivera et al., NASA TM-104211), stored in SI with the
  published value and unit in the comment of each field.
* :class:`WingAssumptions` holds every number that is *not* published for this configuration
  and had to be assumed (static unbalance, structural damping, control-surface geometry,
  actuator, accelerometer), each field with the reason for its value.

:class:`Wing` bundles both with the aerodynamic-correction settings
(:class:`gncbench.flutter.model.aerodynamics.AeroModel`). :data:`DEFAULT_WING` is the model used
everywhere unless a caller passes another one (``dataclasses.replace`` makes variants).

Structure. The published masses and stiffnesses give uncoupled wind-off frequencies of
3.348 Hz (plunge) and 5.138 Hz (pitch); the measured ones are 3.36 Hz and 5.20 Hz, both *higher*.
A static unbalance couples the two modes and always spreads them apart (the plunge frequency
goes down, the pitch frequency up), so it cannot explain two measured frequencies that are both
above the uncoupled ones. The model takes the static unbalance as zero (as the flutter spec
recommends) and, by default (``WingAssumptions.stiffness_source = "published"``), uses the
published masses and stiffnesses as given: they are the structural inputs of the published
test case, and the model treats every measured dynamic quantity (the wind-off frequencies, the
flutter frequencies) as a check, not an input. ``"measured-frequencies"`` takes the stiffnesses
from the measured frequencies and the published masses instead, ``K = m (2 pi f)**2``
(+0.7 % plunge, +2.4 % pitch stiffness); the flutter pressure then rises by 3.5-3.6 %
(``docs/flutter_plant.md``; tested).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from gncbench._validate import check_choice, check_finite, check_int, check_positive, check_range
from gncbench.errors import InputError
from gncbench.flutter.model.dlm import PlanformGeometry
from gncbench.units import FT, INCH, LBF, SLUG, SLUG_FT2

__all__ = [
    "DEFAULT_AERO",
    "DEFAULT_ASSUMPTIONS",
    "DEFAULT_WING",
    "PUBLISHED",
    "SECTION_FACTOR",
    "STIFFNESS_SOURCES",
    "AeroModel",
    "PublishedWingData",
    "Wing",
    "WingAssumptions",
]


@dataclass(frozen=True)
class PublishedWingData:
    """Published data of the NACA 0012 rectangular wing on the PAPA mount (SI).

    Sources: R. M. Bennett, "Test cases for flutter of the Benchmark Models rectangular wings on
    the Pitch and Plunge Apparatus", DTIC ADP010713; J. A. Rivera Jr. et al., NASA TM-104211
    (1992); the flutter spec of this package.

    Attributes
    ----------
    chord : float
        Chord, m (published 16 in).
    span : float
        Span of the wall-mounted semispan wing, m (published 32 in).
    pitch_axis_fraction : float
        Pitch-axis position as a fraction of chord from the leading edge (published: mid-chord).
    mass : float
        Plunging mass including the moving parts of the mount, kg (published 6.01 slug).
    inertia_pitch : float
        Pitch inertia about the pitch axis, kg m^2 (published 2.78 slug ft^2).
    stiffness_plunge : float
        Plunge spring stiffness, N/m (published 2659 lbf/ft).
    stiffness_pitch : float
        Pitch spring stiffness, N m/rad (published 2897 ft lbf/rad).
    freq_plunge_measured_hz : float
        Measured wind-off plunge frequency, Hz (published 3.36 Hz).
    freq_pitch_measured_hz : float
        Measured wind-off pitch frequency, Hz (published 5.20 Hz).

    Notes
    -----
    The section's thickness (12 % of the chord, NACA 0012) is not a field: the doublet-lattice
    forces are those of a thin lifting surface, and thickness (with viscosity) enters the model
    only through the one factor fitted on the flutter data,
    :attr:`AeroModel.section_factor`, as the flutter spec allows ("at most one physically
    interpretable factor"). A thickness field would drive no correction.
    """

    chord: float = 16.0 * INCH
    span: float = 32.0 * INCH
    pitch_axis_fraction: float = 0.5
    mass: float = 6.01 * SLUG
    inertia_pitch: float = 2.78 * SLUG_FT2
    stiffness_plunge: float = 2659.0 * LBF / FT
    stiffness_pitch: float = 2897.0 * LBF * FT
    freq_plunge_measured_hz: float = 3.36
    freq_pitch_measured_hz: float = 5.20

    def __post_init__(self) -> None:
        for name in ("chord", "span", "mass", "inertia_pitch", "stiffness_plunge",
                     "stiffness_pitch", "freq_plunge_measured_hz", "freq_pitch_measured_hz"):
            check_positive(name, getattr(self, name))
        check_range("pitch_axis_fraction", self.pitch_axis_fraction, 0.0, 1.0)

    @property
    def area(self) -> float:
        """Planform area ``c * span``, m^2."""
        return self.chord * self.span

    @property
    def a_pitch_axis(self) -> float:
        """Theodorsen's ``a``: pitch-axis position aft of mid-chord in semichords (-)."""
        return 2.0 * self.pitch_axis_fraction - 1.0

    @property
    def freq_plunge_uncoupled_hz(self) -> float:
        """``sqrt(K_h / m) / 2 pi``, Hz (3.348 Hz from the published data)."""
        return math.sqrt(self.stiffness_plunge / self.mass) / (2.0 * math.pi)

    @property
    def freq_pitch_uncoupled_hz(self) -> float:
        """``sqrt(K_theta / I_theta) / 2 pi``, Hz (5.138 Hz from the published data)."""
        return math.sqrt(self.stiffness_pitch / self.inertia_pitch) / (2.0 * math.pi)


STIFFNESS_SOURCES: tuple[str, ...] = ("published", "measured-frequencies")
"""How the model's stiffnesses are obtained (module docstring)."""

SECTION_FACTOR: float = 1.0662
"""The one calibrated factor of the model, on every aerodynamic force (-): set by
:func:`gncbench.flutter.analysis.calibration.calibrate_section_factor` on the five measured air
flutter points (value and leave-one-out error in ``docs/flutter_plant.md``)."""


@dataclass(frozen=True)
class WingAssumptions:
    """Every assumed (unpublished) parameter of the plant, each with its reason.

    Attributes
    ----------
    static_unbalance : float
        ``S_theta`` = plunging mass times the distance of its centre of gravity *aft* of the
        pitch axis, kg m. 0: not published; a static unbalance cannot explain the measured
        wind-off frequencies (module docstring), and the flutter spec says take 0 unless
        justified.
    stiffness_source : {"published", "measured-frequencies"}
        The published stiffnesses (default), or stiffnesses from the measured wind-off
        frequencies and the published masses (module docstring).
    damping_ratio_plunge, damping_ratio_pitch : float
        Viscous structural damping ratios (-). 0.0015 each: not published, "small" per the
        spec; the middle of 0.001-0.002, typical of a rod-flexure mount. Over that range the
        flutter pressure moves by about +-3 % (``docs/flutter_plant.md``).
    flap_chord_fraction : float
        Trailing-edge control-surface chord / wing chord (-). 0.25 (BACT literature: about
        25 % chord); the hinge line at 75 % chord.
    flap_span_start, flap_span_end : float
        Inboard and outboard edges of the control surface, fractions of the span from the
        wall (-). 0.35-0.65: "about 30 % of span" in the BACT literature, centred on the
        half span (its position is not published; the verdicts' sensitivity to it is in the
        report).
    actuator_natural_frequency_hz : float
        Natural frequency of the second-order control-surface actuator, Hz. 25 Hz: about five
        times the flutter frequency, so that the actuator barely shifts the flutter-mode phase;
        assumed (the identified BACT actuator transfer functions of Waszak and Fung, NASA
        TM-1998-208452, are not available to us).
    actuator_damping_ratio : float
        Damping ratio of the actuator (-). 0.7: a well-damped servo; assumed.
    accelerometer_chord_fraction : float
        Chordwise position of the feedback accelerometer from the leading edge, fraction of
        chord (-). 1.0: the trailing edge (the usual BACT flutter-suppression sensor is a
        trailing-edge accelerometer); assumed exactly at the trailing edge.
    """

    static_unbalance: float = 0.0
    stiffness_source: str = "published"
    damping_ratio_plunge: float = 0.0015
    damping_ratio_pitch: float = 0.0015
    flap_chord_fraction: float = 0.25
    flap_span_start: float = 0.35
    flap_span_end: float = 0.65
    actuator_natural_frequency_hz: float = 25.0
    actuator_damping_ratio: float = 0.7
    accelerometer_chord_fraction: float = 1.0

    def __post_init__(self) -> None:
        check_finite("static_unbalance", self.static_unbalance)
        check_choice("stiffness_source", self.stiffness_source, STIFFNESS_SOURCES)
        check_range("damping_ratio_plunge", self.damping_ratio_plunge, 0.0, 1.0)
        check_range("damping_ratio_pitch", self.damping_ratio_pitch, 0.0, 1.0)
        check_range("flap_chord_fraction", self.flap_chord_fraction, 0.0, 1.0, lo_open=True,
                    hi_open=True)
        check_range("flap_span_start", self.flap_span_start, 0.0, 1.0, hi_open=True)
        check_range("flap_span_end", self.flap_span_end, 0.0, 1.0, lo_open=True)
        if self.flap_span_end <= self.flap_span_start:
            raise InputError("flap_span_end", self.flap_span_end,
                             f"> flap_span_start = {self.flap_span_start:g}")
        check_positive("actuator_natural_frequency_hz", self.actuator_natural_frequency_hz)
        check_range("actuator_damping_ratio", self.actuator_damping_ratio, 0.0, None,
                    lo_open=True)
        check_range("accelerometer_chord_fraction", self.accelerometer_chord_fraction, 0.0, 1.0)

    @property
    def flap_hinge_fraction(self) -> float:
        """Hinge-line position, fraction of chord from the leading edge (-), 0.75."""
        return 1.0 - self.flap_chord_fraction

    @property
    def flap_span_fraction(self) -> float:
        """Control-surface span over the wing span (-)."""
        return self.flap_span_end - self.flap_span_start

    @property
    def actuator_natural_frequency(self) -> float:
        """Actuator natural frequency, rad/s."""
        return 2.0 * math.pi * self.actuator_natural_frequency_hz

    def descriptions(self) -> dict[str, str]:
        """One sentence per assumption (value, unit and reason), keyed by field name.

        Returns
        -------
        dict of str to str
            ``{field name: sentence}`` in field order, one key ``flap_span`` for the fields
            ``flap_span_start`` and ``flap_span_end``.
        """
        return {
            "static_unbalance": f"Static unbalance S_theta = {self.static_unbalance:g} kg m "
            "(not published; a static unbalance would spread the wind-off frequencies apart, "
            "but both measured ones lie above the uncoupled published-data ones).",
            "stiffness_source": f"Stiffnesses: {self.stiffness_source} (default: the published "
            "ones, wind-off 3.348 Hz and 5.138 Hz against the measured 3.36 Hz and 5.20 Hz; "
            "stiffnesses from the measured frequencies raise the flutter pressure by 3.5 %).",
            "damping_ratio_plunge": f"Plunge structural damping ratio {self.damping_ratio_plunge:g}"
            " (not published; 'small' in the test-case literature, lightly damped flexure "
            "mount; +-3 % in "
            "flutter q over 0.001-0.002).",
            "damping_ratio_pitch": f"Pitch structural damping ratio {self.damping_ratio_pitch:g}"
            " (not published; as plunge).",
            "flap_chord_fraction": "Control-surface chord "
            f"{self.flap_chord_fraction:g} c, hinge at {self.flap_hinge_fraction:g} c "
            "(BACT literature: about 25 % chord).",
            "flap_span": f"Control surface from {self.flap_span_start:g} to "
            f"{self.flap_span_end:g} of the span from the wall (BACT literature: about 30 % of "
            "span; position not published, centred).",
            "actuator_natural_frequency_hz": "Second-order actuator, natural frequency "
            f"{self.actuator_natural_frequency_hz:g} Hz (about five times the flutter frequency; "
            "assumed).",
            "actuator_damping_ratio": f"Actuator damping ratio {self.actuator_damping_ratio:g} "
            "(well-damped servo; assumed).",
            "accelerometer_chord_fraction": "Feedback accelerometer at "
            f"{self.accelerometer_chord_fraction:g} c from the leading edge (the trailing edge, "
            "the usual BACT sensor).",
        }


@dataclass(frozen=True)
class AeroModel:
    """Settings of the aerodynamic model: the rational approximation and its factors.

    The forces come from the doublet-lattice table of the wing's geometry
    (:func:`gncbench.flutter.model.aero_tables.table_for`) through Roger's approximation
    (:mod:`gncbench.flutter.model.rfa`). The factors other than ``section_factor`` are 1 (or 0) in
    the
    nominal model and exist so that a study can perturb the aerodynamics through the plant
    interface (:mod:`gncbench.flutter.studies.robustness`).

    Attributes
    ----------
    n_lags : int
        Lag terms of Roger's approximation (0-12; default 5, chosen by accuracy:
        :data:`gncbench.flutter.model.rfa.DEFAULT_LAGS`).
    section_factor : float
        Factor on every aerodynamic force (-): a section lift-slope / thickness correction of
        the thin lifting-surface theory, calibrated (:data:`SECTION_FACTOR`).
    flap_effectiveness : float
        Factor on the forces of the control-surface mode (-). 1.
    centre_shift : float
        Aft shift of the point of action of every lift force, fraction of chord. 0.
    lag_amplitude : float
        Factor on the lag (circulation-delay) terms of the approximation (-). 1.
    """

    n_lags: int = 5
    section_factor: float = SECTION_FACTOR
    flap_effectiveness: float = 1.0
    centre_shift: float = 0.0
    lag_amplitude: float = 1.0

    def __post_init__(self) -> None:
        check_int("n_lags", self.n_lags, 0, 12)
        check_range("section_factor", self.section_factor, 0.5, 2.0)
        check_range("flap_effectiveness", self.flap_effectiveness, 0.0, 2.0)
        check_range("centre_shift", self.centre_shift, -0.5, 0.5)
        check_range("lag_amplitude", self.lag_amplitude, 0.0, 2.0)


PUBLISHED = PublishedWingData()
"""The published data (Bennett; Rivera et al.)."""
DEFAULT_ASSUMPTIONS = WingAssumptions()
"""The package's assumptions."""
DEFAULT_AERO = AeroModel()
"""The calibrated aerodynamic settings."""


@dataclass(frozen=True)
class Wing:
    """Everything the plant needs: published data, assumptions, aerodynamic model settings.

    Attributes
    ----------
    data : PublishedWingData
        Geometry, masses, stiffnesses and measured frequencies.
    assumptions : WingAssumptions
        Every unpublished parameter.
    aero : AeroModel
        Rational approximation and its factors.
    """

    data: PublishedWingData = field(default_factory=PublishedWingData)
    assumptions: WingAssumptions = field(default_factory=WingAssumptions)
    aero: AeroModel = field(default_factory=AeroModel)

    def geometry(self) -> PlanformGeometry:
        """The planform and control surface, for the aerodynamic table (m).

        Returns
        -------
        PlanformGeometry
            Chord and span (m), pitch-axis and hinge chord fractions, control-surface span
            fractions (-).
        """
        d, s = self.data, self.assumptions
        return PlanformGeometry(d.chord, d.span, d.pitch_axis_fraction, s.flap_hinge_fraction,
                                s.flap_span_start, s.flap_span_end)

    def stiffnesses(self) -> tuple[float, float]:
        """Plunge and pitch stiffness of the model, N/m and N m/rad (``stiffness_source``).

        Returns
        -------
        plunge : float
            Plunge stiffness [N/m].
        pitch : float
            Pitch stiffness [N m/rad].
        """
        d = self.data
        if self.assumptions.stiffness_source == "published":
            return d.stiffness_plunge, d.stiffness_pitch
        return (d.mass * (2.0 * math.pi * d.freq_plunge_measured_hz) ** 2,
                d.inertia_pitch * (2.0 * math.pi * d.freq_pitch_measured_hz) ** 2)

    def structural_matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Mass, damping and stiffness matrices of the two-degree-of-freedom structure.

        Coordinates ``(h, theta)``: plunge (m, positive down) and pitch (rad). The mass matrix
        couples the two through the static unbalance; the damping is viscous,
        ``c_i = 2 zeta_i sqrt(k_i m_i)`` on each uncoupled mode; the stiffness comes from
        :meth:`stiffnesses`.

        Returns
        -------
        m : numpy.ndarray, shape (2, 2)
            Mass matrix, ``[[m, S], [S, I]]`` [kg, kg m; kg m, kg m^2].
        c : numpy.ndarray, shape (2, 2)
            Damping matrix, diagonal [N s/m, N m s/rad].
        k : numpy.ndarray, shape (2, 2)
            Stiffness matrix, diagonal [N/m, N m/rad].

        Examples
        --------
        >>> m, c, k = DEFAULT_WING.structural_matrices()
        >>> bool(k[0, 0] == DEFAULT_WING.stiffnesses()[0] and m[0, 1] == 0.0)
        True
        """
        d, s = self.data, self.assumptions
        kh, kt = self.stiffnesses()
        m = np.array([[d.mass, s.static_unbalance], [s.static_unbalance, d.inertia_pitch]])
        c = np.diag([2.0 * s.damping_ratio_plunge * math.sqrt(kh * d.mass),
                     2.0 * s.damping_ratio_pitch * math.sqrt(kt * d.inertia_pitch)])
        k = np.diag([kh, kt])
        return m, c, k


DEFAULT_WING = Wing()
"""The default plant parameter set."""
