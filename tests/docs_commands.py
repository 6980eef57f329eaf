"""Run the commands and Python examples of README.md and docs/*.md, once each per session,
and find the documented numbers next to their labels in what they print.

Shared by ``tests/test_docs_examples.py`` and ``tests/test_readme_numbers.py``: a command that
both need (``gncbench flutter evaluate --controller fuzzy`` is in the README's table and in
docs/flutter_fuzzy.md) runs once per session, in whichever process of the session (pytest-xdist
worker) asks first, and the others read what it printed (:data:`SHARED_ENV`). Commands run
in-process through
:func:`gncbench.cli.main` (``python -m MODULE`` lines in a process of their own), as
from the repository root: the working folder is a scratch folder with a link to ``docs/`` and a
copy of the package data (some commands write there, e.g. ``tune-fuzzy --out``), so the
repository's own files are never touched.

A documented number is checked by a :class:`Number`: a regular expression on the page that
captures the number with its label (``r"disk margin is (\\d\\.\\d+)"``) and one on the output
(or a function of the output) that captures the value the command printed beside the same
label. They agree when the printed value, rounded to the digits the page shows, is the page's
number (:func:`same_number`); the label keeps ``1`` or ``24`` from matching anything.
"""

from __future__ import annotations

import atexit
import contextlib
import fcntl
import functools
import hashlib
import io
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import warnings
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOCS = (ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")))

_NUMBER = r"[-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?"


@dataclass(frozen=True)
class Run:
    """What one command printed."""

    argv: tuple[str, ...]
    status: int
    stdout: str
    stderr: str
    warnings: tuple[str, ...]
    folder: Path

    @property
    def printed(self) -> str:
        return self.stdout + self.stderr


_RUNS: dict[tuple[tuple[str, ...], str | None], Run] = {}
_SCRATCH: list[Path] = []

SHARED_ENV = "GNCBENCH_TESTS_SHARED"
"""Environment variable naming a folder shared by the processes of one test session (set by
tests/conftest.py in the controlling process, inherited by the pytest-xdist workers): each
command and Python block then runs once per session, whichever worker asks first, and the
others read what it printed. Unset (outside pytest), each process runs its own."""


def _shared() -> Path | None:
    folder = os.environ.get(SHARED_ENV)
    return Path(folder) if folder else None


@contextlib.contextmanager
def _locked(name: str) -> Iterator[Path | None]:
    """Hold the session-wide lock ``name`` (an exclusive ``flock`` on a file of the shared
    folder; a worker asking for a command another is running waits for its result)."""
    shared = _shared()
    if shared is None:
        yield None
        return
    with open(shared / f"{name}.lock", "a") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield shared
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def _key(*parts: object) -> str:
    return hashlib.sha256(json.dumps(parts).encode()).hexdigest()[:20]


def _write_json(path: Path, data: object) -> None:
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(data))
    tmp.replace(path)


def _make_scratch(top: Path) -> None:
    (top / "docs").symlink_to(ROOT / "docs")
    shutil.copytree(ROOT / "src" / "gncbench" / "data", top / "src" / "gncbench" / "data")


def scratch() -> Path:
    """The session's working folder (created once): ``docs/`` linked, package data copied.
    One for all the session's processes when they share a folder (:data:`SHARED_ENV`)."""
    if not _SCRATCH:
        with _locked("scratch") as shared:
            if shared is None:
                top = Path(tempfile.mkdtemp(prefix="gncbench-docs-"))
                atexit.register(shutil.rmtree, top, ignore_errors=True)  # removed with it
                _make_scratch(top)
            else:  # removed with the shared folder, at the end of the session
                top = shared / "scratch"
                if not top.exists():
                    part = shared / "scratch.part"
                    part.mkdir()
                    _make_scratch(part)
                    part.rename(top)
        _SCRATCH.append(top)
    return _SCRATCH[0]


def _invoke(argv: Sequence[str]) -> int:
    if argv[0] == "gncbench":
        from gncbench.cli import main

        try:
            return main(list(argv[1:]))
        except SystemExit as exc:  # argparse errors and --help, --version
            return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    # ``python -m MODULE``: a process of its own, as the user runs it (running a module of
    # the already imported package as __main__ in this process would import it twice)
    env = dict(os.environ)
    src = str(Path(gncbench_file()).resolve().parents[1])
    env["PYTHONPATH"] = src + os.pathsep + env.get("PYTHONPATH", "")
    env["MPLBACKEND"] = "Agg"
    res = subprocess.run([sys.executable, "-m", *argv], capture_output=True, text=True,
                         env=env, timeout=1800, check=False)
    sys.stdout.write(res.stdout)
    sys.stderr.write(res.stderr)
    return res.returncode


