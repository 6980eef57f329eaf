"""The linear controllers on the package's plant: gains, the note's claims, the CLI."""

from __future__ import annotations

import json

import control
import numpy as np
import pytest
import scipy.linalg

from gncbench.flutter.conditions import DESIGN_POINTS
from gncbench.flutter.controllers import balanced_reduction, design_lqg, note_weights
from gncbench.flutter.evaluate import closed_loop_max_real_eig
from gncbench.flutter.law import siso
from gncbench.flutter.linear_study import EFFORT_SIGNIFICANT_RATIO, check_claims, run_linear_study
from gncbench.flutter.plant import STATE_NAMES, plant


@pytest.fixture(scope="module")
def study():
    return run_linear_study(boundaries=False)


@pytest.fixture(scope="module")
def max_q_plant():
    return plant(DESIGN_POINTS.max_q_point)


def _newton_kleinman(a, b, q, r, k0, steps=4):
    """Refine an LQR gain by Kleinman's iteration (Lyapunov solves, Bartels-Stewart)."""
    k = k0
    for _ in range(steps):
        ak = a - b @ k
        x = scipy.linalg.solve_continuous_lyapunov(ak.T, -(q + k.T @ r @ k))
        k = np.linalg.solve(r, b.T @ x)
    return k, x


def test_lqr_gain_against_slycot_refined(max_q_plant):
    """SLICOT's SB02MD solution, polished by Newton-Kleinman, equals the package's gain."""
    a, b = np.asarray(max_q_plant.A), np.asarray(max_q_plant.B)
    n = a.shape[0]
    q, r = 100.0 * np.eye(n), np.eye(1)
    k_sly, _, _ = control.lqr(a, b, q, r, method="slycot")
    k_ref, x_ref = _newton_kleinman(a, b, q, r, np.asarray(k_sly))
    d = design_lqg(max_q_plant)
    np.testing.assert_allclose(d.k, k_ref, rtol=1e-8, atol=1e-10 * np.abs(k_ref).max())
    np.testing.assert_allclose(d.x_reg, x_ref, rtol=1e-7, atol=1e-10 * np.abs(x_ref).max())
    # raw SLICOT agrees only to about 1e-4 on this badly scaled problem
    np.testing.assert_allclose(d.k, k_sly, rtol=1e-3)


def test_kalman_gain_against_slycot_refined(max_q_plant):
    a, c = np.asarray(max_q_plant.A), np.asarray(max_q_plant.C)
    n = a.shape[0]
    l_sly, _, _ = control.lqe(a, np.eye(n), c, np.eye(n), np.eye(1), method="slycot")
    # the filter problem is the dual regulator problem
    kt, _ = _newton_kleinman(a.T, c.T, np.eye(n), np.eye(1), np.asarray(l_sly).T)
    d = design_lqg(max_q_plant)
    np.testing.assert_allclose(d.l_gain, kt.T, rtol=1e-8, atol=1e-10 * np.abs(kt).max())


def test_weights_in_si_equals_design_in_other_units(max_q_plant):
    """Eq. 8 weights on degrees/feet, converted by weights_in_si, give the same controller as
    the design done directly on the plant rescaled to degrees/feet."""
    from gncbench.flutter.controllers import weights_in_si
    from gncbench.flutter.linear_study import unit_scales

    deg, ft = 180 / np.pi, 1 / 0.3048
    sx, _, _ = unit_scales(max_q_plant.state_labels, ft, deg)
    s = np.diag(sx)
    n = len(sx)
    su, sy = np.array([[deg]]), np.array([[ft]])
    a, b, c, d = (np.asarray(m) for m in (max_q_plant.A, max_q_plant.B, max_q_plant.C,
                                          max_q_plant.D))
    si = np.linalg.inv(s)
    scaled = control.ss(s @ a @ si, s @ b @ np.linalg.inv(su), sy @ c @ si,
                        sy @ d @ np.linalg.inv(su))
    d_other = design_lqg(scaled)  # Q = 100 I etc. on degrees and feet
    d_si = design_lqg(max_q_plant, weights_in_si(note_weights(n), np.diag(s), deg, ft))
    np.testing.assert_allclose(d_si.k, np.linalg.inv(su) @ d_other.k @ s, rtol=1e-7)
    np.testing.assert_allclose(d_si.l_gain, si @ d_other.l_gain @ sy, rtol=1e-6,
                               atol=1e-9 * np.abs(d_si.l_gain).max())
    # and it is a different design from Eq. 8 on SI units
    assert np.abs(d_si.l_gain - design_lqg(max_q_plant).l_gain).max() > 0.01


