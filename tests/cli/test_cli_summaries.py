"""What the commands say they did: results on stdout, progress on stderr (issue 16, item 17)."""

from __future__ import annotations

import json
from types import SimpleNamespace

import pytest


@pytest.fixture
def fake_evaluation(monkeypatch):
    """``flutter evaluate`` without the 24-point evaluation (the export is what is tested)."""
    import gncbench.flutter.evaluation.evaluate as cli

    doc = {"controller": "lqg", "order": 16, "points": [],
           "units": {"rms_*": "rms", "peak_*": "peak"}}
    monkeypatch.setattr(cli, "evaluate_controller",
                        lambda law: SimpleNamespace(to_cli_json=lambda: dict(doc)))
    # no points, so no margin summary to add beside the verdict
    monkeypatch.setattr("gncbench.cli.flutter_evaluate._linear_summary", lambda ev: {})


@pytest.mark.slow
def test_export_mat_says_what_it_wrote(run_cli, tmp_path, fake_evaluation):
    import scipy.io

    target = tmp_path / "k.mat"
    status, out, err = run_cli("flutter", "evaluate", "--controller", "lqg", "--export-mat",
                               str(target))
    assert status == 0, err
    assert f"exported: {target} (MATLAB .mat: the 16-state controller lqg" in out
    assert scipy.io.loadmat(target)["lqg"]["A"][0, 0].shape == (16, 16)  # what it says
    target.unlink()
    status, out, err = run_cli("flutter", "evaluate", "--controller", "lqg", "--export-mat",
                               str(target), "--json")
    assert status == 0, err
    assert json.loads(out)["exported_mat"] == str(target)  # stdout stays one JSON document
    assert f"exported: {target}" in err and target.is_file()


def test_reproduce_prints_its_summary_on_stdout(run_cli, monkeypatch, tmp_path):
    import gncbench.report.build as cli

    res = SimpleNamespace(report=tmp_path / "report.html", results=tmp_path / "results.json",
                          figures=("a.png", "b.png"), seconds=1.25)

    def fake(out, *, quick, show_progress):
        import sys

        print("progress: section 1/1", file=sys.stderr)
        return res

    monkeypatch.setattr(cli, "reproduce", fake)
    status, out, err = run_cli("reproduce", "--out", str(tmp_path / "o"), "--quick")
    assert status == 0
    assert out == (f"report: {res.report}\nresults: {res.results}\nfigures: 2\n"
                   "time: 1.2 s\n")
    assert "report:" not in err and "progress" in err


def test_sensitivity_table_has_a_header(run_cli, monkeypatch):
    from gncbench.flutter.studies import sensitivity
    from gncbench.flutter.studies.sensitivity import VariantResult

    monkeypatch.setattr(sensitivity, "run_variants", lambda: (
        VariantResult("nominal", 24, 24), VariantResult("sensor", 3, 17)))
    status, out, err = run_cli("flutter", "sensitivity")
    assert status == 0, err
    lines = out.splitlines()
    assert lines[0].startswith("design points stabilised (of 24) by the full-order LQG")
    assert lines[1].split() == ["lqg", "red", "variant"]
    assert lines[2].split() == ["24", "24", "nominal"] and lines[3].split() == ["3", "17",
                                                                                 "sensor"]
    # the columns line up under their header
    assert lines[1].index("variant") == lines[2].index("nominal")
    assert lines[1].index("red") + 3 == lines[3].index("17") + 2
    status, out, err = run_cli("flutter", "sensitivity", "--json")
    assert status == 0, err
    assert json.loads(out) == {"n_points": 24, "variants": [
        {"name": "nominal", "lqg_stable": 24, "reduced_stable": 24},
        {"name": "sensor", "lqg_stable": 3, "reduced_stable": 17}]}
