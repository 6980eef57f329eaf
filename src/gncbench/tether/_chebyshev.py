"""Chebyshev-Lobatto basis on s in [0, 1]: nodes, interpolation, differentiation, quadrature.

The polynomial of degree ``n`` is stored by its values at the ``n + 1`` Chebyshev-Lobatto
points (:func:`chebyshev_nodes`); :class:`ChebyshevTrajectory` evaluates, differentiates and
resamples it. The collocation operators map these values to the ``n`` first-kind Chebyshev
points, where the differential equation is imposed (rectangular collocation, Driscoll & Hale).
The operators are pure functions of the degree: they are cached and returned read-only.

References
----------
T. A. Driscoll, N. Hale, "Rectangular spectral collocation", IMA J. Numer. Anal. 36 (2016).
L. N. Trefethen, *Spectral Methods in MATLAB*, SIAM (2000), ch. 6 (differentiation matrix).
J.-P. Berrut, L. N. Trefethen, "Barycentric Lagrange interpolation", SIAM Rev. 46 (2004).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "ChebyshevTrajectory",
    "barycentric_matrix",
    "chebyshev_nodes",
    "check_operators",
    "clenshaw_curtis_integral",
    "clenshaw_curtis_weights",
    "collocation_operators",
    "differentiation_matrix",
    "first_kind_nodes",
    "integration_operator",
    "lobatto_data",
    "lobatto_weights",
    "quadrature_operators",
    "read_only",
    "resample_matrix",
    "uniform_matrix",
]


FloatArray = NDArray[np.float64]


def chebyshev_nodes(n: int) -> FloatArray:
    """Chebyshev-Lobatto points of degree ``n`` on [0, 1], increasing (``n + 1`` points).

    Parameters
    ----------
    n : int
        Polynomial degree.

    Returns
    -------
    ndarray, shape (n + 1,)
        The points ``(1 - cos(pi j / n)) / 2``, from 0 to 1 (dimensionless).
    """
    return 0.5 * (1.0 - np.cos(np.pi * np.arange(n + 1) / n))


def lobatto_weights(n: int) -> FloatArray:
    """Barycentric weights of the Chebyshev-Lobatto points of degree ``n``.

    Parameters
    ----------
    n : int
        Polynomial degree.

    Returns
    -------
    ndarray, shape (n + 1,)
        ``(-1)^j``, halved at both ends (dimensionless; barycentric weights are defined up to
        a common factor).
    """
    w = (-1.0) ** np.arange(n + 1)
    w[0] *= 0.5
    w[-1] *= 0.5
    return w


def barycentric_matrix(nodes: FloatArray, weights: FloatArray, x: FloatArray) -> FloatArray:
    """Matrix ``P`` with ``P @ values`` = the interpolating polynomial at ``x``.

    Parameters
    ----------
    nodes, weights : ndarray, shape (n + 1,)
        Interpolation nodes and their barycentric weights (dimensionless).
    x : ndarray, shape (k,)
        Evaluation points (dimensionless, the variable of ``nodes``).

    Returns
    -------
    ndarray, shape (k, n + 1)
        Interpolation matrix (dimensionless): row ``i`` holds the barycentric coefficients of
        ``x[i]``, a unit row where ``x[i]`` is a node.
    """
    diff = x[:, None] - nodes[None, :]
    exact = diff == 0.0
    hit = exact.any()  # rare (an evaluation point on a node): the masking only then
    if hit:
        diff[exact] = 1.0
    c = weights[None, :] / diff
    p = c / c.sum(axis=1, keepdims=True)
    if hit:
        rows = np.nonzero(exact.any(axis=1))[0]
        p[rows] = exact[rows].astype(float)
    return p


@lru_cache(maxsize=64)
def lobatto_data(n: int) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Nodes, barycentric weights and differentiation matrix of degree ``n`` (cached,
    read-only; :func:`chebyshev_nodes` and :func:`differentiation_matrix` return fresh
    arrays for callers that modify them)."""
    return (read_only(chebyshev_nodes(n)), read_only(lobatto_weights(n)),
            read_only(differentiation_matrix(n)))


