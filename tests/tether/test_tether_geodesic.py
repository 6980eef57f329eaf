"""Physics and numerics of the geodesic boundary-value problem."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_bvp

from gncbench.tether import design_map, fixed_duration_optimum, guesses, solve_geodesic
from gncbench.tether import geodesic as G
from gncbench.tether.hamiltonian import canonical_jacobian, canonical_rhs, hamiltonian


@pytest.fixture(scope="module")
def note_deploy():
    return solve_geodesic(1.0, 10.0, 1.0)


@pytest.mark.parametrize(("l0", "lf", "orbits"), [(2.5, 25.0, 1.0), (3.0, 0.3, 1.0),
                                                   (1.0, 4.0, 2.2), (1.0, 0.5, 0.7)])
def test_boundary_conditions_and_duration(l0, lf, orbits):
    r = solve_geodesic(l0, lf, orbits)
    y0, y1 = r.at(0.0), r.at(1.0)
    np.testing.assert_allclose([y0[0], y0[1], y1[0], y1[1]], 0.0, atol=1e-10)
    assert y0[2] == pytest.approx(l0, rel=1e-12)
    assert y1[2] == pytest.approx(lf, rel=1e-12)
    assert y0[3] == pytest.approx(0.0, abs=1e-12)
    # the requested duration is met exactly (t* is a state, tau_f an unknown)
    assert r.t_f == pytest.approx(2 * math.pi * orbits, rel=1e-12)
    assert r.t_star[-1] == pytest.approx(2 * math.pi * orbits, rel=1e-12)
    assert r.diagnostics.max_rel_residual <= 1e-8
    # H* is constant along an exact solution
    assert r.diagnostics.hamiltonian_spread <= 1e-7 * (1.0 + abs(r.hamiltonian))
    assert np.all(np.diff(r.t_star) > 0)


def test_deployment_and_retrieval_are_mirror_images():
    # retrieval l0 -> l0/10 is deployment l0/10 -> l0 run backwards in time with theta -> -theta
    dep = solve_geodesic(0.1, 1.0, 1.0)
    ret = solve_geodesic(1.0, 0.1, 1.0)
    assert ret.tau_f == pytest.approx(dep.tau_f, rel=1e-9)
    assert ret.J == pytest.approx(dep.J, rel=1e-9)
    s = np.linspace(0.0, 1.0, 37)
    yd, yr = dep.at(1.0 - s), ret.at(s)
    np.testing.assert_allclose(yr[0], -yd[0], atol=1e-9)           # theta -> -theta
    np.testing.assert_allclose(yr[1], yd[1], atol=1e-9)            # q' unchanged
    np.testing.assert_allclose(yr[2], yd[2], rtol=1e-9)            # same lengths
    np.testing.assert_allclose(yr[3], ret.t_f - yd[3], atol=1e-9)  # reversed clock
    np.testing.assert_allclose(yr[5:], -yd[5:], atol=1e-7)         # p_p, p_l change sign
    np.testing.assert_allclose(yr[4], yd[4], atol=1e-7)
    # tension is even under the reversal: T_ret(t*) = T_dep(t_f - t*)
    assert ret.tension_min == pytest.approx(dep.tension_min, rel=1e-8)
    assert ret.tension_max == pytest.approx(dep.tension_max, rel=1e-8)
    np.testing.assert_allclose(ret.tension, dep.tension[::-1], rtol=1e-7, atol=1e-9)
    # in the orbital plane: X the same, Y mirrored about the local vertical
    y_ret, y_dep = ret.length * np.sin(ret.q), dep.length * np.sin(dep.q)
    np.testing.assert_allclose(y_ret, -y_dep[::-1], atol=1e-9)


def test_note_retrieval_is_scaled_mirror_of_note_deployment(note_deploy):
    ret = solve_geodesic(1.0, 0.1, 1.0)
    assert ret.J == pytest.approx(note_deploy.J / 100.0, rel=1e-9)
    assert ret.tau_f == pytest.approx(note_deploy.tau_f * 10.0, rel=1e-9)
    assert ret.max_abs_theta == pytest.approx(note_deploy.max_abs_theta, rel=1e-9)
    assert ret.tension_min == pytest.approx(note_deploy.tension_min / 10.0, rel=1e-8)


def test_J_scales_with_l0_squared():
    # solved without the internal nondimensionalisation (length_scale = 1)
    a = solve_geodesic(0.5, 5.0, 1.3, length_scale=1.0)
    b = solve_geodesic(3.0, 30.0, 1.3, length_scale=1.0)
    assert b.J / a.J == pytest.approx(36.0, rel=1e-8)
    assert b.tau_f / a.tau_f == pytest.approx(1.0 / 6.0, rel=1e-8)
    assert b.tension_min / a.tension_min == pytest.approx(6.0, rel=1e-8)
    assert b.max_abs_theta == pytest.approx(a.max_abs_theta, rel=1e-8)


@pytest.mark.slow
def test_convergence_under_tolerance_refinement():
    ref = solve_geodesic(1.0, 7.0, 1.3, tol=1e-10, initial_guess="line")
    errs = []
    tols = (1e-3, 1e-5, 1e-7, 1e-9)
    for tol in tols:
        r = solve_geodesic(1.0, 7.0, 1.3, tol=tol, initial_guess="line")
        assert r.diagnostics.max_rel_residual <= tol
        errs.append(abs(r.J - ref.J) / ref.J)
    # J error shrinks with the tolerance and is never larger than the tolerance
    assert errs[0] > errs[2]
    for tol, e in zip(tols, errs, strict=True):
        assert e <= tol
    assert errs[-1] < 1e-11


def _scipy_bvp(l0, lf, t_f, guess, fixed=False):
    """The same BVP with scipy.integrate.solve_bvp (second, independent collocation)."""
    def fun(s, y, par):
        return par[0] * canonical_rhs(y, par[1] if fixed else 0.0)

    def bc(ya, yb, par):
        r = [ya[0], ya[1], ya[2] - l0, ya[3], yb[0], yb[1], yb[2] - lf, yb[3] - t_f]
        if fixed:
            r.append(hamiltonian(yb, par[1]))
        return np.array(r)

    def fun_jac(s, y, par):
        dfdp = [canonical_rhs(y, par[1] if fixed else 0.0)]
        if fixed:
            dfdp.append(np.zeros_like(y))
            dfdp[1][6] = -par[0]
        return par[0] * canonical_jacobian(y), np.stack(dfdp, axis=1)

    x = np.linspace(0.0, 1.0, 60)
    y0 = guess.at(x)
    p0 = [guess.tau_f, guess.p_t] if fixed else [guess.tau_f]
    # perturb the guess so that solve_bvp has to work
    sol = solve_bvp(fun, bc, x, y0 * 1.02, p=np.array(p0) * 1.02, fun_jac=fun_jac, tol=1e-8,
                    max_nodes=20000)
    assert sol.status == 0
    xs = np.linspace(0.0, 1.0, 4001)
    ys = sol.sol(xs)
    a = ys[6] - 2 * ys[5] - ys[5] * ys[1] / ys[2]
    from scipy.integrate import simpson
    j = 0.5 * sol.p[0] * simpson(ys[2] * (a**2 + ys[1] ** 2), x=xs)
    return sol, j


@pytest.mark.slow
def test_second_library_agrees(note_deploy):
    sol, j = _scipy_bvp(1.0, 10.0, 2 * math.pi, note_deploy)
    assert sol.p[0] == pytest.approx(note_deploy.tau_f, rel=1e-7)
    assert j == pytest.approx(note_deploy.J, rel=1e-7)


@pytest.mark.slow
def test_fixed_duration_optimum(note_deploy):
    opt = fixed_duration_optimum(note_deploy)
    assert opt.diagnostics.formulation == "fixed_duration"
    assert opt.t_f == pytest.approx(2 * math.pi, rel=1e-12)
    # free tau_f: H* = 0; the note's H* is not zero, so its J is not the fixed-duration minimum
    assert abs(opt.hamiltonian) < 1e-8 * abs(note_deploy.hamiltonian)
    assert abs(note_deploy.hamiltonian) > 1.0
    assert opt.J < note_deploy.J
    assert opt.p_t != pytest.approx(0.0, abs=1e-3)
    sol, j = _scipy_bvp(1.0, 10.0, 2 * math.pi, opt, fixed=True)
    assert j == pytest.approx(opt.J, rel=1e-7)
    assert sol.p[1] == pytest.approx(opt.p_t, rel=1e-6)


@pytest.mark.slow
def test_fixed_duration_is_a_minimum_among_note_geodesics_of_same_duration(note_deploy):
    # any note geodesic with the same duration is feasible for the fixed-duration problem, so
    # the optimum cannot be beaten by it; check at another ratio too
    for lf in (10.0, 3.0):
        note = solve_geodesic(1.0, lf, 1.0)
        opt = fixed_duration_optimum(note)
        assert opt.J <= note.J * (1 - 1e-6)


def test_tension_history_is_eq1a_with_the_trajectory(note_deploy):
    r = note_deploy
    # l_ddot from a finite difference of l_dot in real time, independent of the costates
    s = np.linspace(0.0, 1.0, 20001)
    y = r.at(s)
    a = y[6] - 2 * y[5] - y[5] * y[1] / y[2]
    lddot_fd = np.gradient(a, y[3])
    ten_fd = y[2] * ((y[1] / y[2]) ** 2 + 2 * y[1] / y[2] + 3 * np.cos(y[0]) ** 2) - lddot_fd
    assert np.min(ten_fd[5:-5]) == pytest.approx(r.tension_min, rel=1e-4)
    assert np.max(ten_fd[5:-5]) == pytest.approx(r.tension_max, rel=1e-4)
    # l_dot is the derivative of l in real time
    np.testing.assert_allclose(np.gradient(y[2], y[3])[5:-5], a[5:-5], rtol=1e-5, atol=1e-6)


def test_end_rates_are_impulsive_and_reported(note_deploy):
    r = note_deploy
    # l is fixed at the ends, l_dot is not: the note's geodesic jumps from rest at t* = 0
    assert r.l_dot[0] > 0.1
    assert r.impulse_initial == pytest.approx(-r.l_dot[0])
    assert r.impulsive_push  # deployment needs an outward (push) impulse at the start
    summ = r.summary()
    assert summ["impulsive_push"] is True and summ["impulse_initial"] < 0


@pytest.mark.slow
def test_seed_file_is_current():
    from gncbench.tether._seed import compute_seed_text

    fresh = np.loadtxt(compute_seed_text().splitlines(), delimiter=",", comments="#")
    values, tau_f, ratio, orbits = guesses.packaged_seed()
    assert (ratio, orbits) == (10.0, 1.0)
    np.testing.assert_allclose(values, fresh[:, 1:].T, rtol=1e-7, atol=1e-9)
    assert tau_f == pytest.approx(solve_geodesic(initial_guess="line").tau_f, rel=1e-10)


def test_cold_start_finds_the_same_solution(note_deploy):
    cold = solve_geodesic(1.0, 10.0, 1.0, initial_guess="line")
    assert cold.diagnostics.guess == "line"
    assert cold.J == pytest.approx(note_deploy.J, rel=1e-10)


@pytest.mark.slow
def test_homotopy_reaches_a_far_problem():
    # far from the seed (5x in a tenth of an orbit): neither the mapped seed nor the straight
    # line converges; the continuation from the seed does
    r = solve_geodesic(1.0, 5.0, 0.1)
    assert r.diagnostics.guess == "homotopy"
    assert r.t_f == pytest.approx(0.2 * math.pi, rel=1e-12)
    assert r.diagnostics.max_rel_residual <= 1e-8


@pytest.mark.slow
def test_design_map_small_grid_matches_single_solves():
    dm = design_map([3.0, 9.0], [0.8, 2.0])
    assert dm.converged.all()
    for i, r in enumerate(dm.ratios):
        for j, o in enumerate(dm.orbits):
            single = solve_geodesic(1.0, r, o, initial_guess="line")
            assert dm.J[i, j] == pytest.approx(single.J, rel=1e-9)
            assert dm.tension_min[i, j] == pytest.approx(single.tension_min, rel=1e-8)
    assert np.array_equal(dm.negative_tension, dm.tension_min < 0)
    assert dm.impulsive_push.all()


@pytest.mark.parametrize(("lf", "orbits"), [(10.0, 1.0), (7.0, 1.3), (0.1, 1.0)])
def test_cold_start_reads_no_stored_solution_and_meets_the_tolerance(monkeypatch, lf, orbits):
    # the reference first (it may use the seed), then forbid every stored solution
    ref = solve_geodesic(1.0, lf, orbits, tol=1e-10)

    def no_seed():
        raise AssertionError("a cold start must not read the packaged seed")

    monkeypatch.setattr(guesses, "packaged_seed", no_seed)
    monkeypatch.setattr(G, "packaged_seed", no_seed)
    cold = solve_geodesic(1.0, lf, orbits, initial_guess="cold")
    assert cold.diagnostics.guess == "line"
    assert cold.diagnostics.newton_iterations > 0
    assert cold.diagnostics.degrees[:2] == (guesses.START_DEGREE, 28)  # coarse-to-fine ladder
    assert cold.diagnostics.max_rel_residual <= 1e-8
    assert cold.J == pytest.approx(ref.J, rel=1e-8)
    assert cold.tau_f == pytest.approx(ref.tau_f, rel=1e-8)
