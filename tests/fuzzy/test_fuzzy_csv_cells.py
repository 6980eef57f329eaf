"""CSV cells of ``gncbench fuzzy eval`` are numbers in the strict sense, and a row of empty
cells at the end is reported, not dropped (issue 16, item 15)."""

from __future__ import annotations

import json
from importlib import resources

import pytest

EXAMPLE = resources.files("gncbench") / "data" / "fuzzy_example.fcl"


def _eval(run_cli, tmp_path, content, *extra):
    p = tmp_path / "in.csv"
    p.write_text(content)
    return (p, *run_cli("fuzzy", "eval", str(EXAMPLE), "--csv", str(p), *extra))


@pytest.mark.parametrize("cell", ["1_0", "0x1", "1e", "--1", "1.2.3", "one", "1 0", "٣"])
def test_non_numeric_cells_are_refused(run_cli, tmp_path, cell):
    p, status, out, err = _eval(run_cli, tmp_path, f"e,de\n{cell},0\n")
    assert status == 2, err
    assert len(err.strip().splitlines()) == 1 and f"{p}:2: e" in err and "a number" in err
    assert out == ""


@pytest.mark.parametrize(("cell", "value"), [
    ("1", 1.0), ("-0.5", -0.5), ("+.5", 0.5), ("5.", 5.0), ("1e-1", 0.1), ("2E+0", 2.0),
    (" 0.25 ", 0.25),
])
def test_numbers_are_read(run_cli, tmp_path, cell, value):
    _, status, out, err = _eval(run_cli, tmp_path, f"e,de\n{cell},0\n", "--json")
    assert status == 0, err
    assert json.loads(out)["rows"][0]["e"] == pytest.approx(value)


def test_infinity_is_a_number_clipped_to_the_range(run_cli, tmp_path):
    _, status, out, err = _eval(run_cli, tmp_path, "e,de\n-inf,0\n-1,0\n", "--json")
    assert status == 0, err
    rows = json.loads(out)["rows"]
    assert rows[0]["gain"] == rows[1]["gain"]  # -inf acts as the RANGE's lower end, -1


@pytest.mark.parametrize("last", [",", " , ", ",\n\n"])
def test_a_last_row_of_empty_cells_is_reported(run_cli, tmp_path, last):
    p, status, out, err = _eval(run_cli, tmp_path, f"e,de\n0,0\n0.5,-1\n{last}\n")
    assert status == 2, err
    assert f"{p}:4" in err and "empty row" in err and out == ""


def test_blank_lines_after_the_data_still_end_it(run_cli, tmp_path):
    _, status, out, err = _eval(run_cli, tmp_path, "e,de\n0,0\n0.5,-1\n\n  \n", "--json")
    assert status == 0, err
    assert len(json.loads(out)["rows"]) == 2
