"""Every public function documents every parameter (numpydoc ``Parameters`` section).

:data:`PACKAGES` lists what is checked: a package means all its modules, private ones
included; in each module the names of ``__all__`` (or, without it, the public names defined
there), and for a public class its public methods. Extend the list to cover more.
"""

from __future__ import annotations

import dataclasses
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


@pytest.mark.parametrize("name", sorted(FUNCTIONS))
def test_every_parameter_is_documented(name):
    func = FUNCTIONS[name]
    assert (inspect.getdoc(func) or "").strip(), f"{name} has no docstring"
    missing = undocumented(func)
    assert not missing, f"{name}: parameters not in its Parameters section: {missing}"
