"""A classical tension-control law simulated on the full equations of motion (1a), (1b).

For comparison with the geodesic: the tether length follows a commanded profile through a
tension law of the Rupp type (linear feedback of the length error and the length-rate error
around the gravity-gradient equilibrium tension ``3 Omega^2 l``; Rupp, NASA TM X-64963, 1975),
here with a feed-forward of the profile's acceleration::

    T / (m Omega^2) = 3 l - l_r'' + k_p (l - l_r) + k_d (l' - l_r')

The commanded profile is exponential in length (constant ``d ln l / dt*`` in the middle of the
manoeuvre), as the classical exponential deployment laws, made to start and stop at rest by
a cycloidal clock: ``l_r = l0 (lf/l0)^sigma(t*/t*_f)``, ``sigma(x) = x - sin(2 pi x)/(2 pi)``.
Libration is not fed back, so unlike the geodesic this law does not bring theta back to 0;
the comparison reports the final libration, the length error, the peak libration, the
tension range and J of Eq. (6).

Why hand-written: the law is the object of study; the integration is SciPy's ``solve_ivp``.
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

__all__ = ["DEFAULT_DAMPING", "DEFAULT_OMEGA_N", "LawResult", "TensionLaw", "simulate_law"]

DEFAULT_OMEGA_N: float = 3.0
"""Natural frequency of the length loop [per unit t*]: chosen here (not from a source), three
times the orbital rate, fast enough to follow a one-orbit profile within a few per cent."""
DEFAULT_DAMPING: float = 1.0
"""Damping ratio of the length loop: critical, chosen here (no overshoot in length)."""
LAW_RTOL: float = 1e-10
"""Integration tolerance of the closed-loop simulation."""


@dataclass(frozen=True)
class TensionLaw:
    """Rupp-type length/length-rate tension law with an exponential length profile.

    Attributes
    ----------
    l0, lf : float
        Initial and final length [L].
    orbits : float
        Duration of the profile [orbits].
    omega_n : float
        Natural frequency of the length loop [per unit t*]; ``k_p = omega_n^2``.
    damping : float
        Damping ratio; ``k_d = 2 damping omega_n``.
    """

    l0: float = 1.0
    lf: float = 10.0
    orbits: float = 1.0
    omega_n: float = DEFAULT_OMEGA_N
    damping: float = DEFAULT_DAMPING

    def __post_init__(self) -> None:
        dynamics.check_lengths(self.l0, self.lf)  # the same ranges as the geodesic solve
        check_range("orbits", self.orbits, *dynamics.ORBITS_RANGE)
        check_range("omega_n", self.omega_n, 0.0, 100.0, lo_open=True)
        check_range("damping", self.damping, 0.0, 10.0)

    @property
    def t_f(self) -> float:
        """Duration in normalised time t* = Omega t (rad)."""
        return dynamics.ORBIT * self.orbits

    def reference(self, t: float) -> tuple[float, float, float]:
        """Commanded ``(l_r, l_r', l_r'')`` at time ``t`` (held constant after ``t*_f``).

        Parameters
        ----------
        t : float
            Normalised time t* = Omega t (rad).

        Returns
        -------
        l_r : float
            Commanded length [L].
        l_r_dot : float
            Its rate dl_r/dt* [L per unit t*].
        l_r_ddot : float
            Its acceleration d^2 l_r/dt*^2 [L per unit t*^2].
        """
        x = min(max(t / self.t_f, 0.0), 1.0)
        c = math.log(self.lf / self.l0)
        sig = x - math.sin(2.0 * math.pi * x) / (2.0 * math.pi)
        dsig = (1.0 - math.cos(2.0 * math.pi * x)) / self.t_f
        ddsig = 2.0 * math.pi * math.sin(2.0 * math.pi * x) / self.t_f**2
        if t > self.t_f:
            dsig = ddsig = 0.0
        lr = self.l0 * math.exp(c * sig)
        return lr, lr * c * dsig, lr * (c * ddsig + (c * dsig) ** 2)

    def tension(self, t: float, ell: float, l_dot: float) -> float:
        """Commanded ``T / (m Omega^2)`` [L].

        Parameters
        ----------
        t : float
            Normalised time t* = Omega t (rad).
        ell : float
            Tether length [L].
        l_dot : float
            Length rate dl/dt* [L per unit t*].

        Returns
        -------
        float
            Commanded tension ``T / (m Omega^2)`` [L]; negative values would need a push.
        """
        lr, lrd, lrdd = self.reference(t)
        kp, kd = self.omega_n**2, 2.0 * self.damping * self.omega_n
        return 3.0 * ell - lrdd + kp * (ell - lr) + kd * (l_dot - lrd)


@dataclass(frozen=True)
class LawResult:
    """Closed-loop simulation of a :class:`TensionLaw` on Eqs. (1).

    Attributes
    ----------
    t_star, length, l_dot, theta, theta_dot, tension : ndarray
        Histories (real time; L; L per t*; rad; rad per t*; ``T/(m Omega^2)`` in L).
    theta_end_deg, theta_dot_end : float
        Libration at ``t*_f`` [deg] and its rate [rad per t*].
    length_error : float
        ``l(t*_f) - lf`` [L].
    max_abs_theta_deg : float
        Peak libration [deg].
    tension_min, tension_max : float
        Extremes of the commanded tension [L]; negative is infeasible.
    J : float
        Eq. (6) [L^2].
    seconds : float
        Wall-clock time [s].
    """

    t_star: NDArray[np.float64]
    length: NDArray[np.float64]
    l_dot: NDArray[np.float64]
    theta: NDArray[np.float64]
    theta_dot: NDArray[np.float64]
    tension: NDArray[np.float64]
    theta_end_deg: float
    theta_dot_end: float
    length_error: float
    max_abs_theta_deg: float
    tension_min: float
    tension_max: float
    J: float
    seconds: float

    @property
    def feasible(self) -> bool:
        """Whether the commanded tension stays non-negative (a tether cannot push)."""
        return self.tension_min >= 0.0


def simulate_law(law: TensionLaw, *, n_out: int = 401) -> LawResult:
    """Simulate the full Eqs. (1) under ``law`` for its duration, from rest on the vertical.

    Parameters
    ----------
    law : TensionLaw
        The law and its profile.
    n_out : int
        Number of output times.

    Returns
    -------
    LawResult

    Raises
    ------
    ConvergenceError
        If the integration fails (e.g. the tether length collapses).
    """
    t0 = time.perf_counter()

    def rhs(t: float, x: NDArray[np.float64]) -> NDArray[np.float64]:
        ten = law.tension(t, x[0], x[1])
        d = dynamics.full_rhs(x[:4], ten)
        return np.append(d, float(dynamics.performance_integrand(x[1], x[0], x[3])))

    def collapse(_t: float, x: NDArray[np.float64]) -> float:
        return x[0] - 1e-6 * min(law.l0, law.lf)

    collapse.terminal = True  # type: ignore[attr-defined]
    t_eval = np.linspace(0.0, law.t_f, n_out)
    sol = solve_ivp(rhs, (0.0, law.t_f), np.array([law.l0, 0.0, 0.0, 0.0, 0.0]),
                    method="DOP853", rtol=LAW_RTOL, atol=LAW_RTOL * min(law.l0, law.lf),
                    t_eval=t_eval, events=collapse)
    if not sol.success or sol.t[-1] < law.t_f:
        raise ConvergenceError("closed-loop simulation failed", {"message": sol.message})
    l_, ld, th, thd, j = sol.y
    ten = np.array([law.tension(t, a, b) for t, a, b in zip(sol.t, l_, ld, strict=True)])
    return LawResult(
        t_star=sol.t, length=l_, l_dot=ld, theta=th, theta_dot=thd, tension=ten,
        theta_end_deg=math.degrees(th[-1]), theta_dot_end=float(thd[-1]),
        length_error=float(l_[-1] - law.lf), max_abs_theta_deg=math.degrees(np.max(np.abs(th))),
        tension_min=float(ten.min()), tension_max=float(ten.max()), J=float(j[-1]),
        seconds=time.perf_counter() - t0,
    )
