"""Results file: durable records, resume after an interrupt or a crash, refusal of others."""

from __future__ import annotations

import functools
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest
from _sweep_cases import eig_case, flaky_case, interrupt_at_five
from hypothesis import given
from hypothesis import strategies as st

from gncbench import InputError
from gncbench.sweep import ResultsFileError, read_results, run_sweep

N = 12


def _bits(values) -> str:
    return json.dumps(values)


def _records(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()[1:]]


def _complete_records(path: Path) -> int:
    """Records fully written so far, for polling a file another process is appending to (its
    last line may be half written at the moment it is read)."""
    return max(path.read_bytes().count(b"\n") - 1, 0)


@pytest.fixture
def reference():
    """The uninterrupted, file-less serial run every resumed run must reproduce."""
    return run_sweep(eig_case, N, seed=21, scheduler="serial", progress=False)


def test_results_file_has_header_and_one_record_per_case(tmp_path, reference):
    path = tmp_path / "full.jsonl"
    res = run_sweep(eig_case, N, seed=21, scheduler="serial", results_file=path,
                    progress=False)
    header = json.loads(path.read_text().splitlines()[0])
    assert header["format"] == "gncbench-sweep-results" and header["seed"] == 21
    assert header["n_cases"] == N and header["fingerprint"] == res.fingerprint
    assert header["function"] == "_sweep_cases.eig_case"
    assert sorted(r["index"] for r in _records(path)) == list(range(N))
    assert _bits(res.values) == _bits(reference.values)
    stored = read_results(path)
    assert [stored.outcomes[i] for i in range(N)] == list(reference.outcomes)


def test_interrupt_then_resume_equals_uninterrupted_run(tmp_path, reference):
    path = tmp_path / "interrupted.jsonl"
    with pytest.raises(KeyboardInterrupt):
        run_sweep(interrupt_at_five, N, seed=21, scheduler="serial", results_file=path,
                  chunk_size=1, progress=False, name="eig-demo")
    assert sorted(r["index"] for r in _records(path)) == [0, 1, 2, 3, 4]
    res = run_sweep(eig_case, N, seed=21, scheduler="serial", results_file=path,
                    progress=False, name="eig-demo")
    assert res.n_resumed == 5 and res.n_run == N - 5 and res.n_cases == N
    assert _bits(res.values) == _bits(reference.values)
    assert sorted(r["index"] for r in _records(path)) == list(range(N))


@pytest.mark.slow
def test_resume_with_another_backend_after_a_hard_kill(tmp_path, reference, subprocess_env):
    """SIGKILL a process mid-sweep (no cleanup at all), then resume with local processes."""
    path = tmp_path / "crashed.jsonl"
    tests_dir = str(Path(__file__).parent)
    env = dict(subprocess_env)
    env["PYTHONPATH"] = tests_dir + os.pathsep + env["PYTHONPATH"]
    code = ("import sys; from gncbench.sweep import run_sweep; "
            "from _sweep_cases import slow_eig_case; "
            f"run_sweep(slow_eig_case, {N}, seed=21, scheduler='serial', chunk_size=1, "
            f"results_file=sys.argv[1], progress=False, name='eig-demo')")
    child = subprocess.Popen([sys.executable, "-c", code, str(path)], env=env)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            if path.exists() and _complete_records(path) >= 3:
                break
            time.sleep(0.005)
        child.send_signal(signal.SIGKILL)
    finally:
        child.wait(timeout=30)
    done = len(read_results(path).outcomes)
    assert 3 <= done < N  # killed mid-run
    res = run_sweep(eig_case, N, seed=21, scheduler="processes", workers=2,
                    results_file=path, progress=False, name="eig-demo")
    assert res.n_resumed == done and res.n_run == N - done
    assert _bits(res.values) == _bits(reference.values)
    assert sorted(r["index"] for r in _records(path)) == list(range(N))


def test_torn_last_line_is_ignored_and_rerun(tmp_path, reference):
    path = tmp_path / "torn.jsonl"
    run_sweep(eig_case, N, seed=21, scheduler="serial", results_file=path, progress=False)
    data = path.read_bytes()
    path.write_bytes(data[:-25])  # a crash in the middle of the last append
    last = json.loads(data.splitlines()[-1])["index"]
    res = run_sweep(eig_case, N, seed=21, scheduler="serial", results_file=path,
                    progress=False)
    assert res.torn_lines_ignored == 1 and res.n_run == 1 and res.n_resumed == N - 1
    assert _bits(res.values) == _bits(reference.values)
    assert path.read_text().endswith("}\n")
    records = _records(path)  # the rewrite removed the torn line: every line parses
    assert sorted(r["index"] for r in records) == list(range(N))
    assert records[-1]["index"] == last


