"""Classical references of unsteady and steady aerodynamics that the doublet-lattice model is
checked against (tests and ``docs/flutter_plant.md``); the plant does not use them.

* :func:`theodorsen` -- Theodorsen's lift-deficiency function
  ``C(k) = H1(k) / (H1(k) + i H0(k))`` with Hankel functions of the second kind
  (T. Theodorsen, NACA Report 496, 1935), evaluated with :func:`scipy.special.hankel2`.
* :func:`prandtl_glauert_beta` and :func:`lift_curve_slope` -- compressibility and finite span
  of the steady lift-curve slope: the Helmbold equation with its Prandtl-Glauert extension
  (USAF DATCOM, wing lift-curve slope),
  ``CL_alpha = 2 pi A / (2 + sqrt(A**2 beta**2 / kappa**2 + 4))``. For a wall-mounted wing the
  effective aspect ratio is twice the geometric one (the wall is a reflection plane).

Hand-written: a few lines each; the Hankel functions come from SciPy.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import special

from gncbench._validate import check_positive

__all__ = ["lift_curve_slope", "prandtl_glauert_beta", "theodorsen"]


def theodorsen(k: ArrayLike) -> NDArray[np.complex128]:
    """Theodorsen's function ``C(k) = F + iG`` at reduced frequency ``k = omega b / V``.

    Parameters
    ----------
    k : array_like
        Reduced frequency (-), >= 0. ``C(0) = 1`` (the limit).

    Returns
    -------
    complex or ndarray of complex
        ``C(k)`` (-), of the shape of ``k`` (a complex for a scalar ``k``).

    Examples
    --------
    >>> c = theodorsen(0.1)
    >>> round(c.real, 4), round(c.imag, 4)
    (0.8319, -0.1723)
    """
    kk = np.atleast_1d(np.asarray(k, dtype=float))
    if np.any(kk < 0) or not np.all(np.isfinite(kk)):
        raise ValueError("reduced frequency k must be finite and >= 0")
    out = np.ones(kk.shape, dtype=complex)
    nz = kk > 0
    h1 = special.hankel2(1, kk[nz])
    h0 = special.hankel2(0, kk[nz])
    out[nz] = h1 / (h1 + 1j * h0)
    return out.reshape(np.shape(k)) if np.ndim(k) else complex(out[0])  # type: ignore[return-value]


def prandtl_glauert_beta(mach: ArrayLike) -> NDArray[np.float64]:
    """Prandtl-Glauert factor ``beta = sqrt(1 - M**2)`` (-), for ``0 <= M < 1``.

    Parameters
    ----------
    mach : array_like
        Mach number(s) (-), subsonic: ``0 <= mach < 1``.

    Returns
    -------
    ndarray
        ``sqrt(1 - mach**2)``, in (0, 1] (-), of the shape of ``mach``.
    """
    m = np.asarray(mach, dtype=float)
    if np.any(m < 0) or np.any(m >= 1):
        raise ValueError("Prandtl-Glauert needs 0 <= M < 1 (subsonic)")
    return np.sqrt(1.0 - m * m)


def lift_curve_slope(
    mach: ArrayLike, aspect_ratio: float = math.inf, section_efficiency: float = 1.0
) -> NDArray[np.float64]:
    """Lift-curve slope of an unswept wing, per radian (Helmbold-Diederich, DATCOM 4.1.3.2).

    ``CL_alpha = 2 pi A / (2 + sqrt(A**2 beta**2 / kappa**2 + 4))``; for ``A -> inf`` it is the
    Prandtl-Glauert section slope ``2 pi kappa / beta``.

    Parameters
    ----------
    mach : array_like
        Mach number (-), subsonic.
    aspect_ratio : float
        Effective aspect ratio (-), > 0; ``math.inf`` for two-dimensional flow.
    section_efficiency : float
        ``kappa``: section lift slope over its thin-airfoil value ``2 pi / beta`` (-).

    Returns
    -------
    ndarray
        Lift-curve slope, 1/rad.

    Examples
    --------
    >>> round(float(lift_curve_slope(0.0, 4.0)), 4)   # 2 pi 4 / (2 + sqrt(20))
    3.8832
    """
    beta = prandtl_glauert_beta(mach)
    kappa = check_positive("section_efficiency", section_efficiency)
    if math.isinf(aspect_ratio):
        return 2.0 * math.pi * kappa / beta
    ar = check_positive("aspect_ratio", aspect_ratio)
    return 2.0 * math.pi * ar / (2.0 + np.sqrt(ar**2 * beta**2 / kappa**2 + 4.0))


