"""Chebyshev collocation solver for smooth two-point boundary-value problems: Newton and the
degree ladder.

Why hand-written instead of :func:`scipy.integrate.solve_bvp`: SciPy's solver is a 4th-order
Lobatto collocation; at the relative residual 1e-8 asked for here it needs about two thousand
mesh nodes for the geodesic problem and takes a few hundred milliseconds per solve. The
geodesic trajectories are analytic functions of tau, so a global polynomial (Chebyshev)
collocation converges spectrally: 30-50 nodes reach 1e-10, and Newton's method on the few
hundred unknowns is a millisecond dense solve. No library solver in the dependencies does
spectral collocation for boundary-value problems with unknown parameters; written here, it
can also exploit what a generic one would not: a coarse-to-fine degree ladder with loose
Newton on the coarse degrees, exact elimination of the states that are integrals of the
others (quadrature states, :mod:`._elimination`), Broyden steps that reuse the LU, and LAPACK
called directly.

The method is the rectangular collocation of Driscoll & Hale (values at Chebyshev-Lobatto
points, differential equation imposed at first-kind Chebyshev points, so that the boundary
conditions need not replace any equation).

The accuracy test is the one of ``solve_bvp``: the relative residual
``|y_s - f(y)| / (1 + |f(y)|)`` of the polynomial solution, measured on a check grid that
contains none of the collocation points, must not exceed ``tol``; otherwise the degree is
raised and Newton restarts from the interpolated solution.

References
----------
T. A. Driscoll, N. Hale, "Rectangular spectral collocation", IMA J. Numer. Anal. 36 (2016).
L. N. Trefethen, *Spectral Methods in MATLAB*, SIAM (2000), ch. 6 (differentiation matrix).
J.-P. Berrut, L. N. Trefethen, "Barycentric Lagrange interpolation", SIAM Rev. 46 (2004).
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ._chebyshev import ChebyshevTrajectory, check_operators, collocation_operators
from ._elimination import BcJac, Factorisation, OdeJac, factorise

__all__ = [
    "CHORD_CONTRACTION",
    "MAX_BROYDEN",
    "BcFun",
    "CollocationResult",
    "OdeFun",
    "solve_collocation",
]


FloatArray = NDArray[np.float64]


# f(s, y, p) -> (n, m)
OdeFun = Callable[[FloatArray, FloatArray, FloatArray], FloatArray]
BcFun = Callable[[FloatArray, FloatArray, FloatArray], FloatArray]


CHORD_CONTRACTION: float = 0.5
"""A Newton factorisation is reused while each step cuts the residual norm by at least this
factor; otherwise the Jacobian is rebuilt and refactorised. The steps on a reused
factorisation are Broyden steps (:func:`_broyden_step`: a residual, a triangular solve and a
few dot products, against up to ten times more for a factorisation). At 0.5 the note's cold
start needs two factorisations at degree 16 instead of three; smaller values save none,
larger ones cost iterations on other problems."""


DEGREE_MARGIN: float = 2.0
"""Degrees added to the degree predicted from the observed geometric decay of the residual
(:func:`_next_degree`)."""


MAX_BROYDEN: int = 8
"""Broyden updates at most on one factorisation before it is rebuilt (bounds the work and the
memory of the update recursion, which grow with the number of updates)."""


@dataclass(frozen=True)
class CollocationResult:
    """Outcome of :func:`solve_collocation` (successful or not).

    Attributes
    ----------
    converged : bool
        Newton converged and the residual test passed at some degree.
    trajectory : ChebyshevTrajectory
        The last iterate.
    params : ndarray
        Unknown parameters.
    max_rel_residual : float
        Largest relative ODE residual on the check grid.
    bc_residual : float
        Largest absolute boundary-condition residual.
    newton_iterations : int
        Newton iterations summed over all degrees.
    degrees : tuple of int
        Degrees tried, in order.
    message : str
        What happened.
    seconds : float
        Wall-clock time of the solve [s].
    residuals : tuple of float
        Largest relative ODE residual (dimensionless) at each degree tried where Newton
        converged, in order; the last is ``max_rel_residual`` when the solve converged.
    """

    converged: bool
    trajectory: ChebyshevTrajectory
    params: FloatArray
    max_rel_residual: float
    bc_residual: float
    newton_iterations: int
    degrees: tuple[int, ...]
    message: str
    seconds: float
    residuals: tuple[float, ...] = ()


def _max_abs(*arrays: FloatArray) -> float:
    """Largest absolute entry of the arrays (NaN if one is NaN, 0 if all are empty).

    The array methods instead of ``np.max(np.abs(np.concatenate(...)))``: this runs a few
    times per Newton iteration, where NumPy's Python-level wrappers and the concatenation
    cost more than the reduction (measured).
    """
    out = 0.0
    for a in arrays:
        if a.size:
            v = float(np.abs(a).max())
            if math.isnan(v):
                return v
            out = max(out, v)
    return out


def _norm(r: FloatArray) -> float:
    """Euclidean norm of a 1-D array (what ``np.linalg.norm`` computes, without its checks)."""
    return math.sqrt(float(r @ r))


def _newton(
    fun: OdeFun,
    jac: OdeJac,
    bc: BcFun,
    bc_jac: BcJac,
    y0: FloatArray,
    p0: FloatArray,
    max_iter: int,
    step_tol: float,
    res_tol: float,
) -> tuple[FloatArray, FloatArray, int, bool, float]:
    """Damped Newton on the rectangular collocation equations at the degree of ``y0``."""
    n = y0.shape[1] - 1
    s_c, pmat, drect = collocation_operators(n)  # (n,), (n, n+1), (n, n+1)

    def residual(y: FloatArray, p: FloatArray) -> FloatArray:
        yc = y @ pmat.T
        r_ode = y @ drect.T - fun(s_c, yc, p)
        return np.concatenate([r_ode.ravel(), bc(y[:, 0], y[:, -1], p)])

    # the differentiation matrix amplifies round-off by ~n^2: no tolerance below that floor
    floor = 64.0 * np.finfo(float).eps * n**2
    step_tol, res_tol = max(step_tol, floor), max(res_tol, floor)
    y, p = y0.copy(), p0.copy()
    r = residual(y, p)
    norm = _norm(r)
    it = 0
    ok = False
    if _max_abs(r) < res_tol:
        # the guess already solves the collocation equations (e.g. a cached solution):
        # nothing to iterate; the caller's residual test still decides
        return y, p, 0, True, norm
    fac: Factorisation | None = None
    steps: list[tuple[FloatArray, float]] = []  # Broyden: full steps since the factorisation
    n_y = y.size
    for it in range(1, max_iter + 1):  # noqa: B007 - the count is returned
        if fac is None:
            fac = factorise(jac, bc_jac, y, p, n)
            if fac is None:
                break
            fresh = True
            steps = []
        else:
            fresh = False
        dy, dp = fac.solve(r)
        if steps:
            z = _broyden_step(np.concatenate([dy.ravel(), dp]), steps)
            dy, dp = z[:n_y].reshape(y.shape), z[n_y:]
        step_max = _max_abs(dy, dp)
        if not math.isfinite(step_max):
            break
        scale = 1.0 + _max_abs(y, p)
        if step_max < step_tol * scale:
            # the Newton correction is at round-off: take it, no line search needed
            y, p = y + dy, p + dp
            r = residual(y, p)
            norm = _norm(r)
            ok = True
            break
        lam = 1.0
        while True:  # backtracking on the residual norm (Armijo-like, factor 1/2)
            y_new, p_new = y + lam * dy, p + lam * dp
            with np.errstate(all="ignore"):
                r_new = residual(y_new, p_new)
            norm_new = _norm(r_new)
            if np.isfinite(norm_new) and norm_new <= (1.0 - 1e-4 * lam) * norm + 1e-300:
                break
            lam *= 0.5
            if lam < 1.0 / 1024.0:
                break
        if lam < 1.0 / 1024.0:
            if fresh:
                break  # no decrease along a fresh Newton step: give up at this degree
            fac = None  # a stale (chord) Jacobian failed: refresh it and retry
            continue
        # Broyden steps on the factorisation while they contract fast (then refactorise)
        if not (lam == 1.0 and norm_new < CHORD_CONTRACTION * norm) or len(steps) >= MAX_BROYDEN:
            fac = None
        else:  # a Broyden update of the reused factorisation's Jacobian
            s_vec = np.concatenate([dy.ravel(), dp])
            steps.append((s_vec, float(s_vec @ s_vec)))
        y, p, r, norm = y_new, p_new, r_new, norm_new
        scale = 1.0 + _max_abs(y, p)
        if lam == 1.0 and (step_max < step_tol * scale or _max_abs(r) < res_tol):
            ok = True
            break
    return y, p, it, ok, norm


def _broyden_step(z: FloatArray, steps: list[tuple[FloatArray, float]]) -> FloatArray:
    """Broyden (good) step from the step ``z = -B0^-1 r`` of the factorised Jacobian ``B0``.

    ``steps`` are the full steps ``s_0 .. s_m`` taken since ``B0`` was factorised (``s_0`` its
    Newton step); the Sherman-Morrison recursion of Kelley (1995, Alg. ``brsol``) applies the
    m + 1 rank-one updates without forming them.
    """
    for (s_j, ss_j), (s_next, _) in itertools.pairwise(steps):
        z = z + s_next * (float(s_j @ z) / ss_j)
    s_m, ss_m = steps[-1]
    return z / (1.0 - float(s_m @ z) / ss_m)


def _check_residual(
    fun: OdeFun, traj: ChebyshevTrajectory, p: FloatArray
) -> float:
    s_chk, pmat, dmat = check_operators(traj.degree)
    y = traj.values @ pmat.T
    dy = traj.values @ dmat.T
    f = fun(s_chk, y, p)
    return float((np.abs(dy - f) / (1.0 + np.abs(f))).max())


def _next_degree(history: list[tuple[int, float]], tol: float, growth: float) -> int:
    """Degree expected to pass the residual test, from the geometric decay seen so far."""
    n2, r2 = history[-1]
    # without a decay rate: grow geometrically, gently once the degree is already high
    fallback = math.ceil(n2 * (growth if n2 < 40 else min(growth, 1.35)))
    if len(history) < 2:
        return fallback
    n1, r1 = history[-2]
    if not (0.0 < r2 < r1) or n2 <= n1:
        return fallback
    rate = (math.log(r1) - math.log(r2)) / (n2 - n1)  # decay per degree
    # no safety factor: the decay accelerates with the degree (measured on the geodesics), so
    # the rate from lower degrees already overestimates the degree needed; a small margin
    need = n2 + math.log(r2 / tol) / rate + DEGREE_MARGIN
    return int(min(max(math.ceil(need), n2 + 4), 2 * n2))


def solve_collocation(
    fun: OdeFun,
    jac: OdeJac,
    bc: BcFun,
    bc_jac: BcJac,
    guess: ChebyshevTrajectory,
    p0: FloatArray,
    *,
    tol: float,
    bc_tol: float | None = None,
    max_degree: int = 256,
    max_newton: int = 40,
    growth: float = 2.0,
    degree_hint: int | None = None,
    coarse_tol: float | None = None,
) -> CollocationResult:
    """Solve ``y_s = fun(s, y, p)`` on [0, 1] with ``bc(y(0), y(1), p) = 0``.

    Parameters
    ----------
    fun, jac : callable
        Right-hand side and its Jacobians ``(df/dy, df/dp)``, vectorised over the last axis.
    bc, bc_jac : callable
        Boundary residuals and their Jacobians ``(d/dya, d/dyb, d/dp)``.
    guess : ChebyshevTrajectory
        Initial guess; its degree is the first degree tried.
    p0 : ndarray
        Initial guess of the unknown parameters (units of the problem).
    tol : float
        Relative residual tolerance (dimensionless, as in ``solve_bvp``).
    bc_tol : float, optional
        Absolute boundary-residual tolerance (units of the boundary residuals); defaults
        to ``tol``.
    max_degree : int
        Largest polynomial degree tried.
    max_newton : int
        Newton iterations allowed per degree.
    growth : float
        Factor (-) by which the degree grows when the residual test fails and no decay rate is
        known yet (afterwards the degree is predicted from the observed residual decay).
    degree_hint : int, optional
        Degree to jump to after the first one (e.g. the degree a neighbouring problem
        needed); the prediction takes over if it does not pass.
    coarse_tol : float, optional
        Coarse-to-fine start: at the first degree Newton stops once its step is below
        ``coarse_tol`` (relative, dimensionless) instead of at round-off, because that iterate
        is only the starting point of the next, finer degree (its own truncation error is far
        larger).
        Should the first degree nevertheless pass the residual test, Newton is resumed to
        the full accuracy before it is accepted. Default: full accuracy at every degree.

    Returns
    -------
    CollocationResult
        ``converged`` tells whether the solution may be used.

    Raises
    ------
    ValueError
        If the number of boundary conditions is not states + parameters.
    """
    t0 = time.perf_counter()
    bc_tol = tol if bc_tol is None else bc_tol
    traj, p = guess, np.asarray(p0, dtype=float).copy()
    n_bc = np.asarray(bc(traj.values[:, 0], traj.values[:, -1], p)).size
    if n_bc != traj.values.shape[0] + p.size:
        raise ValueError(f"{n_bc} boundary conditions for {traj.values.shape[0]} states and "
                         f"{p.size} parameters (need states + parameters)")
    if traj.degree > max_degree:
        traj = traj.resample(max_degree)
    degrees: list[int] = []
    residuals: list[float] = []
    history: list[tuple[int, float]] = []
    total_it = 0
    res, bcres = math.inf, math.inf
    message = "maximum degree reached"
    converged = False
    step_tol, res_tol = 1e-3 * tol, 1e-4 * tol
    loose = coarse_tol is not None and coarse_tol > step_tol
    while True:
        degrees.append(traj.degree)
        y, p, it, ok, _ = _newton(
            fun, jac, bc, bc_jac, traj.values, p, max_newton,
            step_tol=coarse_tol if loose else step_tol,
            res_tol=coarse_tol if loose else res_tol,
        )
        total_it += it
        traj = ChebyshevTrajectory(y)
        if not ok:
            message = f"Newton did not converge at degree {traj.degree} after {it} iterations"
            break
        res = _check_residual(fun, traj, p)
        if loose:
            # a residual near the loose Newton tolerance may be Newton's error rather than
            # truncation: finish Newton at this degree and test again
            if res <= max(tol, coarse_tol):  # type: ignore[type-var]
                y, p, it, ok, _ = _newton(fun, jac, bc, bc_jac, y, p, max_newton,
                                          step_tol=step_tol, res_tol=res_tol)
                total_it += it
                traj = ChebyshevTrajectory(y)
                if not ok:
                    message = (f"Newton did not converge at degree {traj.degree} after {it} "
                               "iterations")
                    break
                res = _check_residual(fun, traj, p)
        residuals.append(res)
        bcres = _max_abs(np.asarray(bc(y[:, 0], y[:, -1], p)))
        if res <= tol and bcres <= bc_tol:
            converged = True
            message = "converged"
            break
        history.append((traj.degree, res))
        new_deg = _next_degree(history, tol, growth)
        # a degree chosen from a decay rate or a hint is expected to be the last one: Newton
        # runs to full accuracy there; a blind step of the ladder stays coarse
        loose = loose and len(history) < 2
        if len(history) == 1 and degree_hint is not None and degree_hint > traj.degree:
            new_deg = degree_hint
            loose = False
        if new_deg > max_degree:
            if traj.degree >= max_degree:
                break
            new_deg = max_degree
        traj = traj.resample(new_deg)
    return CollocationResult(
        converged=converged,
        trajectory=traj,
        params=p,
        max_rel_residual=res,
        bc_residual=bcres,
        newton_iterations=total_it,
        degrees=tuple(degrees),
        message=message,
        seconds=time.perf_counter() - t0,
        residuals=tuple(residuals),
    )
