"""Shared fixtures and settings for the test suite."""

from __future__ import annotations

import ast
import dataclasses
import importlib
import os
import shutil
import tempfile
import time
from pathlib import Path
from typing import Any

import matplotlib
import pytest
from hypothesis import settings

matplotlib.use("Agg")
os.environ.setdefault("MPLBACKEND", "Agg")

settings.register_profile("ci", max_examples=60, deadline=None)
settings.register_profile("dev", max_examples=30, deadline=None)
settings.load_profile("ci" if os.environ.get("CI") else "dev")


@pytest.fixture
def run_cli(capsys):
    """Run ``gncbench`` in-process; return (status, stdout, stderr)."""
    from gncbench.cli import main

    def _run(*argv: str) -> tuple[int, str, str]:
        try:
            status = main(list(argv))
        except SystemExit as exc:  # argparse usage errors
            status = int(exc.code or 0)
        out, err = capsys.readouterr()
        return status, out, err

    return _run


@dataclasses.dataclass(frozen=True)
class BuiltSection:
    """A report section as its builder returned it in the session's quick reproduction."""

    section: Any  # gncbench.report.build.Section
    seconds: float  # wall time of the builder
    cpu_seconds: float  # CPU time of the process during the builder (load-independent)


QUICK_REPRODUCE = ("gncbench", "reproduce", "--quick", "--no-progress", "--out", "reproduce-out")
"""docs/index.md's ``gncbench reproduce --out reproduce-out`` as the tests run it (its quick
variant, ``docs_commands.quick``): the session's one quick reproduction."""


@pytest.fixture(scope="session")
def _quick_run() -> tuple[Path, dict[str, BuiltSection], Any]:
    """One ``gncbench reproduce --quick`` run (in-process, ~100 s of CPU) for the session,
    recording what each section builder returned, and the fuzzy study its ``flutter_fuzzy``
    section ran. It is the run of the documented command (:data:`QUICK_REPRODUCE`,
    ``docs_commands.run``): the docs test of that line reads it."""
    import docs_commands
    from gncbench.report import flutter_fuzzy_section, flutter_linear_section
    from gncbench.report.build import SECTION_BUILDERS

    built: dict[str, BuiltSection] = {}
    studies: list[Any] = []
    linear: list[Any] = []
    with pytest.MonkeyPatch.context() as mp:
        def study(*args, _run=flutter_fuzzy_section.run_fuzzy_study, **kwargs):
            studies.append(_run(*args, **kwargs))
            return studies[-1]

        def linear_study(*args, _run=flutter_linear_section.run_linear_study, **kwargs):
            linear.append(_run(*args, **kwargs))
            return linear[-1]

        mp.setattr(flutter_fuzzy_section, "run_fuzzy_study", study)
        mp.setattr(flutter_linear_section, "run_linear_study", linear_study)
        for name in SECTION_BUILDERS:
            module = importlib.import_module(name)

            def record(ctx, _build=module.build):
                t0, c0 = time.perf_counter(), time.process_time()
                sec = _build(ctx)
                built[sec.key] = BuiltSection(sec, time.perf_counter() - t0,
                                              time.process_time() - c0)
                return sec

            mp.setattr(module, "build", record)
        res = docs_commands.run(QUICK_REPRODUCE)
    assert res.status == 0, res.stderr[-4000:]
    assert not res.warnings, res.warnings
    # the builders ran here (not a result read from another process: see the xdist group)
    assert len(built) == len(SECTION_BUILDERS), sorted(built)
    assert len(studies) == 1 and len(linear) == 1
    return res.folder / QUICK_REPRODUCE[-1], built, studies[0], linear[0]


@pytest.fixture(scope="session")
def quick_report(_quick_run) -> Path:
    """The folder of the session's ``gncbench reproduce --quick`` (``report.html``,
    ``results.json``, ``assumptions.md``, ``figures/``). Tests must not modify it."""
    return _quick_run[0]


@pytest.fixture(scope="session")
def quick_sections(_quick_run) -> dict[str, BuiltSection]:
    """The sections of the session's quick reproduction by key (``flutter_plant``, ...):
    their claims, assumptions and figures, as each builder returned them."""
    return _quick_run[1]


@pytest.fixture(scope="session")
def quick_linear_study(_quick_run):
    """The ``gncbench.flutter.studies.linear.LinearStudy`` of the session's quick reproduction
    (its ``flutter_linear`` section: the five linear laws designed and evaluated at the 24
    points, with the closed-loop boundaries at the quick scan steps). Tests must not modify
    it."""
    return _quick_run[3]


@pytest.fixture(scope="session")
def quick_fuzzy_study(_quick_run):
    """The ``gncbench.flutter.studies.fuzzy.FuzzyStudy`` of the session's quick reproduction
    (both shipped designs at the 24 points, the default RK4 step: the full study, which
    ``--quick`` does not reduce). Tests must not modify it."""
    return _quick_run[2]