def test_duplicate_record_is_counted_once(tmp_path, reference):
    path = tmp_path / "dup.jsonl"
    run_sweep(eig_case, N, seed=21, scheduler="serial", results_file=path, progress=False)
    lines = path.read_text().splitlines(keepends=True)
    path.write_text("".join([*lines, lines[3]]))
    res = run_sweep(eig_case, N, seed=21, scheduler="serial", results_file=path,
                    progress=False)
    assert res.duplicates_ignored == 1 and res.n_run == 0 and res.n_cases == N
    assert _bits(res.values) == _bits(reference.values)
    assert len(_records(path)) == N


def test_completed_file_is_read_back_without_running(tmp_path, reference):
    path = tmp_path / "done.jsonl"
    run_sweep(eig_case, N, seed=21, scheduler="serial", results_file=path, progress=False)
    before = path.read_bytes()
    res = run_sweep(eig_case, N, seed=21, scheduler="serial", results_file=path,
                    progress=False)
    assert res.n_run == 0 and res.n_resumed == N
    assert res.outcomes == reference.outcomes
    assert path.read_bytes() == before


def test_failed_cases_are_kept_on_resume_unless_retried(tmp_path):
    path = tmp_path / "failed.jsonl"
    first = run_sweep(flaky_case, 8, seed=4, scheduler="serial", results_file=path,
                      progress=False)
    assert first.n_failed == 2
    failed_records = [r for r in _records(path) if not r["ok"]]
    assert [r["error"] for r in failed_records] == ["ValueError: case 3 rejected",
                                                     "ValueError: case 7 rejected"]
    again = run_sweep(flaky_case, 8, seed=4, scheduler="serial", results_file=path,
                      progress=False)
    assert again.n_run == 0 and again.n_failed == 2
    retried = run_sweep(flaky_case, 8, seed=4, scheduler="serial", results_file=path,
                        progress=False, retry_failed=True)
    assert retried.n_run == 2 and retried.n_resumed == 6
    assert retried.outcomes == first.outcomes
    assert len(_records(path)) == 8


@pytest.mark.parametrize(
    ("kwargs", "differs"),
    [
        ({"seed": 22}, "seed"),
        ({"cases": N + 1}, "n_cases"),
        ({"cases": [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 99]}, "cases_sha256"),
        ({"func": flaky_case}, "function"),
    ],
)
def test_results_file_of_another_sweep_is_refused(tmp_path, kwargs, differs):
    path = tmp_path / "other.jsonl"
    run_sweep(eig_case, N, seed=21, scheduler="serial", results_file=path, progress=False)
    before = path.read_bytes()
    args = {"func": eig_case, "cases": N, "seed": 21, **kwargs}
    with pytest.raises(ResultsFileError, match=f"differs in {differs}") as err:
        run_sweep(args.pop("func"), args.pop("cases"), scheduler="serial",
                  results_file=path, progress=False, **args)
    assert isinstance(err.value, InputError) and err.value.parameter == "results_file"
    assert path.read_bytes() == before


@pytest.mark.parametrize(
    "content",
    [b"", b"hello\n", b'{"format": "other"}\n', b'{"format": "gncbench-sweep-results", '
     b'"format_version": 99, "n_cases": 3}\n'],
)
def test_not_a_results_file_is_refused(tmp_path, content):
    path = tmp_path / "junk.jsonl"
    path.write_bytes(content)
    with pytest.raises(ResultsFileError):
        run_sweep(eig_case, 3, scheduler="serial", results_file=path, progress=False)
    assert path.read_bytes() == content


def test_corrupt_line_before_the_end_is_refused(tmp_path):
    path = tmp_path / "corrupt.jsonl"
    run_sweep(eig_case, 4, scheduler="serial", results_file=path, progress=False)
    lines = path.read_text().splitlines(keepends=True)
    lines[2] = lines[2][:10] + "\n"
    path.write_text("".join(lines))
    with pytest.raises(ResultsFileError, match="line 3 is not a valid case record"):
        run_sweep(eig_case, 4, scheduler="serial", results_file=path, progress=False)


def test_existing_file_without_resume_is_refused_not_overwritten(tmp_path):
    path = tmp_path / "keep.jsonl"
    run_sweep(eig_case, 3, scheduler="serial", results_file=path, progress=False)
    before = path.read_bytes()
    with pytest.raises(InputError, match="it exists; resume it"):
        run_sweep(eig_case, 3, scheduler="serial", results_file=path, resume=False,
                  progress=False)
    assert path.read_bytes() == before


