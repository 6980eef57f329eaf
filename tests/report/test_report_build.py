"""Tests of the report machinery (independent of the physics sections)."""

from __future__ import annotations

import json
import re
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


@pytest.mark.slow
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
    # a file gncbench did not write is never discarded: the next run refuses, naming it
    (out / "figures" / "stale.png").write_bytes(b"x")
    with pytest.raises(InputError, match=r"stale\.png"):
        reproduce(out, builders=["_fake_section"], show_progress=False)
    assert (out / "figures" / "stale.png").read_bytes() == b"x"
    (out / "figures" / "stale.png").unlink()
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
def test_reproduce_is_deterministic(tmp_path, quick_report):
    """Same seeds, same numbers: a run of the seeded Monte Carlo section alone agrees with the
    same section of the session's whole quick reproduction (run before, with the other
    sections around it) in every number of ``results.json`` except the run time (the
    robustness section draws 16 random wings per run in the quick setting)."""
    builders = ["gncbench.report.flutter_robustness_section"]
    res = reproduce(tmp_path / "run", quick=True, builders=builders, show_progress=False)
    alone = _without_timings(json.loads(res.results.read_text()))
    whole = _without_timings(json.loads((quick_report / "results.json").read_text()))
    assert set(alone["sections"]) == {"flutter_robustness"}
    for key in ("flutter_robustness",):
        a, b = (json.dumps(d["sections"][key], sort_keys=True) for d in (alone, whole))
        assert a == b, key
    assert alone["claims"] == []  # the section reports its numbers; it judges no claim
    assert set(alone["figures"]) <= set(whole["figures"]) and alone["figures"]


def test_report_explains_how_to_read_it(tmp_path):
    import html as html_lib

    from gncbench.report.build import VERDICT_MEANINGS

    res = reproduce(tmp_path / "out", builders=["_fake_section"], show_progress=False)
    page = html_lib.unescape(res.report.read_text())
    head = page.split("<h2>Contents</h2>")[0]
    assert "<h2 id='how-to-read'>How to read this report</h2>" in head
    for verdict in ("holds", "partly", "fails"):
        assert f"<dt class='{verdict}'>{verdict}</dt><dd>{VERDICT_MEANINGS[verdict]}</dd>" in head
    assert "Fake section: the numbers of a straight line." in head  # the section's model slot
    assert "<th class='t'>source</th><th class='t'>claim</th><th>verdict</th>" in page


def test_report_page_loads_offline(tmp_path):
    from _html_check import check_report_html

    res = reproduce(tmp_path / "out", builders=["_fake_section"], show_progress=False)
    check_report_html(res.report)


def test_report_checker_catches_problems(tmp_path):
    from _html_check import check_report_html

    res = reproduce(tmp_path / "out", builders=["_fake_section"], show_progress=False)
    good = res.report.read_text()
    bad = {
        "broken image": good.replace("figures/fake_line.png", "figures/missing.png"),
        "leaves the file system": good.replace("</body>", "<a href='https://x.org'>x</a></body>"),
        "external <link>": good.replace("</head>", "<link rel='stylesheet' href='a.css'></head>"),
        "<script>": good.replace("</body>", "<script>1</script></body>"),
        "outside a scroll box": good.replace("</body>", "<table><tr><td>x</td></tr></table>"
                                             "</body>"),
        "not a relative path": good.replace("src='figures/", "src='//cdn.example/"),
    }
    for why, text in bad.items():
        res.report.write_text(text)
        with pytest.raises(AssertionError, match=re.escape(why)):
            check_report_html(res.report)


@pytest.mark.slow
def test_claim_sources_and_text_reaching_the_html_name_the_notes():
    """No "issue N" or "spec" wording in the report code's strings; every claim source of
    the section modules is a note and its section, or a model check."""
    import ast

    import gncbench.flutter.studies.fuzzy as fuzzy_study
    import gncbench.flutter.studies.linear as linear_study
    import gncbench.report as report_pkg

    word = re.compile(r"\bissue\s*\d+|\bspecs?\b|\bspec page\b", re.I)
    files = [*Path(report_pkg.__file__).parent.glob("*.py"), Path(linear_study.__file__),
             Path(fuzzy_study.__file__)]
    for f in files:
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.Constant) and isinstance(node.value, str):
                assert not word.search(node.value), (f.name, node.value)
    source = re.compile(r"^(Flutter note|Tether note), (Sec|Secs)\. [IVX]+|^Model check: ")
    for f in files:
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.Call) and getattr(node.func, "id", "") in ("Claim",
                                                                              "ClaimCheck"):
                arg = node.args[0] if node.args else next(
                    (k.value for k in node.keywords if k.arg in ("note", "source")), None)
                if arg is None:
                    continue
                if isinstance(arg, ast.Constant):  # f-strings: see the section tests
                    assert source.match(arg.value), (f.name, arg.value)
