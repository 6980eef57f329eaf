"""The geodesic deployment/retrieval boundary-value problem, and the design map.

Problem (note, Secs. IV-V; ``docs/tether.md``): minimise J, Eq. (6), subject to the libration
equation (5) in the transformed time tau, from ``(q, q', l) = (0, 0, l0)`` to ``(0, 0, lf)``.
The note fixes tau_f by hand; here the real time ``t*`` is a state (``t*' = l``, Eq. 4) and
``tau_f`` an unknown parameter, with ``t*(0) = 0`` and ``t*(tau_f) = t*_f``, so the requested
duration is met exactly. Two formulations are solved:

``"note"``
    The note's: the canonical equations (10) for a fixed tau_f; tau_f is then the one whose
    geodesic lasts t*_f. The costate of t* is zero and H* is a nonzero constant.
``"fixed_duration"``
    The true fixed-duration optimum: Pontryagin's principle with the state t* adds a constant
    costate ``p_t`` (an unknown), and the free tau_f adds ``H* = 0``. Its J is never larger.

The independent variable is ``s = tau / tau_f`` in [0, 1]. Internally lengths are divided by a
reference length (``l0`` unless asked otherwise) so that every unknown is of order one; the
results are returned in the user's length unit (J in L^2, tension in L, see
:func:`gncbench.tether.dynamics.tension`).

Why hand-written: the collocation solver is :mod:`gncbench.tether._spectral` (why is said
there); this module states the problem, its boundary conditions and Jacobians, the initial
guesses and continuation.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from functools import lru_cache
from importlib import resources
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray
from threadpoolctl import ThreadpoolController

from .._validate import check_choice, check_positive, check_range
from ..errors import ConvergenceError, InputError
from . import dynamics
from ._spectral import (
    ChebyshevTrajectory,
    CollocationResult,
    _lobatto_data,
    _read_only,
    solve_collocation,
)
from .hamiltonian import (
    canonical_rhs,
    canonical_rhs_and_jacobian,
    control_rate,
    hamiltonian,
    hamiltonian_gradient,
    length_acceleration,
)

__all__ = [
    "DEFAULT_TOL",
    "DesignMap",
    "GeodesicProblem",
    "GeodesicResult",
    "SolveDiagnostics",
    "deployment",
    "design_map",
    "fixed_duration_optimum",
    "retrieval",
    "solve_geodesic",
    "with_tol",
]

FloatArray = NDArray[np.float64]
Formulation = Literal["note", "fixed_duration"]

DEFAULT_TOL: float = 1e-8
"""Default relative residual tolerance (the one of the performance comparison)."""
TOL_RANGE: tuple[float, float] = (1e-10, 1e-3)
"""Allowed tolerances: below 1e-10 the round-off of the spectral derivative (about
n^2 eps ~ 1e-11 at degree 65, measured) dominates the residual test; above 1e-3 the
trajectory is not worth calling a solution."""
RATIO_RANGE = dynamics.RATIO_RANGE
"""Allowed length ratios lf / l0 (beyond, the polynomial degree needed exceeds the cap)."""
ORBITS_RANGE = dynamics.ORBITS_RANGE
"""Allowed durations [orbits]."""
LENGTH_RANGE = dynamics.LENGTH_RANGE
"""Allowed lengths l0, lf in the user's unit (see :data:`dynamics.LENGTH_RANGE`)."""
N_OUT: int = 201
"""Points of the uniform tau grid on which results are sampled."""
FINE_FACTOR: int = 4
"""The extremes (tension, libration) are searched on a grid this many times finer than the
output grid, then polished between grid points."""
SEED_FILE: str = "tether_seed.csv"
"""Packaged nondimensional deployment geodesic (ratio 10, one orbit) used as initial guess;
regenerate with ``python -m gncbench.tether._seed`` (a test checks it is current)."""


@dataclass(frozen=True)
class GeodesicProblem:
    """A deployment or retrieval manoeuvre.

    Attributes
    ----------
    l0, lf : float
        Initial and final tether length [any length unit L, within LENGTH_RANGE (1e-6 to
        1e9), lf != l0, lf / l0 within RATIO_RANGE (1/1000 to 1000)].
    orbits : float
        Duration in orbits; ``t*_f = 2 pi orbits``.
    """

    l0: float = 1.0
    lf: float = 10.0
    orbits: float = 1.0

    def __post_init__(self) -> None:
        l0, lf = dynamics.check_lengths(self.l0, self.lf)
        orbits = check_range("orbits", self.orbits, *ORBITS_RANGE)
        object.__setattr__(self, "l0", l0)
        object.__setattr__(self, "lf", lf)
        object.__setattr__(self, "orbits", orbits)

    @property
    def ratio(self) -> float:
        """Length ratio ``lf / l0``."""
        return self.lf / self.l0

    @property
    def t_f(self) -> float:
        """Duration in normalised time ``t*_f = Omega t_f``."""
        return dynamics.ORBIT * self.orbits

    @property
    def kind(self) -> str:
        """``"deployment"`` if the tether gets longer, else ``"retrieval"``."""
        return "deployment" if self.lf > self.l0 else "retrieval"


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
        """State ``[q, p, l, t*, p_q, p_p, p_l]`` in user units at ``s = tau/tau_f``."""
        return _dimensional(self.polynomial(s), self.length_scale)

    def summary(self) -> dict[str, Any]:
        """The JSON summary of the command line (keys of the architecture page)."""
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


