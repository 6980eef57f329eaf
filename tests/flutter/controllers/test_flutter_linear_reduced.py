"""Balanced truncation: Hankel singular values, error bound, stable/unstable split."""

from __future__ import annotations

import control
import numpy as np
import pytest
import scipy.linalg
from flutter_linear_synth import MAX_Q, synth_plant
from hypothesis import given
from hypothesis import strategies as st

from gncbench.errors import InputError
from gncbench.flutter.controllers import (
    balanced_reduction,
    design_lqg,
    note_weights,
    stable_unstable_split,
)

W = np.logspace(-3, 6, 4000)


def _fr(sys, w=W):
    return np.asarray(sys(1j * w)).ravel()


@pytest.fixture(scope="module")
def lqg():
    return design_lqg(synth_plant(MAX_Q), note_weights()).controller


def _hsv_independent(sys):
    """Square roots of eig(P Q) from SciPy's Lyapunov solver (not SLICOT)."""
    a, b, c = (np.asarray(m) for m in (sys.A, sys.B, sys.C))
    p = scipy.linalg.solve_continuous_lyapunov(a, -b @ b.T)
    q = scipy.linalg.solve_continuous_lyapunov(a.T, -c.T @ c)
    return np.sort(np.sqrt(np.abs(np.linalg.eigvals(p @ q))))[::-1]


def _unstable_controller():
    """A 6-state controller with 2 unstable modes (fixed random, well conditioned)."""
    rng = np.random.default_rng(7)
    lam = [-1.0, -3.0, -10.0, -40.0]
    a = scipy.linalg.block_diag(np.diag(lam), [[0.5, 4.0], [-4.0, 0.5]])
    t = np.eye(6) + 0.3 * rng.standard_normal((6, 6))
    a = t @ a @ np.linalg.inv(t)
    return control.ss(a, rng.standard_normal((6, 1)), rng.standard_normal((1, 6)), [[0.2]])


def test_hsv_match_independent_gramians(lqg):
    red = balanced_reduction(lqg, 6)
    stable = stable_unstable_split(lqg.system).stable
    np.testing.assert_allclose(red.hankel_singular_values, _hsv_independent(stable),
                               rtol=1e-5, atol=1e-10 * red.hankel_singular_values[0])


@pytest.mark.parametrize("order", [2, 4, 6, 7])
@pytest.mark.slow
def test_error_within_hankel_bound(lqg, order):
    red = balanced_reduction(lqg, order)
    # SLICOT's L-inf norm of the difference and a dense grid: the larger of the two
    # (they agree to about 1e-4 relative, the difference system being near-cancelling).
    lin = control.linfnorm(lqg.system - red.controller.system)[0]
    grid_err = np.abs(_fr(lqg.system) - _fr(red.controller.system)).max()
    assert abs(lin - grid_err) <= 1e-3 * lin
    err = max(lin, grid_err)
    # Tolerance: HSVs are accurate to about 1e-8 of the largest one (absolute), which is what
    # the bound of the last one or two discarded states is near.
    atol = 1e-7 * red.hankel_singular_values[0]
    assert err <= red.error_bound + atol
    # the bound is not vacuous: the error is at least the first discarded HSV
    assert err >= red.hankel_singular_values[order - red.n_unstable] * (1 - 1e-6)


@pytest.mark.slow
def test_full_order_is_exact(lqg):
    red = balanced_reduction(lqg, lqg.order)
    assert red.error_bound == 0.0
    np.testing.assert_allclose(_fr(red.controller.system), _fr(lqg.system), rtol=1e-8)


@pytest.mark.slow
def test_split_sums_to_original():
    k = _unstable_controller()
    sp = stable_unstable_split(k)
    assert sp.unstable.nstates == 2 and sp.stable.nstates == 4
    assert np.linalg.eigvals(sp.stable.A).real.max() < 0
    assert np.linalg.eigvals(sp.unstable.A).real.min() > 0
    total = _fr(sp.stable) + _fr(sp.unstable) + sp.d[0, 0]
    np.testing.assert_allclose(total, _fr(k), rtol=1e-9, atol=1e-12)


