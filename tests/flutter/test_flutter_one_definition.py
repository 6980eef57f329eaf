"""One definition of each piece of physics and numerics, and every user of it uses that one.

Each test fails if a second definition comes back: it changes the one definition (a wing
subclass, a patched function) and checks that every user follows, or it compares the result
with an independent computation.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import scipy.linalg

from gncbench.flutter import stability
from gncbench.flutter.analysis import pk
from gncbench.flutter.analysis.boundary import flutter_boundary
from gncbench.flutter.evaluation.closed_loop_boundary import closed_loop_boundary
from gncbench.flutter.evaluation.registry import build_controller
from gncbench.flutter.model.plant import plant_matrices
from gncbench.flutter.model.wing import DEFAULT_WING, PUBLISHED, Wing
from gncbench.units import FT, LBF, SLUG, SLUG_FT2


def test_structural_matrices_from_the_published_data():
    """M, C, K rebuilt by hand from the published numbers in their own units."""
    w = dataclasses.replace(DEFAULT_WING, assumptions=dataclasses.replace(
        DEFAULT_WING.assumptions, static_unbalance=0.3, damping_ratio_plunge=0.01,
        damping_ratio_pitch=0.02))
    m, c, k = w.structural_matrices()
    mass, inertia = 6.01 * SLUG, 2.78 * SLUG_FT2
    kh, kt = 2659.0 * LBF / FT, 2897.0 * LBF * FT
    np.testing.assert_allclose(m, [[mass, 0.3], [0.3, inertia]], rtol=1e-14)
    np.testing.assert_allclose(k, np.diag([kh, kt]), rtol=1e-14)
    np.testing.assert_allclose(c, np.diag([2 * 0.01 * math.sqrt(kh * mass),
                                           2 * 0.02 * math.sqrt(kt * inertia)]), rtol=1e-14)


class _StiffWing(Wing):
    """A wing whose structure is twice as stiff, changed only in ``structural_matrices``."""

    def structural_matrices(self):
        m, c, k = super().structural_matrices()
        return m, c, 2.0 * k


def test_plant_and_pk_take_the_structure_from_the_wing():
    """Doubling K in ``Wing.structural_matrices`` alone moves the plant's and p-k's modes."""
    stiff = _StiffWing()
    mach, a = 0.5, 1100.0 * FT
    q0 = 1e-6  # wind off: the plant's structural roots are those of M s^2 + C s + K
    for wing, factor in ((DEFAULT_WING, 1.0), (stiff, 2.0)):
        a_mat = plant_matrices(mach, q0, a, wing).A
        ev = np.linalg.eigvals(a_mat)
        m, _c, k = DEFAULT_WING.structural_matrices()
        w_expected = np.sqrt(np.linalg.eigvals(np.linalg.solve(m, factor * k)).real)
        w_plant = np.sort(np.abs(ev[ev.imag > 1.0].imag))
        for w in w_expected:
            assert np.min(np.abs(w_plant - w)) < 1e-3 * w
    # p-k: a stiffer structure flutters at a higher dynamic pressure
    q_default = pk.pk_flutter(0.77, 1100.0, DEFAULT_WING).q_psf
    q_stiff = pk.pk_flutter(0.77, 1100.0, stiff, q_hi_psf=1200.0).q_psf
    assert q_stiff > 1.3 * q_default


def test_one_semichord():
    """The semichord is the planform's; the published data hold the chord only."""
    assert not hasattr(PUBLISHED, "semichord")
    assert DEFAULT_WING.geometry().semichord == PUBLISHED.chord / 2


def test_stability_test_has_one_tolerance(monkeypatch):
    """``is_stable`` decides by its tolerance: a mode slower than it counts as marginal."""
    tol = stability.STABILITY_TOL
    assert stability.is_stable([-2.0 * tol, -1.0 + 5.0j])
    assert not stability.is_stable([-0.5 * tol, -1.0 + 5.0j])
    assert not stability.is_stable([0.0])
    np.testing.assert_array_equal(
        stability.is_stable(np.array([[-1.0, -2.0], [-1.0, 0.0]]), axis=1), [True, False])
    monkeypatch.setattr(stability, "STABILITY_TOL", 2.0)
    assert not stability.is_stable([-1.0])