# ----------------------------------------------------------------------------------------
# nondimensional scaling: value = nondimensional value * L**power, L the reference length
# (tau = tau_nd / L, so p = dq/dtau = L p_nd; costates follow from J = L^2 J_nd)
_SCALE_POWERS = np.array([0.0, 1.0, 1.0, 0.0, 2.0, 1.0, 1.0])


def _dimensional(y_nd: FloatArray, scale: float) -> FloatArray:
    f = scale**_SCALE_POWERS
    return y_nd * (f[:, None] if y_nd.ndim == 2 else f)


# ----------------------------------------------------------------------------------------
# boundary-value problem in s = tau / tau_f (nondimensional)
def _make_bvp(
    l0: float, lf: float, t_f: float, formulation: Formulation
) -> tuple[Callable[..., Any], Callable[..., Any], Callable[..., Any], Callable[..., Any]]:
    fixed = formulation == "fixed_duration"
    n_bc = 9 if fixed else 8
    ja = np.zeros((n_bc, 7))
    jb = np.zeros((n_bc, 7))
    for i in range(4):  # q, p, l, t* at s = 0 and q, p, l, t* at s = 1
        ja[i, i] = 1.0
        jb[4 + i, i] = 1.0
    jp = np.zeros((n_bc, 2 if fixed else 1))

    def fun(_s: FloatArray, y: FloatArray, par: FloatArray) -> FloatArray:
        return par[0] * canonical_rhs(y, par[1] if fixed else 0.0)

    def jac(_s: FloatArray, y: FloatArray, par: FloatArray) -> tuple[FloatArray, FloatArray]:
        p_t = par[1] if fixed else 0.0
        f, dfdy = canonical_rhs_and_jacobian(y, p_t)
        dfdp = np.zeros((7, par.size, y.shape[1]))
        dfdp[:, 0, :] = f
        if fixed:
            dfdp[6, 1, :] = -par[0]
        dfdy *= par[0]  # in place: one (7, 7, m) array fewer
        return dfdy, dfdp

    def bc(ya: FloatArray, yb: FloatArray, par: FloatArray) -> FloatArray:
        r = [ya[0], ya[1], ya[2] - l0, ya[3], yb[0], yb[1], yb[2] - lf, yb[3] - t_f]
        if fixed:
            r.append(float(hamiltonian(yb, par[1])))
        return np.array(r)

    def bc_jac(ya: FloatArray, yb: FloatArray, par: FloatArray
               ) -> tuple[FloatArray, FloatArray, FloatArray]:
        if not fixed:
            return ja, jb, jp
        jb2 = jb.copy()
        jb2[8] = hamiltonian_gradient(yb, par[1])
        jp2 = jp.copy()
        jp2[8, 1] = yb[2]  # dH/dp_t = l
        return ja, jb2, jp2

    return fun, jac, bc, bc_jac


# ----------------------------------------------------------------------------------------
# initial guesses
@lru_cache(maxsize=1)
def _seed() -> tuple[FloatArray, float, float, float]:
    """Packaged seed: (values at Chebyshev points, tau_f, ratio, orbits), read-only."""
    text = resources.files("gncbench").joinpath("data", SEED_FILE).read_text(encoding="utf-8")
    meta = {}
    for line in text.splitlines():
        if line.startswith("# ") and "=" in line:
            k, v = line[2:].split("=", 1)
            meta[k.strip()] = float(v)
    arr = np.loadtxt(text.splitlines(), delimiter=",", comments="#")
    values = np.ascontiguousarray(arr[:, 1:].T)
    values.setflags(write=False)
    return values, meta["tau_f"], meta["ratio"], meta["orbits"]


def _mirror(values: FloatArray, t_f: float) -> FloatArray:
    """Time-reversal + reflection symmetry (deployment <-> retrieval), nondimensional.

    ``(q, p, l, t*, p_q, p_p, p_l)(s) -> (-q, p, l, t*_f - t*, p_q, -p_p, -p_l)(1 - s)``;
    the Chebyshev points are symmetric, so reversing s reverses the columns.
    """
    v = values[:, ::-1].copy()
    v[0] *= -1.0
    v[3] = t_f - v[3]
    v[5] *= -1.0
    v[6] *= -1.0
    return v


