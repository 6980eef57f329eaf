"""The stored six-times-budget envelope designs of docs/flutter_fuzzy.md
(:mod:`docs_stored_designs`): what their commands wrote, evaluated independently, and the docs
check that reads them fails on a changed design or a changed command."""

from __future__ import annotations

import json

import numpy as np
import pytest

import test_docs_examples as ex
from docs_commands import ROOT, mismatches
from docs_stored_designs import STORED_DESIGNS, evaluate_document


def _text(r_min: float) -> str:
    return (ROOT / "tests" / STORED_DESIGNS[r_min]).read_text(encoding="utf-8")


def _source(r_min: float):
    (src,) = [s for s in ex.SOURCES if s.stored == STORED_DESIGNS[r_min]]
    return src


@pytest.mark.slow
@pytest.mark.parametrize("r_min", sorted(STORED_DESIGNS))
def test_stored_design_is_what_its_command_verified(r_min) -> None:
    """The evaluation from the gains alone equals the command's own verification (its
    401-gain grid at all 24 points, its compensator abscissa); the exact test over the
    continuous Kfuzz interval finds the same stable points and per-point worst real parts."""
    doc = json.loads(_text(r_min))
    assert doc["record"]["r_min"] == r_min
    ver = doc["verification"]
    e = evaluate_document(_text(r_min))
    assert e["worst_real"] == pytest.approx(ver["envelope_worst_real"], rel=1e-9)
    assert e["stable_points"] == ver["stable_points"]
    assert e["compensator_abscissa"] == pytest.approx(ver["compensator_abscissa"], rel=1e-9)
    np.testing.assert_allclose(e["exact_worst"], ver["per_point_max_real"], rtol=1e-6,
                               atol=1e-9)
    assert e["exact_stable"] == [r < 0 for r in ver["per_point_max_real"]]
    assert ver["influence"] >= r_min * (1 - 1e-9)


@pytest.mark.slow
def test_a_changed_stored_design_fails_the_docs_check() -> None:
    """K3 changed by 5 % in the stored document: the page's row no longer matches."""
    src = _source(1.5)
    doc = json.loads(_text(1.5))
    doc["gains"]["k3_s2"] *= 1.05
    page = ex._page_text(src)
    assert not [m for n in src.numbers for m in mismatches(n, page, _text(1.5))]
    assert [m for n in src.numbers for m in mismatches(n, page, json.dumps(doc))]


@pytest.mark.slow
def test_a_stored_document_must_name_the_page_command() -> None:
    src = _source(2.0)
    doc = json.loads(_text(2.0))
    assert ex._stored_output(src, json.dumps(doc))
    for old, new in (("--popsize 10", "--popsize 8"), ("--min-influence 2.0", "--min-influence 3"),
                     ("--out tests/data/", "--out elsewhere/")):
        changed = dict(doc, command=doc["command"].replace(old, new))
        assert changed["command"] != doc["command"], old
        with pytest.raises(AssertionError):
            ex._stored_output(src, json.dumps(changed))
