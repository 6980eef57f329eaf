"""The units on which the note's Eq. (8) weights are read, and the scalings they imply.

The note gives ``Q = 100 I, R = 1, Xi = I, Theta = 1`` without units. The same numbers on
different units are different designs (a weight on an angle in degrees is ``(180/pi)^2`` times
the same weight on radians), so the package must read them on some unit system and say which.

Nominal reading (:data:`NOTE_UNITS`): English units with angles in radians. The note gives the
dynamic pressure in psf, and NASA's BACT model is in English units with angles in radians
(Waszak, "Modeling the Benchmark Active Control Technology Wind-Tunnel Model for Active
Control Design Applications", NASA/TP-1998-206270, 1998: mass 6.08 slug, pitch inertia
2.80 slug ft^2, lift-curve slope per rad, control-surface limit +-12 deg). Each variable of the
package's plant (:mod:`gncbench.flutter.model.plant`) then has the unit

* ``h`` ft, ``hdot`` ft/s (plunge and its rate);
* ``theta`` rad, ``thetadot`` rad/s (pitch and its rate);
* ``lag*`` dimensionless, unchanged: a lag state is a part of a generalised force over
  ``q c s`` (plunge) or ``q c^2 s`` (pitch), the same number in every consistent unit system;
* ``delta`` rad, ``deltadot`` rad/s (the actuator states);
* the command ``delta_cmd`` in rad;
* the accelerometers (``accel*``) in ft/s^2.

The other readings (:data:`UNIT_SYSTEMS`: SI, ft with degrees, inches with degrees) are rows of
the sensitivity table (:mod:`gncbench.flutter.studies.sensitivity`). A variable's scale is the
factor
``s`` of ``x' = s x`` from the package's SI value ``x`` to its value ``x'`` in the unit system.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

from gncbench.errors import InputError
from gncbench.units import DEG, FT, INCH

__all__ = [
    "NOTE_UNITS",
    "NOTE_UNITS_REFERENCE",
    "NOTE_UNITS_SOURCE",
    "UNIT_SYSTEMS",
    "UnitSystem",
    "unit_scales",
    "variable_scale",
]

_FT_PER_M = 1.0 / FT
_IN_PER_M = 1.0 / INCH
_DEG_PER_RAD = 1.0 / DEG


@dataclass(frozen=True)
class UnitSystem:
    """A unit system for the Eq. (8) weights: a length unit and an angle unit.

    Attributes
    ----------
    label : str
        Name in the tables ("ft, rad; y in ft/s^2").
    length_per_m : float
        Length unit per metre (1/0.3048 for feet).
    angle_per_rad : float
        Angle unit per radian (180/pi for degrees).
    """

    label: str
    length_per_m: float
    angle_per_rad: float


NOTE_UNITS: UnitSystem = UnitSystem("ft, rad; y in ft/s^2", _FT_PER_M, 1.0)
"""The nominal reading of the note's Eq. (8): ft, rad, accelerometer in ft/s^2."""

NOTE_UNITS_REFERENCE: Mapping[str, Any] = MappingProxyType({
    "report": "NASA/TP-1998-206270", "year": 1998, "number": 206270, "mass_slug": 6.08,
    "pitch_inertia_slug_ft2": 2.80, "flap_limit_deg": 12})
"""The cited source's figures (Waszak, NASA/TP-1998-206270): its BACT model's mass (slug),
pitch inertia (slug ft^2) and flap limit (deg), quoted for their units (the plant's own mass and
inertia are the Benchmark Models Program's, :data:`gncbench.flutter.model.wing.PUBLISHED`)."""

NOTE_UNITS_SOURCE: str = (
    f"Waszak, {NOTE_UNITS_REFERENCE['report']} (NASA's BACT model in English units with angles "
    f"in radians: mass {NOTE_UNITS_REFERENCE['mass_slug']:.2f} slug, pitch inertia "
    f"{NOTE_UNITS_REFERENCE['pitch_inertia_slug_ft2']:.2f} slug ft^2, lift slope per rad, flap "
    f"limit +-{NOTE_UNITS_REFERENCE['flap_limit_deg']} deg); the note gives q in psf")
"""Why :data:`NOTE_UNITS` is the nominal reading."""

UNIT_SYSTEMS: Mapping[str, UnitSystem] = MappingProxyType({u.label: u for u in (
    NOTE_UNITS,
    UnitSystem("SI (m, rad)", 1.0, 1.0),
    UnitSystem("ft, deg; y in ft/s^2", _FT_PER_M, _DEG_PER_RAD),
    UnitSystem("in, deg; y in in/s^2", _IN_PER_M, _DEG_PER_RAD),
)})
"""The unit readings of Eq. (8), by label; the first is the nominal one (:data:`NOTE_UNITS`)."""

_LENGTHS = frozenset({"h", "hdot", "w_gust"})
_ANGLES = frozenset({"theta", "thetadot", "delta", "deltadot", "delta_cmd"})


def variable_scale(name: str, units: UnitSystem) -> float:
    """Scale ``s`` of one plant variable (state, input or output) in ``units`` (``x' = s x``).

    Parameters
    ----------
    name : str
        A variable of :mod:`gncbench.flutter.model.plant`: ``h``, ``hdot`` and the gust (lengths),
        ``theta``, ``thetadot``, ``delta``, ``deltadot``, ``delta_cmd`` (angles), ``accel*``
        (accelerations: lengths), ``lag*`` (dimensionless).
    units : UnitSystem

    Returns
    -------
    float
        The length scale, the angle scale or 1 (units of ``units`` per SI unit of the
        variable).

    Raises
    ------
    InputError
        If ``name`` is none of these (its unit is unknown).

    Examples
    --------
    >>> variable_scale("hdot", NOTE_UNITS) == 1 / 0.3048, variable_scale("theta", NOTE_UNITS)
    (True, 1.0)
    >>> variable_scale("lag3_ftheta", UNIT_SYSTEMS["ft, deg; y in ft/s^2"])
    1.0
    """
    if name in _LENGTHS or name.startswith("accel"):
        return units.length_per_m
    if name in _ANGLES:
        return units.angle_per_rad
    if name.startswith("lag"):
        return 1.0
    raise InputError("variable", name, "a variable of the package's plant (h, theta, hdot, "
                     "thetadot, lag*, delta, deltadot, delta_cmd, accel*)")


def unit_scales(state_names: Sequence[str], units: UnitSystem, *,
                input_names: Sequence[str] = ("delta_cmd",),
                output_names: Sequence[str] = ("accel",)
                ) -> tuple[list[float], list[float], list[float]]:
    """Diagonals of ``S``, ``S_u``, ``S_y`` (``x' = S x``, ``u' = S_u u``, ``y' = S_y y``).

    Parameters
    ----------
    state_names : sequence of str
        The plant's states (:func:`gncbench.flutter.model.plant.state_names`).
    units : UnitSystem
    input_names, output_names : sequence of str
        The plant's inputs and outputs (default the command and the accelerometer).

    Returns
    -------
    state_scale, input_scale, output_scale : list of float
        Scales of the states, inputs and outputs, in the order of the names (units of
        ``units`` per SI unit of each variable).

    Raises
    ------
    InputError
        If a name has no known unit (:func:`variable_scale`).
    """
    return ([variable_scale(n, units) for n in state_names],
            [variable_scale(n, units) for n in input_names],
            [variable_scale(n, units) for n in output_names])
