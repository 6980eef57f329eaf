"""The sweep engine: per-case streams, backends agreeing bit for bit, failure policy, inputs."""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys

import numpy as np
import pytest
import scipy.linalg
from _sweep_cases import eig_case, flaky_case, pid_case
from hypothesis import given
from hypothesis import strategies as st

from gncbench import InputError
from gncbench.sweep import MAX_CASES, case_rng, case_seed_sequence, run_sweep
from gncbench.sweep.demo import DEMO_HORIZON, DEMO_INPUTS, DEMO_STATES, random_closed_loop


def _bits(values) -> str:
    return json.dumps(values)  # float repr: every bit of every double, and -0.0


@given(st.integers(0, 2**128 - 1), st.integers(0, 50), st.integers(51, 60))
def test_case_stream_is_the_spawned_child_whatever_the_number_of_cases(seed, index, n):
    # NumPy's documented spawning: SeedSequence(seed).spawn(n)[i] for any n > i
    child = np.random.SeedSequence(seed).spawn(n)[index]
    assert case_seed_sequence(seed, index).generate_state(4).tolist() == \
        child.generate_state(4).tolist()
    ref = np.random.Generator(np.random.PCG64(child)).random(5)
    np.testing.assert_array_equal(case_rng(seed, index).random(5), ref)


def test_streams_differ_between_cases_and_seeds():
    draws = {(s, i): case_rng(s, i).random() for s in (0, 1) for i in range(20)}
    assert len(set(draws.values())) == len(draws)


def test_serial_sweep_values_come_from_each_case_stream():
    res = run_sweep(eig_case, 6, seed=42, scheduler="serial", progress=False)
    for i, value in enumerate(res.values):
        rng = case_rng(42, i)
        a = rng.standard_normal((8, 8))
        assert value["trace"] == float(np.trace(a))
        assert value["max_re"] == float(np.max(np.linalg.eigvals(a).real))
        assert value["draws"] == rng.random(3).tolist()
    assert [o.index for o in res.outcomes] == list(range(6))
    assert res.n_ok == 6 and res.n_run == 6 and res.n_resumed == 0 and res.ok


def test_first_cases_do_not_depend_on_the_number_of_cases_or_chunking():
    long = run_sweep(eig_case, 20, seed=3, scheduler="serial", progress=False, chunk_size=7)
    short = run_sweep(eig_case, 8, seed=3, scheduler="serial", progress=False, chunk_size=1)
    assert _bits(long.values[:8]) == _bits(short.values)


@pytest.mark.slow
def test_processes_match_serial_bit_for_bit_and_run_elsewhere():
    cases = [{"shift": float(s)} for s in np.linspace(-1.0, 1.0, 25)]
    serial = run_sweep(eig_case, cases, seed=9, scheduler="serial", progress=False)
    procs = run_sweep(eig_case, cases, seed=9, scheduler="processes", workers=2,
                      progress=False)
    assert procs.backend == "processes" and procs.parallelism == 2
    assert _bits(procs.values) == _bits(serial.values)
    assert procs.outcomes == serial.outcomes
    pids = run_sweep(pid_case, 6, scheduler="processes", workers=2, chunk_size=1,
                     progress=False)
    assert os.getpid() not in set(pids.values)


def test_failure_policy_records_failed_cases_and_counts_them():
    res = run_sweep(flaky_case, 12, seed=1, scheduler="serial", progress=False)
    assert res.n_cases == 12 and res.n_failed == 3 and res.n_ok == 9 and not res.ok
    assert [o.index for o in res.failures] == [3, 7, 11]
    assert res.failures[0].error == "ValueError: case 3 rejected"
    assert res.failures[0].error_type == "ValueError" and res.failures[0].value is None
    assert res.values[0] == case_rng(1, 0).random()
    assert res.summary()["failure_types"] == {"ValueError": 3}


def test_result_without_json_form_is_a_failure_and_values_are_normalised():
    def weird(case, rng):
        if case == 0:
            return object()
        return {"arr": np.arange(3.0), "nan": math.nan, "t": (1, 2), "i": np.int64(4)}

    res = run_sweep(weird, 2, scheduler="serial", progress=False)
    assert res.outcomes[0].error_type == "TypeError"
    assert "not JSON-serialisable" in res.outcomes[0].error
    assert res.values[1] == {"arr": [0.0, 1.0, 2.0], "nan": None, "t": [1, 2], "i": 4}
    assert type(res.values[1]["i"]) is int


