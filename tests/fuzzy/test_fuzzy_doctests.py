"""The docstring examples of gncbench.fuzzy run and give the numbers they show."""

from __future__ import annotations

import doctest
import importlib

import pytest

MODULES = ["membership", "model", "system", "fcl", "fis"]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    mod = importlib.import_module(f"gncbench.fuzzy.{name}")
    result = doctest.testmod(mod, optionflags=doctest.ELLIPSIS)
    assert result.failed == 0
    assert result.attempted > 0


def test_public_api_documented():
    import gncbench.fuzzy as fz

    for name in fz.__all__:
        obj = getattr(fz, name)
        if callable(obj) and not isinstance(obj, type(fz)):
            assert (getattr(obj, "__doc__", None) or "").strip(), name
