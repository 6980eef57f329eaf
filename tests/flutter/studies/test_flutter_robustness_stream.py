"""The robustness study streams (issue 16, item 15): each sample is reduced as it arrives and
none is kept, the reduction equals the batch reduction of all the samples bit for bit in any
order of arrival, the seeded result is pinned, and memory does not grow with the samples."""

from __future__ import annotations

import json
import math
import random
import tracemalloc
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from gncbench._io import dumps_json
from gncbench.errors import InputError
from gncbench.flutter.model.conditions import FlightCondition
from gncbench.flutter.studies.robustness import (
    STABILITY_CRITERION,
    PointEstimate,
    RobustnessAccumulator,
    RobustnessResult,
    WorstCase,
    evaluate_perturbation,
    evaluate_sample,
    prepare_study,
    run_robustness,
    summarise,
)
from gncbench.flutter.studies.robustness.results import MAX_FAILURES_LISTED
from gncbench.sweep import CaseOutcome, run_sweep, wilson_interval

LINEAR = ("open-loop", "lqg", "reduced")
GOLDEN = Path(__file__).with_name("data") / "robustness_seed123_linear50.json"


@pytest.fixture(scope="module")
def setup():
    return prepare_study(LINEAR)


@pytest.fixture(scope="module")
def one_point():
    """The cheapest study: the open loop at one point (one plant per sample)."""
    return prepare_study(["open-loop"], points=[FlightCondition(0.5, 100.0)])


def _stable_json(res: RobustnessResult) -> str:
    """The JSON document without the wall times (the only fields a rerun changes)."""
    doc = res.to_json()
    doc.pop("seconds")
    doc["sweep"] = {k: v for k, v in doc["sweep"].items() if k != "wall_seconds"}
    return dumps_json(doc)


# ------------------------------------------------------------------ the batch reference
# The reduction of every outcome at once, as it was before the study streamed (verbatim but
# for names): the incremental accumulator must reproduce it bit for bit.


def _ref_worst(samples, name, nominal, mask, points, k):
    cols = [j for j, m in enumerate(mask) if m]
    if not cols:
        return ()
    rows = []
    for idx, v in samples:
        vals = v["max_real_eig"][name]
        j = max(cols, key=lambda jj: vals[jj])
        rows.append((vals[j], idx, j, v["perturbation"]))
    rows.sort(key=lambda r: (-r[0], r[1]))
    return tuple(WorstCase(sample=idx, mach=points[j].mach, q_psf=points[j].q_psf,
                           max_real_eig=float(val), nominal_max_real_eig=float(nominal[j]),
                           perturbation=dict(pert))
                 for val, idx, j, pert in rows[:k])


def _ref_sensitivity(ok, lost, names):
    from scipy.stats import spearmanr

    if len(ok) < 3 or np.all(lost == lost[0]):
        return {n: math.nan for n in names}
    out = {}
    for n in names:
        x = np.array([v["perturbation"][n] for _, v in ok], dtype=float)
        out[n] = math.nan if np.all(x == x[0]) else float(spearmanr(x, lost).statistic)
    return out


