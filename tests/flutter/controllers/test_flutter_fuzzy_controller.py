"""Eq. (9) controller: frozen-gain systems, exact Kfuzz, compiled RK4 simulation, FCL, bad input."""

from __future__ import annotations

import dataclasses
import math
from importlib import resources

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg
from hypothesis import given
from hypothesis import strategies as st

from gncbench.errors import InputError
from gncbench.flutter.analysis.simulate import DEFAULT_GUST, closed_loop
from gncbench.flutter.controllers.fuzzy.controller import (
    NOTE_GAINS,
    ConstantKfuzz,
    Eq9Gains,
    FuzzyController,
    KfuzzSurface,
    frozen_controller,
)
from gncbench.flutter.controllers.fuzzy.loop import (
    affine_closed_loop,
    frozen_gain_scan,
    nonlinear_rhs,
)
from gncbench.flutter.controllers.fuzzy.rules import table1_system
from gncbench.flutter.controllers.fuzzy.simulate import (
    RK4_MAX_STEP_S,
    gust_noise,
    rk4_substeps,
    simulate_batch,
)
from gncbench.flutter.controllers.fuzzy.tuning import (
    REQUIRED_DECAY_RATE,
    TUNED,
    tuned_controller,
    tuned_fcl,
)
from gncbench.flutter.model.conditions import DESIGN_POINTS
from gncbench.flutter.model.plant import plant
from gncbench.fuzzy import parse_fcl, read_fcl


@pytest.fixture(scope="module")
def design_plant():
    return plant(DESIGN_POINTS.max_q_point, gust=True)


@pytest.fixture(scope="module")
def ctrl(design_plant):
    return tuned_controller(plant(DESIGN_POINTS.max_q_point))


@pytest.fixture(scope="module")
def loop(ctrl, design_plant):
    return affine_closed_loop(ctrl, design_plant, gust=DEFAULT_GUST,
                              airspeed_mps=DESIGN_POINTS.max_q_point.velocity)


def _z0(n: int) -> np.ndarray:
    z = np.zeros(n)
    z[1] = math.radians(1.0)
    return z


def test_frozen_controller_implements_eq9(ctrl) -> None:
    """x10dot = K1 (x4hat - x10) k^K4 + K2 (x2hat - x9) k, x9dot = x10, u = -K3 x10dot."""
    g = ctrl.gains
    k = 0.83
    n = plant(DESIGN_POINTS.max_q_point).nstates  # observer states (full order)
    assert ctrl.observer.n == n and ctrl.order == n + 2
    sys = frozen_controller(ctrl.observer, g, k)
    assert sys.nstates == n + 2
    i9, i10 = n, n + 1  # x9, x10 follow the observer states
    rng = np.random.default_rng(1)
    xc = rng.standard_normal(n + 2)
    y = rng.standard_normal()
    xdot = np.asarray(sys.A) @ xc + np.asarray(sys.B)[:, 0] * y
    x10dot = g.k1 * (xc[3] - xc[i10]) * k**g.k4 + g.k2 * (xc[1] - xc[i9]) * k
    assert xdot[i10] == pytest.approx(x10dot, rel=1e-12)
    assert xdot[i9] == pytest.approx(xc[i10], rel=1e-12)
    u = float((np.asarray(sys.C) @ xc)[0])
    assert u == pytest.approx(-g.k3 * x10dot, rel=1e-12)
    assert np.all(np.asarray(sys.D) == 0.0)
    # observer rows: xhat' = A xhat + B u + L (y - C xhat - D u)
    o = ctrl.observer
    xh = xc[:n]
    want = o.A @ xh + o.B[:, 0] * u + o.L[:, 0] * (y - o.C[0] @ xh - o.D[0, 0] * u)
    np.testing.assert_allclose(xdot[:n], want, rtol=1e-10, atol=1e-10 * np.abs(want).max())


