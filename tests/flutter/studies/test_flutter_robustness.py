"""Robustness study: the perturbations against plants built directly, the nominal verdicts,
reproducibility across backends, the reduction and the CLI."""

from __future__ import annotations

import dataclasses
import importlib
import json
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from gncbench.errors import ConvergenceError, InputError
from gncbench.flutter.analysis.boundary import flutter_boundary
from gncbench.flutter.evaluation.evaluate import evaluate_controller
from gncbench.flutter.evaluation.registry import build_controller
from gncbench.flutter.model.conditions import DESIGN_POINTS, FlightCondition
from gncbench.flutter.model.plant import plant_matrices
from gncbench.flutter.model.wing import DEFAULT_WING
from gncbench.flutter.studies.robustness import (
    ParameterRange,
    Perturbation,
    UncertaintyModel,
    evaluate_perturbation,
    perturbed_plant_matrices,
    perturbed_wing,
    prepare_study,
    run_robustness,
    sample_perturbation,
)
from gncbench.sweep import case_rng

LINEAR = ("open-loop", "lqg", "reduced")
plant_module = importlib.import_module("gncbench.flutter.model.plant")  # the package shadows it


@pytest.fixture(scope="module")
def setup():
    """The study's controllers designed once (module scope: the design takes ~1 s)."""
    return prepare_study(LINEAR)


# --------------------------------------------------------------------------- perturbations


def test_zero_perturbation_is_the_nominal_wing_bit_for_bit():
    assert perturbed_wing(Perturbation()) == DEFAULT_WING
    fc = DESIGN_POINTS.max_q_point
    a = perturbed_plant_matrices(fc.mach, fc.q_pa, fc.speed_of_sound, Perturbation())
    b = plant_matrices(fc.mach, fc.q_pa, fc.speed_of_sound)
    for x, y in zip((a.A, a.B, a.C, a.D), (b.A, b.B, b.C, b.D), strict=True):
        assert np.array_equal(x, y)


@pytest.mark.parametrize("shift", [-0.02, 0.013])
def test_aerodynamic_centre_shift_moves_the_lift_exactly(shift):
    """Known answer: moving every lift force aft by dx c adds dx c F_h to the pitch moment."""
    wing = perturbed_wing(Perturbation(lift_curve_slope=0.05, flap_effectiveness=-0.1,
                                       lag_amplitude=0.1))
    shifted = perturbed_wing(Perturbation(aerodynamic_centre=shift), wing)
    a = plant_module.aero_coefficients(0.6, wing)
    b = plant_module.aero_coefficients(0.6, shifted)
    chord = DEFAULT_WING.data.chord
    np.testing.assert_allclose(b[:, 0], a[:, 0], rtol=0, atol=0)
    np.testing.assert_allclose(b[:, 1], a[:, 1] + shift * chord * a[:, 0], rtol=1e-13,
                               atol=1e-15)
    # the steady aerodynamic centre of the wing moves by exactly the shift
    # (x_ac - x_p) c = -M_alpha / L_alpha = F_theta,alpha / F_h,alpha (lift = -F_h)
    xac = [c[0, 1, 1] / c[0, 0, 1] / chord for c in (a, b)]
    assert xac[1] - xac[0] == pytest.approx(shift, rel=1e-9)
    # and the shift changes the pitch acceleration of the plant
    fc = DESIGN_POINTS.lookup(0.6, 175)
    pa = plant_matrices(fc.mach, fc.q_pa, fc.speed_of_sound, wing)
    pb = plant_matrices(fc.mach, fc.q_pa, fc.speed_of_sound, shifted)
    assert abs(pb.A[3, 1] - pa.A[3, 1]) > 1e-3 * abs(pa.A[3, 1])


def _structural_modes(p: Perturbation):
    """Eigenvalues of the plant at a negligible dynamic pressure (wind off), by frequency."""
    pm = perturbed_plant_matrices(0.5, 1e-9, 340.0, p)
    lam = np.linalg.eigvals(pm.A)
    osc = sorted((x for x in lam if x.imag > 1.0 and abs(x) < 100.0), key=abs)
    return osc


@pytest.mark.parametrize(("df_h", "df_t", "dz_h", "dz_t"),
                         [(0.02, -0.02, 0.0005, -0.0005), (-0.013, 0.007, -0.0001, 0.0003)])
