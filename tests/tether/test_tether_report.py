"""The tether report section (quick setting) and its figures."""

from __future__ import annotations

import json

import pytest

from gncbench._io import dumps_json


@pytest.mark.slow
def test_quick_section_builds_with_verdicts(quick_report, quick_sections):
    """The section as built in the session's ``reproduce --quick`` (tests/conftest.py)."""
    built = quick_sections["tether"]
    sec = built.section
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
        assert (quick_report / f.relpath).stat().st_size > 10_000
    assert sec.assumptions


def test_claims_are_judged_in_the_study_on_its_numbers():
    """The verdicts follow the numbers: a broken symmetry or a non-zero end state fails."""
    from gncbench.tether.study import SYMMETRY_TOL, judge_claims

    row = {"J": 1.0, "path_length": 9.5, "path_length_sq_over_2tf": 0.9, "hamiltonian": 0.1,
           "max_abs_theta_deg": 10.0, "tension_min": 0.5, "l_dot_initial": 1.0,
           "l_dot_final": 1.0, "impulse_initial": -0.1, "impulse_final": -0.1,
           "resim_theta_end_deg": 0.0}
    r = {"symmetry": {"max_dx": 0.0, "max_dy": 0.0, "max_end_state": 0.0,
                      "max_abs_y_over_longest": 0.2},
         "deployment": row, "retrieval": row, "deployment_fixed_duration": row,
         "fixed_duration_J_reduction": 0.1}
    first = {c.note: c.verdict for c in judge_claims(r)}
    assert first["Tether note, Sec. V, Fig. 3"] == "holds"
    assert first["Tether note, Sec. V, Fig. 2"] == "holds"
    r["symmetry"] = {**r["symmetry"], "max_dx": 10 * SYMMETRY_TOL, "max_end_state": 1e-6}
    second = {c.note: c.verdict for c in judge_claims(r)}
    assert second["Tether note, Sec. V, Fig. 3"] == "fails"
    assert second["Tether note, Sec. V, Fig. 2"] == "fails"


def test_the_report_judges_no_claim():
    """Claims are built in the studies only: no report module constructs a Claim."""
    import ast
    from pathlib import Path

    import gncbench.report

    for f in sorted(Path(gncbench.report.__file__).parent.glob("*.py")):
        tree = ast.parse(f.read_text(encoding="utf-8"))
        calls = [n for n in ast.walk(tree) if isinstance(n, ast.Call)
                 and isinstance(n.func, ast.Name) and n.func.id == "Claim"]
        assert not calls, f"{f.name} builds a Claim"