@given(k=st.floats(0.0, 1.5))
def test_affine_loop_equals_direct_interconnection(ctrl, k: float) -> None:
    p = plant(DESIGN_POINTS.lookup(0.6, 150.0))
    lp = affine_closed_loop(ctrl, p)
    n = p.nstates  # plant 16, controller n + 2 (observer, x9, x10), no gust filter
    assert (lp.n_plant, lp.n_controller, lp.n_gust) == (n, n + 2, 0)
    assert lp.a0.shape == (2 * n + 2, 2 * n + 2)
    assert (lp.index_x2hat, lp.index_x4hat) == (n + 1, n + 3)
    direct = closed_loop(p, ctrl.frozen(k)).a
    np.testing.assert_allclose(lp.a(k), direct, rtol=1e-12, atol=1e-9 * np.abs(direct).max())


def test_frozen_gains_stable_at_design_point_with_margin(ctrl, loop) -> None:
    worst = frozen_gain_scan(loop, ctrl.frozen_gains(81)).max()
    assert worst < -REQUIRED_DECAY_RATE
    assert worst == pytest.approx(TUNED.record["verification"]["maxq_closed_loop_abscissa"],
                                  abs=2e-3)


def test_note_gains_do_not_stabilise_the_design_point(ctrl, loop) -> None:
    """The documented reason for retuning: with the note's K1-K4 no frozen Kfuzz in
    [1e-9, 1] gives an asymptotically stable loop at Mach 0.77, 225 psf."""
    c = dataclasses.replace(ctrl, gains=NOTE_GAINS)
    lp = affine_closed_loop(c, plant(DESIGN_POINTS.max_q_point))
    ks = np.logspace(-9, 0, 91)
    assert frozen_gain_scan(lp, ks).min() > -1e-3


def _engine(ctrl):
    """The Python engine (FuzzySystem.evaluate), independent of the compiled kernel."""
    fis = table1_system(TUNED.params)
    return lambda a, b: fis.evaluate({"x2hat": a, "x4hat": b})["kfuzz"]


@pytest.mark.slow
def test_kfuzz_surface_is_the_exact_engine(ctrl) -> None:
    """The controller's Kfuzz is the compiled kernel of the Table 1 system: equal to the Python
    engine to 1e-12 at random points (inside and beyond the universes, which are clipped)."""
    sf = ctrl.kfuzz
    assert isinstance(sf, KfuzzSurface)
    exact = _engine(ctrl)
    rng = np.random.default_rng(3)
    lo2, hi2 = sf.x2_range
    lo4, hi4 = sf.x4_range
    a = rng.uniform(1.2 * lo2, 1.2 * hi2, 2000)
    b = rng.uniform(1.2 * lo4, 1.2 * hi4, 2000)
    np.testing.assert_allclose(sf(a, b), exact(a, b), rtol=0, atol=1e-12)
    # the surface of Table 1: XL at the origin, symmetric
    assert float(sf(0.0, 0.0)) == pytest.approx(float(exact(0.0, 0.0)), abs=1e-12)
    np.testing.assert_allclose(sf(a, b), sf(-a, -b), atol=1e-12)
    assert sf.k_range == pytest.approx(ctrl.k_range, abs=0)