def test_frequency_and_damping_errors_give_the_stated_wind_off_modes(df_h, df_t, dz_h, dz_t):
    """Known answer: wind off, the modes are sqrt(K/m)(1 + e) with damping zeta + dzeta."""
    p = Perturbation(plunge_frequency=df_h, pitch_frequency=df_t, damping_plunge=dz_h,
                     damping_pitch=dz_t)
    d, s = DEFAULT_WING.data, DEFAULT_WING.assumptions
    plunge, pitch = _structural_modes(p)
    for lam, f0, z in ((plunge, d.freq_plunge_uncoupled_hz * (1 + df_h),
                        s.damping_ratio_plunge + dz_h),
                       (pitch, d.freq_pitch_uncoupled_hz * (1 + df_t),
                        s.damping_ratio_pitch + dz_t)):
        assert abs(lam) / (2 * math.pi) == pytest.approx(f0, rel=1e-7)
        assert -lam.real / abs(lam) == pytest.approx(z, rel=1e-5)


def test_actuator_errors_give_the_stated_actuator_poles():
    p = Perturbation(actuator_frequency=-0.15, actuator_damping=0.12)
    pm = perturbed_plant_matrices(0.77, DESIGN_POINTS.max_q_point.q_pa, 335.28, p)
    lam = np.linalg.eigvals(pm.A)
    wa = 2 * math.pi * 25.0 * 0.85
    za = 0.7 + 0.12
    expected = wa * complex(-za, math.sqrt(1 - za * za))
    assert np.min(np.abs(lam - expected)) < 1e-9 * wa


def test_lift_slope_and_lag_errors_reach_the_aerodynamic_coefficients():
    p = Perturbation(lift_curve_slope=0.06, lag_amplitude=-0.1)
    a = perturbed_plant_matrices(0.7, 7000.0, 335.0, p).aero
    b = plant_matrices(0.7, 7000.0, 335.0).aero
    np.testing.assert_allclose(a[:3], 1.06 * b[:3], rtol=1e-14, atol=0)
    np.testing.assert_allclose(a[3:], 1.06 * 0.9 * b[3:], rtol=1e-14, atol=0)


@given(st.floats(-0.19, 0.09))
def test_flap_effectiveness_scales_every_flap_load(e):
    """The control-surface column of every aerodynamic term scales by 1 + e, nothing else."""
    p = Perturbation(flap_effectiveness=e)
    a = perturbed_plant_matrices(0.6, 8000.0, 335.0, p).aero
    b = plant_matrices(0.6, 8000.0, 335.0).aero
    np.testing.assert_allclose(a[:, :, 2], (1 + e) * b[:, :, 2], rtol=1e-13, atol=0)
    np.testing.assert_array_equal(a[:, :, :2], b[:, :, :2])


# --------------------------------------------------------------------------- sampling


def test_sampling_uses_the_stated_ranges_and_the_case_stream():
    model = UncertaintyModel()
    draws = [sample_perturbation(model, case_rng(3, i)) for i in range(400)]
    for name, r in model.ranges().items():
        vals = np.array([getattr(d, name) for d in draws])
        assert vals.min() >= r.low and vals.max() <= r.high
        # uniform: the extremes are reached within 2 % of the width
        assert vals.min() < r.low + 0.02 * (r.high - r.low)
        assert vals.max() > r.high - 0.02 * (r.high - r.low)
    assert sample_perturbation(model, case_rng(3, 5)) == draws[5]


def test_scaled_model_zero_draws_exact_zeros():
    d = sample_perturbation(UncertaintyModel().scaled(0.0), case_rng(0, 1))
    assert all(v == 0.0 for v in d.as_dict().values())


@given(st.floats(-10, 10), st.floats(-10, 10))
def test_parameter_range_validation(lo, hi):
    if lo > hi or lo <= -1.0:
        with pytest.raises(InputError):
            ParameterRange(lo, hi, "relative", "-", "test")
    else:
        r = ParameterRange(lo, hi, "relative", "-", "test")
        assert r.value(0.0) == lo and lo <= r.value(0.999) <= hi


# --------------------------------------------------------------------------- the study


