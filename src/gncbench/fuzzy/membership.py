"""Membership functions: triangular, trapezoidal, Gaussian and general piecewise-linear.

Every membership function is a frozen dataclass, validated on construction (points out of
order, non-finite numbers or memberships outside [0, 1] raise :class:`InputError`), and
callable on scalars or arrays.

The piecewise-linear functions all reduce to one form, a list of ``(x, mu)`` points with
non-decreasing ``x`` (the IEC 61131-7 ``TERM t := (x1, mu1) (x2, mu2) ...`` form). Between the
points the membership is interpolated linearly; left of the first point and right of the last it
is held constant (IEC 61131-7, clause on membership functions). Where two points share the same
``x`` (a vertical edge, e.g. a shoulder at the end of the range) the membership *at* that ``x``
is the larger of the two values, so the function is upper semi-continuous; this choice has no
effect on any integral. This form is what the exact centroid integrates in closed form
(:mod:`gncbench.fuzzy.engine`).

Hand-written rather than taken from scikit-fuzzy because the engine needs the breakpoints
themselves (for closed-form integration and for the compiled kernel), not sampled values.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError

__all__ = [
    "Gaussian",
    "MembershipFunction",
    "PiecewiseLinear",
    "Trapezoidal",
    "Triangular",
]

# Kernel encodings (see compiled.compile_system).
KIND_PIECEWISE_LINEAR = 0
KIND_GAUSSIAN = 1


def _finite(name: str, value: Any) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(name, value, "a finite real number") from None
    if not math.isfinite(x):
        raise InputError(name, value, "a finite real number")
    return x


def _ordered(names: tuple[str, ...], values: tuple[float, ...]) -> None:
    for k in range(1, len(values)):
        if values[k] < values[k - 1]:
            raise InputError(
                names[k],
                values[k],
                f">= {names[k - 1]} = {values[k - 1]!r}",
                "membership-function points must be in non-decreasing order",
            )


@dataclass(frozen=True)
class PiecewiseLinear:
    """Piecewise-linear membership function through ``(x, mu)`` points.

    Parameters
    ----------
    points : sequence of (float, float)
        Breakpoints ``(x, mu)``; ``x`` non-decreasing (same unit as the variable), ``mu`` in
        [0, 1]. At least one point. Constant extension outside the first and last point.

    Examples
    --------
    >>> f = PiecewiseLinear(((0.0, 0.0), (1.0, 1.0), (2.0, 0.0)))
    >>> float(f(0.5)), float(f(3.0))
    (0.5, 0.0)
    """

    points: tuple[tuple[float, float], ...]

    def __post_init__(self) -> None:
        try:
            pts = tuple((p[0], p[1]) for p in self.points)
        except (TypeError, IndexError):
            raise InputError("points", self.points, "a sequence of (x, mu) pairs") from None
        if len(pts) < 1:
            raise InputError("points", self.points, "at least one (x, mu) point")
        clean = []
        for k, (x, mu) in enumerate(pts):
            xf = _finite(f"points[{k}].x", x)
            mf = _finite(f"points[{k}].mu", mu)
            if not 0.0 <= mf <= 1.0:
                raise InputError(f"points[{k}].mu", mu, "0 <= mu <= 1")
            clean.append((xf, mf))
        xs = tuple(p[0] for p in clean)
        _ordered(tuple(f"points[{k}].x" for k in range(len(xs))), xs)
        object.__setattr__(self, "points", tuple(clean))

    @property
    def is_piecewise_linear(self) -> bool:
        """True: the centroid of sets built from it is computed exactly."""
        return True

    @property
    def breakpoints(self) -> tuple[tuple[float, float], ...]:
        """The ``(x, mu)`` points of the function."""
        return self.points

    def __call__(self, x: ArrayLike) -> NDArray[np.float64]:
        """Membership degree(s) of ``x`` (array of the same shape, values in [0, 1]).

        Parameters
        ----------
        x : array_like
            Value(s) of the variable (its unit).

        Returns
        -------
        ndarray, same shape as ``x``
            Membership degrees in [0, 1] (dimensionless).
        """
        return _pl_eval(self.points, np.asarray(x, dtype=float))


def _pl_eval(points: tuple[tuple[float, float], ...], x: NDArray[np.float64]) -> NDArray:
    xp = np.array([p[0] for p in points])
    fp = np.array([p[1] for p in points])
    y = np.interp(x, xp, fp)
    # np.interp forms the slope (f1 - f0) / (x1 - x0) first, which overflows to inf on a
    # segment narrower than about 1/DBL_MAX (subnormal widths): there, the kernel's form
    # f0 + (f1 - f0) (x - x0) / (x1 - x0), which stays within [f0, f1].
    off = ~np.isnan(x) & ~((y >= fp.min()) & (y <= fp.max()))
    if off.any():
        y = np.array(y, dtype=float)
        y[off] = [_pl_point(xp, fp, float(v)) for v in np.broadcast_to(x, y.shape)[off]]
    # Vertical edges: at a repeated abscissa take the larger value (upper semi-continuous).
    for k in range(1, len(xp)):
        if xp[k] == xp[k - 1]:
            y = np.where(x == xp[k], np.maximum(y, max(fp[k], fp[k - 1])), y)
    return y


def _pl_point(xp: NDArray[np.float64], fp: NDArray[np.float64], x: float) -> float:
    """Membership at one ``x`` by the kernel's formula: the largest value over the segments
    that hold ``x`` (``gncbench.fuzzy._kernel._pl``)."""
    if x < xp[0]:
        return float(fp[0])
    if x > xp[-1]:
        return float(fp[-1])
    best = 0.0
    for k in range(xp.size - 1):
        if xp[k] <= x <= xp[k + 1] and xp[k + 1] > xp[k]:
            best = max(best, float(fp[k] + (fp[k + 1] - fp[k]) * (x - xp[k])
                                   / (xp[k + 1] - xp[k])))
    return best


@dataclass(frozen=True)
class Triangular:
    """Triangular membership function with feet ``a``, ``c`` and peak ``b`` (a <= b <= c).

    ``a == b`` or ``b == c`` gives a vertical edge (a shoulder), as MATLAB's ``trimf``.

    Examples
    --------
    >>> float(Triangular(0.0, 1.0, 3.0)(2.0))
    0.5
    """

    a: float
    b: float
    c: float

    def __post_init__(self) -> None:
        vals = tuple(_finite(n, getattr(self, n)) for n in ("a", "b", "c"))
        _ordered(("a", "b", "c"), vals)
        for n, v in zip(("a", "b", "c"), vals, strict=True):
            object.__setattr__(self, n, v)

    is_piecewise_linear = True

    @property
    def breakpoints(self) -> tuple[tuple[float, float], ...]:
        """The ``(x, mu)`` points: ``(a, 0), (b, 1), (c, 0)``."""
        return ((self.a, 0.0), (self.b, 1.0), (self.c, 0.0))

    def __call__(self, x: ArrayLike) -> NDArray[np.float64]:
        """Membership degree(s) of ``x``.

        Parameters
        ----------
        x : array_like
            Value(s) of the variable (its unit).

        Returns
        -------
        ndarray, same shape as ``x``
            Membership degrees in [0, 1] (dimensionless).
        """
        return _pl_eval(self.breakpoints, np.asarray(x, dtype=float))


@dataclass(frozen=True)
class Trapezoidal:
    """Trapezoidal membership function: 0 at ``a``, 1 on ``[b, c]``, 0 at ``d`` (a<=b<=c<=d).

    Examples
    --------
    >>> float(Trapezoidal(0.0, 1.0, 2.0, 4.0)(3.0))
    0.5
    """

    a: float
    b: float
    c: float
    d: float

    def __post_init__(self) -> None:
        vals = tuple(_finite(n, getattr(self, n)) for n in ("a", "b", "c", "d"))
        _ordered(("a", "b", "c", "d"), vals)
        for n, v in zip(("a", "b", "c", "d"), vals, strict=True):
            object.__setattr__(self, n, v)

    is_piecewise_linear = True

    @property
    def breakpoints(self) -> tuple[tuple[float, float], ...]:
        """The ``(x, mu)`` points: ``(a, 0), (b, 1), (c, 1), (d, 0)``."""
        return ((self.a, 0.0), (self.b, 1.0), (self.c, 1.0), (self.d, 0.0))

    def __call__(self, x: ArrayLike) -> NDArray[np.float64]:
        """Membership degree(s) of ``x``.

        Parameters
        ----------
        x : array_like
            Value(s) of the variable (its unit).

        Returns
        -------
        ndarray, same shape as ``x``
            Membership degrees in [0, 1] (dimensionless).
        """
        return _pl_eval(self.breakpoints, np.asarray(x, dtype=float))


@dataclass(frozen=True)
class Gaussian:
    """Gaussian membership function ``exp(-(x - mean)^2 / (2 sigma^2))``.

    Not piecewise linear: output sets that use it are defuzzified in the sampled mode (see
    :class:`gncbench.fuzzy.FuzzySystem`, ``samples``).

    Parameters
    ----------
    mean : float
        Centre (unit of the variable).
    sigma : float
        Standard deviation, > 0 (unit of the variable).

    Examples
    --------
    >>> round(float(Gaussian(0.0, 1.0)(1.0)), 6)
    0.606531
    """

    mean: float
    sigma: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "mean", _finite("mean", self.mean))
        s = _finite("sigma", self.sigma)
        if s <= 0.0:
            raise InputError("sigma", self.sigma, "> 0")
        object.__setattr__(self, "sigma", s)

    is_piecewise_linear = False

    @property
    def breakpoints(self) -> None:
        """None: a Gaussian has no breakpoints."""
        return None

    def __call__(self, x: ArrayLike) -> NDArray[np.float64]:
        """Membership degree(s) of ``x``.

        Parameters
        ----------
        x : array_like
            Value(s) of the variable (its unit).

        Returns
        -------
        ndarray, same shape as ``x``
            ``exp(-(x - mean)^2 / (2 sigma^2))``, in [0, 1] (dimensionless).
        """
        z = (np.asarray(x, dtype=float) - self.mean) / self.sigma
        return np.exp(-0.5 * z * z)


MembershipFunction = PiecewiseLinear | Triangular | Trapezoidal | Gaussian
"""Any of the membership-function classes."""
