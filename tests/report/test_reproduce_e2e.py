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


# ``quick_report`` (tests/conftest.py): one ``gncbench reproduce --quick`` run for the session.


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


def _table_cells(page: str) -> list[tuple[str, str]]:
    """``(attributes, text)`` of every ``<td>`` of the page."""
    return [(a, html_lib.unescape(re.sub(r"<[^>]+>", "", t)))
            for a, t in re.findall(r"<td([^>]*)>(.*?)</td>", page, flags=re.S)]


@pytest.mark.slow
def test_every_table_fits_an_800_px_window(quick_report: Path):
    """No table is wider than the page at 800 px (nor, a fortiori, at 1280 px)."""
    import sys

    sys.path.insert(0, str(Path(__file__).parent))
    from _table_width import REPORT_COLUMN_800_PX, min_widths

    widths = min_widths((quick_report / "report.html").read_text(encoding="utf-8"))
    assert len(widths) >= 20
    wide = [(h, round(w)) for h, w in widths if w > REPORT_COLUMN_800_PX]
    assert not wide, wide


@pytest.mark.slow
def test_tables_print_diverged_not_digits_and_align_text_left(quick_report: Path):
    from gncbench.report._format import DIVERGED_ABOVE

    page = (quick_report / "report.html").read_text(encoding="utf-8")
    cells = _table_cells(page.split("<h2>Versions")[0])
    # numeric cells only: a text cell may cite a report number (NASA TM-104211)
    huge = [t for a, t in cells if "class='t'" not in a for tok in _NUM.findall(t)
            if abs(float(tok.replace("\u2212", "-"))) > DIVERGED_ABOVE]
    assert not huge, huge[:5]
    heads = re.findall(r"<th(?: [^>]*)?>(.*?)</th>", page)
    assert heads and "Kfuzz range" not in heads  # 0.116-0.920 in every row said nothing
    margins = page.split("<h3>Margins at the plant input")[1].split("</table>")[0]
    assert "diverged" not in margins  # an infinite gain margin is no divergence
    prose = [(a, t) for a, t in cells if len(re.findall("[A-Za-z]{2,}", t)) >= 4]
    assert prose and all("class='t'" in a for a, _ in prose), [t for a, t in prose
                                                              if "class='t'" not in a][:3]
    text = html_lib.unescape(re.sub(r"<[^>]+>", " ", page))
    assert not re.search(r"\binf s\b", text)  # a time constant of 'inf s' says nothing


@pytest.mark.slow
def test_report_states_the_unknowns_instead_of_dashes(quick_report: Path):
    res = json.loads((quick_report / "results.json").read_text())
    page = (quick_report / "report.html").read_text(encoding="utf-8")
    # the fixed-duration retrieval is re-simulated like the other three trajectories
    for key in ("deployment", "retrieval", "deployment_fixed_duration",
                "retrieval_fixed_duration"):
        assert abs(res["sections"]["tether"][key]["resim_theta_end_deg"]) < 1e-6, key
    # 'highest q stable' of a controller stable to the end of the scan says so
    bnd = page.split("<h3>Closed-loop flutter boundary</h3>")[1].split("</table>")[0]
    rows = [[html_lib.unescape(re.sub(r"<[^>]+>", "", c)) for c in
             re.findall(r"<td[^>]*>(.*?)</td>", r)] for r in re.findall(r"<tr>(.*?)</tr>", bnd)]
    rows = [r for r in rows if r]
    assert rows and all(r[2] != "-" for r in rows)
    stable_to_end = [b for bl in res["sections"]["flutter_linear"]["boundaries"].values()
                     for b in bl if b["q_flutter_psf"] is None and b["stable_intervals_psf"]]
    assert stable_to_end  # lqg-scheduled is stable up to 500 psf
    assert sum(r[2] == f">= {stable_to_end[0]['q_max_psf']:g} (scan limit)"
               for r in rows) == len(stable_to_end)


@pytest.mark.slow
def test_r12_and_air_at_their_own_speeds_of_sound_from_one_source(quick_report: Path):
    from gncbench.flutter.model.conditions import MEDIA

    res = json.loads((quick_report / "results.json").read_text())["sections"]["flutter_plant"]
    text = html_lib.unescape(re.sub(r"<[^>]+>", " ",
                                    (quick_report / "report.html").read_text(encoding="utf-8")))
    a = {k: MEDIA[k].speed_of_sound_ftps for k in ("air", "r12")}
    assert res["speed_of_sound_ftps"] == a
    c = res["r12_vs_air_own_conditions"]
    assert (c["a_air_ftps"], c["a_r12_ftps"]) == (a["air"], a["r12"])
    assert max(abs(c["q_change"]["min"]), abs(c["q_change"]["max"])) > 1e-3  # it moves
    assert "+0.0 % to +0.0 %" not in text
    assert f"(air, a = {a['air']:g} ft/s)" in text  # the boundary table's heading
    assert f"in air (a = {a['air']:g} ft/s) and in R-12 (a = {a['r12']:g} ft/s)" in text  # figure
    assert "1117" not in text  # the mean of the measured points is not the curve's a
