"""Report section "flutter_robustness" (quick setting) and its figure."""

from __future__ import annotations

import json

import pytest

pytestmark = pytest.mark.slow  # the session's quick reproduction (tests/conftest.py)


def test_robustness_section_quick(quick_report, quick_sections):
    data = json.loads((quick_report / "results.json").read_text())
    sec = data["sections"]["flutter_robustness"]
    html = (quick_report / "report.html").read_text()
    fig = quick_report / sec["figure"]
    assert fig.stat().st_size > 10_000 and f"src='{sec['figure']}'" in html
    assert sec["samples"] == 16 and sec["n_failed"] == 0
    assert {"open-loop", "lqg", "reduced"} <= set(sec["controllers"])
    for name, c in sec["controllers"].items():
        assert len(c["points"]) == 24
        for p in c["points"]:
            # every printed estimate is the one in results.json
            cell = (f"{p['p_stable']:.3f}{'' if p['nominal_stable'] else '*'} "
                    f"[{p['ci_low']:.2f}, {p['ci_high']:.2f}]")
            assert cell in html, (name, cell)
        for w in c["worst"][:3]:
            assert f"{w['max_real_eig']:.3f}" in html
    from gncbench.flutter.studies.robustness import UncertaintyModel

    n_params = len(UncertaintyModel().names())  # one assumption per uncertain parameter
    assumptions = quick_sections["flutter_robustness"].section.assumptions
    assert len([a for a in assumptions if a.startswith("Robustness:")]) == n_params
    assert len([a for a in data["assumptions"] if a.startswith("Robustness:")]) == n_params
    cond = sec["conditioned"]
    assert cond["samples"] == 8 and cond["diagnostics"]["data_filter"]["tolerance"] == 0.1
    assert f"acceptance {cond['diagnostics']['acceptance']:.2f}" in html
    assert "lqg-scheduled" in cond["controllers"]