def differentiation_matrix(n: int) -> FloatArray:
    """Chebyshev differentiation matrix on the points of :func:`chebyshev_nodes` (d/ds).

    Parameters
    ----------
    n : int
        Polynomial degree.

    Returns
    -------
    ndarray, shape (n + 1, n + 1)
        ``D`` with ``D @ f(nodes)`` = ``df/ds`` at the nodes [per unit s].
    """
    s = chebyshev_nodes(n)
    w = lobatto_weights(n)
    ds = s[:, None] - s[None, :]
    np.fill_diagonal(ds, 1.0)
    d = (w[None, :] / w[:, None]) / ds
    np.fill_diagonal(d, 0.0)
    np.fill_diagonal(d, -d.sum(axis=1))  # negative-sum trick (Baltensperger & Trummer)
    return d


def read_only(a: FloatArray) -> FloatArray:
    """Make ``a`` read-only (for cached arrays) and return it.

    Parameters
    ----------
    a : ndarray
        The array (any units).

    Returns
    -------
    ndarray
        ``a`` itself (not a copy), now not writable (same units as ``a``).
    """
    a.setflags(write=False)
    return a


def first_kind_nodes(n: int) -> FloatArray:
    """The ``n`` first-kind Chebyshev points on [0, 1], increasing (the collocation points).

    Parameters
    ----------
    n : int
        Polynomial degree.

    Returns
    -------
    ndarray, shape (n,)
        The points ``(1 - cos(pi (2 j + 1) / (2 n))) / 2`` in (0, 1) (dimensionless).
    """
    return 0.5 * (1.0 - np.cos(np.pi * (2.0 * np.arange(n) + 1.0) / (2.0 * n)))


@lru_cache(maxsize=64)
def collocation_operators(n: int) -> tuple[FloatArray, FloatArray, FloatArray]:
    """First-kind points, interpolation and differentiation onto them (cached, read-only).

    Returns ``(s_c, P, P D)``: the ``n`` first-kind Chebyshev points, the (n, n+1) matrix that
    interpolates Lobatto values onto them and the one that differentiates then interpolates.
    Pure functions of the degree, so caching them is safe (the arrays are made read-only).
    """
    s_c = first_kind_nodes(n)
    pmat = barycentric_matrix(chebyshev_nodes(n), lobatto_weights(n), s_c)
    return read_only(s_c), read_only(pmat), read_only(pmat @ differentiation_matrix(n))


