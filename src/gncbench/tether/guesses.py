"""Initial guesses of the geodesic solve: a neighbouring solution (warm start), the packaged
seed mapped to the problem, and the straight-line cold start; all nondimensional.
"""

from __future__ import annotations

import math
from functools import lru_cache
from importlib import resources

import numpy as np
from numpy.typing import NDArray

from . import dynamics
from ._chebyshev import ChebyshevTrajectory, clenshaw_curtis_integral, lobatto_data
from .problem import Formulation, GeodesicProblem, rescale_nd
from .results import GeodesicResult

__all__ = [
    "SEED_FILE",
    "START_DEGREE",
    "WARM_DEGREE",
    "Guess",
    "guess_from_seed",
    "initial_guesses",
    "line_guess",
    "mirror",
    "packaged_seed",
]


FloatArray = NDArray[np.float64]


SEED_FILE: str = "tether_seed.csv"
"""Packaged nondimensional deployment geodesic (ratio 10, one orbit) used as initial guess;
regenerate with ``gncbench tether seed`` (a test checks it is current)."""


START_DEGREE: int = 16
"""Degree of the first Newton solve from a mapped (non-exact) guess; cheap, and enough to
resolve the shape of every geodesic in the allowed ranges."""


WARM_DEGREE: int = 24
"""Lowest degree at which a warm start (continuation) re-enters the degree ladder (it enters at
half the neighbour's degree, then jumps to the neighbour's degree)."""


Guess = tuple[str, ChebyshevTrajectory, FloatArray, int | None]
"""An initial guess: label, trajectory, parameters, degree hint."""


# ----------------------------------------------------------------------------------------
# initial guesses
@lru_cache(maxsize=1)
def packaged_seed() -> tuple[FloatArray, float, float, float]:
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


def mirror(values: FloatArray, t_f: float) -> FloatArray:
    """Time-reversal + reflection symmetry (deployment <-> retrieval), nondimensional.

    ``(q, p, l, t*, p_q, p_p, p_l)(s) -> (-q, p, l, t*_f - t*, p_q, -p_p, -p_l)(1 - s)``;
    the Chebyshev points are symmetric, so reversing s reverses the columns.

    Parameters
    ----------
    values : ndarray, shape (7, n + 1)
        Nondimensional state at the Lobatto points.
    t_f : float
        Duration in normalised time t* (rad).

    Returns
    -------
    ndarray, shape (7, n + 1)
        The mirrored state (a new array), nondimensional as ``values``.
    """
    v = values[:, ::-1].copy()
    v[0] *= -1.0
    v[3] = t_f - v[3]
    v[5] *= -1.0
    v[6] *= -1.0
    return v


def guess_from_seed(ratio: float, t_f: float, degree: int | None) -> tuple[ChebyshevTrajectory,
                                                                            FloatArray]:
    """Map the seed geodesic (ratio 10, one orbit) to ``ratio`` (< 1: retrieval) and ``t_f``.

    Lengths are mapped in the logarithm (``l -> l^(ln r / ln r_seed)``), time and the
    transformed time are stretched by ``t_f / t_seed``, angles and costates scaled by the
    mean log-rate ``ln r / t_f`` relative to the seed's. Exact for the seed's own problem.

    Parameters
    ----------
    ratio : float
        Length ratio lf / l0 (dimensionless).
    t_f : float
        Duration in normalised time t* = Omega t (rad).
    degree : int or None
        Degree to resample to; None keeps the seed's.

    Returns
    -------
    trajectory : ChebyshevTrajectory
        The mapped state, nondimensional with ``l0`` (for a retrieval, lengths divided by
        ``l0`` of the retrieval), at the requested degree.
    params : ndarray, shape (1,)
        ``[tau_f]`` of the mapped trajectory (nondimensional).
    """
    values, tau_seed, r_seed, orb_seed = packaged_seed()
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
    tau_f = tau_seed if (k == 1.0 and c == 1.0) else t_f / clenshaw_curtis_integral(v[2])
    if ratio < 1.0:
        # retrieval l0 -> l0 * ratio is the mirror of deployment (l0 * ratio) -> l0, whose
        # nondimensional form (lengths / l0 * ratio) is v; rescale lengths by ratio.
        v = mirror(v, t_f)
        v = rescale_nd(v, ratio)
        tau_f = tau_f / ratio
    traj = ChebyshevTrajectory(v)
    if degree is not None and degree != traj.degree:
        traj = traj.resample(degree)
    return traj, np.array([tau_f])


