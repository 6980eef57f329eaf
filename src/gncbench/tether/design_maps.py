"""The design map: geodesic deployments over a grid of length ratio and duration, solved by
continuation (each solve warm-started from a grid neighbour).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .._validate import check_positive, check_range
from ..errors import ConvergenceError, InputError
from .geodesic import solve_geodesic
from .guesses import packaged_seed
from .problem import DEFAULT_TOL, ORBITS_RANGE, RATIO_RANGE, check_tol
from .results import GeodesicResult

__all__ = ["DesignMap", "design_map"]


FloatArray = NDArray[np.float64]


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
        Length ratios ``lf/l0`` (-), > 1; default 10 values from 2 to 20.
    orbits : sequence of float, optional
        Durations [orbits]; default 10 values from 0.5 to 3.
    l0 : float
        Initial length [L].
    tol : float
        Relative residual tolerance of every solve (dimensionless).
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
    tol = check_tol(tol)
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
    _, _, r_seed, o_seed = packaged_seed()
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
