"""The fuzzy designs (max-q and envelope): the shipped files and their stated constraints.

Each constraint of :mod:`gncbench.flutter.controllers.fuzzy.design` is checked here on the
shipped design by code that does not trust the design module: the compensator poles by
:func:`~gncbench.flutter.controllers.fuzzy.controller.compensator_abscissa`, the closed loop by
:func:`~gncbench.flutter.controllers.fuzzy.loop.affine_closed_loop`, the disk margin by
:func:`gncbench.flutter.analysis.margins.loop_margins` (SLICOT, no grid), the influence by
:func:`~gncbench.flutter.controllers.fuzzy.controller.kfuzz_influence`, the peak command by the
compiled
nonlinear simulation at two steps.
"""

from __future__ import annotations

import json
import math
from importlib import resources

import numpy as np
import pytest
import scipy.linalg

from gncbench.cli.main import main
from gncbench.flutter.analysis.margins import loop_margins
from gncbench.flutter.controllers.fuzzy import design as fd
from gncbench.flutter.controllers.fuzzy.controller import (
    ConstantKfuzz,
    FuzzyController,
    compensator_abscissa,
    flutter_frequency,
    kfuzz_influence,
)
from gncbench.flutter.controllers.fuzzy.loop import affine_closed_loop, frozen_gain_scan
from gncbench.flutter.controllers.fuzzy.simulate import simulate_batch
from gncbench.flutter.controllers.fuzzy.tuning import (
    DESIGN_FILES,
    DESIGNS,
    TUNED,
    shipped_design,
    tuned_controller,
    tuned_fcl,
)
from gncbench.flutter.model.conditions import DESIGN_POINTS
from gncbench.flutter.model.plant import plant
from gncbench.fuzzy import parse_fcl

FASTMATH_RTOL = 1e-6
"""Relative tolerance on what the compiled simulation computes (peak commands, the
membership sets scaled to simulated peaks): its kernel is compiled with ``fastmath``
reassociation and fused multiply-adds (``fuzzy_simulate._FASTMATH``), so another CPU or Numba
version may change each operation at the rounding level (about 1e-16 relative). A simulated
peak is a maximum over the samples of a stable record, so such a change moves it by about as
much relative to it, accumulated over the 2000 steps; the 4 fixed-point iterations of the
membership scaling pass it on to the sets. 1e-6 leaves a wide margin over that while still
catching any change of the design. What the search computes (eigenvalues, the differential
evolution, Nelder-Mead: no compiled kernel) is compared at :data:`SEARCH_RTOL`."""
SEARCH_RTOL = 1e-9
"""Relative tolerance on the searched gains and objective (deterministic LAPACK work)."""


@pytest.fixture(scope="module")
def maxq_plant():
    return plant(DESIGN_POINTS.max_q_point)


@pytest.fixture(scope="module")
def problem():
    return fd.design_problem(False)


@pytest.fixture(scope="module", params=DESIGNS)
def shipped(request, maxq_plant):
    return request.param, shipped_design(request.param), tuned_controller(
        maxq_plant, design=request.param)


def test_tuned_is_the_maxq_file() -> None:
    doc = json.loads(resources.files("gncbench").joinpath("data/fuzzy_maxq.json").read_text())
    assert TUNED.gains.k1 == doc["gains"]["k1_per_s"]
    assert TUNED.gains.k3 == doc["gains"]["k3_s2"]
    assert TUNED.record["command"].startswith("gncbench flutter tune-fuzzy --design max-q")
    assert shipped_design("envelope").record["command"].startswith(
        "gncbench flutter tune-fuzzy --design envelope")


