"""Exact elimination of the quadrature states from the Newton matrix of the collocation.

A state whose rate does not depend on itself (nor, through a cycle, on the other eliminated
states) is the integral of its rate: it can be solved for by quadrature instead of being an
unknown of the dense Newton system (:func:`eliminable`, :class:`Factorisation`). For the
geodesics t*, q and p_q are eliminated: the dense system loses ``n`` unknowns per state.
:func:`factorise` assembles the reduced Newton matrix and factorises it with LAPACK.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray
from scipy.linalg.lapack import dgetrf, dgetrs

from ._chebyshev import collocation_operators, integration_operator, quadrature_operators, read_only

__all__ = [
    "ELIMINATE_FROM_DEGREE",
    "BcJac",
    "Factorisation",
    "OdeJac",
    "eliminable",
    "elimination_operator",
    "factorise",
]


FloatArray = NDArray[np.float64]


# jac(s, y, p) -> (dfdy (n, n, m), dfdp (n, k, m))
OdeJac = Callable[[FloatArray, FloatArray, FloatArray], tuple[FloatArray, FloatArray]]
BcJac = Callable[[FloatArray, FloatArray, FloatArray], tuple[FloatArray, FloatArray, FloatArray]]


ELIMINATE_FROM_DEGREE: int = 20
"""Lowest degree at which the quadrature states are eliminated (:class:`Factorisation`).
Below it the dense LU (0.1 ms for the 120 x 120 system at degree 16) costs less than the
elimination's own array bookkeeping in the assembly and in every solve; at degree 28 and
above the elimination pays."""


@lru_cache(maxsize=64)
def elimination_operator(n: int) -> FloatArray:
    """``[P G; w]^T`` (n, n + 1): a rate at the first-kind points -> its integral there and at
    s = 1 (cached, read-only)."""
    _, w = quadrature_operators(n)
    return read_only(np.ascontiguousarray(np.vstack([integration_operator(n), w]).T))


@lru_cache(maxsize=256)
def eliminable(pattern: bytes, n_state: int) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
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
class Factorisation:
    """LU of the Newton matrix with the quadrature states eliminated, and how to solve.

    A *quadrature state* u is one that can be solved for by integration (:func:`eliminable`;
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
        """Newton step ``(dy, dp)`` for the residual ``r`` (layout of ``residual``).

        Parameters
        ----------
        r : ndarray
            Collocation residual: the ODE rows (states x points) then the boundary rows (units
            of the equations).

        Returns
        -------
        dy : ndarray, shape (n_state, n + 1)
            Newton correction of the state at the Lobatto points (same units as the iterate).
        dp : ndarray, shape (k,)
            Newton correction of the parameters (same units as the parameters).
        """
        n, keep, quad, k = self.n, self.keep, self.quad, self.k
        n_state = keep.size + quad.size
        m1 = n + 1
        r_ode = r[: n_state * n].reshape(n_state, n)
        r_bc = r[n_state * n :]
        rhs_ode = -r_ode[keep]
        rhs_bc = -r_bc
        if quad.size:
            g, w = quadrature_operators(n)
            _, pmat, _ = collocation_operators(n)
            pg = integration_operator(n)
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


def factorise(jac: OdeJac, bc_jac: BcJac, y: FloatArray, p: FloatArray, n: int
               ) -> Factorisation | None:
    """Assemble and factorise the Newton matrix at ``(y, p)``; None if it is singular.

    Parameters
    ----------
    jac : callable
        ``jac(s, y, p) -> (df/dy, df/dp)``, vectorised over the points.
    bc_jac : callable
        ``bc_jac(ya, yb, p) -> (d/dya, d/dyb, d/dp)`` of the boundary residuals.
    y : ndarray, shape (n_state, n + 1)
        Iterate at the Lobatto points (units of the problem).
    p : ndarray
        Unknown parameters (units of the problem).
    n : int
        Polynomial degree.

    Returns
    -------
    Factorisation or None
        The factorisation, or None if the Newton matrix is exactly singular or not finite.
    """
    n_state, m1 = y.shape
    k = p.size
    s_c, pmat, drect = collocation_operators(n)
    dfdy, dfdp = jac(s_c, y @ pmat.T, p)
    depends = (dfdy != 0.0).any(axis=2)  # depends[i, k]: f_i depends on y_k somewhere
    if n < ELIMINATE_FROM_DEGREE:  # small system: the plain LU is cheaper than the bookkeeping
        quad, keep = np.zeros(0, dtype=np.intp), np.arange(n_state, dtype=np.intp)
    else:
        quad, keep = eliminable(depends.tobytes(), n_state)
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
        ext_t = elimination_operator(n)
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
    return Factorisation(lu=(lu_mat, piv), keep=keep, quad=quad, dfdy_qk=dfdy[quad][:, keep],
                          dfdp_q=dfdp[quad], jb_quad=jb_q, quad_links=quad_links,
                          kept_links=kept_links, n=n, k=k)
