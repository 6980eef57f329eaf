"""LQG design: gains against SciPy's Riccati solvers, separation principle, bad weights."""

from __future__ import annotations

import control
import numpy as np
import pytest
import scipy.linalg
from flutter_linear_synth import MAX_Q, POINTS, synth_plant
from hypothesis import given
from hypothesis import strategies as st

from gncbench.errors import ConvergenceError, InputError
from gncbench.flutter.analysis.simulate import closed_loop
from gncbench.flutter.controllers import (
    LqgWeights,
    design_lqg,
    design_lqg_schedule,
    note_weights,
    weights_in_si,
)


@pytest.fixture(scope="module")
def design():
    return design_lqg(synth_plant(MAX_Q), note_weights())


def test_note_weights_are_eq8():
    w = note_weights()
    np.testing.assert_array_equal(w.q, 100.0 * np.eye(8))
    np.testing.assert_array_equal(w.r, [[1.0]])
    np.testing.assert_array_equal(w.xi, np.eye(8))
    np.testing.assert_array_equal(w.theta, [[1.0]])


def test_regulator_gain_matches_slicot(design):
    """SLICOT (SB02MD through slycot) is a different Riccati solver from the SciPy back end
    the package uses."""
    p = synth_plant(MAX_Q)
    a, b = np.asarray(p.A), np.asarray(p.B)
    k_sly, x_sly, _ = control.lqr(a, b, 100.0 * np.eye(8), np.eye(1), method="slycot")
    np.testing.assert_allclose(design.k, k_sly, rtol=1e-5, atol=1e-8 * np.abs(k_sly).max())
    np.testing.assert_allclose(design.x_reg, x_sly, rtol=1e-5, atol=1e-8 * np.abs(x_sly).max())


def test_kalman_gain_matches_slicot(design):
    p = synth_plant(MAX_Q)
    a, c = np.asarray(p.A), np.asarray(p.C)
    l_sly, _, _ = control.lqe(a, np.eye(8), c, np.eye(8), np.eye(1), method="slycot")
    np.testing.assert_allclose(design.l_gain, l_sly, rtol=1e-6,
                               atol=1e-9 * np.abs(l_sly).max())


def test_regulator_gain_matches_scipy(design):
    """The python-control wrapper is called with the intended weights (SciPy directly)."""
    p = synth_plant(MAX_Q)
    a, b = np.asarray(p.A), np.asarray(p.B)
    x = scipy.linalg.solve_continuous_are(a, b, 100.0 * np.eye(8), np.eye(1))
    k = b.T @ x  # R = 1
    np.testing.assert_allclose(design.k, k, rtol=1e-6, atol=1e-9 * np.abs(k).max())
    np.testing.assert_allclose(design.x_reg, x, rtol=1e-6, atol=1e-9 * np.abs(x).max())


def test_kalman_gain_matches_scipy(design):
    p = synth_plant(MAX_Q)
    a, c = np.asarray(p.A), np.asarray(p.C)
    pe = scipy.linalg.solve_continuous_are(a.T, c.T, np.eye(8), np.eye(1))
    l_gain = pe @ c.T  # Theta = 1
    np.testing.assert_allclose(design.l_gain, l_gain, rtol=1e-6,
                               atol=1e-9 * np.abs(l_gain).max())


def test_separation_principle(design):
    """Closed-loop eigenvalues = regulator poles U estimator poles (plant with D != 0)."""
    p = synth_plant(MAX_Q)
    assert np.abs(np.asarray(p.D)).max() > 0  # the accelerometer's feed-through is exercised
    cl = closed_loop(p, design.controller.system)
    expected = np.concatenate([design.regulator_poles, design.estimator_poles])
    got = cl.eigenvalues
    for lam in expected:
        assert np.min(np.abs(got - lam)) <= 1e-6 * max(1.0, abs(lam))


def test_riccati_residuals_small(design):
    assert design.residuals["regulator"] < 1e-6
    assert design.residuals["estimator"] < 1e-6


def test_schedule_designs_every_point():
    sched = design_lqg_schedule(POINTS[:3], synth_plant)
    assert list(sched) == [(p.mach, p.q_psf) for p in POINTS[:3]]
    for d in sched.values():
        assert d.regulator_poles.real.max() < 0 and d.estimator_poles.real.max() < 0


def test_weights_in_si_degrees_feet():
    """A weight on degrees is (180/pi)^2 times a weight on radians."""
    s = np.array([1 / 0.3048, 180 / np.pi, 1 / 0.3048, 180 / np.pi, 1, 1, 180 / np.pi,
                  180 / np.pi])
    w = weights_in_si(note_weights(), s, 180 / np.pi)
    np.testing.assert_allclose(np.diag(w.q)[1], 100 * (180 / np.pi) ** 2)
    np.testing.assert_allclose(np.diag(w.q)[0], 100 / 0.3048**2)
    np.testing.assert_allclose(w.r[0, 0], (180 / np.pi) ** 2)
    np.testing.assert_allclose(np.diag(w.xi)[1], (np.pi / 180) ** 2)


def test_unstabilisable_plant_raises():
    # An unstable mode the input cannot reach.
    p = control.ss([[1.0, 0.0], [0.0, -1.0]], [[0.0], [1.0]], [[1.0, 1.0]], [[0.0]])
    with pytest.raises(ConvergenceError):
        design_lqg(p, note_weights(2))


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("q", np.eye(7)),
        ("q", -np.eye(8)),
        ("r", np.zeros((1, 1))),
        ("r", -np.eye(1)),
        ("xi", np.ones((8, 8)) - 2 * np.eye(8)),
        ("theta", np.eye(2)),
        ("q", np.triu(np.ones((8, 8)))),
    ],
)
def test_bad_weights_name_the_field(field, value):
    w = note_weights()
    kwargs = {"q": w.q, "r": w.r, "xi": w.xi, "theta": w.theta, field: value}
    with pytest.raises(InputError) as exc:
        design_lqg(synth_plant(MAX_Q), LqgWeights(**kwargs))
    assert exc.value.parameter == f"weights.{field}"


@given(st.floats(-1e3, -1e-6))
def test_negative_control_weight_rejected(r):
    w = note_weights()
    with pytest.raises(InputError, match=r"weights\.r"):
        design_lqg(synth_plant(MAX_Q), LqgWeights(w.q, np.array([[r]]), w.xi, w.theta))


@given(st.integers(1, 12).filter(lambda n: n != 8))
def test_wrong_shape_q_rejected(n):
    w = note_weights()
    with pytest.raises(InputError, match=r"weights\.q"):
        design_lqg(synth_plant(MAX_Q), LqgWeights(np.eye(n), w.r, w.xi, w.theta))


def test_non_siso_plant_rejected():
    with pytest.raises(InputError, match="plant"):
        design_lqg(synth_plant(MAX_Q, gust=True))