@pytest.mark.slow
def test_zero_width_uncertainty_reproduces_the_nominal_verdicts(setup):
    """Every sample of a zero-width model is the nominal plant: P(stable) is 0 or 1 and equals
    the verdict of the evaluation module, whose eigenvalues come from another code path."""
    st0 = dataclasses.replace(setup, model=UncertaintyModel().scaled(0.0))
    res = run_robustness(3, seed=5, setup=st0, scheduler="serial", progress=False)
    for name in LINEAR:
        ev = evaluate_controller(build_controller(name), margins=False, turbulence_sim=False)
        for e, p in zip(res.estimates[name], ev.points, strict=True):
            assert (e.mach, e.q_psf) == (p.mach, p.q_psf)
            assert e.nominal_stable == p.stable
            assert e.p_stable == (1.0 if p.stable else 0.0) and e.n == 3
            assert e.nominal_max_real_eig == pytest.approx(p.max_real_eig, abs=1e-9)
    # the open loop is stable exactly at the points below the plant's flutter boundary
    from gncbench.flutter.analysis.boundary import flutter_boundary

    below = sum(p.q_psf < flutter_boundary(p.mach).q_psf for p in DESIGN_POINTS)
    assert sum(e.nominal_stable for e in res.estimates["open-loop"]) == below


@pytest.mark.slow
def test_open_loop_verdicts_match_the_flutter_boundary_solver(setup):
    """Independent route: the boundary solver (Brent on the perturbed wing) against the
    study's eigenvalue verdicts, for random draws (without the centre shift, which the
    boundary solver does not know)."""
    model = dataclasses.replace(UncertaintyModel(),
                                aerodynamic_centre=UncertaintyModel().aerodynamic_centre
                                .scaled(0.0))
    checked = 0
    for i in range(4):
        p = sample_perturbation(model, case_rng(21, i))
        eig = evaluate_perturbation(setup, p)["open-loop"]
        wing = perturbed_wing(p)
        for mach in DESIGN_POINTS.machs:
            qf = flutter_boundary(mach, speed_of_sound_ftps=1100.0, wing=wing).q_psf
            for j, pt in enumerate(DESIGN_POINTS):
                if pt.mach == mach and abs(pt.q_psf - qf) > 0.05:
                    assert (eig[j] < 0) == (pt.q_psf < qf), (i, mach, pt.q_psf, qf)
                    checked += 1
    assert checked >= 90


def test_the_stacked_plants_and_linear_loops_are_the_per_point_ones_bit_for_bit(setup):
    """The study stacks the 24 perturbed plants and closes each linear law's loops at all the
    points at once: the same matrices, bit for bit, as perturbed_plants and
    closed_loop_matrices point by point, and evaluate_perturbation's values are their
    eigenvalues."""
    from gncbench.flutter.analysis.simulate import closed_loop_matrices
    from gncbench.flutter.studies.robustness import perturbed_closed_loops, perturbed_plants
    from gncbench.flutter.studies.robustness.study import _plant_stack

    p = sample_perturbation(setup.model, case_rng(123, 3))
    ap, bu, cy, dyu = _plant_stack(setup, p)
    plants = perturbed_plants(setup, p)
    for i, (a, b, c, d) in enumerate(plants):
        assert np.array_equal(ap[i], a) and np.array_equal(bu[i], b)
        assert np.array_equal(cy[i], c) and dyu[i] == d
    got = evaluate_perturbation(setup, p)
    loops = perturbed_closed_loops(setup, p)
    for ctrl in setup.controllers:
        if ctrl.systems[0] is not None:
            stacked = closed_loop_matrices(ap, bu, cy, dyu, *(  # plant i with controller i
                np.concatenate([k[m] for k in ctrl.systems]) for m in range(4)))[0]
            for i, (a, b, c, d) in enumerate(plants):
                ref = closed_loop_matrices(a, b, c, d, *ctrl.systems[i])[0]
                assert ref.shape[0] == 1 and np.array_equal(stacked[i], ref[0])
        assert got[ctrl.name] == [float(np.linalg.eigvals(a).real.max())
                                  for a in loops[ctrl.name]]


