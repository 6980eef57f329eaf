"""Rational-function approximation of tabulated aerodynamic forces (Roger's method).

Roger's approximation (K. L. Roger, AGARD CP-228, 1977) in the Laplace variable nondimensionalised
by the semichord, ``p = s b / U`` (``p = i k`` on the imaginary axis):

    Q(p) ~ A0 + A1 p + A2 p^2 + sum_l A_(l+2) p / (p + gamma_l)

``A0`` is the steady table entry (``k = 0``, matched exactly); ``A1``, ``A2`` and the lag
matrices come from one linear least-squares fit over ``0 < k <= k_max``, the real and imaginary
parts stacked, the same design matrix for every one of the nine entries. Each lag term becomes
one aerodynamic state per generalised coordinate (:mod:`gncbench.flutter.model.plant`). The lag
poles ``gamma_l`` are fixed, spread geometrically over the fitted band (:func:`default_poles`),
and shared by every Mach number, so that the coefficients of a Mach number between two table
entries are the cubic-spline interpolation of the tabulated ones (the least-squares fit is
linear in the data: interpolating coefficients equals fitting interpolated forces).

Fit error (:attr:`RogerFit.errors`): for each entry, the largest deviation over the fitted
``k`` divided by the entry's largest magnitude there; reported per Mach number as the worst
over the entries that act on the structure (rows h and theta).

Karpel's minimum-state method (which fits the lags with fewer states) is not used: with five
lags Roger's fit is within 1 % of every entry's peak up to Mach 0.85 and the plant has 16
states, which every design and study here handles in milliseconds; a minimum-state fit would
make the states less readable (they no longer belong to one lag term each) for no measured
gain.

Hand-written: no maintained Python package fits Roger approximations of generalised forces;
the least squares and the splines are NumPy's and SciPy's.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import CubicSpline

from gncbench._validate import check_int, check_range
from gncbench.flutter.model.aero_tables import AeroTable

__all__ = [
    "DEFAULT_LAGS",
    "K_MAX",
    "RogerFit",
    "default_poles",
    "roger_fit",
    "roger_fit_cached",
]

DEFAULT_LAGS: int = 5
"""Lag terms of the default fit: the fewest whose fit stays within 1 % of each entry's peak
at every Mach number of the table (docs/flutter_plant.md prints the fit error and the flutter
pressure against the direct p-k solution for 1 to 6 lags: with 5, both within 1 %)."""

K_MAX: float = 0.5
"""Largest reduced frequency fitted (-): the table's range; the actuator's 25 Hz lies at
k = 0.1-0.3 over the design points."""


def default_poles(n_lags: int, k_max: float = K_MAX) -> NDArray[np.float64]:
    """Lag poles ``gamma_l`` spread geometrically over ``[0.1 k_max, 1.2 k_max]`` (-).

    Parameters
    ----------
    n_lags : int
        Number of lag terms (>= 0).
    k_max : float
        Largest fitted reduced frequency (-).

    Returns
    -------
    ndarray, shape (n_lags,)
        ``gamma_l`` (-), in units of ``U / b``: empty for no lag, ``0.3 k_max`` for one.
    """
    n = check_int("n_lags", n_lags, 0, 12)
    if n == 0:
        return np.zeros(0)
    if n == 1:
        return np.array([0.3 * k_max])
    return np.geomspace(0.1 * k_max, 1.2 * k_max, n)


def _design(k: NDArray[np.float64], poles: NDArray[np.float64]) -> NDArray[np.float64]:
    """Stacked real/imaginary least-squares columns of A1, A2, A_(l+2) at ``p = i k``."""
    p = 1j * k[:, None]
    cols = np.concatenate([p, p**2, p / (p + poles[None, :])], axis=1)  # (nk, 2+nl)
    return np.concatenate([cols.real, cols.imag], axis=0)


@dataclass(frozen=True, eq=False)
class RogerFit:
    """Roger coefficients of one table at every one of its Mach numbers.

    Attributes
    ----------
    machs : ndarray, shape (n_mach,)
        Mach numbers (-).
    poles : ndarray, shape (n_lags,)
        ``gamma_l`` (-), in units of ``U / b``.
    coefficients : ndarray, shape (n_mach, 3 + n_lags, 3, 3)
        ``A0, A1, A2, A3, ...`` per Mach number, in the units of the table's ``Q``.
    errors : ndarray, shape (n_mach,)
        Worst relative fit error over the structural rows (h, theta) and all columns (-).
    k_max : float
        Largest fitted reduced frequency (-).
    """

    machs: NDArray[np.float64]
    poles: NDArray[np.float64]
    coefficients: NDArray[np.float64]
    errors: NDArray[np.float64]
    k_max: float

    @functools.cached_property
    def _spline(self) -> CubicSpline:
        return CubicSpline(self.machs, self.coefficients, axis=0)

    @property
    def n_lags(self) -> int:
        """Number of lag terms."""
        return int(self.poles.size)

    def at_mach(self, mach: float) -> NDArray[np.float64]:
        """Coefficients at one Mach number, cubic-spline interpolated (shape (3+nl, 3, 3)).

        Parameters
        ----------
        mach : float
            Mach number (-), within the table's range.

        Returns
        -------
        ndarray, shape (3 + n_lags, 3, 3)
            ``A0, A1, A2, A3, ...`` at ``mach``, in the units of the table's ``Q`` (the tabulated
            ones at a table Mach number).
        """
        m = check_range("mach", mach, float(self.machs[0]), float(self.machs[-1]))
        j = np.searchsorted(self.machs, m)
        if j < self.machs.size and self.machs[j] == m:
            return self.coefficients[j]
        return np.asarray(self._spline(m))

    def evaluate(self, mach: float, k: NDArray[np.float64] | float) -> NDArray[np.complex128]:
        """The approximation ``Q(i k)`` at one Mach number (shape (..., 3, 3)).

        Parameters
        ----------
        mach : float
            Mach number (-).
        k : float or ndarray
            Reduced frequencies (-).

        Returns
        -------
        ndarray of complex, shape (..., 3, 3)
            The approximated ``Q(i k)`` (units of the table's ``Q``), the leading shape of ``k``.
        """
        c = self.at_mach(mach)
        p = 1j * np.asarray(k, dtype=float)[..., None, None]
        out = c[0] + c[1] * p + c[2] * p**2
        for j, g in enumerate(self.poles):
            out = out + c[3 + j] * p / (p + g)
        return out


def roger_fit(table: AeroTable, n_lags: int = DEFAULT_LAGS,
              poles: NDArray[np.float64] | None = None, k_max: float = K_MAX) -> RogerFit:
    """Fit Roger's approximation to every Mach number of a table.

    Parameters
    ----------
    table : AeroTable
        Tabulated ``Q(M, k)``.
    n_lags : int
        Number of lag terms (0-12); ignored if ``poles`` is given.
    poles : ndarray, optional
        Lag poles ``gamma_l`` (-), each > 0; default :func:`default_poles`.
    k_max : float
        Largest fitted reduced frequency (-), at most the table's.

    Returns
    -------
    RogerFit
    """
    kk = table.reduced_frequencies
    kmax = check_range("k_max", k_max, float(kk[1]), float(kk[-1]))
    g = default_poles(n_lags, kmax) if poles is None else np.asarray(poles, dtype=float)
    for v in g:
        check_range("poles", v, 0.0, None, lo_open=True)
    use = (kk > 0.0) & (kk <= kmax * (1.0 + 1e-12))
    k = kk[use]
    a = _design(k, g)
    nm = table.machs.size
    coef = np.zeros((nm, 3 + g.size, 3, 3))
    err = np.zeros(nm)
    pinv = np.linalg.pinv(a)
    for i in range(nm):
        q = table.q[i]
        a0 = q[0].real
        rhs = (q[use] - a0).reshape(k.size, 9)
        sol = pinv @ np.concatenate([rhs.real, rhs.imag], axis=0)  # (2+nl, 9)
        coef[i, 0] = a0
        coef[i, 1:] = sol.reshape(2 + g.size, 3, 3)
        fit = (a @ sol)
        dev = fit - np.concatenate([rhs.real, rhs.imag], axis=0)
        dev_c = (dev[: k.size] + 1j * dev[k.size:]).reshape(k.size, 3, 3)
        peak = np.abs(q[kk <= kmax * (1.0 + 1e-12)]).max(axis=0)
        rel = np.abs(dev_c).max(axis=0) / np.where(peak > 0, peak, 1.0)
        err[i] = float(rel[:2].max())
    return RogerFit(table.machs.copy(), g, coef, err, kmax)


@functools.lru_cache(maxsize=16)
def roger_fit_cached(table: AeroTable, n_lags: int = DEFAULT_LAGS) -> RogerFit:
    """:func:`roger_fit` with the default poles, computed once per table and lag count.

    Parameters
    ----------
    table : AeroTable
        Tabulated ``Q(M, k)`` (compared by identity).
    n_lags : int
        Number of lag terms.
    """
    return roger_fit(table, n_lags)