@lru_cache(maxsize=64)
def check_operators(n: int) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Check grid of the residual test and its value/derivative matrices (cached, read-only)."""
    # midpoints between Lobatto points and between first-kind points: none is a collocation
    # point, and the grid is dense enough to see the polynomial's error between nodes.
    s_chk = np.linspace(0.0, 1.0, 2 * n + 2)[1:-1] + 0.25 / (2 * n + 1)
    s_chk = s_chk[s_chk < 1.0]
    pmat = barycentric_matrix(chebyshev_nodes(n), lobatto_weights(n), s_chk)
    return (read_only(s_chk), read_only(pmat),
            read_only(pmat @ differentiation_matrix(n)))


@lru_cache(maxsize=64)
def resample_matrix(n: int, m: int) -> FloatArray:
    """Matrix mapping values at the degree-``n`` Lobatto points to the degree-``m`` ones.

    The transpose is returned ready for ``values @ matrix`` (shape (n+1, m+1)); cached and
    read-only.
    """
    pmat = barycentric_matrix(chebyshev_nodes(n), lobatto_weights(n), chebyshev_nodes(m))
    return read_only(np.ascontiguousarray(pmat.T))


@lru_cache(maxsize=64)
def uniform_matrix(n: int, m: int) -> FloatArray:
    """Matrix (transposed, (n+1, m)) evaluating a degree-``n`` polynomial on ``m`` uniform
    points of [0, 1] (both ends included); cached and read-only."""
    pmat = barycentric_matrix(chebyshev_nodes(n), lobatto_weights(n),
                              np.linspace(0.0, 1.0, m))
    return read_only(np.ascontiguousarray(pmat.T))


@dataclass(frozen=True)
class ChebyshevTrajectory:
    """A vector polynomial given by its values at Chebyshev-Lobatto points on s in [0, 1].

    Attributes
    ----------
    values : ndarray, shape (n_state, n + 1)
        Values at :func:`chebyshev_nodes` ``(n)``.
    """

    values: FloatArray

    @property
    def degree(self) -> int:
        """Polynomial degree ``n``."""
        return int(self.values.shape[1] - 1)

    @property
    def nodes(self) -> FloatArray:
        """The Chebyshev-Lobatto points on [0, 1]."""
        return chebyshev_nodes(self.degree)

    def __call__(self, s: FloatArray | float) -> FloatArray:
        """Evaluate at ``s`` in [0, 1]; returns shape (n_state,) or (n_state, k).

        Parameters
        ----------
        s : float or ndarray
            Points of [0, 1] (``s = tau / tau_f``, dimensionless).

        Returns
        -------
        ndarray, shape (n_state,) or (n_state, k)
            The polynomial at ``s`` (shape (n_state,) for a scalar ``s``), in the units of
            :attr:`values`.
        """
        x = np.atleast_1d(np.asarray(s, dtype=float))
        nodes, weights, _ = lobatto_data(self.degree)
        out = self.values @ barycentric_matrix(nodes, weights, x).T
        return out[:, 0] if np.ndim(s) == 0 else out

    def derivative(self, s: FloatArray | float) -> FloatArray:
        """Derivative d/ds at ``s``.

        Parameters
        ----------
        s : float or ndarray
            Points of [0, 1] (``s = tau / tau_f``, dimensionless).

        Returns
        -------
        ndarray, shape (n_state,) or (n_state, k)
            d/ds of the polynomial at ``s`` (shape (n_state,) for a scalar ``s``) [units of
            :attr:`values`, per unit s].
        """
        d = ChebyshevTrajectory(self.values @ lobatto_data(self.degree)[2].T)
        return d(s)

    def resample(self, n: int) -> ChebyshevTrajectory:
        """The same polynomial (degree <= n) or its interpolant, at degree ``n``.

        Parameters
        ----------
        n : int
            New polynomial degree.

        Returns
        -------
        ChebyshevTrajectory
            The trajectory of degree ``n`` (``self`` if ``n`` is its degree): the same polynomial
            if ``n`` >= its degree, else its interpolant at the degree-``n`` Lobatto points.
        """
        if n == self.degree:
            return self
        return ChebyshevTrajectory(self.values @ resample_matrix(self.degree, n))

    def uniform(self, m: int) -> FloatArray:
        """Values on ``m`` uniform points of [0, 1] (ends included), shape (n_state, m).

        Parameters
        ----------
        m : int
            Number of uniform points [count, >= 2].

        Returns
        -------
        ndarray, shape (n_state, m)
            The polynomial at ``np.linspace(0, 1, m)``, in the units of :attr:`values`.
        """
        return self.values @ uniform_matrix(self.degree, m)


@lru_cache(maxsize=64)
def quadrature_operators(n: int) -> tuple[FloatArray, FloatArray]:
    """Solution operator of ``u' = g`` at degree ``n`` (cached, read-only).

    Returns ``(G, w)``: with ``g`` given at the ``n`` first-kind points, the degree-``n``
    polynomial with ``P D u = g`` and ``u(0) = 0`` has Lobatto values ``G @ g``; ``w = G[-1]``
    gives ``u(1)`` (a quadrature rule). Any other solution is ``G @ g + c``.
    """
    _, _, drect = collocation_operators(n)
    square = np.vstack([drect, np.eye(1, n + 1)])  # derivative rows + the value at s = 0
    inv = np.linalg.inv(square)
    g = np.ascontiguousarray(inv[:, :n])
    return read_only(g), read_only(g[-1].copy())


@lru_cache(maxsize=64)
def integration_operator(n: int) -> FloatArray:
    """``P G`` (n, n): a rate at the first-kind points -> its integral ``G g`` there (cached)."""
    g, _ = quadrature_operators(n)
    _, pmat, _ = collocation_operators(n)
    return read_only(pmat @ g)


def clenshaw_curtis_integral(values: FloatArray) -> float:
    """Clenshaw-Curtis integral over s in [0, 1] of a function given at Chebyshev points.

    Parameters
    ----------
    values : ndarray, shape (..., n + 1)
        Values at :func:`chebyshev_nodes` ``(n)`` (last axis), (any units).

    Returns
    -------
    float
        The integral over s in [0, 1] [units of ``values``; s is dimensionless]. It is
        converted to a float, so ``values`` must hold a single function.
    """
    return float(clenshaw_curtis_weights(values.shape[-1] - 1) @ values)


@lru_cache(maxsize=32)
def clenshaw_curtis_weights(n: int) -> FloatArray:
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
