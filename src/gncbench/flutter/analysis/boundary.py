"""Open-loop flutter boundary and root loci over dynamic pressure.

At a fixed Mach number and speed of sound the plant depends on the dynamic pressure only, and
flutter is where the largest real part of its eigenvalues, ``g(q)``, first crosses zero. The
solver brackets that root on a geometric grid of ``q`` (ratio :data:`BRACKET_RATIO`, every
point evaluated in one batched eigenvalue call), then refines the first sign change with
:func:`scipy.optimize.brentq` to :data:`Q_XTOL_PSF`. ``g`` is continuous in ``q``, so the
bracket always contains a crossing; a lower crossing hidden between two grid points would need
an instability band narrower than 15 % in ``q``, which the root loci of this model never show
(checked in the tests with a ten-times finer grid).

Hand-written rather than taken from a library: python-control has no flutter solver, and the
plant's rational aerodynamics make the flutter problem a plain eigenvalue problem (the direct
p-k solution on the table, :mod:`gncbench.flutter.analysis.pk`, checks it).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq

from gncbench._validate import check_positive
from gncbench.errors import ConvergenceError, InputError
from gncbench.flutter.model.conditions import FlightCondition
from gncbench.flutter.model.plant import plant_matrices
from gncbench.flutter.model.wing import DEFAULT_WING, Wing
from gncbench.units import FT, PSF

__all__ = [
    "BRACKET_RATIO",
    "Q_MAX_PSF",
    "Q_MIN_PSF",
    "Q_XTOL_PSF",
    "FlutterPoint",
    "RootLocus",
    "flutter_boundaries",
    "flutter_boundary",
    "max_real_eigenvalue",
    "root_locus",
]

Q_MIN_PSF: float = 1.0
"""Lowest dynamic pressure of the bracketing grid, psf (the model must be stable there)."""
Q_MAX_PSF: float = 2000.0
"""Highest dynamic pressure searched, psf."""
BRACKET_RATIO: float = 1.15
"""Ratio of successive dynamic pressures of the bracketing grid (-)."""
Q_XTOL_PSF: float = 1e-6
"""Absolute tolerance on the flutter dynamic pressure, psf."""


@dataclass(frozen=True)
class FlutterPoint:
    """The open-loop flutter point of the model at one Mach number.

    Attributes
    ----------
    mach : float
        Mach number (-).
    medium : str
        Test medium.
    speed_of_sound_ftps : float
        Speed of sound, ft/s.
    q_psf : float
        Flutter dynamic pressure, psf.
    freq_hz : float
        Frequency of the critical mode at flutter, Hz (0 for a divergence).
    velocity_ftps : float
        Flutter speed, ft/s.
    density_slugft3 : float
        Density at flutter, slug/ft^3.
    reduced_frequency : float
        ``omega b / V`` at flutter (-).
    kind : str
        ``"flutter"`` (complex pair crossing) or ``"divergence"`` (real root crossing).
    diagnostics : dict
        ``bracket_psf``, ``iterations``, ``residual`` (max real eigenvalue at the root, 1/s),
        ``grid_points``.
    """

    mach: float
    medium: str
    speed_of_sound_ftps: float
    q_psf: float
    freq_hz: float
    velocity_ftps: float
    density_slugft3: float
    reduced_frequency: float
    kind: str
    diagnostics: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class RootLocus:
    """Eigenvalues of the open-loop plant over dynamic pressure at one Mach number.

    Attributes
    ----------
    condition_mach : float
        Mach number (-).
    q_psf : ndarray, shape (n,)
        Dynamic pressures, psf.
    eigenvalues : ndarray of complex, shape (n, n_states)
        Eigenvalues, 1/s, sorted by imaginary part at each ``q``.
    """

    condition_mach: float
    q_psf: NDArray[np.float64]
    eigenvalues: NDArray[np.complex128]


def _check(mach: float, medium: str, speed_of_sound_ftps: float | None) -> FlightCondition:
    # Reuse the validation of FlightCondition (Mach range, medium, speed of sound).
    return FlightCondition(mach=mach, q_psf=1.0, medium=medium,
                           speed_of_sound_ftps=speed_of_sound_ftps)


def max_real_eigenvalue(
    mach: float,
    q_psf: ArrayLike,
    speed_of_sound_ftps: float,
    wing: Wing = DEFAULT_WING,
) -> NDArray[np.float64]:
    """Largest real part of the open-loop eigenvalues, 1/s, at each dynamic pressure.

    Parameters
    ----------
    mach : float
        Mach number (-).
    q_psf : array_like
        Dynamic pressures, psf.
    speed_of_sound_ftps : float
        Speed of sound, ft/s.
    wing : Wing

    Returns
    -------
    ndarray, shape (n_q,)
        Spectral abscissa of the open-loop plant at each pressure (1/s); > 0 is unstable.
    """
    q = np.atleast_1d(np.asarray(q_psf, dtype=float))
    pm = plant_matrices(mach, q * PSF, speed_of_sound_ftps * FT, wing)
    return np.linalg.eigvals(pm.A).real.max(axis=-1)


def _critical_eig(mach: float, q_psf: float, a_ftps: float, wing: Wing) -> complex:
    pm = plant_matrices(mach, q_psf * PSF, a_ftps * FT, wing)
    ev = np.linalg.eigvals(pm.A)
    return complex(ev[int(np.argmax(ev.real))])


def flutter_boundary(
    mach: float,
    *,
    medium: str = "air",
    speed_of_sound_ftps: float | None = None,
    wing: Wing = DEFAULT_WING,
    q_max_psf: float = Q_MAX_PSF,
) -> FlutterPoint:
    """Open-loop flutter point (lowest unstable dynamic pressure) at one Mach number.

    Parameters
    ----------
    mach : float
        Mach number (-), within the subsonic validity range of the model.
    medium : str
        ``"air"`` or ``"r12"``.
    speed_of_sound_ftps : float, optional
        Speed of sound, ft/s; default: the medium's nominal value.
    wing : Wing
        Parameter set.
    q_max_psf : float
        Highest dynamic pressure searched, psf.

    Returns
    -------
    FlutterPoint

    Raises
    ------
    InputError
        Mach outside the validity range, non-positive speed of sound, unknown medium.
    ConvergenceError
        If the model is unstable at the lowest pressure or stable up to ``q_max_psf``.

    Examples
    --------
    >>> fp = flutter_boundary(0.5)
    >>> 120 < fp.q_psf < 170, 4.0 < fp.freq_hz < 4.8
    (True, True)
    """
    fc = _check(mach, medium, speed_of_sound_ftps)
    q_max = check_positive("q_max_psf", q_max_psf)
    if q_max <= Q_MIN_PSF:
        raise InputError("q_max_psf", q_max_psf, f"> {Q_MIN_PSF:g}")
    a_ftps = float(fc.speed_of_sound_ftps)  # type: ignore[arg-type]
    npts = math.ceil(math.log(q_max / Q_MIN_PSF) / math.log(BRACKET_RATIO)) + 1
    grid = np.geomspace(Q_MIN_PSF, q_max, npts)
    g = max_real_eigenvalue(fc.mach, grid, a_ftps, wing)
    diag: dict[str, Any] = {"grid_points": npts}
    if g[0] >= 0.0:
        raise ConvergenceError(
            f"model already unstable at q = {Q_MIN_PSF:g} psf (Mach {fc.mach:g})",
            {**diag, "max_real_eig_at_qmin": float(g[0])},
        )
    up = np.nonzero(g >= 0.0)[0]
    if up.size == 0:
        raise ConvergenceError(
            f"no open-loop instability up to q = {q_max:g} psf (Mach {fc.mach:g})",
            {**diag, "max_real_eig_at_qmax": float(g[-1])},
        )
    i = int(up[0])
    lo, hi = float(grid[i - 1]), float(grid[i])

    def f(qq: float) -> float:
        return float(max_real_eigenvalue(fc.mach, qq, a_ftps, wing)[0])

    qf, res = brentq(f, lo, hi, xtol=Q_XTOL_PSF, full_output=True, disp=False)
    if not res.converged:
        raise ConvergenceError(
            f"brentq did not converge for Mach {fc.mach:g}",
            {**diag, "bracket_psf": [lo, hi], "iterations": res.iterations, "flag": res.flag},
        )
    ev = _critical_eig(fc.mach, qf + 2.0 * Q_XTOL_PSF, a_ftps, wing)
    omega = abs(ev.imag)
    kind = "flutter" if omega > 1e-6 else "divergence"
    at = FlightCondition(fc.mach, qf, fc.medium, a_ftps)
    diag.update(bracket_psf=[lo, hi], iterations=int(res.iterations), residual=f(qf))
    return FlutterPoint(
        mach=fc.mach,
        medium=fc.medium,
        speed_of_sound_ftps=a_ftps,
        q_psf=float(qf),
        freq_hz=omega / (2.0 * math.pi) if kind == "flutter" else 0.0,
        velocity_ftps=at.velocity_ftps,
        density_slugft3=at.density_slugft3,
        reduced_frequency=omega * wing.geometry().semichord / at.velocity,
        kind=kind,
        diagnostics=diag,
    )


def flutter_boundaries(
    machs: Sequence[float] | ArrayLike,
    *,
    medium: str = "air",
    speed_of_sound_ftps: float | None = None,
    wing: Wing = DEFAULT_WING,
) -> tuple[FlutterPoint, ...]:
    """:func:`flutter_boundary` at each Mach number of ``machs``.

    Parameters
    ----------
    machs : sequence of float
        Mach numbers (-).
    medium : str
        ``"air"`` or ``"r12"`` (the same for all).
    speed_of_sound_ftps : float, optional
        Speed of sound, ft/s (the same for all); default: the medium's nominal value.
    wing : Wing
        Parameter set.

    Returns
    -------
    tuple of FlutterPoint
    """
    return tuple(
        flutter_boundary(float(m), medium=medium, speed_of_sound_ftps=speed_of_sound_ftps,
                         wing=wing)
        for m in np.atleast_1d(np.asarray(machs, dtype=float))
    )


def root_locus(
    mach: float,
    q_psf: ArrayLike,
    *,
    medium: str = "air",
    speed_of_sound_ftps: float | None = None,
    wing: Wing = DEFAULT_WING,
) -> RootLocus:
    """Open-loop eigenvalues over dynamic pressure at one Mach number.

    Parameters
    ----------
    mach : float
        Mach number (-).
    q_psf : array_like
        Dynamic pressures, psf, each > 0.
    medium, speed_of_sound_ftps, wing
        As in :func:`flutter_boundary`.

    Returns
    -------
    RootLocus
    """
    fc = _check(mach, medium, speed_of_sound_ftps)
    q = np.atleast_1d(np.asarray(q_psf, dtype=float))
    for v in q:
        check_positive("q_psf", v)
    pm = plant_matrices(fc.mach, q * PSF, fc.speed_of_sound, wing)
    ev = np.linalg.eigvals(pm.A)
    order = np.argsort(ev.imag, axis=-1, kind="stable")
    return RootLocus(condition_mach=fc.mach, q_psf=q,
                     eigenvalues=np.take_along_axis(ev, order, axis=-1))