def line_guess(ratio: float, t_f: float, degree: int) -> tuple[ChebyshevTrajectory, FloatArray]:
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
    about a fifth and converges on more problems (measured on a 50-problem grid of ratios and
    durations).

    Parameters
    ----------
    ratio : float
        Length ratio lf / l0 (dimensionless).
    t_f : float
        Duration in normalised time t* = Omega t (rad).
    degree : int
        Polynomial degree of the guess.

    Returns
    -------
    trajectory : ChebyshevTrajectory
        The guessed state, nondimensional with ``l0`` (``l`` from 1 to ``ratio``).
    params : ndarray, shape (1,)
        ``[tau_f]``, the duration over the mean length (nondimensional).
    """
    s, _, dmat = lobatto_data(degree)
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


def _params(formulation: Formulation, tau_f_nd: float, p_t_nd: float = 0.0) -> FloatArray:
    if formulation == "fixed_duration":
        return np.array([tau_f_nd, p_t_nd])
    return np.array([tau_f_nd])


def initial_guesses(problem: GeodesicProblem, formulation: Formulation, scale: float,
             warm: GeodesicResult | None, mode: str) -> list[Guess]:
    """Initial guesses in the order they are tried (all nondimensional with ``scale``).

    Parameters
    ----------
    problem : GeodesicProblem
        The manoeuvre.
    formulation : {"note", "fixed_duration"}
        Problem solved.
    scale : float
        Reference length of the nondimensionalisation [L].
    warm : GeodesicResult or None
        A neighbouring solution (warm start).
    mode : {"auto", "cold", "line"}
        ``initial_guess`` of :func:`~gncbench.tether.solve_geodesic`.

    Returns
    -------
    list of Guess
        ``(label, trajectory, parameters, degree hint)`` in the order they are to be tried:
        one or two ``"warm"`` ones (``mode="auto"`` and a ``warm`` that goes the same way),
        then ``"seed"`` (``mode="auto"``), then ``"line"`` (always).
    """
    r, t_f = problem.ratio, problem.t_f
    l0_nd = problem.l0 / scale
    out: list[Guess] = []
    if mode == "auto" and warm is not None and (warm.problem.ratio > 1.0) == (r > 1.0):
        traj, p0 = _warm_guess(problem, formulation, scale, warm)
        entry = max(WARM_DEGREE, traj.degree // 2)
        if entry < traj.degree:
            out.append(("warm", traj.resample(entry), p0, traj.degree))
        out.append(("warm", traj, p0, None))  # at the neighbour's own degree, if that fails
    if mode == "auto":
        _, _, r_seed, orb_seed = packaged_seed()
        exact = _is_seed_problem(r, problem.orbits, r_seed, orb_seed)
        traj, p0 = guess_from_seed(r, t_f, None if exact else START_DEGREE)
        out.append(("seed", ChebyshevTrajectory(rescale_nd(traj.values, l0_nd)),
                    _params(formulation, float(p0[0]) / l0_nd), None))
    traj, p0 = line_guess(r, t_f, START_DEGREE)
    out.append(("line", ChebyshevTrajectory(rescale_nd(traj.values, l0_nd)),
                _params(formulation, float(p0[0]) / l0_nd), None))
    return out


def _warm_guess(problem: GeodesicProblem, formulation: Formulation, scale: float,
                warm: GeodesicResult) -> tuple[ChebyshevTrajectory, FloatArray]:
    """Map a neighbouring solution to this problem: lengths in the logarithm, time linearly."""
    v = rescale_nd(np.array(warm.polynomial.values, dtype=float), warm.length_scale / scale)
    k = math.log(problem.ratio) / math.log(warm.problem.ratio)
    c = problem.t_f / warm.problem.t_f
    l0_nd = problem.l0 / scale
    v[2] = l0_nd * (v[2] / v[2, 0]) ** k
    v[3] *= c
    tau_f_nd = problem.t_f / clenshaw_curtis_integral(v[2])
    p_t_nd = warm.p_t / scale**2 if warm.diagnostics.formulation == "fixed_duration" else 0.0
    # restart the degree ladder low: Newton on the cheap low-degree system absorbs the change
    # of problem, the final degree then needs one or two iterations
    return ChebyshevTrajectory(v), _params(formulation, tau_f_nd, p_t_nd)


def _is_seed_problem(r: float, orbits: float, r_seed: float, orb_seed: float) -> bool:
    rr = r if r > 1.0 else 1.0 / r
    return math.isclose(rr, r_seed, rel_tol=1e-12) and math.isclose(orbits, orb_seed,
                                                                     rel_tol=1e-12)
