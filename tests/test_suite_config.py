"""The test suite's own settings (pyproject.toml, tests/conftest.py): warnings are errors, the
doctests run once, and the tests of an expensive session fixture share one worker process."""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parent


def test_a_warning_fails_the_test_that_raised_it():
    with pytest.raises(UserWarning, match="any warning"):
        warnings.warn("any warning is an error in the tests", UserWarning, stacklevel=1)
    with pytest.raises(RuntimeWarning):
        warnings.warn("a library's warning too", RuntimeWarning, stacklevel=1)


def test_doctests_run_in_one_place_only():
    """``doctest.testmod`` runs every module's examples in tests/test_docs_examples.py; other
    tests check that examples exist without running them again."""
    runners = sorted(str(p.relative_to(TESTS)) for p in TESTS.rglob("*.py")
                     if p != Path(__file__) and re.search(r"doctest\.testmod\(", p.read_text()))
    assert runners == ["test_docs_examples.py"], runners


def _group(item: pytest.Item) -> str | None:
    mark = item.get_closest_marker("xdist_group")
    if mark is None:
        return None
    return mark.args[0] if mark.args else mark.kwargs.get("name")


def test_tests_of_one_session_fixture_are_in_one_group(request):
    items = request.session.items
    quick = [i for i in items if "_quick_run" in i.fixturenames]
    fuzzy = [i for i in items if "fuzzy_evaluate_json" in i.fixturenames]
    dask = [i for i in items if i.path.name == "test_sweep_dask.py"]
    if len(items) > 1500 and not request.config.option.markexpr:  # the whole suite
        assert len(quick) >= 10 and len(fuzzy) >= 3 and dask
    assert {_group(i) for i in quick} <= {"quick-reproduction"}
    assert {_group(i) for i in fuzzy} <= {"fuzzy-evaluate"}
    assert {_group(i) for i in dask} <= {"test_sweep_dask.py"}
    others = [i for i in items if i not in quick and i not in fuzzy and i not in dask]
    assert all(_group(i) is None for i in others)