def test_shipped_fcl_files_are_the_designs(shipped) -> None:
    name, tuned, ctrl = shipped
    text = resources.files("gncbench").joinpath(f"data/{DESIGN_FILES[name]}.fcl").read_text()
    assert text == tuned_fcl(name)
    fis = parse_fcl(text)
    rng = np.random.default_rng(1)
    a = rng.uniform(-1.5, 1.5, 40) * tuned.params.x2_max
    b = rng.uniform(-1.5, 1.5, 40) * tuned.params.x4_max
    np.testing.assert_allclose(fis.evaluate({"x2hat": a, "x4hat": b})["kfuzz"],
                               ctrl.kfuzz(a, b), atol=1e-12)


def test_compensator_stable_at_every_frozen_gain(shipped) -> None:
    """C2 on the dense grid of 401 gains, by the fuzzy module's own compensator poles."""
    name, tuned, ctrl = shipped
    ks = np.linspace(*ctrl.k_range, fd.DENSE_GAINS)
    worst = max(compensator_abscissa(ctrl, float(k)) for k in ks)
    if name == "max-q":
        assert worst <= -fd.COMPENSATOR_MARGIN
    assert worst == pytest.approx(tuned.record["verification"]["compensator_abscissa"],
                                  rel=1e-6, abs=1e-9)


@pytest.mark.slow
def test_maxq_constraints_hold(maxq_plant) -> None:
    """C1, C3, C4 and the disk margin at max q, recomputed independently."""
    ctrl = tuned_controller(maxq_plant)
    ver = TUNED.record["verification"]
    loop = affine_closed_loop(ctrl, maxq_plant)
    ks = np.linspace(*ctrl.k_range, fd.DENSE_GAINS)
    re = frozen_gain_scan(loop, ks)
    assert re.max() <= -fd.COMPENSATOR_MARGIN
    assert re.max() == pytest.approx(ver["maxq_closed_loop_abscissa"], rel=1e-6)
    fastest = max(np.abs(loop.eigenvalues(float(k))).max() for k in ks[::20])
    assert fastest * fd.RK4_MAX_STEP_S <= fd.RK4_STEP_BOUND
    wf = flutter_frequency(maxq_plant)
    assert wf == pytest.approx(23.45, abs=0.01)
    assert kfuzz_influence(ctrl, wf) >= fd.MAXQ_MIN_INFLUENCE * (1 - 1e-9)
    assert kfuzz_influence(ctrl, wf) == pytest.approx(ver["influence"], rel=1e-9)
    # the smallest disk margin over 41 gains (the record) is at most that of SLICOT at any
    # gain, and equal at the gains tried to the grid's refinement accuracy
    for k in np.linspace(*ctrl.k_range, 5):
        dm = loop_margins(maxq_plant, ctrl.frozen(float(k))).disk_margin
        assert dm >= ver["disk_margin_min_41_gains"] * (1 - 1e-4)
    assert ver["disk_margin_min_41_gains"] > 0.0


def test_maxq_peak_command_within_flap_limit(maxq_plant) -> None:
    """C5: the nonlinear 1 deg disturbance response at the 1 ms RK4 step and at 0.5 ms."""
    ctrl = tuned_controller(maxq_plant)
    loop = affine_closed_loop(ctrl, maxq_plant)
    z0 = np.zeros(loop.a0.shape[0])
    z0[1] = math.radians(1.0)
    peaks = []
    for h in (1e-3, 5e-4):
        sim = simulate_batch([loop], ctrl, z0, dt_s=1e-3, n_steps=2000, max_step_s=h)
        peaks.append(math.degrees(np.abs(sim.y[0, 4]).max()))
    assert max(peaks) <= fd.FLAP_LIMIT_DEG
    assert peaks[1] == pytest.approx(peaks[0], rel=0.02)  # the step does not decide it
    ver = TUNED.record["verification"]
    assert peaks[0] == pytest.approx(ver["peak_command_deg_dt"], rel=FASTMATH_RTOL)


