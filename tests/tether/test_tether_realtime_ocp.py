"""The fixed-duration optimum, checked by an independent formulation in real time.

Pontryagin's principle applied directly to Eqs. (1b) in real time t* (states theta,
theta_dot, l; control l_dot; cost Eq. (6); fixed t*_f), derived here with sympy and solved
with scipy's solve_bvp. It needs neither the time transformation nor the costate of t*; if
gncbench's tau-formulation with p_t is right, both give the same optimum.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_bvp

from gncbench.tether import fixed_duration_optimum, resimulate, solve_geodesic


@pytest.fixture(scope="module")
def realtime_system():
    th, om, ell, lt, lo, ll, w = sp.symbols("theta omega ell lam_th lam_om lam_l w", real=True)
    f = [om, -2 * (w / ell) * (om + 1) - 3 * sp.sin(th) * sp.cos(th), w]
    ham = sp.Rational(1, 2) * (w**2 + ell**2 * om**2) + lt * f[0] + lo * f[1] + ll * f[2]
    w_opt = sp.solve(sp.diff(ham, w), w)[0]  # H is convex in w: the minimiser
    ham_o = ham.subs(w, w_opt)
    x, lam = (th, om, ell), (lt, lo, ll)
    rhs = [sp.diff(ham_o, v) for v in lam] + [-sp.diff(ham_o, v) for v in x]
    args = (*x, *lam)
    return sp.lambdify(args, rhs, "numpy"), sp.lambdify(args, w_opt, "numpy")


def _solve_realtime(system, geo, t_f):
    f_rhs, f_w = system
    l0, lf = geo.problem.l0, geo.problem.lf

    def fun(t, y):
        return np.array([np.broadcast_to(v, t.shape) for v in f_rhs(*y)], dtype=float)

    def bc(ya, yb):
        return np.array([ya[0], ya[1], ya[2] - l0, yb[0], yb[1], yb[2] - lf])

    # guess: gncbench's trajectory in real time, costates mapped (lambda = -dV/dx relation)
    # and perturbed by 10 % so that the solver has to find the optimum itself
    s = np.linspace(0.0, 1.0, 120)
    y = geo.at(s)
    q, p, ell, t, p_q, p_p, p_l = y
    guess = np.array([q, p / ell, ell, -p_q * 0.9, -ell * p_p * 0.9,
                      (-p_l - p * p_p / ell) * 0.9])
    sol = solve_bvp(fun, bc, t, guess, tol=1e-9, max_nodes=50000)
    assert sol.status == 0, sol.message
    tt = np.linspace(0.0, t_f, 20001)
    yy = sol.sol(tt)
    w = f_w(*yy)
    from scipy.integrate import simpson
    j = 0.5 * simpson(w**2 + yy[2] ** 2 * yy[1] ** 2, x=tt)
    return sol, j


@pytest.mark.slow
@pytest.mark.parametrize(("l0", "lf", "orbits"), [(1.0, 10.0, 1.0), (1.0, 0.1, 1.0),
                                                   (1.0, 4.0, 1.7)])
def test_fixed_duration_optimum_equals_realtime_pontryagin(realtime_system, l0, lf, orbits):
    note = solve_geodesic(l0, lf, orbits)
    opt = fixed_duration_optimum(note)
    sol, j = _solve_realtime(realtime_system, opt, opt.t_f)
    assert j == pytest.approx(opt.J, rel=1e-7)
    # the note's geodesic is feasible but not optimal for the fixed duration
    assert note.J > j * (1 + 1e-4)
    # same libration history
    s = np.linspace(0.0, 1.0, 50)
    y = opt.at(s)
    np.testing.assert_allclose(sol.sol(y[3])[0], y[0], atol=1e-6)


@pytest.mark.slow
@settings(max_examples=6, deadline=None)
@given(st.floats(1.5, 15.0), st.floats(0.6, 2.5))
def test_mirror_symmetry_and_resimulation_property(ratio, orbits):
    dep = solve_geodesic(1.0, ratio, orbits)
    ret = solve_geodesic(ratio, 1.0, orbits)
    assert ret.J == pytest.approx(dep.J, rel=1e-8)
    assert ret.tau_f == pytest.approx(dep.tau_f, rel=1e-8)
    assert ret.max_abs_theta == pytest.approx(dep.max_abs_theta, rel=1e-7)
    sim = resimulate(dep)
    assert abs(sim.theta_end) <= 1e-8 and abs(sim.theta_dot_end) <= 1e-8
    assert dep.t_f == pytest.approx(2 * math.pi * orbits, rel=1e-12)
