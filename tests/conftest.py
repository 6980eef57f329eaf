"""Shared fixtures and settings for the test suite."""

from __future__ import annotations

import contextlib
import dataclasses
import importlib
import io
import os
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


@pytest.fixture(scope="session")
def _quick_run(tmp_path_factory) -> tuple[Path, dict[str, BuiltSection]]:
    """One ``gncbench reproduce --quick`` run (in-process, ~100 s of CPU) for the session,
    recording what each section builder returned."""
    from gncbench.cli import main
    from gncbench.report.build import SECTION_BUILDERS

    built: dict[str, BuiltSection] = {}
    out = tmp_path_factory.mktemp("reproduce-quick") / "out"
    with pytest.MonkeyPatch.context() as mp:
        for name in SECTION_BUILDERS:
            module = importlib.import_module(name)

            def record(ctx, _build=module.build):
                t0, c0 = time.perf_counter(), time.process_time()
                sec = _build(ctx)
                built[sec.key] = BuiltSection(sec, time.perf_counter() - t0,
                                              time.process_time() - c0)
                return sec

            mp.setattr(module, "build", record)
        status = main(["reproduce", "--quick", "--no-progress", "--out", str(out)])
    assert status == 0
    assert len(built) == len(SECTION_BUILDERS)
    return out, built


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


# Session fixtures that take long to build: the tests using one run in the same worker
# process, so that under pytest-xdist it is built once (``--dist loadgroup``, pyproject.toml).
_GROUPED_FIXTURES = {"_quick_run": "quick-reproduction", "fuzzy_evaluate_json": "fuzzy-evaluate"}
# Modules whose tests share processes or ports (a Dask cluster per module): one worker each.
_GROUPED_MODULES = ("test_sweep_dask.py",)


def pytest_collection_modifyitems(config, items):
    """Put the tests of one expensive session fixture, or of one cluster module, in one
    xdist group (a no-op without pytest-xdist's ``--dist loadgroup``)."""
    for item in items:
        names = [g for f, g in _GROUPED_FIXTURES.items() if f in item.fixturenames]
        if item.path.name in _GROUPED_MODULES:
            names.append(item.path.name)
        if names:
            item.add_marker(pytest.mark.xdist_group(names[0]))


def _run_main(*argv: str) -> tuple[int, str, str]:
    """Run ``gncbench`` in-process outside a test (session fixtures); (status, out, err)."""
    from gncbench.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status = main(list(argv))
        except SystemExit as exc:
            status = int(exc.code or 0)
    return status, out.getvalue(), err.getvalue()


@pytest.fixture(scope="session")
def fuzzy_evaluate_json() -> tuple[int, str, str]:
    """``gncbench flutter evaluate --controller fuzzy --json`` (the 24-point sweep and the
    design checks of the shipped max-q design), run once in-process: (status, out, err)."""
    return _run_main("flutter", "evaluate", "--controller", "fuzzy", "--json")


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
