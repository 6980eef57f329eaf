"""``gncbench._io.to_jsonable`` on NumPy arrays: a real array of finite values is converted in
one ``tolist()`` (the robustness study's digest converts a few hundred thousand matrix
entries), with the same result as the element-by-element conversion."""

from __future__ import annotations

import math

import numpy as np
import pytest

import gncbench._io as io


def _reference(obj):
    """The element-by-element conversion: finite floats as float, non-finite None, numpy
    scalars as Python scalars, complex as {"re", "im"}."""
    if isinstance(obj, np.ndarray):
        return _reference(obj.tolist())
    if isinstance(obj, list):
        return [_reference(v) for v in obj]
    if isinstance(obj, bool | np.bool_):
        return bool(obj)
    if isinstance(obj, int | np.integer):
        return int(obj)
    if isinstance(obj, float | np.floating):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, complex):
        return {"re": _reference(obj.real), "im": _reference(obj.imag)}
    raise TypeError(obj)


ARRAYS = [
    np.arange(12.0).reshape(3, 4) - 5.5,
    np.array([[-0.0, 1e-300], [1e300, 5e-324]]),
    np.array([1.0, np.nan, np.inf, -np.inf]),
    np.array([1.5, 2.5], dtype=np.float32),
    np.array([[1, -2], [3, 4]], dtype=np.int16),
    np.array([2**63], dtype=np.uint64),
    np.array([True, False]),
    np.array([1 + 2j, np.nan + 0j]),
    np.array(3.25),
    np.zeros((2, 0, 3)),
]


@pytest.mark.parametrize("arr", ARRAYS, ids=lambda a: f"{a.dtype}{a.shape}")
def test_arrays_convert_as_element_by_element(arr):
    got = io.to_jsonable({"a": arr, "b": [arr]})
    ref = _reference(arr)
    assert got == {"a": ref, "b": [ref]}
    assert repr(got["a"]) == repr(ref)  # the same types (-0.0, ints, bools), not just equal


def test_a_finite_real_array_is_converted_in_one_call(monkeypatch):
    calls = []
    orig = io.to_jsonable

    def counting(obj):
        calls.append(type(obj))
        return orig(obj)

    monkeypatch.setattr(io, "to_jsonable", counting)
    assert io.to_jsonable(np.ones((50, 50))) == [[1.0] * 50] * 50
    assert len(calls) == 1  # no call per element
    calls.clear()
    assert io.to_jsonable(np.array([1.0, np.nan])) == [1.0, None]
    assert len(calls) > 1  # a non-finite value: element by element
