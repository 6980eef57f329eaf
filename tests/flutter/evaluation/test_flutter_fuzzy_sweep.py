"""24-point sweep of the fuzzy controller, its evaluation hooks, the CLI and the report section."""

from __future__ import annotations

import json
import math

import control
import numpy as np
import pytest

from gncbench.errors import InputError
from gncbench.flutter.analysis.simulate import DEFAULT_GUST
from gncbench.flutter.controllers.fuzzy.loop import affine_closed_loop
from gncbench.flutter.controllers.fuzzy.tuning import TUNED, tuned_controller
from gncbench.flutter.controllers.law import INITIAL_RESPONSE_DT, INITIAL_RESPONSE_SECONDS
from gncbench.flutter.evaluation.evaluate import evaluate_point
from gncbench.flutter.evaluation.fuzzy_sweep import fuzzy_law, sweep
from gncbench.flutter.evaluation.registry import CONTROLLER_NAMES, build_controller
from gncbench.flutter.model.conditions import DESIGN_POINTS
from gncbench.flutter.model.plant import plant


def _frozen_max_real_by_feedback(ctrl, p, gains) -> float:
    """Largest real part over the frozen gains with python-control's own interconnection
    (positive feedback u = K y), independent of the sweep's affine loop and its verdict."""
    import control

    return max(float(np.linalg.eigvals(control.feedback(p, ctrl.frozen(float(k)), sign=1).A)
                     .real.max()) for k in gains)


@pytest.fixture(scope="module")
def ctrl():
    return tuned_controller(plant(DESIGN_POINTS.max_q_point))


@pytest.fixture(scope="module")
def two_points():
    return [DESIGN_POINTS.lookup(0.77, 175.0), DESIGN_POINTS.max_q_point]


@pytest.fixture(scope="module")
def sw(ctrl, two_points):
    return sweep(ctrl, two_points)


@pytest.mark.slow
def test_design_point_is_stable_decays_and_bounded(sw) -> None:
    p = sw.points[-1]
    assert p.frozen_stable and p.frozen_max_real < -0.05
    assert p.decays and p.decay_ratio < 0.5
    assert p.turbulence_bounded
    assert sw.y_initial[-1][1, 0] == pytest.approx(math.radians(1.0), rel=1e-12)  # 1 deg start
    assert p.initial_peak_si[1] >= math.radians(1.0)
    lo, hi = p.kfuzz_range
    assert TUNED.params.k_centres[0] < lo < hi <= 1.0


@pytest.mark.slow
def test_turbulence_rms_agrees_with_frozen_lyapunov(ctrl, sw, two_points) -> None:
    """The loop in sigma_w = 1 ft/s turbulence stays near the origin, where Kfuzz is nearly
    constant: where the frozen-gain loop at Kfuzz(0, 0) is stable, the nonlinear sample RMS
    must be near its stationary RMS (the 10 s record has a sampling error of tens of percent
    for the low-frequency plunge; pitch is tighter). Where that loop is unstable (decided here
    from python-control's interconnection, not from the sweep) there is no stationary RMS: it
    must be reported as nan, and the record must not be called bounded."""
    k0 = float(ctrl.kfuzz(0.0, 0.0))
    n_stationary = 0
    for p, cond in zip(sw.points, two_points, strict=True):
        stable_at_k0 = _frozen_max_real_by_feedback(ctrl, plant(cond), [k0]) < 0
        if stable_at_k0:
            n_stationary += 1
            ratio = p.turbulence_rms_si[1] / p.frozen_lyapunov_rms_si[1]
            assert 0.5 < ratio < 2.5, (p.mach, p.q_psf, ratio)
        else:
            assert np.all(np.isnan(p.frozen_lyapunov_rms_si)), (p.mach, p.q_psf)
            assert not p.turbulence_bounded, (p.mach, p.q_psf)
    assert n_stationary >= 1  # the max-q point: the comparison is made


