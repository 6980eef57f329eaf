"""One CPU count and one writable-ancestor check in the package (issue 17, item 2)."""

from __future__ import annotations

import pytest

from gncbench import _blas, _io
from gncbench.errors import InputError


def test_one_cpu_count():
    import gncbench.fuzzy.compiled as compiled
    import gncbench.sweep as sweep
    import gncbench.sweep.arguments as arguments

    assert sweep.available_cpus is _blas.available_cpus
    assert arguments.available_cpus is _blas.available_cpus
    assert compiled.available_cpus is _blas.available_cpus
    assert not hasattr(compiled, "_available_cpus")
    assert 1 <= _blas.available_cpus()


def test_results_path_uses_the_one_ancestor_check(tmp_path, monkeypatch):
    """The sweep's results path is refused by ``_io.check_creatable`` (its words, its spy)."""
    from gncbench.sweep.arguments import check_results_path

    blocker = tmp_path / "a-file"
    blocker.write_text("x", encoding="utf-8")
    with pytest.raises(InputError) as exc:
        check_results_path(blocker / "sub" / "results.db")
    assert exc.value.parameter == "results_file"
    assert "is not a folder" in str(exc.value)
    calls = []
    real = _io.check_creatable
    monkeypatch.setattr(_io, "check_creatable",
                        lambda *a, **k: (calls.append(a[0]), real(*a, **k))[1])
    new = tmp_path / "new" / "deeper" / "results.db"
    assert check_results_path(new) == new
    assert calls == [new]


def _retyped_conversions(path) -> list[str]:
    """Code tokens (not comments or docstrings) that retype a factor of ``gncbench.units``."""
    import ast
    import io
    import tokenize

    toks = [t for t in tokenize.generate_tokens(io.StringIO(path.read_text("utf-8")).readline)
            if t.type not in (tokenize.COMMENT, tokenize.NL, tokenize.NEWLINE, tokenize.STRING)]
    found = []
    for i, t in enumerate(toks):
        if t.type != tokenize.NUMBER:
            continue
        value = ast.literal_eval(t.string)
        if value in (0.3048, 0.0254):
            found.append(f"{path.name}:{t.start[0]}: {t.string}")
        if value == 180:
            near = "".join(x.string for x in toks[max(0, i - 4):i + 5])
            if "pi" in near:
                found.append(f"{path.name}:{t.start[0]}: {near}")
    return found


@pytest.mark.slow
def test_units_are_not_retyped():
    """180/pi, 0.3048 and 0.0254 are written once, in ``gncbench.units``."""
    from pathlib import Path

    import gncbench

    root = Path(gncbench.__file__).parent
    found = [f for p in sorted(root.rglob("*.py")) if p.name != "units.py"
             for f in _retyped_conversions(p)]
    assert found == []
    assert _retyped_conversions(root / "units.py")  # the scan finds them where they are


def test_one_jit_decorator():
    """Numba is imported in one module; every compiled function has its options from there."""
    from pathlib import Path

    import gncbench
    from gncbench.flutter.analysis import frozen_gain
    from gncbench.flutter.controllers.fuzzy import simulate as fuzzy_simulate
    from gncbench.fuzzy import _kernel

    root = Path(gncbench.__file__).parent
    users = sorted(p.relative_to(root).as_posix() for p in root.rglob("*.py")
                   if "import numba" in p.read_text("utf-8")
                   or "from numba" in p.read_text("utf-8"))
    assert users == ["fuzzy/_kernel.py"]
    assert not hasattr(_kernel, "HAVE_NUMBA")
    compiled = [getattr(frozen_gain, n) for n in dir(frozen_gain)
                if type(getattr(frozen_gain, n)).__name__ == "CPUDispatcher"]
    assert compiled
    for fn, fast in ((_kernel.eval_point2_ws, False), (fuzzy_simulate._kfuzz, False),
                     *((f, False) for f in compiled),
                     (fuzzy_simulate._rhs, True), (fuzzy_simulate.simulate_compiled, True)):
        opts = fn.targetoptions
        assert opts["nogil"] is True
        assert type(fn._cache).__name__ == "FunctionCache"  # cache=True
        assert (set(opts["fastmath"]) if fast else opts["fastmath"]) == (
            set(_kernel.FASTMATH) if fast else False)


def _mutable(value) -> bool:
    import types

    import numpy as np

    if isinstance(value, dict | list | set | bytearray):
        return True
    if isinstance(value, np.ndarray):
        return bool(value.flags.writeable)
    if isinstance(value, tuple | frozenset):
        return any(_mutable(v) for v in value)
    if isinstance(value, types.MappingProxyType):
        return any(_mutable(v) for v in value.values())
    return False


def test_module_constants_are_read_only():
    """Every UPPER_CASE constant of every module, public or private (``_AND``), is immutable,
    containers included (``MappingProxyType``, tuples, arrays with ``setflags(write=False)``)."""
    import importlib
    import pkgutil

    import gncbench

    bad = []
    for info in pkgutil.walk_packages(gncbench.__path__, "gncbench."):
        if info.name.endswith("__main__"):
            continue
        mod = importlib.import_module(info.name)
        bad += [f"{info.name}.{n}" for n, v in vars(mod).items()
                if not n.startswith("__") and n.lstrip("_").isupper() and _mutable(v)]
    assert bad == []


def test_read_only_constants_refuse_writes():
    from gncbench.flutter.controllers.fuzzy.rules import TABLE1
    from gncbench.flutter.model.conditions import MEDIA
    from gncbench.flutter.model.plant import SENSORS
    from gncbench.tether.problem import SCALE_POWERS

    with pytest.raises(TypeError):
        MEDIA["vacuum"] = MEDIA["air"]  # type: ignore[index]
    with pytest.raises(TypeError):
        TABLE1["Z"]["Z"] = "VS"  # type: ignore[index]
    with pytest.raises(TypeError):
        SENSORS["accel"] = 0.0  # type: ignore[index]
    with pytest.raises(ValueError, match="read-only"):
        SCALE_POWERS[0] = 5.0
