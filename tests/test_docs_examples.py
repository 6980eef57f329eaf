"""Every example in the README, the user guide and the docstrings runs.

Python code blocks (```python) in README.md and docs/*.md are executed in order, one namespace
per file, in a temporary working folder; shell blocks that call ``gncbench`` are run through
the in-process CLI, in a scratch folder holding ``docs/examples/*`` (flat and under its
path) and a link to ``src/``, and
must exit 0 (or the status written after ``# exit`` on the line).
Docstring examples of every module are run as doctests.
"""

from __future__ import annotations

import doctest
import importlib
import pkgutil
import re
import shlex
from pathlib import Path

import pytest

import gncbench

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
_BLOCK = re.compile(r"```(python|bash|console)\n(.*?)```", re.S)


def _blocks(path: Path, lang: str) -> list[str]:
    return [m.group(2) for m in _BLOCK.finditer(path.read_text()) if m.group(1) == lang]


@pytest.mark.slow
@pytest.mark.parametrize("path", DOCS, ids=lambda p: p.name)
def test_markdown_python_examples_run(path, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    ns: dict[str, object] = {"__name__": "__docs__"}
    for code in _blocks(path, "python"):
        exec(compile(code, f"{path.name}:example", "exec"), ns)


def _cli_lines(path: Path) -> list[tuple[list[str], int]]:
    out = []
    for block in _blocks(path, "bash"):
        for raw in block.splitlines():
            line = raw.strip()
            if not line.startswith("gncbench ") or "reproduce" in line:
                continue  # installs and the full reproduction are exercised elsewhere
            status = 0
            m = re.search(r"#\s*exit\s+(\d+)", line)
            if m:
                status = int(m.group(1))
            line = line.split("#", 1)[0]
            out.append((shlex.split(line)[1:], status))
    return out


_CLI = [(p, argv, st) for p in DOCS for argv, st in _cli_lines(p)]


@pytest.mark.slow
@pytest.mark.parametrize(("path", "argv", "status"), _CLI,
                         ids=[f"{p.name}:{' '.join(a)[:40]}" for p, a, _ in _CLI])
def test_markdown_cli_examples_run(path, argv, status, run_cli, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    # The examples run in a scratch folder that holds docs/examples/* (also under their own
    # path, as from the repository root, where the README's commands run) and a link to src/.
    for f in (ROOT / "docs" / "examples").glob("*"):
        (tmp_path / f.name).write_bytes(f.read_bytes())
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "examples").symlink_to(ROOT / "docs" / "examples")
    (tmp_path / "src").symlink_to(ROOT / "src")
    got, _, err = run_cli(*argv)
    assert got == status, err


def _modules() -> list[str]:
    return [m.name for m in pkgutil.walk_packages(gncbench.__path__, "gncbench.")
            if not m.name.endswith("__main__")]


@pytest.mark.parametrize("name", _modules())
def test_docstring_examples(name):
    mod = importlib.import_module(name)
    failures, _ = doctest.testmod(mod, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert failures == 0
