"""The shape of the package: imports run downward, no cycles, no private name shared.

The layer, controller, private-module and cycle contracts are import-linter's, declared in
``pyproject.toml`` (``[tool.importlinter]``); the private-name rule, which import-linter does not
have, is an AST walk over the sources.
"""

from __future__ import annotations

import ast
import contextlib
import io
from pathlib import Path

import pytest
from importlinter import cli as importlinter_cli

import gncbench

SRC = Path(gncbench.__file__).resolve().parent
PYPROJECT = SRC.parents[1] / "pyproject.toml"


def _module_name(path: Path, src: Path) -> str:
    parts = path.relative_to(src.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _resolve(importer: str, is_package: bool, node: ast.ImportFrom) -> str:
    if node.level == 0:
        return node.module or ""
    base = importer.split(".")
    base = base if is_package else base[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join([*base, node.module] if node.module else base)


def _is_module(name: str, src: Path) -> bool:
    rel = Path(*name.split("."))
    return (src.parent / rel).with_suffix(".py").exists() or (src.parent / rel).is_dir()


def private_name_imports(src: Path = SRC) -> list[str]:
    """``from X import _name`` across modules of the package (a module, not a name, is fine:
    the private-module contract decides those)."""
    found = []
    for path in sorted(src.rglob("*.py")):
        importer = _module_name(path, src)
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if not isinstance(node, ast.ImportFrom):
                continue
            source = _resolve(importer, path.name == "__init__.py", node)
            if not source.startswith("gncbench"):
                continue
            for alias in node.names:
                name = alias.name
                if (name.startswith("_") and not name.startswith("__")
                        and not _is_module(f"{source}.{name}", src)):
                    found.append(f"{importer}:{node.lineno} imports {source}.{name}")
    return found


@pytest.mark.slow
def test_no_private_name_is_imported_across_modules():
    assert private_name_imports() == []


def test_the_private_name_check_can_fail(tmp_path):
    pkg = tmp_path / "gncbench"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("_hidden = 1\n")
    (pkg / "b.py").write_text("from .a import _hidden\nfrom . import a\n")
    assert private_name_imports(pkg) == ["gncbench.b:1 imports gncbench.a._hidden"]


def test_import_contracts_are_kept():
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        status = importlinter_cli.lint_imports(config_filename=str(PYPROJECT), no_cache=True,
                                               no_logo=True)
    report = out.getvalue()
    assert status == 0, report
    assert "0 broken" in report, report
