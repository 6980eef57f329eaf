"""The reusable sweep command-line options and the demo command built on them."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from gncbench import InputError
from gncbench.sweep import DEFAULT_CONNECT_TIMEOUT, add_sweep_arguments, sweep_options


def _parse(*argv: str, **kwargs) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    add_sweep_arguments(parser, **kwargs)
    return parser.parse_args(list(argv))


def test_defaults_and_run_kwargs():
    opts = sweep_options(_parse())
    assert opts.samples == 100 and opts.seed == 0 and opts.scheduler is None
    assert opts.workers is None and opts.results_file is None
    assert opts.resume is True and opts.progress is True
    assert opts.connect_timeout == DEFAULT_CONNECT_TIMEOUT
    assert set(opts.run_kwargs()) == {"seed", "scheduler", "workers", "results_file", "resume",
                                      "progress", "connect_timeout"}


def test_every_option_is_passed_through(tmp_path):
    opts = sweep_options(_parse("--samples", "7", "--seed", "12", "--scheduler",
                                "tcp://10.0.0.5:8786", "--workers", "3", "--results",
                                str(tmp_path / "r.jsonl"), "--no-resume", "--no-progress",
                                "--connect-timeout", "2.5"))
    assert opts.samples == 7 and opts.seed == 12 and opts.scheduler == "tcp://10.0.0.5:8786"
    assert opts.workers == 3 and opts.results_file == Path(tmp_path / "r.jsonl")
    assert opts.resume is False and opts.progress is False and opts.connect_timeout == 2.5


def test_grid_studies_can_leave_out_samples():
    args = _parse("--seed", "1", samples=False)
    assert not hasattr(args, "samples") and sweep_options(args).samples is None


@given(st.one_of(st.integers(max_value=0), st.integers(min_value=1001)))
def test_samples_out_of_range_name_the_option(n):
    with pytest.raises(InputError, match=r"^--samples = .*1 <= --samples <= 1000"):
        sweep_options(_parse("--samples", str(n), max_samples=1000))


@pytest.mark.parametrize(
    ("argv", "option"),
    [
        (["--seed", "-1"], "--seed"),
        (["--workers", "0"], "--workers"),
        (["--scheduler", "localhost:8786"], "--scheduler"),
        (["--connect-timeout", "0"], "--connect-timeout"),
        (["--connect-timeout", "1e6"], "--connect-timeout"),
    ],
)
def test_bad_options_name_the_option(argv, option):
    with pytest.raises(InputError) as err:
        sweep_options(_parse(*argv))
    assert err.value.parameter == option


def test_existing_results_with_no_resume_is_refused(tmp_path):
    path = tmp_path / "r.jsonl"
    path.write_text("{}\n")
    assert sweep_options(_parse("--results", str(path))).resume is True
    with pytest.raises(InputError, match="pass --resume"):
        sweep_options(_parse("--results", str(path), "--no-resume"))
    with pytest.raises(InputError) as err:
        sweep_options(_parse("--results", str(path / "x")))
    assert err.value.parameter == "--results"


def test_demo_command_json_and_resume(tmp_path, run_cli):
    path = tmp_path / "demo.jsonl"
    argv = ["sweep", "demo", "--samples", "30", "--scheduler", "serial", "--results",
            str(path), "--json", "--no-progress"]
    status, out, err = run_cli(*argv)
    assert status == 0, err
    first = json.loads(out)
    assert first["n_cases"] == 30 and first["n_run"] == 30 and err == ""
    assert 0 < first["n_stable"] < 30
    # the case function is named by its module, not __main__: a library call resumes it too
    status, out, _ = run_cli(*argv)
    second = json.loads(out)
    assert status == 0 and second["n_run"] == 0 and second["n_resumed"] == 30
    assert second["n_stable"] == first["n_stable"]
    assert second["fingerprint"] == first["fingerprint"]
    status, out, _ = run_cli(*argv[:-2], "--no-progress")  # the text form: one line
    assert status == 0
    assert out.startswith(f"{first['n_stable']} of 30 closed loops stable (0 failed) on serial "
                          "in ") and out.endswith(" s\n") and out.count("\n") == 1


def test_demo_command_bad_input_exits_2_with_one_line(tmp_path, run_cli):
    status, out, err = run_cli("sweep", "demo", "--samples", "0", "--no-progress")
    assert status == 2
    assert out == "" and err.startswith("gncbench: error: --samples = 0")
    assert len(err.strip().splitlines()) == 1
    blocker = tmp_path / "f"
    blocker.write_text("x")
    status, _, err = run_cli("sweep", "demo", "--samples", "3", "--results",
                             str(blocker / "r.jsonl"))
    assert status == 2 and "--results" in err
