"""Equations of motion of the planar space pendulum, note Eqs. (1)-(6).

Model (note, Sec. II; assumptions also listed in ``docs/tether.md``): a point subsatellite of
mass m on a massless, rigid tether of length l from a mother ship whose centre of mass is on a
circular orbit of rate Omega; only the in-plane libration theta (from the local vertical,
positive in the direction of orbital motion) is modelled; gravity is expanded to first order
in l / R (Hill / Clohessy-Wiltshire gravity gradient). Time is t* = Omega t.

Derivation (``docs/tether.md``, checked symbolically in ``tests/tether/test_tether_sympy.py``):
in the orbit frame with X along the local vertical and Y along the orbital velocity, the
Lagrangian per unit mass is ``1/2 (X'^2 + Y'^2) + (X Y' - Y X') + 3/2 X^2``. With
``X = l cos theta``, ``Y = l sin theta`` and the tension T as the generalised force on l::

    l'' - l theta'^2 - 2 l theta' - 3 l cos^2 theta = -T / (m Omega^2)        (1a)
    theta'' + 2 (l'/l) theta' + 3 sin theta cos theta + 2 l'/l = 0            (1b)

(1a) written as ``l'' - l [(theta' + 1)^2 - 1 + 3 cos^2 theta]`` is the usual form; both
agree with the print. This module implements exactly these forms.

Why hand-written: these are the model's defining formulas; there is no library for them.
Every function is pure and vectorised over NumPy arrays.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validate import check_range
from ..errors import InputError

__all__ = [
    "GRAVITY_GRADIENT",
    "LENGTH_RANGE",
    "ORBIT",
    "ORBITS_RANGE",
    "RATIO_RANGE",
    "RATIO_RTOL",
    "control_u",
    "full_rhs",
    "libration_rhs",
    "orbital_plane_xy",
    "performance_integrand",
    "tension",
    "transformed_libration_rhs",
]

FloatArray = NDArray[np.float64]

GRAVITY_GRADIENT: float = 3.0
"""Radial gravity-gradient coefficient of Hill's equations, ``3 Omega^2`` per unit length
(first-order expansion of the inverse-square field about a circular orbit; Hill 1878,
Clohessy & Wiltshire 1960). It gives the ``3 l cos^2 theta`` and ``3 sin theta cos theta``
terms of Eqs. (1a), (1b)."""

ORBIT: float = 2.0 * np.pi
"""One orbit in normalised time t* = Omega t."""

LENGTH_RANGE: tuple[float, float] = (1e-6, 1e9)
"""Allowed tether lengths l0, lf, in the user's length unit L (shared by the geodesic solve and
the tension law). The equations are solved in that unit and the cost J scales with l^2, the
tension with l, so a length of 1e-320 (subnormal: J underflows to 0, tau_f to nothing) or 1e300
(l^2 overflows) gives no answer; a micrometre to a million kilometres in metres (or the same
span in any unit) covers every tether that was flown or studied (tens of metres to 100 km)."""
RATIO_RANGE: tuple[float, float] = (1.0 / 1000.0, 1000.0)
"""Allowed length ratios lf / l0, shared by the geodesic solve and the tension law (beyond,
the polynomial degree the geodesic needs exceeds the cap)."""
RATIO_RTOL: float = 1e-12
"""Relative tolerance of the ratio bounds: the quotient lf / l0 of two decimal lengths is
rounded (a few ulps), and a ratio of exactly 1000 or 1/1000 is allowed."""
ORBITS_RANGE: tuple[float, float] = (0.05, 20.0)
"""Allowed durations [orbits]."""


def check_lengths(l0: float, lf: float, names: tuple[str, str] = ("l0", "lf")) -> tuple[
        float, float]:
    """Return ``(l0, lf)`` as floats if both lie in :data:`LENGTH_RANGE`, differ and their
    ratio lies in :data:`RATIO_RANGE`; else raise :class:`~gncbench.errors.InputError`."""
    lo, hi = LENGTH_RANGE
    why = "tether length in the user's unit; J ~ l^2 must stay a normal double"
    a = check_range(names[0], l0, lo, hi, reason=why)
    b = check_range(names[1], lf, lo, hi, reason=why)
    if a == b:
        raise InputError(names[1], lf, f"> 0 and != {names[0]}", "no manoeuvre")
    ratio = b / a
    # The bounds are inclusive as the message says: a ratio written as exactly 1000 in decimal
    # (1e-6 -> 1e-3) is 1000.0000000000001 in binary, so the quotient is compared within
    # RATIO_RTOL of the bounds.
    if not RATIO_RANGE[0] * (1.0 - RATIO_RTOL) <= ratio <= RATIO_RANGE[1] * (1.0 + RATIO_RTOL):
        raise InputError(names[1], lf, f"{RATIO_RANGE[0]:g} <= {names[1]}/{names[0]} <= "
                         f"{RATIO_RANGE[1]:g}")
    return a, b


def libration_rhs(theta: ArrayLike, theta_dot: ArrayLike, ell: ArrayLike, l_dot: ArrayLike
                  ) -> FloatArray:
    """Libration acceleration from Eq. (1b), real time t*.

    Parameters
    ----------
    theta : array_like
        Libration angle from the local vertical [rad].
    theta_dot : array_like
        d theta / dt* [rad per unit t*].
    ell : array_like
        Tether length [any length unit, > 0].
    l_dot : array_like
        dl / dt* [length unit per unit t*].

    Returns
    -------
    ndarray
        d^2 theta / dt*^2 [rad per unit t*^2].
    """
    theta = np.asarray(theta, dtype=float)
    ratio = np.asarray(l_dot, dtype=float) / np.asarray(ell, dtype=float)
    return -2.0 * ratio * (np.asarray(theta_dot) + 1.0) - GRAVITY_GRADIENT * np.sin(theta) * np.cos(
        theta
    )


def tension(ell: ArrayLike, l_ddot: ArrayLike, theta: ArrayLike, theta_dot: ArrayLike
            ) -> FloatArray:
    """Normalised tension ``T / (m Omega^2)`` from Eq. (1a).

    Parameters
    ----------
    ell : array_like
        Tether length [length unit L].
    l_ddot : array_like
        d^2 l / dt*^2 [L per unit t*^2].
    theta, theta_dot : array_like
        Libration angle [rad] and its rate [rad per unit t*].

    Returns
    -------
    ndarray
        ``T / (m Omega^2)`` in units of L, i.e. ``T / (m Omega^2 l_ref)`` with ``l_ref`` = 1 L.
        Negative values mean the tether would have to push.
    """
    ell = np.asarray(ell, dtype=float)
    th = np.asarray(theta, dtype=float)
    thd = np.asarray(theta_dot, dtype=float)
    return ell * (thd**2 + 2.0 * thd + GRAVITY_GRADIENT * np.cos(th) ** 2) - np.asarray(l_ddot)


def full_rhs(state: ArrayLike, tension_value: float) -> FloatArray:
    """Right-hand side of the full Eqs. (1) with a given tension, real time t*.

    Parameters
    ----------
    state : array_like, shape (4,)
        ``[l, l_dot, theta, theta_dot]`` [L, L per unit t*, rad, rad per unit t*].
    tension_value : float
        ``T / (m Omega^2)`` [L].

    Returns
    -------
    ndarray, shape (4,)
        Time derivative of ``state``, ``[l_dot, l_ddot, theta_dot, theta_ddot]`` [L per unit
        t*, L per unit t*^2, rad per unit t*, rad per unit t*^2].
    """
    ell, l_dot, th, thd = np.asarray(state, dtype=float)
    l_ddot = ell * (thd**2 + 2.0 * thd + GRAVITY_GRADIENT * np.cos(th) ** 2) - tension_value
    return np.array([l_dot, l_ddot, thd, float(libration_rhs(th, thd, ell, l_dot))])


def control_u(ell: ArrayLike, l_dot: ArrayLike) -> FloatArray:
    """Control variable ``u = 2 l_dot / l`` of Eq. (2).

    Parameters
    ----------
    ell : array_like
        Tether length l [L].
    l_dot : array_like
        dl/dt* [L per unit t*].

    Returns
    -------
    ndarray
        u [per unit t*].
    """
    return 2.0 * np.asarray(l_dot, dtype=float) / np.asarray(ell, dtype=float)


def transformed_libration_rhs(q: ArrayLike, q_prime: ArrayLike, ell: ArrayLike,
                              l_prime: ArrayLike) -> FloatArray:
    """``q''`` from Eq. (5): libration in the transformed time tau (``dt*/dtau = l``, Eq. 4).

    Parameters
    ----------
    q, q_prime : array_like
        Libration angle [rad] and dq/dtau [rad per unit tau].
    ell, l_prime : array_like
        Length [L] and dl/dtau [L per unit tau]; tau has units of t* per L.

    Returns
    -------
    ndarray
        d^2 q / dtau^2 [rad per unit tau^2].
    """
    q = np.asarray(q, dtype=float)
    ell = np.asarray(ell, dtype=float)
    lp = np.asarray(l_prime, dtype=float)
    return -(lp / ell) * np.asarray(q_prime) - GRAVITY_GRADIENT * ell**2 * np.sin(q) * np.cos(q) - (
        2.0 * lp
    )


def performance_integrand(l_dot: ArrayLike, ell: ArrayLike, theta_dot: ArrayLike) -> FloatArray:
    """Integrand of Eq. (6) in real time: ``(l_dot^2 + l^2 theta_dot^2) / 2``.

    Parameters
    ----------
    l_dot : array_like
        dl/dt* [L per unit t*].
    ell : array_like
        Tether length l [L].
    theta_dot : array_like
        dtheta/dt* [rad per unit t*].

    Returns
    -------
    ndarray
        Integrand [L^2 per unit t*^2]; J is its integral over t*.
    """
    return 0.5 * (np.asarray(l_dot) ** 2 + np.asarray(ell) ** 2 * np.asarray(theta_dot) ** 2)


def orbital_plane_xy(ell: ArrayLike, theta: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Subsatellite position in the orbit frame (note's Fig. 3).

    Parameters
    ----------
    ell : array_like
        Tether length l [L].
    theta : array_like
        Libration angle from the local vertical [rad].

    Returns
    -------
    x, y : ndarray
        X along the local vertical (away from Earth) and Y along the orbital velocity [L].
    """
    ell = np.asarray(ell, dtype=float)
    th = np.asarray(theta, dtype=float)
    return ell * np.cos(th), ell * np.sin(th)