@pytest.mark.slow
def test_max_q_design_stabilises_its_design_point(study):
    for name in ("lqg", "lqg-scheduled", "reduced"):
        assert study.evaluations[name].point(0.77, 225.0).stable


@pytest.mark.slow
def test_scheduled_lqg_stabilises_all_24(study):
    """A design at every point stabilises that point (separation principle + stabilisable)."""
    ev = study.evaluations["lqg-scheduled"]
    assert ev.all_stable, [(p.mach, p.q_psf) for p in ev.points if not p.stable]


@pytest.mark.slow
def test_open_loop_matches_plant_boundary(study):
    """Open-loop points above the plant's own flutter boundary are the unstable ones."""
    from gncbench.flutter.boundary import flutter_boundary

    for p in study.evaluations["open-loop"].points:
        q_f = flutter_boundary(p.mach).q_psf
        assert p.stable == (p.q_psf < q_f), (p.mach, p.q_psf, q_f)


@pytest.mark.slow
def test_reduced_error_bound_on_plant(study):
    red = study.reduced
    k, kr = study.lqg.controller.system, red.controller.system
    w = np.logspace(-2, 6, 8000)
    err = np.abs(np.asarray(k(1j * w)).ravel() - np.asarray(kr(1j * w)).ravel()).max()
    assert err <= red.error_bound + 1e-7 * red.hankel_singular_values[0]


@pytest.mark.slow
def test_claim_six_states_all_24_verdict_matches_eigenvalues(study, max_q_plant):
    """The verdict is computed, never asserted: it must say what the eigenvalues say."""
    claims = check_claims(study)
    red = balanced_reduction(study.lqg.controller, 6).controller.system
    unstable = [(p.mach, p.q_psf) for p in DESIGN_POINTS
                if closed_loop_max_real_eig(siso(plant(p)), red) >= 0]
    assert claims[1].verdict == ("holds" if not unstable else "fails")
    assert claims[1].numbers["unstable_points"] == unstable
    for m, q in unstable:
        assert f"M{m:g}/{q:g} psf" in claims[1].evidence


@pytest.mark.slow
def test_claim_effort_verdict_follows_criterion(study):
    c = check_claims(study)[0]
    nums = c.numbers["lqg"]
    effort = min(nums["effort_rms_u_ratio"], nums["effort_peak_u_ratio"])
    if c.verdict == "holds":
        assert effort >= EFFORT_SIGNIFICANT_RATIO
    if effort < EFFORT_SIGNIFICANT_RATIO:
        assert c.verdict in ("partly", "fails")
        assert "not significantly higher" in c.evidence


def test_cli_evaluate_json(run_cli):
    status, out, err = run_cli("flutter", "evaluate", "--controller", "reduced", "--json")
    assert status == 0, err
    doc = json.loads(out)
    assert doc["controller"] == "reduced" and doc["order"] == 6
    assert len(doc["points"]) == 24
    keys = {"mach", "q_psf", "stable", "max_real_eig", "rms_u_deg", "peak_u_deg",
            "rms_pitch_deg", "rms_plunge_in"}
    assert keys <= set(doc["points"][0])
    mq = next(p for p in doc["points"] if p["mach"] == 0.77 and p["q_psf"] == 225.0)
    assert mq["stable"] and mq["max_real_eig"] < 0 and mq["rms_u_deg"] > 0


def test_cli_open_loop_text(run_cli):
    status, out, _ = run_cli("flutter", "evaluate", "--controller", "open-loop")
    assert status == 0
    assert "controller open-loop (order 0)" in out


@pytest.mark.parametrize(("args", "param"), [
    (("--controller", "no-such-controller"), "--controller"),
    (("--controller", "reduced", "--order", "0"), "--order"),
    (("--controller", "reduced", "--order", str(len(STATE_NAMES) + 1)), "--order"),
    (("--controller", "lqg-scheduled", "--order", "6"), "--order"),
])
def test_cli_bad_input_exit_2(run_cli, args, param):
    status, out, err = run_cli("flutter", "evaluate", *args)
    assert status == 2
    assert out == ""
    assert err.startswith(f"gncbench: error: {param} = ") and err.count("\n") == 1


def test_cli_export_mat(run_cli, tmp_path):
    from gncbench.flutter.controllers import load_mat

    target = tmp_path / "reduced.mat"
    status, _out, err = run_cli("flutter", "evaluate", "--controller", "reduced", "--order",
                               "5", "--export-mat", str(target), "--json")
    assert status == 0, err
    k = load_mat(target)["reduced"]
    assert k.nstates == 5