def _ref_summarise(setup, outcomes: Sequence[Any], *, nominal: Mapping[str, Sequence[float]],
                   samples: int, seed: int, n_worst: int = 5, confidence: float = 0.95
                   ) -> RobustnessResult:
    ok = [(o.index, o.value) for o in outcomes if o.ok]
    failures = tuple(f"sample {o.index}: {o.error}" for o in outcomes if not o.ok)
    n = len(ok)
    est, worst, worst_ns, sens = {}, {}, {}, {}
    for c in setup.controller_names:
        mat = np.array([v["max_real_eig"][c] for _, v in ok], dtype=float).reshape(
            n, len(setup.points))
        stable = mat < 0.0
        row = []
        for j, pt in enumerate(setup.points):
            k = int(stable[:, j].sum())
            w = wilson_interval(k, n, confidence)
            row.append(PointEstimate(
                mach=pt.mach, q_psf=pt.q_psf, n=n, n_stable=k, p_stable=w.p, ci_low=w.low,
                ci_high=w.high, nominal_stable=bool(nominal[c][j] < 0.0),
                nominal_max_real_eig=float(nominal[c][j])))
        est[c] = tuple(row)
        nominal_ok = np.array([x < 0.0 for x in nominal[c]])
        sens[c] = _ref_sensitivity(ok, (~stable & nominal_ok[None, :]).sum(axis=1),
                                   setup.model.names())
        worst[c] = _ref_worst(ok, c, nominal[c], [True] * len(setup.points), setup.points,
                              n_worst)
        worst_ns[c] = _ref_worst(ok, c, nominal[c], [x < 0.0 for x in nominal[c]],
                                 setup.points, n_worst)
    draws = [int(v.get("draws", 1)) for _, v in ok]
    diag = {"setup_digest": setup.digest, "data_filter": None,
            "draws_per_sample": sum(draws) / len(draws), "acceptance": len(draws) / sum(draws),
            "orders": {c.name: c.order for c in setup.controllers},
            "systems_per_point": {c.name: (0 if c.systems[0] is None
                                           else int(c.systems[0][0].shape[0]))
                                  for c in setup.controllers},
            "frozen_gain_test": {}}
    return RobustnessResult(
        samples=samples, seed=seed, controllers=setup.controller_names,
        points=tuple((p.mach, p.q_psf) for p in setup.points), estimates=est, worst=worst,
        worst_nominally_stable=worst_ns, sensitivity=sens, model=setup.model,
        criterion=STABILITY_CRITERION, confidence=confidence, n_failed=len(failures),
        failures=failures, sweep={}, seconds={}, diagnostics=diag)


@pytest.fixture(scope="module")
def outcomes(setup):
    """40 real samples of the linear study, 7 of them turned into failures."""
    from functools import partial

    res = run_sweep(partial(evaluate_sample, setup), 40, seed=5, scheduler="serial",
                    progress=False, name="stream-test")
    outs = list(res.outcomes)
    for i in (0, 3, 11, 12, 25, 38, 39):
        outs[i] = CaseOutcome(i, False, None, f"ConvergenceError: sample {i} failed",
                              "ConvergenceError")
    return outs


@pytest.mark.slow
@pytest.mark.parametrize("order_seed", [None, 1, 2, 3])
@pytest.mark.parametrize("n_worst", [0, 1, 5, 40])
def test_accumulator_equals_the_batch_reduction_in_any_order(setup, outcomes, order_seed,
                                                            n_worst):
    nominal = evaluate_perturbation(setup, __import__(
        "gncbench.flutter.studies.robustness", fromlist=["Perturbation"]).Perturbation())
    ref = _ref_summarise(setup, outcomes, nominal=nominal, samples=40, seed=5, n_worst=n_worst)
    feed = list(outcomes)
    if order_seed is not None:
        random.Random(order_seed).shuffle(feed)  # completion order of a parallel backend
    acc = RobustnessAccumulator(setup, nominal=nominal, n_worst=n_worst)
    for o in feed:
        acc.add(o)
    got = acc.result(samples=40, seed=5)
    assert dumps_json(got.to_json()) == dumps_json(ref.to_json())
    assert got.n_failed == 7 and got.failures[0].startswith("sample 0: ")
    # the batch function is the same reduction
    assert dumps_json(summarise(setup, feed, nominal=nominal, samples=40, seed=5,
                                n_worst=n_worst).to_json()) == dumps_json(ref.to_json())