def test_memberships_scaled_to_the_estimates(shipped) -> None:
    """The P saturation of each input is the peak of its estimate in the disturbance
    response (the fixed point converged), and the saturation fractions are recorded."""
    _, tuned, _ = shipped
    ver = tuned.record["verification"]
    assert ver["disturbance_peak_x2hat_rad"] == pytest.approx(tuned.params.x2_large, rel=0.05)
    assert ver["disturbance_peak_x4hat_rad_s"] == pytest.approx(tuned.params.x4_large,
                                                                rel=0.05)
    for key in ("disturbance_saturation_x2hat", "turbulence_saturation_x4hat"):
        assert 0.0 <= ver[key] < 0.05


@pytest.mark.slow
def test_envelope_design_meets_its_objective(maxq_plant) -> None:
    """R >= R_min, and stable with the stated margin at all 24 points (41 gains here; the
    401-gain record checked by the slow test)."""
    tuned = shipped_design("envelope")
    ctrl = tuned_controller(maxq_plant, design="envelope")
    r_min = tuned.record["r_min"]
    assert kfuzz_influence(ctrl, flutter_frequency(maxq_plant)) >= r_min * (1 - 1e-9)
    ks = np.linspace(*ctrl.k_range, 41)
    worst = max(frozen_gain_scan(affine_closed_loop(ctrl, plant(c)), ks).max()
                for c in DESIGN_POINTS)
    assert worst <= -fd.ENVELOPE_MARGIN
    assert worst <= tuned.record["verification"]["envelope_worst_real"] + 1e-9


def test_frontier_file_names_the_shipped_envelope() -> None:
    doc = json.loads(resources.files("gncbench").joinpath("data/fuzzy_frontier.json")
                     .read_text())
    assert [row["r_min"] for row in doc["rows"]] == list(fd.FRONTIER_INFLUENCES)
    assert doc["search_gains"] == fd.ENVELOPE_SEARCH_GAINS
    assert doc["dense_gains"] == fd.DENSE_GAINS
    assert doc["budget"] == {"popsize": fd.ENVELOPE_BUDGET.popsize,
                             "maxiter": fd.ENVELOPE_BUDGET.maxiter,
                             "nm_maxiter": fd.ENVELOPE_BUDGET.nm_maxiter}
    env = shipped_design("envelope")
    assert doc["shipped"] == {"r_min": env.record["r_min"], "seed": env.record["seed"]}
    row = next(r for r in doc["rows"] if r["r_min"] == env.record["r_min"])
    assert row["gains"]["k1_per_s"] == pytest.approx(env.gains.k1, rel=1e-9)
    assert row["stable_points_dense"] == 24
    # the shipped point is the largest R_min with 24/24 at the stated margin
    ok = [r["r_min"] for r in doc["rows"] if r["stable_points_dense"] == 24
          and r["worst_real_dense"] <= -doc["envelope_margin"]]
    assert env.record["r_min"] == max(ok)


def test_frontier_checks_each_distinct_best_design_once(monkeypatch) -> None:
    """Rows whose searches end on the same design vector share one dense check (at the quick
    budget three of the five R_min end on one vector), and every row still gets the numbers
    of its own design's check."""
    vectors = {1.0: (0.1, 0.2, 0.3, -1.0, -0.1), 1.5: (0.5, 0.2, 0.3, -1.0, -2.0),
               2.0: (0.5, 0.2, 0.3, -1.0, -2.0), 3.0: (0.5, 0.2, 0.3, -1.0, -2.0),
               5.0: (0.7, 0.2, 0.3, -1.0, -3.0)}

    def tune(r, seed, budget, progress=None, problem=None, measures=None):
        rec = {"search_measures": {"worst_real": -0.1 * r, "influence": 10.0},
               "objective": 0.0, "evaluations": 1, "de_history": [], "seconds": 0.0}
        return fd.DesignResult("envelope", None, None, vectors[r], rec)

    dense_calls = []

    def measures(prob, g, kmin, n_gains):
        assert n_gains == fd.DENSE_GAINS
        dense_calls.append((g, kmin))
        return {"worst_real": g.k1 - 100.0, "per_point": [-1.0] * 24, "influence": 1 / kmin,
                "compensator_abscissa": -g.k2}

    monkeypatch.setattr(fd, "design_problem", lambda envelope: type("P", (), {"parts": [0] * 24}))
    monkeypatch.setattr(fd, "tune_envelope", tune)
    monkeypatch.setattr(fd, "envelope_measures", measures)
    doc = fd.run_frontier(tuple(vectors), (1,), fd.DesignBudget(2, 1, 0))
    assert len(dense_calls) == 3  # the distinct vectors, not the five rows
    for row in doc["rows"]:
        g, kmin = fd.gains_from_vector(vectors[row["r_min"]])
        assert row["worst_real_dense"] == g.k1 - 100.0
        assert row["influence"] == 1 / kmin and row["compensator_abscissa"] == -g.k2