@pytest.mark.slow
def test_law_hooks_reproduce_the_sweep(ctrl, sw, two_points) -> None:
    law = fuzzy_law(ctrl, n_frozen=41)
    cond = two_points[-1]
    pg = plant(cond, gust=True)
    ir = law.simulate_initial(cond, pg, math.radians(1.0), INITIAL_RESPONSE_SECONDS,
                              INITIAL_RESPONSE_DT)
    np.testing.assert_allclose(ir.y, sw.y_initial[-1], rtol=1e-12, atol=1e-15)
    rms, peak = law.simulate_turbulence(cond, pg, DEFAULT_GUST)
    np.testing.assert_allclose(rms, sw.points[-1].turbulence_rms_si, rtol=1e-12)
    np.testing.assert_allclose(peak, sw.points[-1].turbulence_peak_si, rtol=1e-12)
    res = evaluate_point(law, cond, pg, margins=False)
    assert res.stable
    assert res.max_real_eig == pytest.approx(sw.points[-1].frozen_max_real, abs=1e-9)
    assert res.initial.peak_u_deg == pytest.approx(
        math.degrees(sw.points[-1].initial_peak_si[4]), rel=1e-12)


def test_registered_as_fuzzy() -> None:
    assert "fuzzy" in CONTROLLER_NAMES
    law = build_controller("fuzzy")
    # full-order observer of the plant + x9, x10
    assert law.name == "fuzzy" and law.order == plant(DESIGN_POINTS.max_q_point).nstates + 2
    with pytest.raises(InputError, match="order"):
        build_controller("fuzzy", order=6)


@pytest.mark.slow
def test_frozen_max_real_independent_of_interconnection(ctrl, sw, two_points) -> None:
    """Largest real part over the frozen range with python-control's own feedback."""
    worst = _frozen_max_real_by_feedback(ctrl, plant(two_points[0]), ctrl.frozen_gains(41))
    assert worst == pytest.approx(sw.points[0].frozen_max_real, abs=1e-8)


@pytest.mark.slow
def test_unstable_point_is_reported_not_hidden(ctrl) -> None:
    """At Mach 0.50, 225 psf (above the open-loop flutter boundary) some frozen gain of the
    max-q design leaves the loop unstable (+0.33 1/s, the record of
    ``gncbench/data/fuzzy_maxq.json``): the sweep must say so, and not call the point stable."""
    cond = DESIGN_POINTS.lookup(0.5, 225.0)
    assert np.linalg.eigvals(plant(cond).A).real.max() > 0  # open-loop unstable
    s = sweep(ctrl, [cond], decay_seconds=4.0)
    p = s.points[0]
    assert not p.frozen_stable and p.frozen_max_real > 0.1
    assert not s.all_stable


def test_sweep_bad_inputs(ctrl) -> None:
    with pytest.raises(InputError, match="points"):
        sweep(ctrl, [])
    for bad in (1.0, 2.0, 2.9, float("nan")):  # at least the 2 s metrics + the 1 s decay window
        with pytest.raises(InputError, match="decay_seconds"):
            sweep(ctrl, [DESIGN_POINTS.max_q_point], decay_seconds=bad)


def test_affine_loop_rejects_plant_without_gust(ctrl) -> None:
    with pytest.raises(InputError):
        affine_closed_loop(ctrl, plant(DESIGN_POINTS.max_q_point), gust=DEFAULT_GUST,
                           airspeed_mps=80.0)


@pytest.mark.slow
def test_cli_evaluate_fuzzy(run_cli, fuzzy_evaluate_json) -> None:
    status, out, err = run_cli("flutter", "evaluate", "--help")
    assert status == 0, f"the evaluate command is missing: {err}"  # a failure, not a skip
    status, out, err = fuzzy_evaluate_json  # run once for the session (tests/conftest.py)
    assert status == 0, err
    doc = json.loads(out)
    n = plant(DESIGN_POINTS.max_q_point).nstates
    assert doc["controller"] == "fuzzy" and doc["order"] == n + 2
    assert len(doc["points"]) == 24
    mq = next(p for p in doc["points"] if p["mach"] == 0.77 and p["q_psf"] == 225.0)
    assert mq["stable"] and mq["max_real_eig"] < 0


