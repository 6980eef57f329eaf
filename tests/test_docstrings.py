"""Every public function documents every parameter (numpydoc ``Parameters`` section) and
what it returns (``Returns``, or ``Yields`` for a generator), with a unit on each number.

:data:`PACKAGES` lists what is checked: a package means all its modules, private ones
included; in each module the names of ``__all__`` (or, without it, the public names defined
there), and for a public class its public methods (``__call__`` included; properties and
``__init__`` are not methods here). A function returns a value unless its return annotation
is ``None`` (or ``NoReturn``), or it is a context manager that yields ``None``.

Units are checked on the parameters and on what a function returns: an entry whose type is a
number or an array of numbers (:data:`_NUMERIC`) states its unit, or that it has none
(:func:`states_unit`); a returned entry of another type (a dataclass, a path, a string) may
be its type alone. A property has no Returns section: its docstring says what it is, with
the unit of a number.
Extend the list to cover more.
"""

from __future__ import annotations

import dataclasses
import functools
import importlib
import inspect
import pkgutil
import re
from collections.abc import Callable, Iterator

import pytest

PACKAGES: list[str] = [
    "gncbench.tether",
    "gncbench.fuzzy",
    "gncbench.sweep",
    "gncbench.errors",
    "gncbench.units",
    "gncbench.claims",
    "gncbench._io",
    "gncbench._validate",
    "gncbench._blas",
    "gncbench.cli",
    "gncbench.flutter",
    "gncbench.report",
]

_HEADER = re.compile(r"^\s*([\w*][\w*, ]*?)\s*(?::.*)?$")


def _modules(package: str) -> Iterator[object]:
    mod = importlib.import_module(package)
    yield mod
    if hasattr(mod, "__path__"):
        for info in pkgutil.walk_packages(mod.__path__, package + "."):
            yield importlib.import_module(info.name)


def _public(mod: object) -> Iterator[object]:
    names = getattr(mod, "__all__", None)
    if names is None:
        names = [n for n, v in vars(mod).items() if not n.startswith("_")
                 and getattr(v, "__module__", None) == mod.__name__]
    for name in names:
        yield getattr(mod, name)


def public_functions(packages: list[str]) -> dict[str, Callable[..., object]]:
    """Qualified name -> function, for every public function and method of ``packages``."""
    out: dict[str, Callable[..., object]] = {}
    for package in packages:
        for mod in _modules(package):
            for obj in _public(mod):
                if inspect.isclass(obj):
                    # a dataclass field whose default is a function is data, not a method
                    fields = {f.name for f in dataclasses.fields(obj)} \
                        if dataclasses.is_dataclass(obj) else set()
                    for name, member in vars(obj).items():
                        if (name.startswith("_") and name != "__call__") or name in fields:
                            continue
                        if isinstance(member, (staticmethod, classmethod)):
                            member = member.__func__
                        if inspect.isfunction(member):
                            out.setdefault(f"{obj.__module__}.{obj.__qualname__}.{name}", member)
                elif inspect.isfunction(obj):
                    out.setdefault(f"{obj.__module__}.{obj.__qualname__}", obj)
    return out


def documented_parameters(doc: str) -> set[str]:
    """Parameter names of the numpydoc ``Parameters`` section of ``doc``."""
    lines = doc.splitlines()
    try:
        start = next(i for i, line in enumerate(lines) if line.strip() == "Parameters"
                     and i + 1 < len(lines) and set(lines[i + 1].strip()) == {"-"})
    except StopIteration:
        return set()
    names: set[str] = set()
    indent = len(lines[start]) - len(lines[start].lstrip())
    for line in lines[start + 2:]:
        if line.strip() and set(line.strip()) == {"-"}:
            break  # the underline of the next section: drop its title
        if not line.strip() or len(line) - len(line.lstrip()) > indent:
            continue
        m = _HEADER.match(line)
        if m:
            names.update(n.strip().lstrip("*") for n in m.group(1).split(","))
    return names


