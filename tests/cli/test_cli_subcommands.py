"""The commands that replaced the library modules' ``__main__`` scripts (issue 17):
``flutter calibration``, ``flutter sensitivity``, ``tether seed`` and ``sweep demo``; and a
missing ``--mach`` of ``flutter boundary``."""

from __future__ import annotations

import importlib
import inspect
import json

import pytest

SCRIPT_MODULES = ("gncbench.flutter.analysis.calibration", "gncbench.flutter.studies.sensitivity",
                  "gncbench.flutter.controllers.fuzzy.tuning", "gncbench.tether._seed",
                  "gncbench.sweep.demo")


@pytest.mark.parametrize("name", SCRIPT_MODULES)
def test_library_modules_hold_library_code_only(name):
    mod = importlib.import_module(name)
    src = inspect.getsource(mod)
    assert "__main__" not in src and "argparse" not in src and "print(" not in src
    assert not hasattr(mod, "main") and not hasattr(mod, "_main")


@pytest.mark.parametrize("argv", [("flutter", "calibration"), ("flutter", "sensitivity"),
                                  ("tether", "seed"), ("sweep", "demo")])
def test_the_commands_are_listed_in_their_group_help(run_cli, argv):
    status, out, _ = run_cli(argv[0], "--help")
    assert status == 0 and argv[1] in out


_REPORT = {
    "section_factor_fit": 1.0662209, "section_factor_model": 1.0662,
    "rms_q_error": 0.02609, "max_abs_q_error": 0.04913,
    "points": [{"mach": 0.3, "q_error": -0.00633, "uncalibrated_q_error": 0.05945,
                "leave_one_out_q_error": -0.00791, "f_error": -0.01143}],
    "pk_check": [{"mach": 0.3, "q_model_psf": 139.53, "q_pk_psf": 139.50,
                  "difference": 139.53 / 139.50 - 1}],
    "variant_effects": {"structural damping 0.001": [-0.031, -0.0321]},
}


def test_calibration_command_prints_the_report(run_cli, monkeypatch):
    from gncbench.flutter.analysis import calibration

    monkeypatch.setattr(calibration, "calibration_report", lambda: dict(_REPORT))
    status, out, err = run_cli("flutter", "calibration")
    assert status == 0, err
    assert out.splitlines() == [
        "section factor kappa = 1.0662 (fit 1.066221; the model uses SECTION_FACTOR = 1.0662)"
        "  (rms q error 2.6 %, max 4.9 %)",
        " mach  q_err%  kappa=1%   loo%  f_err%",
        " 0.30    -0.6      +5.9   -0.8    -1.1",
        "state-space model (kappa = 1) against the direct p-k solution on the table:",
        "  Mach 0.30: 139.53 psf against p-k 139.50 psf (+0.02 %)",
        "effect on the flutter pressure at the measured points (%):",
        "  structural damping 0.001: -3.1, -3.2",
    ]
    status, out, _ = run_cli("flutter", "calibration", "--json")
    assert status == 0 and json.loads(out) == _REPORT


@pytest.mark.slow
def test_calibration_report_matches_its_parts():
    """The report is the library's own functions put together (independent re-computation of
    two of its entries)."""
    from gncbench.flutter.analysis.calibration import (
        calibrate_section_factor,
        calibration_report,
        compare_with_data,
    )
    from gncbench.flutter.model.wing import DEFAULT_WING

    doc = calibration_report()
    assert doc["section_factor_fit"] == calibrate_section_factor().section_factor
    comp = compare_with_data(DEFAULT_WING)
    assert [p["q_error"] for p in doc["points"]] == [c["q_error"] for c in comp]
    assert doc["max_abs_q_error"] == max(abs(c["q_error"]) for c in comp)
    assert all(abs(c["difference"]) < 0.005 for c in doc["pk_check"])  # README: within 0.18 %
    assert set(doc["variant_effects"]) == {"stiffness from measured frequencies",
                                           "structural damping 0.001",
                                           "structural damping 0.002"}


