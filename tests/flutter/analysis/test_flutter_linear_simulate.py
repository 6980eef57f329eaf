"""Closed loop, initial response and Dryden turbulence, each checked independently."""

from __future__ import annotations

import control
import numpy as np
import pytest
import scipy.integrate
import scipy.linalg
from flutter_linear_synth import MAX_Q, synth_plant
from hypothesis import given
from hypothesis import strategies as st

from gncbench.errors import InputError
from gncbench.flutter.analysis.simulate import (
    DrydenGust,
    closed_loop,
    closed_loop_matrices,
    dryden_filter,
    dryden_psd,
    initial_response,
    simulate_turbulence,
    turbulence_rms,
)
from gncbench.flutter.controllers import design_lqg, note_weights

V = 0.77 * 1100 * 0.3048


@pytest.fixture(scope="module")
def ctrl():
    return design_lqg(synth_plant(MAX_Q), note_weights()).controller.system


@given(st.floats(1.0, 2000.0), st.floats(0.01, 10.0), st.floats(5.0, 400.0))
def test_dryden_filter_variance_is_sigma_squared(length, sigma, v):
    f = dryden_filter(DrydenGust(length, sigma), v)
    x = scipy.linalg.solve_continuous_lyapunov(f.A, -f.B @ f.B.T)
    np.testing.assert_allclose((f.C @ x @ f.C.T)[0, 0], sigma**2, rtol=1e-8)


def test_dryden_psd_integral_and_filter_gain():
    g = DrydenGust(30.0, 1.3)
    total, _ = scipy.integrate.quad(lambda w: 2 * dryden_psd(w, g, V), 0, np.inf, limit=200)
    np.testing.assert_allclose(total, g.sigma_mps**2, rtol=1e-7)
    f = dryden_filter(g, V)
    w = np.logspace(-2, 4, 50)
    h2 = np.abs(np.asarray(f(1j * w)).ravel()) ** 2
    np.testing.assert_allclose(h2 / (2 * np.pi), dryden_psd(w, g, V), rtol=1e-10)


@pytest.mark.parametrize("sigma", [0.0, -1.0])
def test_dryden_bad_parameters(sigma):
    with pytest.raises(InputError, match="sigma_mps"):
        DrydenGust(100.0, sigma)


def test_closed_loop_matches_control_feedback():
    """Plant and controller both with D != 0 (the algebraic loop)."""
    rng = np.random.default_rng(3)
    p = synth_plant(MAX_Q)
    k = control.ss(np.diag([-5.0, -20.0]), rng.standard_normal((2, 1)),
                   rng.standard_normal((1, 2)), [[0.01]])
    ref = control.feedback(p, k, sign=+1)  # u = K y: positive feedback
    got = np.sort_complex(closed_loop(p, k).eigenvalues)
    np.testing.assert_allclose(got, np.sort_complex(np.linalg.eigvals(ref.A)), rtol=1e-9)


def test_closed_loop_matrices_batch_is_closed_loop_per_controller():
    """The stacked interconnection equals ``closed_loop`` controller by controller, exactly."""
    rng = np.random.default_rng(5)
    p = synth_plant(MAX_Q)
    ks = [control.ss(np.diag([-5.0, -20.0, -40.0]) + 0.1 * rng.standard_normal((3, 3)),
                     rng.standard_normal((3, 1)), rng.standard_normal((1, 3)), [[d]])
          for d in (0.0, 0.01, -0.02)]
    stack = [np.stack([np.asarray(getattr(k, m), float) for k in ks]) for m in "ABCD"]
    ap, bp, cp, dp = (np.asarray(m, float) for m in (p.A, p.B, p.C, p.D))
    a, c_u = closed_loop_matrices(ap, bp[:, :1], cp[:1, :], float(dp[0, 0]), *stack)
    assert a.shape == (3, 11, 11) and c_u.shape == (3, 1, 11)
    for i, k in enumerate(ks):
        cl = closed_loop(p, k)
        np.testing.assert_array_equal(a[i], cl.a)
        np.testing.assert_array_equal(c_u[i, 0], cl.c_out[-1])
    bad = [s.copy() for s in stack]
    bad[3][1] = 1.0 / dp[0, 0]
    with pytest.raises(InputError, match="ill-posed"):
        closed_loop_matrices(ap, bp[:, :1], cp[:1, :], float(dp[0, 0]), *bad)


def test_initial_response_matches_python_control(ctrl):
    p = synth_plant(MAX_Q, outputs=("accel", "theta", "h"))
    ir = initial_response(closed_loop(p, ctrl), t_final_s=1.0, dt_s=1e-3)
    loop = _pc_loop(p, ctrl)
    x0 = np.zeros(loop.nstates)
    x0[1] = np.deg2rad(1.0)
    resp = control.initial_response(loop, T=ir.t, X0=x0)
    y = np.asarray(resp.outputs)
    np.testing.assert_allclose(ir.y[1], y[1], atol=1e-9)  # theta
    np.testing.assert_allclose(ir.y[0], y[2], atol=1e-9)  # h


def _pc_loop(p, k):
    """python-control interconnection: plant (all outputs) with u = K(accel)."""
    kk = control.ss(k.A, k.B, k.C, k.D, inputs=["accel"], outputs=["delta_cmd"], name="k")
    pp = control.ss(p.A, p.B, p.C, p.D, inputs=["delta_cmd"], outputs=list(p.output_labels),
                    name="p")
    return control.interconnect(
        [pp, kk], connections=[["p.delta_cmd", "k.delta_cmd"], ["k.accel", "p.accel"]],
        inplist=[], outlist=[f"p.{o}" for o in p.output_labels])