@pytest.mark.slow
def test_frozen_gain_simulation_matches_matrix_exponential(ctrl, loop) -> None:
    """ConstantKfuzz: the compiled RK4 at 1 ms against expm(A(k) t) z0 over 0.5 s. The error is
    RK4's truncation error: it falls by 2^4 per halving of the step (measured 15.9-16.5 from
    2 ms to 0.25 ms at the three gains) and at 1 ms equals the step-halving (Richardson)
    estimate. Measured at 1 ms: states 2.5e-8, 1.07e-7, 1.10e-7 and outputs 2.5e-8, 2.3e-7,
    3.8e-7 of their peaks (k_min, 0.8123, 1); larger than on the 8-state plant (5e-9) because
    of the aerodynamic lag poles near -760 1/s in plant and observer (|h lambda| ~ 0.79)."""
    z0 = _z0(loop.a0.shape[0])
    z0[-2:] = [0.3, -0.1]  # gust filter states, no noise
    for k in (ctrl.k_range[0], 0.8123, 1.0):
        c = dataclasses.replace(ctrl, kfuzz=ConstantKfuzz(k))
        sim = simulate_batch([loop], c, z0, dt_s=1e-3, n_steps=500)
        assert sim.diagnostics["step_s"] == 1e-3 and sim.diagnostics["kfuzz_evaluations"] == 0
        exact = scipy.linalg.expm(loop.a(k) * 0.5) @ z0
        np.testing.assert_allclose(sim.z_final[0], exact, rtol=0,
                                   atol=2.5e-7 * np.abs(exact).max())
        y_exact = loop.c(k) @ exact
        np.testing.assert_allclose(sim.y[0, :, -1], y_exact, atol=1e-6 * np.abs(y_exact).max())
        np.testing.assert_array_equal(sim.kfuzz, k)
    # halving the step divides the error by about 2^4 (fourth order), from 2 ms to 0.5 ms
    c = dataclasses.replace(ctrl, kfuzz=ConstantKfuzz(0.8123))
    exact = scipy.linalg.expm(loop.a(0.8123) * 0.5) @ z0
    z = {h: simulate_batch([loop], c, z0, dt_s=1e-3 if h <= 1e-3 else h,
                           n_steps=500 if h <= 1e-3 else 250, max_step_s=h).z_final[0]
         for h in (2e-3, 1e-3, 5e-4)}
    e = {h: np.abs(zh - exact).max() for h, zh in z.items()}
    assert 14.0 < e[2e-3] / e[1e-3] < 18.0
    assert 14.0 < e[1e-3] / e[5e-4] < 18.0
    # the error at 1 ms is the truncation error the step halving predicts (Richardson)
    richardson = np.abs(z[1e-3] - z[5e-4]).max() * 16.0 / 15.0
    assert e[1e-3] == pytest.approx(richardson, rel=0.05)


def test_frozen_gain_turbulence_matches_exact_recurrence(ctrl, loop) -> None:
    """Gust noise path: with Kfuzz frozen the recorded states must follow the exact discrete
    recurrence z_(j+1) = expm(A dt) z_j + [0; increment_j] with the increments of gust_noise."""
    k = 0.9
    c = dataclasses.replace(ctrl, kfuzz=ConstantKfuzz(k))
    n = loop.a0.shape[0]
    dt, nst = 2e-3, 400
    xg, inc = gust_noise([loop], [[9, 9]], dt, nst)
    phi = scipy.linalg.expm(loop.a(k) * dt)
    z = np.zeros(n)
    z[-2:] = xg[0]
    zs = [z]
    for j in range(nst):
        z = phi @ z
        z[-2:] += inc[0, j]
        zs.append(z)
    zs = np.array(zs)
    scale = np.abs(zs).max(axis=0)
    assert np.abs(zs[:, 1]).max() > 0  # the gust drives the pitch
    err = {}
    for h in (2e-3, 1e-3, 5e-4):
        sim = simulate_batch([loop], c, np.zeros(n), dt_s=dt, n_steps=nst, noise_seed=[[9, 9]],
                             record_states=True, max_step_s=h)
        err[h] = np.abs(sim.z[0] - zs).max(axis=0) / scale
        # the filter is linear and autonomous: its states follow the recurrence to rounding
        assert err[h][-2:].max() < 1e-12
    # fourth order: every state's error falls by at least 2^4 per halving (measured 17-43 from
    # 2 to 1 ms, 16.5-27 from 1 to 0.5 ms, 16.1-21 from 0.5 to 0.25 ms: the excess over 16 is
    # the fast lag modes, near -760 1/s, approaching the asymptotic regime)
    assert np.all(err[2e-3][:-2] / err[1e-3][:-2] > 15.0)
    assert np.all(err[1e-3][:-2] / err[5e-4][:-2] > 15.0)
    # measured on the 16-state plant at 1 ms: plunge and pitch 1.1e-6, worst state 1.2e-3 (the
    # observer's and the plant's fastest lag states, kicked at every increment); at 0.5 ms 4.9e-8
    # and 5.4e-5
    assert err[1e-3][:2].max() < 3e-6 and err[1e-3].max() < 3e-3
    assert err[5e-4][:2].max() < 1.5e-7 and err[5e-4].max() < 1.5e-4
    # the sweep's turbulence step is the 1 ms checked above (at 2 ms, |h lambda| ~ 1.6 for the
    # lag poles, the pitch error is 3.8e-5 and the lag states' 4.6e-2: fourth order, but not
    # accurate)
    from gncbench.flutter.evaluation.fuzzy_sweep import TURBULENCE_MAX_STEP_S

    assert TURBULENCE_MAX_STEP_S <= 1e-3


