"""The linear controllers on the package's plant: gains, the note's claims, the CLI."""

from __future__ import annotations

import json

import control
import numpy as np
import pytest
import scipy.linalg

from gncbench.flutter.controllers import (
    NOTE_UNITS,
    UNIT_SYSTEMS,
    balanced_reduction,
    design_lqg,
    nominal_note_weights,
    note_weights,
)
from gncbench.flutter.controllers.law import siso
from gncbench.flutter.evaluation.evaluate import closed_loop_max_real_eig
from gncbench.flutter.model.conditions import DESIGN_POINTS
from gncbench.flutter.model.plant import STATE_NAMES, plant
from gncbench.flutter.studies.linear import EFFORT_SIGNIFICANT_RATIO, check_claims


@pytest.fixture(scope="module")
def study(quick_linear_study):
    """The five linear laws designed and evaluated at the 24 points: the study of the
    session's quick reproduction (its closed-loop boundaries, at the quick scan steps, are not
    read here)."""
    return quick_linear_study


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
    w = nominal_note_weights(max_q_plant)
    q, r = w.q, w.r
    k_sly, _, _ = control.lqr(a, b, q, r, method="slycot")
    k_ref, x_ref = _newton_kleinman(a, b, q, r, np.asarray(k_sly))
    d = design_lqg(max_q_plant)
    np.testing.assert_allclose(d.k, k_ref, rtol=1e-8, atol=1e-10 * np.abs(k_ref).max())
    np.testing.assert_allclose(d.x_reg, x_ref, rtol=1e-7, atol=1e-10 * np.abs(x_ref).max())
    # raw SLICOT agrees only to about 3e-3 on this badly scaled problem (the Newton-Kleinman
    # refinement above, from SLICOT's start, is what the package's gain must match)
    np.testing.assert_allclose(d.k, k_sly, rtol=1e-2)


def test_kalman_gain_against_slycot_refined(max_q_plant):
    a, c = np.asarray(max_q_plant.A), np.asarray(max_q_plant.C)
    n = a.shape[0]
    w = nominal_note_weights(max_q_plant)
    l_sly, _, _ = control.lqe(a, np.eye(n), c, w.xi, w.theta, method="slycot")
    # the filter problem is the dual regulator problem
    kt, _ = _newton_kleinman(a.T, c.T, w.xi, w.theta, np.asarray(l_sly).T)
    d = design_lqg(max_q_plant)
    np.testing.assert_allclose(d.l_gain, kt.T, rtol=1e-8, atol=1e-10 * np.abs(kt).max())


def test_weights_in_si_equals_design_in_other_units(max_q_plant):
    """Eq. 8 weights on degrees/feet, converted by weights_in_si, give the same controller as
    the design done directly on the plant rescaled to degrees/feet."""
    from gncbench.flutter.controllers import weights_in_si
    from gncbench.flutter.studies.linear import unit_scales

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
    d_other = design_lqg(scaled, note_weights(n))  # Q = 100 I etc. on degrees and feet
    d_si = design_lqg(max_q_plant, weights_in_si(note_weights(n), np.diag(s), deg, ft))
    np.testing.assert_allclose(d_si.k, np.linalg.inv(su) @ d_other.k @ s, rtol=1e-7)
    np.testing.assert_allclose(d_si.l_gain, si @ d_other.l_gain @ sy, rtol=1e-6,
                               atol=1e-9 * np.abs(d_si.l_gain).max())
    # and it is a different design from Eq. 8 on SI units
    assert np.abs(d_si.l_gain - design_lqg(max_q_plant, note_weights(n)).l_gain).max() > 0.01


def _to_units(p, sx, su, sy):
    """The plant in other units: x' = S x, u' = S_u u, y' = S_y y."""
    s, si = np.diag(sx), np.diag(1 / np.asarray(sx))
    su_i, sy_m = np.diag(1 / np.asarray(su)), np.diag(sy)
    a, b, c, d = (np.asarray(m) for m in (p.A, p.B, p.C, p.D))
    return control.ss(s @ a @ si, s @ b @ su_i, sy_m @ c @ si, sy_m @ d @ su_i)


