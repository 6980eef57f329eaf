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