@pytest.mark.slow
@pytest.mark.parametrize("mach, q_psf", [(0.77, 225.0), (0.6, 125.0)])
def test_nonlinear_simulation_matches_solve_ivp(ctrl, mach: float, q_psf: float) -> None:
    """Compiled RK4 + kernel against DOP853 (rtol 1e-10) on the continuous nonlinear right-hand
    side, over the first 0.1 s of the 1 deg disturbance, where Kfuzz varies most (it sweeps
    0.116-0.920, its whole range met in the first 0.25 s, already in the first 0.1 s). Kfuzz
    in the reference right-hand side is the compiled surface, which equals the Python engine
    FuzzySystem.evaluate to 1e-12 (``test_kfuzz_surface_is_the_exact_engine``,
    ``test_kfuzz_along_trajectory_equals_python_engine``): the engine at each of DOP853's
    7000 stage evaluations took 35-200 s per case. Along the reference solution Kfuzz is
    re-evaluated by the Python engine. On the 8-state plant, over
    0.25 s at the 1 ms step (max q; Mach 0.6, 125 psf): pitch 6.1e-6, 9.9e-7, command 8.7e-5,
    1.5e-4, deflection rate 2.6e-4, 4.6e-4 of their peaks, Kfuzz 1.3e-5, 2.5e-5; pitch error
    ratio for half the step 3.1, 5.2.

    On the 16-state plant with the retuned Kfuzz (x2hat universe +-8.4e-5 rad, P saturating at
    2.1e-5 rad: Kfuzz switches across its range within about 0.1 ms at each zero crossing of
    the pitch estimate), measured over 0.1 s at 1 ms (max q; Mach 0.6, 125 psf): plunge 1.2e-4,
    6.9e-4, pitch 4.2e-5, 4.7e-5, deflection 7.5e-4, 2.3e-4, deflection rate 2.8e-3, 2.6e-3,
    command 3.1e-4, 1.4e-3, Kfuzz 2.3e-4, 1.7e-3, any state 2.8e-3, 2.7e-3; pitch error ratio
    for half the step 0.80, 2.8 (at 0.25 ms the error is 2.7e-6, 3.9e-6): the default step
    does not resolve the switching (``RK4_MAX_STEP_S``); the bounds below are its accuracy."""
    lp = affine_closed_loop(ctrl, plant(DESIGN_POINTS.lookup(mach, q_psf)))
    z0 = _z0(lp.a0.shape[0])
    t_end = 0.1
    sims = {h: simulate_batch([lp], ctrl, z0, dt_s=1e-3, n_steps=100, max_step_s=h,
                              record_states=True) for h in (1e-3, 2.5e-4)}
    sim = sims[RK4_MAX_STEP_S]
    exact = _engine(ctrl)
    f = nonlinear_rhs(lp, ctrl.kfuzz)
    sol = scipy.integrate.solve_ivp(f, (0, t_end), z0, method="DOP853", rtol=1e-10,
                                    atol=1e-14, t_eval=sim.t)
    assert sol.success
    k_ref = exact(sol.y[lp.index_x2hat], sol.y[lp.index_x4hat])
    assert np.ptp(k_ref) > 0.05  # the gain is scheduled, not constant
    y_ref = np.array([lp.c(float(kk)) @ sol.y[:, i] for i, kk in enumerate(k_ref)]).T
    # the error shrinks with the step: measured 15.6 and 12 for a quarter step (at half the
    # step 0.80 and 2.8: the switching of Kfuzz, not the fourth order, sets the error at 1 ms)
    e1 = np.abs(sims[1e-3].y[0, 1] - y_ref[1]).max()
    e4 = np.abs(sims[2.5e-4].y[0, 1] - y_ref[1]).max()
    assert e1 / e4 > 8.0, ("pitch error ratio for a quarter step", e1 / e4)
    # the accuracy of the shipped 1 ms step, about twice the measured errors above
    for row, tol in ((0, 1.5e-3), (1, 1e-4), (2, 1.5e-3), (3, 6e-3), (4, 3e-3)):
        err = np.abs(sim.y[0, row] - y_ref[row]).max() / np.abs(y_ref[row]).max()
        assert err < tol, (row, err)
    assert np.abs(sim.kfuzz[0] - k_ref).max() < 3.5e-3
    zerr = np.abs(sim.z[0].T - sol.y).max(axis=1) / np.abs(sol.y).max(axis=1)
    assert zerr.max() < 6e-3


