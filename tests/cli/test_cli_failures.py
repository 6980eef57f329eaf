"""Failure is never reported as success (issue 16, items 12-14)."""

from __future__ import annotations

import json

import numpy as np
import pytest


def _one_line(err: str, prefix: str) -> str:
    lines = [ln for ln in err.splitlines() if ln.strip() and not ln.startswith("sweep")
             and not ln.startswith("\rmap") and not ln.startswith("map ")]
    assert len(lines) == 1, err
    assert lines[0].startswith(prefix), err
    assert "Traceback" not in err and "Warning" not in err
    return lines[0]


# -- item 12: a robustness study with no valid sample fails (exit 3, one line, no table)


@pytest.mark.slow
def test_robustness_with_no_valid_sample_fails(run_cli, tmp_path):
    out = tmp_path / "r.json"
    status, stdout, err = run_cli("flutter", "robustness", "--samples", "1", "--scheduler",
                                  "serial", "--controllers", "open-loop", "--no-progress",
                                  "--match-flutter-data", "1e-9", "--out", str(out))
    assert status == 3, err
    line = _one_line(err, "gncbench: not converged: robustness study failed")
    assert "none of the 1 samples is valid" in line and "matched the measured" in line
    assert stdout == "" and "acceptance" not in stdout
    assert not out.exists()


def test_summarise_with_no_valid_sample_raises():
    from types import SimpleNamespace

    from gncbench.errors import ConvergenceError
    from gncbench.flutter.studies.robustness.results import summarise

    setup = SimpleNamespace(controller_names=("open-loop",), points=(), model=None)
    bad = [SimpleNamespace(index=i, ok=False, value=None, error="no draw matched")
           for i in range(3)]
    with pytest.raises(ConvergenceError) as exc:
        summarise(setup, bad, nominal={"open-loop": []}, samples=3, seed=0)
    assert "none of the 3 samples is valid" in exc.value.message
    assert exc.value.diagnostics["n_failed"] == 3


# -- item 13: a design map with no converged point fails; partial convergence is stated


def _fake_map(converged):
    from gncbench.tether.design_maps import DesignMap

    conv = np.asarray(converged, dtype=bool)
    val = np.where(conv, 1.0, np.nan)
    return DesignMap(ratios=np.array([500.0, 1000.0]), orbits=np.array([0.05, 0.1]), J=val,
                     max_abs_theta_deg=val, tension_min=val, tau_f=val, converged=conv,
                     impulse_initial=val, impulsive_push=np.zeros_like(conv),
                     nodes=np.zeros(conv.shape, dtype=np.int64), seconds=0.1, l0=1.0,
                     tol=1e-8)


def test_map_with_no_converged_point_fails_and_writes_nothing(run_cli, monkeypatch,
                                                              tmp_path):
    import gncbench.tether.design_maps as maps

    monkeypatch.setattr(maps, "design_map",
                        lambda *a, **k: _fake_map([[False, False], [False, False]]))
    out = tmp_path / "map"
    status, stdout, err = run_cli("tether", "map", "--ratio-min", "500", "--ratio-max",
                                  "1000", "--orbits-min", "0.05", "--orbits-max", "0.1",
                                  "--n", "2", "--out", str(out))
    assert status == 3, err
    assert "none of the 4 points converged" in err and "Warning" not in err
    assert stdout == ""
    assert not (out / "design_map.png").exists() and not (out / "design_map.json").exists()
    status, stdout, err = run_cli("tether", "map", "--ratio-min", "500", "--ratio-max",
                                  "1000", "--orbits-min", "0.05", "--orbits-max", "0.1",
                                  "--n", "2", "--json")
    assert status == 3 and json.loads(stdout)["converged"] is False


def test_map_partial_convergence_is_stated(run_cli, monkeypatch):
    import gncbench.tether.design_maps as maps

    monkeypatch.setattr(maps, "design_map",
                        lambda *a, **k: _fake_map([[True, False], [True, True]]))
    status, stdout, err = run_cli("tether", "map", "--n", "2")
    assert status == 0, err
    assert "3/4 converged" in stdout and "PARTIAL: 1 of 4 points did not converge" in stdout
    status, stdout, err = run_cli("tether", "map", "--n", "2", "--json")
    doc = json.loads(stdout)
    assert (doc["n_converged"], doc["n_points"]) == (3, 4)


@pytest.mark.slow
def test_map_with_no_converged_point_real_solver(run_cli, tmp_path):
    """The issue's own case, one point of it (ratio 1000 in 0.05 orbit does not converge)."""
    status, _stdout, err = run_cli("tether", "map", "--ratio-min", "1000", "--ratio-max",
                                  "1000", "--orbits-min", "0.05", "--orbits-max", "0.05",
                                  "--n", "1", "--out", str(tmp_path / "m"))
    assert status == 3, err
    assert "none of the 1 points converged" in err and "Warning" not in err
    assert not (tmp_path / "m" / "design_map.png").exists()


# -- item 14: the tension law where it needs a push is infeasible (exit 0, feasible: false)


def test_law_needing_negative_tension_is_infeasible(run_cli):
    status, stdout, err = run_cli("tether", "law", "--l0", "1", "--lf", "1000", "--orbits",
                                  "0.05", "--json")
    assert status == 0, err
    doc = json.loads(stdout)
    assert doc["tension_min"] < 0.0 and doc["feasible"] is False
    assert -2.0e5 < doc["tension_min"] < -1.8e5  # docs/tether.md: "about -1.9e5"
    status, stdout, err = run_cli("tether", "law", "--l0", "1", "--lf", "1000", "--orbits",
                                  "0.05")
    assert status == 0 and "INFEASIBLE" in stdout and "cannot push" in stdout


def test_law_with_positive_tension_is_feasible(run_cli):
    status, stdout, _err = run_cli("tether", "law", "--l0", "1", "--lf", "10", "--json")
    doc = json.loads(stdout)
    assert status == 0 and doc["tension_min"] > 0.0 and doc["feasible"] is True