def test_frontier_searches_measure_each_design_once(monkeypatch) -> None:
    """The searches of one seed start from the same population for every R_min: the frontier
    measures each design once per grid, and its rows are those of the searches run alone."""
    calls = []

    def measures(prob, g, kmin, n_gains):
        calls.append((g.k1, g.k2, g.k3, g.k4, kmin, n_gains))
        w = math.sin(g.k1) + 0.1 * math.cos(g.k2) + g.k3 + kmin
        return {"worst_real": w, "per_point": [w] * 24, "fastest_rad_s": 1.0,
                "influence": 1.0 / kmin, "compensator_abscissa": -1.0}

    prob = type("P", (), {"parts": [0] * 24, "observer": None, "design_plant": None})
    monkeypatch.setattr(fd, "envelope_measures", measures)
    monkeypatch.setattr(fd, "scale_memberships", lambda *a, **k: (None, {}))
    monkeypatch.setattr(fd, "_restore_influence", lambda problem, g, kmin, r_min: kmin)
    monkeypatch.setattr(fd, "design_problem", lambda envelope: prob)
    budget = fd.DesignBudget(2, 1, 0)
    doc = fd.run_frontier(fd.FRONTIER_INFLUENCES, (1,), budget)
    shared = list(calls)
    calls.clear()
    alone = [fd.tune_envelope(float(r), 1, budget, problem=prob) for r in fd.FRONTIER_INFLUENCES]
    assert len(set(calls)) < len(calls)  # run alone, the searches repeat designs
    assert len(set(shared)) == len(shared)  # the frontier measures each once
    assert set(shared) >= set(calls)
    for row, res in zip(doc["rows"], alone, strict=True):
        (run,) = row["runs"]
        assert run["vector"] == list(res.vector)
        assert run["evaluations"] == res.record["evaluations"]  # every evaluation counted
        assert run["worst_real_search"] == res.record["search_measures"]["worst_real"]
        assert run["objective"] == res.record["objective"]


def test_disk_margin_matches_slicot(problem, maxq_plant) -> None:
    g = TUNED.gains
    for k in TUNED.params.k_centres[::2]:
        mine = fd.disk_margin(problem.observer, g, k, maxq_plant)
        ctrl = FuzzyController(problem.observer, g, ConstantKfuzz(1.0), (0.0, 1.0))
        ref = loop_margins(maxq_plant, ctrl.frozen(k)).disk_margin
        assert mine == pytest.approx(ref, rel=1e-4)


def test_affine_parts_in_k3_match_the_interconnection(problem, maxq_plant) -> None:
    for k3 in (-0.7, 0.013, 3.0):
        g, _ = fd.gains_from_vector([math.log(20.0), 0.6, math.log(0.05), k3, math.log(0.2)])
        mine = fd._loop(problem.parts[0], g)
        ctrl = FuzzyController(problem.observer, g, ConstantKfuzz(1.0), (0.0, 1.0))
        ref = affine_closed_loop(ctrl, maxq_plant)
        for k in (0.2, 1.0):
            np.testing.assert_allclose(mine.a(k), ref.a(k), atol=1e-9 * np.abs(ref.a(k)).max())
            np.testing.assert_allclose(mine.c(k), ref.c(k), atol=1e-9 * np.abs(ref.c(k)).max())


