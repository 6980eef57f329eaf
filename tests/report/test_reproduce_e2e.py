"""End to end: ``gncbench reproduce --quick`` writes a consistent report (issue: reproduction).

Checks that do not trust the report writer: every figure file exists and is referenced by the
HTML; every claim has a verdict and appears in the HTML as it is in ``results.json``; every
number in the report's tables (other than the versions table) is a number of
``results.json`` (as printed, to the digits printed; percentages may print 100 x a fraction).
"""

from __future__ import annotations

import html as html_lib
import json
import re
from pathlib import Path

import numpy as np
import pytest

VERDICTS = {"holds", "fails", "partly", "not checked"}
_NUM = re.compile(r"(?<![\w.])[-+\u2212]?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")


def _numbers(obj, out):
    if isinstance(obj, bool):
        return
    if isinstance(obj, int | float):
        out.append(float(obj))
    elif isinstance(obj, dict):
        for v in obj.values():
            _numbers(v, out)
    elif isinstance(obj, list):
        for v in obj:
            _numbers(v, out)


def _matches(token: str, pool: np.ndarray) -> bool:
    t = token.replace("\u2212", "-")
    v = float(t)
    mant = t.split("e")[0].split("E")[0]
    dec = len(mant.split(".")[1]) if "." in mant else 0
    if "e" in t.lower():
        tol = 0.5 * 10.0 ** (-dec) * 10.0 ** int(t.lower().split("e")[1]) * (1 + 1e-9)
    else:
        tol = 0.5 * 10.0 ** (-dec) * (1 + 1e-9)
    cands = np.concatenate([pool, 100.0 * pool])
    if t.startswith("-"):  # a printed minus sign must be the sign of the number
        return bool(np.any(np.abs(cands - v) <= tol))
    # unsigned tokens may print a magnitude ("max |error| 4.1 %", the ends of "a-b" ranges)
    return bool(np.any(np.abs(np.abs(cands) - abs(v)) <= tol))


@pytest.fixture(scope="module")
def quick_report(tmp_path_factory, run_cli_module):
    out = tmp_path_factory.mktemp("reproduce") / "out"
    status = run_cli_module("reproduce", "--quick", "--no-progress", "--out", str(out))
    assert status == 0
    return out


@pytest.fixture(scope="module")
def run_cli_module():
    from gncbench.cli import main

    return lambda *argv: main(list(argv))


@pytest.mark.slow
def test_report_files_and_figures(quick_report: Path):
    res = json.loads((quick_report / "results.json").read_text())
    page = (quick_report / "report.html").read_text()
    assert set(res["sections"]) >= {"tether", "flutter_plant", "flutter_linear", "flutter_fuzzy",
                                   "flutter_robustness"}
    assert len(res["figures"]) >= 10
    for rel in res["figures"]:
        f = quick_report / rel
        assert f.is_file() and f.stat().st_size > 5000, rel
        assert f"src='{rel}'" in page, rel
    on_disk = {f"figures/{p.name}" for p in (quick_report / "figures").glob("*.png")}
    assert on_disk == set(res["figures"])  # nothing unreferenced, nothing missing
    assert not list(quick_report.rglob("*.tmp*"))
    assert "<script" not in page and "http://" not in page and "https://" not in page


@pytest.mark.slow
def test_every_claim_has_a_verdict_shown_as_in_results(quick_report: Path):
    res = json.loads((quick_report / "results.json").read_text())
    page = html_lib.unescape((quick_report / "report.html").read_text())
    assert len(res["claims"]) >= 8
    for c in res["claims"]:
        assert c["verdict"] in VERDICTS
        assert c["evidence"].strip()
        assert c["claim"] in page and c["evidence"] in page
    notes = {c["note"] for c in res["claims"]}
    assert len(notes) >= 2  # both notes' claims
    # each source is a note and its section (or a model check naming its data)
    source = re.compile(r"^(Flutter note|Tether note), Secs?\. [IVX]+|^Model check: ")
    assert all(source.match(n) for n in notes), notes
    assert {n.split(",")[0] for n in notes} >= {"Flutter note", "Tether note"}


@pytest.mark.slow
def test_report_says_how_to_read_it_and_loads_offline(quick_report: Path):
    import sys

    from gncbench.report.flutter_plant_section import MODEL

    sys.path.insert(0, str(Path(__file__).parent))
    from _html_check import check_report_html

    page = html_lib.unescape((quick_report / "report.html").read_text())
    head = page.split("<h2>Contents</h2>")[0]
    assert "How to read this report" in head and MODEL in head
    check_report_html(quick_report / "report.html")


@pytest.mark.slow
def test_report_numbers_come_from_results(quick_report: Path):
    res = json.loads((quick_report / "results.json").read_text())
    page = (quick_report / "report.html").read_text()
    pool: list[float] = []
    _numbers(res["sections"], pool)
    arr = np.array(pool)
    body = page.split("id='claims'")[0]  # claims are compared as text above; versions excluded
    body = re.sub(r"<style>.*?</style>", "", body, flags=re.S)
    assert len(re.findall(r"<td[^>]*>", body)) > 200
    text = html_lib.unescape(re.sub(r"<[^>]+>", " ", body))
    tokens = _NUM.findall(text)
    bad = [t for t in tokens if not _matches(t, arr)]
    assert not bad, bad[:20]
    # The check can fail: a printed many-digit number, perturbed in its last digit, is rejected.
    long = [t for t in tokens if re.fullmatch(r"-?\d+\.\d{4,}", t)]
    assert long
    t = long[0]
    bumped = t[:-1] + str((int(t[-1]) + 5) % 10)
    assert _matches(t, arr) and not _matches(bumped, arr)


@pytest.mark.slow
def test_assumptions_page_matches_the_reproduction(quick_report):
    """``docs/assumptions.md`` is the list the reproduction uses, in the same order.

    Regenerate with ``gncbench reproduce --out DIR`` and copy ``DIR/assumptions.md``.
    """
    written = (quick_report / "assumptions.md").read_text(encoding="utf-8")
    results = json.loads((quick_report / "results.json").read_text(encoding="utf-8"))
    bullets = [line[2:] for line in written.splitlines() if line.startswith("- ")]
    assert bullets == results["assumptions"]
    assert len(bullets) >= 30
    docs = Path(__file__).resolve().parents[2] / "docs" / "assumptions.md"
    assert docs.read_text(encoding="utf-8") == written
