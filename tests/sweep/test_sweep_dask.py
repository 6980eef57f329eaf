"""The sweep engine on a real dask.distributed cluster on loopback, started by the tests.

The cluster (a scheduler and two single-threaded worker processes under nannies) is started
once for the module and torn down at its end.
"""

from __future__ import annotations

import json
import logging
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from functools import partial

import numpy as np
import pytest
from _sweep_cases import eig_case, pid_case, slow_marked_case

from gncbench.sweep import SchedulerUnreachableError, run_sweep

pytestmark = pytest.mark.slow  # cluster start-up and a worker restart: ~10-20 s in all


@pytest.fixture(scope="module")
def cluster():
    """A LocalCluster on 127.0.0.1 with two worker processes, one thread each."""
    import distributed  # in the test extra: a missing one is a failure, not a skip

    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
        dashboard_address=":0", silence_logs=logging.ERROR,
    ) as cl, distributed.Client(cl.scheduler_address, set_as_default=False) as client:
        client.wait_for_workers(2, timeout=60)
        yield cl, client


def _bits(values) -> str:
    # repr of every float, so -0.0 and the last bit of each double are compared
    return json.dumps(values)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_dask_matches_serial_bit_for_bit(cluster):
    cl, _ = cluster
    cases = [{"shift": float(s)} for s in np.linspace(0.0, 2.0, 30)]
    serial = run_sweep(eig_case, cases, seed=11, scheduler="serial", progress=False)
    dask = run_sweep(eig_case, cases, seed=11, scheduler=cl.scheduler_address, chunk_size=4,
                     progress=False)
    assert dask.backend == "dask" and dask.scheduler == cl.scheduler_address
    assert dask.parallelism == 2
    assert dask.ok and dask.n_cases == 30
    assert _bits(dask.values) == _bits(serial.values)
    assert dask.outcomes == serial.outcomes


def test_streamed_on_dask_equals_serial_and_shows_progress_first(cluster, monkeypatch):
    """``stream_sweep`` on the cluster: every outcome once, those of the serial run; the bar
    is on standard error at 0 of N when the first outcome arrives."""
    import io
    import sys

    from gncbench.sweep import stream_sweep

    cl, _ = cluster
    serial = run_sweep(eig_case, 17, seed=11, scheduler="serial", progress=False)
    err = io.StringIO()
    monkeypatch.setattr(sys, "stderr", err)
    got, first_err = [], []

    def consume(o):
        if not got:
            first_err.append(err.getvalue())
        got.append(o)

    summ = stream_sweep(eig_case, 17, consume, seed=11, scheduler=cl.scheduler_address,
                        chunk_size=3, progress=True)
    assert summ.backend == "dask" and summ.n_ok == 17
    assert sorted(got, key=lambda o: o.index) == list(serial.outcomes)
    assert "sweep (dask)" in first_err[0] and " 0/17 " in first_err[0]


def test_cases_really_run_on_the_workers(cluster):
    cl, client = cluster
    worker_pids = set(client.run(os.getpid).values())
    res = run_sweep(pid_case, 12, scheduler=cl.scheduler_address, chunk_size=1, progress=False)
    assert set(res.values) <= worker_pids
    assert os.getpid() not in set(res.values)


def _record_indices(path) -> list[int]:
    lines = path.read_text().splitlines()[1:]
    return [json.loads(line)["index"] for line in lines if line.endswith("}")]