def gncbench_file() -> str:
    import gncbench

    return gncbench.__file__


def run(argv: Sequence[str], stdout_file: str | None = None) -> Run:
    """Run a command line (``["gncbench", ...]`` or ``[MODULE, ...]`` for ``python -m``) in
    the session's scratch folder, once: later calls return the same :class:`Run` (in every
    process of the session, :data:`SHARED_ENV`)."""
    key = (tuple(argv), stdout_file)
    if key in _RUNS:
        return _RUNS[key]
    name = "run-" + _key(list(argv), stdout_file)
    with _locked(name) as shared:
        done = None if shared is None else shared / f"{name}.json"
        if done is not None and done.exists():
            d = json.loads(done.read_text())
            res = Run(tuple(d["argv"]), d["status"], d["stdout"], d["stderr"],
                      tuple(d["warnings"]), Path(d["folder"]))
        else:
            res = _execute(argv, stdout_file)
            if done is not None:
                _write_json(done, {"argv": list(res.argv), "status": res.status,
                                   "stdout": res.stdout, "stderr": res.stderr,
                                   "warnings": list(res.warnings), "folder": str(res.folder)})
    _RUNS[key] = res
    return res


def _execute(argv: Sequence[str], stdout_file: str | None) -> Run:
    folder = scratch()
    out, err = io.StringIO(), io.StringIO()
    cwd = os.getcwd()
    os.chdir(folder)
    try:
        with (warnings.catch_warnings(record=True) as caught,
              contextlib.redirect_stdout(out), contextlib.redirect_stderr(err)):
            warnings.simplefilter("always")
            status = _invoke(argv)
    finally:
        os.chdir(cwd)
    if stdout_file is not None:
        (folder / stdout_file).write_text(out.getvalue())
    return Run(tuple(argv), status, out.getvalue(), err.getvalue(),
               tuple(f"{w.category.__name__}: {w.message}" for w in caught), folder)


# ---------------------------------------------------------------- the docs' command lines

_ANY_BLOCK = re.compile(r"```[\w-]*\n(.*?)```", re.S)
_COMMAND = re.compile(r"^(?:\$ )?((?:gncbench |python -m gncbench)[^\n]*)$")

# The commands not run as written, each with its reason: a quick variant runs in their place
# (the same code on a reduced setting), or nothing where the command needs what a test machine
# does not have. Everything else runs exactly as printed.
QUICK = {
    "--samples 1000": "--samples 4",    # 1000 robustness samples take 40-200 s on 2 cores
    "--samples 2000": "--samples 20",   # the sweep demo's 2000 samples (same code, fewer)
    "--samples 20000": "--samples 4",
}
NOT_RUN = {
    "tcp://10.0.0.5:8786": "the docs' example cluster address, which no test machine has",
}


def quick(line: str) -> str:
    """The command a test runs for a documented command line (:data:`QUICK`)."""
    for long, short in QUICK.items():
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


@dataclass(frozen=True)
class Command:
    """One command line of a page: as written, and the argv a test runs."""

    page: str
    line: str
    argv: tuple[str, ...]
    status: int
    stdout_file: str | None

    @property
    def as_written(self) -> bool:
        return quick(self.line.split("#", 1)[0]).split() == self.line.split("#", 1)[0].split()


def parse_command(line: str, page: str = "", as_written: bool = False) -> Command:
    """The :class:`Command` of a documented line (``# exit N`` gives its status): the quick
    variant (:func:`quick`) unless ``as_written``."""
    st = re.search(r"#\s*exit\s+(\d+)", line)
    cmd = line.split("#", 1)[0]
    argv = shlex.split(cmd if as_written else quick(cmd))
    stdout_file = None
    if ">" in argv:
        k = argv.index(">")
        argv, stdout_file = argv[:k], argv[k + 1]
    if argv[0] == "python":
        argv = argv[2:]  # python -m MODULE ... -> MODULE ...
    else:
        argv = ["gncbench", *argv[1:]]
    return Command(page, line, tuple(argv), int(st.group(1)) if st else 0, stdout_file)


