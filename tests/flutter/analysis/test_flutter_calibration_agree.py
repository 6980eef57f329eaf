"""The calibration command and ``flutter boundary --compare-data`` print one computation
(issue 16, item 19): both give the errors of the model with SECTION_FACTOR."""

from __future__ import annotations

import json

import pytest


@pytest.mark.slow
def test_calibration_command_agrees_with_boundary_compare_data(run_cli):
    status, out, err = run_cli("flutter", "calibration")
    assert status == 0, err
    lines = out.splitlines()
    head = lines.index(next(ln for ln in lines if ln.split()[:2] == ["mach", "q_err%"]))
    rows = [ln.split() for ln in lines[head + 1:head + 6]]
    status, out, err = run_cli("flutter", "boundary", "--compare-data", "--json")
    assert status == 0, err
    doc = json.loads(out)
    assert [float(r[0]) for r in rows] == [d["mach"] for d in doc]
    for r, d in zip(rows, doc, strict=True):
        assert r[1] == f"{100 * d['q_error']:+.1f}", (r, d)   # q error of the shipped model
        assert r[4] == f"{100 * d['f_error']:+.1f}", (r, d)
    assert rows[1][1] == "+1.4"  # Mach 0.45, the case (+1.3 with the unrounded fit)
    assert "the model uses SECTION_FACTOR = 1.0662" in lines[0]
    status, out, err = run_cli("flutter", "calibration", "--json")
    assert status == 0, err
    cal = json.loads(out)  # the JSON form carries the numbers the text prints
    assert [p["mach"] for p in cal["points"]] == [d["mach"] for d in doc]
    for r, p in zip(rows, cal["points"], strict=True):
        assert r[1:] == [f"{100 * p[k]:+.1f}" for k in ("q_error", "uncalibrated_q_error",
                                                          "leave_one_out_q_error", "f_error")]
    assert cal["section_factor_model"] == 1.0662
    assert f"{cal['section_factor_fit']:.6f}" in lines[0]


def test_rounded_factor_is_the_fit_to_four_digits():
    from gncbench.flutter.analysis.calibration import calibrate_section_factor
    from gncbench.flutter.model.wing import SECTION_FACTOR

    assert round(calibrate_section_factor().section_factor, 4) == SECTION_FACTOR