def test_keyboard_interrupt_is_not_a_case_failure():
    def stop(case, rng):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(stop, 3, scheduler="serial", progress=False)


def test_progress_bar_on_stderr_and_disabled(capsys):
    run_sweep(eig_case, 3, scheduler="serial", progress=True)
    out, err = capsys.readouterr()
    assert out == "" and "sweep (serial)" in err and "3/3" in err
    run_sweep(eig_case, 3, scheduler="serial", progress=False)
    out, err = capsys.readouterr()
    assert out == "" and err == ""


def test_default_scheduler_is_serial_with_one_worker():
    assert run_sweep(eig_case, 2, workers=1, progress=False).backend == "serial"


@pytest.mark.slow
def test_importing_the_sweep_package_imports_no_dask_tqdm_or_matplotlib(subprocess_env):
    code = ("import sys, gncbench, gncbench.sweep, gncbench.sweep.demo; "
            "print([m for m in sys.modules if m.split('.')[0] in "
            "('dask', 'distributed', 'tqdm', 'matplotlib')])")
    out = subprocess.run([sys.executable, "-c", code], env=subprocess_env,
                         capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_demo_case_against_matrix_exponential_and_companion_roots():
    for i in range(5):
        value = random_closed_loop(i, case_rng(2, i))
        rng = case_rng(2, i)  # replay the same draws in the same order
        n, m = DEMO_STATES, DEMO_INPUTS
        a = rng.standard_normal((n, n)) / np.sqrt(n) - np.eye(n)
        b = rng.standard_normal((n, m))
        k = 0.3 * rng.standard_normal((m, n))
        x0 = rng.standard_normal(n)
        x0 /= np.linalg.norm(x0)
        a_cl = a - b @ k
        # independent checks: expm for the response, roots of the characteristic polynomial
        x_ref = scipy.linalg.expm(a_cl * DEMO_HORIZON) @ x0
        np.testing.assert_allclose(value["x_end"], x_ref, rtol=1e-6, atol=1e-8)
        roots = np.roots(np.poly(a_cl))
        assert value["max_real_eig"] == pytest.approx(float(np.max(roots.real)), abs=1e-6)
        assert value["stable"] == (value["max_real_eig"] < 0)


# --- bad input ------------------------------------------------------------------------------


@given(st.one_of(st.integers(max_value=0), st.integers(min_value=MAX_CASES + 1)))
def test_number_of_cases_out_of_range(n):
    with pytest.raises(InputError, match=r"^cases = .* allowed a number of cases 1 <= N"):
        run_sweep(eig_case, n, scheduler="serial", progress=False)


@given(st.integers(1, 12))
def test_number_of_cases_in_range_gives_that_many_outcomes(n):
    res = run_sweep(flaky_case, n, scheduler="serial", progress=False)
    assert res.n_cases == n and [o.index for o in res.outcomes] == list(range(n))


@given(st.one_of(st.integers(max_value=-1), st.integers(min_value=2**128),
                 st.floats(allow_nan=True), st.booleans(), st.text(max_size=3)))
@pytest.mark.slow
def test_seed_out_of_range(seed):
    with pytest.raises(InputError, match=r"^seed = "):
        run_sweep(eig_case, 1, seed=seed, scheduler="serial", progress=False)


@pytest.mark.parametrize(
    ("kwargs", "parameter"),
    [
        ({"cases": []}, "cases"),
        ({"cases": "abc"}, "cases"),
        ({"cases": {"a": 1}}, "cases"),
        ({"cases": 3.5}, "cases"),
        ({"cases": [object()]}, "cases"),
        ({"workers": 0}, "workers"),
        ({"workers": 5000}, "workers"),
        ({"chunk_size": 0}, "chunk_size"),
        ({"connect_timeout": 0.0}, "connect_timeout"),
        ({"connect_timeout": 601.0}, "connect_timeout"),
        ({"connect_timeout": math.nan}, "connect_timeout"),
        ({"scheduler": "tcp://localhost"}, "scheduler"),
        ({"scheduler": "http://localhost:8786"}, "scheduler"),
        ({"scheduler": "tcp://localhost:70000"}, "scheduler"),
        ({"scheduler": "threads"}, "scheduler"),
        ({"scheduler": 8786}, "scheduler"),
        ({"progress": "yes"}, "progress"),
        ({"resume": 1}, "resume"),
        ({"func": 3}, "func"),
        ({"name": ""}, "name"),
    ],
)
def test_bad_arguments_name_the_parameter(kwargs, parameter):
    args = {"func": eig_case, "cases": 2, "scheduler": "serial", "progress": False, **kwargs}
    func, cases = args.pop("func"), args.pop("cases")
    with pytest.raises(InputError) as err:
        run_sweep(func, cases, **args)
    assert err.value.parameter == parameter


def test_processes_backend_refuses_an_unpicklable_function():
    with pytest.raises(InputError, match="picklable function"):
        run_sweep(lambda c, r: 1, 2, scheduler="processes", workers=2, progress=False)


def test_lambda_needs_a_name_for_a_results_file(tmp_path):
    with pytest.raises(InputError, match="pass name="):
        run_sweep(lambda c, r: 1, 2, scheduler="serial", progress=False,
                  results_file=tmp_path / "r.jsonl")
    assert not (tmp_path / "r.jsonl").exists()
    res = run_sweep(lambda c, r: 1, 2, scheduler="serial", progress=False,
                    results_file=tmp_path / "r.jsonl", name="ones")
    assert res.values == (1, 1)


def test_docstring_examples_exist_and_every_parameter_is_documented():
    import doctest
    import inspect

    import gncbench.sweep.arguments
    import gncbench.sweep.engine
    import gncbench.sweep.seeding
    import gncbench.sweep.stats

    for module in (gncbench.sweep.seeding, gncbench.sweep.engine, gncbench.sweep.arguments,
                   gncbench.sweep.stats):
        # examples exist; tests/test_docs_examples.py runs them (once, every module)
        examples = sum(len(t.examples) for t in doctest.DocTestFinder().find(module))
        assert examples > 0, module.__name__
    import gncbench.sweep as api

    functions = [getattr(api, n) for n in api.__all__ if inspect.isfunction(getattr(api, n))]
    assert run_sweep in functions and len(functions) >= 6
    for func in functions:
        doc = inspect.getdoc(func) or ""
        for parameter in inspect.signature(func).parameters:
            pattern = rf"^(\w+, )*{parameter}(, \w+)* : "
            assert re.search(pattern, doc, flags=re.M), (func.__name__, parameter)


@pytest.mark.slow
def test_local_worker_process_dying_is_replaced_and_nothing_lost(tmp_path):
    from functools import partial

    from _sweep_cases import die_once_case

    marker = tmp_path / "died"
    path = tmp_path / "r.jsonl"
    func = partial(die_once_case, marker=str(marker), victim=4)
    res = run_sweep(func, 12, seed=8, scheduler="processes", workers=2, chunk_size=1,
                    results_file=path, progress=False)
    assert marker.exists()  # the process running case 4 really died
    assert res.ok and res.n_cases == 12 and res.n_run == 12
    indices = [json.loads(x)["index"] for x in path.read_text().splitlines()[1:]]
    assert sorted(indices) == list(range(12))  # each case recorded exactly once
    serial = run_sweep(eig_case, 12, seed=8, scheduler="serial", progress=False)
    assert _bits(res.values) == _bits(serial.values)


@pytest.mark.slow
def test_case_that_always_kills_its_process_stops_after_the_restarts(tmp_path):
    from functools import partial

    from _sweep_cases import die_once_case

    from gncbench.sweep import SweepError

    func = partial(die_once_case, marker=str(tmp_path / "m"), victim=-1)
    with pytest.raises(SweepError, match=r"died 4 times; cases in flight at the last death: "
                                         r"\[.*\b1\b.*\]"):
        run_sweep(func, 4, scheduler="processes", workers=1, chunk_size=1, progress=False)


@pytest.mark.slow
def test_local_worker_processes_run_with_one_blas_thread():
    from _sweep_cases import blas_threads_case

    from gncbench.sweep import BLAS_THREADS

    res = run_sweep(blas_threads_case, 2, scheduler="processes", workers=2, progress=False)
    assert res.values == (BLAS_THREADS, BLAS_THREADS)