def test_default_design_is_eq8_on_feet_and_radians(max_q_plant):
    """Independent check of the nominal reading: the design done on the plant transformed to
    English units (h in ft, hdot in ft/s, angles and the lag states unchanged, accelerometer in
    ft/s^2) with the bare Eq. (8) matrices is the default design on the SI plant, after the
    transformation back: the same closed-loop poles (relative 1e-9) and the same K(s)
    (relative 1e-8 on a grid of 0.01-1e5 rad/s)."""
    ft = 1 / 0.3048
    names = list(max_q_plant.state_labels)
    sx = [ft if n in ("h", "hdot") else 1.0 for n in names]  # written out, not unit_scales
    eng = _to_units(max_q_plant, sx, [1.0], [ft])
    d_eng = design_lqg(eng, note_weights(len(sx)))    # Q = 100 I etc. on ft and rad
    d_si = design_lqg(max_q_plant)                    # the default
    for got, want in ((d_si.regulator_poles, d_eng.regulator_poles),
                      (d_si.estimator_poles, d_eng.estimator_poles)):
        got, want = np.sort_complex(got), np.sort_complex(want)
        np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9 * np.abs(want).max())
    # K_si(s) = S_u^-1 K_eng(s) S_y: u = K_si y with u' = u (rad), y' = ft y
    w = np.logspace(-2, 5, 400)
    k_si = np.asarray(d_si.controller.system(1j * w)).ravel()
    k_eng = np.asarray(d_eng.controller.system(1j * w)).ravel() * ft
    np.testing.assert_allclose(k_si, k_eng, rtol=1e-8)
    # the gains too: K_si = K_eng S, L_si = S^-1 L_eng S_y
    np.testing.assert_allclose(d_si.k, d_eng.k @ np.diag(sx), rtol=1e-8,
                               atol=1e-11 * np.abs(d_si.k).max())
    np.testing.assert_allclose(d_si.l_gain, np.diag(1 / np.asarray(sx)) @ d_eng.l_gain * ft,
                               rtol=1e-7, atol=1e-10 * np.abs(d_si.l_gain).max())
    # and it is not the SI reading: the nominal units change the design
    d_plain = design_lqg(max_q_plant, note_weights(len(sx)))
    assert np.abs(d_plain.k - d_si.k).max() > 0.1 * np.abs(d_si.k).max()
    # a plant whose variables have no known unit needs explicit weights
    from gncbench.errors import InputError

    with pytest.raises(InputError) as exc:
        design_lqg(eng)
    assert exc.value.parameter == "weights"


def test_note_units_scale_each_variable():
    """ft and rad: lengths (and the accelerometer) by 1/0.3048, angles and lags unchanged."""
    from gncbench.flutter.controllers.note_units import unit_scales, variable_scale

    assert NOTE_UNITS is next(iter(UNIT_SYSTEMS.values()))
    sx, su, sy = unit_scales(STATE_NAMES, NOTE_UNITS)
    for name, scale in zip(STATE_NAMES, sx, strict=True):
        want = 1 / 0.3048 if name in ("h", "hdot") else 1.0
        assert scale == pytest.approx(want, rel=1e-15), name
    assert su == [1.0] and sy == [pytest.approx(1 / 0.3048, rel=1e-15)]
    deg = UNIT_SYSTEMS["ft, deg; y in ft/s^2"]
    assert variable_scale("deltadot", deg) == pytest.approx(180 / np.pi)
    assert variable_scale("theta", UNIT_SYSTEMS["in, deg; y in in/s^2"]) == pytest.approx(
        180 / np.pi)
    assert variable_scale("accel_le", UNIT_SYSTEMS["in, deg; y in in/s^2"]) == pytest.approx(
        1 / 0.0254)
    assert variable_scale("theta", NOTE_UNITS) == 1.0  # a pitch sensor is an angle
    from gncbench.errors import InputError

    with pytest.raises(InputError, match="variable"):
        variable_scale("x[0]", NOTE_UNITS)


