"""The outcome of a geodesic solve: :class:`GeodesicResult` and its diagnostics, and how a
collocation solution becomes one (integrals, output grid, extremes, user units).

Results are returned in the user's length unit (J in L^2, tension in L, see
:func:`gncbench.tether.dynamics.tension`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import dynamics
from ._chebyshev import ChebyshevTrajectory, clenshaw_curtis_integral, read_only
from ._newton import CollocationResult
from .hamiltonian import control_rate, hamiltonian, length_acceleration
from .problem import Formulation, GeodesicProblem, dimensional

__all__ = [
    "FINE_FACTOR",
    "N_OUT",
    "QUADRATURE_FACTOR",
    "GeodesicResult",
    "SolveDiagnostics",
    "package_result",
]


FloatArray = NDArray[np.float64]


N_OUT: int = 201
"""Points of the uniform tau grid on which results are sampled."""


FINE_FACTOR: int = 4
"""The extremes (tension, libration) are searched on a grid this many times finer than the
output grid, then polished between grid points."""


QUADRATURE_FACTOR: int = 4
"""J and the path length are integrated on the solution resampled at this multiple of its
degree (their integrands are not polynomials; 2x already agrees with 4x to 1e-14)."""


@dataclass(frozen=True)
class SolveDiagnostics:
    """How a solve went.

    Attributes
    ----------
    converged : bool
        Always True on a returned result (a failed solve raises ConvergenceError).
    formulation : str
        ``"note"`` or ``"fixed_duration"``.
    tol : float
        Requested relative residual tolerance.
    max_rel_residual : float
        Largest relative residual of the differential equations between the nodes.
    bc_residual : float
        Largest boundary-condition residual (nondimensional).
    hamiltonian_spread : float
        ``max H* - min H*`` over the trajectory (H* is constant on exact solutions) [L^3/tau].
    nodes : int
        Collocation nodes of the final polynomial (degree + 1).
    degrees : tuple of int
        Polynomial degrees tried.
    newton_iterations : int
        Newton iterations in total.
    guess : str
        Where the initial guess came from (``"seed"``, ``"warm"``, ``"line"``, ``"homotopy"``).
    seconds : float
        Wall-clock time [s].
    message : str
        Solver message.
    residuals : tuple of float
        Largest relative ODE residual (dimensionless) at each degree tried where Newton
        converged (the last is ``max_rel_residual``).
    """

    converged: bool
    formulation: str
    tol: float
    max_rel_residual: float
    bc_residual: float
    hamiltonian_spread: float
    nodes: int
    degrees: tuple[int, ...]
    newton_iterations: int
    guess: str
    seconds: float
    message: str
    residuals: tuple[float, ...] = ()


@dataclass(frozen=True)
class GeodesicResult:
    """A converged geodesic trajectory, sampled on a uniform grid of tau.

    Arrays have length :data:`N_OUT`. Lengths are in the unit L of ``problem.l0``.

    Attributes
    ----------
    problem : GeodesicProblem
    tau : ndarray
        Transformed time [t* per L], from 0 to ``tau_f``.
    t_star : ndarray
        Real time ``t* = Omega t``.
    q, p : ndarray
        Libration angle [rad] and ``dq/dtau`` [rad per unit tau].
    length : ndarray
        Tether length l [L].
    p_q, p_p, p_l : ndarray
        Costates (momenta of Eq. (8)) of q, p, l.
    theta_dot : ndarray
        ``dtheta/dt*`` [rad per unit t*].
    l_dot, l_ddot : ndarray
        ``dl/dt*`` [L] and ``d^2l/dt*^2`` [L].
    tension : ndarray
        ``T / (m Omega^2 l_ref)`` from Eq. (1a), ``l_ref`` = 1 L.
    tau_f : float
        Final transformed time.
    t_f : float
        Final real time (equals ``problem.t_f`` to round-off).
    J : float
        Performance index, Eq. (6) [L^2 per unit t*]: the energy form of the path.
    path_length : float
        Length of the path in the orbital plane, ``int |v| dt*`` [L] (by Cauchy-Schwarz
        ``path_length^2 / (2 t*_f) <= J``, with equality only at constant speed).
    p_t : float
        Costate of t* (0 for the note's formulation) [L^2].
    hamiltonian : float
        Mean of H* along the trajectory [L^3 per unit tau].
    max_abs_theta : float
        Largest libration angle [rad].
    tension_min, tension_max : float
        Extremes of the tension [L]; a negative minimum is infeasible for a real tether.
    t_star_tension_min : float
        When the minimum occurs.
    impulse_initial, impulse_final : float
        Tension impulses ``int T dt / (m Omega l_ref)`` [L] needed at ``t* = 0`` and
        ``t*_f`` to jump ``l_dot`` between 0 (rest) and the geodesic's end rates: the note's
        problem fixes l but not ``l_dot`` at the ends, so ``l_dot`` is discontinuous there.
        ``impulse_initial = -l_dot(0+)``, ``impulse_final = l_dot(t*_f-)``; a negative
        impulse is a push the tether cannot give (an ejection or a thruster must).
    diagnostics : SolveDiagnostics
    length_scale : float
        Reference length used inside the solver [L].
    polynomial : ChebyshevTrajectory
        The nondimensional solution in ``s = tau/tau_f`` (for :meth:`at` and warm starts).
    """

    problem: GeodesicProblem
    tau: FloatArray
    t_star: FloatArray
    q: FloatArray
    p: FloatArray
    length: FloatArray
    p_q: FloatArray
    p_p: FloatArray
    p_l: FloatArray
    theta_dot: FloatArray
    l_dot: FloatArray
    l_ddot: FloatArray
    tension: FloatArray
    tau_f: float
    t_f: float
    J: float
    path_length: float
    p_t: float
    hamiltonian: float
    max_abs_theta: float
    tension_min: float
    tension_max: float
    t_star_tension_min: float
    impulse_initial: float
    impulse_final: float
    diagnostics: SolveDiagnostics
    length_scale: float
    polynomial: ChebyshevTrajectory = field(repr=False)

    @property
    def negative_tension(self) -> bool:
        """True if the tether would have to push somewhere (``tension_min < 0``)."""
        return self.tension_min < 0.0

    @property
    def impulsive_push(self) -> bool:
        """True if an end impulse would have to push (negative tension impulse)."""
        return self.impulse_initial < 0.0 or self.impulse_final < 0.0

    def at(self, s: FloatArray | float) -> FloatArray:
        """State ``[q, p, l, t*, p_q, p_p, p_l]`` in user units at ``s = tau/tau_f``.

        Parameters
        ----------
        s : float or ndarray
            Points of [0, 1] (``s = tau / tau_f``, dimensionless).

        Returns
        -------
        ndarray, shape (7,) or (7, k)
            The state at ``s`` in user units (see :func:`~gncbench.tether.problem.dimensional`):
            q [rad], p [rad per unit tau], l [L], t* [-], the costates scaled as L^2, L and L.
        """
        return dimensional(self.polynomial(s), self.length_scale)

    def summary(self) -> dict[str, Any]:
        """The JSON summary of the command line (keys of the architecture page).

        Returns
        -------
        dict
            JSON-ready summary: ``converged``, ``kind``, ``formulation``, the problem
            (``l0``, ``lf`` [L], ``orbits``), ``tau_f`` [t* per L], ``t_f`` [-], ``J`` [L^2
            per unit t*], ``path_length`` [L], ``max_abs_theta_deg`` [deg], the tension range
            ``tension_min``/``tension_max`` [L] and ``negative_tension``, the end rates
            ``l_dot_initial``/``l_dot_final`` [L per unit t*], the impulses [L] and
            ``impulsive_push``, ``hamiltonian`` [L^3 per unit tau], ``p_t`` [L^2], and the
            solver's diagnostics (``nodes``, ``solve_seconds`` [s], ``max_rel_residual``,
            ``newton_iterations``).
        """
        return {
            "converged": True,
            "kind": self.problem.kind,
            "formulation": self.diagnostics.formulation,
            "l0": self.problem.l0,
            "lf": self.problem.lf,
            "orbits": self.problem.orbits,
            "tau_f": self.tau_f,
            "t_f": self.t_f,
            "J": self.J,
            "path_length": self.path_length,
            "max_abs_theta_deg": math.degrees(self.max_abs_theta),
            "tension_min": self.tension_min,
            "tension_max": self.tension_max,
            "negative_tension": self.negative_tension,
            "l_dot_initial": float(self.l_dot[0]),
            "l_dot_final": float(self.l_dot[-1]),
            "impulse_initial": self.impulse_initial,
            "impulse_final": self.impulse_final,
            "impulsive_push": self.impulsive_push,
            "hamiltonian": self.hamiltonian,
            "p_t": self.p_t,
            "nodes": self.diagnostics.nodes,
            "solve_seconds": self.diagnostics.seconds,
            "max_rel_residual": self.diagnostics.max_rel_residual,
            "newton_iterations": self.diagnostics.newton_iterations,
        }


def package_result(problem: GeodesicProblem, formulation: Formulation, tol: float, scale: float,
             res: CollocationResult, label: str, seconds: float) -> GeodesicResult:
    """The :class:`GeodesicResult` of a converged collocation solution, in user units.

    Parameters
    ----------
    problem : GeodesicProblem
        The manoeuvre.
    formulation : {"note", "fixed_duration"}
        Problem solved.
    tol : float
        Tolerance of the solve (dimensionless).
    scale : float
        Reference length of the nondimensionalisation [L].
    res : CollocationResult
        The converged solution (nondimensional).
    label : str
        Where its initial guess came from.
    seconds : float
        Wall-clock time of the solve [s].

    Returns
    -------
    GeodesicResult
        The solution in user units with its derived quantities and diagnostics.
    """
    traj = res.trajectory
    tau_f_nd = float(res.params[0])
    p_t_nd = float(res.params[1]) if formulation == "fixed_duration" else 0.0
    v = traj.values
    # J = 1/2 int l (A^2 + p^2) dtau   (Eq. 6 with l' = l A), spectrally accurate quadrature
    # the integrands are not polynomials (A has p_p p / l; the speed a square root): integrate
    # on the polynomial resampled at 4x the degree, where Clenshaw-Curtis has converged
    vq = traj.resample(QUADRATURE_FACTOR * traj.degree).values
    a_q = control_rate(vq)
    j_nd = 0.5 * tau_f_nd * clenshaw_curtis_integral(vq[2] * (a_q**2 + vq[1] ** 2))
    # speed in the orbital plane sqrt(l_dot^2 + l^2 theta_dot^2) = sqrt(A^2 + p^2), dt* = l dtau
    length_nd = tau_f_nd * clenshaw_curtis_integral(vq[2] * np.sqrt(a_q**2 + vq[1] ** 2))
    h_nodes = hamiltonian(v, p_t_nd)
    # one evaluation on a fine grid that contains the output grid (every FINE_FACTOR-th point);
    # the extremes are searched on the fine grid and polished between its points
    n_fine = FINE_FACTOR * (N_OUT - 1) + 1
    s_fine = np.linspace(0.0, 1.0, n_fine)
    yf = dimensional(traj.uniform(n_fine), scale)
    lddot_f = length_acceleration(yf, p_t_nd * scale**2)
    tens_f = dynamics.tension(yf[2], lddot_f, yf[0], yf[1] / yf[2])
    s = s_fine[::FINE_FACTOR]
    y = yf[:, ::FINE_FACTOR]
    l_ = y[2]
    l_dot = control_rate(y)
    l_ddot = lddot_f[::FINE_FACTOR]
    theta_dot = y[1] / l_
    tens = tens_f[::FINE_FACTOR]

    def extremum_functions(si: FloatArray) -> FloatArray:
        # tension (for its minimum and its maximum) and |q|, from one evaluation of the state
        yi = dimensional(traj(si), scale)
        tens_i = dynamics.tension(yi[2], length_acceleration(yi, p_t_nd * scale**2), yi[0],
                                  yi[1] / yi[2])
        return np.stack([tens_i, tens_i, np.abs(yi[0])])

    (s_min, t_min), (_, t_max), (_, q_max) = _refine_extrema(
        extremum_functions, s_fine, [(tens_f, 1.0), (tens_f, -1.0), (np.abs(yf[0]), -1.0)])
    diag = SolveDiagnostics(
        converged=True,
        formulation=formulation,
        tol=tol,
        max_rel_residual=res.max_rel_residual,
        bc_residual=res.bc_residual,
        hamiltonian_spread=float(np.ptp(h_nodes)) * scale**3,
        nodes=traj.degree + 1,
        degrees=res.degrees,
        newton_iterations=res.newton_iterations,
        guess=label,
        seconds=seconds,
        message=res.message,
        residuals=res.residuals,
    )
    return GeodesicResult(
        problem=problem,
        tau=s * tau_f_nd / scale,
        t_star=y[3],
        q=y[0],
        p=y[1],
        length=l_,
        p_q=y[4],
        p_p=y[5],
        p_l=y[6],
        theta_dot=theta_dot,
        l_dot=l_dot,
        l_ddot=l_ddot,
        tension=tens,
        tau_f=tau_f_nd / scale,
        t_f=float(v[3, -1]),
        J=j_nd * scale**2,
        path_length=length_nd * scale,
        p_t=p_t_nd * scale**2,
        hamiltonian=float(np.mean(h_nodes)) * scale**3,
        max_abs_theta=q_max,
        tension_min=t_min,
        tension_max=t_max,
        t_star_tension_min=float(dimensional(traj(s_min), scale)[3]),
        impulse_initial=-float(l_dot[0]),
        impulse_final=float(l_dot[-1]),
        diagnostics=diag,
        length_scale=scale,
        polynomial=traj,
    )


_STEPS_65 = read_only(np.arange(65.0))


def _refine_extrema(f: Callable[[FloatArray], FloatArray], s_grid: FloatArray,
                    targets: list[tuple[FloatArray, float]]) -> list[tuple[float, float]]:
    """Minima (sign=1) or maxima (sign=-1) of functions on [0, 1], polished between grid points.

    Parameters
    ----------
    f : callable
        ``f(s)`` returns the functions at ``s``, shape ``(len(targets), s.size)`` (row ``j``
        is the function of target ``j``).
    s_grid : ndarray
        The grid on which the functions are known.
    targets : list of (ndarray, float)
        For each function its values on ``s_grid`` and the sign (1: minimum, -1: maximum).

    Returns
    -------
    list of (float, float)
        For each target the location and the value of its extremum.

    Notes
    -----
    For each target a 65-point grid between the neighbours of its best grid point, then the
    vertex of the parabola through the best three points: the error is far below the solve
    tolerance for these smooth (polynomial) histories. All local grids are evaluated in one
    call of ``f``, all vertices in a second one (a call costs more than its points).
    """
    s_locs = []
    for values, sign in targets:
        i = int(np.argmin(sign * values))
        lo, hi = s_grid[max(i - 1, 0)], s_grid[min(i + 1, s_grid.size - 1)]
        s_loc = _STEPS_65 * ((hi - lo) / 64.0) + lo  # np.linspace(lo, hi, 65), its arithmetic
        s_loc[-1] = hi
        s_locs.append(s_loc)
    f_loc = f(np.concatenate(s_locs))
    best: list[tuple[float, float]] = []
    vertices: list[tuple[int, float]] = []  # (target, vertex location)
    for j, ((_, sign), s_loc) in enumerate(zip(targets, s_locs, strict=True)):
        v_loc = sign * f_loc[j, 65 * j : 65 * (j + 1)]
        k = int(np.argmin(v_loc))
        best.append((float(s_loc[k]), float(v_loc[k])))
        if 0 < k < s_loc.size - 1:
            h = s_loc[1] - s_loc[0]
            a, b, c = v_loc[k - 1], v_loc[k], v_loc[k + 1]
            den = a - 2.0 * b + c
            if den > 0.0:
                vertices.append((j, float(s_loc[k] + 0.5 * h * (a - c) / den)))
    if vertices:
        f_v = f(np.array([s_v for _, s_v in vertices]))
        for col, (j, s_v) in enumerate(vertices):
            v_v = float(targets[j][1] * f_v[j, col])
            if v_v < best[j][1]:
                best[j] = (s_v, v_v)
    return [(s_b, sign * v_b) for (s_b, v_b), (_, sign) in zip(best, targets, strict=True)]
