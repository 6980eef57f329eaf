"""Chebyshev collocation solver for smooth two-point boundary-value problems.

Why hand-written instead of :func:`scipy.integrate.solve_bvp`: SciPy's solver is a 4th-order
Lobatto collocation; at the relative residual 1e-8 asked for here it needs about two thousand
mesh nodes for the geodesic problem and spends ~0.1-0.3 s per solve. The geodesic trajectories
are analytic functions of tau, so a global polynomial (Chebyshev) collocation converges
spectrally: 30-50 nodes reach 1e-10, and Newton's method on the few hundred unknowns is a
millisecond dense solve. No library solver in the dependencies does spectral collocation for
boundary-value problems with unknown parameters; written here, it can also exploit what a
generic one would not: a coarse-to-fine degree ladder with loose Newton on the coarse
degrees, exact elimination of the states that are integrals of the others (quadrature
states, :class:`_Factorisation`), Broyden steps that reuse the LU, and LAPACK called directly.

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
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray
from scipy.linalg.lapack import dgetrf, dgetrs

__all__ = [
    "ChebyshevTrajectory",
    "CollocationResult",
    "barycentric_matrix",
    "chebyshev_nodes",
    "differentiation_matrix",
    "solve_collocation",
]

FloatArray = NDArray[np.float64]
# f(s, y, p) -> (n, m); jac(s, y, p) -> (dfdy (n, n, m), dfdp (n, k, m))
OdeFun = Callable[[FloatArray, FloatArray, FloatArray], FloatArray]
OdeJac = Callable[[FloatArray, FloatArray, FloatArray], tuple[FloatArray, FloatArray]]
BcFun = Callable[[FloatArray, FloatArray, FloatArray], FloatArray]
BcJac = Callable[[FloatArray, FloatArray, FloatArray], tuple[FloatArray, FloatArray, FloatArray]]


CHORD_CONTRACTION: float = 0.5
"""A Newton factorisation is reused while each step cuts the residual norm by at least this
factor; otherwise the Jacobian is rebuilt and refactorised. The steps on a reused
factorisation are Broyden steps (:func:`_broyden_step`: a residual, a triangular solve and a
few dot products, against up to ten times more for a factorisation). With plain chord steps
0.3 was best (0.1 -> 0.3 saved a sixth of the factorisations); the Broyden steps contract
faster, and 0.5 saves one of the three factorisations of the note's cold start at degree 16
for one more iteration (0.3: no factorisation saved; 0.7 and above: more iterations on other
problems, measured)."""

MAX_BROYDEN: int = 8
"""Broyden updates at most on one factorisation before it is rebuilt (bounds the work and the
memory of the update recursion, which grow with the number of updates)."""

ELIMINATE_FROM_DEGREE: int = 20
"""Lowest degree at which the quadrature states are eliminated (:class:`_Factorisation`).
Below it the dense LU is a few hundredths of a millisecond even without elimination, less
than the elimination's own array bookkeeping in the assembly and in every solve: at degree 16
the full 120 x 120 system made the note's cold start 4-6 % faster than the 88 x 88 one with
t* and p_q eliminated (measured before q was eliminated too); at degree 28 and above the
elimination pays."""


def chebyshev_nodes(n: int) -> FloatArray:
    """Chebyshev-Lobatto points of degree ``n`` on [0, 1], increasing (``n + 1`` points)."""
    return 0.5 * (1.0 - np.cos(np.pi * np.arange(n + 1) / n))


def _lobatto_weights(n: int) -> FloatArray:
    w = (-1.0) ** np.arange(n + 1)
    w[0] *= 0.5
    w[-1] *= 0.5
    return w


def barycentric_matrix(nodes: FloatArray, weights: FloatArray, x: FloatArray) -> FloatArray:
    """Matrix ``P`` with ``P @ values`` = the interpolating polynomial at ``x``.

    Parameters
    ----------
    nodes, weights : ndarray, shape (n + 1,)
        Interpolation nodes and their barycentric weights.
    x : ndarray, shape (k,)
        Evaluation points.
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
def _lobatto_data(n: int) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Nodes, barycentric weights and differentiation matrix of degree ``n`` (cached,
    read-only; :func:`chebyshev_nodes` and :func:`differentiation_matrix` return fresh
    arrays for callers that modify them)."""
    return (_read_only(chebyshev_nodes(n)), _read_only(_lobatto_weights(n)),
            _read_only(differentiation_matrix(n)))


def differentiation_matrix(n: int) -> FloatArray:
    """Chebyshev differentiation matrix on the points of :func:`chebyshev_nodes` (d/ds)."""
    s = chebyshev_nodes(n)
    w = _lobatto_weights(n)
    ds = s[:, None] - s[None, :]
    np.fill_diagonal(ds, 1.0)
    d = (w[None, :] / w[:, None]) / ds
    np.fill_diagonal(d, 0.0)
    np.fill_diagonal(d, -d.sum(axis=1))  # negative-sum trick (Baltensperger & Trummer)
    return d


def _read_only(a: FloatArray) -> FloatArray:
    a.setflags(write=False)
    return a


@lru_cache(maxsize=64)
def _collocation_operators(n: int) -> tuple[FloatArray, FloatArray, FloatArray]:
    """First-kind points, interpolation and differentiation onto them (cached, read-only).

    Returns ``(s_c, P, P D)``: the ``n`` first-kind Chebyshev points, the (n, n+1) matrix that
    interpolates Lobatto values onto them and the one that differentiates then interpolates.
    Pure functions of the degree, so caching them is safe (the arrays are made read-only).
    """
    s_c = _first_kind(n)
    pmat = barycentric_matrix(chebyshev_nodes(n), _lobatto_weights(n), s_c)
    return _read_only(s_c), _read_only(pmat), _read_only(pmat @ differentiation_matrix(n))


@lru_cache(maxsize=64)
def _check_operators(n: int) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Check grid of the residual test and its value/derivative matrices (cached, read-only)."""
    # midpoints between Lobatto points and between first-kind points: none is a collocation
    # point, and the grid is dense enough to see the polynomial's error between nodes.
    s_chk = np.linspace(0.0, 1.0, 2 * n + 2)[1:-1] + 0.25 / (2 * n + 1)
    s_chk = s_chk[s_chk < 1.0]
    pmat = barycentric_matrix(chebyshev_nodes(n), _lobatto_weights(n), s_chk)
    return (_read_only(s_chk), _read_only(pmat),
            _read_only(pmat @ differentiation_matrix(n)))


