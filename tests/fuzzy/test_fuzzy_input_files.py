"""Input files of ``gncbench fuzzy eval``: empty rows, byte-order
marks, deeply nested conditions."""

from __future__ import annotations

import json
from importlib import resources

import pytest

from gncbench.fuzzy import FCLError, parse_fcl, read_fcl

EXAMPLE = resources.files("gncbench") / "data" / "fuzzy_example.fcl"


def _one_line_exit_2(status, err):
    assert status == 2, err
    assert len(err.strip().splitlines()) == 1 and err.startswith("gncbench: error: "), err
    assert "Traceback" not in err


@pytest.mark.parametrize(("content", "line"), [
    ("e,de\n0,0\n,\n0.5,-1\n", 3),
    ("e,de\n0,0\n\n0.5,-1\n", 3),
    ("e,de\n , \n1,1\n", 2),
])
def test_empty_row_is_an_error_naming_the_line(run_cli, tmp_path, content, line):
    p = tmp_path / "in.csv"
    p.write_text(content)
    status, out, err = run_cli("fuzzy", "eval", str(EXAMPLE), "--csv", str(p))
    _one_line_exit_2(status, err)
    assert f"{p}:{line}" in err and "empty row" in err
    assert out == ""


def test_blank_lines_after_the_data_are_not_rows(run_cli, tmp_path):
    p = tmp_path / "in.csv"
    p.write_text("e,de\n0,0\n0.5,-1\n\n\n")
    status, out, err = run_cli("fuzzy", "eval", str(EXAMPLE), "--csv", str(p), "--json")
    assert status == 0, err
    assert len(json.loads(out)["rows"]) == 2


def test_csv_with_byte_order_mark(run_cli, tmp_path):
    p = tmp_path / "in.csv"
    p.write_bytes(b"\xef\xbb\xbfe,de\r\n0,0\r\n0.5,-1\r\n")  # what Excel writes
    status, out, err = run_cli("fuzzy", "eval", str(EXAMPLE), "--csv", str(p), "--json")
    assert status == 0, err
    assert [r["e"] for r in json.loads(out)["rows"]] == [0.0, 0.5]


def test_fcl_with_byte_order_mark(run_cli, tmp_path):
    text = EXAMPLE.read_text(encoding="utf-8")
    f = tmp_path / "bom.fcl"
    f.write_bytes(b"\xef\xbb\xbf" + text.encode("utf-8"))
    assert read_fcl(f) == read_fcl(EXAMPLE)
    assert parse_fcl("\ufeff" + text) == read_fcl(EXAMPLE)
    csv = tmp_path / "in.csv"
    csv.write_text("e,de\n0,0\n")
    status, _, err = run_cli("fuzzy", "eval", str(f), "--csv", str(csv))
    assert status == 0, err


def _nested(depth: int) -> str:
    text = EXAMPLE.read_text(encoding="utf-8")
    cond = "(" * depth + "e IS Z" + ")" * depth
    return text.replace("IF e IS Z AND de IS Z THEN", f"IF {cond} AND de IS Z THEN", 1)


def test_deeply_nested_parentheses_are_an_fcl_error(run_cli, tmp_path):
    f = tmp_path / "deep.fcl"
    f.write_text(_nested(5000))
    with pytest.raises(FCLError, match="nested deeper than 100"):
        read_fcl(f)
    csv = tmp_path / "in.csv"
    csv.write_text("e,de\n0,0\n")
    status, out, err = run_cli("fuzzy", "eval", str(f), "--csv", str(csv))
    _one_line_exit_2(status, err)
    assert f"{f}:" in err and out == ""


def test_moderate_nesting_still_parses():
    fis = parse_fcl(_nested(100))
    assert fis.evaluate({"e": [0.0], "de": [0.0]})["gain"].shape == (1,)