def test_reduction_split_uses_the_stability_test(monkeypatch):
    """The stable/unstable split of the reduction follows ``is_stable`` (not its own margin)."""
    import control

    from gncbench.flutter.controllers import reduced

    g = control.ss(np.diag([-1.0, -1e-3, 2.0]), np.ones((3, 1)), np.ones((1, 3)), [[0.0]])
    assert reduced.stable_unstable_split(g).stable.nstates == 2
    monkeypatch.setattr(stability, "STABILITY_TOL", 1e-2)
    assert reduced.stable_unstable_split(g).stable.nstates == 1


def test_closed_loop_boundary_finds_the_open_loop_root():
    """With no controller, the closed-loop boundary is the open-loop flutter point.

    The root finder gives it to far better than the scan's tolerance (0.25 psf); a bisection
    to that tolerance is off by up to 0.25 psf (0.07 psf at Mach 0.77).
    """
    law = build_controller("open-loop")
    b = closed_loop_boundary(law, 0.77, q_min_psf=125.0, q_max_psf=175.0, step_psf=12.5)
    ref = flutter_boundary(0.77)
    assert b.q_flutter_psf == pytest.approx(ref.q_psf, abs=0.01)
    assert b.freq_hz == pytest.approx(ref.freq_hz, rel=1e-2)


def test_gust_noise_is_the_exact_discretisation():
    """The fuzzy simulation's gust increments have the covariance of the exact discretisation.

    ``Q_d = int_0^dt e^{A s} B B' e^{A' s} ds`` by Van Loan's block exponential (independent of
    the stationarity identity ``X - Phi X Phi'`` that the code uses).
    """
    from gncbench.flutter.analysis.simulate import (
        DrydenGust,
        dryden_filter,
        exact_noise_discretisation,
    )

    f = dryden_filter(DrydenGust(100.0, 2.0), 50.0)
    a, b = np.asarray(f.A), np.asarray(f.B)
    dt = 0.05
    n = a.shape[0]
    big = scipy.linalg.expm(np.block([[-a, b @ b.T], [np.zeros((n, n)), a.T]]) * dt)
    phi_ref = big[n:, n:].T
    qd_ref = phi_ref @ big[:n, n:]
    d = exact_noise_discretisation(a, b, dt)
    np.testing.assert_allclose(d.phi, phi_ref, rtol=1e-12)
    np.testing.assert_allclose(d.q_d, qd_ref, rtol=1e-9, atol=1e-12 * np.abs(qd_ref).max())
    x_ref = scipy.linalg.solve_continuous_lyapunov(a, -b @ b.T)
    np.testing.assert_allclose(d.x_stationary, x_ref, rtol=1e-12, atol=1e-12)


def test_fuzzy_gust_noise_draws_from_the_one_discretisation(monkeypatch):
    """``gust_noise`` of the fuzzy simulation uses :func:`exact_noise_discretisation`."""
    from types import SimpleNamespace

    from gncbench.flutter.analysis.simulate import (
        DrydenGust,
        dryden_filter,
        exact_noise_discretisation,
    )
    from gncbench.flutter.controllers.fuzzy import simulate as fuzzy_simulate

    f = dryden_filter(DrydenGust(100.0, 2.0), 50.0)
    a = np.zeros((4, 4))
    a[:2, :2] = -np.eye(2)
    a[2:, 2:] = np.asarray(f.A)
    bn = np.zeros((4, 1))
    bn[2:] = np.asarray(f.B)
    loop = SimpleNamespace(a0=a, b_noise=bn, n_gust=2)
    calls = []

    def spy(aa, bb, dt):
        calls.append(dt)
        return exact_noise_discretisation(aa, bb, dt)

    monkeypatch.setattr(fuzzy_simulate, "exact_noise_discretisation", spy)
    _x0, inc = fuzzy_simulate.gust_noise([loop], [7], 0.05, 20000)
    assert calls == [0.05]
    d = exact_noise_discretisation(np.asarray(f.A), np.asarray(f.B), 0.05)
    # 20000 draws: the sample covariance within 5 % of Q_d (about 5 standard errors)
    np.testing.assert_allclose(np.cov(inc[0].T), d.q_d, rtol=0.05,
                               atol=0.05 * np.abs(d.q_d).max())