@lru_cache(maxsize=64)
def resample_matrix(n: int, m: int) -> FloatArray:
    """Matrix mapping values at the degree-``n`` Lobatto points to the degree-``m`` ones.

    The transpose is returned ready for ``values @ matrix`` (shape (n+1, m+1)); cached and
    read-only.
    """
    pmat = barycentric_matrix(chebyshev_nodes(n), _lobatto_weights(n), chebyshev_nodes(m))
    return _read_only(np.ascontiguousarray(pmat.T))


@lru_cache(maxsize=64)
def uniform_matrix(n: int, m: int) -> FloatArray:
    """Matrix (transposed, (n+1, m)) evaluating a degree-``n`` polynomial on ``m`` uniform
    points of [0, 1] (both ends included); cached and read-only."""
    pmat = barycentric_matrix(chebyshev_nodes(n), _lobatto_weights(n),
                              np.linspace(0.0, 1.0, m))
    return _read_only(np.ascontiguousarray(pmat.T))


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
        """Evaluate at ``s`` in [0, 1]; returns shape (n_state,) or (n_state, k)."""
        x = np.atleast_1d(np.asarray(s, dtype=float))
        nodes, weights, _ = _lobatto_data(self.degree)
        out = self.values @ barycentric_matrix(nodes, weights, x).T
        return out[:, 0] if np.ndim(s) == 0 else out

    def derivative(self, s: FloatArray | float) -> FloatArray:
        """Derivative d/ds at ``s``."""
        d = ChebyshevTrajectory(self.values @ _lobatto_data(self.degree)[2].T)
        return d(s)

    def resample(self, n: int) -> ChebyshevTrajectory:
        """The same polynomial (degree <= n) or its interpolant, at degree ``n``."""
        if n == self.degree:
            return self
        return ChebyshevTrajectory(self.values @ resample_matrix(self.degree, n))

    def uniform(self, m: int) -> FloatArray:
        """Values on ``m`` uniform points of [0, 1] (ends included), shape (n_state, m)."""
        return self.values @ uniform_matrix(self.degree, m)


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