@pytest.mark.slow
def test_worst_cases_replay_from_their_sample_stream(setup):
    res = run_robustness(12, seed=9, setup=setup, scheduler="serial", progress=False)
    for name in LINEAR:
        worst = res.worst[name]
        assert len(worst) == 5
        assert [w.max_real_eig for w in worst] == sorted((w.max_real_eig for w in worst),
                                                         reverse=True)
        w = worst[0]
        p = sample_perturbation(setup.model, case_rng(9, w.sample))
        assert p.as_dict() == w.perturbation
        j = DESIGN_POINTS.index(w.mach, w.q_psf)
        again = evaluate_perturbation(setup, p)[name]
        assert again[j] == w.max_real_eig and max(again) == w.max_real_eig
        for e in res.estimates[name]:
            assert e.n_stable == round(e.p_stable * e.n)
            assert e.ci_low <= e.p_stable <= e.ci_high
    # common random numbers: a sample is the same draw for every controller
    by_sample = {}
    for name in LINEAR:
        for w in res.worst[name]:
            assert by_sample.setdefault(w.sample, w.perturbation) == w.perturbation
    ns = res.worst_nominally_stable["lqg"]
    nominal_stable = {(e.mach, e.q_psf) for e in res.estimates["lqg"] if e.nominal_stable}
    assert all((w.mach, w.q_psf) in nominal_stable for w in ns)


@pytest.mark.slow
def test_first_samples_do_not_depend_on_the_sample_count(setup):
    from functools import partial

    from gncbench.flutter.studies.robustness import evaluate_sample
    from gncbench.sweep import run_sweep

    fn = partial(evaluate_sample, setup)
    a = run_sweep(fn, 3, seed=2, scheduler="serial", progress=False, name="t")
    b = run_sweep(fn, 6, seed=2, scheduler="serial", progress=False, name="t")
    assert json.dumps(a.values) == json.dumps(b.values[:3])
    assert a.values[0] != a.values[1]


@pytest.mark.slow
def test_serial_and_processes_are_bit_for_bit_equal(setup, tmp_path):
    from functools import partial

    from gncbench.flutter.studies.robustness import evaluate_sample
    from gncbench.sweep import run_sweep

    fn = partial(evaluate_sample, setup)
    s = run_sweep(fn, 6, seed=4, scheduler="serial", progress=False, name="t")
    p = run_sweep(fn, 6, seed=4, scheduler="processes", workers=2, chunk_size=2,
                  progress=False, name="t")
    assert p.backend == "processes" and p.ok
    assert json.dumps(s.values) == json.dumps(p.values)
    ra = run_robustness(6, seed=4, setup=setup, scheduler="serial", progress=False)
    rb = run_robustness(6, seed=4, setup=setup, scheduler="processes", workers=2,
                        progress=False, results_file=tmp_path / "r.jsonl")
    assert ra.estimates == rb.estimates and ra.worst == rb.worst
    # resume from the results file: nothing runs, same result
    rc = run_robustness(6, seed=4, setup=setup, scheduler="serial", progress=False,
                        results_file=tmp_path / "r.jsonl")
    assert rc.sweep["n_resumed"] == 6 and rc.estimates == ra.estimates


def test_bad_inputs_of_the_api(setup):
    with pytest.raises(InputError, match="samples"):
        run_robustness(0, setup=setup, scheduler="serial")
    with pytest.raises(InputError, match="controllers"):
        prepare_study(["lqg", "nonsense"])
    with pytest.raises(InputError, match="controllers"):
        prepare_study(["lqg", "lqg"])
    with pytest.raises(InputError, match="n_worst"):
        run_robustness(2, setup=setup, n_worst=-1, scheduler="serial")
    with pytest.raises(InputError, match="bogus"):
        run_robustness(2, setup=setup, bogus=1)
    with pytest.raises(InputError):
        prepare_study(["lqg"], points=[(0.5, 100.0)])


def test_points_subset_and_other_condition():
    st1 = prepare_study(["open-loop"], points=[FlightCondition(0.5, 100.0,
                                                               speed_of_sound_ftps=1100.0)])
    res = run_robustness(5, seed=0, setup=st1, scheduler="serial", progress=False)
    assert len(res.estimates["open-loop"]) == 1
    assert res.estimates["open-loop"][0].p_stable == 1.0


# --------------------------------------------------------------------------- CLI


