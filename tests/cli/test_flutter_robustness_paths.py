"""``flutter robustness`` output paths: refused before any work."""

from __future__ import annotations

import os

import pytest


def _one_line_exit_2(status, err):
    assert status == 2, err
    assert len(err.strip().splitlines()) == 1 and err.startswith("gncbench: error: "), err


def test_results_and_out_naming_the_same_file_are_refused(run_cli, tmp_path):
    f = tmp_path / "rob.json"
    status, out, err = run_cli("flutter", "robustness", "--samples", "2", "--scheduler",
                               "serial", "--results", str(f), "--out", str(f))
    _one_line_exit_2(status, err)
    assert "--out" in err and "--results" in err
    assert not f.exists() and out == ""


def test_same_file_through_another_spelling_is_refused(run_cli, tmp_path, monkeypatch):
    (tmp_path / "d").mkdir()
    monkeypatch.chdir(tmp_path / "d")
    status, _, err = run_cli("flutter", "robustness", "--samples", "2", "--scheduler",
                             "serial", "--results", "r.jsonl", "--out",
                             os.path.join("..", "d", "r.jsonl"))
    _one_line_exit_2(status, err)
    assert not (tmp_path / "d" / "r.jsonl").exists()


@pytest.mark.parametrize("sub", ["missing/r.jsonl", "missing/deeper/r.jsonl"])
def test_results_in_a_missing_folder_is_exit_2_and_creates_nothing(run_cli, tmp_path, sub):
    status, out, err = run_cli("flutter", "robustness", "--samples", "2", "--scheduler",
                               "serial", "--results", str(tmp_path / sub))
    _one_line_exit_2(status, err)
    assert "--results" in err and "does not exist" in err
    assert not (tmp_path / "missing").exists()
    assert out == ""


def test_sweep_options_refuse_a_missing_folder_but_the_api_creates_it(tmp_path):
    import argparse

    from gncbench import InputError
    from gncbench.sweep import add_sweep_arguments, run_sweep, sweep_options

    p = argparse.ArgumentParser()
    add_sweep_arguments(p)
    with pytest.raises(InputError, match="does not exist"):
        sweep_options(p.parse_args(["--results", str(tmp_path / "no" / "r.jsonl")]))
    assert not (tmp_path / "no").exists()
    res = run_sweep(abs, [1.0], scheduler="serial", results_file=tmp_path / "api" / "r.jsonl",
                    progress=False)
    assert res.results_file.is_file()  # the documented behaviour of the API
