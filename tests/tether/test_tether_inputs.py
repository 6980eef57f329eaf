"""Bad input and non-convergence at the API and the command line."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest
from hypothesis import given
from hypothesis import strategies as st

from gncbench import ConvergenceError, InputError
from gncbench.tether import GeodesicProblem, design_map, solve_geodesic
from gncbench.tether import geodesic as G

_bad_length = st.one_of(st.floats(max_value=0.0), st.just(math.nan), st.just(math.inf),
                        st.just(-math.inf))


@given(_bad_length)
def test_non_positive_or_non_finite_l0_is_rejected(l0):
    with pytest.raises(InputError, match="l0"):
        GeodesicProblem(l0, 10.0, 1.0)


@given(_bad_length)
def test_non_positive_or_non_finite_lf_is_rejected(lf):
    with pytest.raises(InputError, match="lf"):
        GeodesicProblem(1.0, lf, 1.0)


@given(st.floats(1e-3, 1e3))
def test_equal_lengths_are_rejected(l0):
    with pytest.raises(InputError, match="lf"):
        GeodesicProblem(l0, l0, 1.0)


@given(st.one_of(st.floats(max_value=0.049), st.floats(min_value=20.01), st.just(math.nan)))
def test_duration_out_of_range_is_rejected(orbits):
    with pytest.raises(InputError, match="orbits"):
        GeodesicProblem(1.0, 10.0, orbits)


@given(st.one_of(st.floats(max_value=9.9e-11), st.floats(min_value=1.01e-3), st.just(math.nan)))
def test_tolerance_out_of_range_is_rejected(tol):
    with pytest.raises(InputError, match="tol"):
        solve_geodesic(1.0, 10.0, 1.0, tol=tol)


@given(st.floats(1.0, 100.0), st.floats(1.5, 50.0), st.floats(0.3, 5.0))
def test_valid_problems_are_accepted(l0, ratio, orbits):
    pr = GeodesicProblem(l0, l0 * ratio, orbits)
    assert pr.kind == "deployment" and pr.t_f == pytest.approx(2 * math.pi * orbits)


def test_other_bad_arguments():
    with pytest.raises(InputError, match="formulation"):
        solve_geodesic(formulation="free")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="ratios"):
        design_map([0.5, 2.0], [1.0])
    with pytest.raises(InputError, match="orbits"):
        design_map([2.0], [])


def test_non_convergence_raises_with_diagnostics(monkeypatch):
    monkeypatch.setattr(G, "MAX_DEGREE", 12)  # far too low for tol 1e-8
    with pytest.raises(ConvergenceError) as info:
        solve_geodesic(1.0, 7.0, 1.3)
    diag = info.value.diagnostics
    assert diag["tol"] == 1e-8 and diag["attempts"]
    assert all("message" in a for a in diag["attempts"])


@pytest.mark.slow
def test_cli_solve_json_keys(run_cli, tmp_path):
    status, out, err = run_cli("tether", "solve", "--l0", "1", "--lf", "10", "--json",
                               "--out", str(tmp_path / "o"))
    assert status == 0, err
    doc = json.loads(out)
    for key in ("converged", "tau_f", "t_f", "J", "max_abs_theta_deg", "resim_theta_end_deg",
                "resim_theta_rate_end", "tension_min", "tension_max", "nodes", "solve_seconds"):
        assert key in doc
    assert doc["converged"] is True
    assert doc["t_f"] == pytest.approx(2 * math.pi, rel=1e-12)
    assert abs(doc["resim_theta_end_deg"]) < 1e-6
    names = sorted(p.name for p in (tmp_path / "o").iterdir())
    assert names == ["histories.png", "orbital_plane.png", "phase_plane.png", "trajectory.csv",
                     "trajectory.json"]
    header = (tmp_path / "o" / "trajectory.csv").read_text().splitlines()[0]
    assert header.startswith("tau,t_star,q_rad")


@pytest.mark.parametrize("argv", [
    ("--l0", "0", "--lf", "10"),
    ("--l0", "-1", "--lf", "10"),
    ("--l0", "1", "--lf", "1"),
    ("--l0", "1", "--lf", "10", "--orbits", "0"),
    ("--l0", "1", "--lf", "10", "--orbits", "-2"),
    ("--l0", "1", "--lf", "10", "--tol", "1"),
    ("--l0", "1", "--lf", "10", "--tol", "1e-20"),
    ("--l0", "abc", "--lf", "10"),
])
def test_cli_bad_input_exit_2_one_line_nothing_written(run_cli, tmp_path, argv):
    out_dir = tmp_path / "never"
    status, out, err = run_cli("tether", "solve", *argv, "--json", "--out", str(out_dir))
    assert status == 2
    assert out == ""
    assert "Traceback" not in err
    assert len([ln for ln in err.strip().splitlines() if "error" in ln]) == 1
    assert not out_dir.exists()


def test_cli_non_convergence_exit_3_json(run_cli, monkeypatch, tmp_path):
    monkeypatch.setattr(G, "MAX_DEGREE", 12)
    status, out, _ = run_cli("tether", "solve", "--l0", "1", "--lf", "7", "--orbits", "1.3",
                               "--json", "--out", str(tmp_path / "o"))
    assert status == 3
    doc = json.loads(out)
    assert doc["converged"] is False and doc["diagnostics"]["attempts"]
    assert not (tmp_path / "o").exists()


@pytest.mark.slow
def test_negative_tension_is_reported_not_hidden(run_cli):
    # a fifth of an orbit for a 3x deployment: the tether would have to push mid-manoeuvre
    res = solve_geodesic(1.0, 3.0, 0.2)
    assert res.tension_min < 0 and res.negative_tension
    assert res.summary()["negative_tension"] is True
    assert res.tension.min() < 0
    status, out, _ = run_cli("tether", "solve", "--l0", "1", "--lf", "3", "--orbits", "0.2")
    assert status == 0 and "NEGATIVE TENSION" in out


@pytest.mark.slow
def test_cli_map_and_law(run_cli, tmp_path):
    status, out, _ = run_cli("tether", "map", "--n", "2", "--json", "--out", str(tmp_path))
    assert status == 0
    doc = json.loads(out)
    assert len(doc["J"]) == 2 and all(all(row) for row in doc["converged"])
    assert (tmp_path / "design_map.png").exists() and (tmp_path / "design_map.json").exists()
    status, out, _ = run_cli("tether", "law", "--l0", "1", "--lf", "10", "--json")
    assert status == 0 and "theta_end_deg" in json.loads(out)


@pytest.mark.slow
def test_cli_subprocess_entry_point(subprocess_env):
    proc = subprocess.run([sys.executable, "-m", "gncbench", "tether", "solve", "--l0", "1",
                           "--lf", "0.1", "--json"], capture_output=True, text=True,
                          env=subprocess_env, timeout=120, check=False)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["kind"] == "retrieval"


@pytest.mark.slow
def test_core_import_does_not_import_matplotlib(subprocess_env):
    code = ("import sys, gncbench.tether; "
            "sys.exit(1 if any(m.startswith('matplotlib') for m in sys.modules) else 0)")
    proc = subprocess.run([sys.executable, "-c", code], env=subprocess_env, timeout=60,
                          check=False)
    assert proc.returncode == 0