@pytest.mark.slow
def test_unstable_controller_reduction_agrees_with_control_balred():
    k = _unstable_controller()
    red = balanced_reduction(k, 4)
    assert red.n_unstable == 2
    # unstable poles kept exactly
    got = np.linalg.eigvals(red.controller.system.A)
    for lam in np.linalg.eigvals(k.A):
        if lam.real > 0:
            assert np.min(np.abs(got - lam)) < 1e-9 * abs(lam)
    ref = control.balred(k, 4)  # SLICOT AB09MD does its own split
    np.testing.assert_allclose(_fr(red.controller.system), _fr(ref), rtol=1e-6, atol=1e-9)
    err = np.abs(_fr(k) - _fr(red.controller.system)).max()
    assert err <= red.error_bound * (1 + 1e-6)


def test_order_below_unstable_count_rejected():
    with pytest.raises(InputError) as exc:
        balanced_reduction(_unstable_controller(), 1)
    assert exc.value.parameter == "order"


@given(st.one_of(st.integers(-5, 0), st.integers(9, 40)))
def test_order_out_of_range(lqg, order):
    with pytest.raises(InputError) as exc:
        balanced_reduction(lqg, order)
    assert exc.value.parameter == "order"


@pytest.mark.slow
def test_lqg_balancing_diagonalises_both_riccati_solutions():
    from gncbench.flutter.controllers.reduced import lqg_balanced_reduction

    d = design_lqg(synth_plant(MAX_Q), note_weights())
    full = lqg_balanced_reduction(d, 8)
    mu = full.characteristic_values
    # mu^2 are the eigenvalues of P X (independent: a plain eigenvalue solve)
    ref = np.sort(np.sqrt(np.abs(np.linalg.eigvals(d.p_est @ d.x_reg))))[::-1]
    np.testing.assert_allclose(mu, ref, rtol=1e-6)
    # order n is a similarity transform: same transfer function
    np.testing.assert_allclose(_fr(full.controller.system), _fr(d.controller.system),
                               rtol=1e-7, atol=1e-12)
    assert lqg_balanced_reduction(d, 5).controller.order == 5
    with pytest.raises(InputError):
        lqg_balanced_reduction(d, 0)


def _non_minimal_stable():
    """A stable 6-state system whose last 2 states are uncontrollable (minimal order 4),
    in mixed coordinates so no state is visibly decoupled."""
    rng = np.random.default_rng(11)
    a = np.diag([-1.0, -2.5, -6.0, -15.0, -4.0, -30.0])
    b = np.vstack([rng.standard_normal((4, 1)), np.zeros((2, 1))])
    c = rng.standard_normal((1, 6))
    t = np.eye(6) + 0.3 * rng.standard_normal((6, 6))
    ti = np.linalg.inv(t)
    return control.ss(t @ a @ ti, t @ b, c @ ti, [[0.0]])


def test_hsv_of_non_minimal_system_are_finite_and_match_control():
    import warnings

    from gncbench.flutter.controllers.reduced import hankel_singular_values, minimal_order

    sys = _non_minimal_stable()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the test's own filter: any warning fails it
        hsv = hankel_singular_values(sys)
    assert np.all(np.isfinite(hsv)) and np.all(hsv >= 0.0)
    assert np.all(np.diff(hsv) <= 0.0)
    assert minimal_order(hsv) == 4
    # the 4 non-zero values agree with python-control's eig(P Q) route (a second method)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # control's sqrt of the round-off eigenvalues
        ref = np.sort(np.nan_to_num(np.real(control.hankel_singular_values(sys))))[::-1][:4]
    np.testing.assert_allclose(hsv[:4], ref, rtol=1e-8)
    assert hsv[4] <= 1e-12 * hsv[0]
    # and with the independent Lyapunov route of _hsv_independent
    np.testing.assert_allclose(hsv[:4], _hsv_independent(sys)[:4], rtol=1e-8)


@pytest.mark.slow
@pytest.mark.parametrize("order", [4, 5, 6])
def test_reduction_of_non_minimal_system_warns_nothing(order):
    import warnings

    sys = _non_minimal_stable()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a SlycotResultWarning or RuntimeWarning fails
        red = balanced_reduction(sys, order)
    # a truncation beyond the minimal order gives the minimal realisation, and the order
    # says so; the full order is the system itself
    expected = min(order, 4) if order < 6 else 6
    assert red.controller.order == expected
    np.testing.assert_allclose(_fr(red.controller.system), _fr(sys), rtol=1e-7, atol=1e-10)