@pytest.mark.slow
def test_cli_json_document(run_cli, tmp_path):
    out = tmp_path / "rob.json"
    status, stdout, _ = run_cli("flutter", "robustness", "--samples", "4", "--scheduler",
                                "serial", "--no-progress", "--controllers", "open-loop,lqg",
                                "--json", "--out", str(out), "--worst", "2")
    assert status == 0
    doc = json.loads(stdout)
    assert json.loads(out.read_text()) == doc
    assert doc["samples"] == 4 and doc["seed"] == 0
    assert set(doc["controllers"]) == {"open-loop", "lqg"}
    pts = doc["controllers"]["lqg"]["points"]
    assert len(pts) == 24
    assert set(pts[0]) >= {"mach", "q_psf", "p_stable", "ci_low", "ci_high", "n"}
    assert len(doc["controllers"]["lqg"]["worst"]) == 2
    assert set(doc["uncertainty"]) == set(UncertaintyModel().names())


@pytest.mark.parametrize(("args", "needle"), [
    (["--samples", "0"], "--samples"),
    (["--samples", "10000001"], "--samples"),
    (["--controllers", "lqg,bogus"], "--controllers"),
    (["--worst", "101"], "--worst"),
    (["--match-flutter-data", "1.5"], "--match-flutter-data"),
    (["--results", "/proc/no/such/dir/r.jsonl"], "--results"),
    (["--out", "/proc/no/such/dir/r.json"], "--out"),
])
def test_cli_bad_input_exits_2_with_one_line(run_cli, args, needle, tmp_path):
    status, stdout, stderr = run_cli("flutter", "robustness", "--scheduler", "serial",
                                     "--no-progress", *args)
    assert status == 2
    assert stdout == ""
    lines = [ln for ln in stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and needle in lines[0]


@pytest.mark.slow
def test_cli_unreachable_scheduler_fails_within_the_timeout(run_cli, tmp_path):
    import time

    res = tmp_path / "r.jsonl"
    t0 = time.perf_counter()
    status, stdout, stderr = run_cli("flutter", "robustness", "--samples", "3",
                                     "--controllers", "open-loop",
                                     "--scheduler", "tcp://127.0.0.1:1", "--connect-timeout",
                                     "1", "--results", str(res), "--no-progress")
    assert status == 2 and stdout == ""
    assert "--scheduler" in stderr and "timeout of 1 s" in stderr
    assert time.perf_counter() - t0 < 20
    assert not res.exists()


@pytest.mark.slow
def test_fuzzy_nominal_follows_its_frozen_gain_loops():
    """The fuzzy law's value: the largest real part over its Kfuzz interval (coarse grid
    refined at its maximum) with the sign of the exact test. Recomputed one frozen-gain loop
    at a time with the law's own systems and the evaluation's interconnection: its sign is
    the grid's verdict, and where the grid's maximum sits at an end of the range (these
    points) it is that maximum."""
    from gncbench.flutter.controllers.law import siso
    from gncbench.flutter.evaluation.evaluate import closed_loop_max_real_eig
    from gncbench.flutter.evaluation.registry import CONTROLLER_NAMES
    from gncbench.flutter.model.plant import plant

    assert "fuzzy" in CONTROLLER_NAMES  # a missing controller is a failure, not a skip
    pts = [DESIGN_POINTS.lookup(0.77, 225), DESIGN_POINTS.lookup(0.6, 150),
           DESIGN_POINTS.lookup(0.5, 100)]
    st1 = prepare_study(["fuzzy"], points=pts)
    fz = st1.controllers[0]
    assert fz.frozen and fz.systems[0][0].shape[0] > 1 and fz.rank_one is not None
    nominal = evaluate_perturbation(st1, Perturbation())["fuzzy"]
    law = build_controller("fuzzy")
    for pt, got in zip(pts, nominal, strict=True):
        g = siso(plant(pt))
        vals = [closed_loop_max_real_eig(g, k) for k in law.systems_at(pt, g)]
        assert (got < 0.0) == (max(vals) < 0.0)
        if int(np.argmax(vals)) in (0, len(vals) - 1):
            assert got == pytest.approx(max(vals), abs=1e-9)


@pytest.mark.slow
def test_dask_cluster_gives_the_serial_result(setup):
    import logging

    import distributed  # in the test extra: a missing one is a failure, not a skip

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=":0",
                                  silence_logs=logging.ERROR) as cl:
        d = run_robustness(5, seed=8, setup=setup, scheduler=cl.scheduler_address,
                           progress=False)
    s = run_robustness(5, seed=8, setup=setup, scheduler="serial", progress=False)
    assert d.sweep["backend"] == "dask"
    assert d.estimates == s.estimates and d.worst == s.worst


