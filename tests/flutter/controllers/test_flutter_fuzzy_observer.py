"""Luenberger observer: pole rule, placement, error decay, observability, bad input."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
import scipy.integrate
import scipy.linalg
from hypothesis import given
from hypothesis import strategies as st

from gncbench.errors import InputError
from gncbench.flutter.controllers.fuzzy.observer import (
    OBSERVER_MIN_DAMPING,
    OBSERVER_SPEED_FACTOR,
    design_observer,
    observer_poles,
    pbh_observability,
)
from gncbench.flutter.model.conditions import DESIGN_POINTS
from gncbench.flutter.model.plant import plant


@pytest.fixture(scope="module")
def design_plant() -> control.StateSpace:
    return plant(DESIGN_POINTS.max_q_point)


@pytest.fixture(scope="module")
def obs(design_plant):
    return design_observer(design_plant)


def test_poles_follow_the_stated_rule(obs, design_plant) -> None:
    """The documented rule: a plant pole with damping ratio below the minimum (the flutter and
    plunge modes) is moved to OBSERVER_SPEED_FACTOR times its magnitude at exactly the minimum
    damping ratio, the sign of its imaginary part kept; every other pole (the aerodynamic lags,
    the actuator) is kept where it is."""
    lam = obs.plant_poles
    mu = obs.poles
    assert obs.n == design_plant.nstates
    assert lam.shape == mu.shape == (obs.n,)
    zeta_lam = -lam.real / np.abs(lam)
    moved = zeta_lam < OBSERVER_MIN_DAMPING
    # the two structural modes (plunge, pitch/flutter), as conjugate pairs; lags + actuator kept
    assert moved.sum() == 4
    assert (~moved).sum() == obs.n - 4
    np.testing.assert_array_equal(mu[~moved], lam[~moved])
    np.testing.assert_allclose(np.abs(mu[moved]), OBSERVER_SPEED_FACTOR * np.abs(lam[moved]),
                               rtol=1e-12)
    np.testing.assert_allclose(-mu[moved].real / np.abs(mu[moved]), OBSERVER_MIN_DAMPING,
                               rtol=1e-12)
    assert np.all(np.sign(mu[moved].imag) == np.sign(lam[moved].imag))
    zeta = -mu.real / np.abs(mu)
    assert np.all(zeta >= OBSERVER_MIN_DAMPING - 1e-12)
    # the kept poles are the well-damped ones and are all stable
    assert np.all(zeta_lam[~moved] >= OBSERVER_MIN_DAMPING) and np.all(lam[~moved].real < 0)
    # the unstable flutter pair of the max-q plant (Re > 0) is mirrored and damped
    assert lam.real.max() > 0
    assert mu.real.max() < 0


def test_achieved_poles_match_requested(obs) -> None:
    got = np.sort_complex(obs.achieved_poles)
    want = np.sort_complex(obs.poles)
    np.testing.assert_allclose(got, want, rtol=1e-8)


@pytest.mark.slow
def test_estimation_error_decays_with_the_observer_poles(obs, design_plant) -> None:
    """Plant + observer driven by an arbitrary command (solve_ivp): e(t) = expm((A-LC) t) e0."""
    a, b, c, d, el = obs.A, obs.B, obs.C, obs.D, obs.L

    def u(t: float) -> float:
        return 0.01 * math.sin(20.0 * t) + 0.005 * math.cos(3.0 * t)

    n = obs.n

    def rhs(t, s):
        x, xh = s[:n], s[n:]
        ut = u(t)
        y = c @ x + d[:, 0] * ut
        return np.concatenate([a @ x + b[:, 0] * ut,
                               a @ xh + b[:, 0] * ut + el @ (y - c @ xh - d[:, 0] * ut)])

    x0 = np.zeros(n)
    x0[1] = math.radians(1.0)
    s0 = np.concatenate([x0, np.zeros(n)])
    t_end = 0.3
    sol = scipy.integrate.solve_ivp(rhs, (0, t_end), s0, method="DOP853", rtol=1e-11,
                                    atol=1e-14, t_eval=[0.1, 0.2, 0.3])
    for t, col in zip(sol.t, sol.y.T, strict=True):
        e = col[:n] - col[n:]
        e_pred = scipy.linalg.expm(obs.error_dynamics * t) @ x0
        np.testing.assert_allclose(e, e_pred, rtol=1e-6, atol=1e-9 * np.abs(x0).max())
    # the (validated) error dynamics decay at the slowest observer pole's rate
    slow = -obs.poles.real.max()
    # by the rule: the slowest is a moved pole (decay rate factor * zeta_min * |lambda|) or a
    # kept one (its own decay rate)
    lam = obs.plant_poles
    moved = -lam.real / np.abs(lam) < OBSERVER_MIN_DAMPING
    rule = min((OBSERVER_SPEED_FACTOR * OBSERVER_MIN_DAMPING * np.abs(lam[moved])).min(),
               (-lam[~moved].real).min())
    assert slow == pytest.approx(rule, rel=1e-12)
    assert slow > 20.0
    ts = np.linspace(0.0, 1.0, 201)
    norms = np.array([np.linalg.norm(scipy.linalg.expm(obs.error_dynamics * t) @ x0) for t in ts])
    assert norms[-1] < 1e-5 * norms.max()
    assert norms[-1] > 1e-3 * math.exp(-slow * 1.0) * norms.max()  # not faster than stated


def test_pbh_sees_every_mode(obs) -> None:
    assert obs.diagnostics["pbh_min"] > 1e-3


def test_unobservable_plant_is_rejected() -> None:
    a = np.diag([-1.0, -2.0])
    sys = control.ss(a, [[1.0], [1.0]], [[1.0, 0.0]], [[0.0]])
    assert pbh_observability(a, np.array([[1.0, 0.0]])) == pytest.approx(0.0, abs=1e-15)
    with pytest.raises(InputError, match="plant"):
        design_observer(sys)


def test_bad_inputs() -> None:
    with pytest.raises(InputError, match="plant"):
        design_observer("not a plant")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="speed_factor"):
        observer_poles(np.array([-1.0 + 1j, -1.0 - 1j]), speed_factor=0.0)
    with pytest.raises(InputError, match="min_damping"):
        observer_poles(np.array([-1.0 + 1j, -1.0 - 1j]), min_damping=1.5)
    with pytest.raises(InputError, match="plant_poles"):
        observer_poles(np.array([0.0, -1.0]))


@given(re=st.floats(-50, 50), im=st.floats(0.1, 200), f=st.floats(0.5, 6), z=st.floats(0.01, 1))
def test_rule_properties(re: float, im: float, f: float, z: float) -> None:
    lam = np.array([re + 1j * im, re - 1j * im, -abs(im)])
    mu = observer_poles(lam, f, z)
    zeta_lam = -lam.real / np.abs(lam)
    moved = zeta_lam < z
    # well-damped poles are kept (the real stable pole always is: damping ratio 1)
    assert not moved[2]
    np.testing.assert_array_equal(mu[~moved], lam[~moved])
    # lightly damped or unstable ones: f times the magnitude, exactly the minimum damping
    np.testing.assert_allclose(np.abs(mu[moved]), f * np.abs(lam[moved]), rtol=1e-12)
    np.testing.assert_allclose(-mu[moved].real / np.abs(mu[moved]), z, rtol=1e-12)
    assert np.all(mu[moved].imag * lam[moved].imag >= 0)  # no sign flip (0 at z = 1)
    assert np.all(mu.real < 0)
    assert np.all(-mu.real / np.abs(mu) >= z - 1e-12)
    assert mu[0] == np.conj(mu[1])