def test_worker_killed_mid_sweep_loses_and_duplicates_nothing(cluster, tmp_path):
    """SIGKILL a worker while it runs a case: that case reruns elsewhere, once in the file."""
    cl, client = cluster
    n = 40
    victim = next(iter(client.run(os.getpid).values()))
    path = tmp_path / "killed.jsonl"
    started = tmp_path / "started"
    started.mkdir()
    killed: list[tuple[int, int]] = []  # (records at the kill, case running on the victim)

    def kill_while_victim_runs_a_case() -> None:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            if path.exists() and len(_record_indices(path)) >= 6:
                done = set(_record_indices(path))
                running = [int(f.name.split("-")[0]) for f in started.iterdir()
                           if f.name.endswith(f"-{victim}")]
                in_flight = [i for i in running if i not in done]
                if in_flight:
                    os.kill(victim, signal.SIGKILL)
                    killed.append((len(done), max(in_flight)))
                    return
            time.sleep(0.002)

    killer = threading.Thread(target=kill_while_victim_runs_a_case)
    killer.start()
    try:
        res = run_sweep(partial(slow_marked_case, started=str(started)), n, seed=5,
                        scheduler=cl.scheduler_address, results_file=path, chunk_size=1,
                        progress=False)
    finally:
        killer.join()
    assert killed, "the worker was not killed"
    records_at_kill, interrupted = killed[0]
    assert records_at_kill < n  # the kill happened mid-run
    with pytest.raises(ProcessLookupError):
        os.kill(victim, 0)  # the victim is gone
    # the case the victim was running was started again by another worker process
    starters = {f.name.split("-")[1] for f in started.iterdir()
                if f.name.startswith(f"{interrupted}-")}
    assert str(victim) in starters and len(starters) >= 2
    assert res.ok and res.n_cases == n and res.n_run == n
    indices = _record_indices(path)
    assert sorted(indices) == list(range(n))  # every case recorded exactly once
    serial = run_sweep(eig_case, n, seed=5, scheduler="serial", progress=False)
    assert _bits(res.values) == _bits(serial.values)
    client.wait_for_workers(2, timeout=60)  # the nanny restarted the worker for later tests


def test_unreachable_scheduler_is_a_clear_error_within_the_timeout(tmp_path):
    address = f"tcp://127.0.0.1:{_free_port()}"
    out = tmp_path / "never.jsonl"
    t0 = time.monotonic()
    with pytest.raises(SchedulerUnreachableError, match=r"connect timeout of 1 s") as err:
        run_sweep(eig_case, 5, scheduler=address, connect_timeout=1.0, results_file=out,
                  progress=False)
    elapsed = time.monotonic() - t0
    assert err.value.parameter == "scheduler" and err.value.value == address
    assert elapsed < 10.0  # 1 s timeout plus Dask's own retry granularity, never a hang
    assert not out.exists()  # nothing written


def test_scheduler_without_workers_is_a_clear_error():
    import distributed  # imported by the tests only (collection stays fast)

    with distributed.LocalCluster(n_workers=0, processes=True, host="127.0.0.1",
                                  dashboard_address=":0", silence_logs=logging.ERROR) as cl:
        t0 = time.monotonic()
        with pytest.raises(SchedulerUnreachableError, match="no worker after 1 s"):
            run_sweep(eig_case, 3, scheduler=cl.scheduler_address, connect_timeout=1.0,
                      progress=False)
        assert time.monotonic() - t0 < 10.0


def test_demo_command_on_the_cluster_and_unreachable(cluster, subprocess_env):
    cl, _ = cluster
    cmd = [sys.executable, "-m", "gncbench", "sweep", "demo", "--samples", "24", "--json",
           "--no-progress"]
    ok = subprocess.run([*cmd, "--scheduler", cl.scheduler_address], env=subprocess_env,
                        capture_output=True, text=True, timeout=120)
    assert ok.returncode == 0, ok.stderr
    summary = json.loads(ok.stdout)
    assert summary["backend"] == "dask" and summary["n_ok"] == 24
    bad = subprocess.run([*cmd, "--scheduler", f"tcp://127.0.0.1:{_free_port()}",
                          "--connect-timeout", "1"], env=subprocess_env,
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2
    assert bad.stdout == ""
    assert bad.stderr.startswith("gncbench: error: scheduler = ")
    assert len(bad.stderr.strip().splitlines()) == 1


def test_multithreaded_workers_warn_and_still_complete():
    import distributed

    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=True,
                                  host="127.0.0.1", dashboard_address=":0",
                                  silence_logs=logging.ERROR) as cl:
        with pytest.warns(RuntimeWarning, match="--nthreads 1"):
            res = run_sweep(eig_case, 6, seed=2, scheduler=cl.scheduler_address,
                            progress=False)
    assert res.parallelism == 2 and res.ok
    serial = run_sweep(eig_case, 6, seed=2, scheduler="serial", progress=False)
    assert _bits(res.values) == _bits(serial.values)
