"""The tether report section (quick setting) and its figures."""

from __future__ import annotations

import json

import pytest

from gncbench._io import dumps_json


@pytest.mark.slow
def test_quick_section_builds_fast_with_verdicts(quick_report, quick_sections):
    """The section as built in the session's ``reproduce --quick`` (tests/conftest.py)."""
    built = quick_sections["tether"]
    sec = built.section
    # CPU time, independent of the other work on the machine (the wall time was 69 s at a
    # load average of 12 on 2 cores)
    assert built.cpu_seconds < 60
    assert sec.key == "tether"
    res = json.loads(dumps_json(sec.results))  # JSON-serialisable
    verdicts = {c.claim.rstrip("."): c.verdict for c in sec.claims}
    assert verdicts["Deployment and retrieval trajectories are symmetric about the local "
                    "vertical"] == "holds"
    # the source is the note and its section, not in the claim's text
    assert all(c.note.startswith("Tether note, Sec") for c in sec.claims)
    assert {c.note for c in sec.claims} >= {"Tether note, Sec. V, Fig. 3",
                                            "Tether note, Sec. IV, Eq. (6)"}
    assert sec.model
    assert any(c.verdict == "fails" and "fixed-duration" in c.evidence for c in sec.claims)
    # numbers shown in the html are the ones of the results
    dep = res["deployment"]
    assert f"{dep['J']:.8g}" in sec.html
    assert f"{dep['max_abs_theta_deg']:.5g}" in sec.html
    assert f"{res['design_map']['seconds']:.2f}" in sec.html
    assert res["design_map"]["n_points"] == 16
    for f in sec.figures:
        assert (quick_report / f.relpath).stat().st_size > 10_000
    assert sec.assumptions