@pytest.mark.slow
def test_nonlinear_turbulence_matches_solve_ivp(ctrl, loop) -> None:
    """The turbulence case: DOP853 (rtol 1e-10) between the gust increments, the increments
    of gust_noise added after each 2 ms interval, Kfuzz from the kernel (equal to the engine,
    tested above); the sweep's step (1 ms) against it over 0.2 s. Measured: at 2 ms plunge and
    pitch 6.7e-4 of their peaks, worst state 4.7e-2 (a lag state); 1 ms 3.8e-5, 2.7e-3;
    0.5 ms 2.8e-5, 1.3e-3; 0.25 ms 5.1e-5, 3.0e-3; 0.125 ms 2.7e-6, 1.2e-4 (no clean
    convergence: the lag poles near -760 1/s at 2 ms, then the unresolved switching of Kfuzz).
    The bounds are about twice the 1 ms errors."""
    from gncbench.flutter.evaluation.fuzzy_sweep import TURBULENCE_MAX_STEP_S

    n = loop.a0.shape[0]
    dt, nst = 2e-3, 100
    seed = [[20260, 770, 2250]]
    sim = simulate_batch([loop], ctrl, np.zeros(n), dt_s=dt, n_steps=nst, noise_seed=seed,
                         max_step_s=TURBULENCE_MAX_STEP_S, record_states=True)
    xg, inc = gust_noise([loop], seed, dt, nst)
    f = nonlinear_rhs(loop, ctrl.kfuzz)
    z = np.zeros(n)
    z[-2:] = xg[0]
    zs = [z]
    for j in range(nst):
        sol = scipy.integrate.solve_ivp(f, (0, dt), z, method="DOP853", rtol=1e-10, atol=1e-14)
        assert sol.success
        z = sol.y[:, -1].copy()
        z[-2:] += inc[0, j]
        zs.append(z)
    zs = np.array(zs)
    scale = np.abs(zs).max(axis=0)
    err = np.abs(sim.z[0] - zs).max(axis=0) / scale
    assert err[:2].max() < 1e-4 and err[:n - 2].max() < 6e-3, err
    assert np.abs(sim.z[0, :, -2:] - zs[:, -2:]).max() < 1e-9 * scale[-2:].max()


@pytest.mark.slow
def test_kfuzz_along_trajectory_equals_python_engine(ctrl, loop) -> None:
    """Kfuzz recorded inside the compiled loop equals the Python engine at the recorded
    (x2hat, x4hat), to 1e-12, along a disturbance and a turbulence trajectory."""
    exact = _engine(ctrl)
    lp = affine_closed_loop(ctrl, plant(DESIGN_POINTS.max_q_point))
    sim = simulate_batch([lp], ctrl, _z0(lp.a0.shape[0]), dt_s=1e-3, n_steps=2000,
                         record_states=True)
    i2, i4 = lp.index_x2hat, lp.index_x4hat
    k = exact(sim.z[0, :, i2], sim.z[0, :, i4])
    assert np.ptp(k) > 0.2  # the whole output range is visited
    np.testing.assert_allclose(sim.kfuzz[0], k, rtol=0, atol=1e-12)
    assert sim.diagnostics["kfuzz_evaluations"] == 2000 * 4 + 1
    tur = simulate_batch([loop], ctrl, np.zeros(loop.a0.shape[0]), dt_s=2e-3, n_steps=1000,
                         noise_seed=[[1, 2]], record_states=True)
    np.testing.assert_allclose(tur.kfuzz[0], exact(tur.z[0, :, i2], tur.z[0, :, i4]), rtol=0,
                               atol=1e-12)