def test_linear_peak_command_matches_expm(problem) -> None:
    g, _ = fd.gains_from_vector(TUNED.record["vector"])
    assert g == TUNED.gains
    lp = fd._loop(problem.parts[0], g)
    n = lp.n_plant + lp.n_controller
    a, cu = lp.a(0.5)[:n, :n], lp.c(0.5)[4, :n]
    assert np.linalg.eigvals(a).real.max() < 0
    phi = scipy.linalg.expm(a * 1e-3)
    z = np.zeros(n)
    z[1] = math.radians(1.0)
    peak = 0.0
    for _ in range(2000):
        z = phi @ z
        peak = max(peak, abs(float(cu @ z)))
    assert fd._linear_peak_command_deg(lp, 0.5) == pytest.approx(math.degrees(peak), rel=1e-8)


@pytest.mark.parametrize("argv, needle", [
    (["--design", "max-q", "--min-influence", "2"], "--min-influence"),
    (["--design", "envelope", "--min-influence", "0.5"], "--min-influence"),
    (["--design", "envelope", "--min-influence", "nan"], "--min-influence"),
    (["--seed", "-1"], "--seed"),
    (["--popsize", "1"], "--popsize"),
    (["--frontier", "--seeds", "1,x"], "--seeds"),
    (["--frontier", "--seeds", "1,1"], "--seeds"),
])
def test_cli_input_errors(argv, needle, capsys, tmp_path) -> None:
    assert main(["flutter", "tune-fuzzy", *argv]) == 2
    err = capsys.readouterr().err
    assert needle in err and err.count("\n") == 1


