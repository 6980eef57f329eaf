"""Solving the geodesic deployment/retrieval problem: :func:`solve_geodesic` and its
shortcuts (:func:`deployment`, :func:`retrieval`, :func:`fixed_duration_optimum`,
:func:`with_tol`).

The problem and its two formulations are stated in :mod:`gncbench.tether.problem`; the
collocation solver is :mod:`gncbench.tether._newton` (why it is hand-written is said there),
the initial guesses :mod:`gncbench.tether.guesses`, the result :mod:`gncbench.tether.results`.
A solve tries the guesses in order (warm start, mapped seed, straight line), each by the
coarse-to-fine degree ladder, and falls back to a homotopy from the seed problem.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from .._validate import check_choice, check_positive, check_range
from ..errors import ConvergenceError
from ._chebyshev import ChebyshevTrajectory
from ._newton import CollocationResult, solve_collocation
from .guesses import Guess, initial_guesses, packaged_seed
from .problem import DEFAULT_TOL, RATIO_RANGE, Formulation, GeodesicProblem, check_tol, make_bvp
from .results import GeodesicResult, package_result

__all__ = [
    "COARSE_TOL",
    "DEGREE_GROWTH",
    "HOMOTOPY_MIN_STEP",
    "MAX_DEGREE",
    "deployment",
    "fixed_duration_optimum",
    "retrieval",
    "solve_geodesic",
    "with_tol",
]

FloatArray = NDArray[np.float64]


DEGREE_GROWTH: float = 1.75
"""Second degree of the coarse-to-fine ladder relative to the first (16 -> 28): the residuals
at two degrees give the decay rate from which the final degree is predicted; 28 is close
enough to the final degree (30-80 in the design-map range) for a reliable rate and still a
cheap Newton system (measured over 37 problems)."""


COARSE_TOL: float = 1e-4
"""Relative Newton step at which the first (coarse) degree stops iterating: its truncation
residual is far above the tolerance (3.5e-2 in the cold start of the note's deployment,
docs/tether.md), so iterating it to round-off buys nothing for the finer degrees."""


MAX_DEGREE: int = 200
"""Largest polynomial degree before the solve is declared failed."""


HOMOTOPY_MIN_STEP: float = 1.0 / 256.0
"""Smallest continuation step (fraction of the way from the seed problem) before giving up."""


def _collocate(problem: GeodesicProblem, formulation: Formulation, tol: float, scale: float,
               guess: ChebyshevTrajectory, p0: FloatArray, max_degree: int,
               degree_hint: int | None = None) -> CollocationResult:
    fun, jac, bc, bc_jac = make_bvp(problem.l0 / scale, problem.lf / scale, problem.t_f,
                                     formulation)
    return solve_collocation(fun, jac, bc, bc_jac, guess, p0, tol=tol, max_degree=max_degree,
                             degree_hint=degree_hint, growth=DEGREE_GROWTH,
                             coarse_tol=COARSE_TOL)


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
        Relative residual tolerance of the collocation (dimensionless), 1e-10 to 1e-3.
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
        quasi-static libration it implies (``line_guess``), solved coarse-to-fine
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
    tol = check_tol(tol)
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
    guesses = initial_guesses(problem, formulation, scale, warm_start, initial_guess)
    res, label, attempts = _attempt(problem, formulation, tol, scale, guesses)
    if res is not None:
        return package_result(problem, formulation, tol, scale, res, label,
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


def _attempt(problem: GeodesicProblem, formulation: Formulation, tol: float, scale: float,
             guesses: list[Guess]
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


def _homotopy(problem: GeodesicProblem, formulation: Formulation, tol: float, scale: float
              ) -> tuple[GeodesicResult | None, str]:
    """Continuation from the seed problem in (log ratio, duration), halving failed steps."""
    _, _, r_seed, o_seed = packaged_seed()
    sign = 1.0 if problem.ratio > 1.0 else -1.0
    a0, a1 = math.log(r_seed), sign * math.log(problem.ratio)
    o1 = problem.orbits
    loose = max(tol, 1e-6)

    def at(lam: float) -> tuple[float, float]:
        return math.exp(sign * (a0 + lam * (a1 - a0))), o_seed + lam * (o1 - o_seed)

    start = GeodesicProblem(problem.l0, problem.l0 * at(0.0)[0], o_seed)
    res, label, _ = _attempt(start, "note", loose, scale,
                             initial_guesses(start, "note", scale, None, "auto"))
    if res is None:
        return None, "the seed problem itself did not converge"
    prev = package_result(start, "note", loose, scale, res, label, res.seconds)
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


def deployment(l0: float = 1.0, ratio: float = 10.0, orbits: float = 1.0, **kwargs: Any
               ) -> GeodesicResult:
    """Deployment from ``l0`` to ``ratio * l0`` (default: the note's, 10x in one orbit).

    Parameters
    ----------
    l0 : float
        Initial length [L].
    ratio : float
        ``lf / l0`` (-), > 1.
    orbits : float
        Duration [orbits].
    **kwargs
        Passed to :func:`solve_geodesic`.

    Returns
    -------
    GeodesicResult
        The converged geodesic (see :func:`solve_geodesic`).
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
        ``l0 / lf`` (-), > 1.
    orbits : float
        Duration [orbits].
    **kwargs
        Passed to :func:`solve_geodesic`.

    Returns
    -------
    GeodesicResult
        The converged geodesic (see :func:`solve_geodesic`).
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
        Relative residual tolerance (dimensionless); defaults to the one of ``note``.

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


def with_tol(result: GeodesicResult, tol: float) -> GeodesicResult:
    """Re-solve ``result``'s problem at another tolerance, warm-started (convergence studies).

    Parameters
    ----------
    result : GeodesicResult
        A solution (warm start, same formulation and length scale).
    tol : float
        New relative residual tolerance, 1e-10 to 1e-3 (dimensionless).

    Returns
    -------
    GeodesicResult
        The converged geodesic at tolerance ``tol``.
    """
    pr = result.problem
    return solve_geodesic(pr.l0, pr.lf, pr.orbits, tol=tol,
                          formulation=result.diagnostics.formulation,  # type: ignore[arg-type]
                          warm_start=result, length_scale=result.length_scale)
