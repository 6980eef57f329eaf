"""docs/flutter_robustness.md's results from the stored per-sample records of its three
1000-sample runs (:mod:`robustness_records`), in the slow suite.

The runs take about a minute each; their numbers are checked end to end only with
``GNCBENCH_DOCS_EXPENSIVE=1`` (``tests/test_docs_examples.py``). Here, without running them:

1. the stored records are the commands' samples: a few samples of each run (picked by a fixed
   seed, and the page's worst cases) are recomputed from scratch on the command's code path
   (its study, its case function on the sweep engine's per-case stream ``case_rng(1, i)``)
   and must equal the stored records, and the study is the command's (its SHA-256 digest is
   the run's);
2. the page's numbers are the reduction of the stored records by the library's own
   :func:`gncbench.flutter.studies.robustness.summarise` (the JSON document of the command),
   by the same :class:`docs_commands.Number` declarations as the expensive check (the
   ``recorded`` Sources of ``test_docs_examples.SOURCES``).

All in one worker process (one design of the studies: the ``robustness_runs`` fixture,
grouped by tests/conftest.py).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import robustness_records as rr
import test_docs_examples as ex
from docs_commands import mismatches, normalise, parse_command

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def robustness_runs():
    """The stored records and the runs' studies (:mod:`robustness_records`, designed once
    per process): the tests using it share one worker (``tests/conftest.py``)."""
    return rr


RECOMPUTED = 6
"""Samples of each run recomputed from scratch, besides the page's worst cases."""

_PICK_SEED = 20261220


def _picked(run: str) -> list[int]:
    """``RECOMPUTED`` samples by a fixed seed, and the first ``worst_nominally_stable`` sample
    of each controller (the page's worst cases)."""
    n = rr.load()["sets"][rr.RECORD_SET[run]].draws.size
    picked = np.random.default_rng(_PICK_SEED).choice(n, RECOMPUTED, replace=False)
    doc = json.loads(rr.summary(run))
    worst = {c["worst_nominally_stable"][0]["sample"] for c in doc["controllers"].values()
             if c["worst_nominally_stable"]}
    return sorted({*(int(i) for i in picked), *worst})


@pytest.mark.parametrize("run", list(rr.COMMANDS))
def test_the_study_is_the_commands(robustness_runs, run):
    """The study the records are reduced with is the one the command ran (its digest covers
    the model, points, filter and every nominal controller matrix)."""
    assert rr.setup(run).digest == rr.load()["runs"][run]["setup_digest"], (
        "the controllers design differently on this machine (BLAS, CPU): regenerate "
        "tests/data/robustness_seed1_1000.npz (tests/robustness_records.py)")


def test_the_digest_is_the_sha256_of_the_studys_json_text(robustness_runs):
    """The setup's digest is the SHA-256 of ``dumps_json`` of the study (its digest field
    empty), as the results-file fingerprint states."""
    import hashlib

    from gncbench._io import dumps_json, to_jsonable
    from gncbench.flutter.studies.robustness.setup import STUDY_VERSION

    st = rr.setup("conditioned")
    doc = to_jsonable(st)
    doc["digest"] = ""
    text = dumps_json([STUDY_VERSION, doc], indent=None)
    assert st.digest == hashlib.sha256(text.encode("utf-8")).hexdigest()


@pytest.mark.parametrize("run", list(rr.COMMANDS))
def test_stored_records_are_the_commands_samples(robustness_runs, run):
    rs = rr.load()["sets"][rr.RECORD_SET[run]]
    names = rr.setup(run).controller_names
    picked = _picked(run)
    assert len(picked) >= RECOMPUTED
    for i in picked:
        assert rr.recompute(run, i) == rs.value(i, names), (run, i)


def test_a_changed_record_is_noticed(robustness_runs):
    """The comparison would see one stored eigenvalue off in its last stored digit."""
    rs = rr.load()["sets"]["unconditioned"]
    names = rr.setup("default").controller_names
    i = _picked("default")[0]
    v = rs.value(i, names)
    v["max_real_eig"]["lqg"][3] = float(np.nextafter(np.float32(v["max_real_eig"]["lqg"][3]),
                                                     np.float32(1.0)))
    assert rr.recompute("default", i) != v


def test_the_records_summary_is_the_json_document(robustness_runs):
    """The reduction of the stored records has the command's JSON fields and counts."""
    doc = json.loads(rr.summary("conditioned"))
    assert doc["samples"] == 1000 and doc["seed"] == 1 and doc["n_failed"] == 0
    assert list(doc["controllers"]) == ["open-loop", "lqg", "lqg-scheduled", "reduced"]
    pts = doc["controllers"]["lqg"]["points"]
    assert len(pts) == 24 and all(p["n"] == 1000 for p in pts)
    assert doc["diagnostics"]["draws_per_sample"] > 1.0


_RECORDED = [s for s in ex.SOURCES if s.recorded]


@pytest.mark.parametrize("src", _RECORDED, ids=ex._source_id)
def test_docs_number_comes_from_its_records(robustness_runs, src):
    """The page's numbers against the summary of the stored records of the page's command
    (the same Number declarations the expensive check runs against the command)."""
    cmd = ex._command_of(src)
    line = " ".join(parse_command(cmd.line, src.page, as_written=True).argv)
    assert normalise(line) == rr.COMMANDS[src.recorded], (line, src.recorded)
    out = rr.summary(src.recorded)
    text = ex._page_text(src)
    bad = [m for n in src.numbers for m in mismatches(n, text, out)]
    assert not bad, bad


def test_every_expensive_robustness_source_has_its_records():
    """Each expensive Source of the page's 1000-sample runs is also checked here."""
    for s in ex.SOURCES:
        if s.page == "flutter_robustness.md" and s.expensive:
            assert s.recorded in rr.COMMANDS, s.command
