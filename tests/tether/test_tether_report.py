"""The tether report section (quick setting) and its figures."""

from __future__ import annotations

import json
import time

import pytest

from gncbench._io import dumps_json
from gncbench.report.build import ReportContext


@pytest.mark.slow
def test_quick_section_builds_fast_with_verdicts(tmp_path):
    from gncbench.report import tether_section

    t0 = time.perf_counter()
    sec = tether_section.build(ReportContext(out_dir=tmp_path, quick=True))
    assert time.perf_counter() - t0 < 60  # generous: the machine is shared
    assert sec.key == "tether"
    res = json.loads(dumps_json(sec.results))  # JSON-serialisable
    verdicts = {c.claim.rstrip("."): c.verdict for c in sec.claims}
    # every verdict pinned (docs/tether.md, "Results"), whichever way it falls
    assert [c.verdict for c in sec.claims] == ["holds", "holds", "partly", "partly", "fails",
                                               "partly"]
    assert verdicts["Deployment and retrieval trajectories are symmetric about the local "
                    "vertical"] == "holds"
    assert verdicts["Choosing tau_f so that t*(tau_f) = t*_f gives the optimal trajectory "
                    "under the constraint on the final real time"] == "fails"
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
        assert (tmp_path / f.relpath).stat().st_size > 10_000
    assert sec.assumptions
