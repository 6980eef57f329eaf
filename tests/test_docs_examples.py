"""Every example in the README, the user guide and the docstrings runs.

Python code blocks (```python) in README.md and docs/*.md are executed in order, one namespace
per file, in a temporary working folder; every command line of any code block that calls
``gncbench`` (or ``python -m gncbench...``) runs in its own process, as from the repository
root (a scratch folder with links to ``docs/`` and ``src/``), and must exit 0 (or the status
written after ``# exit`` on the line) and print no warning; the few that take minutes run as
a quick variant, and the ones that need a Dask cluster are listed with their reason.
Docstring examples of every module are run as doctests.
"""

from __future__ import annotations

import doctest
import importlib
import json
import pkgutil
import re
import shlex
import shutil
import subprocess
import sys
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


# Every command line of the docs' code blocks (any language) that calls gncbench: a line
# starting with ``gncbench `` or ``python -m gncbench``; usage synopses (``[--order N]``,
# ``a|b``) and printed output (``gncbench: error: ...``) are not commands.
_ANY_BLOCK = re.compile(r"```[\w-]*\n(.*?)```", re.S)
_COMMAND = re.compile(r"^(?:\$ )?((?:gncbench |python -m gncbench)[^\n]*)$")

# The commands not run as written, each with its reason: a quick variant runs in their place
# (the same code on a reduced setting), or nothing where the command needs what a test machine
# does not have. Everything else runs exactly as printed.
_QUICK = {
    "--samples 1000": "--samples 4",    # 1000 robustness samples take 40-200 s on 2 cores
    "--samples 2000": "--samples 20",   # the sweep demo's 2000 samples (same code, fewer)
    "--samples 20000": "--samples 4",
}
_NOT_RUN = {
    "tcp://10.0.0.5:8786": "the docs' example cluster address, which no test machine has",
}


def _quick(line: str) -> str:
    for long, short in _QUICK.items():
        line = line.replace(long, short)
    if "tune-fuzzy --frontier" in line and "--popsize" not in line:
        # the frontier takes half an hour: the same searches on the smallest budget (a
        # single design runs as written; the slow design tests rerun the shipped budgets)
        line = line.replace("--seeds 1,2", "--seeds 1")
        cmd, sep, comment = line.partition("#")
        line = cmd.rstrip() + " --popsize 2 --maxiter 1 --nm-maxiter 0" + (
            "   " + sep + comment if sep else "")
    if line.startswith("gncbench reproduce") and "--quick" not in line:
        # the full reproduction takes minutes; --quick builds the same report on a reduced
        # setting (the full run is timed by the README's benchmark row)
        line = line.replace("gncbench reproduce", "gncbench reproduce --quick --no-progress")
    return line


def _cli_lines(path: Path) -> list[tuple[list[str], int, str | None]]:
    """(argv, expected exit status, file for standard output) of each command of ``path``."""
    out = []
    for block in _ANY_BLOCK.findall(path.read_text()):
        for raw in block.splitlines():
            m = _COMMAND.match(raw.strip())
            if not m or "|" in m.group(1) or " [" in m.group(1):
                continue
            line = m.group(1)
            if any(key in line for key in _NOT_RUN):
                continue
            st = re.search(r"#\s*exit\s+(\d+)", line)
            argv = shlex.split(_quick(line.split("#", 1)[0]))
            stdout_file = None
            if ">" in argv:
                k = argv.index(">")
                argv, stdout_file = argv[:k], argv[k + 1]
            if argv[0] == "python":
                argv = argv[2:]  # python -m MODULE ... -> MODULE ...
                argv = [argv[0], *argv[1:]]
            else:
                argv = ["gncbench", *argv[1:]]
            out.append((argv, int(st.group(1)) if st else 0, stdout_file))
    return out


_CLI = [(p, argv, st, f) for p in DOCS for argv, st, f in _cli_lines(p)]


def test_docs_commands_are_collected():
    """The extraction finds the commands of every kind (and would find a broken one)."""
    cmds = [" ".join(a) for _, a, _, _ in _CLI]
    for expected in ("gncbench fuzzy eval src/gncbench/data/fuzzy_example.fcl --csv "
                     "docs/examples/inputs.csv --json",
                     "gncbench flutter evaluate --controller fuzzy --fcl "
                     "docs/examples/kfuzz_placeholder.fcl",
                     "gncbench reproduce --quick --no-progress --out reproduce-out",
                     "gncbench flutter calibration",
                     "gncbench flutter evaluate --controller lqg --export-mat lqg.mat"):
        assert expected in cmds, expected
    assert not any("[--" in c or "|" in c or "10.0.0.5" in c for c in cmds)


@pytest.mark.slow
@pytest.mark.parametrize(("path", "argv", "status", "stdout_file"), _CLI,
                         ids=[f"{p.name}:{' '.join(a)[:48]}" for p, a, _, _ in _CLI])
def test_markdown_cli_examples_run(path, argv, status, stdout_file, tmp_path, subprocess_env):
    """Each docs command, as a user runs it from the repository root (a scratch folder with
    the repository's docs/ and src/), in its own process: it exits with the status the docs
    give and prints no warning of any library (issue: what a new user meets)."""
    (tmp_path / "docs").symlink_to(ROOT / "docs")
    # a copy of the package data the commands name (some write there, e.g. tune-fuzzy --out):
    # the repository's own files are never touched by a test
    shutil.copytree(ROOT / "src" / "gncbench" / "data", tmp_path / "src" / "gncbench" / "data")
    module = "gncbench" if argv[0] == "gncbench" else argv[0]
    run = subprocess.run([sys.executable, "-m", module, *argv[1:]], cwd=tmp_path,
                         capture_output=True, text=True, env=subprocess_env, timeout=1800)
    printed = run.stdout + run.stderr
    assert run.returncode == status, run.stderr[-2000:]
    assert "Warning" not in printed, printed[-4000:]
    assert "Traceback" not in run.stderr, run.stderr[-4000:]
    if status == 2:
        assert len(run.stderr.strip().splitlines()) == 1, run.stderr
    if stdout_file is not None:
        (tmp_path / stdout_file).write_text(run.stdout)
        if "--json" in argv:
            json.loads(run.stdout)


def _modules() -> list[str]:
    return [m.name for m in pkgutil.walk_packages(gncbench.__path__, "gncbench.")
            if not m.name.endswith("__main__")]


@pytest.mark.parametrize("name", _modules())
def test_docstring_examples(name):
    mod = importlib.import_module(name)
    failures, _ = doctest.testmod(mod, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert failures == 0
