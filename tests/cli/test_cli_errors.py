"""Command-line errors: one line on standard error, exit status 2, no traceback."""

from __future__ import annotations

import pytest


def _one_line_exit_2(status: int, err: str) -> str:
    assert status == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("gncbench: error: "), err
    assert "Traceback" not in err
    return lines[0]


# -- item 9: argument errors are one line; negative numbers in any notation parse as values


@pytest.mark.parametrize("value", ["-1e-8", "-1E-8", "-1.5e+3", "-.5", "-inf"])
def test_negative_scientific_numbers_parse_as_values(run_cli, value):
    status, out, err = run_cli("tether", "solve", "--l0", "1", "--lf", "10", "--tol", value)
    line = _one_line_exit_2(status, err)
    assert "--tol" in line and "out of range" in line
    assert out == ""


@pytest.mark.parametrize("argv", [
    ("tether", "solve", "--l0", "1"),                      # missing --lf
    ("tether", "solve", "--l0", "x", "--lf", "2"),         # not a number
    ("tether", "solve", "--l0", "1", "--lf", "2", "--formulation", "bogus"),
    ("tether", "bogus"),
    ("flutter", "boundary", "--mach"),
    ("fuzzy", "eval", "f.fcl"),
    (),
    ("--bogus",),
])
def test_argument_errors_are_one_line(run_cli, argv):
    status, out, err = run_cli(*argv)
    _one_line_exit_2(status, err)
    assert "usage:" not in err
    assert out == ""


def test_argument_error_names_the_command_and_option(run_cli):
    status, _, err = run_cli("tether", "solve", "--l0", "1")
    line = _one_line_exit_2(status, err)
    assert "tether solve" in line and "--lf" in line