def _guess_from_seed(ratio: float, t_f: float, degree: int | None) -> tuple[ChebyshevTrajectory,
                                                                            FloatArray]:
    """Map the seed geodesic (ratio 10, one orbit) to ``ratio`` (< 1: retrieval) and ``t_f``.

    Lengths are mapped in the logarithm (``l -> l^(ln r / ln r_seed)``), time and the
    transformed time are stretched by ``t_f / t_seed``, angles and costates scaled by the
    mean log-rate ``ln r / t_f`` relative to the seed's. Exact for the seed's own problem.
    """
    values, tau_seed, r_seed, orb_seed = _seed()
    t_seed = dynamics.ORBIT * orb_seed
    deploy_ratio = ratio if ratio > 1.0 else 1.0 / ratio
    k = math.log(deploy_ratio) / math.log(r_seed)
    c = t_f / t_seed
    v = np.array(values, dtype=float)
    if k != 1.0 or c != 1.0:
        v[2] = v[2] ** k
        v[3] = v[3] * c
        rate = k / c
        v[0] *= rate
        v[1] *= rate / c
        v[4:] *= rate
    # tau_f so that t*(1) = t_f with the mapped l(s): t_f = tau_f * integral of l ds
    tau_f = tau_seed if (k == 1.0 and c == 1.0) else t_f / _integral(v[2])
    if ratio < 1.0:
        # retrieval l0 -> l0 * ratio is the mirror of deployment (l0 * ratio) -> l0, whose
        # nondimensional form (lengths / l0 * ratio) is v; rescale lengths by ratio.
        v = _mirror(v, t_f)
        v = _rescale_nd(v, ratio)
        tau_f = tau_f / ratio
    traj = ChebyshevTrajectory(v)
    if degree is not None and degree != traj.degree:
        traj = traj.resample(degree)
    return traj, np.array([tau_f])


def _rescale_nd(v: FloatArray, factor: float) -> FloatArray:
    """Change the reference length of a nondimensional state from L to L / ``factor``.

    A state nondimensionalised with L becomes the one nondimensionalised with L / factor
    (each component times ``factor ** power``, see ``_SCALE_POWERS``).
    """
    f = factor**_SCALE_POWERS
    return v * f[:, None]


def _line_guess(ratio: float, t_f: float, degree: int) -> tuple[ChebyshevTrajectory, FloatArray]:
    """Cold-start guess: a straight-line length profile with the rates it implies.

    Uses no stored solution, only the problem data. The length is linear in s from 1 to
    ``ratio`` and ``tau_f`` is the duration over the mean length; the other states are the
    ones that line implies, so that three of the seven equations hold exactly:

    * ``t* = tau_f (s + (ratio - 1) s^2 / 2)`` (``t*' = l``, ends ``0`` and ``t_f``);
    * ``p_l = A = (ratio - 1) / (tau_f l)``, the real-time rate of the line (``l' = l A``
      with the libration costate ``p_p`` zero);
    * the quasi-static libration of Eq. (10b) with ``p' = 0`` and ``p << l``:
      ``sin 2q = -4 A / (3 l)`` (the Coriolis push of the changing length balanced by the
      gravity gradient), and ``p = q'``. It ignores ``q = 0`` at the ends; Newton fixes that.

    Against all states but l and t* zero, this cuts the Newton iterations of cold starts by
    about a fifth and converges on more problems (measured on a 50-problem grid,
    ``docs/tether.md``).
    """
    s, _, dmat = _lobatto_data(degree)
    v = np.zeros((7, degree + 1))
    l_ = 1.0 + (ratio - 1.0) * s
    tau_f = t_f / (0.5 * (1.0 + ratio))
    a = (ratio - 1.0) / (tau_f * l_)
    q = 0.5 * np.arcsin(np.clip(-4.0 * a / (3.0 * l_), -0.99, 0.99))
    v[0] = q
    v[1] = dmat @ q / tau_f  # p = dq/dtau = (dq/ds) / tau_f
    v[2] = l_
    v[3] = tau_f * (s + 0.5 * (ratio - 1.0) * s * s)
    v[6] = a
    return ChebyshevTrajectory(v), np.array([tau_f])


def _integral(values: FloatArray) -> float:
    """Clenshaw-Curtis integral over s in [0, 1] of a function given at Chebyshev points."""
    return float(_cc_weights(values.shape[-1] - 1) @ values)


