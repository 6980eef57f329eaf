"""Design checks of the fuzzy controllers (gncbench.flutter.evaluation.fuzzy_diagnostics) and the
CLI.

Every number is checked against a computation that does not share the module's code path:
disk margins against SLICOT's H-infinity norm (margins.loop_margins), the compensator's
eigenvalues and gain against python-control's state-space objects, the simulated records
against the sweep, and the verdicts against a halved RK4 step.
"""

from __future__ import annotations

import dataclasses
import json
import math

import control
import numpy as np
import pytest

from gncbench.errors import InputError
from gncbench.flutter.analysis.margins import loop_margins
from gncbench.flutter.controllers.fuzzy.controller import Eq9Gains, flutter_frequency
from gncbench.flutter.controllers.fuzzy.rules import Table1Parameters, table1_system
from gncbench.flutter.controllers.fuzzy.simulate import RK4_MAX_STEP_S
from gncbench.flutter.controllers.fuzzy.tuning import (
    DESIGNS,
    build_fuzzy_controller,
    shipped_design,
    tuned_controller,
)
from gncbench.flutter.controllers.law import siso
from gncbench.flutter.evaluation.fuzzy_diagnostics import (
    CHECK_KEYS,
    DISK_MARGIN_MIN,
    FLAP_LIMIT_DEG,
    RK4_REAL_AXIS_BOUND,
    DesignCheck,
    diagnose,
    flat_bounds,
    frozen_disk_margins,
    rk4_amplification,
    saturation_fraction,
    tracking_error,
)
from gncbench.flutter.evaluation.fuzzy_sweep import sweep
from gncbench.flutter.model.conditions import DESIGN_POINTS
from gncbench.flutter.model.plant import plant
from gncbench.fuzzy import Gaussian, InputVariable, PiecewiseLinear, Triangular

MQ = DESIGN_POINTS.max_q_point

# A degenerate design, kept here as a fixed case (not a shipped design): Eq. (9) gains and
# membership functions tuned for the decay rate at max q only, without a margin, an authority
# bound or a scale on the membership sets.
DEGENERATE_GAINS = Eq9Gains(k1=5.7103325617919864, k2=10.017173389297676,
                            k3=-0.5251439610942448, k4=0.85)
DEGENERATE_PARAMS = Table1Parameters(
    x2_small=6.256549585847231e-06, x2_large=2.0946190641429264e-05,
    x2_max=8.378476256571706e-05, x4_small=0.12347388621961812, x4_large=0.3985927104524736,
    x4_max=1.5943708418098943,
    k_centres=(0.035841003347721515, 0.27688075251079114, 0.5179205016738607,
               0.7589602508369304, 1.0))


@pytest.fixture(scope="module")
def degenerate():
    return build_fuzzy_controller(DEGENERATE_GAINS, DEGENERATE_PARAMS, plant(MQ))


@pytest.fixture(scope="module")
def degenerate_diag(degenerate):
    return diagnose(degenerate, design="degenerate", points=[DESIGN_POINTS.lookup(0.5, 100.0),
                                                            MQ])


# --------------------------------------------------------------------------- pieces


def test_flat_bounds_of_the_table1_partitions_and_others():
    p = Table1Parameters()
    fis = table1_system(p)
    assert flat_bounds(fis.inputs[0]) == (-p.x2_large, p.x2_large)
    assert flat_bounds(fis.inputs[1]) == (-p.x4_large, p.x4_large)
    # a shoulder beyond the universe: the clipping at the universe makes the surface flat
    var = InputVariable("x", -1.0, 1.0, (("lo", PiecewiseLinear(((-3.0, 1.0), (0.0, 0.0)))),
                                         ("hi", Triangular(0.0, 0.5, 0.8))))
    assert flat_bounds(var) == (-1.0, 0.8)
    # a Gaussian never becomes constant: only the universe's clipping
    g = InputVariable("x", -2.0, 3.0, (("g", Gaussian(0.0, 0.1)),))
    assert flat_bounds(g) == (-2.0, 3.0)


def test_saturation_and_tracking_on_known_records():
    x = np.array([-3.0, -1.0, 0.0, 1.0, 1.0000001, 5.0])
    assert saturation_fraction(x, (-1.0, 1.0)) == pytest.approx(3 / 6)  # strictly outside
    t = np.linspace(0, 1, 1001)
    s = np.sin(2 * np.pi * 5 * t)
    assert tracking_error(s, s) == 0.0
    assert tracking_error(0.0 * s, s) == pytest.approx(1.0)        # "estimates" all zero
    assert tracking_error(s + 0.5 * s, s) == pytest.approx(0.5)
    assert tracking_error(s, 0 * s) == math.inf
    with pytest.raises(InputError):
        tracking_error(s[:3], s)
    with pytest.raises(InputError):
        saturation_fraction([], (0.0, 1.0))


