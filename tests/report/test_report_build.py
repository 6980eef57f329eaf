"""Tests of the report machinery (independent of the physics sections)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

from gncbench import InputError
from gncbench.report.build import reproduce

sys.path.insert(0, str(Path(__file__).parent))


def test_reproduce_writes_report_results_and_figures(tmp_path):
    res = reproduce(tmp_path / "out", builders=["_fake_section"], show_progress=False)
    data = json.loads(res.results.read_text())
    html = res.report.read_text()
    assert data["sections"]["fake"] == {"slope": 1.0, "intercept": 0.25}
    assert data["figures"] == ["figures/fake_line.png"]
    assert (tmp_path / "out" / "figures" / "fake_line.png").stat().st_size > 1000
    assert "src='figures/fake_line.png'" in html
    assert data["claims"][0]["verdict"] == "holds"
    assert "0.25" in html and "http" not in html.replace("http-equiv", "")
    # no temporary files left behind
    assert not [p for p in (tmp_path / "out").rglob(".*tmp*")]


def test_reproduce_refuses_unwritable_output(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(InputError, match="--out"):
        reproduce(blocker / "out", builders=["_fake_section"], show_progress=False)


def test_failing_section_leaves_no_report(tmp_path):
    with pytest.raises(ModuleNotFoundError):
        reproduce(tmp_path / "o", builders=["_fake_section", "no_such_section_mod"],
                  show_progress=False)
    assert not (tmp_path / "o" / "report.html").exists()
    assert not (tmp_path / "o" / "results.json").exists()
    assert list((tmp_path / "o").iterdir()) == []  # no staging folder, no stray figure


def _visible(out: Path) -> dict[str, bytes]:
    """What a reader of ``out`` sees through the stable names (links are followed)."""
    seen = {n: (out / n).read_bytes() for n in ("report.html", "results.json", "assumptions.md")
            if (out / n).exists()}
    if (out / "figures").is_dir():
        seen.update({f"figures/{p.name}": p.read_bytes() for p in (out / "figures").iterdir()})
    return seen


def test_failing_run_leaves_the_previous_report_as_it_was(tmp_path):
    out = tmp_path / "o"
    reproduce(out, builders=["_fake_section"], show_progress=False)
    before = _visible(out)
    assert set(before) >= {"report.html", "results.json", "figures/fake_line.png"}
    tree = sorted(p.relative_to(out) for p in out.rglob("*"))
    with pytest.raises(ModuleNotFoundError):
        reproduce(out, builders=["_fake_section", "no_such_section_mod"], show_progress=False)
    assert _visible(out) == before
    assert sorted(p.relative_to(out) for p in out.rglob("*")) == tree
    # a second successful run replaces the figure folder as a whole (no stale figures)
    (out / "figures" / "stale.png").write_bytes(b"x")
    reproduce(out, builders=["_fake_section"], show_progress=False)
    assert sorted(p.name for p in (out / "figures").iterdir()) == ["fake_line.png"]


_TIMING_KEYS = {"run_seconds", "seconds", "timings", "wall_seconds"}


def _without_timings(obj):
    if isinstance(obj, dict):
        return {k: _without_timings(v) for k, v in obj.items() if k not in _TIMING_KEYS}
    if isinstance(obj, list):
        return [_without_timings(v) for v in obj]
    return obj


@pytest.mark.slow
def test_reproduce_is_deterministic(tmp_path):
    """Same seeds, same numbers: two runs of the seeded Monte Carlo and plant sections agree
    in every number of ``results.json`` except the run time (the robustness section draws
    16 random wings per run in the quick setting)."""
    builders = ["gncbench.report.flutter_plant_section",
                "gncbench.report.flutter_robustness_section"]
    docs = []
    for k in range(2):
        res = reproduce(tmp_path / f"run{k}", quick=True, builders=builders,
                        show_progress=False)
        docs.append(_without_timings(json.loads(res.results.read_text())))
    a, b = (json.dumps(d, sort_keys=True) for d in docs)
    assert a == b
