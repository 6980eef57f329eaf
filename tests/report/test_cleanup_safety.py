"""Cleanup of ``gncbench reproduce`` removes only what gncbench wrote (issue 16, items 1-3).

Every attack puts something precious where cleanup looks: outside OUT behind a link (at every
depth), or inside OUT under a name gncbench uses. After the run the precious files must be
there, byte for byte; where the run cannot go on without discarding one, it is refused with
exit 2, one line naming the file, before any work.
"""

from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

import pytest

from gncbench import InputError
from gncbench.report import _publish
from gncbench.report.build import reproduce

sys.path.insert(0, str(Path(__file__).parent))

A = "_fake_section"
B = "_fake_section_b"
OLD = time.time() - 7200  # two hours: far beyond every grace period


def _precious(root: Path) -> Path:
    """A folder outside OUT with an old sub-folder and a file (what item 1 deleted)."""
    d = root / "precious"
    (d / "v1").mkdir(parents=True)
    (d / "v1" / "ch1.tex").write_text("x")
    (d / "top.txt").write_text("y")
    os.utime(d / "v1", (OLD, OLD))
    os.utime(d, (OLD, OLD))
    return d


def _intact(d: Path) -> None:
    assert (d / "v1" / "ch1.tex").read_text() == "x"
    assert (d / "top.txt").read_text() == "y"


def _age(p: Path) -> None:
    os.utime(p, (OLD, OLD), follow_symlinks=False)


def _one_line_2(status: int, err: str) -> None:
    assert status == 2, err
    assert len(err.strip().splitlines()) == 1 and err.startswith("gncbench: error: "), err


def _killed_staging(out: Path) -> Path:
    """A staging folder of a run killed mid-way (its lock released, two hours old)."""
    staging, lock = _publish.new_staging(out)
    (staging / "figures").mkdir()
    (staging / "figures" / "half.png").write_bytes(b"png")
    lock.close()
    _age(staging)
    return staging


# -- item 1: a linked .versions ----------------------------------------------------------------


def test_linked_versions_is_refused_and_nothing_outside_is_deleted(tmp_path, run_cli):
    precious = _precious(tmp_path)
    out = tmp_path / "P"
    out.mkdir()
    (out / _publish.VERSIONS).symlink_to(precious)
    status, stdout, err = run_cli("reproduce", "--quick", "--out", str(out), "--no-progress")
    _one_line_2(status, err)
    assert ".versions is a symbolic link" in err and stdout == ""
    _intact(precious)
    with pytest.raises(InputError, match="symbolic link"):
        _publish.remove_stale(out)
    _intact(precious)
    assert sorted(p.name for p in out.iterdir()) == [_publish.VERSIONS]


# -- item 3: links at every depth are never followed -------------------------------------------


@pytest.mark.parametrize("where", [
    "versions-entry",        # OUT/.versions/<a version-like name> -> precious
    "staging-entry",         # OUT/.reproduce-<run id> -> precious
    "staging-depth-1",       # a killed run's staging/figures/link -> precious
    "staging-depth-2",       # staging/figures/sub/link -> precious
    "version-depth-1",       # a stale version/link -> precious
    "version-depth-2",       # a stale version/figures/link -> precious
    "tmp-link",              # OUT/.tmp-<dead pid>-<hex>-figures -> precious
    "tmp-folder",            # a real .tmp-<dead pid>-... folder holding a link -> precious
])
@pytest.mark.slow
def test_links_to_folders_outside_out_are_never_followed(tmp_path, where):
    precious = _precious(tmp_path)
    out = tmp_path / "R"
    reproduce(out, builders=[A], show_progress=False)
    dead_pid = 2 ** 22 + 12345  # above the default pid_max: no such process
    kept: Path
    if where == "versions-entry":
        kept = out / _publish.VERSIONS / f"20200101T000000-1-{'a' * 32}"
        kept.symlink_to(precious)
    elif where == "staging-entry":
        kept = out / f"{_publish.STAGING_PREFIX}{'b' * 32}"
        kept.symlink_to(precious)
    elif where.startswith("staging-depth"):
        kept = _killed_staging(out)
        parent = kept / "figures" / ("sub" if where.endswith("2") else "")
        parent.mkdir(exist_ok=True)
        (parent / "link").symlink_to(precious)
        _age(kept)
    elif where.startswith("version-depth"):
        old = (out / _publish.CURRENT).resolve()
        held = _publish.hold(old)  # a live run holds it, so the next run keeps it ...
        try:
            reproduce(out, builders=[B], show_progress=False)
        finally:
            held.close()  # ... and it is stale now
        parent = old / ("figures" if where.endswith("2") else "")
        (parent / "link").symlink_to(precious)
        kept = old
    elif where == "tmp-link":
        kept = out / f".tmp-{dead_pid}-0123abcd-figures"
        kept.symlink_to(precious)
    else:
        kept = out / f".tmp-{dead_pid}-0123abcd-figures"
        kept.mkdir()
        (kept / "link").symlink_to(precious)
    reproduce(out, builders=[B], show_progress=False)
    _publish.remove_stale(out)
    _intact(precious)
    assert os.path.lexists(kept), where  # not gncbench's as it is: left in place