@pytest.mark.slow
def test_report_section(quick_report, quick_sections) -> None:
    """The section as built in the session's ``reproduce --quick`` (tests/conftest.py; the
    section has no quick setting: it is the section of the full reproduction)."""
    import inspect

    from gncbench.report import flutter_fuzzy_section

    assert "ctx.quick" not in inspect.getsource(flutter_fuzzy_section)
    sec = quick_sections["flutter_fuzzy"].section
    assert sec.key == "flutter_fuzzy"
    assert len(sec.figures) == 4
    for f in sec.figures:
        assert (quick_report / f.relpath).stat().st_size > 1000
    r = sec.results
    assert len(r["points"]) == 24
    assert r["n_stable"] == sum(p["stable"] for p in r["points"])
    assert set(r["designs"]) == {"max-q", "envelope"}
    json.dumps(r)
    # The verdicts are checked against computations that do not trust the sweep: frozen-gain
    # and linear closed-loop eigenvalues from python-control's own interconnection. The max-q
    # design of gncbench/data/fuzzy_maxq.json is frozen-gain stable at 19 of 24 points (the
    # pinned degenerate case is in test_flutter_fuzzy_diagnostics.py).
    import dataclasses

    from gncbench.flutter.controllers.fuzzy.controller import NOTE_GAINS, flutter_frequency
    from gncbench.flutter.controllers.fuzzy.tuning import REQUIRED_DECAY_RATE
    from gncbench.flutter.evaluation.fuzzy_diagnostics import (
        CHECK_KEYS,
        INFLUENCE_MIN,
        TRACKING_MAX,
    )
    from gncbench.flutter.studies.fuzzy import RESEMBLANCE_FACTOR

    ctrl = tuned_controller(plant(DESIGN_POINTS.max_q_point))
    red = build_controller("reduced")
    gains = ctrl.frozen_gains(41)
    frozen_max, red_max = {}, {}
    for cond in DESIGN_POINTS:
        key = (cond.mach, cond.q_psf)
        pl = plant(cond)
        frozen_max[key] = _frozen_max_real_by_feedback(ctrl, pl, gains)
        k_red = red.linear_at(cond, pl)
        red_max[key] = float(np.linalg.eigvals(control.feedback(pl, k_red, sign=1).A)
                             .real.max())
    by_key = {(p["mach"], p["q_psf"]): p for p in r["points"]}
    assert set(by_key) == set(frozen_max)
    for key, p in by_key.items():
        assert p["frozen_max_real"] == pytest.approx(frozen_max[key], abs=1e-8), key
        assert p["reduced_max_real_eig"] == pytest.approx(red_max[key], abs=1e-8), key
    # claim 1, judged on the max-q design: stable = frozen-stable (and decaying, bounded)
    stable = {k for k, p in by_key.items() if p["stable"]}
    frozen_stable = {k for k, v in frozen_max.items() if v < 0}
    assert stable <= frozen_stable and len(stable) == r["n_stable"]
    assert {k for k in frozen_stable if by_key[k]["decay_ratio"] < 1
            and by_key[k]["turbulence_bounded"]} == stable
    assert len(stable) == 19 and (0.77, 225.0) in stable
    assert r["worst_frozen_max_real"] == pytest.approx(max(frozen_max.values()), abs=1e-8)
    assert sec.claims[0].verdict == ("holds" if len(frozen_stable & stable) == 24 else "fails")
    assert f"the max-q design stabilises {len(stable)} of 24" in sec.claims[0].evidence
    red_stable = {k for k, v in red_max.items() if v < 0}
    assert {k for k, p in by_key.items() if p["reduced_stable"]} == red_stable
    assert r["n_reduced_stable"] == len(red_stable)
    # claim 2, on both designs: the ratios are those of the per-point values at the points
    # where both are stable, and the verdict follows them
    per = []
    for name, d in r["designs"].items():
        pts = {(p["mach"], p["q_psf"]): p for p in d["points"]}
        both = [k for k in pts if pts[k]["stable"] and k in red_stable]
        assert d["n_both_stable"] == len(both)
        np.testing.assert_allclose(
            d["ratio_rms_pitch"],
            [pts[k]["rms_pitch_deg"] / pts[k]["reduced_rms_pitch_deg"] for k in both],
            rtol=1e-12)
        np.testing.assert_allclose(
            d["ratio_peak_u"],
            [pts[k]["peak_u_deg"] / pts[k]["reduced_peak_u_deg"] for k in both], rtol=1e-12)
        f = RESEMBLANCE_FACTOR
        within = [1 / f <= a <= f and 1 / f <= b <= f
                  for a, b in zip(d["ratio_rms_pitch"], d["ratio_peak_u"], strict=True)]
        per.append("not checked" if not both else "holds" if all(within) and len(both) == 24
                   else "partly" if any(within) else "fails")
        assert sec.claims[1].numbers["by_design"][name]["verdict"] == per[-1]
    checked = [v for v in per if v != "not checked"]
    want2 = ("not checked" if not checked else "holds" if all(v == "holds" for v in checked)
             else "fails" if all(v == "fails" for v in checked) else "partly")
    assert sec.claims[1].verdict == want2
    assert np.allclose(r["ratio_rms_pitch"], r["designs"]["max-q"]["ratio_rms_pitch"])
    # claim 3: the note's K1-K4 at max q, frozen Kfuzz over [1e-9, 1], python-control's loop
    note = dataclasses.replace(ctrl, gains=NOTE_GAINS)
    note_best = min(_frozen_max_real_by_feedback(note, plant(DESIGN_POINTS.max_q_point), [k])
                    for k in np.logspace(-9, 0, 91))
    assert r["note_gains_best_frozen_max_real"] == pytest.approx(note_best, abs=1e-8)
    assert sec.claims[2].verdict == ("holds" if note_best < -REQUIRED_DECAY_RATE else "fails")
    # claim 4 (model check): the envelope design's influence from python-control's frequency
    # response, its stable count from the section's per-point table
    env = tuned_controller(plant(DESIGN_POINTS.max_q_point), design="envelope")
    wf = flutter_frequency(plant(DESIGN_POINTS.max_q_point))
    g = [abs(control.evalfr(env.frozen(k), 1j * wf)) for k in env.k_range]
    n_env = sum(p["stable"] for p in r["designs"]["envelope"]["points"])
    want4 = "holds" if n_env == 24 and max(g) / min(g) >= INFLUENCE_MIN else "fails"
    assert sec.claims[3].verdict == want4
    assert sec.claims[3].evidence.startswith("found" if want4 == "holds" else "not found")
    # claim 5 (model check): the tracking checks of each design against TRACKING_MAX
    tracks = [all(c["value"] <= TRACKING_MAX for c in d["diagnostics"]["checks"]
                  if c["key"].startswith("tracking_")) for d in r["designs"].values()]
    assert sec.claims[4].verdict == ("holds" if all(tracks) else "partly" if any(tracks)
                                     else "fails")
    # and pinned, whichever way the criteria fall (docs/flutter_fuzzy.md, "Results"): a changed
    # verdict fails here even when it follows its criterion
    assert [c.verdict for c in sec.claims] == ["fails", "partly", "fails", "fails", "fails"]
    assert r["n_stable"] == 19 and r["n_reduced_stable"] == 24
    # the design checks are in the section, both designs, in their order
    for d in r["designs"].values():
        assert [c["key"] for c in d["diagnostics"]["checks"]] == list(CHECK_KEYS)
    assert "Design checks" in sec.html and "envelope design" in sec.html
    # Kfuzz in the simulations is the exact engine, not an approximation of it
    assert r["kfuzz_kernel_vs_engine_max_error"] < 1e-12