@lru_cache(maxsize=32)
def _cc_weights(n: int) -> FloatArray:
    """Clenshaw-Curtis weights on [0, 1] for the points of ``chebyshev_nodes(n)``."""
    theta = np.pi * np.arange(n + 1) / n
    w = np.zeros(n + 1)
    v = np.ones(n - 1)
    if n % 2 == 0:
        w[0] = w[n] = 1.0 / (n**2 - 1)
        for k in range(1, n // 2):
            v -= 2.0 * np.cos(2 * k * theta[1:-1]) / (4 * k**2 - 1)
        v -= np.cos(n * theta[1:-1]) / (n**2 - 1)
    else:
        w[0] = w[n] = 1.0 / n**2
        for k in range(1, (n - 1) // 2 + 1):
            v -= 2.0 * np.cos(2 * k * theta[1:-1]) / (4 * k**2 - 1)
    w[1:-1] = 2.0 * v / n
    w = 0.5 * w  # [-1, 1] -> [0, 1]
    w.setflags(write=False)
    return w


# ----------------------------------------------------------------------------------------
def _check_tol(tol: Any) -> float:
    return check_range("tol", tol, *TOL_RANGE,
                       reason="relative residual of the collocation equations")


def _collocate(problem: GeodesicProblem, formulation: Formulation, tol: float, scale: float,
               guess: ChebyshevTrajectory, p0: FloatArray, max_degree: int,
               degree_hint: int | None = None) -> CollocationResult:
    fun, jac, bc, bc_jac = _make_bvp(problem.l0 / scale, problem.lf / scale, problem.t_f,
                                     formulation)
    return solve_collocation(fun, jac, bc, bc_jac, guess, p0, tol=tol, max_degree=max_degree,
                             degree_hint=degree_hint, growth=DEGREE_GROWTH,
                             coarse_tol=COARSE_TOL)


QUADRATURE_FACTOR: int = 4
"""J and the path length are integrated on the solution resampled at this multiple of its
degree (their integrands are not polynomials; 2x already agrees with 4x to 1e-14)."""
BLAS_THREADS: int = 1
"""BLAS threads during a solve: the dense systems (a few hundred unknowns) gain nothing from
threads, and on a shared machine competing BLAS threads made one LU 30x slower (measured)."""


@lru_cache(maxsize=1)
def _blas_controller() -> ThreadpoolController:
    """The process's BLAS libraries (scanned once: a fresh scan costs ~5 ms per solve)."""
    return ThreadpoolController()


START_DEGREE: int = 16
"""Degree of the first Newton solve from a mapped (non-exact) guess; cheap, and enough to
resolve the shape of every geodesic in the allowed ranges."""
WARM_DEGREE: int = 24
"""Lowest degree at which a warm start (continuation) re-enters the degree ladder (it enters at
half the neighbour's degree, then jumps to the neighbour's degree)."""
DEGREE_GROWTH: float = 1.75
"""Second degree of the coarse-to-fine ladder relative to the first (16 -> 28): the residuals
at two degrees give the decay rate from which the final degree is predicted; 28 is close
enough to the final degree (30-80 in the design-map range) for a reliable rate and still a
cheap Newton system (measured over 37 problems, ``docs/tether.md``)."""
COARSE_TOL: float = 1e-4
"""Relative Newton step at which the first (coarse) degree stops iterating: its truncation
error is 1e-5 to 1e-1, so iterating it to round-off buys nothing for the finer degrees."""
MAX_DEGREE: int = 200
"""Largest polynomial degree before the solve is declared failed."""


def solve_geodesic(
    l0: float = 1.0,
    lf: float = 10.0,
    orbits: float = 1.0,
    *,
    tol: float = DEFAULT_TOL,
    formulation: Formulation = "note",
    warm_start: GeodesicResult | None = None,
    length_scale: float | None = None,
    initial_guess: Literal["auto", "cold", "line"] = "auto",
) -> GeodesicResult:
    """Solve the geodesic deployment/retrieval problem with the duration met exactly.

    Parameters
    ----------
    l0, lf : float
        Initial and final tether length [L, any unit, > 0, lf != l0]; ``lf > l0`` is a
        deployment, ``lf < l0`` a retrieval.
    orbits : float
        Duration in orbits (``t*_f = 2 pi orbits``), 0.05 to 20.
    tol : float
        Relative residual tolerance of the collocation, 1e-10 to 1e-3.
    formulation : {"note", "fixed_duration"}
        The note's problem (tau_f such that the fixed-tau_f geodesic lasts t*_f) or the true
        fixed-duration optimum (costate of t*, H* = 0).
    warm_start : GeodesicResult, optional
        A nearby solution used as initial guess (continuation).
    length_scale : float, optional
        Reference length of the internal nondimensionalisation [L]; default ``l0``.
    initial_guess : {"auto", "cold", "line"}
        ``"auto"``: the warm start, else the packaged seed mapped to this problem, falling
        back to a straight line and then to a homotopy from the seed. ``"cold"`` (alias
        ``"line"``): a cold start that uses no stored solution, only the straight-line
        length profile (l linear from l0 to lf) with the time, control costate and
        quasi-static libration it implies (``_line_guess``), solved coarse-to-fine
        (degree 16, 28, then the predicted degree).

    Returns
    -------
    GeodesicResult

    Raises
    ------
    InputError
        A parameter is out of range.
    ConvergenceError
        No converged solution; ``diagnostics`` tells how far the solver got.

    Examples
    --------
    >>> res = solve_geodesic(1.0, 10.0, 1.0)
    >>> round(res.t_f, 10) == round(2 * 3.141592653589793, 10)
    True
    >>> res.max_abs_theta > 0.1 and res.J > 0
    True
    """
    problem = GeodesicProblem(l0, lf, orbits)
    tol = _check_tol(tol)
    formulation = check_choice(  # type: ignore[assignment]
        "formulation", formulation, ("note", "fixed_duration"))
    initial_guess = check_choice(  # type: ignore[assignment]
        "initial_guess", initial_guess, ("auto", "cold", "line"))
    scale = problem.l0 if length_scale is None else check_positive("length_scale", length_scale)
    t0 = time.perf_counter()
    if formulation == "fixed_duration" and warm_start is None and initial_guess == "auto":
        # the note's geodesic of the same problem is the natural starting point
        warm_start = solve_geodesic(problem.l0, problem.lf, problem.orbits, tol=tol,
                                    length_scale=scale)
    guesses = _guesses(problem, formulation, scale, warm_start, initial_guess)
    with _blas_controller().limit(limits=BLAS_THREADS, user_api="blas"):
        res, label, attempts = _attempt(problem, formulation, tol, scale, guesses)
        if res is not None:  # the outputs' small products too: waking BLAS threads costs more
            return _package(problem, formulation, tol, scale, res, label,
                            time.perf_counter() - t0)
    if initial_guess == "auto" and warm_start is None:
        final, message = _homotopy(problem, formulation, tol, scale)
        if final is not None:
            diag = replace(final.diagnostics, guess="homotopy",
                           seconds=time.perf_counter() - t0)
            return replace(final, diagnostics=diag)
        attempts.append({"guess": "homotopy", "message": message})
    raise ConvergenceError(
        f"geodesic {problem.kind} l0={problem.l0:g} lf={problem.lf:g} orbits={problem.orbits:g}"
        f" did not converge to tol={tol:g}",
        {"attempts": attempts, "tol": tol, "formulation": formulation,
         "seconds": time.perf_counter() - t0},
    )


_Guess = tuple[str, ChebyshevTrajectory, FloatArray, int | None]  # label, guess, params, hint


def _attempt(problem: GeodesicProblem, formulation: Formulation, tol: float, scale: float,
             guesses: list[_Guess]
             ) -> tuple[CollocationResult | None, str, list[dict[str, Any]]]:
    """Try the guesses in order; return the first physical converged solution."""
    attempts: list[dict[str, Any]] = []
    for label, guess, p0, hint in guesses:
        res = _collocate(problem, formulation, tol, scale, guess, p0, MAX_DEGREE, hint)
        entry = {"guess": label, "message": res.message, "degrees": list(res.degrees),
                 "newton_iterations": res.newton_iterations,
                 "max_rel_residual": res.max_rel_residual, "bc_residual": res.bc_residual}
        attempts.append(entry)
        if res.converged and _physical(res):
            return res, label, attempts
        if res.converged:
            entry["message"] = "converged to an unphysical solution (l <= 0 or tau_f <= 0)"
    return None, "", attempts


def _physical(res: CollocationResult) -> bool:
    return bool(np.all(res.trajectory.values[2] > 0.0) and res.params[0] > 0.0)


def _params(formulation: Formulation, tau_f_nd: float, p_t_nd: float = 0.0) -> FloatArray:
    if formulation == "fixed_duration":
        return np.array([tau_f_nd, p_t_nd])
    return np.array([tau_f_nd])


def _guesses(problem: GeodesicProblem, formulation: Formulation, scale: float,
             warm: GeodesicResult | None, mode: str) -> list[_Guess]:
    """Initial guesses in the order they are tried (all nondimensional with ``scale``)."""
    r, t_f = problem.ratio, problem.t_f
    l0_nd = problem.l0 / scale
    out: list[_Guess] = []
    if mode == "auto" and warm is not None and (warm.problem.ratio > 1.0) == (r > 1.0):
        traj, p0 = _warm_guess(problem, formulation, scale, warm)
        entry = max(WARM_DEGREE, traj.degree // 2)
        if entry < traj.degree:
            out.append(("warm", traj.resample(entry), p0, traj.degree))
        out.append(("warm", traj, p0, None))  # at the neighbour's own degree, if that fails
    if mode == "auto":
        _, _, r_seed, orb_seed = _seed()
        exact = _is_seed_problem(r, problem.orbits, r_seed, orb_seed)
        traj, p0 = _guess_from_seed(r, t_f, None if exact else START_DEGREE)
        out.append(("seed", ChebyshevTrajectory(_rescale_nd(traj.values, l0_nd)),
                    _params(formulation, float(p0[0]) / l0_nd), None))
    traj, p0 = _line_guess(r, t_f, START_DEGREE)
    out.append(("line", ChebyshevTrajectory(_rescale_nd(traj.values, l0_nd)),
                _params(formulation, float(p0[0]) / l0_nd), None))
    return out


def _warm_guess(problem: GeodesicProblem, formulation: Formulation, scale: float,
                warm: GeodesicResult) -> tuple[ChebyshevTrajectory, FloatArray]:
    """Map a neighbouring solution to this problem: lengths in the logarithm, time linearly."""
    v = _rescale_nd(np.array(warm.polynomial.values, dtype=float), warm.length_scale / scale)
    k = math.log(problem.ratio) / math.log(warm.problem.ratio)
    c = problem.t_f / warm.problem.t_f
    l0_nd = problem.l0 / scale
    v[2] = l0_nd * (v[2] / v[2, 0]) ** k
    v[3] *= c
    tau_f_nd = problem.t_f / _integral(v[2])
    p_t_nd = warm.p_t / scale**2 if warm.diagnostics.formulation == "fixed_duration" else 0.0
    # restart the degree ladder low: Newton on the cheap low-degree system absorbs the change
    # of problem, the final degree then needs one or two iterations
    return ChebyshevTrajectory(v), _params(formulation, tau_f_nd, p_t_nd)


def _is_seed_problem(r: float, orbits: float, r_seed: float, orb_seed: float) -> bool:
    rr = r if r > 1.0 else 1.0 / r
    return math.isclose(rr, r_seed, rel_tol=1e-12) and math.isclose(orbits, orb_seed,
                                                                     rel_tol=1e-12)


HOMOTOPY_MIN_STEP: float = 1.0 / 256.0
"""Smallest continuation step (fraction of the way from the seed problem) before giving up."""


def _homotopy(problem: GeodesicProblem, formulation: Formulation, tol: float, scale: float
              ) -> tuple[GeodesicResult | None, str]:
    """Continuation from the seed problem in (log ratio, duration), halving failed steps."""
    _, _, r_seed, o_seed = _seed()
    sign = 1.0 if problem.ratio > 1.0 else -1.0
    a0, a1 = math.log(r_seed), sign * math.log(problem.ratio)
    o1 = problem.orbits
    loose = max(tol, 1e-6)

    def at(lam: float) -> tuple[float, float]:
        return math.exp(sign * (a0 + lam * (a1 - a0))), o_seed + lam * (o1 - o_seed)

    start = GeodesicProblem(problem.l0, problem.l0 * at(0.0)[0], o_seed)
    res, label, _ = _attempt(start, "note", loose, scale,
                             _guesses(start, "note", scale, None, "auto"))
    if res is None:
        return None, "the seed problem itself did not converge"
    prev = _package(start, "note", loose, scale, res, label, res.seconds)
    lam, step = 0.0, 0.25
    while lam < 1.0:
        nxt = min(1.0, lam + step)
        ratio, orbits = at(nxt)
        try:
            prev = solve_geodesic(problem.l0, problem.l0 * ratio, orbits, tol=loose,
                                  warm_start=prev, length_scale=scale)
            lam, step = nxt, min(0.5, 1.5 * step)
        except ConvergenceError:
            step *= 0.5
            if step < HOMOTOPY_MIN_STEP:
                return None, f"homotopy stalled at lambda = {lam:.4f}"
    if tol == loose and formulation == "note":
        return prev, "homotopy"
    try:
        final = solve_geodesic(problem.l0, problem.lf, problem.orbits, tol=tol,
                               formulation=formulation, warm_start=prev, length_scale=scale)
    except ConvergenceError as exc:
        return None, f"homotopy end point failed: {exc.message}"
    return final, "homotopy"


def _package(problem: GeodesicProblem, formulation: Formulation, tol: float, scale: float,
             res: CollocationResult, label: str, seconds: float) -> GeodesicResult:
    traj = res.trajectory
    tau_f_nd = float(res.params[0])
    p_t_nd = float(res.params[1]) if formulation == "fixed_duration" else 0.0
    v = traj.values
    # J = 1/2 int l (A^2 + p^2) dtau   (Eq. 6 with l' = l A), spectrally accurate quadrature
    # the integrands are not polynomials (A has p_p p / l; the speed a square root): integrate
    # on the polynomial resampled at 4x the degree, where Clenshaw-Curtis has converged
    vq = traj.resample(QUADRATURE_FACTOR * traj.degree).values
    a_q = control_rate(vq)
    j_nd = 0.5 * tau_f_nd * _integral(vq[2] * (a_q**2 + vq[1] ** 2))
    # speed in the orbital plane sqrt(l_dot^2 + l^2 theta_dot^2) = sqrt(A^2 + p^2), dt* = l dtau
    length_nd = tau_f_nd * _integral(vq[2] * np.sqrt(a_q**2 + vq[1] ** 2))
    h_nodes = hamiltonian(v, p_t_nd)
    # one evaluation on a fine grid that contains the output grid (every FINE_FACTOR-th point);
    # the extremes are searched on the fine grid and polished between its points
    n_fine = FINE_FACTOR * (N_OUT - 1) + 1
    s_fine = np.linspace(0.0, 1.0, n_fine)
    yf = _dimensional(traj.uniform(n_fine), scale)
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
        yi = _dimensional(traj(si), scale)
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
        t_star_tension_min=float(_dimensional(traj(s_min), scale)[3]),
        impulse_initial=-float(l_dot[0]),
        impulse_final=float(l_dot[-1]),
        diagnostics=diag,
        length_scale=scale,
        polynomial=traj,
    )


_STEPS_65 = _read_only(np.arange(65.0))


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


def deployment(l0: float = 1.0, ratio: float = 10.0, orbits: float = 1.0, **kwargs: Any
               ) -> GeodesicResult:
    """Deployment from ``l0`` to ``ratio * l0`` (default: the note's, 10x in one orbit).

    Parameters
    ----------
    l0 : float
        Initial length [L].
    ratio : float
        ``lf / l0`` (> 1).
    orbits : float
        Duration [orbits].
    **kwargs
        Passed to :func:`solve_geodesic`.
    """
    ratio = check_range("ratio", ratio, 1.0, RATIO_RANGE[1], lo_open=True)
    return solve_geodesic(l0, l0 * ratio, orbits, **kwargs)


def retrieval(l0: float = 1.0, ratio: float = 10.0, orbits: float = 1.0, **kwargs: Any
              ) -> GeodesicResult:
    """Retrieval from ``l0`` to ``l0 / ratio`` (default: the note's, 1/10 in one orbit).

    Parameters
    ----------
    l0 : float
        Initial length [L].
    ratio : float
        ``l0 / lf`` (> 1).
    orbits : float
        Duration [orbits].
    **kwargs
        Passed to :func:`solve_geodesic`.
    """
    ratio = check_range("ratio", ratio, 1.0, RATIO_RANGE[1], lo_open=True)
    return solve_geodesic(l0, l0 / ratio, orbits, **kwargs)


def fixed_duration_optimum(note: GeodesicResult, *, tol: float | None = None) -> GeodesicResult:
    """The true fixed-duration optimum (costate of t*), warm-started from the note's solution.

    Parameters
    ----------
    note : GeodesicResult
        A solution of the note's formulation for the same problem.
    tol : float, optional
        Tolerance; defaults to the one of ``note``.

    Returns
    -------
    GeodesicResult
        With ``diagnostics.formulation == "fixed_duration"``, ``hamiltonian`` ~ 0 and
        ``J <= note.J``.
    """
    pr = note.problem
    return solve_geodesic(pr.l0, pr.lf, pr.orbits,
                          tol=note.diagnostics.tol if tol is None else tol,
                          formulation="fixed_duration", warm_start=note,
                          length_scale=note.length_scale)


# ----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class DesignMap:
    """Geodesic deployments over a grid of length ratio and duration.

    Attributes
    ----------
    ratios : ndarray, shape (n_r,)
        ``lf / l0``.
    orbits : ndarray, shape (n_o,)
        Durations [orbits].
    J : ndarray, shape (n_r, n_o)
        Performance index [l0^2] (NaN where not converged).
    max_abs_theta_deg : ndarray
        Peak libration [deg].
    tension_min : ndarray
        Minimum tension ``T / (m Omega^2 l0)``; negative where the tether would push.
    tau_f : ndarray
        Final transformed time [t* per l0].
    converged : ndarray of bool
    impulse_initial : ndarray
        Tension impulse needed at the start ``-l_dot(0+)`` [l0]; negative = a push.
    impulsive_push : ndarray of bool
        Where an end impulse of the geodesic is a push (see ``GeodesicResult``).
    nodes : ndarray of int
    seconds : float
        Wall-clock time of the whole map [s].
    l0 : float
        Initial length used [L].
    tol : float
        Tolerance of every solve.
    """

    ratios: FloatArray
    orbits: FloatArray
    J: FloatArray
    max_abs_theta_deg: FloatArray
    tension_min: FloatArray
    tau_f: FloatArray
    converged: NDArray[np.bool_]
    impulse_initial: FloatArray
    impulsive_push: NDArray[np.bool_]
    nodes: NDArray[np.int64]
    seconds: float
    l0: float
    tol: float

    @property
    def negative_tension(self) -> NDArray[np.bool_]:
        """Grid points where the minimum tension is negative."""
        with np.errstate(invalid="ignore"):
            return self.tension_min < 0.0


def design_map(
    ratios: Sequence[float] | None = None,
    orbits: Sequence[float] | None = None,
    *,
    l0: float = 1.0,
    tol: float = DEFAULT_TOL,
    progress: Callable[[int, int], None] | None = None,
) -> DesignMap:
    """Solve deployments on a (ratio, duration) grid by continuation with warm starts.

    The grid is swept in a serpentine order (durations up, then down, ratio after ratio) so
    every solve starts from its neighbour's solution. Retrievals need no map of their own:
    by the mirror symmetry, the retrieval ``l0 -> l0/r`` is the deployment ``l0/r -> l0``
    reversed in time, with J scaled by ``1/r^2`` and tension by ``1/r``.

    Parameters
    ----------
    ratios : sequence of float, optional
        Length ratios ``lf/l0`` (> 1); default 10 values from 2 to 20.
    orbits : sequence of float, optional
        Durations [orbits]; default 10 values from 0.5 to 3.
    l0 : float
        Initial length [L].
    tol : float
        Relative residual tolerance of every solve.
    progress : callable, optional
        Called as ``progress(done, total)`` after each point.

    Returns
    -------
    DesignMap
        Points that fail to converge are NaN with ``converged`` False (never silently
        replaced).
    """
    r = np.linspace(2.0, 20.0, 10) if ratios is None else np.asarray(ratios, dtype=float)
    o = np.linspace(0.5, 3.0, 10) if orbits is None else np.asarray(orbits, dtype=float)
    if r.ndim != 1 or r.size < 1:
        raise InputError("ratios", ratios, "a non-empty 1-D sequence")
    if o.ndim != 1 or o.size < 1:
        raise InputError("orbits", orbits, "a non-empty 1-D sequence")
    for x in r:
        check_range("ratios", x, 1.0, RATIO_RANGE[1], lo_open=True)
    for x in o:
        check_range("orbits", x, *ORBITS_RANGE)
    l0 = check_positive("l0", l0)
    tol = _check_tol(tol)
    shape = (r.size, o.size)
    out = {k: np.full(shape, np.nan) for k in ("J", "theta", "tmin", "tau", "imp")}
    conv = np.zeros(shape, dtype=bool)
    push = np.zeros(shape, dtype=bool)
    nodes = np.zeros(shape, dtype=np.int64)
    t0 = time.perf_counter()
    order = _serpentine(r.size, o.size, start_near=_nearest_seed_index(r, o))
    prev: GeodesicResult | None = None
    row_start: dict[int, GeodesicResult] = {}
    for done, (i, j) in enumerate(order, start=1):
        warm = prev if prev is not None and _adjacent(prev, r[i], o[j], r, o) else \
            row_start.get(i - 1) or row_start.get(i + 1)
        res = None
        for start in ((warm, None) if warm is not None else (None,)):
            try:  # a failed warm start falls back to seed, line and homotopy
                res = solve_geodesic(l0, l0 * r[i], o[j], tol=tol, warm_start=start)
                break
            except ConvergenceError:
                continue
        if res is not None:
            out["J"][i, j] = res.J
            out["theta"][i, j] = math.degrees(res.max_abs_theta)
            out["tmin"][i, j] = res.tension_min
            out["tau"][i, j] = res.tau_f
            conv[i, j] = True
            push[i, j] = res.impulsive_push
            out["imp"][i, j] = res.impulse_initial
            nodes[i, j] = res.diagnostics.nodes
            row_start.setdefault(i, res)
            prev = res
        if progress is not None:
            progress(done, len(order))
    return DesignMap(ratios=r, orbits=o, J=out["J"], max_abs_theta_deg=out["theta"],
                     tension_min=out["tmin"], tau_f=out["tau"], converged=conv,
                     impulse_initial=out["imp"], impulsive_push=push, nodes=nodes,
                     seconds=time.perf_counter() - t0, l0=l0, tol=tol)


def _nearest_seed_index(r: FloatArray, o: FloatArray) -> tuple[int, int]:
    _, _, r_seed, o_seed = _seed()
    return int(np.argmin(np.abs(np.log(r / r_seed)))), int(np.argmin(np.abs(o - o_seed)))


def _serpentine(n_r: int, n_o: int, start_near: tuple[int, int]) -> list[tuple[int, int]]:
    """Visit order: from the row nearest the seed outwards, each row as a serpentine."""
    i0, j0 = start_near
    rows = [i0] + [i for d in range(1, n_r) for i in (i0 + d, i0 - d) if 0 <= i < n_r]
    order: list[tuple[int, int]] = []
    cols_fwd = [j0] + [j for d in range(1, n_o) for j in (j0 + d, j0 - d) if 0 <= j < n_o]
    for i in rows:
        # inside a row, sweep away from the previous row's last column to stay adjacent
        order += [(i, j) for j in _sweep_from(cols_fwd[0] if not order else order[-1][1], n_o)]
    return order


def _sweep_from(j_start: int, n_o: int) -> list[int]:
    """All columns starting at ``j_start``: first to one end, then the rest in reverse."""
    up = list(range(j_start, n_o))
    down = list(range(j_start - 1, -1, -1))
    return up + down


def _adjacent(prev: GeodesicResult, ratio: float, orbits: float, r: FloatArray, o: FloatArray
              ) -> bool:
    """True if ``prev`` is a grid neighbour (one step in ratio or duration)."""
    i_p = int(np.argmin(np.abs(r - prev.problem.ratio)))
    j_p = int(np.argmin(np.abs(o - prev.problem.orbits)))
    i_n = int(np.argmin(np.abs(r - ratio)))
    j_n = int(np.argmin(np.abs(o - orbits)))
    return abs(i_p - i_n) + abs(j_p - j_n) <= 1


def with_tol(result: GeodesicResult, tol: float) -> GeodesicResult:
    """Re-solve ``result``'s problem at another tolerance, warm-started (convergence studies)."""
    pr = result.problem
    return solve_geodesic(pr.l0, pr.lf, pr.orbits, tol=tol,
                          formulation=result.diagnostics.formulation,  # type: ignore[arg-type]
                          warm_start=result, length_scale=result.length_scale)

