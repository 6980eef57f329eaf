"""Tests of the package foundation: errors, units, validation, atomic I/O, CLI conventions."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from gncbench import ConvergenceError, InputError, units
from gncbench._io import atomic_path, atomic_write, dumps_json, ensure_writable_dir, write_json
from gncbench._validate import check_choice, check_int, check_positive, check_range


def test_error_types_derive_from_builtins():
    assert issubclass(InputError, ValueError)
    assert issubclass(ConvergenceError, RuntimeError)
    e = InputError("tol", 2.0, "1e-12 <= tol <= 1e-3")
    assert "tol" in str(e) and "1e-12" in str(e)
    c = ConvergenceError("no", {"status": 1})
    assert c.diagnostics == {"status": 1}


def test_units_against_published_factors():
    # NIST SP 811: 1 psf = 47.880 26 Pa, 1 slug = 14.593 90 kg, 1 slug/ft^3 = 515.3788 kg/m^3
    assert units.psf_to_pa(1.0) == pytest.approx(47.88026, rel=1e-6)
    assert units.SLUG == pytest.approx(14.59390, rel=1e-6)
    assert units.SLUG_PER_FT3 == pytest.approx(515.3788, rel=1e-6)
    assert units.LBF == pytest.approx(4.448222, rel=1e-6)
    assert units.rad_to_deg(math.pi) == pytest.approx(180.0)


@given(st.floats(-1e6, 1e6))
def test_units_round_trip(x):
    assert units.pa_to_psf(units.psf_to_pa(x)) == pytest.approx(x, rel=1e-12, abs=1e-12)
    assert units.m_to_ft(units.ft_to_m(x)) == pytest.approx(x, rel=1e-12, abs=1e-12)


@given(st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=3)))
def test_check_positive_accepts_only_finite_positive(x):
    try:
        ok = float(x) > 0 and math.isfinite(float(x))
    except ValueError:
        ok = False
    if ok:
        assert check_positive("x", x) == float(x)
    else:
        with pytest.raises(InputError, match="x = "):
            check_positive("x", x)


def test_check_range_messages():
    with pytest.raises(InputError, match=r"0 < mach < 0.9"):
        check_range("mach", 0.95, 0.0, 0.9, lo_open=True, hi_open=True)
    assert check_range("mach", 0.5, 0.0, 0.9) == 0.5
    with pytest.raises(InputError, match="integer"):
        check_int("order", 2.5)
    with pytest.raises(InputError, match="1 <= order <= 8"):
        check_int("order", 0, 1, 8)
    assert check_int("order", 6, 1, 8) == 6
    with pytest.raises(InputError, match="'air'"):
        check_choice("medium", "water", ("air", "r12"))


def test_atomic_write_leaves_no_partial_file(tmp_path):
    target = tmp_path / "a.json"
    write_json(target, {"x": np.float64(1.5), "n": np.int64(3), "bad": float("nan")})
    assert json.loads(target.read_text()) == {"x": 1.5, "n": 3, "bad": None}
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        tmp.write_text("half")
        raise RuntimeError("crash")
    assert json.loads(target.read_text())["x"] == 1.5  # untouched
    assert [p.name for p in tmp_path.iterdir()] == ["a.json"]  # no temporary left
    atomic_write(tmp_path / "b.txt", "ok")
    assert (tmp_path / "b.txt").read_text() == "ok"


def test_dumps_json_is_strict():
    s = dumps_json({"a": np.array([1.0, np.inf]), "c": 1 + 2j})
    assert json.loads(s) == {"a": [1.0, None], "c": {"re": 1.0, "im": 2.0}}


def test_ensure_writable_dir(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(InputError, match="--out"):
        ensure_writable_dir(f / "sub")
    assert ensure_writable_dir(tmp_path / "new").is_dir()


def test_cli_help_and_version(run_cli):
    status, out, _ = run_cli("--version")
    assert status == 0 and out.startswith("gncbench ")
    status, _, err = run_cli("no-such-command")
    assert status == 2 and "invalid choice" in err


@pytest.mark.slow
def test_python_dash_m_entry_point(subprocess_env):
    r = subprocess.run([sys.executable, "-m", "gncbench", "--help"], capture_output=True,
                       text=True, check=False, env=subprocess_env)
    assert r.returncode == 0 and "reproduce" in r.stdout


@pytest.mark.slow
def test_core_import_does_not_import_matplotlib(subprocess_env):
    code = ("import sys, gncbench, gncbench.units, gncbench._io, gncbench.cli; "
            "print('matplotlib' in sys.modules, 'dask' in sys.modules)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                       env=subprocess_env)
    assert r.stdout.split() == ["False", "False"]
