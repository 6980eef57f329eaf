"""Public API hygiene: documented parameters, exports, continuation helper."""

from __future__ import annotations

import inspect

import pytest

import gncbench.tether as T
from gncbench.tether import solve_geodesic, with_tol


@pytest.mark.parametrize("name", sorted(T.__all__))
def test_every_parameter_is_documented(name):
    obj = getattr(T, name)
    if not callable(obj) or inspect.isclass(obj):
        return
    doc = inspect.getdoc(obj) or ""
    assert doc, f"{name} has no docstring"
    params = [p for p in inspect.signature(obj).parameters if p not in ("kwargs", "args")]
    if "Parameters" not in doc:
        # one-liners are allowed only for functions whose parameters the summary names
        assert all(p in doc for p in params), name
        return
    for p in params:
        assert p in doc.split("Parameters", 1)[1], f"{name}: parameter {p} not documented"


def test_with_tol_refines_a_loose_solution():
    loose = solve_geodesic(1.0, 7.0, 1.3, tol=1e-4, initial_guess="line")
    tight = with_tol(loose, 1e-9)
    ref = solve_geodesic(1.0, 7.0, 1.3, tol=1e-10, initial_guess="line")
    assert tight.diagnostics.guess == "warm"
    assert tight.diagnostics.max_rel_residual <= 1e-9
    assert tight.J == pytest.approx(ref.J, rel=1e-10)


@pytest.mark.slow
def test_fixed_duration_optimum_is_mirror_symmetric_too():
    dep = T.fixed_duration_optimum(solve_geodesic(1.0, 10.0, 1.0))
    ret = T.fixed_duration_optimum(solve_geodesic(1.0, 0.1, 1.0))
    assert ret.J == pytest.approx(dep.J / 100.0, rel=1e-8)
    assert ret.max_abs_theta == pytest.approx(dep.max_abs_theta, rel=1e-8)
    # H* = 0 at the ends, where q = p = 0, reads l (A^2 / 2 + p_t) = 0: the optimum starts and
    # ends with the same length rate |l_dot| = sqrt(-2 p_t)
    assert dep.l_dot[0] == pytest.approx(dep.l_dot[-1], rel=1e-8)
    assert dep.l_dot[0] == pytest.approx((-2.0 * dep.p_t) ** 0.5, rel=1e-8)
