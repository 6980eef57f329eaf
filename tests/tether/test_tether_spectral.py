"""The hand-written Chebyshev collocation solver, against exact answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gncbench.tether._chebyshev import (
    ChebyshevTrajectory,
    barycentric_matrix,
    chebyshev_nodes,
    differentiation_matrix,
)
from gncbench.tether._chebyshev import clenshaw_curtis_weights as _cc_weights
from gncbench.tether._newton import solve_collocation


@pytest.mark.parametrize("n", [4, 9, 32])
def test_differentiation_and_interpolation_are_exact_on_polynomials(n):
    s = chebyshev_nodes(n)
    poly = np.polynomial.Polynomial(np.arange(1.0, n + 2.0) / (n + 1))  # degree n
    np.testing.assert_allclose(differentiation_matrix(n) @ poly(s), poly.deriv()(s),
                               rtol=1e-10, atol=1e-10 * n**2)
    x = np.linspace(0.0, 1.0, 17)
    w = (-1.0) ** np.arange(n + 1)
    w[0] *= 0.5
    w[-1] *= 0.5
    np.testing.assert_allclose(barycentric_matrix(s, w, x) @ poly(s), poly(x), rtol=1e-12)


@pytest.mark.parametrize("n", [8, 15, 40])
def test_clenshaw_curtis_weights_integrate_polynomials_exactly(n):
    s = chebyshev_nodes(n)
    for k in range(n + 1):
        assert _cc_weights(n) @ s**k == pytest.approx(1.0 / (k + 1), rel=1e-12)


def _oscillator_problem(w_true):
    """y'' = -w^2 y on [0, 1], y(0) = 0, y'(0) = 1, y(1) = sin(w_true)/w_true, w unknown:
    (fun, jac, bc, bc_jac) in the solver's conventions; the answer is w = w_true."""

    def fun(s, y, p):
        return np.array([y[1], -p[0] ** 2 * y[0]])

    def jac(s, y, p):
        m = y.shape[1]
        dfdy = np.zeros((2, 2, m))
        dfdy[0, 1] = 1.0
        dfdy[1, 0] = -p[0] ** 2
        dfdp = np.zeros((2, 1, m))
        dfdp[1, 0] = -2 * p[0] * y[0]
        return dfdy, dfdp

    def bc(ya, yb, p):
        return np.array([ya[0], ya[1] - 1.0, yb[0] - math.sin(w_true) / w_true])

    def bc_jac(ya, yb, p):
        ja = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]])
        jb = np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0]])
        return ja, jb, np.zeros((3, 1))

    return fun, jac, bc, bc_jac


def test_solver_recovers_a_known_solution_with_an_unknown_parameter():
    # y'' = -w^2 y on [0, 1], y(0) = 0, y'(0) = 1, y(1) = sin(w)/w with w unknown:
    # the exact answer is w = 2.5, y = sin(w s)/w
    w_true = 2.5
    fun, jac, bc, bc_jac = _oscillator_problem(w_true)

    s = chebyshev_nodes(8)
    guess = ChebyshevTrajectory(np.vstack([s, np.ones_like(s)]))
    res = solve_collocation(fun, jac, bc, bc_jac, guess, np.array([2.0]), tol=1e-10)
    assert res.converged
    assert res.params[0] == pytest.approx(w_true, rel=1e-10)
    x = np.linspace(0, 1, 11)
    np.testing.assert_allclose(res.trajectory(x)[0], np.sin(w_true * x) / w_true, atol=1e-11)
    assert res.max_rel_residual <= 1e-10


def test_solver_reports_failure_instead_of_a_result():
    # no smooth solution: y' = 2 (1 + y^2), y(0) = 0 is tan(2 s), which blows up at s = pi/4
    def fun(s, y, p):
        return 2.0 * (1.0 + y**2)

    def jac(s, y, p):
        return (4.0 * y)[None], np.zeros((1, 0, y.shape[1]))

    def bc(ya, yb, p):
        return np.array([ya[0]])

    def bc_jac(ya, yb, p):
        return np.array([[1.0]]), np.array([[0.0]]), np.zeros((1, 0))

    guess = ChebyshevTrajectory(np.zeros((1, 9)))
    res = solve_collocation(fun, jac, bc, bc_jac, guess, np.zeros(0), tol=1e-8, max_degree=64)
    assert not res.converged
    assert res.message != "converged"


def test_solver_rejects_a_wrong_number_of_boundary_conditions():
    guess = ChebyshevTrajectory(np.zeros((1, 9)))
    with pytest.raises(ValueError, match="boundary conditions"):
        solve_collocation(lambda s, y, p: y, lambda s, y, p: (None, None),
                          lambda ya, yb, p: np.array([ya[0], yb[0]]),
                          lambda ya, yb, p: (None, None, None), guess, np.zeros(0), tol=1e-8)