def test_rk4_amplification_and_its_real_axis_bound():
    """|R(-2.7853)| = 1 on the real axis; the region does not contain the half-disc of that
    radius (at 123 deg |R| > 1), which is why the check also tests every eigenvalue."""
    assert rk4_amplification(-RK4_REAL_AXIS_BOUND) == pytest.approx(1.0, abs=1e-12)
    assert rk4_amplification(-2.7) < 1.0 < rk4_amplification(-2.9)
    assert rk4_amplification(2.7 * np.exp(1j * np.radians(123.0))) > 1.05
    assert rk4_amplification(2.7j) < 1.0
    z = -0.3 + 0.2j  # the exact polynomial
    assert rk4_amplification(z) == pytest.approx(abs(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24))


def test_design_check_judges_each_relation():
    assert DesignCheck.judge("a", "x", 1.0, "<", 2.0).passed
    assert not DesignCheck.judge("a", "x", 2.0, "<", 2.0).passed
    assert DesignCheck.judge("a", "x", 2.0, "<=", 2.0).passed
    assert DesignCheck.judge("a", "x", 2.0, ">=", 2.0).passed
    assert not DesignCheck.judge("a", "x", math.nan, ">=", 2.0).passed
    with pytest.raises(InputError):
        DesignCheck.judge("a", "x", 1.0, "==", 1.0)


# --------------------------------------------------------------------------- disk margins


@pytest.mark.slow
def test_frozen_disk_margins_agree_with_slicot(degenerate):
    """Against margins.loop_margins (python-control's linfnorm, SLICOT AB13DD, rtol 1e-10) on
    the frozen controllers as python-control objects: at max q over the whole range, and at
    a point where every frozen loop is unstable (then 0, decided by the eigenvalues of
    control.feedback)."""
    ps = siso(plant(MQ))
    ks = degenerate.frozen_gains(9)
    fast = frozen_disk_margins(degenerate, ps, ks)
    ref = [loop_margins(ps, degenerate.frozen(float(k))).disk_margin for k in ks]
    np.testing.assert_allclose(fast, ref, rtol=1e-8)
    p_low = siso(plant(DESIGN_POINTS.lookup(0.5, 100.0)))
    unstable = [np.linalg.eigvals(control.feedback(p_low, degenerate.frozen(float(k)),
                                                   sign=1).A).real.max() > 0 for k in ks]
    np.testing.assert_array_equal(frozen_disk_margins(degenerate, p_low, ks) == 0.0, unstable)


def test_frozen_disk_margins_on_a_stable_loop_everywhere():
    """A second controller (other gains, the loop stable at a low-q point, open-loop
    stable): the margins agree with SLICOT there too."""
    cond = DESIGN_POINTS.lookup(0.77, 100.0)
    pl = plant(cond)
    ps = siso(pl)
    gains = dataclasses.replace(DEGENERATE_GAINS, k3=-0.02)
    ctrl = build_fuzzy_controller(gains, DEGENERATE_PARAMS, plant(MQ))
    ks = ctrl.frozen_gains(5)
    stable = [np.linalg.eigvals(control.feedback(ps, ctrl.frozen(float(k)), sign=1).A)
              .real.max() < 0 for k in ks]
    assert all(stable)
    ref = [loop_margins(ps, ctrl.frozen(float(k))).disk_margin for k in ks]
    np.testing.assert_allclose(frozen_disk_margins(ctrl, pl, ks), ref, rtol=1e-8)


# --------------------------------------------------------------------------- diagnose


