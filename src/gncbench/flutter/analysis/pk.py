"""Direct frequency-domain flutter solution (p-k method) on the tabulated forces ``Q(k)``.

An independent check of the state-space model: it uses the doublet-lattice table itself, not
its rational approximation. At one Mach number the table is interpolated in Mach (cubic
spline over the table's Mach numbers) and in reduced frequency (cubic spline over its ``k``);
with the control surface held (open loop) the two structural coordinates obey Hassig's p-k
equation

    [M s^2 + (C - q (b/V) Q_I(k) / k) s + K - q Q_R(k)] x = 0,   k = Im(s) b / V,

iterated on ``k`` for the flutter mode (the one that starts at the wind-off pitch frequency),
which is exact where ``Re(s) = 0``. The flutter pressure is the root of ``Re(s)(q)`` found by
:func:`scipy.optimize.brentq`. The ``kappa`` section factor and the structural parameters are
those of the :class:`~gncbench.flutter.model.wing.Wing`.

Hand-written: no maintained Python package solves p-k flutter on a given ``Q(k)`` table; the
splines and the root finder are SciPy's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.optimize import brentq

from gncbench.errors import ConvergenceError
from gncbench.flutter.model.aero_tables import AeroTable, table_for
from gncbench.flutter.model.wing import DEFAULT_WING, Wing
from gncbench.units import FT, PSF

__all__ = ["PkFlutterPoint", "pk_flutter", "table_at_mach"]


@dataclass(frozen=True)
class PkFlutterPoint:
    """Flutter point of the p-k solution.

    Attributes
    ----------
    mach : float
        Mach number (-).
    speed_of_sound_ftps : float
        Speed of sound, ft/s.
    q_psf : float
        Flutter dynamic pressure, psf.
    freq_hz : float
        Flutter frequency, Hz.
    reduced_frequency : float
        ``omega b / V`` at flutter (-).
    """

    mach: float
    speed_of_sound_ftps: float
    q_psf: float
    freq_hz: float
    reduced_frequency: float


def table_at_mach(table: AeroTable, mach: float) -> CubicSpline:
    """``Q(k)`` of a table at one Mach number as a cubic spline in ``k``.

    Parameters
    ----------
    table : AeroTable
        Tabulated forces.
    mach : float
        Mach number (-), within the table's range.

    Returns
    -------
    scipy.interpolate.CubicSpline
        Complex ``(3, 3)`` values for real ``k``.
    """
    if table.machs.size > 1:
        qm = CubicSpline(table.machs, table.q, axis=0)(mach)
    else:
        qm = table.q[0]
    return CubicSpline(table.reduced_frequencies, qm, axis=0)


def _mode(q_pa: float, mach: float, v: float, wing: Wing, spline: CubicSpline,
          k0: float) -> tuple[complex, float]:
    b = wing.geometry().semichord
    m, c, kk = wing.structural_matrices()
    kap = wing.aero.section_factor
    k = k0
    s_root = complex(0.0, k0 * v / b)
    for _ in range(100):
        kq = max(k, 1e-6)
        qk = kap * spline(kq)[:2, :2]
        damp = c - q_pa * (b / v) * qk.imag / kq
        stiff = kk - q_pa * qk.real
        minv = np.linalg.inv(m)
        a = np.block([[np.zeros((2, 2)), np.eye(2)], [-minv @ stiff, -minv @ damp]])
        ev = np.linalg.eigvals(a)
        ev = ev[ev.imag > 0]
        s_new = complex(ev[np.argmin(np.abs(ev - s_root))])
        k_new = s_new.imag * b / v
        if abs(k_new - k) < 1e-10:
            return s_new, k_new
        s_root, k = s_new, k_new
    raise ConvergenceError("p-k iteration on k did not converge", {"k": k, "mach": mach})


def pk_flutter(mach: float, speed_of_sound_ftps: float, wing: Wing = DEFAULT_WING, *,
               table: AeroTable | None = None, q_lo_psf: float = 20.0,
               q_hi_psf: float = 600.0) -> PkFlutterPoint:
    """Flutter point of the pitch-origin mode by the p-k method on ``Q(k)``.

    Parameters
    ----------
    mach : float
        Mach number (-), within the table's range.
    speed_of_sound_ftps : float
        Speed of sound, ft/s.
    wing : Wing
        Structure and ``section_factor``.
    table : AeroTable, optional
        Default: the wing geometry's table.
    q_lo_psf, q_hi_psf : float
        Bracket of the flutter pressure, psf.

    Returns
    -------
    PkFlutterPoint

    Raises
    ------
    ConvergenceError
        If the bracket does not contain a sign change of the mode's damping.
    """
    tab = table_for(wing.geometry()) if table is None else table
    spline = table_at_mach(tab, mach)
    v = mach * speed_of_sound_ftps * FT
    b = wing.geometry().semichord
    kt = wing.stiffnesses()[1]
    k0 = math.sqrt(kt / wing.data.inertia_pitch) * b / v

    def g(q_psf: float) -> float:
        return _mode(q_psf * PSF, mach, v, wing, spline, k0)[0].real

    glo, ghi = g(q_lo_psf), g(q_hi_psf)
    if glo >= 0.0 or ghi <= 0.0:
        raise ConvergenceError("no flutter of the pitch mode in the bracket",
                               {"g_lo": glo, "g_hi": ghi, "mach": mach})
    qf = float(brentq(g, q_lo_psf, q_hi_psf, xtol=1e-8))
    s_root, k = _mode(qf * PSF, mach, v, wing, spline, k0)
    return PkFlutterPoint(float(mach), float(speed_of_sound_ftps), qf,
                          s_root.imag / (2 * math.pi), float(k))
