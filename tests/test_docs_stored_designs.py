"""The stored six-times-budget envelope designs of docs/flutter_fuzzy.md
(:mod:`docs_stored_designs`): what their commands wrote, evaluated independently, and the docs
check that reads them fails on a changed design or a changed command."""

from __future__ import annotations

import json

import numpy as np
import pytest

import test_docs_examples as ex
from docs_commands import ROOT, mismatches
from docs_stored_designs import STORED_DESIGNS


def _text(r_min: float) -> str:
    return (ROOT / "tests" / STORED_DESIGNS[r_min]).read_text(encoding="utf-8")


def _source(r_min: float):
    (src,) = [s for s in ex.SOURCES if s.stored == STORED_DESIGNS[r_min]]
    return src


@pytest.mark.parametrize("r_min", sorted(STORED_DESIGNS))
def test_stored_design_is_the_pages_design(r_min) -> None:
    """Each stored document is the envelope design at its R_min, meets its influence bound,
    and was searched on the page's budget (its evaluation against the page is the docs test
    of the table, ``test_docs_examples.py``, which also checks the document's per-point
    record against the exact frozen-gain test)."""
    doc = json.loads(_text(r_min))
    assert doc["design"] == "envelope" and doc["record"]["r_min"] == r_min
    assert doc["verification"]["influence"] >= r_min * (1 - 1e-9)
    assert (doc["record"]["popsize"], doc["record"]["de_maxiter"],
            doc["record"]["nm_maxiter"]) == (10, 30, 200)
    assert doc["record"]["evaluations"] <= 1956


@pytest.mark.slow
def test_a_changed_stored_design_fails_the_docs_check() -> None:
    """The stored document with K3 changed by 5 % (its record no longer that of its gains),
    or the page's row changed in its last digit: the docs check of the table fails."""
    src = _source(1.5)
    page = ex._page_text(src)

    def fails(page_text: str, stored: str) -> bool:
        try:
            return bool([m for n in src.numbers for m in mismatches(n, page_text, stored)])
        except AssertionError:
            return True

    assert not fails(page, _text(1.5))
    doc = json.loads(_text(1.5))
    doc["gains"]["k3_s2"] *= 1.05
    assert fails(page, json.dumps(doc))
    assert "| 1.5 | +0.1202 1/s |" in page
    assert fails(page.replace("| 1.5 | +0.1202 1/s |", "| 1.5 | +0.1203 1/s |"), _text(1.5))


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


def _observer_script():
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "fuzzy_observer_speed", ROOT / "docs" / "examples" / "fuzzy_observer_speed.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.slow
def test_stored_observer_speed_sample_rechecked_in_part() -> None:
    """tests/data/fuzzy_observer_speed.json (docs/flutter_fuzzy.md, "Observer"), what the
    page's script writes: its sample is the script's seeded sample, the stable loops are the
    same for both speed factors (separation: the loop's poles at the design point are the
    controller's on the true states and the observer's, both stable), and at 30 seeded samples
    (10 stored with a stable loop and compensator at 1.5, 10 with a stable loop only, 10
    unstable) the classification is recomputed here from the
    frozen-gain eigenvalues (the loop by the K3-affine parts of the max-q loop, the
    compensator by ``controller_matrices``, at both speed factors)."""
    from gncbench.flutter.controllers.fuzzy import design as fd
    from gncbench.flutter.controllers.fuzzy.controller import controller_matrices
    from gncbench.flutter.controllers.fuzzy.observer import design_observer
    from gncbench.flutter.model.conditions import DESIGN_POINTS
    from gncbench.flutter.model.plant import plant

    doc = json.loads((ROOT / "tests" / "data" / "fuzzy_observer_speed.json").read_text())
    script = _observer_script()
    assert doc["command"] == ("PYTHONPATH=src python docs/examples/fuzzy_observer_speed.py "
                              "--out tests/data/fuzzy_observer_speed.json")
    assert (doc["samples"], doc["seed"], doc["frozen_gains"]) == (
        script.SAMPLES, script.SEED, script.FROZEN_GAINS)
    vs = script.samples()
    by = {float(s): v for s, v in doc["speed_factors"].items()}
    assert sorted(by) == sorted(script.SPEED_FACTORS)
    loop = {tuple(v["stable_loop"]) for v in by.values()}
    assert len(loop) == 1
    loop = set(loop.pop())
    rng = np.random.default_rng(7)
    comp = set(by[1.5]["stable_compensator"])
    others = [i for i in range(len(vs)) if i not in loop]
    picked = sorted(set(rng.choice(sorted(comp), 10, replace=False).tolist())
                    | set(rng.choice(sorted(loop - comp), 10, replace=False).tolist())
                    | set(rng.choice(others, 10, replace=False).tolist()))
    dp = plant(DESIGN_POINTS.max_q_point)
    observers = {s: design_observer(dp, speed_factor=s, min_damping=fd.OBSERVER_DAMPING)
                 for s in by}
    parts = fd.loop_parts(observers[1.5], dp)
    for i in picked:
        gains, kmin = fd.gains_from_vector(vs[i])
        ks = np.linspace(kmin, 1.0, doc["frozen_gains"])
        lp = fd._loop(parts, gains)
        n = lp.n_plant + lp.n_controller
        stable = np.linalg.eigvals(np.array([lp.a(float(k))[:n, :n] for k in ks])
                                   ).real.max() < 0
        assert stable == (i in loop), i
        a2, a4 = gains.coefficients(ks)
        for s, obs in observers.items():
            comp = np.linalg.eigvals(np.array([controller_matrices(obs, gains.k3, float(x),
                                                                   float(y))[0]
                                               for x, y in zip(a2, a4, strict=True)]))
            assert (stable and comp.real.max() < 0) == (i in by[s]["stable_compensator"]), (s, i)