@pytest.mark.slow
def test_a_stale_folder_of_gncbench_is_still_removed(tmp_path):
    """The rule does not stop cleanup: a killed run's staging folder and an abandoned
    version, holding only what gncbench wrote, go."""
    out = tmp_path / "R"
    reproduce(out, builders=[A], show_progress=False)
    staging = _killed_staging(out)
    old = (out / _publish.CURRENT).resolve()
    reproduce(out, builders=[B], show_progress=False)
    assert not staging.exists() and not old.exists()
    assert len(list((out / _publish.VERSIONS).iterdir())) == 1


# -- item 2: the user's files inside OUT -------------------------------------------------------


@pytest.mark.parametrize("layout", ["links", "legacy"])
def test_user_figure_in_the_report_is_refused_not_discarded(tmp_path, run_cli, layout):
    out = tmp_path / "R"
    reproduce(out, builders=[A], show_progress=False)
    if layout == "legacy":  # the real files of an older gncbench, no links
        src = tmp_path / "src"
        os.rename(out, src)
        out.mkdir()
        for n in ("report.html", "results.json", "assumptions.md"):
            (out / n).write_bytes((src / n).read_bytes())
        (out / "figures").mkdir()
        for f in (src / "figures").iterdir():
            (out / "figures" / f.name).write_bytes(f.read_bytes())
    (out / "figures" / "my_plot.png").write_bytes(b"mine")
    before = sorted(p.name for p in out.iterdir())
    status, _, err = run_cli("reproduce", "--quick", "--out", str(out), "--no-progress")
    _one_line_2(status, err)
    assert f"{out / 'figures' / 'my_plot.png'} was not written by gncbench" in err
    assert (out / "figures" / "my_plot.png").read_bytes() == b"mine"
    assert sorted(p.name for p in out.iterdir()) == before  # nothing created, nothing moved
    with pytest.raises(InputError, match=r"my_plot\.png"):
        reproduce(out, builders=[B], show_progress=False)
    assert (out / "figures" / "my_plot.png").read_bytes() == b"mine"


@pytest.mark.slow
def test_user_folders_named_like_gncbench_folders_are_kept(tmp_path):
    out = tmp_path / "R"
    reproduce(out, builders=[A], show_progress=False)
    notes = out / _publish.VERSIONS / "my_notes"
    notes.mkdir()
    (notes / "n.txt").write_text("notes")
    mine = out / ".reproduce-mine"
    mine.mkdir()
    (mine / "m.txt").write_text("mine")
    empty = out / ".reproduce-empty"  # empty, but not a name gncbench gives
    empty.mkdir()
    fake = out / f"{_publish.STAGING_PREFIX}{'c' * 32}"  # gncbench's name, not its marker
    fake.mkdir()
    (fake / "f.txt").write_text("f")
    for p in (notes, mine, empty, fake):
        _age(p)
    reproduce(out, builders=[B], show_progress=False)
    _publish.remove_stale(out)
    assert (notes / "n.txt").read_text() == "notes"
    assert (mine / "m.txt").read_text() == "mine"
    assert (fake / "f.txt").read_text() == "f"
    assert empty.is_dir()


@pytest.mark.slow
def test_a_stale_version_holding_a_user_file_is_kept(tmp_path):
    out = tmp_path / "R"
    reproduce(out, builders=[A], show_progress=False)
    old = (out / _publish.CURRENT).resolve()
    held = _publish.hold(old)
    try:
        reproduce(out, builders=[B], show_progress=False)
    finally:
        held.close()
    (old / "figures" / "mine.png").write_bytes(b"mine")  # saved there by the user
    reproduce(out, builders=[A], show_progress=False)
    assert (old / "figures" / "mine.png").read_bytes() == b"mine"


def test_marker_and_manifest_of_a_version(tmp_path):
    """The marker is the first file of a staging folder; a version's lists its files."""
    out = tmp_path / "R"
    out.mkdir()
    staging, lock = _publish.new_staging(out)
    try:
        names = sorted(os.listdir(staging))
        assert names == sorted([_publish.MARKER, _publish.LOCK_NAME])
        run = staging.name[len(_publish.STAGING_PREFIX):]
        assert json.loads((staging / _publish.MARKER).read_text())["run"] == run
    finally:
        lock.close()
    reproduce(out, builders=[A], show_progress=False)
    version = (out / _publish.CURRENT).resolve()
    doc = json.loads((version / _publish.MARKER).read_text())
    assert version.name.endswith(doc["run"])
    assert doc["files"] == sorted(["figures/", "figures/fake_line.png", "report.html",
                                   "results.json", "assumptions.md"])


@pytest.mark.parametrize("name", ["figures", "report.html", "current"])
def test_foreign_links_in_place_of_the_stable_names_are_refused(tmp_path, run_cli, name):
    precious = _precious(tmp_path)
    out = tmp_path / "R"
    out.mkdir()
    (out / name).symlink_to(precious if name != "report.html" else precious / "top.txt")
    status, _, err = run_cli("reproduce", "--quick", "--out", str(out), "--no-progress")
    _one_line_2(status, err)
    assert str(out / name) in err
    _intact(precious)
