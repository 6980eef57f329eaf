"""``stream_sweep``: the same sweep as ``run_sweep`` with no outcome kept (issue 16, item 15):
every outcome reaches the reducer once, the progress bar shows before the first result, and
memory does not grow with the number of cases, in a run or on resume."""

from __future__ import annotations

import io
import json
import sys
import tracemalloc
from pathlib import Path

import pytest
from _sweep_cases import eig_case, flaky_case, interrupt_at_five, scaled_case

from gncbench import InputError
from gncbench.sweep import run_sweep, stream_sweep
from gncbench.sweep.store import IndexSet, read_results


def _summary(s) -> dict:
    return {k: v for k, v in s.summary().items() if k != "wall_seconds"}


@pytest.mark.parametrize(("scheduler", "chunk"), [
    ("serial", None),
    pytest.param("processes", 3, marks=pytest.mark.slow),  # a process pool
])
def test_stream_gives_every_outcome_of_run_sweep_once(scheduler, chunk, tmp_path):
    ref = run_sweep(flaky_case, 23, seed=8, scheduler="serial", progress=False)
    got = []
    summ = stream_sweep(flaky_case, 23, got.append, seed=8, scheduler=scheduler, workers=2,
                        chunk_size=chunk, progress=False, results_file=tmp_path / "r.jsonl")
    assert sorted(o.index for o in got) == list(range(23))
    assert sorted(got, key=lambda o: o.index) == list(ref.outcomes)
    assert summ.n_ok == ref.n_ok and summ.n_failed == ref.n_failed == 5
    want = _summary(ref) | {"backend": summ.backend, "parallelism": summ.parallelism,
                            "results_file": str(tmp_path / "r.jsonl")}
    assert _summary(summ) == want
    assert summ.failure_types == {"ValueError": 5}


def test_interrupted_stream_resumes_and_passes_each_case_once(tmp_path):
    path = tmp_path / "i.jsonl"
    first = []
    with pytest.raises(KeyboardInterrupt):
        stream_sweep(interrupt_at_five, 12, first.append, seed=21, scheduler="serial",
                     results_file=path, chunk_size=1, progress=False, name="eig-demo")
    assert sorted(o.index for o in first) == [0, 1, 2, 3, 4]
    second = []
    summ = stream_sweep(eig_case, 12, second.append, seed=21, scheduler="serial",
                        results_file=path, progress=False, name="eig-demo")
    assert summ.n_resumed == 5 and summ.n_run == 7
    ref = run_sweep(eig_case, 12, seed=21, scheduler="serial", progress=False)
    assert json.dumps([o.value for o in sorted(second, key=lambda o: o.index)]) == json.dumps(
        ref.values)


def test_an_error_of_the_reducer_stops_the_sweep_and_keeps_the_records(tmp_path):
    path = tmp_path / "r.jsonl"

    def consume(o):
        if o.index == 4:
            raise RuntimeError("reducer failed")

    with pytest.raises(RuntimeError, match="reducer failed"):
        stream_sweep(eig_case, 10, consume, scheduler="serial", results_file=path,
                     chunk_size=1, progress=False)
    assert sorted(read_results(path).outcomes) == [0, 1, 2, 3, 4]  # recorded before reduced


def test_consume_must_be_callable():
    with pytest.raises(InputError, match="consume"):
        stream_sweep(eig_case, 3, None, scheduler="serial", progress=False)


@pytest.mark.parametrize("scheduler", [
    "serial", pytest.param("processes", marks=pytest.mark.slow)])
def test_progress_bar_shows_before_the_first_result(scheduler, monkeypatch):
    """The bar is on standard error, at 0 of N, when the first outcome arrives (for the
    processes backend: before the worker processes have even started)."""
    err = io.StringIO()
    monkeypatch.setattr(sys, "stderr", err)
    seen = []

    def consume(o):
        if not seen:
            seen.append(err.getvalue())

    stream_sweep(scaled_case, 40, consume, scheduler=scheduler, workers=2, progress=True)
    assert f"sweep ({scheduler})" in seen[0] and " 0/40 " in seen[0], seen[0]
    assert "40/40" in err.getvalue()


def _peak(fn) -> int:
    tracemalloc.start()
    try:
        tracemalloc.reset_peak()
        fn()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


@pytest.mark.slow
def test_memory_does_not_grow_with_the_number_of_cases():
    """tracemalloc peak for N and 10 N cases. ``run_sweep`` holds every outcome (its peak
    grows by well over 100 bytes a case: the test can tell); ``stream_sweep`` holds none: its
    peak grows by one bit per case, plus the allocator's noise. (What it does hold is the
    chunks in flight, bounded by their size: about 0.25 s of work each, here fixed.)"""
    n = 1000
    count = [0]

    def consume(o):
        count[0] += 1

    def streamed(k):
        return lambda: stream_sweep(scaled_case, k, consume, scheduler="serial",
                                    chunk_size=50, progress=False)

    _peak(streamed(10))  # warm: first-use imports and caches
    small, large = _peak(streamed(n)), _peak(streamed(10 * n))
    assert count[0] == 10 + 11 * n
    assert large - small < 16_000 + 9 * n // 8, (small, large)
    kept_small = _peak(lambda: run_sweep(scaled_case, n, scheduler="serial", chunk_size=50,
                                         progress=False))
    kept_large = _peak(lambda: run_sweep(scaled_case, 10 * n, scheduler="serial",
                                         chunk_size=50, progress=False))
    assert kept_large - kept_small > 100 * 9 * n  # what the bound above rules out


@pytest.mark.slow
def test_resume_and_rewrite_read_the_results_file_a_line_at_a_time(tmp_path):
    """Resuming (and rewriting after a torn append) a file of 10 N records takes the memory
    of a file of N: records are passed on one at a time, never all read."""
    n = 1000

    def complete(k: int) -> Path:
        path = tmp_path / f"r{k}.jsonl"
        stream_sweep(scaled_case, k, lambda o: None, scheduler="serial", results_file=path,
                     progress=False)
        data = path.read_bytes()
        path.write_bytes(data[:-7])  # a torn last line: resume must rewrite the file
        return path

    def resumed(path: Path, k: int, out: list) -> None:
        out[0] = 0

        def count(o):
            out[0] += 1

        stream_sweep(scaled_case, k, count, scheduler="serial", results_file=path,
                     chunk_size=50, progress=False)

    small_path, large_path = complete(n), complete(10 * n)
    got_small, got_large = [0], [0]
    _peak(lambda: resumed(complete(5), 5, [0]))  # warm
    small = _peak(lambda: resumed(small_path, n, got_small))
    large = _peak(lambda: resumed(large_path, 10 * n, got_large))
    assert got_small == [n] and got_large == [10 * n]
    assert large_path.read_bytes().endswith(b"}\n")
    assert len(read_results(large_path).outcomes) == 10 * n
    assert large - small < 32_000 + 9 * n // 8, (small, large)


def test_index_set_is_a_bitmap():
    s = IndexSet(20)
    assert [s.add(i) for i in (0, 7, 8, 19, 7)] == [True, True, True, True, False]
    assert len(s) == 4 and 8 in s and 9 not in s and -1 not in s and 20 not in s
    s.discard(8)
    s.discard(8)
    assert len(s) == 3 and 8 not in s
    assert list(s.missing()) == [i for i in range(20) if i not in (0, 7, 19)]
    assert list(IndexSet(3).missing()) == [0, 1, 2]
    assert sys.getsizeof(IndexSet(10_000_000)._bits) < 1_300_000