def test_design_decay_rate_is_not_a_stability_test():
    """The tuner's 0.05 1/s is a design requirement, named so; the stability test is one."""
    from gncbench.flutter.controllers import reduced
    from gncbench.flutter.controllers.fuzzy import tuning as fuzzy_tuning

    assert fuzzy_tuning.REQUIRED_DECAY_RATE == 0.05
    assert not hasattr(fuzzy_tuning, "STABILITY_MARGIN")
    assert not hasattr(reduced, "STABILITY_MARGIN_REL")


@pytest.mark.slow
def test_python_control_is_imported_in_one_place():
    """No function imports python-control itself: they call ``_control.python_control``."""
    import ast
    from pathlib import Path

    import gncbench

    root = Path(gncbench.__file__).parent
    found = []
    for p in sorted(root.rglob("*.py")):
        for node in ast.walk(ast.parse(p.read_text("utf-8"))):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                for sub in ast.walk(node):
                    if (isinstance(sub, ast.Import) and any(a.name == "control"
                                                            for a in sub.names)) or (
                            isinstance(sub, ast.ImportFrom) and sub.module == "control"):
                        found.append(f"{p.relative_to(root)}:{sub.lineno}")
    assert found == []


@pytest.mark.parametrize("solver", ["lqr", "lqe"])
def test_only_solver_failures_become_convergence_errors(monkeypatch, solver):
    """A failed Riccati solve is a ConvergenceError; a bug inside the call propagates."""
    import control

    from gncbench.errors import ConvergenceError
    from gncbench.flutter.controllers.lqg import kalman_gain, lqr_gain

    a, b, q, r = -np.eye(2), np.ones((2, 1)), np.eye(2), np.eye(1)

    def call():
        if solver == "lqr":
            return lqr_gain(a, b, q, r)
        return kalman_gain(a, b.T, q, r)

    def fail(exc):
        def f(*_a, **_k):
            raise exc
        return f

    monkeypatch.setattr(control, solver, fail(np.linalg.LinAlgError("no stabilising solution")))
    with pytest.raises(ConvergenceError):
        call()
    monkeypatch.setattr(control, solver, fail(KeyError("a bug")))
    with pytest.raises(KeyError):
        call()
    monkeypatch.setattr(control, solver, fail(TypeError("wrong arguments")))
    with pytest.raises(TypeError):
        call()


def test_thickness_ratio_is_not_an_input():
    """No field that changes nothing: a wing file's ``thickness_ratio`` is an unknown key."""
    from gncbench.errors import InputError
    from gncbench.flutter.model.wing_file import wing_from_mapping

    assert not hasattr(PUBLISHED, "thickness_ratio")
    with pytest.raises(InputError) as exc:
        wing_from_mapping({"data": {"thickness_ratio": 0.10}}, source="w.toml")
    assert exc.value.parameter == "w.toml [data] key"
    assert exc.value.value == "thickness_ratio"


def test_airspeed_requires_its_speed_of_sound():
    from types import SimpleNamespace

    from gncbench.errors import InputError
    from gncbench.flutter.model.conditions import FlightCondition, airspeed

    assert airspeed(SimpleNamespace(mach=0.5, speed_of_sound_ftps=1000.0)) == pytest.approx(
        0.5 * 1000.0 * FT, rel=1e-15)
    fc = FlightCondition(0.5, 150.0, "r12")
    assert airspeed(fc) == pytest.approx(0.5 * fc.speed_of_sound_ftps * FT, rel=1e-15)
    with pytest.raises(InputError) as exc:
        airspeed(SimpleNamespace(mach=0.5, q_psf=150.0))  # no default speed of sound
    assert exc.value.parameter == "condition"
    assert "speed_of_sound_ftps" in str(exc.value)