@pytest.mark.slow
def test_registry_controllers_use_the_nominal_units(max_q_plant):
    """lqg, reduced and lqg-scheduled are designed with Eq. (8) on ft and rad."""
    from gncbench.flutter.evaluation.registry import build_controller

    nominal = design_lqg(max_q_plant, nominal_note_weights(max_q_plant)).controller.system
    w = np.logspace(-1, 4, 50)

    def resp(k):
        return np.asarray(k(1j * w)).ravel()

    np.testing.assert_allclose(resp(build_controller("lqg").controller.system), resp(nominal),
                               rtol=1e-10)
    red = balanced_reduction(design_lqg(max_q_plant, nominal_note_weights(max_q_plant))
                             .controller, 6).controller.system
    np.testing.assert_allclose(resp(build_controller("reduced").controller.system), resp(red),
                               rtol=1e-8)
    sched = build_controller("lqg-scheduled")
    cond = DESIGN_POINTS.lookup(0.5, 200.0)
    p = siso(plant(cond))
    want = design_lqg(p, nominal_note_weights(p)).controller.system
    np.testing.assert_allclose(resp(sched.linear_at(cond, p)), resp(want), rtol=1e-10)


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
    from gncbench.flutter.analysis.boundary import flutter_boundary

    for p in study.evaluations["open-loop"].points:
        q_f = flutter_boundary(p.mach).q_psf
        assert p.stable == (p.q_psf < q_f), (p.mach, p.q_psf, q_f)


@pytest.mark.slow
def _frequency_response(sys, w: np.ndarray) -> np.ndarray:
    """C (j w I - A)^-1 B + D of a state-space system at the frequencies w (rad/s), shape
    (len(w), outputs, inputs), by one batched linear solve (not python-control's
    evaluation)."""
    a, b, c, d = (np.asarray(getattr(sys, m), float) for m in "ABCD")
    x = np.linalg.solve(1j * w[:, None, None] * np.eye(a.shape[0]) - a, b[None])
    return c @ x + d


@pytest.mark.slow
def test_reduced_error_bound_on_plant(study):
    red = study.reduced
    k, kr = study.lqg.controller.system, red.controller.system
    w = np.logspace(-2, 6, 8000)
    err = np.abs(_frequency_response(k, w) - _frequency_response(kr, w)).max()
    assert err <= red.error_bound + 1e-7 * red.hankel_singular_values[0]
    # the batched solve is the system's response (python-control at a few frequencies)
    for wi in (1e-1, 1e2, 1e4):
        np.testing.assert_allclose(_frequency_response(k, np.array([wi])).ravel(),
                                   np.asarray(k(1j * wi)).ravel(), rtol=1e-9)


@pytest.mark.slow
def test_claim_six_states_all_24_verdict_matches_eigenvalues(study, max_q_plant):
    """The verdict is computed and pinned: with Eq. (8) on ft and rad the sixth-order controller
    stabilises all 24 points (eigenvalues recomputed here from a separate reduction)."""
    claims = check_claims(study)
    red = balanced_reduction(study.lqg.controller, 6).controller.system
    unstable = [(p.mach, p.q_psf) for p in DESIGN_POINTS
                if closed_loop_max_real_eig(siso(plant(p)), red) >= 0]
    assert unstable == []
    assert claims[1].verdict == "holds"
    assert claims[1].numbers["unstable_points"] == []
    assert claims[1].numbers["weights_units"] == NOTE_UNITS.label