def _first_kind(n: int) -> FloatArray:
    return 0.5 * (1.0 - np.cos(np.pi * (2.0 * np.arange(n) + 1.0) / (2.0 * n)))


@lru_cache(maxsize=64)
def _quadrature_operators(n: int) -> tuple[FloatArray, FloatArray]:
    """Solution operator of ``u' = g`` at degree ``n`` (cached, read-only).

    Returns ``(G, w)``: with ``g`` given at the ``n`` first-kind points, the degree-``n``
    polynomial with ``P D u = g`` and ``u(0) = 0`` has Lobatto values ``G @ g``; ``w = G[-1]``
    gives ``u(1)`` (a quadrature rule). Any other solution is ``G @ g + c``.
    """
    _, _, drect = _collocation_operators(n)
    square = np.vstack([drect, np.eye(1, n + 1)])  # derivative rows + the value at s = 0
    inv = np.linalg.inv(square)
    g = np.ascontiguousarray(inv[:, :n])
    return _read_only(g), _read_only(g[-1].copy())


@lru_cache(maxsize=64)
def _integration_operator(n: int) -> FloatArray:
    """``P G`` (n, n): a rate at the first-kind points -> its integral ``G g`` there (cached)."""
    g, _ = _quadrature_operators(n)
    _, pmat, _ = _collocation_operators(n)
    return _read_only(pmat @ g)


@lru_cache(maxsize=64)
def _elimination_operator(n: int) -> FloatArray:
    """``[P G; w]^T`` (n, n + 1): a rate at the first-kind points -> its integral there and at
    s = 1 (cached, read-only)."""
    _, w = _quadrature_operators(n)
    return _read_only(np.ascontiguousarray(np.vstack([_integration_operator(n), w]).T))


@lru_cache(maxsize=256)
def _eliminable(pattern: bytes, n_state: int) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """States that can be eliminated exactly, and the others (``(quad, keep)``, cached).

    ``pattern`` is the boolean matrix ``depends[i, k]`` (f_i depends on y_k) as bytes. A set E
    of states can be eliminated if the rates of E depend on E without a cycle (in particular
    no rate of E depends on its own state): then, taken in a topological order, each state of
    E is the quadrature of a rate that is linear in the states of E eliminated before it and
    known in the kept ones. Chosen greedily, the states with the fewest dependents first (the
    least fill-in); ``quad`` is returned in a topological order, ``keep`` increasing.
    """
    depends = np.frombuffer(pattern, dtype=bool).reshape(n_state, n_state)
    chosen: list[int] = []
    for e in np.argsort(depends.sum(axis=0), kind="stable"):
        if not depends[e, e] and _acyclic(depends, [*chosen, int(e)]):
            chosen.append(int(e))
    order: list[int] = []  # topological: each state after the eliminated states its rate uses
    todo = sorted(chosen)
    while todo:
        u = next(u for u in todo if not depends[u, [v for v in todo if v != u]].any())
        order.append(u)
        todo.remove(u)
    quad = np.array(order, dtype=np.intp)
    keep = np.setdiff1d(np.arange(n_state), quad).astype(np.intp)
    return quad, keep


def _acyclic(depends: NDArray[np.bool_], states: list[int]) -> bool:
    """True if the dependency graph restricted to ``states`` has no cycle (Kahn's algorithm)."""
    sub = depends[np.ix_(states, states)].copy()
    np.fill_diagonal(sub, False)
    alive = np.ones(len(states), dtype=bool)
    while alive.any():
        free = alive & ~(sub[:, alive].any(axis=1))  # rates using no remaining state
        if not free.any():
            return False
        alive &= ~free
    return True


