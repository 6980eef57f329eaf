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
    controller's on the true states and the observer's, both stable), and at every stored
    stable loop and 20 seeded other samples the classification is recomputed here from the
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
    picked = sorted(loop | set(rng.choice(len(vs), 20, replace=False).tolist()))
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