@pytest.mark.slow
def test_lyapunov_rms_matches_frequency_integral(ctrl):
    p = synth_plant(MAX_Q, gust=True)
    cl = closed_loop(p, ctrl, gust=DrydenGust(), airspeed_mps=V)
    rms = turbulence_rms(cl)
    a, b = cl.a, cl.b_noise
    n = a.shape[0]
    # variance = (1/pi) int_0^inf |C (jwI - A)^-1 B|^2 dw, on a dense log grid
    w = np.logspace(-4, 6, 40001)
    h = np.linalg.solve(1j * w[:, None, None] * np.eye(n) - a, np.broadcast_to(b, (w.size, n, 1)))
    y = cl.c_out @ h[..., 0].T
    var = scipy.integrate.trapezoid(np.abs(y) ** 2, w, axis=1) / np.pi
    np.testing.assert_allclose(rms, np.sqrt(var), rtol=2e-3)


@pytest.mark.slow
def test_lyapunov_rms_matches_seeded_simulation(ctrl):
    """python-control simulation of a separately generated gust record (short scale length
    so the statistics converge in a short record). Tolerance: 4 standard errors of an RMS
    estimate from a record ~300 correlation times long (~2 % each)."""
    gust = DrydenGust(scale_length_m=8.0, sigma_mps=1.0)
    p = synth_plant(MAX_Q, gust=True, outputs=("accel", "theta", "h"))
    rms = turbulence_rms(closed_loop(p, ctrl, gust=gust, airspeed_mps=V))
    dt, nt = 5e-4, 200_001
    f = dryden_filter(gust, V)
    # exact discretisation of the (non-stiff) gust filter by Van Loan's method
    n = 2
    vl = np.zeros((4, 4))
    vl[:2, :2], vl[:2, 2:], vl[2:, 2:] = -f.A, f.B @ f.B.T, f.A.T
    e = scipy.linalg.expm(vl * dt)
    phi = e[2:, 2:].T
    qd = phi @ e[:2, 2:]
    lq = np.linalg.cholesky(0.5 * (qd + qd.T))
    rng = np.random.default_rng(11)
    z = np.zeros((n, nt))
    xs = scipy.linalg.solve_continuous_lyapunov(f.A, -f.B @ f.B.T)
    z[:, 0] = np.linalg.cholesky(xs) @ rng.standard_normal(2)
    noise = lq @ rng.standard_normal((2, nt))
    for i in range(1, nt):
        z[:, i] = phi @ z[:, i - 1] + noise[:, i]
    wg = (np.asarray(f.C) @ z)[0]
    pp = control.ss(p.A, p.B, p.C, p.D, inputs=["delta_cmd", "w_gust"],
                    outputs=list(p.output_labels), name="p")
    kk = control.ss(ctrl.A, ctrl.B, ctrl.C, ctrl.D, inputs=["accel"], outputs=["delta_cmd"],
                    name="k")
    loop = control.interconnect([pp, kk], connections=[["p.delta_cmd", "k.delta_cmd"],
                                                        ["k.accel", "p.accel"]],
                                inplist=["p.w_gust"], outlist=["p.theta", "p.h", "k.delta_cmd"])
    t = np.arange(nt) * dt
    y = np.asarray(control.forced_response(loop, T=t, U=wg).outputs)
    keep = t > 1.0  # discard the start-up transient of the plant/controller states
    sim = np.sqrt(np.mean(y[:, keep] ** 2, axis=1))
    np.testing.assert_allclose(sim, rms[[1, 0, 4]], rtol=0.08)


@pytest.mark.slow
def test_package_simulation_statistics(ctrl):
    gust = DrydenGust(scale_length_m=8.0, sigma_mps=1.0)
    cl = closed_loop(synth_plant(MAX_Q, gust=True), ctrl, gust=gust, airspeed_mps=V)
    sim = simulate_turbulence(cl, t_final_s=100.0, dt_s=1e-3, seed=5)
    again = simulate_turbulence(cl, t_final_s=100.0, dt_s=1e-3, seed=5)
    np.testing.assert_array_equal(sim.y, again.y)
    rms = np.sqrt(np.mean(sim.y**2, axis=1))
    np.testing.assert_allclose(rms, turbulence_rms(cl), rtol=0.08)


def test_turbulence_needs_stable_loop():
    p = synth_plant(MAX_Q, gust=True)
    with pytest.raises(InputError):
        turbulence_rms(closed_loop(p, None, gust=DrydenGust(), airspeed_mps=V))


def test_seeded_record_is_the_recursion_of_its_draws(ctrl):
    """The compiled recursion against ``x_k = Phi x_(k-1) + w_k`` in NumPy (matrix products,
    another summation order), rebuilt from the same seeded draws: equal to round-off."""
    from gncbench.flutter.analysis.simulate import _psd_factor, exact_noise_discretisation

    cl = closed_loop(synth_plant(MAX_Q, gust=True), ctrl, gust=DrydenGust(), airspeed_mps=V)
    dt, nt, seed = 2e-3, 801, 11
    sim = simulate_turbulence(cl, t_final_s=(nt - 1) * dt, dt_s=dt, seed=seed)
    disc = exact_noise_discretisation(cl.a, cl.b_noise, dt)
    rng = np.random.default_rng(seed)
    lq = _psd_factor(disc.q_d)
    w = lq @ rng.standard_normal((lq.shape[1], nt))
    x = np.empty_like(w)
    x[:, 0] = _psd_factor(disc.x_stationary) @ rng.standard_normal(cl.a.shape[0])
    for k in range(1, nt):
        x[:, k] = disc.phi @ x[:, k - 1] + w[:, k]
    y = cl.c_out @ x
    assert sim.y.shape == y.shape
    scale = np.abs(y).max(axis=1, keepdims=True)
    np.testing.assert_allclose(sim.y / scale, y / scale, rtol=0, atol=1e-11)