@pytest.mark.slow
def test_linear_verdicts_pinned_with_their_thinnest_disk_margins(study):
    """Eq. (8) on ft and rad: lqg, lqg-scheduled and reduced stabilise 24 of 24; the thinnest
    disk margin of the max-q designs is at Mach 0.5, 200 psf: 0.232 (lqg) and 0.221
    (reduced), tolerance 2e-3; the lower gain margins 0.792 and 0.80 (21 % and 20 % loss)."""
    from gncbench.flutter.studies.linear import margin_verdict, thinnest_margin

    ev = study.evaluations
    for name in ("lqg", "lqg-scheduled", "reduced"):
        assert sum(p.stable for p in ev[name].points) == 24, name
    assert sum(p.stable for p in ev["open-loop"].points) == 9
    t_full, t_red = thinnest_margin(ev["lqg"]), thinnest_margin(ev["reduced"])
    assert (t_full.mach, t_full.q_psf) == (0.5, 200.0) == (t_red.mach, t_red.q_psf)
    assert t_full.disk_margin == pytest.approx(0.232, abs=2e-3)
    assert t_red.disk_margin == pytest.approx(0.221, abs=2e-3)
    assert t_full.gain_loss_to_instability == pytest.approx(0.208, abs=5e-3)
    assert t_red.gain_loss_to_instability == pytest.approx(0.20, abs=1e-2)
    text = margin_verdict(ev["lqg"])
    assert text.startswith("stabilises 24 of 24, thinnest disk margin 0.23 at Mach 0.5, 200 psf")
    assert "21 % loss of loop gain destabilises it" in text
    c = check_claims(study)[1]
    assert "stabilises 24 of 24, thinnest disk margin 0.22 at Mach 0.5, 200 psf" in c.evidence
    assert c.numbers["thinnest_disk_margin"]["disk_margin"] == pytest.approx(0.221, abs=2e-3)
    # the other unit readings, as rows (full order, order 6 unstable points)
    counts = {k: (len(v["full_unstable"]), len(v["reduced_unstable"]))
              for k, v in study.unit_variants.items()}
    assert counts == {"ft, rad; y in ft/s^2": (0, 0), "SI (m, rad)": (3, 3),
                      "ft, deg; y in ft/s^2": (4, 4), "in, deg; y in in/s^2": (2, 4)}
    assert next(iter(counts)) == NOTE_UNITS.label


@pytest.mark.slow
def test_thinnest_margin_checked_independently(study):
    """At the thinnest point: the disk margin from a dense frequency grid of |S - 1/2| (not
    SLICOT's norm), and the loss of loop gain that destabilises it from the closed-loop
    eigenvalues with the controller scaled by 1 - loss -+ 0.5 %."""
    p = siso(plant(DESIGN_POINTS.lookup(0.5, 200.0)))
    for name, ctrl in (("lqg", study.lqg.controller.system),
                       ("reduced", study.reduced.controller.system)):
        m = study.evaluations[name].point(0.5, 200.0).margins
        w = np.concatenate([np.logspace(-2, 5, 20000),
                            np.linspace(0.9, 1.1, 4001) * m.disk_peak_rad_s])
        loop = np.asarray((-ctrl * p)(1j * w)).ravel()
        alpha_grid = 1.0 / np.abs(1.0 / (1.0 + loop) - 0.5).max()
        # a grid can only miss the peak (1e-7: round-off of the two evaluations, measured 6e-9)
        assert alpha_grid >= m.disk_margin * (1 - 1e-7)
        assert alpha_grid == pytest.approx(m.disk_margin, rel=1e-4)
        loss = 1.0 - m.gain_margin_lower
        assert closed_loop_max_real_eig(p, ctrl * (1 - loss + 0.005)) < 0
        assert closed_loop_max_real_eig(p, ctrl * (1 - loss - 0.005)) > 0


