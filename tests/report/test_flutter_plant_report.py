"""Report section and figures of the flutter plant; the core does not import matplotlib."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from gncbench.report.build import reproduce


@pytest.mark.slow
def test_flutter_plant_report_section_quick(tmp_path):
    res = reproduce(tmp_path, quick=True, builders=("gncbench.report.flutter_plant_section",),
                    show_progress=False)
    doc = json.loads(res.results.read_text())
    sec = doc["sections"]["flutter_plant"]
    assert len(sec["comparison"]) == 5
    assert sec["max_abs_q_error"] < 0.05 and sec["max_abs_f_error"] < 0.05
    assert len(sec["design_points"]) == 24
    verdicts = {c["claim"][:30]: c["verdict"] for c in doc["claims"]}
    assert all(v == "holds" for v in verdicts.values()), verdicts
    assert any("static unbalance" in a.lower() for a in doc["assumptions"])
    assert any("Calibrated" in a for a in doc["assumptions"])
    for f in res.figures:
        assert f.stat().st_size > 10_000
    html = res.report.read_text()
    assert "Flutter plant and open-loop boundary" in html


def test_flutter_plant_core_does_not_import_matplotlib(subprocess_env):
    code = ("import sys, gncbench.flutter, gncbench.flutter.analysis.boundary, "
            "gncbench.flutter.analysis.calibration;"
            "import gncbench.cli.flutter_plant;"
            "print('matplotlib' in sys.modules)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       env=subprocess_env, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "False"
