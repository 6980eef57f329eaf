"""Flight conditions, test media and the 24 design points of the flutter benchmark.

A :class:`FlightCondition` is what the tunnel literature quotes for a test point: Mach number,
dynamic pressure (psf) and the test medium with its speed of sound (ft/s). Density and speed
follow from them (``V = M a``, ``rho = 2 q / V**2``); inside the package everything is SI.

Validity: the aerodynamic model of :mod:`gncbench.flutter.model.aerodynamics` is linear *subsonic*
potential theory (Prandtl-Glauert compressibility). It is not a transonic model: above Mach
:data:`MACH_MAX` shocks on the 12 % thick NACA 0012 section change the loads qualitatively (the
transonic flutter dip of the benchmark wing), and below :data:`MACH_MIN` the fixed-q/Mach
parametrisation gives tunnel densities far outside any test. Both bounds are enforced.

Hand-written rather than taken from a library: the media and the design grid are data of this
benchmark; no package holds them.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from types import MappingProxyType

from gncbench._validate import check_choice, check_range
from gncbench.errors import InputError
from gncbench.units import FT, PSF, SLUG_PER_FT3

__all__ = [
    "AIR",
    "DESIGN_MACHS",
    "DESIGN_POINTS",
    "DESIGN_Q_PSF",
    "MACH_MAX",
    "MACH_MIN",
    "MEDIA",
    "Q_PSF_MAX",
    "R12",
    "SPEED_OF_SOUND_RANGE_FTPS",
    "DesignPoints",
    "FlightCondition",
    "Medium",
    "airspeed",
    "get_medium",
]

MACH_MIN: float = 0.05
"""Lowest Mach number accepted (the fixed-q, fixed-a parametrisation diverges in density as
M -> 0; the tunnel data start at M = 0.30)."""
MACH_MAX: float = 0.85
"""Highest Mach number accepted: the model is subsonic (Prandtl-Glauert), not transonic. The
measured air points reach M = 0.82; beyond about 0.85 the benchmark wing shows the transonic
flutter dip, which linear potential theory does not capture."""

SPEED_OF_SOUND_RANGE_FTPS: tuple[float, float] = (100.0, 2000.0)
"""Speeds of sound accepted, ft/s. Every gas of a subsonic or transonic test lies well inside:
sulphur hexafluoride about 440, R-12 about 500, R-134a about 530, air 1000-1200 at tunnel
temperatures; 100 ft/s would be a gas far below its boiling point and 2000 ft/s is hotter
than any tunnel's air (helium, about 3300, is used only in hypersonic facilities). Outside
the range the density ``2 q / (M a)**2`` and the aerodynamic matrices reach values no test
has (a = 0.001 ft/s at Mach 0.77, 225 psf would give 7.6e8 slug/ft^3) and the numerics
overflow."""
Q_PSF_MAX: float = 10000.0
"""Highest dynamic pressure accepted, psf: ``q = gamma p M**2 / 2`` at Mach 0.85 is about
1070 psf at one atmosphere and about 5000 psf in a tunnel pressurised to 4.5 atmospheres, so
10 000 psf is above any test of this subsonic model."""


@dataclass(frozen=True)
class Medium:
    """A wind-tunnel test medium.

    Attributes
    ----------
    name : str
        Key used by the API and the CLI (``"air"`` or ``"r12"``).
    gamma : float
        Ratio of specific heats (-). Not used by the linear plant (at a given Mach number the
        subsonic linear loads do not depend on it); kept for documentation and checks.
    speed_of_sound_ftps : float
        Nominal speed of sound in the Transonic Dynamics Tunnel, ft/s (default of a
        :class:`FlightCondition` in this medium).
    description : str
        One line with the source of the numbers.
    """

    name: str
    gamma: float
    speed_of_sound_ftps: float
    description: str


AIR = Medium(
    name="air",
    gamma=1.4,
    speed_of_sound_ftps=1100.0,
    description="air, ideal diatomic gas gamma = 1.4; a = 1100 ft/s is the design-point value "
    "of the flutter spec (the measured points have 1107-1130 ft/s)",
)
R12 = Medium(
    name="r12",
    gamma=1.13,
    speed_of_sound_ftps=500.0,
    description="R-12 (dichlorodifluoromethane) heavy gas of the NASA Langley Transonic "
    "Dynamics Tunnel: a of about 500 ft/s (flutter spec), gamma of about 1.13 (flutter brief; "
    "a heavy polyatomic vapour near room temperature has cp/cv well below air's 1.4)",
)
MEDIA: Mapping[str, Medium] = MappingProxyType({AIR.name: AIR, R12.name: R12})
"""Test media by name."""


def get_medium(name: str | Medium) -> Medium:
    """Return the test medium called ``name`` (``"air"`` or ``"r12"``).

    Parameters
    ----------
    name : str or Medium
        Name of the medium, ``"air"`` or ``"r12"``; a :class:`Medium` is returned as is.

    Returns
    -------
    Medium
        The medium (``name`` itself when it is a :class:`Medium`).

    Raises
    ------
    InputError
        If the name is unknown.

    Examples
    --------
    >>> get_medium("r12").speed_of_sound_ftps
    500.0
    """
    if isinstance(name, Medium):
        return name
    return MEDIA[check_choice("medium", name, MEDIA)]


@dataclass(frozen=True)
class FlightCondition:
    """One tunnel test condition.

    Parameters
    ----------
    mach : float
        Mach number (-), ``MACH_MIN <= mach <= MACH_MAX`` (subsonic model).
    q_psf : float
        Dynamic pressure, lbf/ft^2, ``0 < q_psf <= Q_PSF_MAX``.
    medium : str
        ``"air"`` or ``"r12"``.
    speed_of_sound_ftps : float, optional
        Speed of sound, ft/s, within :data:`SPEED_OF_SOUND_RANGE_FTPS` (100 to 2000); default:
        the medium's nominal value.

    Examples
    --------
    >>> fc = FlightCondition(0.77, 225.0)
    >>> round(fc.velocity, 2), round(fc.density, 5)
    (258.17, 0.32328)
    """

    mach: float
    q_psf: float
    medium: str = "air"
    speed_of_sound_ftps: float | None = None

    def __post_init__(self) -> None:
        mach = check_range(
            "mach", self.mach, MACH_MIN, MACH_MAX,
            reason="the plant model is subsonic (Prandtl-Glauert), not transonic",
        )
        q = check_range("q_psf", self.q_psf, 0.0, Q_PSF_MAX, lo_open=True,
                        reason="no subsonic tunnel test reaches more")
        med = get_medium(self.medium)
        a = self.speed_of_sound_ftps
        if a is None:
            a = med.speed_of_sound_ftps
        a = check_range("speed_of_sound_ftps", a, *SPEED_OF_SOUND_RANGE_FTPS,
                        reason="the speeds of sound of real test gases")
        object.__setattr__(self, "mach", mach)
        object.__setattr__(self, "q_psf", q)
        object.__setattr__(self, "medium", med.name)
        object.__setattr__(self, "speed_of_sound_ftps", a)

    @property
    def medium_data(self) -> Medium:
        """The :class:`Medium` of this condition."""
        return MEDIA[self.medium]

    @property
    def q_pa(self) -> float:
        """Dynamic pressure, Pa."""
        return self.q_psf * PSF

    @property
    def speed_of_sound(self) -> float:
        """Speed of sound, m/s."""
        return float(self.speed_of_sound_ftps) * FT  # type: ignore[arg-type]

    @property
    def velocity(self) -> float:
        """Free-stream speed ``V = M a``, m/s."""
        return self.mach * self.speed_of_sound

    @property
    def density(self) -> float:
        """Free-stream density ``rho = 2 q / V**2``, kg/m^3."""
        return 2.0 * self.q_pa / self.velocity**2

    @property
    def velocity_ftps(self) -> float:
        """Free-stream speed, ft/s."""
        return self.velocity / FT

    @property
    def density_slugft3(self) -> float:
        """Free-stream density, slug/ft^3."""
        return self.density / SLUG_PER_FT3

    @property
    def beta(self) -> float:
        """Prandtl-Glauert factor ``sqrt(1 - M**2)`` (-)."""
        return math.sqrt(1.0 - self.mach**2)


DESIGN_MACHS: tuple[float, ...] = (0.50, 0.60, 0.70, 0.77)
"""Mach numbers of the design grid (flutter spec)."""
DESIGN_Q_PSF: tuple[float, ...] = (100.0, 125.0, 150.0, 175.0, 200.0, 225.0)
"""Dynamic pressures of the design grid, psf (flutter spec)."""
_DESIGN_A_FTPS = 1100.0


@dataclass(frozen=True)
class DesignPoints:
    """The grid of design points: iterate, index, look up by ``(mach, q_psf)``.

    Examples
    --------
    >>> len(DESIGN_POINTS), DESIGN_POINTS.max_q_point.q_psf
    (24, 225.0)
    >>> DESIGN_POINTS.lookup(0.6, 150).mach
    0.6
    """

    points: tuple[FlightCondition, ...]

    def __iter__(self) -> Iterator[FlightCondition]:
        return iter(self.points)

    def __len__(self) -> int:
        return len(self.points)

    def __getitem__(self, index: int) -> FlightCondition:
        return self.points[index]

    @property
    def machs(self) -> tuple[float, ...]:
        """Distinct Mach numbers (-), ascending."""
        return tuple(sorted({p.mach for p in self.points}))

    @property
    def q_values_psf(self) -> tuple[float, ...]:
        """Distinct dynamic pressures, psf, ascending."""
        return tuple(sorted({p.q_psf for p in self.points}))

    def lookup(self, mach: float, q_psf: float) -> FlightCondition:
        """Return the design point at ``(mach, q_psf)`` (matched to 1e-9).

        Parameters
        ----------
        mach : float
            Mach number (-).
        q_psf : float
            Dynamic pressure (psf).

        Returns
        -------
        FlightCondition
            The design point.

        Raises
        ------
        InputError
            If no design point has that Mach number and dynamic pressure.
        """
        for p in self.points:
            if abs(p.mach - float(mach)) < 1e-9 and abs(p.q_psf - float(q_psf)) < 1e-9:
                return p
        raise InputError(
            "(mach, q_psf)", (mach, q_psf),
            f"mach in {self.machs} and q_psf in {self.q_values_psf}",
        )

    def index(self, mach: float, q_psf: float) -> int:
        """Position of the design point ``(mach, q_psf)`` in iteration order.

        Parameters
        ----------
        mach : float
            Mach number (-).
        q_psf : float
            Dynamic pressure (psf).

        Returns
        -------
        int
            Index of the point in :attr:`points`.
        """
        return self.points.index(self.lookup(mach, q_psf))

    @property
    def max_q_point(self) -> FlightCondition:
        """The maximum-dynamic-pressure design point (Mach 0.77, 225 psf)."""
        return max(self.points, key=lambda p: (p.q_psf, p.mach))


DESIGN_POINTS = DesignPoints(
    tuple(
        FlightCondition(mach=m, q_psf=q, medium="air", speed_of_sound_ftps=_DESIGN_A_FTPS)
        for m in DESIGN_MACHS
        for q in DESIGN_Q_PSF
    )
)
"""The 24 design points: Mach {0.50, 0.60, 0.70, 0.77} x q {100, ..., 225} psf, air,
a = 1100 ft/s (Mach-major order)."""


def airspeed(condition: object) -> float:
    """Airspeed of a flight condition, m/s.

    The one definition used by the evaluations: the condition's ``velocity`` (a
    :class:`FlightCondition`) or ``airspeed_mps``, else ``mach`` times its
    ``speed_of_sound_ftps``. No speed of sound is assumed: a condition without one is refused.

    Parameters
    ----------
    condition : FlightCondition or object
        A condition with ``velocity`` (m/s), or ``airspeed_mps`` (m/s), or ``mach`` (-) and
        ``speed_of_sound_ftps`` (ft/s).

    Returns
    -------
    float
        Airspeed, m/s.

    Raises
    ------
    InputError
        If the condition gives neither an airspeed nor a Mach number and a speed of sound.
    """
    for attr in ("velocity", "airspeed_mps"):
        if hasattr(condition, attr):
            return float(getattr(condition, attr))
    a_ftps = getattr(condition, "speed_of_sound_ftps", None)
    mach = getattr(condition, "mach", None)
    if a_ftps is None or mach is None:
        raise InputError("condition", condition,
                         "a condition with velocity or airspeed_mps (m/s), or with mach and "
                         "speed_of_sound_ftps (ft/s)", "no speed of sound is assumed")
    return float(mach) * float(a_ftps) * FT