def undocumented(func: Callable[..., object]) -> list[str]:
    """Parameters of ``func`` missing from its ``Parameters`` section."""
    params = [p for p in inspect.signature(func).parameters.values()
              if p.name not in ("self", "cls")]
    if not params:
        return []
    names = documented_parameters(inspect.getdoc(func) or "")
    return [p.name for p in params if p.name not in names]


FUNCTIONS = public_functions(PACKAGES)


def _by_module(names: dict[str, object]) -> dict[str, list[str]]:
    """The qualified names grouped by their module (one test item per module: the message
    names every function that fails)."""
    out: dict[str, list[str]] = {}
    for name in sorted(names):
        obj = names[name]
        func = getattr(obj, "fget", None) or getattr(obj, "func", None) or obj
        out.setdefault(func.__module__, []).append(name)
    return out


MODULES = _by_module(FUNCTIONS)


def _problems(names: list[str], check: Callable[[str], list[str]]) -> str:
    return "\n".join(f"{name}: {p}" for name in names for p in check(name))


def _parameter_problems(name: str) -> list[str]:
    func = FUNCTIONS[name]
    if not (inspect.getdoc(func) or "").strip():
        return ["no docstring"]
    missing = undocumented(func)
    return [f"parameters not in its Parameters section: {missing}"] if missing else []


@pytest.mark.parametrize("module", sorted(MODULES))
def test_every_parameter_is_documented(module):
    problems = _problems(MODULES[module], _parameter_problems)
    assert not problems, problems


# ----------------------------------------------------------------------------------------
# Returns
_NO_VALUE = {"None", "NoReturn", "Never", "typing.NoReturn"}
_NONE_ITERATOR = re.compile(r"^(Iterator|Generator|ContextManager|AbstractContextManager)"
                            r"\[None\b")
_SECTION_AFTER_RETURNS = ("Yields", "Receives", "Other Parameters", "Raises", "Warns",
                          "Warnings", "See Also", "Notes", "References", "Examples")


def returns_value(func: Callable[..., object]) -> bool:
    """Whether ``func``'s return annotation says it returns a value."""
    ann = inspect.signature(func).return_annotation
    text = ann if isinstance(ann, str) else getattr(ann, "__name__", repr(ann))
    if ann is None or text in _NO_VALUE:
        return False
    return not _NONE_ITERATOR.match(text)


def section_entries(doc: str, title: str) -> list[tuple[str, str]]:
    """``(header, description)`` of each entry of the numpydoc section ``title`` of ``doc``.

    The header is the entry's first line (``type`` or ``name : type``), the description the
    more-indented lines under it, joined with spaces. An empty list if there is no section.
    """
    lines = doc.splitlines()
    try:
        start = next(i for i, line in enumerate(lines) if line.strip() == title
                     and i + 1 < len(lines) and set(lines[i + 1].strip()) == {"-"})
    except StopIteration:
        return []
    indent = len(lines[start]) - len(lines[start].lstrip())
    entries: list[tuple[str, list[str]]] = []
    for i, line in enumerate(lines[start + 2:], start + 2):
        if not line.strip():
            continue
        if i + 1 < len(lines) and lines[i + 1].strip() and set(lines[i + 1].strip()) == {"-"}:
            break  # the title of the next section
        if len(line) - len(line.lstrip()) <= indent:
            entries.append((line.strip(), []))
        elif entries:
            entries[-1][1].append(line.strip())
    return [(head, " ".join(desc)) for head, desc in entries]


def _entry_type(header: str) -> str:
    return header.split(" : ", 1)[1] if " : " in header else header


_NUMERIC = re.compile(r"^(?!.*\bof (bool|str|int)\b)"  # an array of flags, names or indices
                      r"(float|complex|ndarray|array|FloatArray|NDArray|numpy\.ndarray|"
                      r"(tuple|sequence|list) of (float|complex|ndarray|array))\b")
_UNIT_TOKENS = (r"psf|lbf/ft\^2|ft/s|ft|in|m/s|m|rad/s|rad|deg/s|deg|1/s|1/rad|Hz|s|Pa|kg|"
                r"slug|lbf|N|slug/ft\^3|L|orbits|dB")
