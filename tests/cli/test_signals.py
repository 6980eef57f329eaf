"""SIGTERM ends every long command like Ctrl-C: cleanup, children ended, exit 143 (issue 16,
item 10). Real subprocesses (``python -m gncbench`` or ``gncbench.cli.main``) are signalled.
"""

from __future__ import annotations

import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import psutil
import pytest


def _wait_for(cond, proc, timeout_s: float, what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while not cond():
        if proc.poll() is not None:
            raise AssertionError(f"exited with {proc.returncode} before {what}: "
                                 f"{proc.stderr.read() if proc.stderr else ''}")
        assert time.monotonic() < deadline, f"timed out waiting for {what}"
        time.sleep(0.1)


@pytest.mark.slow
def test_sigterm_ends_the_process_pool_workers_and_the_resource_tracker(tmp_path,
                                                                       subprocess_env):
    results = tmp_path / "r.jsonl"
    proc = subprocess.Popen(
        [sys.executable, "-m", "gncbench", "flutter", "robustness", "--samples", "20000",
         "--scheduler", "processes", "--workers", "2", "--controllers", "open-loop",
         "--no-progress", "--results", str(results)],
        env=subprocess_env, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True)
    try:
        def running() -> bool:  # the workers have recorded a case or more
            return results.is_file() and results.read_bytes().count(b"\n") >= 2

        _wait_for(running, proc, 240, "the first recorded cases")
        children = psutil.Process(proc.pid).children(recursive=True)
        assert len(children) >= 2, children  # 2 workers (and the resource tracker)
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=60)  # EOF on stderr: nobody else holds the pipe
        assert proc.returncode == 143, err
        assert "gncbench: terminated" in err and "Traceback" not in err, err
        _, alive = psutil.wait_procs(children, timeout=15)
        assert alive == [], alive
    finally:
        proc.kill()
        proc.wait()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.jsonl"]  # no temporary file


_SLOW_SAVE = textwrap.dedent("""
    import pathlib, sys, time
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.figure
    orig = matplotlib.figure.Figure.savefig
    def slow(self, fname, *a, **k):
        orig(self, fname, *a, **k)
        pathlib.Path(sys.argv[2]).write_text("saved")
        time.sleep(120)
    matplotlib.figure.Figure.savefig = slow
    from gncbench.cli import main
    sys.exit(main(["tether", "map", "--n", "1", "--ratio-min", "2", "--ratio-max", "2",
                   "--orbits-min", "1", "--orbits-max", "1", "--out", sys.argv[1]]))
""")


@pytest.mark.slow
@pytest.mark.parametrize("existing", [False, True])
def test_sigterm_while_tether_map_writes_its_figure(tmp_path, subprocess_env, existing):
    """Killed while the PNG is being written: no temporary file is left, and the folder holds
    the old pair of files (or nothing, and no folder it created), never a JSON without its
    PNG."""
    out = tmp_path / "maps" / "m"
    flag = tmp_path / "saved"
    if existing:
        out.mkdir(parents=True)
        (out / "design_map.json").write_text("old json")
        (out / "design_map.png").write_bytes(b"old png")
    proc = subprocess.Popen([sys.executable, "-c", _SLOW_SAVE, str(out), str(flag)],
                            env=subprocess_env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        _wait_for(flag.exists, proc, 240, "the figure to be written")
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=60)
        assert proc.returncode == 143, err
    finally:
        proc.kill()
        proc.wait()
    if existing:
        assert sorted(p.name for p in out.iterdir()) == ["design_map.json", "design_map.png"]
        assert (out / "design_map.json").read_text() == "old json"
        assert (out / "design_map.png").read_bytes() == b"old png"
    else:
        assert not (tmp_path / "maps").exists()  # the folders it created are gone too


def test_the_handler_is_set_only_while_a_command_runs(run_cli):
    before = signal.getsignal(signal.SIGTERM)
    status, _, _ = run_cli("tether", "law", "--l0", "1", "--lf", "2", "--json")
    assert status == 0
    assert signal.getsignal(signal.SIGTERM) is before


def test_sigterm_in_process_exits_143_and_cleans_temporary_files(tmp_path, monkeypatch,
                                                                  run_cli):
    """The handler turns SIGTERM into an exception that unwinds through the atomic writer."""
    import os

    from gncbench.cli import tether

    def terminate(*_a, **_k):
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(5)  # the handler raises before this ends
        raise AssertionError("SIGTERM did not interrupt")

    class Figs:
        @staticmethod
        def design_map_figure(_dm):
            return None

        save = staticmethod(terminate)

    monkeypatch.setattr(tether, "_figures", lambda: Figs)
    out = tmp_path / "m"
    status, _, err = run_cli("tether", "map", "--n", "1", "--ratio-min", "2", "--ratio-max",
                             "2", "--orbits-min", "1", "--orbits-max", "1", "--out", str(out))
    assert status == 143, err
    assert err.strip().endswith("gncbench: terminated")
    assert not out.exists()
    assert list(Path(tmp_path).iterdir()) == []
