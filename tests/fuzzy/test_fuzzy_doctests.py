"""The modules of gncbench.fuzzy have docstring examples (run by tests/test_docs_examples.py)."""

from __future__ import annotations

import doctest
import importlib

import pytest

MODULES = ["membership", "model", "system", "fcl", "fis"]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    """Each module has examples; tests/test_docs_examples.py runs them (once, every module)."""
    mod = importlib.import_module(f"gncbench.fuzzy.{name}")
    examples = sum(len(t.examples) for t in doctest.DocTestFinder().find(mod))
    assert examples > 0


def test_public_api_documented():
    import gncbench.fuzzy as fz

    for name in fz.__all__:
        obj = getattr(fz, name)
        if callable(obj) and not isinstance(obj, type(fz)):
            assert (getattr(obj, "__doc__", None) or "").strip(), name
