"""Independent re-simulation of Eq. (1b), the real-time dynamics and the tension law."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from gncbench.tether import dynamics
from gncbench.tether.geodesic import fixed_duration_optimum, solve_geodesic
from gncbench.tether.laws import TensionLaw, simulate_law
from gncbench.tether.validate import resimulate


@pytest.mark.parametrize(("l0", "lf", "orbits", "tol"), [
    (1.0, 10.0, 1.0, 1e-8), (1.0, 0.1, 1.0, 1e-8), (1.0, 2.0, 3.0, 1e-6), (2.0, 30.0, 0.6, 1e-9),
])
@pytest.mark.slow
def test_resimulated_libration_returns_to_rest(l0, lf, orbits, tol):
    r = solve_geodesic(l0, lf, orbits, tol=tol)
    sim = resimulate(r)
    # Eq. (1b) integrated in real time with the solution's l(t*) ends on the local vertical
    assert abs(sim.theta_end) <= tol
    assert abs(sim.theta_dot_end) <= tol
    assert sim.s_end == pytest.approx(1.0, abs=1e-10)  # the clock runs out exactly at t*_f
    assert sim.J == pytest.approx(r.J, rel=max(tol, 1e-10))  # Eq. (6) in real time
    assert sim.path_length == pytest.approx(r.path_length, rel=max(tol, 1e-10))
    assert r.path_length**2 / (2 * r.t_f) <= r.J  # Cauchy-Schwarz
    assert sim.max_theta_deviation <= 10 * tol
    # the re-simulation samples 401 times, so its peak is a lower bound (within 2e-4 here)
    assert r.max_abs_theta * (1 - 2e-4) <= sim.max_abs_theta <= r.max_abs_theta * (1 + 1e-9)


@pytest.mark.slow
def test_resimulation_detects_a_wrong_solution():
    # the check can fail: the note's l(t*) over a shorter time does not return to rest
    r = solve_geodesic(1.0, 10.0, 1.0)
    bad = solve_geodesic(1.0, 10.0, 1.05)
    sim = resimulate(bad)
    assert abs(sim.theta_end) < 1e-8  # its own check passes ...
    # ... but driving Eq. (1b) with the 1.05-orbit length history on the 1-orbit clock fails
    def rhs(t, x):
        s = t / r.t_f
        y = bad.at(s)
        ldot = (y[6] - 2 * y[5] - y[5] * y[1] / y[2]) * bad.t_f / r.t_f
        return [x[1], float(dynamics.libration_rhs(x[0], x[1], y[2], ldot))]
    sol = solve_ivp(rhs, (0, r.t_f), [0.0, 0.0], rtol=1e-10, atol=1e-10)
    assert abs(sol.y[0, -1]) > 1e-4


@pytest.mark.slow
def test_fixed_duration_optimum_resimulates_to_rest():
    opt = fixed_duration_optimum(solve_geodesic(1.0, 10.0, 1.0))
    sim = resimulate(opt)
    assert abs(sim.theta_end) <= 1e-8 and abs(sim.theta_dot_end) <= 1e-8
    assert sim.J == pytest.approx(opt.J, rel=1e-8)


def test_equilibrium_tension_and_small_libration_frequency():
    # on the vertical at rest the tension balances the gravity gradient: T = 3 m Omega^2 l
    assert float(dynamics.tension(7.0, 0.0, 0.0, 0.0)) == pytest.approx(21.0)
    # fixed length: small in-plane libration has frequency sqrt(3) Omega
    sol = solve_ivp(lambda t, x: [x[1], float(dynamics.libration_rhs(x[0], x[1], 1.0, 0.0))],
                    (0, 2 * math.pi / math.sqrt(3)), [1e-4, 0.0], rtol=1e-12, atol=1e-16)
    assert sol.y[0, -1] == pytest.approx(1e-4, rel=1e-6)


def test_full_equations_conserve_jacobi_integral_at_constant_tension_free_length():
    # with T chosen to hold l constant, Eq. (1b) has the integral
    # (theta_dot + 1)^2 / 2 ... reduce to E = theta_dot^2/2 - 3/2 cos^2(theta) (pendulum)
    def rhs(t, x):
        ten = float(dynamics.tension(x[0], 0.0, x[2], x[3]))  # l_ddot = 0
        return dynamics.full_rhs(x, ten)
    x0 = [2.0, 0.0, 0.4, 0.1]
    sol = solve_ivp(rhs, (0, 10), x0, rtol=1e-12, atol=1e-12)
    e = 0.5 * sol.y[3] ** 2 - 1.5 * np.cos(sol.y[2]) ** 2
    assert np.ptp(e) < 1e-9
    np.testing.assert_allclose(sol.y[0], 2.0, rtol=1e-10)


def test_tension_law_tracks_a_slow_small_deployment():
    res = simulate_law(TensionLaw(1.0, 1.2, 3.0))
    assert abs(res.length_error) < 0.01 * 1.2
    assert res.max_abs_theta_deg < 5.0
    assert res.tension_min > 0


@pytest.mark.slow
def test_tension_law_leaves_residual_libration_on_the_note_case():
    geo = solve_geodesic(1.0, 10.0, 1.0)
    law = simulate_law(TensionLaw(1.0, 10.0, 1.0))
    # libration is not fed back: the law ends off the vertical, the geodesic on it
    assert abs(law.theta_end_deg) > 0.5
    assert abs(resimulate(geo).theta_end) < 1e-8
    # and the law's J (same Eq. 6) is larger than the geodesic's
    assert law.J > geo.J
