"""Report section and figures of the flutter plant; the core does not import matplotlib."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest


@pytest.mark.slow
def test_flutter_plant_report_section_quick(quick_report, quick_sections):
    """The section as built in the session's ``reproduce --quick`` (tests/conftest.py)."""
    doc = json.loads((quick_report / "results.json").read_text())
    sec = doc["sections"]["flutter_plant"]
    built = quick_sections["flutter_plant"].section
    assert len(sec["comparison"]) == 5
    assert sec["max_abs_q_error"] < 0.05 and sec["max_abs_f_error"] < 0.05
    assert len(sec["design_points"]) == 24
    verdicts = {c.claim[:30]: c.verdict for c in built.claims}
    assert verdicts and all(v == "holds" for v in verdicts.values()), verdicts
    assert any("static unbalance" in a.lower() for a in built.assumptions)
    assert any("Calibrated" in a for a in built.assumptions)
    assert built.figures
    for f in built.figures:
        assert (quick_report / f.relpath).stat().st_size > 10_000
    html = (quick_report / "report.html").read_text()
    assert "Flutter plant and open-loop boundary" in html


@pytest.mark.slow
def test_flutter_plant_core_does_not_import_matplotlib(subprocess_env):
    code = ("import sys, gncbench.flutter, gncbench.flutter.analysis.boundary, "
            "gncbench.flutter.analysis.calibration;"
            "import gncbench.cli.flutter_plant;"
            "print('matplotlib' in sys.modules)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       env=subprocess_env, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "False"
