"""Independent validation of a geodesic: re-simulate Eq. (1b) in real time.

The boundary-value solver works in the transformed time tau with the canonical equations. This
module trusts none of that: it takes only the commanded length history of the solution,
``l(t*)`` and ``dl/dt*``, and integrates the real-time libration equation (1b) with
:func:`scipy.integrate.solve_ivp` (DOP853, tight tolerances) from ``theta = theta_dot = 0``.
If the solution is right, the libration ends at ``theta = theta_dot = 0`` at ``t*_f``, and the
performance index integrated along the way, Eq. (6) in real time, equals the solver's J.

The length history is read from the solution's polynomial through its parameter
``s = tau / tau_f``, whose real-time rate ``ds/dt* = 1 / (tau_f l(s))`` (Eq. 4) is integrated
together with (1b); this is the exact inverse of the solution's clock, so no interpolation of
``l`` against t* is introduced. Why not a library: there is none for this check; the
integration itself is SciPy's.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from .._validate import check_range
from ..errors import ConvergenceError
from . import dynamics
from .hamiltonian import control_rate
from .results import GeodesicResult

__all__ = ["RESIM_RTOL", "Resimulation", "resimulate"]

RESIM_RTOL: float = 1e-12
"""Relative and absolute tolerance of the re-simulation (far below any solve tolerance)."""


@dataclass(frozen=True)
class Resimulation:
    """Outcome of :func:`resimulate`.

    Attributes
    ----------
    t_star : ndarray
        Output times (uniform in t*).
    theta, theta_dot : ndarray
        Re-simulated libration [rad] and rate [rad per unit t*].
    theta_end, theta_dot_end : float
        Values at ``t*_f`` (both 0 for an exact geodesic).
    s_end : float
        Clock parameter at ``t*_f`` (1 if the solution's duration is right).
    J : float
        Eq. (6) integrated in real time [L^2].
    path_length : float
        ``int sqrt(l_dot^2 + l^2 theta_dot^2) dt*`` in real time [L].
    max_abs_theta : float
        Largest re-simulated libration [rad].
    max_theta_deviation : float
        Largest ``|theta_resim - q_solver|`` along the path [rad].
    nfev : int
        Right-hand-side evaluations.
    seconds : float
        Wall-clock time [s].
    """

    t_star: NDArray[np.float64]
    theta: NDArray[np.float64]
    theta_dot: NDArray[np.float64]
    theta_end: float
    theta_dot_end: float
    s_end: float
    J: float
    path_length: float
    max_abs_theta: float
    max_theta_deviation: float
    nfev: int
    seconds: float


def resimulate(result: GeodesicResult, *, rtol: float = RESIM_RTOL, n_out: int = 401
               ) -> Resimulation:
    """Integrate Eq. (1b) in real time with the solution's ``l(t*)``.

    Parameters
    ----------
    result : GeodesicResult
        A converged geodesic.
    rtol : float
        Relative (and absolute) tolerance of DOP853 (dimensionless), 1e-14 to 1e-6.
    n_out : int
        Number of output times.

    Returns
    -------
    Resimulation

    Raises
    ------
    ConvergenceError
        If the integrator fails.
    """
    rtol = check_range("rtol", rtol, 1e-14, 1e-6)
    t0 = time.perf_counter()
    tau_f = result.tau_f
    t_f = result.problem.t_f

    def rhs(_t: float, x: NDArray[np.float64]) -> NDArray[np.float64]:
        th, thd, s, _j, _len = x
        y = result.at(min(max(s, 0.0), 1.0))
        l_ = y[2]
        l_dot = float(control_rate(y))
        thdd = float(dynamics.libration_rhs(th, thd, l_, l_dot))
        return np.array([thd, thdd, 1.0 / (tau_f * l_),
                         float(dynamics.performance_integrand(l_dot, l_, thd)),
                         math.hypot(l_dot, l_ * thd)])

    t_eval = np.linspace(0.0, t_f, n_out)
    sol = solve_ivp(rhs, (0.0, t_f), np.zeros(5), method="DOP853", rtol=rtol, atol=rtol,
                    t_eval=t_eval)
    if not sol.success:
        raise ConvergenceError(f"re-simulation failed: {sol.message}", {"status": sol.status})
    th, thd, s, j, length = sol.y
    q_solver = result.at(np.clip(s, 0.0, 1.0))[0]
    return Resimulation(
        t_star=sol.t,
        theta=th,
        theta_dot=thd,
        theta_end=float(th[-1]),
        theta_dot_end=float(thd[-1]),
        s_end=float(s[-1]),
        J=float(j[-1]),
        path_length=float(length[-1]),
        max_abs_theta=float(np.max(np.abs(th))),
        max_theta_deviation=float(np.max(np.abs(th - q_solver))),
        nfev=int(sol.nfev),
        seconds=time.perf_counter() - t0,
    )

