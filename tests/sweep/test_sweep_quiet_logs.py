"""Dask's own tracebacks on a lost scheduler are quieted in command-line runs only."""

from __future__ import annotations

import logging

import pytest

from gncbench.sweep import SweepError, quiet_dask_logs, run_sweep


class _Records(logging.Handler):
    def __init__(self) -> None:
        super().__init__(logging.DEBUG)
        self.records: list[logging.LogRecord] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.records.append(record)


def _levels() -> dict[str, int]:
    return {n: logging.getLogger(n).level for n in list(logging.Logger.manager.loggerDict)
            if n.split(".")[0] in ("distributed", "tornado")}


@pytest.fixture
def dask_logger():
    lg = logging.getLogger("distributed.client")
    h = _Records()
    lg.addHandler(h)
    old = lg.level
    lg.setLevel(logging.WARNING)
    yield lg, h
    lg.removeHandler(h)
    lg.setLevel(old)


def test_quiet_inside_restored_after(dask_logger):
    import distributed  # noqa: F401 - its import sets its loggers' levels; the block imports it first

    lg, h = dask_logger
    before = _levels()
    child = logging.getLogger("distributed.core.made_during_the_run")
    with quiet_dask_logs("tcp://127.0.0.1:8786"):
        try:
            raise OSError("Stream is closed")
        except OSError:
            lg.exception("Failed to reconnect to scheduler")
            logging.getLogger("distributed.batched").exception("lost")
            logging.getLogger("tornado.application").exception("Exception in callback")
            child.error("new logger")
    assert h.records == []
    assert {n: v for n, v in _levels().items() if n in before} == before
    lg.error("after the run: logged again")
    assert [r.getMessage() for r in h.records] == ["after the run: logged again"]


def test_restored_when_the_run_raises(dask_logger):
    import distributed  # noqa: F401 - its import sets its loggers' levels; the block imports it first

    before = _levels()
    with pytest.raises(SweepError), quiet_dask_logs("tcp://10.0.0.5:8786"):
        raise SweepError("lost the Dask scheduler")
    assert {n: v for n, v in _levels().items() if n in before} == before


@pytest.mark.parametrize("scheduler", [None, "serial", "processes"])
def test_local_backends_leave_logging_alone(dask_logger, scheduler):
    lg, h = dask_logger
    with quiet_dask_logs(scheduler):
        lg.error("kept")
    assert len(h.records) == 1


def test_library_run_sweep_leaves_logging_as_it_found_it(dask_logger):
    before = _levels()
    run_sweep(abs, [1.0, -2.0], scheduler="serial", progress=False)
    assert _levels() == before


def test_cli_run_is_one_line_when_the_scheduler_is_lost(dask_logger, run_cli, monkeypatch):
    """The robustness command quiets Dask's loggers while the sweep runs (and only then)."""
    import gncbench.flutter.studies.robustness as rob  # the command imports them when it runs

    lg, h = dask_logger
    seen = {}

    def lost(*args, **kwargs):
        seen["quiet"] = not lg.isEnabledFor(logging.ERROR)
        try:
            raise OSError("Timed out trying to connect")
        except OSError:
            lg.exception("Failed to reconnect to scheduler after 30 s")
        raise SweepError("lost the Dask scheduler (OSError); completed cases are kept")

    monkeypatch.setattr(rob, "run_robustness", lost)
    monkeypatch.setattr(rob, "prepare_study", lambda *a, **k: None)
    status, out, err = run_cli("flutter", "robustness", "--samples", "2", "--scheduler",
                               "tcp://127.0.0.1:8786", "--controllers", "open-loop")
    assert status == 1 and out == ""
    assert err.strip().splitlines() == [
        "gncbench: error: lost the Dask scheduler (OSError); completed cases are kept"]
    assert seen["quiet"] and h.records == []
    assert lg.isEnabledFor(logging.ERROR)  # restored


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.slow
def test_scheduler_killed_mid_sweep_gives_one_line(tmp_path, subprocess_env):
    """A real scheduler and worker, killed under a running command: only our line."""
    import os
    import signal
    import socket
    import subprocess
    import sys
    import time

    env = {**subprocess_env, "DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT": "2s"}
    port = _free_port()
    addr = f"tcp://127.0.0.1:{port}"
    procs = []
    try:
        procs.append(subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
             "--port", str(port), "--no-dashboard"], env=env,
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        procs.append(subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_worker", addr, "--nthreads", "1",
             "--nworkers", "1", "--no-dashboard"], env=env,
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        results = tmp_path / "r.jsonl"
        # the command reports the loss once its reconnection window (--connect-timeout) is
        # over: a short window once the scheduler is listening keeps the test quick
        deadline = time.monotonic() + 60
        while True:
            try:
                socket.create_connection(("127.0.0.1", port), timeout=1).close()
                break
            except OSError:
                assert time.monotonic() < deadline, "the scheduler did not start"
                time.sleep(0.1)
        run = subprocess.Popen(
            [sys.executable, "-m", "gncbench", "sweep", "demo", "--samples", "1000000",
             "--scheduler", addr, "--connect-timeout", "8", "--no-progress", "--results",
             str(results)], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        procs.append(run)
        deadline = time.monotonic() + 60
        while not (results.exists() and results.read_text().count("\n") >= 2):
            assert run.poll() is None and time.monotonic() < deadline, run.stderr.read()
            time.sleep(0.1)
        os.kill(procs[0].pid, signal.SIGKILL)
        _, err = run.communicate(timeout=60)
    finally:
        for p in procs:
            p.kill()
            p.wait()
    assert run.returncode == 1, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("gncbench: error: lost the Dask"), err
    assert "Traceback" not in err and "distributed" not in err.split("(")[0]
