"""Every number of the README's "Results at a glance" table is printed by the command in its
row: the test runs each command and finds each number of the row in the output."""

from __future__ import annotations

import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
_NUMBER = re.compile(r"(?<![\w.])[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?(?![\w.])")


def _rows() -> list[tuple[str, str]]:
    text = README.read_text(encoding="utf-8")
    table = text.split("## Results at a glance", 1)[1].split("\n\n| |", 1)[1]
    table = table.split("\n\n", 1)[0]
    rows = []
    for line in table.splitlines()[2:]:
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 3:
            cmd = cells[2].strip("`")
            rows.append((cells[1], cmd))
    return rows


def _numbers(text: str) -> list[str]:
    text = re.sub(r"`[^`]*`", " ", text)             # code: not a measured number
    text = re.sub(r"Eq\. \(\d+[a-z]?\)", " ", text)  # equation references
    return _NUMBER.findall(text)


def _found(token: str, output: str) -> bool:
    """``token`` appears in ``output`` as a number that rounds to it."""
    want = float(token)
    decimals = len(token.split(".")[1].split("e")[0]) if "." in token else 0
    sci = "e" in token.lower()
    for got_s in _NUMBER.findall(output):
        got = float(got_s)
        if sci:
            if f"{got:.{decimals}e}" == f"{want:.{decimals}e}":
                return True
        elif round(got, decimals) == round(want, decimals) or (
                decimals == 0 and got == want):
            return True
    return False


ROWS = [r for r in _rows() if not r[1].startswith("pytest")]


def test_readme_table_parsed():
    assert len(ROWS) >= 6
    assert all(cmd.startswith(("gncbench ", "python -m gncbench")) for _, cmd in ROWS)


@pytest.mark.slow
@pytest.mark.parametrize(("cell", "cmd"), ROWS, ids=[c for _, c in ROWS])
def test_readme_number_comes_from_its_command(cell, cmd):
    argv = shlex.split(cmd)
    if argv[0] == "gncbench":
        argv = [sys.executable, "-m", "gncbench", *argv[1:]]
    else:
        argv = [sys.executable, *argv[1:]]
    res = subprocess.run(argv, capture_output=True, text=True, timeout=600, check=False)
    assert res.returncode == 0, res.stderr[-2000:]
    out = res.stdout + res.stderr
    missing = [t for t in _numbers(cell) if not _found(t, out)]
    assert not missing, f"{cmd}: numbers not in its output: {missing}"