def test_output_that_cannot_be_written_is_an_input_error_and_nothing_is_written(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    for target in (blocker / "sub" / "r.jsonl", tmp_path):
        with pytest.raises(InputError) as err:
            run_sweep(eig_case, 3, scheduler="serial", results_file=target, progress=False)
        assert err.value.parameter == "results_file"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file"]


def test_missing_folders_of_the_results_file_are_created(tmp_path):
    path = tmp_path / "new" / "deeper" / "r.jsonl"
    res = run_sweep(eig_case, 3, scheduler="serial", results_file=path, progress=False)
    assert res.results_file == path and len(_records(path)) == 3


def test_resume_message_on_stderr(tmp_path, capsys):
    path = tmp_path / "msg.jsonl"
    with pytest.raises(KeyboardInterrupt):
        run_sweep(interrupt_at_five, 8, scheduler="serial", results_file=path,
                  chunk_size=1, progress=False, name="m")
    run_sweep(eig_case, 8, scheduler="serial", results_file=path, progress=True, name="m")
    _, err = capsys.readouterr()
    assert "resuming" in err and "5 of 8 cases already done" in err


def test_partials_with_other_arguments_are_other_sweeps(tmp_path):
    from functools import partial

    from _sweep_cases import scaled_case

    path = tmp_path / "partial.jsonl"
    one = run_sweep(partial(scaled_case, scale=1.0), 4, scheduler="serial", results_file=path,
                    progress=False)
    again = run_sweep(partial(scaled_case, scale=1.0), 4, scheduler="serial",
                      results_file=path, progress=False)
    assert again.n_run == 0 and again.values == one.values
    with pytest.raises(ResultsFileError, match="differs in function"):
        run_sweep(partial(scaled_case, scale=2.0), 4, scheduler="serial", results_file=path,
                  progress=False)
    # arguments without a JSON form cannot be fingerprinted: a name is required for a file
    opaque = partial(scaled_case, scale=1.0, tag=object())
    assert run_sweep(opaque, 2, scheduler="serial", progress=False).ok
    with pytest.raises(InputError, match="pass name="):
        run_sweep(opaque, 2, scheduler="serial", progress=False,
                  results_file=tmp_path / "opaque.jsonl")


@functools.cache
def _reference_20():
    # computed once: hypothesis examples cannot use function-scoped fixtures
    return run_sweep(eig_case, 20, seed=21, scheduler="serial", progress=False)


@pytest.mark.slow
@given(stop=st.integers(0, 19), chunk=st.integers(1, 6), resume_chunk=st.integers(1, 6))
def test_any_interruption_point_resumes_to_the_uninterrupted_result(stop, chunk,
                                                                    resume_chunk):
    from functools import partial

    from _sweep_cases import interrupt_at

    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "r.jsonl"
        with pytest.raises(KeyboardInterrupt):
            run_sweep(partial(interrupt_at, stop=stop), 20, seed=21, scheduler="serial",
                      results_file=path, chunk_size=chunk, progress=False, name="eig")
        recorded = [r["index"] for r in _records(path)]
        assert len(recorded) == len(set(recorded)) and all(i < stop for i in recorded)
        res = run_sweep(eig_case, 20, seed=21, scheduler="serial", results_file=path,
                        chunk_size=resume_chunk, progress=False, name="eig")
        assert res.n_resumed == len(recorded) and res.n_run == 20 - len(recorded)
        assert _bits(res.values) == _bits(_reference_20().values)
        assert sorted(r["index"] for r in _records(path)) == list(range(20))


@pytest.mark.slow
@given(cut=st.integers(1, 400))
def test_any_torn_tail_is_recovered(cut):
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "r.jsonl"
        run_sweep(eig_case, 20, seed=21, scheduler="serial", results_file=path,
                  progress=False)
        data = path.read_bytes()
        header_end = data.index(b"\n") + 1
        path.write_bytes(data[:max(header_end, len(data) - cut)])
        res = run_sweep(eig_case, 20, seed=21, scheduler="serial", results_file=path,
                        progress=False)
        assert _bits(res.values) == _bits(_reference_20().values)
        assert res.n_run + res.n_resumed == 20
        assert sorted(r["index"] for r in _records(path)) == list(range(20))


def test_complete_last_line_without_newline_is_not_glued_to_the_next(tmp_path, reference):
    path = tmp_path / "nonl.jsonl"
    with pytest.raises(KeyboardInterrupt):
        run_sweep(interrupt_at_five, N, seed=21, scheduler="serial", results_file=path,
                  chunk_size=1, progress=False, name="eig-demo")
    path.write_bytes(path.read_bytes()[:-1])  # the cut fell exactly before the newline
    stored = read_results(path)
    assert len(stored.outcomes) == 5 and not stored.torn_tail and not stored.ends_cleanly
    res = run_sweep(eig_case, N, seed=21, scheduler="serial", results_file=path,
                    progress=False, name="eig-demo")
    assert res.n_resumed == 5 and res.torn_lines_ignored == 0
    assert _bits(res.values) == _bits(reference.values)
    assert sorted(r["index"] for r in _records(path)) == list(range(N))
