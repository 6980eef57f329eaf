"""Unit conversions between SI (used inside gncbench) and the tunnel literature's units.

Exact factors from NIST SP 811 (international foot, avoirdupois pound, standard gravity).
"""

from __future__ import annotations

import math

__all__ = [
    "DEG",
    "FT",
    "G0",
    "INCH",
    "LBF",
    "PSF",
    "SLUG",
    "SLUG_FT2",
    "SLUG_PER_FT3",
    "deg_to_rad",
    "ft_to_m",
    "m_to_ft",
    "pa_to_psf",
    "psf_to_pa",
    "rad_to_deg",
]

FT: float = 0.3048
"""One international foot in metres (exact)."""
INCH: float = 0.0254
"""One inch in metres (exact)."""
DEG: float = math.pi / 180.0
"""One degree in radians (exact by definition): ``x_rad / DEG`` is ``x_rad`` in degrees."""
G0: float = 9.80665
"""Standard gravity, m/s^2 (exact)."""
LB: float = 0.45359237
"""One avoirdupois pound-mass in kilograms (exact)."""
LBF: float = LB * G0
"""One pound-force in newtons (4.4482216152605 N)."""
SLUG: float = LBF / FT
"""One slug in kilograms (lbf s^2/ft, about 14.5939 kg)."""
PSF: float = LBF / FT**2
"""One pound-force per square foot in pascals (about 47.8803 Pa)."""
SLUG_PER_FT3: float = SLUG / FT**3
"""One slug per cubic foot in kg/m^3 (about 515.379)."""
SLUG_FT2: float = SLUG * FT**2
"""One slug foot squared in kg m^2 (about 1.35582)."""


def psf_to_pa(q_psf: float) -> float:
    """Convert a pressure from lbf/ft^2 to Pa.

    Parameters
    ----------
    q_psf : float
        Pressure [lbf/ft^2].

    Returns
    -------
    float
        The pressure [Pa].

    Examples
    --------
    >>> round(psf_to_pa(1.0), 4)
    47.8803
    """
    return q_psf * PSF


def pa_to_psf(q_pa: float) -> float:
    """Convert a pressure from Pa to lbf/ft^2.

    Parameters
    ----------
    q_pa : float
        Pressure [Pa].

    Returns
    -------
    float
        The pressure [lbf/ft^2].
    """
    return q_pa / PSF


def ft_to_m(x_ft: float) -> float:
    """Convert a length or speed from ft (ft/s) to m (m/s).

    Parameters
    ----------
    x_ft : float
        Length [ft] or speed [ft/s].

    Returns
    -------
    float
        The length [m] or speed [m/s].
    """
    return x_ft * FT


def m_to_ft(x_m: float) -> float:
    """Convert a length or speed from m (m/s) to ft (ft/s).

    Parameters
    ----------
    x_m : float
        Length [m] or speed [m/s].

    Returns
    -------
    float
        The length [ft] or speed [ft/s].
    """
    return x_m / FT


def deg_to_rad(x_deg: float) -> float:
    """Convert an angle from degrees to radians.

    Parameters
    ----------
    x_deg : float
        Angle [deg].

    Returns
    -------
    float
        The angle [rad].
    """
    return x_deg * DEG


def rad_to_deg(x_rad: float) -> float:
    """Convert an angle from radians to degrees.

    Parameters
    ----------
    x_rad : float
        Angle [rad].

    Returns
    -------
    float
        The angle [deg].
    """
    return x_rad / DEG
