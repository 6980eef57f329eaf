"""The "flutter_linear" report section, end to end (quick setting)."""

from __future__ import annotations

import json

import pytest


@pytest.mark.slow
def test_section_builds_with_claims_and_figures(quick_report, quick_sections):
    """The section as built in the session's ``reproduce --quick`` (tests/conftest.py)."""
    doc = json.loads((quick_report / "results.json").read_text())
    sec = doc["sections"]["flutter_linear"]
    built = quick_sections["flutter_linear"].section
    assert len(sec["evaluations"]["reduced"]["points"]) == 24
    assert sec["reduced"]["order"] == 6 and len(sec["reduced"]["hankel_singular_values"]) >= 6
    assert {c.verdict for c in built.claims} <= {"holds", "fails", "partly"}
    assert len(built.claims) == 2
    figures = [quick_report / f.relpath for f in built.figures]
    names = {p.name for p in figures}
    assert {"flutter_linear_responses.png", "flutter_linear_poles.png",
            "flutter_linear_hsv.png", "flutter_linear_boundary.png"} <= names
    assert all(p.stat().st_size > 10_000 for p in figures)
    html = (quick_report / "report.html").read_text()
    assert "Hankel singular value" in html and "flutter boundary" in html
    # the nominal units and the disk margin beside every linear verdict
    assert sec["weights_units"] == "ft, rad; y in ft/s^2"
    assert [c["verdict"] for c in sec["claims"]] == ["partly", "holds"]
    for n in ("lqg", "lqg-scheduled", "reduced"):
        assert sec["evaluations"][n]["verdict"].startswith("stabilises 24 of 24, thinnest disk "
                                                           "margin ")
        assert f"<code>{n}</code> {sec['evaluations'][n]['verdict']}" in html
        assert f"{n} disk alpha" in html
    assert ("<code>reduced</code> stabilises 24 of 24, thinnest disk margin 0.22 at Mach 0.5, "
            "200 psf") in html
    assert any("NASA/TP-1998-206270" in a for a in built.assumptions)


@pytest.mark.slow
def test_core_modules_do_not_import_matplotlib():
    """Static check of this part's core modules (no matplotlib import anywhere in them)."""
    import ast
    from pathlib import Path

    import gncbench.cli
    import gncbench.flutter

    root = Path(gncbench.flutter.__file__).parent
    files = [*sorted(root.rglob("*.py")),
             Path(gncbench.cli.__file__).parent / "flutter_evaluate.py"]
    for f in files:
        tree = ast.parse(f.read_text())
        for node in ast.walk(tree):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module]
            assert not any(n.split(".")[0] == "matplotlib" for n in names), f


@pytest.mark.slow
def test_core_import_does_not_load_matplotlib(subprocess_env):
    """At run time too: python-control (which imports matplotlib) is imported lazily."""
    import subprocess
    import sys

    code = ("import sys; import gncbench.flutter.evaluation.evaluate, "
            "gncbench.flutter.studies.linear, "
            "gncbench.flutter.controllers, gncbench.flutter.analysis.simulate; "
            "print('matplotlib' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], env=subprocess_env, capture_output=True,
                         text=True, check=True)
    assert out.stdout.strip() == "False"


@pytest.mark.parametrize("module", [
    "gncbench.flutter.controllers.lqg",
    "gncbench.flutter.controllers.reduced",
    "gncbench.flutter.analysis.simulate",
    "gncbench.flutter.analysis.margins",
])
def test_modules_have_docstring_examples(module):
    """Each module has examples; tests/test_docs_examples.py runs them (once, every module)."""
    import doctest
    import importlib

    found = doctest.DocTestFinder().find(importlib.import_module(module))
    assert sum(len(t.examples) for t in found) > 0