# Session fixtures that take long to build and return objects of the process: the tests using
# one run in the same worker process, so that under pytest-xdist it is built once
# (``--dist loadgroup``, pyproject.toml). What only prints (the docs' commands,
# ``fuzzy_evaluate_json``) is shared between the workers by ``docs_commands.run`` instead.
# (``robustness_runs``: test_docs_robustness_records.py's, the three robustness studies, ~4 s.)
_GROUPED_FIXTURES = {"_quick_run": "quick-reproduction", "robustness_runs": "robustness-records"}
# Modules whose tests share processes or ports (a Dask cluster per module): one worker each.
_GROUPED_MODULES = ("test_sweep_dask.py",)

_SHARED = pytest.StashKey[str]()


def pytest_configure(config):
    """In the controlling process: one folder for the session's processes (inherited by the
    xdist workers through the environment), where ``docs_commands`` keeps what each command
    printed, so that each runs once per session."""
    import docs_commands

    if not hasattr(config, "workerinput"):  # not an xdist worker
        folder = tempfile.mkdtemp(prefix="gncbench-tests-")
        config.stash[_SHARED] = folder
        os.environ[docs_commands.SHARED_ENV] = folder


def pytest_unconfigure(config):
    import docs_commands

    folder = config.stash.get(_SHARED, None)
    if folder is not None:
        if os.environ.get(docs_commands.SHARED_ENV) == folder:
            del os.environ[docs_commands.SHARED_ENV]
        shutil.rmtree(folder, ignore_errors=True)


def marked_slow_whole(path: Path) -> bool:
    """The test module at ``path`` marks all its tests slow: a module-level
    ``pytestmark = pytest.mark.slow`` (read from its source, without importing it)."""
    source = path.read_bytes()
    if b"pytestmark" not in source:  # most modules: no parse (0.6 s for all of them)
        return False
    tree = ast.parse(source, str(path))
    for node in tree.body:
        if (isinstance(node, ast.Assign)
                and any(isinstance(t, ast.Name) and t.id == "pytestmark" for t in node.targets)):
            return ast.unparse(node.value) == "pytest.mark.slow"
    return False


def pytest_ignore_collect(collection_path: Path, config) -> bool | None:
    """With ``-m "not slow"`` (the quick loop), a module whose tests are all marked slow is
    not imported: none of its tests would run (each worker would otherwise import it, and
    sympy with tests/tether/test_tether_sympy.py, for nothing)."""
    if (config.option.markexpr.strip() == "not slow" and collection_path.suffix == ".py"
            and collection_path.name.startswith("test_")
            and marked_slow_whole(collection_path)):
        return True
    return None


def _runs_command(item: pytest.Item, argv: tuple[str, ...]) -> bool:
    """The test is parametrised with that command line (a ``docs_commands.Command``)."""
    callspec = getattr(item, "callspec", None)
    return callspec is not None and any(
        tuple(getattr(v, "argv", ())) == argv for v in callspec.params.values())


def pytest_collection_modifyitems(config, items):
    """Put the tests of one expensive session fixture, or of one cluster module, in one
    xdist group (a no-op without pytest-xdist's ``--dist loadgroup``). The docs test of
    :data:`QUICK_REPRODUCE` uses the session's quick reproduction (one run for both)."""
    for item in items:
        if _runs_command(item, QUICK_REPRODUCE) and "_quick_run" not in item.fixturenames:
            # a list of its own (the parametrised items of a function share theirs)
            item.fixturenames = ["_quick_run", *item.fixturenames]
        names = [g for f, g in _GROUPED_FIXTURES.items() if f in item.fixturenames]
        if item.path.name in _GROUPED_MODULES:
            names.append(item.path.name)
        if names:
            item.add_marker(pytest.mark.xdist_group(names[0]))


@pytest.fixture(scope="session")
def documented_run():
    """``docs_commands.run``: a command line of the README or docs (``("gncbench", ...)``),
    run once per session in-process and shared by every test and worker that asks for it."""
    import docs_commands

    return docs_commands.run


@pytest.fixture(scope="session")
def fuzzy_evaluate_json() -> tuple[int, str, str]:
    """``gncbench flutter evaluate --controller fuzzy --json --export-mat fuzzy.mat
    --frozen-kfuzz 0.5`` (the 24-point sweep and the design checks of the shipped max-q
    design, and its export), run once per session in-process (the run of the README's and
    docs/flutter_fuzzy.md's line, ``docs_commands.run``; the files it wrote are in
    ``docs_commands.scratch()``): (status, out, err)."""
    import docs_commands

    res = docs_commands.run(FUZZY_EVALUATE_JSON)
    assert not res.warnings, res.warnings
    return res.status, res.stdout, res.stderr


FUZZY_EVALUATE_JSON = ("gncbench", "flutter", "evaluate", "--controller", "fuzzy", "--json",
                       "--export-mat", "fuzzy.mat", "--frozen-kfuzz", "0.5")
"""The documented line of :func:`fuzzy_evaluate_json` (README.md, docs/flutter_fuzzy.md)."""


@pytest.fixture(scope="session")
def subprocess_env() -> dict[str, str]:
    """Environment for child processes that import the gncbench under test (source tree)."""
    from pathlib import Path

    import gncbench

    src = str(Path(gncbench.__file__).resolve().parents[1])
    env = dict(os.environ)
    env["PYTHONPATH"] = src + os.pathsep + env.get("PYTHONPATH", "")
    env["MPLBACKEND"] = "Agg"
    return env
