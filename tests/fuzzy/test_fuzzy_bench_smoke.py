"""The benchmark script runs, and its reference libraries agree with the engine (no timing)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_fuzzy.py"


@pytest.mark.slow
def test_bench_fuzzy_quick(subprocess_env):
    import simpful  # noqa: F401  (in the test extra: a missing one fails)
    import skfuzzy  # noqa: F401
    res = subprocess.run([sys.executable, str(BENCH), "--quick", "--json"], env=subprocess_env,
                         capture_output=True, text=True, timeout=600, check=True)
    doc = json.loads(res.stdout)
    # scikit-fuzzy (1001-point universe, exact linear interpolation between samples): O(h^2)
    assert doc["skfuzzy_max_abs_diff_vs_ours_max"] < 1e-5
    # simpful's Riemann sum over 1000 subdivisions of a range-1 universe: O(h), h = 1e-3
    assert doc["simpful_abs_diff_vs_ours"] < 2e-3
    assert doc["compiled_batch_evals_per_s_wall"] > 0
    assert doc["compiled_batch_1thread_evals_per_s"] > 0