@pytest.mark.slow
def test_batch_does_not_change_a_loop(ctrl, loop) -> None:
    cond = DESIGN_POINTS.lookup(0.7, 200.0)
    other = affine_closed_loop(ctrl, plant(cond, gust=True), gust=DEFAULT_GUST,
                               airspeed_mps=cond.velocity)
    z0 = np.zeros(loop.a0.shape[0])
    one = simulate_batch([loop], ctrl, z0, dt_s=2e-3, n_steps=300, noise_seed=[[7, 1]])
    two = simulate_batch([other, loop], ctrl, z0, dt_s=2e-3, n_steps=300,
                         noise_seed=[[7, 2], [7, 1]])
    np.testing.assert_allclose(two.y[1], one.y[0], rtol=1e-12, atol=1e-15)
    assert np.abs(one.y[0, 1]).max() > 0  # the gust did drive the wing


def test_shipped_fcl_is_the_tuned_system() -> None:
    text = resources.files("gncbench").joinpath("data/fuzzy_maxq.fcl").read_text()
    assert text == tuned_fcl()
    fis = parse_fcl(text)
    ref = table1_system(TUNED.params)
    rng = np.random.default_rng(0)
    a = rng.uniform(-1e-3, 1e-3, 50)
    b = rng.uniform(-1.0, 1.0, 50)
    np.testing.assert_allclose(fis.evaluate({"x2hat": a, "x4hat": b})["kfuzz"],
                               ref.evaluate({"x2hat": a, "x4hat": b})["kfuzz"], atol=1e-12)


def test_read_fcl_file(tmp_path) -> None:
    from gncbench.flutter.controllers.fuzzy.tuning import write_tuned_fcl

    p = write_tuned_fcl(str(tmp_path / "k.fcl"))
    # at the origin only the rule (Z, Z) -> XL fires, with degree 1; XL is the triangle
    # (k_L, k_XL, 2 k_XL - k_L) cut at the end of the output range k_XL, so the centroid is
    # that of the rising half: (k_L + 2 k_XL) / 3
    k_l, k_xl = TUNED.params.k_centres[3:]
    assert read_fcl(p).evaluate({"x2hat": 0.0, "x4hat": 0.0})["kfuzz"] == pytest.approx(
        (k_l + 2.0 * k_xl) / 3.0, abs=1e-9)


def test_bad_inputs(ctrl, loop) -> None:
    n = loop.a0.shape[0]
    with pytest.raises(InputError, match="k1"):
        Eq9Gains(-1.0, 1.0, 1.0, 1.0)
    with pytest.raises(InputError, match="k3"):
        Eq9Gains(1.0, 1.0, 0.0, 1.0)
    with pytest.raises(InputError, match="k4"):
        Eq9Gains(1.0, 1.0, 1.0, float("nan"))
    with pytest.raises(InputError, match="k_range"):
        FuzzyController(ctrl.observer, ctrl.gains, ctrl.kfuzz, (1.0, 0.5))
    with pytest.raises(InputError, match="x2hat"):
        ctrl.kfuzz(np.array([np.nan]), np.array([0.0]))
    with pytest.raises(InputError, match="compiled"):
        KfuzzSurface(object())
    with pytest.raises(InputError, match="value"):
        ConstantKfuzz(-0.1)
    with pytest.raises(InputError, match="kfuzz"):
        simulate_batch([loop], dataclasses.replace(ctrl, kfuzz=lambda a, b: a), np.zeros(n),
                       dt_s=1e-3, n_steps=2)
    with pytest.raises(InputError, match="z0"):
        simulate_batch([loop], ctrl, np.zeros(7), dt_s=1e-3, n_steps=2)
    with pytest.raises(InputError, match="max_step_s"):
        simulate_batch([loop], ctrl, np.zeros(n), dt_s=1e-3, n_steps=2, max_step_s=-1.0)
    with pytest.raises(InputError) as exc:
        frozen_controller(ctrl.observer, ctrl.gains, -0.1)
    assert exc.value.parameter == "k"
    # loops built with other gains than the controller's: refused, not mixed silently
    with pytest.raises(InputError, match="loops"):
        simulate_batch([loop], dataclasses.replace(ctrl, gains=NOTE_GAINS), np.zeros(n),
                       dt_s=1e-3, n_steps=2)
    # a noise seed for loops without a gust filter would be ignored: refused
    no_gust = affine_closed_loop(ctrl, plant(DESIGN_POINTS.max_q_point))
    with pytest.raises(InputError, match="noise_seed"):
        simulate_batch([no_gust], ctrl, np.zeros(no_gust.a0.shape[0]), dt_s=1e-3, n_steps=2,
                       noise_seed=1)
    with pytest.raises(InputError, match="loops"):
        simulate_batch([], ctrl, np.zeros(n), dt_s=1e-3, n_steps=2)
    with pytest.raises(InputError, match="dt_s"):
        simulate_batch([loop], ctrl, np.zeros(n), dt_s=0.0, n_steps=2)
    with pytest.raises(InputError, match="noise_seed"):
        simulate_batch([loop], ctrl, np.zeros(n), dt_s=1e-3, n_steps=2, noise_seed=[1, 2])


