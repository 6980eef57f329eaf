"""Publishing ``gncbench reproduce`` atomically.

A reader of the output folder must see the old report or the new one, whole, whatever is
killed when; what killed runs leave behind is removed by the next run, but not the folders of
a run that is still alive.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from gncbench import InputError
from gncbench.report import _publish
from gncbench.report.build import reproduce

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE))

A = "_fake_section"
B = "_fake_section_b"
_WHOLE = {"fake": ("fake_line.png", "Lines are drawn"),
          "fake_b": ("fake_b_line.png", "Section B assumption")}


class _Killed(BaseException):
    """Stands for SIGKILL: nothing after it runs (see the no-op cleanup below)."""


def _visible(out: Path) -> dict[str, bytes]:
    """What a reader sees through the stable names of ``out``."""
    seen = {n: (out / n).read_bytes() for n in ("report.html", "results.json", "assumptions.md")
            if (out / n).is_file()}
    if (out / "figures").is_dir():
        seen.update({f"figures/{p.name}": p.read_bytes() for p in (out / "figures").iterdir()})
    return seen


def _version(seen: dict[str, bytes]) -> str:
    """The section key of a whole report; fails on a mix of two reports or a missing part."""
    data = json.loads(seen["results.json"])
    (key,) = data["sections"]
    fig, assumption = _WHOLE[key]
    assert sorted(k for k in seen if k.startswith("figures/")) == [f"figures/{fig}"]
    assert data["figures"] == [f"figures/{fig}"]
    html = seen["report.html"].decode()
    assert f"src='figures/{fig}'" in html and f"{data['run_seconds']:.1f}" in html
    assert assumption in seen["assumptions.md"].decode()
    return key


def _leftovers(out: Path) -> list[str]:
    names = [p.name for p in out.iterdir()
             if p.name.startswith((_publish.STAGING_PREFIX, ".tmp-"))]
    versions = out / _publish.VERSIONS
    if versions.is_dir():
        names += [f"{_publish.VERSIONS}/{p.name}" for p in versions.iterdir()]
    return names


@pytest.fixture(scope="module")
def old_reports(tmp_path_factory):
    """A report of section A in the current layout and the same in the layout of older
    versions (real files, no links)."""
    root = tmp_path_factory.mktemp("old")
    reproduce(root / "links", builders=[A], show_progress=False)
    legacy = root / "legacy"
    legacy.mkdir()
    for n in ("report.html", "results.json", "assumptions.md"):
        shutil.copyfile(root / "links" / n, legacy / n)
    shutil.copytree(root / "links" / "figures", legacy / "figures")
    (root / "fresh").mkdir()
    return {"links": root / "links", "legacy": legacy, "fresh": root / "fresh"}


def _steps(tmp_path, old_reports, layout) -> list[str]:
    seen: list[str] = []
    out = tmp_path / f"record-{layout}"
    shutil.copytree(old_reports[layout], out, symlinks=True)
    orig = _publish._step
    _publish._step = seen.append
    try:
        reproduce(out, builders=[B], show_progress=False)
    finally:
        _publish._step = orig
    return seen


@pytest.mark.slow
@pytest.mark.parametrize("layout", ["links", "legacy", "fresh"])
def test_kill_at_every_step_of_publishing(tmp_path, old_reports, layout, monkeypatch):
    """Layouts: a report of this version, one of an older version (real files, adopted), an
    empty folder (the stable links are made, dangling, before the switch)."""
    steps = _steps(tmp_path, old_reports, layout)
    assert {"installed", "current", "cleaned"} <= set(steps)
    if layout == "legacy":
        assert {"legacy installed", "legacy link figures", "legacy link report.html"} <= set(
            steps)
    if layout == "fresh":
        assert {"link figures", "link report.html"} <= set(steps)
    before = _visible(old_reports[layout])
    assert _version(before) == "fake" if layout != "fresh" else before == {}
    for k, label in enumerate(steps):
        out = tmp_path / f"{layout}-{k}"
        shutil.copytree(old_reports[layout], out, symlinks=True)

        def kill(name, label=label):
            if name == label:
                raise _Killed(name)

        with monkeypatch.context() as m:
            m.setattr(_publish, "_step", kill)
            m.setattr(_publish, "_discard", lambda _p: None)  # a killed run cleans nothing
            with pytest.raises(_Killed):
                reproduce(out, builders=[B], show_progress=False)
        seen = _visible(out)
        switched = k >= steps.index("current")
        if switched or before:
            key = _version(seen)  # whole: never a mix, never a part missing
            assert key == ("fake_b" if switched else "fake"), label
        if not switched:
            assert seen == before, label  # byte for byte the old report (or nothing)
        # the next run publishes and removes what the killed one left behind
        reproduce(out, builders=[B], show_progress=False)
        assert _version(_visible(out)) == "fake_b"
        left = _leftovers(out)
        assert len(left) == 1 and left[0].startswith(_publish.VERSIONS), (label, left)
        assert os.readlink(out / "current") == left[0]


def test_isadirectory_in_place_of_the_report_changes_nothing(tmp_path, old_reports):
    """``mkdir -p R/report.html`` used to fail after figures/ and results.json were replaced.
    """
    out = tmp_path / "R"
    shutil.copytree(old_reports["legacy"], out)
    os.remove(out / "report.html")
    (out / "report.html").mkdir()
    tree = sorted((p.relative_to(out), p.is_dir()) for p in out.rglob("*"))
    before = _visible(out)
    with pytest.raises(InputError, match=r"report\.html is a folder"):
        reproduce(out, builders=[B], show_progress=False)
    assert sorted((p.relative_to(out), p.is_dir()) for p in out.rglob("*")) == tree
    assert _visible(out) == before


def test_cli_folder_in_place_of_the_report_is_one_line_exit_2(tmp_path, run_cli):
    (tmp_path / "R" / "report.html").mkdir(parents=True)
    status, out, err = run_cli("reproduce", "--quick", "--out", str(tmp_path / "R"),
                               "--no-progress")
    assert status == 2 and out == "" and len(err.splitlines()) == 1, err
    assert "report.html" in err
    assert sorted(p.name for p in (tmp_path / "R").iterdir()) == ["report.html"]


def _script(body: str) -> str:
    head = (f"import os, signal, sys\nsys.path.insert(0, {str(HERE)!r})\n"
            "from gncbench.report import _publish\n"
            "from gncbench.report.build import reproduce\n")
    return head + textwrap.dedent(body)


@pytest.mark.slow
@pytest.mark.parametrize("label", ["installed", "current", "legacy link figures"])
def test_sigkill_while_publishing(tmp_path, old_reports, subprocess_env, label):
    out = tmp_path / "R"
    shutil.copytree(old_reports["legacy" if label.startswith("legacy") else "links"], out,
                    symlinks=True)
    before = _visible(out)
    script = _script(f"""
        def step(name):
            if name == {label!r}:
                os.kill(os.getpid(), signal.SIGKILL)
        _publish._step = step
        reproduce(sys.argv[1], builders=["_fake_section_b"], show_progress=False)
    """)
    proc = subprocess.run([sys.executable, "-c", script, str(out)], env=subprocess_env,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == -signal.SIGKILL, proc.stderr
    seen = _visible(out)
    if label == "current":
        assert _version(seen) == "fake_b"
    else:
        assert seen == before
    assert _leftovers(out)  # the killed run left folders behind ...
    reproduce(out, builders=[B], show_progress=False)
    assert _version(_visible(out)) == "fake_b"
    assert len(_leftovers(out)) == 1  # ... which the next run removed


# -- item 2: stale staging folders -------------------------------------------------------------


@pytest.mark.slow
def test_staging_of_a_killed_run_is_removed_but_not_that_of_a_live_one(tmp_path, old_reports,
                                                                      subprocess_env):
    out = tmp_path / "R"
    shutil.copytree(old_reports["links"], out, symlinks=True)
    script = _script("""
        from gncbench.report import build
        def killer(ctx):
            os.kill(os.getpid(), signal.SIGKILL)
        import types
        sys.modules["_killer_section"] = types.SimpleNamespace(build=killer)
        reproduce(sys.argv[1], builders=["_fake_section", "_killer_section"],
                  show_progress=False)
    """)
    proc = subprocess.run([sys.executable, "-c", script, str(out)], env=subprocess_env,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == -signal.SIGKILL, proc.stderr
    dead = [p for p in out.iterdir() if p.name.startswith(_publish.STAGING_PREFIX)]
    assert len(dead) == 1 and (dead[0] / "figures" / "fake_line.png").exists()
    live, lock = _publish.new_staging(out)  # a run that is still going: this process
    try:
        fresh = out / (_publish.STAGING_PREFIX + "0" * 32)  # just created by a run, no marker yet
        fresh.mkdir()
        reproduce(out, builders=[B], show_progress=False)
        assert not dead[0].exists()
        assert live.is_dir() and fresh.is_dir()
        old = time.time() - 3600  # an unlocked folder of an older gncbench, an hour old
        os.utime(fresh, (old, old))
        assert _publish.remove_stale(out) == [fresh]
        assert live.is_dir()
    finally:
        lock.close()
    assert _publish.remove_stale(out) == [live]


@pytest.mark.slow
def test_sigterm_removes_the_staging_folder(tmp_path, subprocess_env):
    out = tmp_path / "R"
    out.mkdir()
    script = _script("""
        import time, types
        from gncbench.cli import main
        from gncbench.report import build
        def slow(ctx):
            (ctx.out_dir / "started").write_text("x")
            time.sleep(60)
        sys.modules["_slow_section"] = types.SimpleNamespace(build=slow)
        build.SECTION_BUILDERS = ("_slow_section",)
        import gncbench.report.build as b
        orig = b.reproduce
        b.reproduce = lambda *a, **k: orig(*a, **{**k, "builders": ("_slow_section",)})
        sys.exit(main(["reproduce", "--out", sys.argv[1], "--no-progress"]))
    """)
    proc = subprocess.Popen([sys.executable, "-c", script, str(out)], env=subprocess_env,
                            stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        while not list(out.glob(".reproduce-*/started")):
            assert time.monotonic() < deadline and proc.poll() is None, proc.stderr
            time.sleep(0.05)
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=30) == 128 + signal.SIGTERM
    finally:
        proc.kill()
        proc.wait()
        proc.stderr.close()  # an unclosed pipe is a ResourceWarning (an error in the tests)
    assert list(out.iterdir()) == []


# -- item 11: an empty --out -------------------------------------------------------------------


def test_empty_out_is_refused(tmp_path, monkeypatch, run_cli):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(InputError, match="--out"):
        reproduce("", builders=[A], show_progress=False)
    status, out, err = run_cli("reproduce", "--quick", "--out", "", "--no-progress")
    assert status == 2 and out == ""
    assert err.startswith("gncbench: error: --out = ''") and len(err.splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


def test_files_and_folders_follow_the_umask(tmp_path):
    from gncbench._io import FILE_MODE, FOLDER_MODE

    reproduce(tmp_path / "R", builders=[A], show_progress=False)
    version = (tmp_path / "R" / "current").resolve()
    assert os.stat(version).st_mode & 0o777 == FOLDER_MODE
    for p in ("report.html", "results.json", "assumptions.md", "figures/fake_line.png"):
        assert os.stat(tmp_path / "R" / p).st_mode & 0o777 == FILE_MODE, p