@pytest.mark.slow
def test_sensitivity_over_the_first_samples_is_stated(setup, outcomes):
    """With fewer sensitivity rows than valid samples, the sensitivity is that of the first
    samples (the batch reduction of those), the rest of the result is over all of them, and
    the diagnostics say how many the sensitivity used."""
    from gncbench.flutter.studies.robustness import Perturbation

    nominal = evaluate_perturbation(setup, Perturbation())
    acc = RobustnessAccumulator(setup, nominal=nominal, sensitivity_samples=20)
    for o in reversed(outcomes):
        acc.add(o)
    got = acc.result(samples=40, seed=5)
    full = _ref_summarise(setup, outcomes, nominal=nominal, samples=40, seed=5)
    first = _ref_summarise(setup, outcomes[:20], nominal=nominal, samples=20, seed=5)
    assert got.estimates == full.estimates and got.worst == full.worst
    assert json.dumps(got.sensitivity) == json.dumps(first.sensitivity)
    assert got.diagnostics["sensitivity_samples"] == 16  # 20 minus the failed 0, 3, 11, 12
    assert "sensitivity_samples" not in full.diagnostics


def test_failures_listed_are_the_first_by_index_all_counted(one_point):
    from gncbench.flutter.studies.robustness import Perturbation

    nominal = evaluate_perturbation(one_point, Perturbation())
    acc = RobustnessAccumulator(one_point, nominal=nominal)
    n_bad = 3 * MAX_FAILURES_LISTED + 7
    for i in reversed(range(n_bad)):
        acc.add(CaseOutcome(i + 1, False, None, f"E: {i + 1}", "E"))
    acc.add(CaseOutcome(0, True, {"perturbation": Perturbation().as_dict(), "draws": 1,
                                  "max_real_eig": nominal}))
    res = acc.result(samples=n_bad + 1, seed=0)
    assert res.n_failed == n_bad and len(res.failures) == MAX_FAILURES_LISTED
    assert res.failures == tuple(f"sample {i}: E: {i}" for i in range(1, 101))


@pytest.mark.slow
def test_seeded_result_is_pinned(setup):
    """``run_robustness(50, seed=123)`` of the linear controllers gives the stored document
    byte for byte (wall times excepted). The file was written by the batch reduction the
    study had before it streamed; regenerate it only for a deliberate change of the numbers
    (``python tests/flutter/test_flutter_robustness_stream.py``)."""
    res = run_robustness(50, seed=123, setup=setup, scheduler="serial", progress=False)
    assert _stable_json(res) == GOLDEN.read_text(encoding="utf-8")


def test_api_refuses_a_bad_sensitivity_sample_count(one_point):
    for bad in (0, -1, 10_000_001, 1.5):
        with pytest.raises(InputError, match="sensitivity_samples"):
            run_robustness(2, setup=one_point, scheduler="serial", progress=False,
                           sensitivity_samples=bad)


def _peak_bytes(setup, n: int, **kw: Any) -> tuple[int, RobustnessResult]:
    tracemalloc.start()
    try:
        tracemalloc.reset_peak()
        res = run_robustness(n, seed=3, setup=setup, scheduler="serial", progress=False,
                             **kw)
        return tracemalloc.get_traced_memory()[1], res
    finally:
        tracemalloc.stop()


@pytest.mark.slow
def test_memory_does_not_grow_with_the_number_of_samples(one_point):
    """tracemalloc peak of the whole study (sweep, reduction, result) for N and 10 N samples
    of the open loop at one point. Held in memory as they were before the study streamed,
    the outcomes took about 0.9 kB a sample here (the peak grew by 0.5 MB from N to 10 N);
    reduced as they arrive, the peak is the same within the noise of the allocator (one bit
    per sample marks it done; the sensitivity rows are capped here at 20 samples; with the
    default cap they add 12 numbers a sample up to SENSITIVITY_SAMPLES)."""
    n = 60
    _peak_bytes(one_point, 3)  # first use: the lazy imports (scipy.stats) allocate too
    small, rs = _peak_bytes(one_point, n, sensitivity_samples=20)
    large, rl = _peak_bytes(one_point, 10 * n, sensitivity_samples=20)
    assert rs.samples == n and rl.samples == 10 * n
    assert rl.estimates["open-loop"][0].n == 10 * n
    assert rl.diagnostics["sensitivity_samples"] == 20
    assert large - small < 48_000, (small, large)