@pytest.mark.slow
def test_fuzzy_core_does_not_load_matplotlib(subprocess_env) -> None:
    import subprocess
    import sys

    code = ("import sys; import gncbench.flutter.controllers.fuzzy.controller, "
            "gncbench.flutter.evaluation.fuzzy_sweep, "
            "gncbench.flutter.controllers.fuzzy.tuning, "
            "gncbench.flutter.controllers.fuzzy.observer; "
            "print('matplotlib' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], env=subprocess_env, capture_output=True,
                         text=True, check=True)
    assert out.stdout.strip() == "False"


@pytest.mark.slow
def test_claims_read_what_was_found_on_each_design() -> None:
    """check_claims on a two-point study of both designs, then on copies with its numbers
    changed: every verdict follows its stated criterion, whichever way it falls."""
    import dataclasses

    from gncbench.flutter.evaluation.fuzzy_diagnostics import INFLUENCE_MIN
    from gncbench.flutter.studies.fuzzy import check_claims, run_fuzzy_study

    rep = dataclasses.replace
    st = run_fuzzy_study(points=[DESIGN_POINTS.lookup(0.77, 200.0), DESIGN_POINTS.max_q_point])
    mq, env = st.designs
    assert (mq.design, env.design) == ("max-q", "envelope")
    c = check_claims(st)
    assert [x.note for x in c] == [
        "Flutter note, Sec. IV", "Flutter note, Sec. V (Conclusions)",
        "Flutter note, Sec. IV, Eq. (9)", "Model check: fuzzy envelope design (beyond the note)",
        "Model check: the observer estimates of both fuzzy designs"]
    assert c[0].verdict == ("holds" if mq.n_stable == 2 else "fails")
    assert (mq.n_stable, env.n_stable) == (2, 2) and c[0].verdict == "holds"  # pinned
    assert f"the max-q design stabilises {mq.n_stable} of 2" in c[0].evidence
    assert f"The envelope design (beyond the note) stabilises {env.n_stable} of 2" in c[0].evidence
    # claim 1 is the max-q design's, not the envelope's
    assert check_claims(rep(st, designs=(rep(mq, stable=(True, True)), env)))[0].verdict == "holds"
    assert check_claims(rep(st, designs=(rep(mq, stable=(True, False)),
                                         rep(env, stable=(True, True)))))[0].verdict == "fails"

    # claim 4: found only with every point stable and R >= INFLUENCE_MIN
    def with_env(stable, influence):
        e = rep(env, stable=stable, diagnostics=rep(env.diagnostics, influence=influence))
        return check_claims(rep(st, designs=(mq, e)))[3]

    found = with_env((True, True), INFLUENCE_MIN)
    assert found.verdict == "holds" and found.evidence.startswith("found: ")
    for stable, infl in (((True, True), 0.99 * INFLUENCE_MIN), ((False, True), 10.0)):
        c4 = with_env(stable, infl)
        assert c4.verdict == "fails" and c4.evidence.startswith("not found: ")

    # claim 5: the estimates track on every design / some / none
    def tracking(d, ok):
        checks = tuple(rep(x, value=0.1 if ok else 0.9, passed=ok)
                       if x.key.startswith("tracking_") else x for x in d.diagnostics.checks)
        return rep(d, diagnostics=rep(d.diagnostics, checks=checks))

    for a, b, want in ((True, True, "holds"), (True, False, "partly"), (False, True, "partly"),
                       (False, False, "fails")):
        c5 = check_claims(rep(st, designs=(tracking(mq, a), tracking(env, b))))[4]
        assert c5.verdict == want, (a, b)
        assert ("max-q design's estimates track" in c5.evidence) == a

    # claim 2 on both designs: within the factor at every point on both, on one, on none
    def ratios(d, rp, ru):
        return rep(d, ratio_rms_pitch=rp, ratio_peak_u=ru)

    ok, bad = ((1.0, 1.9), (0.6, 1.2)), ((1.0, 1.0), (5.0, 5.0))
    for dm, de, want in ((ok, ok, "holds"), (ok, bad, "partly"), (bad, bad, "fails"),
                         (((), ()), ((), ()), "not checked"), (ok, ((), ()), "holds")):
        c2 = check_claims(rep(st, designs=(ratios(mq, *dm), ratios(env, *de))))[1]
        assert c2.verdict == want, (dm, de)