@pytest.mark.parametrize("start_degree", [6, 24])
def test_coarse_start_gives_the_fully_converged_solution(start_degree):
    # same problem as above; at degree 24 the coarse (loose-Newton) degree already passes the
    # residual test, so its Newton must be resumed to full accuracy before it is returned
    w_true = 2.5
    fun, jac, bc, bc_jac = _oscillator_problem(w_true)

    s = chebyshev_nodes(start_degree)
    guess = ChebyshevTrajectory(np.vstack([s, np.ones_like(s)]))
    res = solve_collocation(fun, jac, bc, bc_jac, guess, np.array([2.0]), tol=1e-8,
                            coarse_tol=1e-3, growth=1.75)
    assert res.converged
    assert res.params[0] == pytest.approx(w_true, rel=1e-10)  # Newton to round-off, not 1e-3
    x = np.linspace(0, 1, 11)
    np.testing.assert_allclose(res.trajectory(x)[0], np.sin(w_true * x) / w_true, atol=1e-9)
    if start_degree == 24:
        assert res.degrees == (24,)


@pytest.mark.parametrize("n", [16, 24, 40])
def test_eliminated_newton_step_equals_the_full_dense_step(n):
    # the quadrature-state elimination (t* and p_q for the geodesics, with fill-in) must give
    # exactly the Newton step of the full collocation Jacobian, at a generic iterate; below
    # ELIMINATE_FROM_DEGREE the plain dense system is factorised (same step)
    from gncbench.tether._chebyshev import chebyshev_nodes
    from gncbench.tether._chebyshev import collocation_operators as _collocation_operators
    from gncbench.tether._elimination import ELIMINATE_FROM_DEGREE
    from gncbench.tether._elimination import eliminable as _eliminable
    from gncbench.tether._elimination import factorise as _factorise
    from gncbench.tether.problem import make_bvp as _make_bvp

    fun, jac, bc, bc_jac = _make_bvp(1.0, 10.0, 2.0 * np.pi, "note")
    s = chebyshev_nodes(n)
    rng = np.random.default_rng(1)
    y = 0.3 * rng.standard_normal((7, n + 1)) + np.array([0, 0, 1, 0, 0, 0, 0])[:, None]
    y[2] += 9.0 * s
    p = np.array([1.3])
    s_c, pmat, drect = _collocation_operators(n)
    r = np.concatenate([(y @ drect.T - fun(s_c, y @ pmat.T, p)).ravel(),
                        bc(y[:, 0], y[:, -1], p)])
    # full dense Jacobian by columns: unknowns y (state-major) then p
    dfdy, dfdp = jac(s_c, y @ pmat.T, p)
    ja, jb, jp = bc_jac(y[:, 0], y[:, -1], p)
    m1 = n + 1
    full = np.zeros((7 * n + 8, 7 * m1 + 1))
    for i in range(7):
        for k in range(7):
            blk = -dfdy[i, k][:, None] * pmat
            if i == k:
                blk = blk + drect
            full[i * n : (i + 1) * n, k * m1 : (k + 1) * m1] = blk
        full[i * n : (i + 1) * n, 7 * m1] = -dfdp[i, 0]
    full[7 * n :, 0 : 7 * m1 : m1] = ja
    full[7 * n :, n : 7 * m1 : m1] += jb
    full[7 * n :, 7 * m1] = jp[:, 0]
    ref = np.linalg.solve(full, -r)
    depends = (dfdy != 0.0).any(axis=2)
    quad, _ = _eliminable(depends.tobytes(), 7)
    assert sorted(quad) == [0, 3, 4]  # q, t* and p_q (q before p_q: p_q' uses q)
    assert list(quad).index(0) < list(quad).index(4)
    fac = _factorise(jac, bc_jac, y, p, n)
    assert sorted(fac.quad) == ([0, 3, 4] if n >= ELIMINATE_FROM_DEGREE else [])
    dy, dp = fac.solve(r)
    scale = np.abs(ref).max()
    np.testing.assert_allclose(dy.ravel(), ref[: 7 * m1], rtol=0, atol=1e-10 * scale)
    np.testing.assert_allclose(dp, ref[7 * m1 :], rtol=0, atol=1e-10 * scale)


def test_newton_matrix_sizes_at_degrees_54_and_16():
    # docs/tether.md: at degree 54 the eliminated Newton matrix is 224 x 224 instead of the
    # full 386 x 386 (7 states at 55 nodes and tau_f); below ELIMINATE_FROM_DEGREE, at 16, the
    # dense 120 x 120 system is factorised as it is
    from gncbench.tether._elimination import factorise as _factorise
    from gncbench.tether.problem import make_bvp as _make_bvp

    _, jac, _, bc_jac = _make_bvp(1.0, 10.0, 2.0 * np.pi, "note")
    for n, full, reduced in ((54, 386, 224), (16, 120, 120)):
        rng = np.random.default_rng(n)
        y = 0.3 * rng.standard_normal((7, n + 1)) + np.array([0, 0, 1, 0, 0, 0, 0])[:, None]
        y[2] += 9.0 * np.linspace(0.0, 1.0, n + 1)
        fac = _factorise(jac, bc_jac, y, np.array([1.3]), n)
        assert 7 * (n + 1) + 1 == full  # the unknowns of the full system
        assert fac.lu[0].shape == (reduced, reduced)


def test_diagnostics_record_the_residual_of_each_degree():
    from gncbench.tether import solve_geodesic

    r = solve_geodesic(1.0, 10.0, 1.0, initial_guess="cold")
    d = r.diagnostics
    assert len(d.residuals) == len(d.degrees) == 3
    assert d.residuals[-1] == d.max_rel_residual <= d.tol
    # the coarse degrees fail the test and the residual decays geometrically with the degree
    assert d.residuals[0] > d.residuals[1] > d.tol