if __name__ == "__main__":  # regenerate the pinned document (a deliberate change only)
    GOLDEN.parent.mkdir(exist_ok=True)
    out = run_robustness(50, seed=123, setup=prepare_study(LINEAR), scheduler="serial",
                         progress=False)
    GOLDEN.write_text(_stable_json(out), encoding="utf-8")


def _cpu_seconds(pid: int) -> float:
    """User + system CPU time of a running process (s), from /proc (load-independent)."""
    import os

    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _until_bar(argv: list[str], env: dict[str, str], hold_s: float) -> dict[str, Any]:
    """Start ``gncbench flutter robustness ARGV``; return when its progress bar shows (with
    the CPU time it took to get there), after ``hold_s`` more seconds send SIGTERM."""
    import os
    import select
    import signal
    import subprocess
    import sys
    import time

    proc = subprocess.Popen([sys.executable, "-m", "gncbench", "flutter", "robustness", *argv],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
    err, info = b"", {}
    deadline = time.monotonic() + 300
    try:
        while time.monotonic() < deadline and "held" not in info:
            ready, _, _ = select.select([proc.stderr], [], [], 0.05)
            if ready:
                chunk = os.read(proc.stderr.fileno(), 65536)
                if not chunk:
                    break
                err += chunk
            if "cpu_at_bar" not in info and b"sweep (serial)" in err:
                info["cpu_at_bar"] = _cpu_seconds(proc.pid)
                info["first_bar"] = err.decode(errors="replace").rsplit("\r", 1)[-1]
                info["t_bar"] = time.monotonic()
            if "t_bar" in info and time.monotonic() > info["t_bar"] + hold_s:
                status = Path(f"/proc/{proc.pid}/status").read_text()
                info["rss_mb"] = int(status.split("VmRSS:")[1].split()[0]) / 1024
                info["held"] = True
        proc.send_signal(signal.SIGTERM)
        rest = proc.communicate(timeout=120)[1]
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    info["status"] = proc.returncode
    info["stderr"] = (err + rest).decode(errors="replace")
    return info


@pytest.mark.slow
def test_ten_million_samples_show_progress_at_once_and_stop_on_sigterm(tmp_path,
                                                                      subprocess_env):
    """``--samples 10000000`` (the largest study) reaches its progress bar with no more CPU
    time than a 10-sample study, the bar shows 0 of 10 000 000 (before any sample is done),
    memory stays that of a small study, and SIGTERM ends it with status 143 leaving a
    results file that reads back. (Before the study streamed: over 40 s of lists and
    digests before any output, and 1.56 GB after 90 s.)"""
    from gncbench.sweep.store import read_header, scan_records

    base = ["--controllers", "open-loop", "--scheduler", "serial"]
    small = _until_bar([*base, "--samples", "10"], subprocess_env, hold_s=0.0)
    res = tmp_path / "r.jsonl"
    big = _until_bar([*base, "--samples", "10000000", "--results", str(res)], subprocess_env,
                     hold_s=5.0)
    assert " 0/10000000 " in big["first_bar"], big["first_bar"]
    assert big["cpu_at_bar"] < small["cpu_at_bar"] + 2.0, (small, big)
    assert big["rss_mb"] < 400, big["rss_mb"]
    assert big["status"] == 143, big["stderr"][-500:]
    assert big["stderr"].rstrip().endswith("gncbench: terminated")
    header = read_header(res)
    recorded = []
    scan = scan_records(res, header["n_cases"], recorded.append)
    assert header["n_cases"] == 10_000_000 and not scan.torn_tail
    assert recorded and all(o.ok for o in recorded)
