"""The ``gncbench flutter evaluate`` text table: every row has the same column positions."""

from __future__ import annotations

import re

import pytest

from gncbench.cli.flutter_evaluate import _text

_UNITS = {"rms_*": "rms", "peak_*": "peak"}


def _point(stable: bool, **over) -> dict:
    p = {"mach": 0.5, "q_psf": 150.0, "stable": stable, "max_real_eig": -0.05,
         "rms_u_deg": 0.1, "peak_u_deg": 2.3, "rms_pitch_deg": 0.05, "rms_plunge_in": 0.02,
         "gain_margin_upper_db": 16.1, "phase_margin_deg": 25.4, "disk_margin": 0.43}
    if not stable:
        p.update(max_real_eig=0.2, rms_u_deg=None, rms_pitch_deg=None, rms_plunge_in=None,
                 gain_margin_upper_db=None, phase_margin_deg=None, disk_margin=None)
    p.update(over)
    return p


_LABELS = ("Mach", "q psf", "stable", "max Re", "rms u", "peak u", "rms th", "rms h",
           "GM+ dB", "PM deg", "disk")


def _column_ends(line: str) -> list[int]:
    return [m.end() for m in re.finditer(r"\S+", line)]


def _header_ends(header: str) -> list[int]:
    ends, pos = [], 0
    for label in _LABELS:
        pos = header.index(label, pos) + len(label)
        ends.append(pos)
    return ends


def _check_aligned(text: str) -> None:
    lines = text.splitlines()
    header, rows = lines[1], lines[3:-1]
    ends = _header_ends(header)
    assert rows
    for row in rows:
        assert len(row) == len(header), row
        assert _column_ends(row) == ends, row


def test_stable_and_unstable_rows_line_up():
    doc = {"controller": "x", "order": 2, "units": _UNITS,
           "points": [_point(True), _point(False), _point(False, peak_u_deg=None),
                      _point(False, max_real_eig=float("nan")),
                      _point(False, peak_u_deg=123456789.0, max_real_eig=98765.4321)]}
    _check_aligned(_text(doc))


@pytest.mark.slow
def test_cli_table_lines_up(run_cli):
    status, out, _ = run_cli("flutter", "evaluate", "--controller", "open-loop")
    assert status == 0
    assert " NO " in out and " yes " in out  # both kinds of rows are present
    _check_aligned(out.rstrip("\n"))
