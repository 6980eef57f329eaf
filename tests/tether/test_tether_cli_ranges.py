"""Tether command-line inputs and outputs: physical ranges shared by
``solve`` and ``law``, output targets checked before any work, one line and exit 2."""

from __future__ import annotations

import json
import os
import time

import pytest

from gncbench import InputError
from gncbench.tether.dynamics import LENGTH_RANGE, RATIO_RANGE
from gncbench.tether.geodesic import GeodesicProblem
from gncbench.tether.laws import TensionLaw


def _one_line_exit_2(status, err):
    assert status == 2, err
    assert len(err.strip().splitlines()) == 1 and err.startswith("gncbench: error: "), err
    assert "Traceback" not in err


@pytest.mark.parametrize("command", ["solve", "law"])
@pytest.mark.parametrize(("l0", "lf", "option"), [
    ("1e300", "1e301", "--l0"),      # OverflowError before
    ("1e-320", "1e-319", "--l0"),    # converged: true, tau_f: null, J: 0 before
    ("1", "1e6", "--lf"),            # law accepted a ratio of a million
    ("1", "1e-6", "--lf"),
    ("1", "2e9", "--lf"),
    ("0", "1", "--l0"),
    ("1", "1", "--lf"),
])
def test_lengths_out_of_range_are_exit_2(run_cli, command, l0, lf, option):
    status, out, err = run_cli("tether", command, "--l0", l0, "--lf", lf, "--json")
    _one_line_exit_2(status, err)
    assert f"gncbench: error: {option} = " in err
    assert out == ""


def test_solve_and_law_share_the_ranges():
    lo, hi = LENGTH_RANGE
    for cls in (GeodesicProblem, TensionLaw):
        cls(lo, 2 * lo)
        cls(hi, hi / 2)
        cls(1.0, RATIO_RANGE[1])
        cls(1.0, RATIO_RANGE[0])
        for l0, lf in ((lo / 2, 1.0), (1.0, hi * 2), (1.0, RATIO_RANGE[1] * 1.01),
                       (1.0, RATIO_RANGE[0] / 1.01)):
            with pytest.raises(InputError):
                cls(l0, lf)


def test_solve_out_with_a_folder_in_place_of_a_file_is_refused_before_the_solve(
        run_cli, tmp_path, monkeypatch):
    import gncbench.tether.geodesic as geodesic  # the command imports it when it runs

    def no_solve(*a, **k):
        raise AssertionError("the solve ran before the output was checked")

    monkeypatch.setattr(geodesic, "solve_geodesic", no_solve)
    (tmp_path / "D" / "trajectory.csv").mkdir(parents=True)
    status, out, err = run_cli("tether", "solve", "--l0", "1", "--lf", "10", "--out",
                               str(tmp_path / "D"))
    _one_line_exit_2(status, err)
    assert "trajectory.csv" in err and out == ""


@pytest.mark.parametrize("command", [("solve", "--l0", "1", "--lf", "10"), ("map", "--n", "2")])
def test_out_under_a_regular_file_is_refused_at_once(run_cli, tmp_path, command):
    blocker = tmp_path / "file.txt"
    blocker.write_text("x")
    t0 = time.process_time()  # CPU time: independent of the other work on the machine
    status, out, err = run_cli("tether", *command, "--out", str(blocker / "sub"))
    assert out == ""
    _one_line_exit_2(status, err)
    assert "--out" in err and "not a folder" in err
    assert time.process_time() - t0 < 1.0  # nothing computed
    assert blocker.read_text() == "x"


def test_map_out_read_only_is_refused_before_the_map(run_cli, tmp_path, monkeypatch):
    """Read-only by mocking os.access (root can write into a 0o555 folder)."""
    import gncbench.tether.design_maps as design_maps  # imported when the command runs

    ro = tmp_path / "ro"
    ro.mkdir()
    real = os.access
    monkeypatch.setattr(os, "access", lambda p, m, *a, **k: False if os.fspath(p) == str(ro)
                        else real(p, m, *a, **k))
    monkeypatch.setattr(design_maps, "design_map", lambda *a, **k: pytest.fail("map computed"))
    status, _, err = run_cli("tether", "map", "--n", "2", "--out", str(ro))
    _one_line_exit_2(status, err)
    assert "not writable" in err
    status, _, err = run_cli("tether", "map", "--n", "2", "--out", str(ro / "new" / "sub"))
    _one_line_exit_2(status, err)


def test_empty_out_is_refused(run_cli, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    status, out, err = run_cli("tether", "solve", "--l0", "1", "--lf", "10", "--out", "")
    assert out == ""
    _one_line_exit_2(status, err)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_solve_out_still_writes(run_cli, tmp_path):
    status, out, err = run_cli("tether", "solve", "--l0", "1", "--lf", "10", "--json",
                               "--out", str(tmp_path / "new" / "d"))
    assert status == 0, err
    assert json.loads(out)["converged"] is True
    assert (tmp_path / "new" / "d" / "trajectory.csv").is_file()