_STATES_UNIT = re.compile(
    r"\[[^\]]+\]"  # [unit], [-]
    # (rad), (-), (psf, each > 0), (rad per m/s^2)
    r"|\((?:-|" + _UNIT_TOKENS + r")(?:[,;/^*][^)]*|\s+per\s[^)]*)?\)"
    # "Dynamic pressure, psf.", ", kg/m^3.", ", Hz (5.1 Hz measured)"
    r"|,\s*(?:" + _UNIT_TOKENS + r")(?:[/^*][^\s.,;]+)?(?=[.,;)]|\s*\(|$)"
    r"|\b(?:in|per) (?:units?|psf|ft|ft/s|rad|deg|seconds|orbits|L|dB)\b"
    r"|\([^)]*\bunits?\b[^)]*\)"  # (filter-state units), (input units per state unit)
    r"|\b(?:dimensionless|nondimensional|non-dimensional|unitless|no unit|same units?|"
    r"units? of|SI)\b",
    re.IGNORECASE)


def states_unit(description: str) -> bool:
    """Whether ``description`` states a unit or that there is none.

    Accepted: a bracketed unit (``[psf]``, ``[-]``), a parenthesised or comma-separated unit
    token (``(rad)``, ``, ft/s``), parentheses that name units (``(state units)``),
    ``per unit t*``, ``in psf``, and the words ``dimensionless``, ``nondimensional``,
    ``unitless``, ``same unit(s)``, ``units of``, ``SI``.
    Double-backquoted code (``x[i]``) does not count.
    """
    return bool(_STATES_UNIT.search(re.sub(r"``.*?``", "", description)))


def returns_problems(func: Callable[..., object]) -> list[str]:
    """What is wrong with the ``Returns`` (or, for a generator, ``Yields``) section of ``func``."""
    if not returns_value(func):
        return []
    title = "Yields" if inspect.isgeneratorfunction(inspect.unwrap(func)) else "Returns"
    entries = section_entries(inspect.getdoc(func) or "", title)
    if not entries:
        return [f"no {title} section"]
    return [f"{title} entry {head!r} states no unit (write [unit], [-] or 'dimensionless')"
            for head, desc in entries
            if _NUMERIC.match(_entry_type(head)) and not states_unit(desc)]


@pytest.mark.parametrize("module", sorted(MODULES))
def test_every_return_is_documented(module):
    problems = _problems(MODULES[module], lambda name: returns_problems(FUNCTIONS[name]))
    assert not problems, problems


def parameter_unit_problems(func: Callable[..., object]) -> list[str]:
    """Numeric entries of the ``Parameters`` section of ``func`` that state no unit."""
    return [f"parameter {head!r} states no unit (write [unit], [-] or 'dimensionless')"
            for head, desc in section_entries(inspect.getdoc(func) or "", "Parameters")
            if _NUMERIC.match(_entry_type(head)) and not states_unit(desc)]


@pytest.mark.parametrize("module", sorted(MODULES))
def test_every_numeric_parameter_states_its_unit(module):
    problems = _problems(MODULES[module],
                         lambda name: parameter_unit_problems(FUNCTIONS[name]))
    assert not problems, problems


def _speed_documented() -> float:
    """Speed.

    Returns
    -------
    float
        Flutter speed [ft/s].
    """
    return 1.0


def _speed_without_unit() -> float:
    """Speed.

    Returns
    -------
    float
        Flutter speed.
    """
    return 1.0


def _speed_without_returns() -> float:
    """Speed."""
    return 1.0


def _cases() -> Iterator[int]:
    """Cases.

    Returns
    -------
    int
        Case number.
    """
    yield 1


def _nothing() -> None:
    """Nothing."""


def _pressure_parameter(q_psf: float, mach: float) -> None:
    """Pressure.

    Parameters
    ----------
    q_psf : float
        Dynamic pressure [psf].
    mach : float
        Mach number.
    """


def test_parameter_unit_check_catches_a_missing_unit():
    (problem,) = parameter_unit_problems(_pressure_parameter)
    assert "'mach : float'" in problem


def test_returns_check_catches_what_it_should():
    assert returns_problems(_speed_documented) == []
    assert returns_problems(_nothing) == []
    assert returns_problems(_speed_without_returns) == ["no Returns section"]
    assert returns_problems(_cases) == ["no Yields section"]  # a generator yields
    (problem,) = returns_problems(_speed_without_unit)
    assert "states no unit" in problem


