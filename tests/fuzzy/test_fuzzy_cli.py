"""`gncbench fuzzy eval FILE.fcl --csv INPUTS.csv [--json]`."""

from __future__ import annotations

import json
import subprocess
import sys
from importlib import resources

import numpy as np
import pytest

from gncbench.fuzzy import read_fcl

EXAMPLE = str(resources.files("gncbench") / "data" / "fuzzy_example.fcl")


@pytest.fixture
def inputs_csv(tmp_path):
    p = tmp_path / "in.csv"
    p.write_text("de,e\n0,0\n-1,0.5\n5,-3\n")  # column order differs from the FCL's
    return p


def test_eval_csv(run_cli, inputs_csv):
    status, out, err = run_cli("fuzzy", "eval", EXAMPLE, "--csv", str(inputs_csv))
    assert status == 0, err
    lines = out.strip().splitlines()
    assert lines[0] == "e,de,gain"
    vals = np.array([[float(c) for c in ln.split(",")] for ln in lines[1:]])
    ref = read_fcl(EXAMPLE).evaluate({"e": vals[:, 0], "de": vals[:, 1]})["gain"]
    np.testing.assert_array_equal(vals[:, 2], ref)
    assert vals[0, 2] == pytest.approx(0.5 + 0.5 * 2 / 3, abs=1e-15)
    assert vals[2, 0] == -3.0  # inputs echoed as given (the engine clips them to RANGE)


def test_eval_json(run_cli, inputs_csv):
    status, out, _ = run_cli("fuzzy", "eval", EXAMPLE, "--csv", str(inputs_csv), "--json")
    assert status == 0
    doc = json.loads(out)
    assert doc["inputs"] == ["e", "de"] and doc["outputs"] == ["gain"]
    assert len(doc["rows"]) == 3
    assert doc["rows"][1]["e"] == 0.5 and doc["rows"][1]["de"] == -1.0


@pytest.mark.parametrize(
    ("content", "fragment"),
    [
        ("e,de\n0,nan\n", "not NaN"),
        ("e,de\n0,abc\n", "a number"),
        ("e\n0\n", "missing ['de']"),
        ("e,de,zz\n0,0,0\n", "unknown ['zz']"),
        ("e,de\n0\n", "2 columns"),
        ("", "empty"),
    ],
)
def test_eval_bad_csv_exits_2(run_cli, tmp_path, content, fragment):
    p = tmp_path / "bad.csv"
    p.write_text(content)
    status, out, err = run_cli("fuzzy", "eval", EXAMPLE, "--csv", str(p))
    assert status == 2
    assert out == ""
    assert fragment in err and len(err.strip().splitlines()) == 1


def test_eval_syntax_error_reports_file_line_col(run_cli, tmp_path, inputs_csv):
    text = (resources.files("gncbench") / "data" / "fuzzy_example.fcl").read_text()
    bad = tmp_path / "bad.fcl"
    bad.write_text(text.replace("THEN gain IS HIGH;", "THEN gain IS HUGE;"))
    status, _, err = run_cli("fuzzy", "eval", str(bad), "--csv", str(inputs_csv))
    line = next(i for i, ln in enumerate(bad.read_text().splitlines(), 1) if "HUGE" in ln)
    col = bad.read_text().splitlines()[line - 1].index("HUGE") + 1
    assert status == 2
    assert err.strip() == (f"gncbench: error: {bad}:{line}:{col}: unknown term 'HUGE' of "
                           "'gain' (terms: LOW, MID, HIGH)")


def test_eval_missing_file(run_cli, inputs_csv):
    status, _, err = run_cli("fuzzy", "eval", "/nonexistent.fcl", "--csv", str(inputs_csv))
    assert status == 2 and "readable" in err


@pytest.mark.slow
def test_eval_subprocess_stdin(subprocess_env):
    res = subprocess.run(
        [sys.executable, "-m", "gncbench", "fuzzy", "eval", EXAMPLE, "--csv", "-", "--json"],
        input="e,de\n0,0\n", env=subprocess_env, capture_output=True, text=True, timeout=120,
    )
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)["rows"][0]["gain"] == pytest.approx(0.5 + 1 / 3, abs=1e-15)