@pytest.mark.slow
def test_claim_effort_verdict_pinned(study):
    """Full order vs order 6 on ft and rad: 'partly' (performance better by < 1 %, effort not
    significantly higher; the scheduled designs perform worse with less effort)."""
    c = check_claims(study)[0]
    nums = c.numbers["lqg"]
    assert nums["n_points"] == 24
    effort = min(nums["effort_rms_u_ratio"], nums["effort_peak_u_ratio"])
    assert effort < EFFORT_SIGNIFICANT_RATIO
    assert max(nums["perf_rms_pitch_ratio"], nums["perf_rms_plunge_ratio"],
               nums["perf_initial_rms_pitch_ratio"]) < 1.0
    assert c.verdict == "partly"
    assert "not significantly higher" in c.evidence


@pytest.mark.slow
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
    # the disk margin of every point beside its verdict, and the thinnest one
    assert all(p["stable"] and p["disk_margin"] > 0 for p in doc["points"])
    thin = doc["thinnest_disk_margin"]
    assert thin["disk_margin"] == min(p["disk_margin"] for p in doc["points"])
    assert (thin["mach"], thin["q_psf"]) == (0.5, 200.0)
    assert thin["disk_margin"] == pytest.approx(0.221, abs=2e-3)
    assert doc["weights_units"] == NOTE_UNITS.label
    assert doc["margin_verdict"].startswith("stabilises 24 of 24, thinnest disk margin 0.221 at "
                                            "Mach 0.5, 200 psf")


@pytest.mark.slow
def test_cli_lqg_text_prints_margin_verdict_and_units(run_cli):
    status, out, err = run_cli("flutter", "evaluate", "--controller", "lqg")
    assert status == 0, err
    assert ("lqg stabilises 24 of 24, thinnest disk margin 0.232 at Mach 0.5, 200 psf (a 21 % "
            "loss of loop gain destabilises it)") in out
    assert "Eq. (8) weights read on ft, rad; y in ft/s^2 (Waszak, NASA/TP-1998-206270" in out


@pytest.mark.slow
def test_cli_open_loop_text(run_cli):
    status, out, _ = run_cli("flutter", "evaluate", "--controller", "open-loop")
    assert status == 0
    assert "controller open-loop (order 0)" in out
    assert "thinnest disk margin" not in out and "Eq. (8)" not in out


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


@pytest.mark.slow
def test_sensitivity_unit_rows_pinned():
    """The sensitivity table keeps the other readings of Eq. (8) as rows: (lqg, order 6)
    stable points of 24 on ft and rad (nominal, first row), SI, ft and deg, in and deg."""
    from gncbench.flutter.studies.sensitivity import default_variants, run_variants

    rows = default_variants()[:4]
    assert [v.units for v in rows] == list(UNIT_SYSTEMS)
    assert rows[0].name.startswith("nominal (Eq. (8) weights on ft, rad")
    got = [(r.lqg_stable, r.reduced_stable) for r in run_variants(rows)]
    assert got == [(24, 24), (21, 21), (20, 20), (22, 20)]


def test_pitch_sensor_is_weighted_in_radians():
    """A pitch-angle measurement is an angle: Theta = 1 rad^2 s on ft and rad (not ft^2)."""
    p = plant(DESIGN_POINTS.max_q_point, outputs=("theta",))
    assert nominal_note_weights(p).theta[0, 0] == 1.0
    deg = UNIT_SYSTEMS["ft, deg; y in ft/s^2"]
    assert nominal_note_weights(p, deg).theta[0, 0] == pytest.approx((np.pi / 180) ** 2)
    assert nominal_note_weights(plant(DESIGN_POINTS.max_q_point)).theta[0, 0] == pytest.approx(
        0.3048**2, rel=1e-14)


def test_order_help_states_the_range_the_error_gives(run_cli):
    """``--help`` and the out-of-range error name the same bounds of ``--order``."""
    import re

    _, help_text, _ = run_cli("flutter", "evaluate", "--help")
    lo, hi = re.search(r"to the full order: (\d+)\.\.(\d+)", " ".join(help_text.split())).groups()
    status, _, err = run_cli("flutter", "evaluate", "--controller", "reduced", "--order",
                             str(int(lo) - 1))
    assert status == 2 and f"{lo} <= order <= {hi}" in err