@pytest.mark.slow
def test_degenerate_design_is_visible_at_a_glance(degenerate_diag):
    """The issue's measurements of the degenerate design, each read off one check:
    compensator unstable up to +114.5 1/s, disk margin 0.030 at max q, peak command 17.7 deg
    at 1 ms, x2hat on the flat part 86 % of the time, RMS error of x2hat 1.85 times the
    pitch, 5 of 14 checks passing. Each value to half a unit of the digits
    docs/flutter_fuzzy.md gives it (tests/test_docs_number_coverage.py reads them here)."""
    d = degenerate_diag
    assert tuple(c.key for c in d.checks) == CHECK_KEYS
    assert not d.all_pass
    c = {k: d.check(k) for k in CHECK_KEYS}
    assert c["max_q_stable"].passed
    assert c["max_q_stable"].value == pytest.approx(-0.051, abs=5e-4)
    assert not c["compensator_stable"].passed
    assert c["compensator_stable"].value == pytest.approx(114.5, abs=0.05)
    assert not c["disk_margin_max_q"].passed
    assert c["disk_margin_max_q"].value == pytest.approx(0.030, abs=5e-4)
    assert c["disk_margin_max_q"].value < DISK_MARGIN_MIN
    assert not c["peak_command"].passed
    assert c["peak_command"].value == pytest.approx(17.7, abs=0.05) and FLAP_LIMIT_DEG == 12.0
    assert c["saturation_x2hat_disturbance"].value == pytest.approx(0.86, abs=0.005)
    assert not c["saturation_x2hat_disturbance"].passed
    assert c["tracking_x2hat_disturbance"].value == pytest.approx(1.85, abs=0.005)
    assert not c["tracking_x2hat_disturbance"].passed
    assert sum(x.passed for x in d.checks) == 5 and len(d.checks) == 14
    assert c["rk4_step"].passed and d.rk4_step_s == RK4_MAX_STEP_S
    # the unstable low-q point: no margin
    assert d.points[0].frozen_max_real > 0 and d.points[0].disk_margin_min == 0.0
    doc = json.loads(json.dumps(d.to_json()))
    assert [x["key"] for x in doc["checks"]] == list(CHECK_KEYS)
    assert doc["all_pass"] is False and len(doc["points"]) == 2


@pytest.mark.slow
def test_diagnostics_against_independent_computations(degenerate, degenerate_diag):
    d = degenerate_diag
    ks = degenerate.frozen_gains(d.n_frozen)
    # the compensator's own eigenvalues, from the python-control objects
    comp = [np.linalg.eigvals(degenerate.frozen(float(k)).A).real.max() for k in ks]
    assert d.compensator_max_real == pytest.approx(max(comp), abs=1e-9)
    # |K(j w_f)| at the ends, by python-control's frequency response
    pm = plant(MQ)
    wf = flutter_frequency(pm)
    g = [abs(control.evalfr(degenerate.frozen(k), 1j * wf)) for k in degenerate.k_range]
    assert (d.gain_at_k_min, d.gain_at_k_max) == pytest.approx(tuple(g), rel=1e-10)
    assert d.influence == pytest.approx(max(g) / min(g), rel=1e-10)
    # the least-damped mode at the ends, from control.feedback
    for k, mode in zip(degenerate.k_range, (d.least_damped_k_min, d.least_damped_k_max),
                       strict=True):
        lam = np.linalg.eigvals(control.feedback(siso(pm), degenerate.frozen(k), sign=1).A)
        zeta = -lam.real / np.abs(lam)
        assert mode.damping == pytest.approx(zeta.min(), abs=1e-9)
    # the flat part of the surface is where the Table 1 shoulders saturate
    assert d.flat_x2hat == (-DEGENERATE_PARAMS.x2_large, DEGENERATE_PARAMS.x2_large)
    assert d.flat_x4hat == (-DEGENERATE_PARAMS.x4_large, DEGENERATE_PARAMS.x4_large)
    # the disturbance record is the sweep's (same initial state, step and sampling)
    sw = sweep(degenerate, [MQ], decay_seconds=3.0)
    assert d.disturbance.peak_command_deg == pytest.approx(
        math.degrees(sw.points[0].initial_peak_si[4]), rel=1e-12)
    assert d.disturbance.kfuzz_range[0] >= sw.points[0].kfuzz_range[0] - 1e-12
    # the fastest eigenvalue over the points and gains
    fastest = max(np.abs(np.linalg.eigvals(control.feedback(
        siso(plant(c)), degenerate.frozen(float(k)), sign=1).A)).max()
        for c in (DESIGN_POINTS.lookup(0.5, 100.0), MQ) for k in ks)
    assert d.fastest_rad_s == pytest.approx(fastest, rel=1e-9)
    assert d.check("rk4_step").value == pytest.approx(fastest * RK4_MAX_STEP_S, rel=1e-9)


@pytest.mark.slow
def test_saturation_check_passes_when_the_universes_fit_the_estimates(degenerate):
    """The same gains with membership sets scaled to a degree of pitch and tens of degrees
    per second: the estimates stay on the sloped part of the surface, the saturation checks
    pass (the check can pass as well as fail)."""
    wide = Table1Parameters(x2_small=0.01, x2_large=0.03, x2_max=0.12, x4_small=1.0,
                            x4_large=3.0, x4_max=12.0, k_centres=DEGENERATE_PARAMS.k_centres)
    ctrl = build_fuzzy_controller(DEGENERATE_GAINS, wide, plant(MQ),
                                  observer=degenerate.observer)
    d = diagnose(ctrl, points=[MQ])
    for key in ("saturation_x2hat_disturbance", "saturation_x2hat_turbulence",
                "saturation_x4hat_turbulence"):
        assert d.check(key).passed and d.check(key).value < 0.2, key