@given(x2=st.floats(-1.0, 1.0), x4=st.floats(-50.0, 50.0))
def test_kfuzz_stays_in_output_range(ctrl, x2: float, x4: float) -> None:
    k = float(ctrl.kfuzz(np.array([x2]), np.array([x4]))[0])
    assert ctrl.k_range[0] <= k <= ctrl.k_range[1]


@given(k1=st.floats(allow_nan=True, allow_infinity=True), k2=st.floats(0.1, 10.0))
def test_gain_validation_property(k1: float, k2: float) -> None:
    if math.isfinite(k1) and k1 > 0:
        g = Eq9Gains(k1, k2, 1.0, 0.85)
        a2, a4 = g.coefficients(0.5)
        assert a2 == pytest.approx(k2 * 0.5) and a4 == pytest.approx(k1 * 0.5**0.85)
    else:
        with pytest.raises(InputError, match="k1"):
            Eq9Gains(k1, k2, 1.0, 0.85)


@pytest.mark.slow
def test_turbulence_step_converges(ctrl) -> None:
    """The sweep's 2 ms RK4 step in turbulence against 0.25 ms, same realisation, 10 s record:
    RMS within 2e-3 and peaks within 5e-3 relative (8-state plant: measured 7.4e-4 and 2.0e-3,
    deflection rate), pitch RMS within 1e-5. On the 16-state plant only the max-q point has
    a stationary response (the frozen-gain loops are unstable at the 23 others, where the
    record grows by 1e99 and an RMS means nothing), so two realisations at max q. Measured
    there: RMS within 1.1e-3 (deflection rate), pitch RMS 6.2e-6, but peaks within 5.2e-2
    (command; deflection 7.6e-3): the 2 ms step does not meet the peak bound. Reported, the
    bound is not loosened."""
    from gncbench.flutter.evaluation.fuzzy_sweep import TURBULENCE_MAX_STEP_S

    mq = DESIGN_POINTS.max_q_point
    loops = [affine_closed_loop(ctrl, plant(mq, gust=True), gust=DEFAULT_GUST,
                                airspeed_mps=mq.velocity)] * 2
    assert frozen_gain_scan(loops[0], ctrl.frozen_gains(41)).max() < 0  # stationary
    seeds = [[20260, 770, 2250], [20260, 770, 2251]]
    run = {h: simulate_batch(loops, ctrl, np.zeros(loops[0].a0.shape[0]), dt_s=2e-3, n_steps=6000,
                             noise_seed=seeds, record_from=1000, max_step_s=h)
           for h in (TURBULENCE_MAX_STEP_S, 2.5e-4)}
    a, b = run[TURBULENCE_MAX_STEP_S].y, run[2.5e-4].y
    assert np.all(np.isfinite(a)) and np.all(np.isfinite(b))
    rms_a, rms_b = np.sqrt(np.mean(a**2, axis=2)), np.sqrt(np.mean(b**2, axis=2))
    assert np.abs(rms_a / rms_b - 1).max() < 2e-3
    assert np.abs(rms_a[:, 1] / rms_b[:, 1] - 1).max() < 1e-5
    assert np.abs(np.abs(a).max(axis=2) / np.abs(b).max(axis=2) - 1).max() < 5e-3


def test_rk4_substeps() -> None:
    assert rk4_substeps(1e-3) == 1 and rk4_substeps(2e-3) == 2 and rk4_substeps(4e-3, 2e-3) == 2
    assert rk4_substeps(2.5e-3, 1e-3) == 3
    with pytest.raises(InputError, match="max_step_s"):
        rk4_substeps(1e-3, 0.0)


