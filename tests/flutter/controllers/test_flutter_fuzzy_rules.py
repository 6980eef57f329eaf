"""Table 1 of the flutter note: its docstring examples, symmetry and parameter checks."""

from __future__ import annotations

import doctest

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from gncbench.errors import InputError
from gncbench.flutter.controllers.fuzzy import rules as fuzzy_rules
from gncbench.flutter.controllers.fuzzy.rules import Table1Parameters, table1_system


def test_docstring_examples():
    """The module has examples; tests/test_docs_examples.py runs them (once, every module)."""
    assert sum(len(t.examples) for t in doctest.DocTestFinder().find(fuzzy_rules)) > 0


@given(a=st.floats(-0.05, 0.05), b=st.floats(-0.6, 0.6))
@pytest.mark.slow
def test_table1_reflection_symmetry(a, b):
    """Table 1 is symmetric under x2 -> -x2 and x4 -> -x4, so is its output."""
    fis = table1_system()
    y = fis.evaluate({"x2hat": np.array([a, -a, a, -a]), "x4hat": np.array([b, b, -b, -b])})
    np.testing.assert_allclose(y["kfuzz"], y["kfuzz"][0], rtol=0, atol=1e-12)


def test_parameter_errors():
    with pytest.raises(InputError):
        Table1Parameters(x2_small=0.2, x2_large=0.1)
    with pytest.raises(InputError):
        Table1Parameters(k_centres=(0, 0.5, 0.4, 0.8, 1))