def test_tether_seed_writes_the_file_it_is_given(run_cli, monkeypatch, tmp_path):
    import gncbench.tether

    monkeypatch.setattr(gncbench.tether, "compute_seed_text", lambda: "# seed\n1,2\n")
    out_file = tmp_path / "seed.csv"
    status, out, err = run_cli("tether", "seed", "--out", str(out_file))
    assert status == 0, err
    assert out == "" and err == f"wrote {out_file}\n"
    assert out_file.read_text() == "# seed\n1,2\n"


def test_tether_seed_checks_its_output_before_the_solve(run_cli, monkeypatch, tmp_path):
    import gncbench.tether

    def never():
        raise AssertionError("solved before the output was checked")

    monkeypatch.setattr(gncbench.tether, "compute_seed_text", never)
    blocker = tmp_path / "file"
    blocker.write_text("x")
    status, out, err = run_cli("tether", "seed", "--out", str(blocker / "seed.csv"))
    assert status == 2 and out == ""
    assert err.startswith("gncbench: error: --out = ") and len(err.splitlines()) == 1


def test_tether_seed_default_is_the_packaged_file(run_cli, monkeypatch):
    """Without ``--out`` the command replaces the package's own seed file (the one
    :func:`gncbench.tether.guesses.packaged_seed` reads); the write itself is faked."""
    from importlib import resources
    from pathlib import Path

    import gncbench._io
    import gncbench.tether

    written = {}
    monkeypatch.setattr(gncbench.tether, "compute_seed_text", lambda: "text")
    monkeypatch.setattr(gncbench._io, "atomic_write",
                        lambda target, data: written.update({Path(target): data}))
    status, _, err = run_cli("tether", "seed")
    assert status == 0, err
    shipped = Path(str(resources.files("gncbench").joinpath("data", "tether_seed.csv")))
    assert written == {shipped: "text"}


def test_boundary_without_mach_is_one_line_naming_both_options(run_cli):
    status, out, err = run_cli("flutter", "boundary")
    assert status == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("gncbench: error: flutter boundary: ")
    assert "--mach" in lines[0] and "--compare-data" in lines[0] and "required" in lines[0]
    assert "None" not in lines[0] and "out of range" not in lines[0]


def test_boundary_refuses_mach_with_compare_data(run_cli):
    """``--compare-data`` ignored the Mach numbers given with it; the two exclude each other."""
    status, out, err = run_cli("flutter", "boundary", "--mach", "0.5", "--compare-data")
    assert status == 2 and out == "" and "not allowed with argument --mach" in err


@pytest.mark.slow
def test_build_aero_on_two_processes_writes_the_serial_table(run_cli, tmp_path):
    """``flutter build-aero --workers 2`` and ``--workers 1`` write the same table (small
    mesh, the coarse grid); the summary line says how many processes built it."""
    import numpy as np

    from gncbench.flutter.model.aero_tables import load_table

    tables = {}
    for n in (1, 2):
        out = tmp_path / f"t{n}.npz"
        status, stdout, err = run_cli("flutter", "build-aero", "--coarse", "--mesh", "4", "4",
                                      "--no-progress", "--workers", str(n), "--out", str(out))
        assert status == 0, err
        assert stdout == "" and err.endswith(f", {n} process{'es' if n > 1 else ''})\n"), err
        tables[n] = load_table(out)
    np.testing.assert_array_equal(tables[2].q, tables[1].q)
    assert tables[1].q.shape == (3, 5, 3, 3)


def test_build_aero_refuses_zero_workers_before_the_build(run_cli, tmp_path):
    status, out, err = run_cli("flutter", "build-aero", "--coarse", "--workers", "0",
                               "--no-progress", "--out", str(tmp_path / "t.npz"))
    assert status == 2 and out == ""
    assert err.startswith("gncbench: error: --workers = 0 is out of range: allowed an integer")
    assert not (tmp_path / "t.npz").exists()
