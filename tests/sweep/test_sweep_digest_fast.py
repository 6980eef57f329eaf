"""The cases digest is the same by the fast path for integer cases (issue 16, item 15:
``--samples 10000000`` must start its progress soon; a ``range`` of cases is never listed)."""

from __future__ import annotations

import hashlib
import json
import time

import pytest

from gncbench._io import to_jsonable
from gncbench.sweep.store import cases_digest


def _reference(cases):
    h = hashlib.sha256()
    for c in cases:
        h.update(json.dumps(to_jsonable(c), sort_keys=True, allow_nan=False,
                            separators=(",", ":")).encode("utf-8"))
        h.update(b"\n")
    return h.hexdigest()


@pytest.mark.slow
def test_digest_unchanged_for_ints_and_mixed_cases():
    for cases in (list(range(70_000)), [0], [-5, 3, 10**30], [1, 2.5, {"b": 1, "a": [1, 2]},
                                                               "x", True, None, 7]):
        assert cases_digest(cases) == _reference(cases), cases[:5]


@pytest.mark.slow
def test_digest_of_a_million_int_cases_is_fast():
    t0 = time.process_time()
    cases_digest(range(1_000_000))
    assert time.process_time() - t0 < 2.0  # CPU time (load-independent); ~0.3 s idle


@pytest.mark.slow
def test_digest_of_a_range_equals_that_of_its_list():
    """``range(N)`` (the cases of a Monte Carlo, never made a list) takes a NumPy path: its
    digest is that of the same integers as a list, across digit counts and block edges."""
    for r in (range(1), range(9), range(10), range(11), range(9999, 10001), range(10000, 10001),
              range(5, 70_000), range(99_990, 100_011), range(65_530, 196_151),
              range(10**17 - 3, 10**17 + 3), range(10**19 - 2, 10**19 + 20_002),
              range(0, 20, 3), range(-5, 5)):
        assert cases_digest(r) == _reference(list(r)) == cases_digest(list(r)), r


@pytest.mark.slow
def test_digest_of_ten_million_cases_is_fast():
    t0 = time.process_time()
    cases_digest(range(10_000_000))
    assert time.process_time() - t0 < 3.0  # CPU time (load-independent); ~0.3 s idle