def commands(path: Path) -> list[Command]:
    """Every command line of the code blocks of ``path`` (usage synopses with ``[--x]`` or
    ``a|b`` and printed output are not commands; :data:`NOT_RUN` lines are left out)."""
    out = []
    for block in _ANY_BLOCK.findall(path.read_text(encoding="utf-8")):
        for raw in block.splitlines():
            m = _COMMAND.match(raw.strip())
            if not m or "|" in m.group(1) or " [" in m.group(1):
                continue
            if any(key in m.group(1) for key in NOT_RUN):
                continue
            out.append(parse_command(m.group(1), path.name))
    return out


# ------------------------------------------------------------------ the docs' Python blocks

_PY_BLOCK = re.compile(r"```python\n(.*?)```", re.S)
_PY_RUNS: dict[str, tuple[str, ...]] = {}


def python_blocks(path: Path) -> list[str]:
    return _PY_BLOCK.findall(path.read_text(encoding="utf-8"))


def run_python_blocks(path: Path) -> tuple[str, ...]:
    """Run the Python blocks of ``path`` in order, in one namespace, in a fresh temporary
    folder; return what each printed (once per session, in every process of the session)."""
    if path.name in _PY_RUNS:
        return _PY_RUNS[path.name]
    name = "py-" + _key(path.name)
    with _locked(name) as shared:
        done = None if shared is None else shared / f"{name}.json"
        if done is not None and done.exists():
            printed = tuple(json.loads(done.read_text()))
        else:
            printed = _execute_python_blocks(path)
            if done is not None:
                _write_json(done, list(printed))
    _PY_RUNS[path.name] = printed
    return printed


def _execute_python_blocks(path: Path) -> tuple[str, ...]:
    ns: dict[str, object] = {"__name__": "__docs__"}
    printed = []
    cwd = os.getcwd()
    with tempfile.TemporaryDirectory(prefix="gncbench-docs-py-") as tmp:
        os.chdir(tmp)
        try:
            for i, code in enumerate(python_blocks(path)):
                buf = io.StringIO()
                with contextlib.redirect_stdout(buf):
                    exec(compile(code, f"{path.name}:python block {i + 1}", "exec"), ns)
                printed.append(buf.getvalue())
        finally:
            os.chdir(cwd)
    return tuple(printed)


# --------------------------------------------------------------------- numbers with labels

OutputMatch = str | Callable[[str], Sequence[str]]


@dataclass(frozen=True)
class Number:
    """A documented number (or several) and where the command prints it.

    ``doc`` is a regular expression matched once on the page (whitespace-normalised, so line
    breaks do not matter), whose groups are the numbers; ``out`` a regular expression on the
    output with as many groups (matched once; multiline, whitespace runs written ``\\s+``), or
    a function of the output returning the values. ``scale`` multiplies the printed values
    (e.g. 100 for a fraction the page gives in per cent).
    """

    doc: str
    out: OutputMatch
    scale: float = 1.0


@dataclass(frozen=True)
class Source:
    """The numbers of one page that one command (or Python block) prints.

    ``command`` is a regular expression matched against the page's command lines (exactly one
    distinct line must match; the test runs that line as written), or ``python:REGEX`` for
    the one Python block of the page that matches REGEX (what it prints). ``where`` narrows
    the page (:func:`section`).
    ``expensive`` says why the source runs only on request (the command is then run as
    written, not as its quick variant). ``recorded`` names the stored per-sample records of
    an expensive command (``tests/robustness_records.py: COMMANDS``): the slow suite checks
    the numbers against the library's reduction of those records
    (``tests/test_docs_robustness_records.py``), the expensive run against the command.
    ``stored`` names a file of ``tests/`` that holds what the command wrote (a JSON document
    naming the command in its ``command``): the numbers are read from it in place of a run
    (the same command's ``expensive`` Source reruns it).
    """

    page: str
    command: str
    numbers: tuple[Number, ...]
    where: str | tuple[str, str] | None = None
    expensive: str | None = None
    recorded: str | None = None
    reason: str = field(default="", compare=False)
    stored: str | None = None


def normalise(text: str) -> str:
    return " ".join(text.split())


