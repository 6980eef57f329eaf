"""Evaluation machinery: margins against python-control and eigenvalues, boundary, export."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
from flutter_linear_synth import MAX_Q, POINTS, Cond, synth_plant

from gncbench.errors import InputError
from gncbench.flutter.analysis.margins import loop_margins
from gncbench.flutter.controllers import (
    balanced_reduction,
    design_lqg,
    load_mat,
    note_weights,
    save_mat,
    to_statespace,
)
from gncbench.flutter.evaluation.closed_loop_boundary import closed_loop_boundary
from gncbench.flutter.evaluation.evaluate import closed_loop_max_real_eig, evaluate_controller
from gncbench.flutter.evaluation.registry import CONTROLLER_NAMES, build_controller

W = np.logspace(-2, 5, 20000)


@pytest.fixture(scope="module")
def ctrl():
    return design_lqg(synth_plant(MAX_Q), note_weights()).controller


def test_gain_margins_are_where_eigenvalues_cross(ctrl):
    """Scaling the loop by the margins puts the closed loop exactly on the stability edge."""
    p = synth_plant(MAX_Q)  # open-loop unstable: both a lower and an upper margin
    m = loop_margins(p, ctrl.system)
    assert 0 < m.gain_margin_lower < 1 < m.gain_margin_upper < math.inf
    for k, inside in ((m.gain_margin_lower, 1.001), (m.gain_margin_upper, 0.999)):
        assert closed_loop_max_real_eig(p, ctrl.system * (k * inside)) < 0
        assert closed_loop_max_real_eig(p, ctrl.system * (k * (2 - inside))) > 0


@pytest.mark.slow
def test_disk_margin_matches_python_control(ctrl):
    p = synth_plant(MAX_Q)
    m = loop_margins(p, ctrl.system)
    loop = -ctrl.system * p
    dm, dgm, dpm = control.disk_margins(loop, W, skew=0.0)
    np.testing.assert_allclose(m.disk_margin, dm, rtol=1e-4)
    np.testing.assert_allclose(m.disk_phase_margin_deg, dpm, rtol=1e-4)
    np.testing.assert_allclose(20 * np.log10(m.disk_gain_margin[1]), dgm, rtol=1e-4)  # dB
    # the disk margin is never larger than the classical margins allow
    assert m.disk_gain_margin[1] <= m.gain_margin_upper
    assert m.disk_phase_margin_deg <= m.phase_margin_deg + 1e-9


def test_margins_match_stability_margins_on_stable_plant(ctrl):
    p = synth_plant(Cond(0.5, 100.0))  # open-loop stable
    m = loop_margins(p, ctrl.system)
    gm, pm, _sm, _wpc, _wgc, _wms = control.stability_margins(-ctrl.system * p,
                                                               returnall=True)
    np.testing.assert_allclose(m.phase_margin_deg, np.min(np.abs(pm)), rtol=1e-5)
    gms = np.asarray(gm)
    up = gms[gms > 1]
    if up.size:
        np.testing.assert_allclose(m.gain_margin_upper, up.min(), rtol=1e-5)


@pytest.mark.slow
def test_evaluation_stability_matches_eigenvalues(ctrl):
    law = build_controller("lqg", plant_fn=synth_plant, design_condition=MAX_Q)
    ev = evaluate_controller(law, POINTS[-6:], plant_fn=synth_plant)
    for pt in ev.points:
        cond = Cond(pt.mach, pt.q_psf)
        assert pt.stable == (closed_loop_max_real_eig(synth_plant(cond), ctrl.system) < 0)
        assert pt.initial.peak_pitch_deg >= 1.0 - 1e-12  # starts at the 1 deg disturbance
        if pt.stable:
            assert np.isfinite(pt.turbulence.rms_u_deg) and pt.margins is not None


def test_open_loop_law_has_no_control():
    law = build_controller("open-loop", plant_fn=synth_plant, design_condition=MAX_Q)
    ev = evaluate_controller(law, POINTS[:2], plant_fn=synth_plant)
    assert law.order == 0
    assert all(p.initial.peak_u_deg == 0.0 and p.margins is None for p in ev.points)


def test_boundary_brackets_eigenvalue_crossing():
    law = build_controller("open-loop", plant_fn=synth_plant, design_condition=MAX_Q)
    b = closed_loop_boundary(law, 0.77, plant_fn=synth_plant, condition_fn=Cond,
                             q_min_psf=50.0, q_max_psf=400.0, step_psf=25.0, tol_psf=0.1)
    q = b.q_flutter_psf
    assert q is not None and 150.0 < q < 175.0  # synthetic: stable at 150, unstable at 175
    # brentq's root to tol_psf: stable just below it, unstable just above
    assert closed_loop_max_real_eig(synth_plant(Cond(0.77, q - 0.1)), None) < 0
    assert closed_loop_max_real_eig(synth_plant(Cond(0.77, q + 0.1)), None) > 0


@pytest.mark.parametrize("name", ["no-such-controller", "LQG", ""])
def test_unknown_controller(name):
    with pytest.raises(InputError) as exc:
        build_controller(name, plant_fn=synth_plant, design_condition=MAX_Q)
    assert exc.value.parameter == "controller"


@pytest.mark.parametrize(("name", "order"), [("reduced", 0), ("reduced", 9), ("lqg", 6),
                                            ("reduced", 2.5)])
def test_order_out_of_range(name, order):
    with pytest.raises(InputError) as exc:
        build_controller(name, order=order, plant_fn=synth_plant, design_condition=MAX_Q)
    assert exc.value.parameter == "order"


def test_mat_roundtrip(tmp_path, ctrl):
    red = balanced_reduction(ctrl, 6).controller
    path = save_mat([ctrl, red], tmp_path / "k.mat")
    back = load_mat(path)
    assert set(back) == {"lqg", "reduced_6"}
    for orig, key in ((ctrl, "lqg"), (red, "reduced_6")):
        np.testing.assert_allclose(np.asarray(back[key](1j * W[::100])).ravel(),
                                   np.asarray(orig.system(1j * W[::100])).ravel(), rtol=1e-12)
    assert list(to_statespace(red).input_labels) == ["accel"]
    assert not list(tmp_path.glob(".*tmp*"))  # atomic write left no temporary file


def test_mat_bad_folder(tmp_path, ctrl):
    with pytest.raises(InputError):
        save_mat(ctrl, tmp_path / "missing" / "k.mat")


def test_names_registry():
    assert CONTROLLER_NAMES[:4] == ("open-loop", "lqg", "lqg-scheduled", "reduced")


def test_nonlinear_law_hook(ctrl):
    """A law given as frozen-gain systems plus its own simulations (the fuzzy hook)."""
    from gncbench.flutter.analysis.simulate import closed_loop, initial_response
    from gncbench.flutter.controllers.law import ControllerLaw
    from gncbench.flutter.evaluation.evaluate import evaluate_point

    gains = (0.8, 1.0, 1.25)

    def frozen(_cond, _plant):
        return [ctrl.system * g for g in gains]

    def sim_init(_cond, plant_gust, theta0, t_final, dt):
        p = control.ss(plant_gust.A, plant_gust.B[:, :1], plant_gust.C, plant_gust.D[:, :1],
                       states=list(plant_gust.state_labels))
        return initial_response(closed_loop(p, ctrl.system), theta0_rad=theta0,
                                t_final_s=t_final, dt_s=dt)

    def sim_turb(_cond, _plant_gust, _gust):
        return [1.0] * 5, [2.0] * 5

    law = ControllerLaw(name="fake-fuzzy", order=2, frozen_at=frozen,
                        simulate_initial=sim_init, simulate_turbulence=sim_turb)
    pg = synth_plant(MAX_Q, gust=True)
    res = evaluate_point(law, MAX_Q, pg)
    p = synth_plant(MAX_Q)
    expected = max(closed_loop_max_real_eig(p, ctrl.system * g) for g in gains)
    assert res.max_real_eig == pytest.approx(expected, rel=1e-12)
    assert res.margins is None
    assert res.turbulence.rms_pitch_deg == pytest.approx(180 / np.pi)
    with pytest.raises(InputError):
        evaluate_point(ControllerLaw(name="x", order=2, frozen_at=frozen), MAX_Q, pg)
