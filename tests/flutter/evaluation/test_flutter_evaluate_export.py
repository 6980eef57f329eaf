"""``flutter evaluate --export-mat`` targets: checked before the controller
is designed, one line and exit 2 for a folder, an empty path or an unwritable place."""

from __future__ import annotations

import os

import pytest


def _one_line_exit_2(status, err):
    assert status == 2, err
    assert len(err.strip().splitlines()) == 1 and err.startswith("gncbench: error: "), err
    assert "Traceback" not in err


@pytest.fixture
def no_design(monkeypatch):
    import gncbench.flutter.evaluation.registry as ev  # the command imports it when it runs

    monkeypatch.setattr(ev, "build_controller",
                        lambda *a, **k: pytest.fail("controller designed before the check"))


@pytest.mark.parametrize("target", ["{tmp}", "", "{tmp}/file.txt/k.mat", "{tmp}/no/k.mat",
                                    "{tmp}/sub/"])
def test_bad_export_target_is_refused_first(run_cli, tmp_path, no_design, target):
    (tmp_path / "file.txt").write_text("x")
    status, out, err = run_cli("flutter", "evaluate", "--controller", "lqg", "--export-mat",
                               target.format(tmp=tmp_path))
    _one_line_exit_2(status, err)
    assert "--export-mat" in err and out == ""


def test_read_only_folder_is_refused_first(run_cli, tmp_path, no_design, monkeypatch):
    real = os.access
    monkeypatch.setattr(os, "access", lambda p, m, *a, **k: False
                        if os.fspath(p) == str(tmp_path) else real(p, m, *a, **k))
    status, _, err = run_cli("flutter", "evaluate", "--controller", "lqg", "--export-mat",
                             str(tmp_path / "k.mat"))
    _one_line_exit_2(status, err)
    assert "not writable" in err


def test_write_failure_found_only_by_writing_is_one_line(run_cli, tmp_path, monkeypatch):
    """A read-only file system (or root's view of one) fails only at the write."""
    import gncbench.flutter.controllers.export_linear as ex  # imported when it runs

    def read_only(*a, **k):
        raise OSError(30, "Read-only file system", str(tmp_path / "k.mat"))

    monkeypatch.setattr(ex, "save_mat", read_only)
    status, out, err = run_cli("flutter", "evaluate", "--controller", "lqg", "--export-mat",
                               str(tmp_path / "k.mat"))
    _one_line_exit_2(status, err)
    assert "Read-only file system" in err and out == ""


def test_cli_turns_an_unforeseen_os_error_into_one_line(run_cli, monkeypatch):
    import gncbench.cli.tether as tcli

    def boom(args):
        raise IsADirectoryError(21, "Is a directory", "/x/trajectory.csv")

    monkeypatch.setattr(tcli, "_law", boom)
    status, _, err = run_cli("tether", "law", "--l0", "1", "--lf", "10")
    _one_line_exit_2(status, err)
    assert "/x/trajectory.csv" in err