@pytest.mark.slow
def test_monotone_in_lift_slope_and_structural_damping(setup):
    """Physics: more lift slope lowers the flutter pressure (the flutter mode's real part at
    a fixed q grows); more pitch damping damps it."""
    j = DESIGN_POINTS.index(0.77, 175)
    lift = [evaluate_perturbation(setup, Perturbation(lift_curve_slope=e))["open-loop"][j]
            for e in np.linspace(-0.08, 0.08, 9)]
    damp = [evaluate_perturbation(setup, Perturbation(damping_pitch=z))["open-loop"][j]
            for z in np.linspace(-0.0005, 0.0005, 7)]
    assert np.all(np.diff(lift) > 0) and np.all(np.diff(damp) < 0)


@pytest.mark.slow
def test_sensitivity_signs_follow_the_coalescence_physics_for_the_open_loop(setup):
    """Open-loop flutter is a plunge-pitch coalescence: whatever brings the two frequencies
    together (more lift, lift further forward of the mid-chord axis, a higher plunge or a
    lower pitch frequency) raises the largest real part; pitch damping lowers it. The two
    aerodynamic-stiffness parameters rank first (measured 0.46 and -0.53 with 80 samples)."""
    res = run_robustness(80, seed=1, setup=setup, scheduler="serial", progress=False)
    sens = res.sensitivity["open-loop"]
    assert set(sens) == set(UncertaintyModel().names())
    assert sens["lift_curve_slope"] > 0.3
    assert sens["aerodynamic_centre"] < -0.3
    assert sens["plunge_frequency"] > 0.1 and sens["pitch_frequency"] < -0.1
    assert sens["damping_pitch"] < 0.0
    top2 = sorted(sens, key=lambda n: abs(sens[n]), reverse=True)[:2]
    assert set(top2) == {"lift_curve_slope", "aerodynamic_centre"}
    assert all(-1.0 <= v <= 1.0 for v in sens.values())


@pytest.mark.slow
def test_flutter_data_filter_keeps_only_draws_that_bracket_the_measured_flutter(setup):
    """Accepted draws reproduce every measured flutter pressure within the tolerance, checked
    with the boundary solver on the perturbed wing (centre shift switched off so that the
    solver, which does not know the hook, sees the same plant)."""
    from gncbench.flutter.analysis.calibration import load_flutter_data
    from gncbench.flutter.studies.robustness import FlutterDataFilter, matches_flutter_data

    assert matches_flutter_data(Perturbation(), 0.10)       # the calibrated model: 4 %
    assert not matches_flutter_data(Perturbation(), 0.02)
    model = dataclasses.replace(UncertaintyModel(),
                                aerodynamic_centre=UncertaintyModel().aerodynamic_centre
                                .scaled(0.0))
    st2 = prepare_study(["open-loop"], model=model, data_filter=FlutterDataFilter(0.08))
    res = run_robustness(6, seed=13, setup=st2, scheduler="serial", progress=False)
    assert res.n_failed == 0 and 0 < res.diagnostics["acceptance"] < 1
    for w in res.worst["open-loop"]:
        wing = perturbed_wing(Perturbation(**w.perturbation))
        for m in load_flutter_data():
            qf = flutter_boundary(m.mach, speed_of_sound_ftps=m.speed_of_sound_ftps,
                                  wing=wing).q_psf
            assert abs(qf / m.q_psf - 1.0) < 0.08
    # a filter added to a setup built without one uses the packaged points (not none), and
    # the changed setup gets its own digest (a results file of the old study is refused)
    st_f = dataclasses.replace(setup, data_filter=FlutterDataFilter(1e-4))
    assert st_f.measured == st2.measured and len(st_f.measured) == 5
    assert st_f.digest != setup.digest
    assert dataclasses.replace(setup).digest == setup.digest
    # an impossible tolerance makes every sample fail: a study with no valid sample has no
    # result (an error naming the failures, never a table of NaN)
    st3 = dataclasses.replace(st2, data_filter=FlutterDataFilter(1e-4, max_draws=3))
    with pytest.raises(ConvergenceError) as exc:
        run_robustness(2, seed=13, setup=st3, scheduler="serial", progress=False)
    assert exc.value.diagnostics["n_failed"] == 2
    assert "ConvergenceError" in exc.value.diagnostics["failures"][0]
