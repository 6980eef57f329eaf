"""The test suite's own settings (pyproject.toml, tests/conftest.py): warnings are errors, the
doctests run once, and the tests of an expensive session fixture share one worker process."""

from __future__ import annotations

import re
import time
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
    # the linear claims' tests read the quick reproduction's linear study
    linear = [i for i in items if "quick_linear_study" in i.fixturenames]
    dask = [i for i in items if i.path.name == "test_sweep_dask.py"]
    records = [i for i in items if "robustness_runs" in i.fixturenames]
    # the three tests of a page share its computed spans (test_docs_number_coverage.py)
    coverage = [i for i in items if i.path.name == "test_docs_number_coverage.py"]
    # the docs test of the quick reproduction's command reads the session's run of it
    docs_quick = [i for i in items if "gncbench reproduce --quick" in i.nodeid]
    if len(items) > 1500 and not request.config.option.markexpr:  # the whole suite
        assert len(quick) >= 10 and len(linear) >= 5 and dask and docs_quick
    assert all(i in quick for i in docs_quick)
    assert {_group(i) for i in quick} <= {"quick-reproduction"}
    assert all(i in quick for i in linear)
    assert {_group(i) for i in dask} <= {"test_sweep_dask.py"}
    assert {_group(i) for i in records} <= {"robustness-records"}
    assert {_group(i) for i in coverage} <= {"docs-number-coverage"}
    others = [i for i in items if i not in quick and i not in dask and i not in records
              and i not in coverage]
    assert all(_group(i) is None for i in others)


def _fresh_state(monkeypatch, docs_commands, shared):
    """``docs_commands`` as a new process of a session sharing ``shared`` sees it."""
    monkeypatch.setenv(docs_commands.SHARED_ENV, str(shared))
    monkeypatch.setattr(docs_commands, "_RUNS", {})
    monkeypatch.setattr(docs_commands, "_PY_RUNS", {})
    monkeypatch.setattr(docs_commands, "_SCRATCH", [])


def test_a_command_runs_once_per_session_in_any_process(monkeypatch, tmp_path):
    """The session's processes share what a docs command printed: the second process (a
    fresh module state on the same shared folder) reads the first one's run, and two
    concurrent callers run it once (the other waits for the lock)."""
    import threading

    import docs_commands

    calls = []

    def invoke(argv):
        calls.append(tuple(argv))
        time.sleep(0.2)
        print("printed", len(calls))
        return 3

    _fresh_state(monkeypatch, docs_commands, tmp_path)
    monkeypatch.setattr(docs_commands, "_invoke", invoke)
    argv = ("gncbench", "made-up", "--x")
    threads = [threading.Thread(target=docs_commands.run, args=(argv,)) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    first = docs_commands.run(argv)
    assert calls == [argv]
    assert (first.status, first.stdout, first.folder) == (3, "printed 1\n",
                                                          tmp_path / "scratch")
    assert (tmp_path / "scratch" / "docs").resolve() == docs_commands.ROOT / "docs"

    _fresh_state(monkeypatch, docs_commands, tmp_path)  # another worker of the session
    again = docs_commands.run(argv)
    assert calls == [argv] and again == first
    assert docs_commands.run((*argv, "--y")).stdout == "printed 2\n"  # another command
    assert len(calls) == 2

    _fresh_state(monkeypatch, docs_commands, tmp_path / "other-session")
    (tmp_path / "other-session").mkdir()
    assert docs_commands.run(argv).stdout == "printed 3\n"  # another session runs it again


def _root_conftest(config: pytest.Config):
    """tests/conftest.py as pytest registered it (a plugin: other conftest.py files share its
    module name)."""
    path = TESTS / "conftest.py"
    return next(m for m in config.pluginmanager.get_plugins()
                if getattr(m, "__file__", None) and Path(m.__file__).resolve() == path)


def test_the_quick_loop_skips_only_modules_marked_slow_whole(tmp_path, pytestconfig):
    """``-m "not slow"`` leaves out a module only when its module-level ``pytestmark`` is
    ``pytest.mark.slow`` alone (read from the source); any other mark, a list of marks or a
    slow test function keeps the module collected."""
    whole = _root_conftest(pytestconfig).marked_slow_whole
    cases = {
        "import pytest\npytestmark = pytest.mark.slow  # why\n\ndef test_a():\n    pass\n": True,
        "import pytest\npytestmark = [pytest.mark.slow]\n": False,
        "import pytest\npytestmark = pytest.mark.xdist_group('x')\n": False,
        "import pytest\n\n@pytest.mark.slow\ndef test_a():\n    pytestmark = 1\n": False,
        "def test_a():\n    pass\n": False,
    }
    for i, (source, expected) in enumerate(cases.items()):
        path = tmp_path / f"test_case_{i}.py"
        path.write_text(source)
        assert whole(path) is expected, source
    slow = {str(p.relative_to(TESTS)) for p in TESTS.rglob("test_*.py") if whole(p)}
    assert {"sweep/test_sweep_dask.py", "tether/test_tether_sympy.py"} <= slow, slow