def test_diagnose_bad_inputs(degenerate):
    with pytest.raises(InputError, match="max_step_s"):
        diagnose(degenerate, points=[MQ], max_step_s=0.0)
    with pytest.raises(InputError, match="points"):
        diagnose(degenerate, points=[])
    with pytest.raises(InputError, match="n_frozen"):
        diagnose(degenerate, points=[MQ], n_frozen=1)
    with pytest.raises(InputError, match="kfuzz"):
        from gncbench.flutter.controllers.fuzzy.controller import ConstantKfuzz

        diagnose(dataclasses.replace(degenerate, kfuzz=ConstantKfuzz(0.5)), points=[MQ])


@pytest.mark.slow
@pytest.mark.parametrize("design", DESIGNS)
def test_verdicts_do_not_change_when_the_rk4_step_is_halved(design, quick_fuzzy_study):
    """At every point the sweep's verdict (frozen-stable, decays, bounded) and every design
    check's PASS/FAIL are the same at the 1 ms step and at 0.5 ms. The RK4-step check itself
    depends on the step: it must pass at both (at the halved step |lambda| h halves).

    The 1 ms sweep and checks are those of the session's fuzzy study (the quick reproduction's
    ``flutter_fuzzy`` section: ``sweep`` and ``diagnose`` of the same controller at the 24
    points and the default step); the 0.5 ms ones are computed here."""
    study = quick_fuzzy_study.design(design)
    ctrl = tuned_controller(plant(MQ), design=design)
    assert study.controller.gains == ctrl.gains and len(study.sweep.points) == 24
    assert len(study.diagnostics.points) == 24
    runs = {RK4_MAX_STEP_S: (study.sweep, study.diagnostics)}
    h = RK4_MAX_STEP_S / 2
    runs[h] = (sweep(ctrl, max_step_s=h), diagnose(ctrl, design=design, max_step_s=h))
    verdicts = {}
    for step, (sw, d) in runs.items():
        assert sw.diagnostics["rk4_step_s"]["initial"] == pytest.approx(step)
        assert d.rk4_step_s == pytest.approx(step) and d.check("rk4_step").passed
        verdicts[step] = ([(p.frozen_stable, p.decays, p.turbulence_bounded) for p in sw.points],
                          {c.key: c.passed for c in d.checks if c.key != "rk4_step"})
    assert verdicts[RK4_MAX_STEP_S] == verdicts[h]


# --------------------------------------------------------------------------- CLI


@pytest.mark.slow
def test_cli_prints_the_checks_first_and_json_carries_them(fuzzy_evaluate_json):
    status, out, err = fuzzy_evaluate_json  # run once for the session (tests/conftest.py)
    assert status == 0, err
    doc = json.loads(out)
    diag = doc["diagnostics"]
    assert diag["design"] == "max-q" == doc["design"]
    assert [c["key"] for c in diag["checks"]] == list(CHECK_KEYS)
    for c in diag["checks"]:  # PASS/FAIL follows value and limit
        v, lim = c["value"], c["limit"]
        want = {"<": v < lim, "<=": v <= lim, ">=": v >= lim}[c["relation"]]
        if c["key"] != "rk4_step":
            assert c["passed"] == want, c
    assert len(diag["points"]) == len(doc["points"]) == 24
    for p, q in zip(doc["points"], diag["points"], strict=True):
        assert p["disk_margin"] == q["disk_margin_min"]
        assert q["frozen_max_real"] == pytest.approx(p["max_real_eig"], abs=1e-9)
    mq = next(p for p in diag["points"] if (p["mach"], p["q_psf"]) == (0.77, 225.0))
    assert mq["disk_margin_min"] == pytest.approx(diag["disk_margin_max_q"], rel=1e-12)


@pytest.mark.slow
def test_cli_text_of_the_envelope_design(documented_run):
    res = documented_run(("gncbench", "flutter", "evaluate", "--controller", "fuzzy-envelope"))
    status, out, err = res.status, res.stdout, res.stderr  # the README's line, run once
    assert status == 0 and not res.warnings, err
    lines = out.splitlines()
    assert lines[0].startswith("design checks of the envelope design: ")
    body = lines[1:1 + len(CHECK_KEYS)]
    assert [ln.split()[1] for ln in body] == list(CHECK_KEYS)
    assert all(ln.split()[0] in ("PASS", "FAIL") for ln in body)
    assert "stable at " in out and "diagnostics (" in out and "influence R = " in out
    assert shipped_design("envelope") is not None