@dataclass(frozen=True)
class _Factorisation:
    """LU of the Newton matrix with the quadrature states eliminated, and how to solve.

    A *quadrature state* u is one that can be solved for by integration (:func:`_eliminable`;
    for the geodesics t*, with ``t*' = tau_f l``, q, with ``q' = tau_f p``, and p_q, whose rate
    depends on q, l and p_p). Taken in a topological order, the linearised collocation rows
    of u, ``D du = M_u dz + sum_v diag(df_u/du_v) P du_v - r_u`` (z: the kept states and the
    parameters; v: the quadrature states before u), are solved exactly,
    ``du = G (...) + c_u``, with one constant ``c_u`` as unknown, so that ``P du_u = S_u x +
    s0_u`` with ``x`` the reduced unknowns (dense (n, size) maps ``S_u``, second-order for
    p_q through q). Substituting into the kept rows that depend on u adds the dense fill-in
    ``-diag(df_i/du) S_u``. The dense system loses ``n`` unknowns per such state:
    (4/7)^3 of the LU work for the geodesics. The elimination is exact for the Jacobian it
    is built from (whatever the iterate).
    """

    lu: tuple[FloatArray, NDArray[np.int32]]
    keep: NDArray[np.intp]
    quad: NDArray[np.intp]
    dfdy_qk: FloatArray
    dfdp_q: FloatArray
    jb_quad: FloatArray
    quad_links: tuple[tuple[int, tuple[tuple[int, FloatArray], ...]], ...]
    """For each quadrature state (position j in ``quad``) whose rate uses earlier ones: ``(j,
    ((v, df_u/du_v), ...))``."""
    kept_links: tuple[tuple[int, int, FloatArray], ...]
    """``(i, j, df_i/du_j)`` for each kept state (position i) whose rate uses quadrature
    state j."""
    n: int
    k: int

    def solve(self, r: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Newton step ``(dy, dp)`` for the residual ``r`` (layout of ``residual``)."""
        n, keep, quad, k = self.n, self.keep, self.quad, self.k
        n_state = keep.size + quad.size
        m1 = n + 1
        r_ode = r[: n_state * n].reshape(n_state, n)
        r_bc = r[n_state * n :]
        rhs_ode = -r_ode[keep]
        rhs_bc = -r_bc
        if quad.size:
            g, w = _quadrature_operators(n)
            _, pmat, _ = _collocation_operators(n)
            pg = _integration_operator(n)
            r_q = r_ode[quad]
            # residual parts of the rates (inner0) and of P du_u (s0); a state whose rate uses
            # earlier quadrature states is redone after them (topological order)
            inner0 = -r_q
            s0 = inner0 @ pg.T
            for j, links in self.quad_links:
                for v, coef in links:
                    inner0[j] += coef * s0[v]
                s0[j] = pg @ inner0[j]
            rhs_bc = rhs_bc - self.jb_quad @ (inner0 @ w)
            for i, j, coef in self.kept_links:
                rhs_ode[i] += coef * s0[j]
        rhs = np.concatenate([rhs_ode.ravel(), rhs_bc])
        z, _ = dgetrs(self.lu[0], self.lu[1], rhs)
        n_keep = keep.size * m1
        dy = np.empty((n_state, m1))
        dy[keep] = z[:n_keep].reshape(keep.size, m1)
        dp = z[n_keep : n_keep + k]
        if quad.size:
            c = z[n_keep + k :]
            yc = dy[keep] @ pmat.T  # (n_keep_states, n) at the first-kind points
            inner = ((self.dfdy_qk * yc).sum(axis=1) + (self.dfdp_q * dp[:, None]).sum(axis=1)
                     - r_q)
            for j, links in self.quad_links:
                for v, coef in links:
                    inner[j] += coef * (pg @ inner[v] + c[v])  # P du_v, final: v before j
            dy[quad] = inner @ g.T + c[:, None]
        return dy, dp


def _factorise(jac: OdeJac, bc_jac: BcJac, y: FloatArray, p: FloatArray, n: int
               ) -> _Factorisation | None:
    """Assemble and factorise the Newton matrix at ``(y, p)``; None if it is singular."""
    n_state, m1 = y.shape
    k = p.size
    s_c, pmat, drect = _collocation_operators(n)
    dfdy, dfdp = jac(s_c, y @ pmat.T, p)
    depends = (dfdy != 0.0).any(axis=2)  # depends[i, k]: f_i depends on y_k somewhere
    if n < ELIMINATE_FROM_DEGREE:  # small system: the plain LU is cheaper than the bookkeeping
        quad, keep = np.zeros(0, dtype=np.intp), np.arange(n_state, dtype=np.intp)
    else:
        quad, keep = _eliminable(depends.tobytes(), n_state)
    nk = keep.size
    n_ode, n_unk = nk * n, nk * m1
    ja, jb, jp = bc_jac(y[:, 0], y[:, -1], p)
    size = n_unk + k + quad.size
    # the reduced Jacobian A is assembled as its transpose in C order, i.e. A itself in
    # Fortran order: LAPACK factorises it in place, without the copy a C-ordered A would cost
    mat_t = np.zeros((size, size))
    # view of the ODE block of A^T as [k, j, i, c] (unknown state, node, equation, point)
    a_ode_t = mat_t[:n_unk, :n_ode].reshape(nk, m1, nk, n)
    pmat_t = pmat.T
    # d r_ode[i, c] / d y[k, j] = delta_ik drect[c, j] - dfdy[i, k, c] pmat[c, j]; only the
    # (i, k) pairs where df_i/dy_k is not identically zero are written (about half for the
    # canonical equations): a dense 4-D broadcast over all pairs cost several times more
    eq, var = depends[keep][:, keep].nonzero()  # kept equation and unknown of each pair
    if eq.size == nk * nk:  # every pair (the geodesics with q eliminated): one dense product
        dfdy_kk = dfdy[np.ix_(keep, keep)] if quad.size else dfdy
        np.multiply(dfdy_kk.transpose(1, 0, 2)[:, None, :, :], -pmat_t[None, :, None, :],
                    out=a_ode_t)
    else:
        a_ode_t[var, :, eq, :] = -dfdy[keep[eq], keep[var]][:, None, :] * pmat_t[None, :, :]
    diag = np.arange(nk)
    a_ode_t[diag, :, diag, :] += drect.T[None, :, :]
    mat_t[n_unk : n_unk + k, :n_ode] = -dfdp[keep].transpose(1, 0, 2).reshape(k, n_ode)
    bc_t = mat_t[:, n_ode:]  # (unknowns, boundary conditions)
    bc_t[0:n_unk:m1] = ja[:, keep].T
    bc_t[n:n_unk:m1] += jb[:, keep].T
    bc_t[n_unk : n_unk + k] = jp.T
    jb_q = jb[:, quad]  # (n_bc, n_quad)
    quad_pos = {int(u): j for j, u in enumerate(quad)}
    quad_deps = tuple(tuple(quad_pos[int(v)] for v in quad[:j] if depends[u, v])
                      for j, u in enumerate(quad))
    kept_deps = tuple(tuple(j for j, u in enumerate(quad) if depends[i, u]) for i in keep)
    if quad.size:
        ext_t = _elimination_operator(n)
        ode_t = mat_t[:, :n_ode].reshape(size, nk, n)  # [unknown, kept equation, point]
        s_t: list[FloatArray] = []  # S_u^T, with P du_u = S_u x + s0_u
        # S_u is zero outside the blocks of the kept states u depends on (directly or through
        # earlier quadrature states) and the parameter/constant rows: products and fill-in
        # are restricted to those row ranges (for q, whose rate is tau_f p: one block)
        support: list[list[slice]] = []
        tail = slice(n_unk, size)
        for j, u in enumerate(quad):
            # [S_u; w-row]^T of the linearised rate of u: sum_k diag(df_u/dz_k) P dz_k +
            # df_u/dp dp + sum_v diag(df_u/du_v) S_v x, integrated
            t_map = np.zeros((size, n + 1))
            blocks = set(np.flatnonzero(depends[u, keep]).tolist())
            for kk in blocks:
                t_map[kk * m1 : (kk + 1) * m1] = pmat_t @ (dfdy[u, keep[kk]][:, None] * ext_t)
            t_map[n_unk : n_unk + k] = dfdp[u] @ ext_t
            for v in quad_deps[j]:
                op = dfdy[u, quad[v]][:, None] * ext_t
                for rows in support[v]:
                    t_map[rows] += s_t[v][rows] @ op
                blocks.update(rows.start // m1 for rows in support[v][:-1])
            t_map[n_unk + k + j, :n] += 1.0  # the constant c_u
            s_t.append(t_map[:, :n])
            support.append([slice(kk * m1, (kk + 1) * m1) for kk in sorted(blocks)] + [tail])
            # boundary rows: du_u(0) = c_u, du_u(1) = w . (rate) + c_u (+ residual part)
            t_map[n_unk + k + j, n] = 1.0
            for b in np.flatnonzero(jb[:, u]):
                bc_t[:, b] += jb[b, u] * t_map[:, n]
            bc_t[n_unk + k + j] += ja[:, u]
        # fill-in: the kept rows i that depend on u see -diag(df_i/du_u) S_u
        for i, deps in enumerate(kept_deps):
            for j in deps:
                coef = dfdy[keep[i], quad[j]][None, :]
                for rows in support[j]:
                    ode_t[rows, i, :] -= s_t[j][rows] * coef
    # LAPACK directly (the scipy.linalg wrappers cost ~25 us a call in checks, measured); the
    # Fortran-ordered A is factorised in place
    lu_mat, piv, info = dgetrf(mat_t.T, overwrite_a=True)
    if info != 0 or not np.isfinite(lu_mat.diagonal()).all():
        return None  # exactly singular (info > 0) or not finite
    quad_links = tuple((j, tuple((v, dfdy[quad[j], quad[v]]) for v in deps))
                       for j, deps in enumerate(quad_deps) if deps)
    kept_links = tuple((i, j, dfdy[keep[i], quad[j]]) for i, deps in enumerate(kept_deps)
                       for j in deps)
    return _Factorisation(lu=(lu_mat, piv), keep=keep, quad=quad, dfdy_qk=dfdy[quad][:, keep],
                          dfdp_q=dfdp[quad], jb_quad=jb_q, quad_links=quad_links,
                          kept_links=kept_links, n=n, k=k)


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
    s_c, pmat, drect = _collocation_operators(n)  # (n,), (n, n+1), (n, n+1)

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
    fac: _Factorisation | None = None
    steps: list[tuple[FloatArray, float]] = []  # Broyden: full steps since the factorisation
    n_y = y.size
    for it in range(1, max_iter + 1):  # noqa: B007 - the count is returned
        if fac is None:
            fac = _factorise(jac, bc_jac, y, p, n)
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
    s_chk, pmat, dmat = _check_operators(traj.degree)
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
    # the rate from lower degrees already overestimates the degree needed; 2 degrees margin
    need = n2 + math.log(r2 / tol) / rate + 2.0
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
        Initial guess of the unknown parameters.
    tol : float
        Relative residual tolerance (as in ``solve_bvp``).
    bc_tol : float, optional
        Absolute boundary-residual tolerance; defaults to ``tol``.
    max_degree : int
        Largest polynomial degree tried.
    max_newton : int
        Newton iterations allowed per degree.
    growth : float
        Factor by which the degree grows when the residual test fails and no decay rate is
        known yet (afterwards the degree is predicted from the observed residual decay).
    degree_hint : int, optional
        Degree to jump to after the first one (e.g. the degree a neighbouring problem
        needed); the prediction takes over if it does not pass.
    coarse_tol : float, optional
        Coarse-to-fine start: at the first degree Newton stops once its step is below
        ``coarse_tol`` (relative) instead of at round-off, because that iterate is only the
        starting point of the next, finer degree (its own truncation error is far larger).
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
    )
