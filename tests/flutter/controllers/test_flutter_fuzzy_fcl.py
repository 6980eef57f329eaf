"""Your own Kfuzz system in the fuzzy flutter controller: ``--fcl`` and ``fcl=``."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from gncbench.errors import InputError
from gncbench.flutter.controllers.fuzzy.rules import table1_system
from gncbench.flutter.controllers.fuzzy.tuning import (
    KFUZZ_INPUTS,
    TUNED,
    kfuzz_system,
    tuned_controller,
)
from gncbench.flutter.evaluation.registry import build_controller
from gncbench.fuzzy import to_fcl, write_fcl

ROOT = Path(__file__).resolve().parents[3]
EXAMPLE = ROOT / "src" / "gncbench" / "data" / "fuzzy_example.fcl"  # inputs e, de; output gain


@pytest.fixture(scope="module")
def shipped():
    return table1_system(TUNED.params)


def test_shipped_system_passes_and_keeps_input_order(shipped):
    fis = kfuzz_system(shipped)
    assert [v.name for v in fis.inputs] == list(KFUZZ_INPUTS)
    swapped = replace(shipped, inputs=shipped.inputs[::-1])
    fixed = kfuzz_system(swapped)
    assert [v.name for v in fixed.inputs] == list(KFUZZ_INPUTS)
    x = np.array([[0.01, -0.3], [-0.02, 0.7], [0.0, 0.0]])
    assert np.array_equal(fixed.compile().batch(x), shipped.compile().batch(x))


def _bad_cases(shipped):
    x2, x4 = shipped.inputs
    k = shipped.outputs[0]
    text = to_fcl(shipped)
    return {
        "its inputs are": read_fcl_text(text.replace("x4hat", "rate")),
        "its outputs are": read_fcl_text(text.replace("kfuzz", "gain")),
        "degrees instead of rad": replace(shipped, inputs=(replace(x2, lo=-6.4, hi=6.4), x4)),
        "does not contain 0": replace(shipped, inputs=(x2, replace(x4, lo=0.1))),
        "0 <= k_min < k_max": replace(shipped, outputs=(replace(k, lo=-0.5),)),
        "needs 'clip'": replace(shipped, out_of_range="error"),
    }


def read_fcl_text(text: str):
    from gncbench.fuzzy import parse_fcl

    return parse_fcl(text)


@pytest.mark.parametrize("why", ["its inputs are", "its outputs are", "degrees instead of rad",
                                 "does not contain 0", "0 <= k_min < k_max", "needs 'clip'"])
def test_systems_that_do_not_fit_eq9_are_refused(shipped, why):
    with pytest.raises(InputError, match=r"x2hat \(rad\) and x4hat \(rad/s\)") as info:
        kfuzz_system(_bad_cases(shipped)[why])
    assert why in str(info.value)
    assert info.value.parameter == "fcl"


def test_paths_and_bad_types(tmp_path, shipped):
    path = write_fcl(shipped, tmp_path / "k.fcl")
    assert kfuzz_system(path).rules == shipped.rules
    assert kfuzz_system(str(path)).rules == shipped.rules
    with pytest.raises(InputError, match="readable") as info:
        kfuzz_system(tmp_path / "missing.fcl")
    assert info.value.parameter == "fcl"
    with pytest.raises(InputError, match="its inputs are e, de"):
        kfuzz_system(EXAMPLE)
    with pytest.raises(InputError, match="FuzzySystem or the path"):
        kfuzz_system(3.0)  # type: ignore[arg-type]


def test_api_fcl_gives_the_shipped_controller(tmp_path, shipped):
    path = write_fcl(shipped, tmp_path / "k.fcl")
    ref, own = tuned_controller(), tuned_controller(fcl=path)
    assert own.k_range == ref.k_range and own.gains == ref.gains
    rng = np.random.default_rng(0)
    x2, x4 = rng.uniform(-0.05, 0.05, 50), rng.uniform(-2.0, 2.0, 50)
    assert np.array_equal(own.kfuzz(x2, x4), ref.kfuzz(x2, x4))
    law = build_controller("fuzzy", fcl=shipped)
    assert law.diagnostics["k_range"] == ref.k_range
    with pytest.raises(InputError, match="only with controller 'fuzzy'"):
        build_controller("lqg", fcl=path)


@pytest.mark.parametrize("argv, match", [
    (["--controller", "fuzzy", "--fcl", str(EXAMPLE)], "--fcl = .*its inputs are e, de"),
    (["--controller", "fuzzy", "--fcl", "/nonexistent/k.fcl"], "--fcl = .*readable"),
    (["--controller", "lqg", "--fcl", str(EXAMPLE)], "--fcl = .*only with controller 'fuzzy'"),
])
def test_cli_bad_fcl_is_one_line_and_exit_2(run_cli, argv, match):
    status, out, err = run_cli("flutter", "evaluate", *argv)
    assert status == 2 and out == ""
    assert len(err.strip().splitlines()) == 1
    assert err.startswith("gncbench: error: ")
    import re

    assert re.search(match, err)


def test_cli_fcl_syntax_error_is_one_line(run_cli, tmp_path):
    bad = tmp_path / "bad.fcl"
    bad.write_text("FUNCTION_BLOCK x\nVAR_INPUT x2hat REAL; END_VAR\n")
    status, out, err = run_cli("flutter", "evaluate", "--controller", "fuzzy", "--fcl", str(bad))
    assert status == 2 and out == "" and len(err.strip().splitlines()) == 1
    assert "bad.fcl:2:" in err


def test_placeholder_example_is_current():
    text = (ROOT / "docs" / "examples" / "kfuzz_placeholder.fcl").read_text()
    assert text.split("*)\n", 1)[1] == to_fcl(table1_system())
    kfuzz_system(ROOT / "docs" / "examples" / "kfuzz_placeholder.fcl")


@pytest.mark.slow
def test_cli_round_trip_of_the_shipped_system(tmp_path, shipped, fuzzy_evaluate_json,
                                              documented_run):
    """The shipped system written to FCL and read back by ``--fcl`` is the shipped controller:
    the same gains and Kfuzz range, and the same packed Mamdani arrays that the compiled
    simulation reads (so the sweep is the same, bit for bit: a second 24-point sweep would
    only repeat the first). The CLI path of ``--fcl`` runs in docs/flutter_fuzzy.md's line."""
    path = write_fcl(shipped, tmp_path / "kfuzz.fcl")
    status, out, _ = fuzzy_evaluate_json  # the same command without --fcl (tests/conftest.py)
    assert status == 0
    ref, own = tuned_controller(), tuned_controller(fcl=path)
    assert own.gains == ref.gains and own.k_range == ref.k_range
    assert np.array_equal(own.kfuzz.idata, ref.kfuzz.idata)
    assert np.array_equal(own.kfuzz.fdata, ref.kfuzz.fdata, equal_nan=True)  # NaN: no DEFAULT
    doc = json.loads(out)
    assert doc["diagnostics"]["k_range"] == list(ref.k_range)  # the CLI's controller
    assert any(p["stable"] for p in doc["points"])  # a meaningful comparison
    # the text output names the system's file (docs/flutter_fuzzy.md's --fcl line, run once)
    fcl = "docs/examples/kfuzz_placeholder.fcl"
    res = documented_run(("gncbench", "flutter", "evaluate", "--controller", "fuzzy", "--fcl", fcl))
    assert res.status == 0 and not res.warnings, res.stderr
    assert f"Kfuzz system {fcl}" in res.stdout.splitlines()[0]