@pytest.mark.parametrize(("text", "ok"), [
    ("Dynamic pressure [psf].", True), ("Dynamic pressure, psf.", True),
    ("Angle (rad).", True), ("Gain [-].", True), ("Ratio (-).", True),
    ("Gain (rad per m/s^2).", True), ("Rate (1/s), > 0.", True),
    ("Increments (filter-state units).", True), ("Density, kg/m^3.", True),
    ("Frequency, Hz (5.1 Hz measured).", True), ("Gain margin in dB.", True),
    ("Lift, in the plane.", False),
    ("Membership degree, dimensionless.", True), ("Time derivative, per unit t*.", True),
    ("Flutter speed.", False), ("The value of ``x[i]``.", False), ("In the plane.", False),
    ("Lift, in the plane (in the wind axes).", False),
])
def test_states_unit(text, ok):
    assert states_unit(text) is ok


def test_section_entries_reads_names_types_and_descriptions():
    doc = inspect.cleandoc("""Summary.

        Returns
        -------
        k : ndarray, shape (m, n)
            Gain [-],
            of the regulator.
        float
            Cost [J].

        Raises
        ------
        ValueError
            Never.
        """)
    assert section_entries(doc, "Returns") == [
        ("k : ndarray, shape (m, n)", "Gain [-], of the regulator."), ("float", "Cost [J].")]
    assert section_entries(doc, "Yields") == []


# ----------------------------------------------------------------------------------------
# Properties: no Returns section (numpydoc documents a property by its summary), but the
# summary says what it is and, for a number, its unit
_NUMERIC_ANNOTATION = re.compile(r"^(float|complex|np\.ndarray|FloatArray|NDArray\[np\.(float|"
                                 r"complex)|tuple\[float)")


def public_properties(packages: list[str]) -> dict[str, property | functools.cached_property]:
    """Qualified name -> property, for every public property of the public classes."""
    out: dict[str, property | functools.cached_property] = {}
    for package in packages:
        for mod in _modules(package):
            for obj in _public(mod):
                if inspect.isclass(obj):
                    for name, member in vars(obj).items():
                        if not name.startswith("_") and isinstance(
                                member, property | functools.cached_property):
                            out.setdefault(f"{obj.__module__}.{obj.__qualname__}.{name}",
                                           member)
    return out


PROPERTIES = public_properties(PACKAGES)


def _property_problems(name: str) -> list[str]:
    prop = PROPERTIES[name]
    doc = (inspect.getdoc(prop) or "").strip()
    if not doc:
        return ["no docstring"]
    getter = prop.fget if isinstance(prop, property) else prop.func
    ann = inspect.signature(getter).return_annotation
    if isinstance(ann, str) and _NUMERIC_ANNOTATION.match(ann) and not states_unit(doc):
        return [f"({ann}) states no unit (write [unit], [-] or 'dimensionless')"]
    return []


@pytest.mark.parametrize("module", sorted(_by_module(PROPERTIES)))
def test_every_property_says_what_it_is(module):
    problems = _problems(_by_module(PROPERTIES)[module], _property_problems)
    assert not problems, problems


def test_a_module_item_names_each_failing_function(monkeypatch):
    """One item per module: its message names every function of the module that fails."""
    def bad(x: float) -> float:
        """No sections."""
        return x

    def good(x: float) -> float:
        """Twice.

        Parameters
        ----------
        x : float
            A length [m].

        Returns
        -------
        float
            Twice x [m].
        """
        return 2 * x

    monkeypatch.setitem(FUNCTIONS, "m.bad", bad)
    monkeypatch.setitem(FUNCTIONS, "m.good", good)
    assert _problems(["m.good"], _parameter_problems) == ""
    msg = _problems(["m.bad", "m.good"], _parameter_problems)
    assert msg == "m.bad: parameters not in its Parameters section: ['x']"
    assert _problems(["m.bad", "m.good"], lambda n: returns_problems(FUNCTIONS[n])).startswith(
        "m.bad: ")