def section(text: str, heading: str | tuple[str, str] | None) -> str:
    """The part of a page a :class:`Source` reads: all of it (None), a heading's section
    (to the next heading of its level), or the text from one string to the next."""
    if heading is None:
        return text
    if isinstance(heading, tuple):
        start = text.index(heading[0])
        return text[start:text.index(heading[1], start)]
    start = text.index(heading)
    level = len(heading) - len(heading.lstrip("#"))
    rest = text[start + len(heading):]
    # a comment line of a code block is not a heading
    masked = re.sub(r"```.*?```", lambda m: re.sub(r"[^\n]", " ", m.group(0)), rest, flags=re.S)
    m = re.search("^#{1," + str(level) + "} ", masked, re.M) if level else None
    return text[start:start + len(heading) + (m.start() if m else len(rest))]


def decimals(token: str) -> int:
    mant = re.split(r"[eE]", token)[0]
    return len(mant.split(".")[1]) if "." in mant else 0


def same_number(doc: str, printed: str, scale: float = 1.0) -> bool:
    """The printed value, rounded to the digits of the documented token, is that token, and
    the output shows at least those digits (a page must not claim digits nobody printed).
    A token that is not a number (a parameter's name beside its value) must be equal."""
    if not re.fullmatch(_NUMBER, doc):
        return doc == printed
    if decimals(printed) < decimals(doc) and scale == 1.0:
        return float(printed) == float(doc)  # a grid value: Mach 0.5 written 0.50
    want = float(doc)
    got = float(printed) * scale
    if re.search(r"[eE]", doc):
        n = decimals(doc)
        return f"{got:.{n}e}" == f"{want:.{n}e}"
    n = decimals(doc)
    return abs(got - want) <= 0.5 * 10.0 ** -n * (1 + 1e-9) + 1e-12 * abs(want)


@functools.cache
def compiled(pattern: str, flags: int = 0) -> re.Pattern[str]:
    """``re.compile(pattern, flags)``, kept for the process: the docs' tests use more
    patterns (about 1400) than :mod:`re`'s own cache holds (512), which would compile most of
    them again at each use."""
    return re.compile(pattern, flags)


def find_once(pattern: str, text: str, what: str) -> re.Match[str]:
    found = list(compiled(pattern, re.M).finditer(text))
    assert len(found) == 1, f"{what}: {pattern!r} matches {len(found)} times"
    return found[0]


def printed_values(number: Number, output: str) -> tuple[str, ...]:
    if callable(number.out):
        return tuple(str(v) for v in number.out(output))
    return find_once(number.out, output, "output").groups()


def mismatches(number: Number, page_text: str, output: str) -> list[str]:
    """Empty when every number of ``number.doc`` on the page is the printed one."""
    m = find_once(number.doc, normalise(page_text), "page")
    docs = m.groups()
    got = printed_values(number, output)
    assert len(docs) == len(got), (number.doc, docs, got)
    return [f"{m.group(0)!r}: page {d}, printed {g}" for d, g in zip(docs, got, strict=True)
            if not same_number(d, g, number.scale)]


def covered_spans(page_text: str, numbers: Sequence[Number]) -> list[tuple[int, int]]:
    text = normalise(page_text)
    spans = []
    for n in numbers:
        m = find_once(n.doc, text, "page")
        spans.extend(m.span(i) for i in range(1, (m.lastindex or 0) + 1))
    return spans


def numbers_in(text: str) -> list[tuple[str, int, int]]:
    """The numbers of a text as (token, start, end), leaving out code and equation numbers.

    Offsets are in the whitespace-normalised text."""
    text = normalise(text)
    masked = re.sub(r"`[^`]*`", lambda m: " " * len(m.group(0)), text)
    masked = re.sub(r"Eq(?:s)?\. \(\d+[a-z]?\)",
                    lambda m: " " * len(m.group(0)), masked)
    return [(m.group(0), m.start(), m.end())
            for m in re.finditer(r"(?<![\w.])" + _NUMBER + r"(?![\w])", masked)]


# ---------------------------------------------------------------- helpers on printed tables

def table_column(output: str, header: str, column: str | int) -> list[str]:
    """The values of a column of a text table whose header line matches ``header`` (rows:
    the lines after it whose first field is a number). ``column``: a one-word header name,
    or the field's index in the rows (headers of several words, ``"max Re"``, do not split
    like the rows)."""
    lines = output.splitlines()
    start = next(i for i, ln in enumerate(lines) if re.search(header, ln))
    k = column if isinstance(column, int) else lines[start].split().index(column)
    out = []
    for ln in lines[start + 1:]:
        f = ln.split()
        if not f or not re.fullmatch(_NUMBER, f[0]):
            if out:
                break
            continue
        out.append(f[k])
    return out