def test_cli_unknown_design(capsys) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["flutter", "tune-fuzzy", "--design", "corner"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "--design" in err and err.count("\n") == 1


def test_cli_out_in_missing_folder(capsys, tmp_path) -> None:
    assert main(["flutter", "tune-fuzzy", "--out", str(tmp_path / "no" / "x.json")]) == 2
    assert "--out" in capsys.readouterr().err


def test_cli_help_imports_nothing_heavy() -> None:
    """``--help`` loads neither the design module nor tqdm (the ``flutter`` group's other
    commands load NumPy and SciPy for their own parsers)."""
    import subprocess
    import sys

    code = ("import sys; from gncbench.cli.main import main\n"
            "try:\n    main(['flutter', 'tune-fuzzy', '--help'])\nexcept SystemExit:\n    pass\n"
            "print(int('gncbench.flutter.controllers.fuzzy.design' in sys.modules),"
            " int('tqdm' in sys.modules), int('gncbench.flutter.controllers.fuzzy.tuning'"
            " in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out[-3:] == ["0", "0", "0"]


def _docs_commands():
    """``tests/docs_commands.py``: the session's single run of each documented command."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    import docs_commands

    return docs_commands


def test_docs_regenerate_each_file_with_its_own_command() -> None:
    """The command written in each shipped file is the one docs/flutter_fuzzy.md gives to
    regenerate it (so the docs test and the reproduction below are one run)."""
    dc = _docs_commands()
    lines = {c.line.split("#", 1)[0].strip()
             for c in dc.commands(dc.ROOT / "docs" / "flutter_fuzzy.md")}
    for design in DESIGNS:
        assert shipped_design(design).record["command"] in lines, design
    frontier = json.loads(resources.files("gncbench").joinpath("data/fuzzy_frontier.json")
                          .read_text())
    assert frontier["command"] in lines


@pytest.mark.slow
@pytest.mark.parametrize("design", DESIGNS)
def test_tuning_reproduces_the_shipped_design(design) -> None:
    """Run the command recorded in each shipped file (from its seed and budget) in a scratch
    copy of the package data: it writes the same design.

    The search itself (eigenvalues, differential evolution, Nelder-Mead) is deterministic
    (:data:`SEARCH_RTOL`); the membership scaling runs the compiled simulation, whose
    ``fastmath`` kernel may differ at the rounding level (:data:`FASTMATH_RTOL`). The shipped
    file is the only copy of the design: nothing here repeats its numbers, and the command
    runs once per session with the docs test of the same line."""
    dc = _docs_commands()
    tuned = shipped_design(design)
    cmd = dc.parse_command(tuned.record["command"], as_written=True)
    res = dc.run(cmd.argv)
    assert res.status == 0, res.stderr[-2000:]
    out = cmd.argv[cmd.argv.index("--out") + 1]
    new = json.loads((res.folder / out).read_text())
    old = json.loads(resources.files("gncbench").joinpath(
        f"data/{DESIGN_FILES[design]}.json").read_text())
    for key in ("k1_per_s", "k2_per_s2", "k3_s2", "k4"):
        assert new["gains"][key] == pytest.approx(old["gains"][key], rel=SEARCH_RTOL), key
    assert new["record"]["objective"] == pytest.approx(old["record"]["objective"],
                                                       rel=SEARCH_RTOL)
    assert new["record"]["evaluations"] == old["record"]["evaluations"]
    for key, value in old["membership"].items():
        np.testing.assert_allclose(new["membership"][key], value, rtol=FASTMATH_RTOL,
                                   err_msg=key)
    assert (tuned.params.x2_large, tuned.gains.k1) == (old["membership"]["x2_large_rad"],
                                                       old["gains"]["k1_per_s"])


@pytest.mark.slow
def test_envelope_dense_grid_record() -> None:
    """The envelope design's record: 24/24 stable on the 401-gain grid, recomputed."""
    tuned = shipped_design("envelope")
    ctrl = tuned_controller(design="envelope")
    ks = np.linspace(*ctrl.k_range, fd.DENSE_GAINS)
    per = [frozen_gain_scan(affine_closed_loop(ctrl, plant(c)), ks).max()
           for c in DESIGN_POINTS]
    np.testing.assert_allclose(per, tuned.record["verification"]["per_point_max_real"],
                               rtol=1e-6, atol=1e-9)
    assert max(per) <= -fd.ENVELOPE_MARGIN


def test_observer_speed_2_gives_an_unstable_compensator(maxq_plant) -> None:
    """The documented reason for the observer speed factor 1.5: with the rule's default 2 the
    shipped max-q gains give an unstable compensator (while the loop's own poles at max q do
    not depend on the observer's, by separation)."""
    import dataclasses

    from gncbench.flutter.controllers.fuzzy.observer import design_observer

    ctrl = tuned_controller(maxq_plant)
    assert TUNED.observer_rule == (fd.OBSERVER_SPEED, fd.OBSERVER_DAMPING) == (1.5, 0.5)
    fast = dataclasses.replace(ctrl, observer=design_observer(maxq_plant, speed_factor=2.0))
    ks = np.linspace(*ctrl.k_range, 9)
    assert max(compensator_abscissa(fast, float(k)) for k in ks) > 1.0
    assert max(compensator_abscissa(ctrl, float(k)) for k in ks) < 0.0


@pytest.mark.slow
def test_report_section_prints_the_shipped_files(tmp_path) -> None:
    from gncbench.report.build import SECTION_BUILDERS, ReportContext
    from gncbench.report.flutter_fuzzy_design_section import build

    assert "gncbench.report.flutter_fuzzy_design_section" in SECTION_BUILDERS
    sec = build(ReportContext(out_dir=tmp_path))
    assert sec.key == "flutter_fuzzy_design" and len(sec.figures) == 1
    assert (tmp_path / sec.figures[0].relpath).stat().st_size > 5000
    ver = sec.results["max_q"]["verification"]
    assert f"{ver['disk_margin_min_41_gains']:.3f}" in sec.html
    assert f"{ver['stable_points']}/24" in sec.html
    front = sec.results["frontier"]
    for row in front["rows"]:
        assert f"{row['worst_real_dense']:+.4f}" in sec.html
    json.dumps(sec.results)
